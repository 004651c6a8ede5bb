"""Case counts of the fuzz tests (issue 20, docs/reliability.md "Fuzz tests").

CI profile: the shares below add up to about 1000 cases, run in under 2 minutes. Long profile:
``scripts/fuzz.sh --cases N`` sets COILSPRING_FUZZ_CASES=N and every test's count is scaled by
N / 1000 (and COILSPRING_FUZZ_SEED picks the sequence: hypothesis' database is off, so a run is
reproducible from its seed).
"""
import os

from hypothesis import HealthCheck, settings

CI_TOTAL = 1000
TOTAL = int(os.environ.get("COILSPRING_FUZZ_CASES", CI_TOTAL))
SEED = os.environ.get("COILSPRING_FUZZ_SEED")


def fuzz_settings(share: int, **extra):
    """hypothesis settings for a test that gets ``share`` of the CI profile's 1000 cases."""
    cases = max(1, round(share * TOTAL / CI_TOTAL))
    options = dict(max_examples=cases, deadline=None, database=None, derandomize=SEED is None,
                   suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture,
                                          HealthCheck.data_too_large, HealthCheck.filter_too_much])
    options.update(extra)
    return settings(**options)


def seeded(test):
    """Applies COILSPRING_FUZZ_SEED (when set) to a hypothesis test."""
    if SEED is None:
        return test
    from hypothesis import seed

    return seed(int(SEED))(test)
