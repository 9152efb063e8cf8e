"""Python peer comparison: tingrow.triangulate vs scipy.spatial.Delaunay, triangle, startinpy.

Run by ``make bench-python`` (python/scripts/bench.sh). Writes its table into BENCHMARKS.md
between ``<!-- bench-python:start -->`` and ``<!-- bench-python:end -->``.

Timing: one worker process times tingrow, triangle and startinpy; scipy is timed in its own
worker started without OPENBLAS_CORETYPE / OPENBLAS_L2_SIZE (the BLAS kernel it loads is
recorded with threadpoolctl). Every timed call gets a fresh copy of the input array and the
triangles are materialised as a NumPy array inside the timed region, so the NumPy round trip
is included. Medians of several calls (fewer for slow calls).

Memory: one process per (library, input). The child loads the input, the parent reads its
RSS from /proc, resets its peak (``/proc/PID/clear_refs``), lets it run one call, then reads
its peak RSS (VmHWM): bytes a point = (peak - RSS after load) / n.
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import pathlib
import statistics
import subprocess
import sys
import time

import numpy as np

import benchkit

REPO = pathlib.Path(__file__).resolve().parents[2]
LIDAR = REPO / "data" / "lidar_delft_small" / "small_xyz.csv"
START, END = "<!-- bench-python:start -->", "<!-- bench-python:end -->"
BLAS_VARIABLES = ("OPENBLAS_CORETYPE", "OPENBLAS_L2_SIZE")

DATASETS = {
    "uniform-100k": 100_000,
    "uniform-1M": 1_000_000,
    "uniform-4M": 4_000_000,
    "lidar-delft-small": None,
}
LIBRARIES = ["tingrow", "tingrow-all-cores", "scipy", "triangle", "startinpy"]
STARTINPY_MAX = 1_000_000


def load(dataset):
    """The (n, 3) points of a dataset (z = 0 for the uniform sets)."""
    n = DATASETS[dataset]
    if n is None:
        assert LIDAR.is_file(), f"missing fixture {LIDAR}"
        return np.loadtxt(LIDAR, delimiter=",", skiprows=1)
    xy = np.random.default_rng(20161).random((n, 2))
    return np.c_[xy, np.zeros(n)]


def runner(library):
    """A function(points (n, 3), fresh) -> triangles array, materialised."""
    if library in ("tingrow", "tingrow-all-cores"):
        import tingrow

        threads = 0 if library == "tingrow-all-cores" else 1
        return lambda p: tingrow.triangulate(p[:, :2], threads=threads).triangles
    if library == "scipy":
        import scipy.spatial

        return lambda p: np.asarray(scipy.spatial.Delaunay(p[:, :2]).simplices)
    if library == "triangle":
        import triangle

        return lambda p: np.asarray(triangle.triangulate({"vertices": p[:, :2]})["triangles"])
    if library == "startinpy":
        import startinpy

        def run(p):
            dt = startinpy.DT()
            dt.insert(p)
            return np.asarray(dt.triangles)

        return run
    raise ValueError(library)


def applicable(library, dataset):
    n = DATASETS[dataset]
    return not (library == "startinpy" and n is not None and n > STARTINPY_MAX)


# --- workers --------------------------------------------------------------------------------


def worker_time(libraries, dataset, budget):
    base = load(dataset)
    out = {}
    for library in libraries:
        run = runner(library)
        run(base[:1000].copy())  # import and warm-up outside the timing
        times, triangles = [], 0
        while True:
            fresh = base.copy()
            start = time.perf_counter()
            tri = run(fresh)
            times.append(time.perf_counter() - start)
            triangles = int(len(tri))
            del tri, fresh
            first = times[0]
            wanted = 5 if first < 2 else 3 if first < budget else 1
            if len(times) >= wanted:
                break
        out[library] = {"times": times, "median": statistics.median(times), "triangles": triangles}
    if "scipy" in libraries:
        out["scipy"]["blas"] = blas_info()
    print(json.dumps(out))


def blas_info():
    from threadpoolctl import threadpool_info

    import scipy.linalg  # noqa: F401  (loads scipy's BLAS)

    found = [
        {k: i.get(k) for k in ("internal_api", "version", "architecture", "num_threads", "filepath")}
        for i in threadpool_info()
        if i.get("user_api") == "blas"
    ]
    return found


def worker_memory(library, dataset):
    """Child side of a memory measurement: load, wait, run once, wait (see the module doc)."""
    base = load(dataset)
    run = runner(library)
    run(base[:1000].copy())
    fresh = base.copy()
    print("loaded", flush=True)
    sys.stdin.readline()
    tri = run(fresh)
    print("done", len(tri), flush=True)
    sys.stdin.readline()


def measure_memory(library, dataset, env):
    _, extra = benchkit.run_worker([sys.executable, __file__, "memory-worker", library, dataset], env, 600)
    n = len(load(dataset)) if DATASETS[dataset] is None else DATASETS[dataset]
    return extra / n


def environments():
    plain = dict(os.environ)
    scipy_env = {k: v for k, v in os.environ.items() if k not in BLAS_VARIABLES}
    return plain, scipy_env


def time_in_worker(libraries, dataset, env, budget):
    out = subprocess.run(
        [sys.executable, __file__, "time-worker", dataset, str(budget), *libraries],
        env=env,
        check=True,
        capture_output=True,
        text=True,
    )
    return json.loads(out.stdout.strip().splitlines()[-1])


def versions():
    return benchkit.versions(["tingrow", "numpy", "scipy", "triangle", "startinpy"])


def table(results, memory, blas, args):
    v = versions()
    lines = [
        START,
        "## Python peers (`make bench-python`)",
        "",
        f"Measured {datetime.date.today().isoformat()} on {benchkit.machine()}; the machine is shared "
        "and noisy, so read ratios, not absolute times.",
        f"Versions: tingrow {v['tingrow']}, numpy {v['numpy']}, scipy {v['scipy']}, "
        f"triangle {v['triangle']}, startinpy {v['startinpy']}.",
        "",
        "Seconds per call, median; a fresh copy of the input for every call; the NumPy round "
        "trip is included (input conversion and the triangles as a NumPy array). "
        "`tingrow` is the default call (one thread, like every peer here); `tingrow-all-cores` "
        "passes `threads=0`. Ratio = time / tingrow's time. Memory = peak RSS during "
        "one call minus RSS after the input was loaded, per input point, measured from outside "
        "a separate process per cell. startinpy is run up to 1M points only, with its default snap tolerance (0.001), which merges many of the unit-square uniform points (see its triangle counts). LiDAR: "
        "`data/lidar_delft_small/small_xyz.csv` (39,233 points).",
        "",
        "| input | library | seconds (median) | calls | ratio | triangles | bytes/point |",
        "|---|---|---|---|---|---|---|",
    ]
    for dataset in results:
        ours = results[dataset].get("tingrow", {}).get("median")
        for library in LIBRARIES:
            r = results[dataset].get(library)
            if r is None:
                continue
            ratio = "1.0×" if library == "tingrow" else f"{r['median'] / ours:.1f}×" if ours else "–"
            mem = memory.get(dataset, {}).get(library)
            mem_text = f"{mem:.0f}" if mem is not None else "–"
            lines.append(
                f"| {dataset} | {library} | {r['median']:.3f} | {len(r['times'])} | {ratio} "
                f"| {r['triangles']:,} | {mem_text} |"
            )
    lines += [
        "",
        "scipy ran without " + " / ".join(BLAS_VARIABLES) + " in its environment; "
        "its BLAS (threadpoolctl): "
        + "; ".join(
            f"{b.get('internal_api')} {b.get('version')} kernel {b.get('architecture')}, "
            f"{b.get('num_threads')} threads"
            for b in blas
        )
        + ".",
        "",
        f"Command: `make bench-python` (python/scripts/bench.sh; {args}).",
        END,
    ]
    return "\n".join(lines) + "\n"


def write_section(section, path):
    benchkit.write_section(section, path, START, END)


def main_run(args):
    plain, scipy_env = environments()
    datasets = args.datasets or list(DATASETS)
    results, memory, blas = {}, {}, []
    for dataset in datasets:
        ours = [lib for lib in LIBRARIES if lib != "scipy" and applicable(lib, dataset)]
        print(f"timing {dataset}: {', '.join(ours)} ...", flush=True)
        results[dataset] = time_in_worker(ours, dataset, plain, args.budget)
        print(f"timing {dataset}: scipy (without {', '.join(BLAS_VARIABLES)}) ...", flush=True)
        scipy_result = time_in_worker(["scipy"], dataset, scipy_env, args.budget)["scipy"]
        blas = scipy_result.pop("blas")
        results[dataset]["scipy"] = scipy_result
        for library, r in results[dataset].items():
            print(f"  {library:18s} {r['median']:8.3f} s  ({len(r['times'])} calls)", flush=True)
        if not args.no_memory:
            memory[dataset] = {}
            for library in LIBRARIES:
                if applicable(library, dataset):
                    env = scipy_env if library == "scipy" else plain
                    memory[dataset][library] = measure_memory(library, dataset, env)
                    print(f"  memory {library:11s} {memory[dataset][library]:8.0f} B/point", flush=True)
    section = table(results, memory, blas, f"budget {args.budget} s")
    if args.write:
        write_section(section, REPO / "BENCHMARKS.md")
        print(f"wrote the bench-python section of {REPO / 'BENCHMARKS.md'}")
    (REPO / "out").mkdir(exist_ok=True)
    (REPO / "out" / "bench-python.json").write_text(json.dumps({"results": results, "memory": memory, "blas": blas}, indent=1))
    print(section)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", required=True)
    run = sub.add_parser("run", help="run the comparison and write BENCHMARKS.md")
    run.add_argument("--datasets", nargs="*", choices=list(DATASETS))
    run.add_argument("--budget", type=float, default=20.0, help="calls slower than this are run once")
    run.add_argument("--no-memory", action="store_true")
    run.add_argument("--no-write", dest="write", action="store_false")
    tw = sub.add_parser("time-worker")
    tw.add_argument("dataset")
    tw.add_argument("budget", type=float)
    tw.add_argument("libraries", nargs="+")
    mw = sub.add_parser("memory-worker")
    mw.add_argument("library")
    mw.add_argument("dataset")
    args = parser.parse_args()
    if args.command == "run":
        main_run(args)
    elif args.command == "time-worker":
        worker_time(args.libraries, args.dataset, args.budget)
    else:
        worker_memory(args.library, args.dataset)


if __name__ == "__main__":
    main()
