#!/usr/bin/env bash
# Property-based fuzz tests of every input surface (docs/reliability.md, "Fuzz tests").
#   scripts/fuzz.sh                 the CI profile: about 1000 cases (also part of the normal test run)
#   scripts/fuzz.sh --cases 20000   the long profile: 20000 cases shared over the same tests
#   scripts/fuzz.sh --seed 7        another reproducible sequence (default: hypothesis' derandomized one)
# Extra arguments after -- go to pytest. Prints the number of cases and the wall time.
set -euo pipefail
cd "$(dirname "$0")/.."
cases=1000
seed=""
while (($#)); do
  case "$1" in
    --cases) cases="$2"; shift 2 ;;
    --seed) seed="$2"; shift 2 ;;
    --) shift; break ;;
    *) echo "usage: scripts/fuzz.sh [--cases N] [--seed S] [-- pytest args]" >&2; exit 2 ;;
  esac
done
export COILSPRING_FUZZ_CASES="$cases"
[ -n "$seed" ] && export COILSPRING_FUZZ_SEED="$seed"
export OPENBLAS_NUM_THREADS=${OPENBLAS_NUM_THREADS:-2}
start=$(date +%s)
status=0
.venv/bin/python -m pytest -q -p no:cacheprovider tests/test_fuzz_*.py --hypothesis-show-statistics "$@" || status=$?
echo "fuzz: $cases cases (seed ${seed:-derandomized}) in $(( $(date +%s) - start )) s, exit $status"
exit $status
