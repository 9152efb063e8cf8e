#!/usr/bin/env bash
# Constrained Delaunay benchmark (`make bench-cdt`, issue 12): tingrow against CGAL's
# Constrained_Delaunay_triangulation_2, spade's CDT and Triangle (pc) on 1M LiDAR-like points
# with a street grid and closed rings, 0 to 200k segments; writes its section of BENCHMARKS.md.
#
#   bash bench/cdt.sh                 the full run (about 15-25 minutes on 2 shared cores)
#   bash bench/cdt.sh --n 100000 --reps 1 --counts 0,100000 --write target/cdt-quick.md   smoke run
#
# Options go to `tingrow-bench cdt --help`. Installs Debian's libcgal-dev (and cmake, g++)
# when missing; builds the CGAL adapters into bench/cgal/build, the harness in release mode,
# and the Python venv (for Triangle) with python/scripts/install.sh.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
need_apt=()
[ -f /usr/include/CGAL/Constrained_Delaunay_triangulation_2.h ] || need_apt+=(libcgal-dev)
command -v cmake >/dev/null || need_apt+=(cmake)
command -v g++ >/dev/null || need_apt+=(g++)
if [ ${#need_apt[@]} -gt 0 ]; then
    echo "bench-cdt: installing ${need_apt[*]} (Debian packages)"
    sudo_cmd=()
    [ "$(id -u)" = 0 ] || sudo_cmd=(sudo)
    "${sudo_cmd[@]}" apt-get update -qq
    DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq "${need_apt[@]}" >/dev/null
fi
echo "bench-cdt: building the CGAL CDT adapter (bench/cgal/build)"
cmake -S bench/cgal -B bench/cgal/build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build bench/cgal/build --target cgal-cdt-adapter >/dev/null
echo "bench-cdt: building tingrow-bench (release) and the Python venv (Triangle)"
cargo build --release -q -p tingrow-bench
python="$(bash python/scripts/install.sh | tail -n 1)"
target="${CARGO_TARGET_DIR:-target}"
write=(--write BENCHMARKS.md)
for arg in "$@"; do [ "$arg" = --write ] && write=(); done
export TINGROW_BENCH_COMMAND="bash bench/cdt.sh${*:+ $*}"
"$target/release/tingrow-bench" cdt --cgal bench/cgal/build/cgal-cdt-adapter --python "$python" \
    --work "$target/bench-work" "${write[@]}" "$@" >/dev/null
