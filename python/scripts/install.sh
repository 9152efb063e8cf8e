#!/usr/bin/env bash
# Builds the tingrow wheel with maturin (release) and installs it into the project venv .venv
# (created or updated from the pinned requirements-dev.txt first). Prints the venv's python on
# the last line. Used by test.sh and bench.sh.
set -euo pipefail
cd "$(dirname "$0")/../.."

PYTHON=$(bash scripts/venv.sh | tail -n 1)
VENV_BIN=$(dirname "$PYTHON")
for extra in "$@"; do
  "$PYTHON" -m pip install -q -r "$extra" >&2
done

# A `maturin develop` build leaves the native module in the source tree; never ship it.
rm -f python/tingrow/_core.*.so python/tingrow/_core.*.pyd

wheels=$(mktemp -d)
trap 'rm -rf "$wheels"' EXIT
echo "==> building the tingrow wheel (maturin, release)" >&2
"$VENV_BIN/maturin" build --release --quiet --interpreter "$PYTHON" --out "$wheels" >&2
"$PYTHON" -m pip install -q --force-reinstall --no-deps "$wheels"/tingrow-*.whl >&2
# The wheel is kept for the other test venvs (python/scripts/test-scipy-versions.sh).
mkdir -p out/wheel
rm -f out/wheel/tingrow-*.whl
cp "$wheels"/tingrow-*.whl out/wheel/
echo "$PYTHON"
