"""DEM and interpolation benchmark (issue 10): `tingrow dem` against `tingrow triangulate`,
GDAL's `gdal_grid -a linear`, startinpy's interpolation given its own TIN, and scipy's
LinearNDInterpolator given the same Delaunay. One thread everywhere. Prints a Markdown
section for BENCHMARKS.md.

    .venv/bin/python python/scripts/bench_dem.py [--repeats 3] [--skip-gdal] [--skip-scipy]

Needs the release CLI (target/release/tingrow), the tingrow wheel in the venv, and
Debian's gdal-bin (`apt-get install -y gdal-bin`) for gdal_grid.
"""

from __future__ import annotations

import argparse
import os
import platform
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[2]
SAMPLE_CELLS = 100_000
GDAL_TIMEOUT = 300
TINGROW = REPO / "target" / "release" / "tingrow"
SAMPLE = REPO / "data" / "lidar_delft_small" / "small.laz"


def run(cmd, env=None):
    """Wall seconds and peak RSS (bytes) of a child process."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    t = time.perf_counter()
    # A fresh process per run so that ru_maxrss of the child is its own: run through
    # /usr/bin/time would add a dependency; instead each measured run is the largest child.
    p = subprocess.run(cmd, capture_output=True, text=True, env=env)
    seconds = time.perf_counter() - t
    if p.returncode != 0:
        raise SystemExit(f"{' '.join(map(str, cmd))} failed: {p.stderr}")
    after = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    return seconds, max(after, before) * 1024


def peak_rss(cmd):
    """Peak RSS in bytes of one run of `cmd`, from GNU time's %M when present, else None."""
    gnu_time = shutil.which("time") or "/usr/bin/time"
    if not os.path.exists(gnu_time):
        return None
    p = subprocess.run([gnu_time, "-f", "%M", *map(str, cmd)], capture_output=True, text=True)
    try:
        return int(p.stderr.strip().splitlines()[-1]) * 1024
    except (ValueError, IndexError):
        return None


def median_times(cmds, repeats):
    """Interleaved runs of several commands; the median wall time of each."""
    times = {k: [] for k in cmds}
    for _ in range(repeats):
        for k, cmd in cmds.items():
            times[k].append(run(cmd)[0])
    return {k: statistics.median(v) for k, v in times.items()}


_printed = 0


def flush(lines):
    """Prints the lines not printed yet (so a long run shows its results as it goes)."""
    global _printed
    print("\n".join(lines[_printed:]), flush=True)
    _printed = len(lines)


def cell_centres(xmin, ymax, w, h, r):
    cols, rows = np.meshgrid(np.arange(w), np.arange(h))
    return np.column_stack([(xmin + (cols + 0.5) * r).ravel(), (ymax - (rows + 0.5) * r).ravel()])


def bench_input(name, laz, resolution, repeats, tmp, skip_gdal, lines):
    import rasterio

    import tingrow

    slug = "".join(c if c.isalnum() else "_" for c in name)
    dem = tmp / f"{slug}.tif"
    ply = tmp / f"{slug}.ply"
    cmds = {
        "dem linear": [TINGROW, "dem", laz, "--resolution", resolution, "--threads", "1", "-q", "-o", dem],
        "dem natural": [TINGROW, "dem", laz, "--resolution", resolution, "--method", "natural", "--threads", "1", "-q", "-o", tmp / f"{slug}-nn.tif"],
        "triangulate -o x.ply": [TINGROW, "triangulate", laz, "--threads", "1", "-q", "-o", ply],
    }
    t = median_times(cmds, repeats)
    rss_dem = peak_rss(cmds["dem linear"])
    rss_tri = peak_rss(cmds["triangulate -o x.ply"])
    with rasterio.open(dem) as ds:
        w, h, tr = ds.width, ds.height, ds.transform
        ours = ds.read(1)
    cloud = tingrow.read_points(laz)
    n = len(cloud)
    lines.append(f"\n**{name}**: {n:,} points, {w} × {h} = {w * h:,} cells of {resolution} m, one thread, median of {repeats} interleaved runs.\n")
    lines.append("| run | seconds | vs `triangulate -o x.ply` |")
    lines.append("|---|---:|---:|")
    for k in cmds:
        lines.append(f"| `tingrow {k}` | {t[k]:.3f} | {t[k] / t['triangulate -o x.ply']:.2f}× |")
    if rss_dem and rss_tri:
        lines.append(f"\nPeak RSS: `dem` {rss_dem / 1e6:.1f} MB, `triangulate -o x.ply` {rss_tri / 1e6:.1f} MB (difference {(rss_dem - rss_tri) / 1e6:+.1f} MB, {(rss_dem - rss_tri) / n:+.1f} B a point).")

    # Interpolation alone, in Python, on the same TIN: tingrow vs startinpy (own TIN) vs gdal_grid.
    q = cell_centres(tr.c, tr.f, w, h, tr.a)
    tin = tingrow.triangulate(cloud.xyz)
    rows = []
    for method in ["linear", "natural"]:
        s = time.perf_counter()
        tin.interpolate(q, method=method)
        rows.append((f"tingrow `interpolate` {method}", time.perf_counter() - s))
    sys.modules.pop("startinpy", None)
    import importlib.metadata

    import startinpy

    sv = importlib.metadata.version("startinpy")
    # startinpy answers one query at a time: it is timed on at most SAMPLE_CELLS cell centres
    # (every k-th) and reported per cell and scaled to all cells.
    k = max(1, len(q) // SAMPLE_CELLS)
    qs = q[::k]

    s = time.perf_counter()
    dt = startinpy.DT()
    dt.snap_tolerance = 1e-6
    dt.insert(cloud.xyz)
    build = time.perf_counter() - s
    for method in ["TIN", "NNI"]:
        s = time.perf_counter()
        dt.interpolate({"method": method}, qs)
        per = (time.perf_counter() - s) / len(qs)
        rows.append((f"startinpy {sv} `{method}` (its TIN built in {build:.2f} s, apart; timed on {len(qs):,} cells, scaled)", per * len(q)))
    if not skip_gdal and shutil.which("gdal_grid"):
        csv = tmp / f"{slug}.csv"
        np.savetxt(csv, cloud.xyz, delimiter=",", header="x,y,z", comments="", fmt="%.3f")
        out = tmp / f"{slug}-gdal.tif"
        # GDAL 3.6's gdal_grid has no -oo: a VRT makes points of the CSV's x, y, z columns.
        vrt = tmp / f"{slug}.vrt"
        vrt.write_text(
            f'<OGRVRTDataSource><OGRVRTLayer name="{slug}"><SrcDataSource>{csv}</SrcDataSource>'
            '<GeometryType>wkbPoint25D</GeometryType>'
            '<GeometryField encoding="PointFromColumns" x="x" y="y" z="z"/></OGRVRTLayer></OGRVRTDataSource>'
        )
        cmd = ["gdal_grid", "-q", "-a", "linear", "-txe", tr.c, tr.c + w * tr.a, "-tye", tr.f, tr.f + h * tr.e,
               "-outsize", w, h, "-ot", "Float32", vrt, out]
        env = dict(os.environ, GDAL_NUM_THREADS="1")
        try:
            s = time.perf_counter()
            subprocess.run(list(map(str, cmd)), env=env, check=True, timeout=GDAL_TIMEOUT, capture_output=True)
            seconds = time.perf_counter() - s
        except subprocess.TimeoutExpired:
            seconds = None
        version = subprocess.run(["gdal_grid", "--version"], capture_output=True, text=True).stdout.strip()
        if seconds is None:
            rows.append((f"`gdal_grid -a linear` ({version}), end to end from CSV: stopped after {GDAL_TIMEOUT} s", float(GDAL_TIMEOUT)))
        else:
            rows.append((f"`gdal_grid -a linear` ({version}), end to end from CSV", seconds))
            with rasterio.open(out) as ds:
                g = ds.read(1)
            both = (ours != -9999) & np.isfinite(g) & (g != 0)
            lines.append(f"\ngdal_grid and `tingrow dem` agree on {both.sum():,} cells to {np.abs(g[both] - ours[both]).max():.2e} m at most.")
    lines.append("\n| interpolation of every cell centre, one thread | seconds | tingrow linear is |")
    lines.append("|---|---:|---:|")
    base = rows[0][1]
    for k, v in rows:
        lines.append(f"| {k} | {v:.3f} | {v / base:.1f}× faster |")
    flush(lines)
    lines.append(f"\n`tingrow dem --method natural` end to end is {t['dem natural']:.3f} s.")


def bench_scipy(lines, sample=20_000, rounds=3):
    """1M random queries inside the hull of 1M uniform points, one thread, the same
    `tingrow.Delaunay` for both. scipy's walk starts each query at the previous query's
    simplex, so random queries cost it a long walk each: it is timed on `sample` of the same
    queries (i.i.d., so the cost a query is stationary) and scaled; its first call, which also
    does the Delaunay object's one-time work, is reported apart. CPU seconds, median of
    `rounds` interleaved rounds."""
    from scipy.interpolate import LinearNDInterpolator

    import tingrow

    rng = np.random.default_rng(1)
    pts = rng.random((1_000_000, 2))
    z = np.sin(pts[:, 0] * 7) + pts[:, 1]
    d = tingrow.Delaunay(pts, z=z)
    q = rng.random((1_000_000, 2)) * 0.98 + 0.01
    s = time.process_time()
    LinearNDInterpolator(d, z)(q[:1000])
    t_first = time.process_time() - s
    ours_t, theirs_t, agree = [], [], 0.0
    for _ in range(rounds):
        s = time.process_time()
        ours = d.triangulation.interpolate(q)
        ours_t.append(time.process_time() - s)
        f = LinearNDInterpolator(d, z)
        s = time.process_time()
        theirs = f(q[:sample])
        theirs_t.append((time.process_time() - s) * len(q) / sample)
        agree = max(agree, float(np.abs(ours[:sample] - theirs).max()))
    t_ours, t_scipy = float(np.median(ours_t)), float(np.median(theirs_t))
    import scipy

    lines.append(
        f"\n**1M random queries** inside the hull of 1M uniform points, one thread, the same "
        f"`tingrow.Delaunay` (CPU seconds, median of {rounds} interleaved rounds): "
        f"`tri.triangulation.interpolate(q)` {t_ours:.3f} s (the locator's grid built in the call); "
        f"scipy {scipy.__version__} `LinearNDInterpolator(d, z)(q)` {t_scipy:.1f} s, timed on "
        f"{sample:,} of the queries and scaled (its walk starts at the previous query's simplex, "
        f"a long walk for each random query), after a first call on 1,000 queries that took "
        f"{t_first:.1f} s: tingrow **{t_scipy / t_ours:.0f}×** faster; values agree to {agree:.1e}."
    )


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--skip-gdal", action="store_true")
    ap.add_argument("--skip-scipy", action="store_true", help="leave out the 1M random queries against scipy")
    ap.add_argument("--write", action="store_true", help="replace the bench-dem section of BENCHMARKS.md")
    args = ap.parse_args()
    lines = ["## DEM and interpolation (issue 10)", ""]
    lines.append(f"Machine: {platform.machine()}, {os.cpu_count()} cores (shared), {platform.platform()}; command: `.venv/bin/python python/scripts/bench_dem.py --repeats {args.repeats}{' --skip-scipy' if args.skip_scipy else ''}`.")
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        bench_input("Delft sample (data/lidar_delft_small)", SAMPLE, "0.5", args.repeats, tmp, args.skip_gdal, lines)
        tile = tmp / "tile.laz"
        subprocess.run([TINGROW, "generate", "-o", tile, "--n", "1000000", "-q"], check=True)
        bench_input("LiDAR-like tile (tingrow generate, 1M)", tile, "0.5", args.repeats, tmp, args.skip_gdal, lines)
    if not args.skip_scipy:
        bench_scipy(lines)
    flush(lines)
    text = "\n".join(lines)
    if args.write:
        path = REPO / "BENCHMARKS.md"
        old = path.read_text()
        start, end = "<!-- bench-dem:start -->", "<!-- bench-dem:end -->"
        block = f"{start}\n{text}\n{end}"
        if start in old:
            old = old[: old.index(start)] + block + old[old.index(end) + len(end):]
        else:
            old = old.rstrip("\n") + "\n\n" + block + "\n"
        path.write_text(old)


if __name__ == "__main__":
    main()
