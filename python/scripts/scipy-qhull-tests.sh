#!/usr/bin/env bash
# Runs scipy's own scipy/spatial/tests/test_qhull.py (from the scipy installed in .venv) with
# scipy.spatial.Delaunay, Voronoi and ConvexHull replaced by tingrow's, N-D inputs skipped and
# the excluded tests marked strict xfail (python/tests/scipy_qhull_plugin.py has the lists and
# reasons). `make test` runs the same through python/tests/test_scipy_qhull.py. Extra
# arguments go to pytest (e.g. -k Voronoi, -rA).
set -euo pipefail
cd "$(dirname "$0")/../.."

PYTHON=${PYTHON:-.venv/bin/python}
tests=$("$PYTHON" -c 'import pathlib, scipy.spatial; print(pathlib.Path(scipy.spatial.__file__).parent / "tests" / "test_qhull.py")')
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
printf '[pytest]\nfilterwarnings = error\n' > "$work/pytest.ini"
PYTHONPATH="python/tests${PYTHONPATH:+:$PYTHONPATH}" "$PYTHON" -m pytest -p scipy_qhull_plugin \
  -c "$work/pytest.ini" --rootdir "$work" --confcutdir "$(dirname "$tests")" -p no:cacheprovider \
  -q -rxs "$tests" "$@"
