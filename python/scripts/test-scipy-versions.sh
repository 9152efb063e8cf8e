#!/usr/bin/env bash
# Runs the scipy drop-in tests (python/tests/test_scipy.py, test_spatial.py and
# test_scipy_qhull.py, which runs that scipy's own test_qhull.py) against other scipy versions, each
# in a throw-away venv under out/scipy-versions/ (not part of `make test`; run by hand when the
# supported range in pyproject.toml changes). Usage: test-scipy-versions.sh [SCIPY=NUMPY ...]
set -euo pipefail
cd "$(dirname "$0")/../.."

pairs=("$@")
if [ ${#pairs[@]} -eq 0 ]; then
  pairs=("1.15.3=2.2.6" "1.17.1=2.4.6")
fi
PY=${PYTHON:-python3}
wheels=$(mktemp -d)
trap 'rm -rf "$wheels"' EXIT
bash scripts/venv.sh >/dev/null
rm -f python/tingrow/_core.*.so
.venv/bin/maturin build --release --quiet --interpreter "$PY" --out "$wheels" >&2

status=0
for pair in "${pairs[@]}"; do
  scipy=${pair%%=*}
  numpy=${pair##*=}
  venv="out/scipy-versions/scipy-$scipy"
  [ -x "$venv/bin/python" ] || "$PY" -m venv "$venv"
  "$venv/bin/python" -m pip install -q "numpy==$numpy" "scipy==$scipy" pytest==9.2.0 matplotlib
  "$venv/bin/python" -m pip install -q --force-reinstall --no-deps "$wheels"/tingrow-*.whl
  echo "==> scipy $scipy, numpy $numpy"
  if ! "$venv/bin/python" -m pytest -q -p no:cacheprovider python/tests/test_scipy.py \
    python/tests/test_spatial.py python/tests/test_scipy_qhull.py; then
    status=1
  fi
done
exit $status
