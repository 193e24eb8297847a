#!/usr/bin/env bash
# The whole test suite: install the package and its test requirements into a virtual
# environment, build the C++ library and tests standalone, run ctest, then pytest.
#   bash tests/run.sh            (uses ./.venv, created if missing; VENV=... to choose another)
set -euo pipefail
cd "$(dirname "$0")/.."
venv="${VENV:-.venv}"
if [ ! -x "$venv/bin/python" ]; then
  python3 -m venv "$venv"
fi
py="$venv/bin/python"
"$py" -m pip install --quiet --upgrade pip
"$py" -m pip install --quiet ".[test]"
cmake -S . -B build/ctest -G Ninja -DCMAKE_BUILD_TYPE=Release -DSPINFLIGHT_WERROR=ON \
  -DPython_EXECUTABLE="$(cd "$venv" && pwd)/bin/python" -DCMAKE_MAKE_PROGRAM="$(cd "$venv" && pwd)/bin/ninja"
cmake --build build/ctest -j 2
"$venv/bin/ctest" --test-dir build/ctest --output-on-failure
# Run pytest outside the source tree so that it imports the installed package.
"$py" -m pytest -c "$PWD/pyproject.toml" --rootdir "$PWD" "$PWD/tests/python" "$PWD/tests/fmu" "$@"
