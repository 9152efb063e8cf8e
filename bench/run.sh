#!/usr/bin/env bash
# Peer comparison benchmark (`make bench`): tingrow's production engine against CGAL, spade
# and delaunator, interleaved, in one run; writes its section of BENCHMARKS.md.
#
#   bash bench/run.sh            the full run (about 10-15 minutes on 2 cores), writes BENCHMARKS.md
#   bash bench/run.sh --quick    smoke run: small inputs, 1 repetition; writes target/bench-quick.md only
#   TINGROW_BENCH_OUT=FILE bash bench/run.sh   writes the section into FILE instead of BENCHMARKS.md
#
# Other options are passed to the harness (`tingrow-bench run --help`), e.g. --reps 9 or
# --only grid. Installs Debian's libcgal-dev (and cmake, g++) when missing; builds the CGAL
# adapter into bench/cgal/build and the harness in release mode.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
start=$(date +%s)

quick=0
for arg in "$@"; do
    case "$arg" in
        --quick) quick=1 ;;
        -h | --help)
            sed -n '2,11p' "$0"
            exit 0
            ;;
    esac
done

need_apt=()
[ -f /usr/include/CGAL/Delaunay_triangulation_2.h ] || need_apt+=(libcgal-dev)
command -v cmake >/dev/null || need_apt+=(cmake)
command -v g++ >/dev/null || need_apt+=(g++)
if [ ${#need_apt[@]} -gt 0 ]; then
    echo "bench: installing ${need_apt[*]} (Debian packages)"
    sudo_cmd=()
    [ "$(id -u)" = 0 ] || sudo_cmd=(sudo)
    "${sudo_cmd[@]}" apt-get update -qq
    DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq "${need_apt[@]}" >/dev/null
fi

echo "bench: building the CGAL adapter (bench/cgal/build)"
cmake -S bench/cgal -B bench/cgal/build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build bench/cgal/build >/dev/null
cgal=bench/cgal/build/cgal-adapter

echo "bench: building tingrow-bench (release)"
cargo build --release -q -p tingrow-bench
target="${CARGO_TARGET_DIR:-target}"
bin="$target/release/tingrow-bench"

if [ "$quick" = 1 ]; then
    out="$target/bench-quick.md"
else
    out="${TINGROW_BENCH_OUT:-BENCHMARKS.md}"
fi
export TINGROW_BENCH_COMMAND="bash bench/run.sh${*:+ $*}"
built=$(date +%s)
echo "bench: builds took $((built - start)) s; running (progress on stderr)"
"$bin" run --cgal "$cgal" --work "$target/bench-work" --write "$out" "$@" >/dev/null
end=$(date +%s)
echo "bench: done in $((end - start)) s in all; section written to $out"
