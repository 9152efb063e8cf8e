#!/usr/bin/env bash
# Scale benchmark (`make bench-scale`, issue 5): the multi-core speed-up on 4M uniform points
# (one process, interleaved runs, the serial parts measured, a model for 16 and 64 cores) and
# 100M-point runs (uniform and LiDAR-like) with peak memory measured from outside, ns/point
# against 1M in the same run, and the exact validator; writes its section of BENCHMARKS.md.
#
#   bash bench/scale.sh            the full run (about 25-40 minutes on 2 cores, up to ~20 GiB
#                                  of memory while validating 100M points), writes BENCHMARKS.md
#   bash bench/scale.sh --quick    smoke run: small sizes, few repetitions (a minute or two);
#                                  writes target/bench-scale-quick.md only
#   TINGROW_BENCH_OUT=FILE bash bench/scale.sh   writes the section into FILE instead
#
# Other options are passed to the harness (`tingrow-bench scale --help`), e.g. --reps 9.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
start=$(date +%s)

quick=0
for arg in "$@"; do
    case "$arg" in
        --quick) quick=1 ;;
        -h | --help)
            sed -n '2,14p' "$0"
            exit 0
            ;;
    esac
done

echo "bench-scale: building tingrow-bench (release)"
cargo build --release -q -p tingrow-bench
target="${CARGO_TARGET_DIR:-target}"
bin="$target/release/tingrow-bench"

if [ "$quick" = 1 ]; then
    out="$target/bench-scale-quick.md"
else
    out="${TINGROW_BENCH_OUT:-BENCHMARKS.md}"
fi
export TINGROW_BENCH_COMMAND="bash bench/scale.sh${*:+ $*}"
built=$(date +%s)
echo "bench-scale: build took $((built - start)) s; running (progress on stderr)"
"$bin" scale --write "$out" "$@" >/dev/null
end=$(date +%s)
echo "bench-scale: done in $((end - start)) s in all; section written to $out"
