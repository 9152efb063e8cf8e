"""Streaming and Dask at scale (issue 11): ``make bench-stream``.

For each size (``--sizes``, default the issue's 50M and 500M points) a grid of generated
1 km LiDAR-like LAZ tiles (``tingrow generate --tile C,R``, ``--tile-points`` each) is made in
``--work`` and triangulated:

* streamed into one binary PLY (``tingrow triangulate DIR -o s.ply --stream --memory-limit``),
  then validated by the streaming validator (``tingrow check --stream DIR s.ply``);
* up to ``--compare-max`` points also: in memory on two threads (the reference), streamed into
  tiles (``--tile-size``), and on a Dask ``LocalCluster`` with one and with two workers (one
  thread each; up to ``--dask-max`` points), each result compared with the reference as a set
  of triangles given by their vertices' coordinates, exactly (see ``triangle_set``).

Each command is its own process: wall seconds; CPU seconds from the kernel (``os.wait4``);
peak RSS the child's own ``VmHWM`` and peak disk (inputs, the temporary folder and the outputs,
in bytes), both polled every 0.2 s, stated per phase. Throughput = points ÷ wall seconds, I/O (LAZ decoding,
writing) included. Writes its tables into BENCHMARKS.md between ``<!-- bench-stream:start
-->`` and ``<!-- bench-stream:end -->``.
"""

from __future__ import annotations

import argparse
import datetime
import json
import math
import os
import pathlib
import shutil
import subprocess
import sys
import threading
import time

import numpy as np

import benchkit

REPO = pathlib.Path(__file__).resolve().parents[2]
START, END = "<!-- bench-stream:start -->", "<!-- bench-stream:end -->"


def tingrow_bin():
    return str(REPO / "target" / "release" / "tingrow")


def tree_bytes(paths):
    """Bytes of the files under ``paths`` (files or folders; missing ones count 0)."""
    total = 0
    stack = [pathlib.Path(p) for p in paths]
    while stack:
        p = stack.pop()
        try:
            if p.is_dir():
                stack.extend(p.iterdir())
            elif p.exists():
                total += p.stat().st_size
        except FileNotFoundError:
            pass
    return total


class DiskPeak:
    """Polls the bytes under some paths, and the child's peak RSS, in a thread while a command
    runs. The RSS is the child's own ``VmHWM`` after its exec (``os.wait4``'s ``ru_maxrss``
    would also count the forked copy of this Python process before the exec)."""

    def __init__(self, paths):
        self.paths, self.peak, self._stop = paths, tree_bytes(paths), threading.Event()
        self.pid, self.hwm = None, 0
        self._thread = threading.Thread(target=self._poll, daemon=True)

    def _poll(self):
        while not self._stop.wait(0.2):
            self.peak = max(self.peak, tree_bytes(self.paths))
            if self.pid is not None:
                try:
                    self.hwm = max(self.hwm, benchkit.rss_kib(self.pid, "VmHWM") * 1024)
                except (FileNotFoundError, ProcessLookupError, RuntimeError):
                    pass

    def __enter__(self):
        self._thread.start()
        return self

    def __exit__(self, *exc):
        self._stop.set()
        self._thread.join()
        self.peak = max(self.peak, tree_bytes(self.paths))


def run_measured(argv, disk_paths=()):
    """Runs a command: wall and CPU seconds, peak RSS and disk (see ``DiskPeak``), its output."""
    with DiskPeak(disk_paths) as disk:
        t0 = time.perf_counter()
        child = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        disk.pid = child.pid
        out_f, err_f = [], []
        readers = [
            threading.Thread(target=lambda: out_f.append(child.stdout.read()), daemon=True),
            threading.Thread(target=lambda: err_f.append(child.stderr.read()), daemon=True),
        ]
        for r in readers:
            r.start()
        _, status, usage = os.wait4(child.pid, 0)
        wall = time.perf_counter() - t0
        for r in readers:
            r.join()
    child.returncode = os.waitstatus_to_exitcode(status)
    out, err = out_f[0].decode(), err_f[0].decode()
    if child.returncode != 0:
        raise RuntimeError(f"{' '.join(map(str, argv))} failed ({child.returncode}): {err.strip()[-2000:]}")
    return {
        "wall": wall,
        "cpu": usage.ru_utime + usage.ru_stime,
        "rss": disk.hwm,
        "disk": disk.peak,
        "stdout": out,
        "stderr": err,
    }


# --- an independent binary PLY reader (numpy only) -------------------------------------------

PLY_TYPES = {
    "char": "i1", "int8": "i1", "uchar": "u1", "uint8": "u1",
    "short": "i2", "int16": "i2", "ushort": "u2", "uint16": "u2",
    "int": "i4", "int32": "i4", "uint": "u4", "uint32": "u4",
    "float": "f4", "float32": "f4", "double": "f8", "float64": "f8",
}


def read_ply(path):
    """Vertices (a structured array) and triangles ``(m, 3)`` of a binary little-endian PLY."""
    with open(path, "rb") as f:
        data = f.read()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    lines = data[:end].decode("ascii").splitlines()
    assert lines[0] == "ply" and lines[1].startswith("format binary_little_endian"), path
    elements, current = [], None
    for line in lines[2:]:
        words = line.split()
        if words[0] == "element":
            current = [words[1], int(words[2]), []]
            elements.append(current)
        elif words[0] == "property":
            current[2].append(words[1:])
    offset, vertices, faces = end, None, None
    for name, count, props in elements:
        if props and props[0][0] == "list":
            _, count_type, index_type, _ = props[0]
            dtype = np.dtype([("n", "<" + PLY_TYPES[count_type]), ("v", "<" + PLY_TYPES[index_type], 3)])
        else:
            dtype = np.dtype([(p[1], "<" + PLY_TYPES[p[0]]) for p in props])
        block = np.frombuffer(data, dtype=dtype, count=count, offset=offset)
        offset += dtype.itemsize * count
        if name == "vertex":
            vertices = block
        elif name == "face":
            assert (block["n"] == 3).all(), f"{path}: a face is not a triangle"
            faces = block["v"]
    assert offset == len(data), f"{path}: {len(data) - offset} bytes after the last element"
    return vertices, faces


def coordinate_keys(vertices):
    """Each vertex's (x, y) as one complex number: numpy orders complex numbers by real then
    imaginary part, so sorting and searching them is lexicographic on (x, y), exactly."""
    key = np.empty(len(vertices), dtype=np.complex128)
    key.real = vertices["x"]
    key.imag = vertices["y"]
    return key


def triangle_set(paths, reference_keys):
    """The triangles of the meshes ``paths`` as rows of three vertex ranks (ranks in the sorted
    distinct coordinates ``reference_keys``), each row rotated to start at its smallest rank
    (orientation kept), rows sorted: two meshes have the same triangles, with the same
    coordinates and orientation, exactly when these arrays are equal. A vertex whose
    coordinates are not among the reference's makes it ``None``."""
    parts = []
    for p in paths:
        v, f = read_ply(p)
        keys = coordinate_keys(v)
        rank = np.searchsorted(reference_keys, keys)
        if (rank >= len(reference_keys)).any() or not (reference_keys[np.minimum(rank, len(reference_keys) - 1)] == keys).all():
            return None
        parts.append(rank.astype(np.uint32)[f])
        del v, f, keys, rank
    tris = np.concatenate(parts) if len(parts) > 1 else parts[0]
    del parts
    first = tris.argmin(axis=1).astype(np.uint8)
    for k in (1, 2):
        sel = first == k
        tris[sel] = np.roll(tris[sel], -k, axis=1)
        del sel
    del first
    order = np.lexsort((tris[:, 2], tris[:, 1], tris[:, 0]))
    return tris[order]


def tile_paths(folder):
    doc = json.loads((pathlib.Path(folder) / "tiles.json").read_text())
    tiles = doc.get("tiles", [])
    return [str(pathlib.Path(folder) / t["file"]) for t in tiles]


# --- the runs ---------------------------------------------------------------------------------

def generate(folder, n, per_tile):
    """A grid of ⌈n / per_tile⌉ tiles (as square as possible) of ``per_tile`` points each."""
    folder.mkdir(parents=True, exist_ok=True)
    tiles = math.ceil(n / per_tile)
    cols = math.ceil(math.sqrt(tiles))
    t0 = time.perf_counter()
    for k in range(tiles):
        c, r = k % cols, k // cols
        path = folder / f"{c}_{r}.laz"
        if not path.exists():
            subprocess.run(
                [tingrow_bin(), "generate", "-o", str(path), "--n", str(per_tile), "--tile", f"{c},{r}", "-q"],
                check=True,
            )
    return tiles * per_tile, time.perf_counter() - t0


def dask_run(inputs, out, workers, tile_size):
    """Wall seconds of ``tingrow.dask.triangulate`` on a fresh LocalCluster (start-up not timed)."""
    script = f"""
import json, sys, time
from dask.distributed import Client, LocalCluster
import tingrow.dask
with LocalCluster(n_workers={workers}, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, Client(cluster) as client:
    t0 = time.perf_counter()
    result = tingrow.dask.triangulate({str(inputs)!r}, out={str(out)!r}, tile_size={tile_size!r}, client=client)
    wall = time.perf_counter() - t0
print(json.dumps({{"wall": wall, "tiles": result.tiles}}))
"""
    r = run_measured([sys.executable, "-c", script])
    doc = json.loads(r["stdout"].strip().splitlines()[-1])
    return doc["wall"], doc["tiles"]


def stats_of(stderr_or_stdout):
    text = stderr_or_stdout.strip()
    start = text.find("{")
    return json.loads(text[start:]) if start >= 0 else {}


def measure_size(n_wanted, args, lines):
    work = pathlib.Path(args.work)
    inputs = work / f"tiles-{n_wanted}"
    n, t_gen = generate(inputs, n_wanted, args.tile_points)
    input_bytes = tree_bytes([inputs])
    files = len(list(inputs.iterdir()))
    tmp = work / f"tmp-{n_wanted}"
    out = work / f"out-{n_wanted}"
    shutil.rmtree(tmp, ignore_errors=True)
    shutil.rmtree(out, ignore_errors=True)
    tmp.mkdir(parents=True)
    out.mkdir(parents=True)
    limit = args.memory_limit
    rows = []
    print(f"{n:,} points in {files} tiles ({input_bytes / 1e9:.2f} GB; generated in {t_gen:.0f} s)", flush=True)

    s_ply = out / "s.ply"
    streamed = run_measured(
        [tingrow_bin(), "triangulate", str(inputs), "-o", str(s_ply), "--stream", "--memory-limit", limit,
         "--temp-dir", str(tmp), "--stats", "json", "-q"],
        [inputs, tmp, out],
    )
    st = stats_of(streamed["stdout"])
    rows.append(("streamed, one PLY", streamed, st))
    print(f"streamed: {streamed['wall']:.1f} s", flush=True)
    check = run_measured(
        [tingrow_bin(), "check", "--stream", str(inputs), str(s_ply), "--memory-limit", limit,
         "--temp-dir", str(tmp), "--format", "json"],
        [inputs, tmp, out],
    )
    verdict = stats_of(check["stdout"])
    rows.append(("streaming validator (`check --stream`)", check, {}))
    print(f"check: {check['wall']:.1f} s valid={verdict.get('valid')}", flush=True)

    same = {}
    if n <= args.compare_max:
        m_ply = out / "m.ply"
        memory = run_measured(
            [tingrow_bin(), "triangulate", str(inputs), "-o", str(m_ply), "--threads", "2", "-q"],
            [inputs, out],
        )
        rows.append(("in memory, two threads (reference)", memory, {}))
        print(f"in memory: {memory['wall']:.1f} s", flush=True)
        tiles_dir = out / "tiles"
        tiled = run_measured(
            [tingrow_bin(), "triangulate", str(inputs), "-o", str(tiles_dir) + "/", "--stream", "--memory-limit",
             limit, "--tile-size", str(args.tile_size), "--temp-dir", str(tmp), "-q"],
            [inputs, tmp, out],
        )
        rows.append((f"streamed, tiles of {args.tile_size:g} m", tiled, {}))
        print(f"tiled: {tiled['wall']:.1f} s", flush=True)
        ref_v, _ = read_ply(m_ply)
        ref_keys = np.unique(coordinate_keys(ref_v))
        del ref_v
        reference = triangle_set([m_ply], ref_keys)
        same["streamed PLY"] = np.array_equal(reference, triangle_set([s_ply], ref_keys))
        same["tiles"] = np.array_equal(reference, triangle_set(tile_paths(tiles_dir), ref_keys))
        (out / "s.ply").unlink()
        shutil.rmtree(tiles_dir)
        if n <= args.dask_max:
            for workers in (1, 2):
                d_out = out / f"dask{workers}"
                wall, paths = dask_run(inputs, d_out, workers, args.tile_size)
                rows.append((f"Dask LocalCluster, {workers} worker{'s' if workers > 1 else ''} × 1 thread",
                             {"wall": wall, "cpu": None, "rss": None, "disk": None}, {}))
                print(f"dask {workers}: {wall:.1f} s", flush=True)
                same[f"Dask, {workers} worker{'s' if workers > 1 else ''}"] = np.array_equal(reference, triangle_set(paths, ref_keys))
                shutil.rmtree(d_out)
        del reference
    shutil.rmtree(out, ignore_errors=True)
    shutil.rmtree(tmp, ignore_errors=True)

    lines.append(f"### {n:,} points ({files} LAZ tiles of {args.tile_points:,}, {input_bytes / 1e9:.2f} GB)\n")
    lines.append("| run | wall s | CPU s | peak RSS | peak disk (inputs + temporary + outputs) | points/s end to end |")
    lines.append("|---|---:|---:|---:|---:|---:|")
    for name, r, _ in rows:
        cpu = "—" if r["cpu"] is None else f"{r['cpu']:.1f}"
        rss = "—" if r["rss"] is None else f"{r['rss'] / 2**20:.0f} MiB"
        disk = "—" if r["disk"] is None else f"{r['disk'] / 1e9:.2f} GB"
        lines.append(f"| {name} | {r['wall']:.1f} | {cpu} | {rss} | {disk} | {n / r['wall'] / 1e3:.0f}k |")
    lines.append("")
    sec = st.get("seconds", {})
    lines.append(
        f"Streamed run's phases: read and bucket {sec.get('bucket', float('nan')):.1f} s, tiles "
        f"{sec.get('tiles', float('nan')):.1f} s, write {sec.get('write', float('nan')):.1f} s; "
        f"{st.get('windows')} windows ({st.get('widened')} widened), {st.get('window_points', 0) / n:.2f} window "
        f"points a point, peak window {st.get('peak_window_points', 0):,} points, chunk files "
        f"{st.get('chunk_bytes', 0) / 1e9:.2f} GB. Validator: {'valid' if verdict.get('valid') else 'NOT VALID'} "
        f"({json.dumps({k: v for k, v in verdict.items() if not isinstance(v, (list, dict))})[:400]})."
    )
    if same:
        lines.append("")
        lines.append("Same triangle set as the in-memory engine (coordinates and orientation, compared exactly): "
                     + ", ".join(f"{k}: {'yes' if v else '**no**'}" for k, v in same.items()) + ".")
    lines.append("")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run")
    r.add_argument("--sizes", default="50000000,500000000", help="point counts, comma-separated")
    r.add_argument("--tile-points", type=int, default=1_000_000)
    r.add_argument("--compare-max", type=int, default=50_000_000, help="largest size also run in memory, tiled and on Dask")
    r.add_argument("--dask-max", type=int, default=50_000_000)
    r.add_argument("--tile-size", type=float, default=1000.0)
    r.add_argument("--memory-limit", default="1GiB")
    r.add_argument("--work", default=os.environ.get("TMPDIR", "/tmp") + "/tingrow-bench-stream")
    r.add_argument("--no-write", action="store_true", help="print the section instead of writing BENCHMARKS.md")
    args = ap.parse_args()
    if not pathlib.Path(tingrow_bin()).exists():
        subprocess.run(["cargo", "build", "--release", "-p", "tingrow-cli"], cwd=REPO, check=True)
    t0 = time.perf_counter()
    lines = [START, "## Streaming and Dask at scale (issue 11, `make bench-stream`)", ""]
    body = []
    for size in [int(s) for s in args.sizes.split(",") if s]:
        measure_size(size, args, body)
    lines.append(
        f"Written by `python/scripts/bench_stream.py run --sizes {args.sizes} --memory-limit {args.memory_limit} "
        f"--dask-max {args.dask_max}` on {datetime.datetime.now(datetime.timezone.utc):%Y-%m-%d %H:%M} UTC; "
        f"{benchkit.machine()}; tingrow {subprocess.run([tingrow_bin(), '--version'], capture_output=True, text=True).stdout.strip()}; "
        f"the run took {(time.perf_counter() - t0) / 60:.0f} min. One run of each command, in the order listed "
        "(no repetitions at this size): the machine's noise is in every number."
    )
    lines.append("")
    lines.extend(body)
    lines.append(END)
    section = "\n".join(lines) + "\n"
    if args.no_write:
        print(section)
    else:
        benchkit.write_section(section, REPO / "BENCHMARKS.md", START, END)
        print(section)


if __name__ == "__main__":
    main()
