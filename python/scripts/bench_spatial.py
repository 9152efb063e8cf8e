"""tingrow.Voronoi and tingrow.ConvexHull against scipy.spatial's (Qhull), one thread.

Run by ``make bench-spatial``. Writes its table into BENCHMARKS.md between
``<!-- bench-spatial:start -->`` and ``<!-- bench-spatial:end -->``.

Each measurement is its own process, and the runs of the four (class, library) pairs are
interleaved, repetition by repetition, so that a busy moment of the shared machine hits all of
them alike; the table gives medians. The child loads the points (a fresh copy), says so; the
parent reads its RSS, resets its peak (``/proc/PID/clear_refs``), lets it construct the object
once (timed inside the child: the whole constructor, Python lists of ``regions`` and
``ridge_vertices`` included), then reads its peak RSS (VmHWM): bytes a point = (peak - RSS
after load) / n, everything the object holds included.
"""

from __future__ import annotations

import argparse
import datetime
import os
import pathlib
import statistics
import sys
import time

import numpy as np

import benchkit

REPO = pathlib.Path(__file__).resolve().parents[2]
START, END = "<!-- bench-spatial:start -->", "<!-- bench-spatial:end -->"
CASES = [("Voronoi", "tingrow"), ("Voronoi", "scipy"), ("ConvexHull", "tingrow"), ("ConvexHull", "scipy")]


def points(n):
    return np.random.default_rng(20161).random((n, 2))


def constructor(cls, library):
    if library == "tingrow":
        import tingrow

        return getattr(tingrow, cls)
    import scipy.spatial

    return getattr(scipy.spatial, cls)


def worker(cls, library, n):
    make = constructor(cls, library)
    make(points(1000))  # imports and first-call costs outside the measurement
    p = points(n)
    print("loaded", flush=True)
    sys.stdin.readline()
    t0, c0 = time.perf_counter(), time.process_time()
    obj = make(p)
    t1, c1 = time.perf_counter(), time.process_time()
    if cls == "Voronoi":  # scipy's lists: tingrow makes them on first use, scipy in __init__
        len(obj.regions) + len(obj.ridge_vertices)
    t2, c2 = time.perf_counter(), time.process_time()
    size = len(obj.vertices)
    print(f"done {t1 - t0!r} {t2 - t0!r} {size} {c1 - c0!r} {c2 - c0!r}", flush=True)
    sys.stdin.readline()


def measure(cls, library, n):
    env = dict(os.environ, OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1")
    done, extra = benchkit.run_worker([sys.executable, __file__, "worker", cls, library, str(n)], env, 900)
    _, seconds, total, size, cpu, cpu_total = done.split()
    return float(seconds), extra / n, int(size), float(total), float(cpu), float(cpu_total)


def versions():
    return benchkit.versions(("tingrow", "numpy", "scipy"))


def run(args):
    load_start = os.getloadavg()
    results = {case: [] for case in CASES}
    for rep in range(args.repeat):
        for case in CASES:
            if args.only and case[0] != args.only:
                continue
            results[case].append(measure(*case, args.points))
            s, b, k, total, cpu, cpu_total = results[case][-1]
            print(f"rep {rep}: {case[0]:10s} {case[1]:8s} {s:8.3f} s {total:8.3f} s (CPU {cpu:.3f} s {cpu_total:.3f} s) {b:7.1f} B/pt ({k} vertices)", file=sys.stderr)
    load_end = os.getloadavg()
    paired = [b[0] / a[0] for a, b in zip(results[("Voronoi", "tingrow")], results[("Voronoi", "scipy")])]
    med = {
        c: (
            statistics.median(r[0] for r in v),
            statistics.median(r[1] for r in v),
            v,
            statistics.median(r[3] for r in v),
            statistics.median(r[4] for r in v),
            statistics.median(r[5] for r in v),
        )
        for c, v in results.items()
    }
    ver = versions()
    lines = [
        f"Measured {datetime.date.today().isoformat()} by `make bench-spatial` "
        f"(`python/scripts/bench_spatial.py run --points {args.points} --repeat {args.repeat}`) on "
        f"{benchkit.machine()}; tingrow {ver['tingrow']}, scipy {ver['scipy']}, numpy {ver['numpy']}. "
        f"{args.points:,} uniform random points (seed 20161), one thread (tingrow's default; "
        "Qhull has no other). Each number is the median of "
        f"{args.repeat} runs, each in its own process, the four kinds interleaved; the machine "
        "is shared with other work: load average "
        + " ".join(f"{x:.1f}" for x in load_start)
        + " at the start, "
        + " ".join(f"{x:.1f}" for x in load_end)
        + " at the end (1, 5, 15 min; 2 cores), so read the ratios of runs made side by side, "
        "not the seconds. Voronoi constructor, scipy ÷ tingrow per repetition: "
        + ", ".join(f"{r:.1f}×" for r in paired)
        + ". The CPU columns are each process's own CPU time (`time.process_time`, one thread), "
        "which waiting for a shared core does not inflate.",
        "",
        "| class | what is timed | tingrow s | scipy s | scipy ÷ tingrow | tingrow CPU s | scipy CPU s | scipy ÷ tingrow, CPU | tingrow B/pt | scipy B/pt |",
        "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for cls in ("Voronoi", "ConvexHull"):
        t, s = med[(cls, "tingrow")], med[(cls, "scipy")]
        what = "constructor" if cls == "Voronoi" else "constructor (everything)"
        lines.append(
            f"| {cls} | {what} | {t[0]:.3f} | {s[0]:.3f} | **{s[0] / t[0]:.1f}×** | {t[4]:.3f} | {s[4]:.3f} | "
            f"**{s[4] / t[4]:.1f}×** | {t[1]:.0f} | {s[1]:.0f} |"
        )
        if cls == "Voronoi":
            lines.append(
                f"| Voronoi | constructor + `regions` + `ridge_vertices` | {t[3]:.3f} | {s[3]:.3f} | "
                f"**{s[3] / t[3]:.1f}×** | {t[5]:.3f} | {s[5]:.3f} | **{s[5] / t[5]:.1f}×** | (same) | (same) |"
            )
    lines += [
        "",
        "The constructor is everything up to a finished object: input conversion, the exact "
        "triangulation (or hull), the exact dual with its NumPy arrays. scipy's API has two "
        "more fields that are Python lists of lists, `regions` and `ridge_vertices` (4 million "
        "small lists at 1M points); scipy makes them in its constructor, tingrow on first use, "
        "so the second Voronoi row times the constructor and reading both. Memory is the peak "
        "beyond the loaded input, per input point, after both lists exist, what the object "
        "holds included. Constructor, single runs (seconds): "
        + "; ".join(
            f"{c[0]} {c[1]} " + ", ".join(f"{r[0]:.3f}" for r in med[c][2]) for c in CASES
        )
        + ".",
    ]
    section = "\n".join(lines)
    print(section)
    if args.write:
        benchkit.write_section(START + "\n" + section + "\n" + END, REPO / "BENCHMARKS.md", START, END)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run")
    r.add_argument("--points", type=int, default=1_000_000)
    r.add_argument("--repeat", type=int, default=5)
    r.add_argument("--no-write", dest="write", action="store_false")
    r.add_argument("--only", choices=["Voronoi", "ConvexHull"], help="measure one class (prints, never writes)")
    w = sub.add_parser("worker")
    w.add_argument("cls")
    w.add_argument("library")
    w.add_argument("n", type=int)
    args = parser.parse_args()
    if args.command == "worker":
        worker(args.cls, args.library, args.n)
    else:
        run(args)


if __name__ == "__main__":
    main()
