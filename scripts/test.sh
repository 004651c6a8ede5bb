#!/usr/bin/env bash
# Runs the whole test suite: C++ unit tests (ctest) and Python tests (pytest), both always;
# exits non-zero if either failed. Expects scripts/setup.sh to have run (the README's test
# command runs both): the C++ tests are built in the Python module's build tree, so the library
# is compiled once.
set -uo pipefail
cd "$(dirname "$0")/.."
export OPENBLAS_NUM_THREADS=${OPENBLAS_NUM_THREADS:-2}
# Headless Chromium for tests/test_report_browser.py (the report in a real browser). If it cannot
# be installed here, that test is skipped and says so; nothing else depends on it.
if ! command -v chromium >/dev/null 2>&1; then
  SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo -n"
  { $SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends chromium; } \
    >/dev/null 2>&1 || echo "test: could not install chromium; the browser test of the report will be skipped"
fi
BUILD=build/python
echo "test: solve kernels ${COILSPRING_KERNELS:-auto} (COILSPRING_KERNELS=portable forces the portable ones)"
ctest_rc=0
if /usr/bin/cmake --build "$BUILD" --target coilspring_tests; then
  # Two at a time: most C++ tests are single-threaded, and the machines have two cores or more.
  ctest --test-dir "$BUILD" --output-on-failure -j "${CTEST_PARALLEL_LEVEL:-2}" || ctest_rc=$?
else
  ctest_rc=$?
  echo "test: the C++ tests did not build; running pytest anyway" >&2
fi
# pytest in two worker processes (pytest-xdist), one test file per worker at a time so that a
# file's module fixtures (the ccx runs) are made once: 5.5 instead of 9 minutes on two cores.
# PYTEST_WORKERS=0 runs it in this process.
workers=(-n "${PYTEST_WORKERS:-2}" --dist loadfile)
if [ "${PYTEST_WORKERS:-2}" = 0 ] || ! .venv/bin/python -c "import xdist" 2>/dev/null; then
  workers=()
fi
pytest_rc=0
.venv/bin/python -m pytest -q "${workers[@]}" "$@" || pytest_rc=$?
if ((ctest_rc || pytest_rc)); then
  echo "test: FAILED (ctest exit $ctest_rc, pytest exit $pytest_rc)" >&2
  exit 1
fi
