#!/usr/bin/env bash
# Python package tests (`make test-python`): builds the tingrow wheel and installs it into
# .venv (python/scripts/install.sh: pinned requirements-dev.txt, maturin), so the tests run
# against the package as shipped (native module, stubs, py.typed); then pytest over
# python/tests with warnings as errors, including the docstring and README examples; then the
# scipy drop-in tests under each other supported scipy version (test-scipy-versions.sh).
set -euo pipefail
cd "$(dirname "$0")/../.."

PYTHON=$(bash python/scripts/install.sh | tail -n 1)
"$PYTHON" -c 'import tingrow; print("==> testing tingrow", tingrow.__version__, "from", tingrow.__file__)'
"$PYTHON" -m pytest python/tests "$@"
# The scipy drop-in against the other supported scipy versions (the same wheel).
bash python/scripts/test-scipy-versions.sh --wheel "$(ls out/wheel/tingrow-*.whl)"
