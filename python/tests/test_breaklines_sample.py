"""Real breaklines: the bundled LiDAR sample's ground points with the building footprints and
road lines derived from the sample itself (data/lidar_delft_small/footprints.geojson and
roads.geojson, made by python/scripts/make_delft_breaklines.py; see data/README.md). The
constrained TIN passes the exact validator and is the same triangle set as Shewchuk's
Triangle (``pc``); a TIN that ignores a constraint is rejected (mutation checks)."""

from __future__ import annotations

import json

import numpy as np

import tingrow
from conftest import data_file, reference_triangle, triangle_set


def lines(name):
    """The vertex lists of a breakline file: Polygon rings (closed) and LineStrings."""
    doc = json.loads(data_file(f"lidar_delft_small/{name}").read_text())
    out = []
    for feature in doc["features"]:
        g = feature["geometry"]
        if g["type"] == "Polygon":
            out.extend(np.asarray(r, dtype=float)[:, :2] for r in g["coordinates"])
        else:
            assert g["type"] == "LineString"
            out.append(np.asarray(g["coordinates"], dtype=float)[:, :2])
    return out


def constrained_input():
    """Distinct ground (x, y) plus the line vertices (a vertex at a point's location is that
    point), and the segments as index pairs."""
    cloud = tingrow.read_points(data_file("lidar_delft_small/small.laz"), classes=["ground"])
    xy = np.unique(np.asarray(cloud.xy), axis=0)
    index = {tuple(p): i for i, p in enumerate(map(tuple, xy))}
    extra = []
    segs = []
    for line in lines("footprints.geojson") + lines("roads.geojson"):
        ids = []
        for p in map(tuple, line):
            if p not in index:
                index[p] = len(xy) + len(extra)
                extra.append(p)
            ids.append(index[p])
        segs.extend([a, b] for a, b in zip(ids, ids[1:]) if a != b)
    points = np.concatenate([xy, np.asarray(extra, dtype=float).reshape(-1, 2)])
    return points, np.asarray(segs, dtype=np.int64)


def test_sample_with_footprints_and_roads_is_the_cdt_and_triangles():
    points, segs = constrained_input()
    assert len(segs) > 100 and len(points) > 18_000
    tri = tingrow.triangulate(points, constraints=segs)
    report = tingrow.check(points, tri.triangles, constraints=segs)
    assert report.is_valid(), str(report)
    # A segment through a point is split there; the flags mark at least one half-edge per
    # constraint piece.
    assert np.count_nonzero(tri.constrained) >= len(segs)
    with reference_triangle() as triangle:
        ref = triangle.triangulate({"vertices": points, "segments": segs}, "pcQ")
    assert len(ref["vertices"]) == len(points)  # no Steiner points
    assert triangle_set(tri.triangles) == triangle_set(ref["triangles"])
    # The constraints changed the TIN: the plain Delaunay triangulation of the same points
    # is rejected as a CDT with them (it ignores some constraint).
    plain = tingrow.triangulate(points)
    assert triangle_set(plain.triangles) != triangle_set(tri.triangles)
    assert tingrow.check(points, plain.triangles).is_valid()
    bad = tingrow.check(points, plain.triangles, constraints=segs)
    assert not bad.is_valid()


def test_a_flipped_constraint_edge_is_rejected():
    """Mutation check: flip one constrained edge of the CDT (a diagonal of a convex quad):
    still a triangulation, but that constraint is no longer covered by edges."""
    points, segs = constrained_input()
    tri = tingrow.triangulate(points, constraints=segs)
    t = np.asarray(tri.triangles).copy()
    he = np.asarray(tri.halfedges)
    flipped = False
    for e in np.flatnonzero(tri.constrained):
        o = he[e]
        if o < 0:
            continue
        a, b = t[e // 3, e % 3], t[e // 3, (e % 3 + 1) % 3]
        c = t[e // 3, (e % 3 + 2) % 3]
        d = t[o // 3, (o % 3 + 2) % 3]

        def orient(p, q, r):
            return (points[q, 0] - points[p, 0]) * (points[r, 1] - points[p, 1]) - (
                points[q, 1] - points[p, 1]
            ) * (points[r, 0] - points[p, 0])

        # The quad a-d-b-c is strictly convex when c, d lie on both sides of a-b (they do)
        # and a, b on both sides of c-d, with margin far above rounding.
        if orient(c, d, a) * orient(c, d, b) < -1e-6:
            t[e // 3] = (c, a, d) if orient(c, a, d) > 0 else (c, d, a)
            t[o // 3] = (d, b, c) if orient(d, b, c) > 0 else (d, c, b)
            flipped = True
            break
    assert flipped
    report = tingrow.check(points, t, constraints=segs)
    assert not report.is_valid()
    assert "constraint" in str(report).lower(), str(report)


def test_the_fixtures_are_what_the_script_makes():
    """The committed breakline files are exactly what their documented derivation makes."""
    import subprocess
    import sys
    from pathlib import Path

    script = Path(__file__).resolve().parents[1] / "scripts" / "make_delft_breaklines.py"
    run = subprocess.run([sys.executable, str(script), "--check"], capture_output=True, text=True)
    assert run.returncode == 0, run.stdout + run.stderr
