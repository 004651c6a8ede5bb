#!/usr/bin/env bash
# Fuzz tests (docs/reliability.md, "Fuzz tests" and "libFuzzer targets").
#   scripts/fuzz.sh                 the CI profile: about 1000 hypothesis cases (also part of the normal test run)
#   scripts/fuzz.sh --cases 20000   the long profile: 20000 cases shared over the same tests
#   scripts/fuzz.sh --seed 7        another reproducible sequence (default: hypothesis' derandomized one)
#   scripts/fuzz.sh --libfuzzer 300 the C++ libFuzzer targets (cpp/fuzz), built with clang in build/fuzz,
#                                   each run for 300 s; exit 77 (skipped) where clang has no libFuzzer
# Extra arguments after -- go to pytest (hypothesis) or to every libFuzzer target. Prints the
# number of cases (executions) and the wall time.
set -euo pipefail
cd "$(dirname "$0")/.."
cases=1000
seed=""
libfuzzer=""
while (($#)); do
  case "$1" in
    --cases) cases="$2"; shift 2 ;;
    --seed) seed="$2"; shift 2 ;;
    --libfuzzer) libfuzzer="$2"; shift 2 ;;
    --) shift; break ;;
    *) echo "usage: scripts/fuzz.sh [--cases N] [--seed S] [--libfuzzer SECONDS] [-- args]" >&2; exit 2 ;;
  esac
done

if [ -n "$libfuzzer" ]; then
  targets=(fuzz_spring_spec fuzz_reduced_model fuzz_mesh_options)
  cxx=${COILSPRING_FUZZ_CXX:-clang++}
  probe=$(mktemp -d)
  trap 'rm -rf "$probe"' EXIT
  echo 'extern "C" int LLVMFuzzerTestOneInput(const unsigned char*, unsigned long) { return 0; }' > "$probe/p.cpp"
  if ! command -v "$cxx" >/dev/null || ! "$cxx" -fsanitize=fuzzer "$probe/p.cpp" -o "$probe/p" 2>/dev/null; then
    echo "fuzz: skipped: $cxx with libFuzzer (-fsanitize=fuzzer) is not available (Debian: apt-get install clang)" >&2
    exit 77
  fi
  build=build/fuzz
  # cpp/fuzz on its own (Eigen only): the library's other dependencies are not needed.
  cmake -S cpp/fuzz -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER="$cxx" >"$build.configure.log" 2>&1 \
    || { tail -30 "$build.configure.log"; exit 1; }
  cmake --build "$build" --target "${targets[@]}" -- -j"${COILSPRING_FUZZ_JOBS:-2}"
  # Seeds: valid reduced-model files of a chain with contact and a flexible spring (from the
  # project's Python where it is built), the rest start from libFuzzer's empty input.
  corpus=$build/corpus
  mkdir -p "$corpus"/{fuzz_spring_spec,fuzz_reduced_model,fuzz_mesh_options} "$build/artifacts"
  if [ -x .venv/bin/python ] && [ -z "$(ls -A "$corpus/fuzz_reduced_model")" ]; then
    .venv/bin/python - "$corpus/fuzz_reduced_model" <<'EOF' || echo "fuzz: no seed files (coilspring not importable)"
import sys
import coilspring
from coilspring.io.reduced_model import ReducedModelFile
spec = coilspring.presets.paper()
for n, contact in ((4, True), (6, False)):
    ReducedModelFile.from_chain(coilspring.ChainModel(spec, n_masses=n, contact=contact)).write(f"{sys.argv[1]}/chain{n}.csrm")
solid = coilspring.SolidModel(spec, mesh=dict(section_divisions=6, segments_per_coil=6, outer_ring_layers=0))
ReducedModelFile.from_flexible(coilspring.FlexibleModel(solid, fmax=150.0)).write(f"{sys.argv[1]}/flexible.csrm")
EOF
  fi
  status=0
  for t in "${targets[@]}"; do
    log=$build/$t.log
    start=$(date +%s)
    rc=0
    ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1} "$build/$t" "$corpus/$t" -max_total_time="$libfuzzer" \
      -timeout=20 -rss_limit_mb=2560 -print_final_stats=1 -artifact_prefix="$build/artifacts/$t-" "$@" >"$log" 2>&1 || rc=$?
    execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo "?")
    cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 || true)
    echo "fuzz: $t: $execs executions in $(( $(date +%s) - start )) s, $cov, corpus $(ls "$corpus/$t" | wc -l) inputs, exit $rc"
    if [ "$rc" -ne 0 ]; then
      status=1
      grep -E 'coilspring fuzz finding|ERROR: |SUMMARY|Test unit written' "$log" | head -10
    fi
  done
  exit $status
fi

export COILSPRING_FUZZ_CASES="$cases"
[ -n "$seed" ] && export COILSPRING_FUZZ_SEED="$seed"
export OPENBLAS_NUM_THREADS=${OPENBLAS_NUM_THREADS:-2}
start=$(date +%s)
status=0
.venv/bin/python -m pytest -q -p no:cacheprovider tests/test_fuzz_*.py --hypothesis-show-statistics "$@" || status=$?
echo "fuzz: $cases cases (seed ${seed:-derandomized}) in $(( $(date +%s) - start )) s, exit $status"
exit $status
