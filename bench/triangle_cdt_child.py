"""Triangle's constrained Delaunay triangulation as an engine process of `tingrow-bench cdt`.

Speaks the protocol of bench/src/child.rs: loads the point file (u64 n, n pairs of f64) and
the segment file (u64 k, k pairs of u32) into numpy arrays, prints ``ready``; on ``go`` times
the one call ``triangle.triangulate({"vertices", "segments"}, "pcQ")`` (PSLG, convex hull kept,
no quality refinement, so no Steiner points for non-crossing segments; quiet) and prints
``done <seconds>``, keeping the result; on ``dump PATH`` writes Triangle's vertex table and
triangles as a mesh file (u64 V, V pairs of f64, u64 T, T triples of u32) and prints
``dumped``; ``exit`` or EOF quits. ``--version`` prints the package's version.

Usage: python bench/triangle_cdt_child.py POINTS.pts SEGMENTS.seg
"""

import sys
import time


def main() -> int:
    if sys.argv[1:] == ["--version"]:
        from importlib.metadata import version

        print(f"triangle {version('triangle')} (Shewchuk's Triangle 1.6)")
        return 0
    import numpy as np
    import triangle

    pts_path, seg_path = sys.argv[1], sys.argv[2]
    raw = np.fromfile(pts_path, dtype="<u8", count=1)
    n = int(raw[0])
    vertices = np.fromfile(pts_path, dtype="<f8", offset=8).reshape(n, 2)
    k = int(np.fromfile(seg_path, dtype="<u8", count=1)[0])
    segments = np.fromfile(seg_path, dtype="<u4", offset=8).reshape(k, 2).astype(np.int32)
    vertices = np.ascontiguousarray(vertices, dtype=np.float64)
    pslg = {"vertices": vertices, "segments": segments} if k else {"vertices": vertices}
    switches = "pcQ" if k else "cQ"
    print("ready", flush=True)
    if sys.stdin.readline().strip() != "go":
        return 0
    t = time.perf_counter()
    out = triangle.triangulate(pslg, switches)
    secs = time.perf_counter() - t
    tris = out["triangles"]
    verts = out["vertices"]
    print(f"done {secs:.9f} vertices={len(verts)} triangles={len(tris)}", flush=True)
    cmd = sys.stdin.readline().strip()
    if cmd.startswith("dump "):
        path = cmd[5:]
        with open(path, "wb") as f:
            f.write(np.uint64(len(verts)).tobytes())
            f.write(np.ascontiguousarray(verts, dtype="<f8").tobytes())
            f.write(np.uint64(len(tris)).tobytes())
            f.write(np.ascontiguousarray(tris, dtype="<u4").tobytes())
        print("dumped", flush=True)
        sys.stdin.readline()
    return 0


if __name__ == "__main__":
    sys.exit(main())
