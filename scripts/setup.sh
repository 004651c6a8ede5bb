#!/usr/bin/env bash
# Sets up everything coilspring needs on a Debian 12 machine: system libraries (apt), a
# virtual environment in .venv, and coilspring itself (editable, incremental build).
# Idempotent: a second run with nothing changed takes a few seconds.
set -euo pipefail
cd "$(dirname "$0")/.."

APT_PACKAGES=(build-essential libeigen3-dev libspectra-dev libsuitesparse-dev libsundials-dev
              libopenblas0-pthread catch2 calculix-ccx ninja-build)
missing=()
for p in "${APT_PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup: installing Debian packages: ${missing[*]}"
  SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

# Debian's cmake (pulled in with SUNDIALS) avoids pip's cmake script inside build isolation.
export CMAKE_EXECUTABLE=/usr/bin/cmake

if [ ! -x .venv/bin/python ]; then
  echo "setup: creating .venv"
  python3 -m venv --system-site-packages .venv
fi
PY=.venv/bin/python

# Rebuild only when the compiled sources or the build description changed.
stamp=.venv/.coilspring-build-stamp
digest=$(cat CMakeLists.txt pyproject.toml cmake/* $(git ls-files -co --exclude-standard cpp bindings fmu 2>/dev/null || find cpp bindings fmu -type f) 2>/dev/null | sha1sum | cut -d' ' -f1)
if [ ! -f "$stamp" ] || [ "$(cat "$stamp")" != "$digest" ] || ! $PY -c "import coilspring._core" 2>/dev/null; then
  echo "setup: building coilspring (C++ core and Python module)"
  $PY -m pip install -q --disable-pip-version-check "scikit-build-core>=0.10" "pybind11>=2.12" "numpy>=1.24" \
      "matplotlib>=3.6" "tomli-w>=1.0" "pytest>=7" "pytest-xdist>=3.5" "scipy>=1.15" "meshio>=5.3" "fatpack>=0.7.8" "rainflow>=3.2" \
      "FLife>=2.3" "threadpoolctl>=3" "exudyn>=1.13" "hypothesis>=6.50" \
      "dask[distributed]>=2023.1" "pyarrow>=12" "fmpy>=0.3.20"
  # build/python (pyproject.toml) holds the module and, configured here, the C++ tests that
  # scripts/test.sh builds and runs: one build of the library serves both.
  $PY -m pip install -q --disable-pip-version-check --no-build-isolation --no-deps \
      -C cmake.define.COILSPRING_BUILD_TESTS=ON -e .
  echo "$digest" > "$stamp"
fi
echo "setup: ready (.venv/bin/coilspring)"
