#!/usr/bin/env bash
# CI step: the wheel, installed into a bare virtual environment (no system site packages),
# runs the report on the chain, beam and wave models, so that every run-time import is a
# declared dependency in pyproject.toml (scripts/setup.sh installs more, which would hide a
# missing one). The wheel is built from build/python, the tree scripts/setup.sh compiled: no
# second build of the library. Expects scripts/setup.sh to have run.
set -euo pipefail
cd "$(dirname "$0")/.."
export CMAKE_EXECUTABLE=/usr/bin/cmake
work=build/bare-install
rm -rf "$work"
mkdir -p "$work"
# Same configuration as scripts/setup.sh (tests configured), so the shared tree stays as test.sh expects.
.venv/bin/python -m pip wheel -q --disable-pip-version-check --no-build-isolation --no-deps \
    -C cmake.define.COILSPRING_BUILD_TESTS=ON -w "$work/dist" .
python3 -m venv "$work/venv"
"$work/venv/bin/python" -m pip install -q --disable-pip-version-check "$work"/dist/coilspring-*.whl
"$work/venv/bin/python" -c "import sys, coilspring; assert '/python/coilspring' not in coilspring.__file__, coilspring.__file__"
(cd "$work" && venv/bin/coilspring report --models chain,beam,wave --out report --quiet)
# A model whose import failed would only be listed as not available: check each one ran.
"$work/venv/bin/python" - "$work/report/report.json" <<'PY'
import json, sys
models = json.load(open(sys.argv[1]))["models"]
bad = {name: m.get("unavailable_reason") or m.get("problems") for name, m in models.items()
       if not m.get("available") or m.get("problems")}
if set(models) != {"chain", "beam", "wave"} or bad:
    sys.exit(f"bare install: models not available or failing: {bad or sorted(models)}")
PY
echo "bare install: the wheel runs the report in a bare virtual environment"
