#!/usr/bin/env bash
# Installs splkeeper with its test extras, then runs every test: the C++ core's GoogleTest suite
# (through CMake/ctest) and the Python suite (pytest). Exits non-zero if anything fails.
set -euo pipefail
cd "$(dirname "$0")/.."

PYTHON=${PYTHON:-python3}
JOBS=${JOBS:-2}

# EXTRAS: the pyproject extras installed with the tests (.ci/run adds sweep, so the Ray Tune
# sweep tests run there; without Ray they are skipped).
EXTRAS=${EXTRAS:-test}
echo "== installing splkeeper[$EXTRAS]"
"$PYTHON" -m pip install --quiet --upgrade pip >/dev/null 2>&1 || true
"$PYTHON" -m pip install --quiet ".[$EXTRAS]"

echo "== C++ core tests (GoogleTest)"
if ! cmake -S . -B build/cpp-tests -DSPLKEEPER_BUILD_TESTS=ON -DSPLKEEPER_BUILD_PYTHON=OFF \
    -DCMAKE_BUILD_TYPE=Release > build-cpp-tests-configure.log 2>&1; then
  cat build-cpp-tests-configure.log
  if grep -q "GoogleTest was not found" build-cpp-tests-configure.log; then
    echo "error: GoogleTest is missing, so the C++ tests cannot run." >&2
    echo "       Install it with: apt-get install libgtest-dev   (.ci/run does this itself)" >&2
  fi
  rm -f build-cpp-tests-configure.log
  exit 1
fi
rm -f build-cpp-tests-configure.log
cmake --build build/cpp-tests -j "$JOBS"
ctest --test-dir build/cpp-tests --output-on-failure -j "$JOBS"

echo "== Python tests (pytest)"
# Run from outside the source tree so the installed package (with its compiled core) is tested.
cd tests
"$PYTHON" -m pytest -q -p no:cacheprovider .
