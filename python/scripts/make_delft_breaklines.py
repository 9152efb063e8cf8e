"""Makes the breakline fixtures of the bundled LiDAR sample from its own classes (issue 12).

Writes ``data/lidar_delft_small/footprints.geojson`` (building footprints, 2-D Polygons) and
``data/lidar_delft_small/roads.geojson`` (a road-network-like set of 2-D LineStrings); the
derivation is deterministic (tingrow's triangulation, shapely/GEOS pinned in
requirements-dev.txt) and documented in data/README.md:

1. Footprints: the Delaunay triangulation of the distinct (x, y) of the class-6 (building)
   points; the triangles whose longest edge is at most ``MAX_EDGE`` m; their union (shapely),
   its parts of at least ``MIN_AREA`` m², each simplified (Douglas-Peucker, ``SIMPLIFY`` m,
   topology kept). Simplification keeps a subset of the vertices, so every footprint vertex
   is a building point of the sample.
2. Roads: the lines x = 85700 + 10 i and y = 447200 + 10 j (RD New metres), a vertex every
   metre (so crossing lines share their crossing vertex), keeping each 1 m step that lies in
   the convex hull of the ground (class 2) points shrunk by 0.5 m and at least ``CLEARANCE`` m
   from every footprint; consecutive kept steps form one LineString. No two lines cross
   anywhere but at a shared vertex, and no road meets a footprint.

Usage: ``.venv/bin/python python/scripts/make_delft_breaklines.py [--check]`` (``--check``
only compares with the committed files).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import laspy
import numpy as np
import shapely
from shapely.geometry import LineString, MultiPoint, Polygon, mapping

import tingrow

ROOT = Path(__file__).resolve().parents[2]
SAMPLE = ROOT / "data" / "lidar_delft_small" / "small.laz"
OUT = ROOT / "data" / "lidar_delft_small"
MAX_EDGE = 1.0
MIN_AREA = 10.0
SIMPLIFY = 0.25
CLEARANCE = 1.0
CRS = {"type": "name", "properties": {"name": "urn:ogc:def:crs:EPSG::28992"}}


def footprints(las) -> list[Polygon]:
    xy = np.column_stack([np.asarray(las.x), np.asarray(las.y)])[np.asarray(las.classification) == 6]
    xy = np.unique(xy, axis=0)
    tri = tingrow.triangulate(xy)
    t = np.asarray(tri.triangles)
    p = xy[t]
    edges = np.stack(
        [
            np.hypot(*(p[:, 1] - p[:, 0]).T),
            np.hypot(*(p[:, 2] - p[:, 1]).T),
            np.hypot(*(p[:, 0] - p[:, 2]).T),
        ]
    )
    short = p[edges.max(axis=0) <= MAX_EDGE]
    region = shapely.union_all([Polygon(tri) for tri in short])
    parts = list(getattr(region, "geoms", [region]))
    keep = [g for g in parts if g.area >= MIN_AREA]
    simple = [g.simplify(SIMPLIFY, preserve_topology=True) for g in keep]
    # A fixed order: by the lower-left corner of the bounding box.
    return sorted(simple, key=lambda g: (round(g.bounds[0], 3), round(g.bounds[1], 3)))


def roads(las, feet: list[Polygon]) -> list[LineString]:
    ground = np.column_stack([np.asarray(las.x), np.asarray(las.y)])[
        np.asarray(las.classification) == 2
    ]
    area = MultiPoint(ground).convex_hull.buffer(-0.5)
    blocked = shapely.union_all([f.buffer(CLEARANCE) for f in feet])
    x0, y0, x1, y1 = area.bounds
    lines = []
    for horizontal in (True, False):
        lo, hi = (x0, x1) if horizontal else (y0, y1)
        across = (y0, y1) if horizontal else (x0, x1)
        base = 447200 if horizontal else 85700
        for c in range(base, int(across[1]) + 1, 10):
            if c < across[0]:
                continue
            run: list[tuple[float, float]] = []
            for s in range(int(np.floor(lo)), int(np.ceil(hi)) + 1):
                a = (float(s), float(c)) if horizontal else (float(c), float(s))
                b = (float(s + 1), float(c)) if horizontal else (float(c), float(s + 1))
                step = LineString([a, b])
                if area.covers(step) and not blocked.intersects(step):
                    if not run:
                        run.append(a)
                    run.append(b)
                else:
                    if len(run) >= 2:
                        lines.append(LineString(run))
                    run = []
            if len(run) >= 2:
                lines.append(LineString(run))
    return lines


def collection(geoms, kind: str) -> str:
    feats = [
        {
            "type": "Feature",
            "properties": {"kind": kind, "id": i},
            "geometry": mapping(g),
        }
        for i, g in enumerate(geoms)
    ]
    doc = {"type": "FeatureCollection", "crs": CRS, "features": feats}
    return json.dumps(doc, separators=(",", ":")) + "\n"


def main() -> int:
    las = laspy.read(SAMPLE)
    feet = footprints(las)
    road = roads(las, feet)
    files = {
        OUT / "footprints.geojson": collection(feet, "building"),
        OUT / "roads.geojson": collection(road, "road"),
    }
    if "--check" in sys.argv[1:]:
        stale = [p.name for p, text in files.items() if not p.exists() or p.read_text() != text]
        if stale:
            print(f"stale: {', '.join(stale)}")
            return 1
        return 0
    for path, text in files.items():
        path.write_text(text)
    nv = sum(len(f.exterior.coords) - 1 + sum(len(r.coords) - 1 for r in f.interiors) for f in feet)
    print(f"{len(feet)} footprints ({nv} vertices), {len(road)} road lines "
          f"({sum(len(r.coords) for r in road)} vertices)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
