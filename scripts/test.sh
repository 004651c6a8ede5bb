#!/usr/bin/env bash
# Runs the whole test suite: C++ unit tests (ctest) and Python tests (pytest).
# Expects scripts/setup.sh to have run (the README's test command runs both).
set -euo pipefail
cd "$(dirname "$0")/.."
export OPENBLAS_NUM_THREADS=${OPENBLAS_NUM_THREADS:-2}
# Headless Chromium for tests/test_report_browser.py (the report in a real browser). If it cannot
# be installed here, that test is skipped and says so; nothing else depends on it.
if ! command -v chromium >/dev/null 2>&1; then
  SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo -n"
  { $SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends chromium; } \
    >/dev/null 2>&1 || echo "test: could not install chromium; the browser test of the report will be skipped"
fi
CMAKE=/usr/bin/cmake
$CMAKE -S . -B build/cpp -G Ninja -DCMAKE_BUILD_TYPE=Release -DCOILSPRING_BUILD_TESTS=ON >/dev/null
$CMAKE --build build/cpp
(cd build/cpp && ctest --output-on-failure)
.venv/bin/python -m pytest -q "$@"
