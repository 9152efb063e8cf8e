#!/usr/bin/env bash
# Python peer comparison (`make bench-python`): tingrow vs scipy.spatial.Delaunay, triangle
# and startinpy on 100k / 1M / 4M uniform points and the LiDAR sample; writes the
# bench-python section of BENCHMARKS.md (python/scripts/bench.py has the method). Takes about
# ten minutes on two cores, most of it scipy and startinpy. Arguments go to `bench.py run`.
set -euo pipefail
cd "$(dirname "$0")/../.."

PYTHON=$(bash python/scripts/install.sh python/requirements-bench.txt | tail -n 1)
"$PYTHON" python/scripts/bench.py run "$@"
