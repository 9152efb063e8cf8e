#!/usr/bin/env bash
# Runs the scipy drop-in tests against every scipy version the package supports besides the
# one pinned in requirements-dev.txt (which `make test` tests in .venv): pyproject.toml's
# `scipy>=1.15,<1.18` extra. Each version gets a throw-away venv under out/scipy-versions/
# with its own numpy, pytest and matplotlib, and the tingrow wheel installed in it; then
# python/tests/test_scipy_qhull.py runs there: scipy's own test_qhull.py of that version, with
# tingrow's classes, plus the checks of the exclusions.
#
# `make test` runs it after the main tests, with the wheel python/scripts/install.sh kept
# (out/wheel/). Usage: test-scipy-versions.sh [--wheel FILE] [--all] [SCIPY=NUMPY ...];
# without --wheel the wheel is built first; --all adds test_spatial.py and test_scipy.py (by
# hand: slower).
set -euo pipefail
cd "$(dirname "$0")/../.."

wheel=""
tests=(python/tests/test_scipy_qhull.py)
pairs=()
while [ $# -gt 0 ]; do
  case "$1" in
    --wheel) wheel=$2; shift 2 ;;
    --all) tests+=(python/tests/test_spatial.py python/tests/test_scipy.py); shift ;;
    *) pairs+=("$1"); shift ;;
  esac
done
if [ ${#pairs[@]} -eq 0 ]; then
  # The oldest and the middle supported minor versions, each with a numpy of its day.
  pairs=("1.15.3=2.2.6" "1.16.3=2.3.5")
fi
PY=${PYTHON:-python3}
if [ -z "$wheel" ]; then
  bash python/scripts/install.sh >/dev/null
  wheel=$(ls out/wheel/tingrow-*.whl)
fi
pytest_pin=$(grep '^pytest==' requirements-dev.txt)
mpl_pin=$(grep '^matplotlib==' requirements-dev.txt)
affine_pin=$(grep '^affine==' requirements-dev.txt)

status=0
for pair in "${pairs[@]}"; do
  scipy=${pair%%=*}
  numpy=${pair##*=}
  venv="out/scipy-versions/scipy-$scipy"
  [ -x "$venv/bin/python" ] || "$PY" -m venv "$venv"
  "$venv/bin/python" -m pip install -q "numpy==$numpy" "scipy==$scipy" "$pytest_pin" "$mpl_pin" "$affine_pin"
  "$venv/bin/python" -m pip install -q --force-reinstall --no-deps "$wheel"
  echo "==> scipy $scipy, numpy $numpy: ${tests[*]}"
  if ! "$venv/bin/python" -m pytest -q -p no:cacheprovider "${tests[@]}"; then
    status=1
  fi
done
exit $status
