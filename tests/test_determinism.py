"""Determinism (issue 20): the same inputs and the same thread count give bit-identical results
run to run; across thread counts the results differ only by rounding, and this test measures by
how much (docs/reliability.md, "Determinism").

Each run is a fresh process (so nothing is cached between them) that computes the solid model's
first modes (CHOLMOD, block Lanczos, BLAS), its static stiffness, the chain's time simulation
(exact integrator) and the beam's harmonic response, and prints the raw bytes' digests and the
values.
"""
import hashlib
import json

import numpy as np
import pytest

from reliability_helpers import run_python

CODE = r"""
import hashlib, json, numpy as np, coilspring
from coilspring import presets
from coilspring.excitation import LinearSweep
spec = presets.paper()
solid = coilspring.SolidModel(spec, mesh=dict(section_divisions=6, segments_per_coil=10, outer_ring_layers=0))
modes = solid.modes(6)
chain = coilspring.ChainModel(spec, n_masses=20)
sim = chain.simulate(LinearSweep(amplitude=1e-3, f_start=1.0, f_end=60.0, duration=1.0), sample_rate=1000.0)
beam = coilspring.BeamModel(spec, elements_per_coil=12)
h = beam.harmonic(np.linspace(5.0, 150.0, 30))
values = {"solid_frequencies": np.asarray(modes.frequencies), "solid_static": np.array([solid.static_stiffness()]),
          "chain_force": np.asarray(sim.force_bottom), "beam_transfer": np.abs(np.asarray(h.transfer))}
print(json.dumps({k: [hashlib.sha256(np.ascontiguousarray(v).tobytes()).hexdigest(), v.tolist()]
                  for k, v in values.items()}))
"""


def run(threads):
    r = run_python(CODE, env_extra={"OPENBLAS_NUM_THREADS": str(threads), "OMP_NUM_THREADS": str(threads)},
                   timeout=300)
    assert r.returncode == 0, r.stderr[-3000:]
    return json.loads(r.stdout.strip().splitlines()[-1])


@pytest.fixture(scope="module")
def runs():
    return {"2a": run(2), "2b": run(2), "1": run(1)}


def test_same_thread_count_is_bit_identical(runs):
    a, b = runs["2a"], runs["2b"]
    for key in a:
        assert a[key][0] == b[key][0], f"{key} differs between two runs with 2 threads"


def test_other_thread_count_differs_only_by_rounding(runs):
    """One thread against two: OpenBLAS and the two-domain factorization split the sums
    differently, so the last bits may change. Bounds: the eigen solver's residual tolerance
    (1e-10 relative, docs/solid.md) x 100 for frequencies; 1e-9 relative for the static
    stiffness and harmonic response (direct solves of a system with condition ~1e6 in double
    precision: 1e6 x 1e-16 x a margin of 1e1); the time response: rtol 1e-6 of the integrator."""
    one, two = runs["1"], runs["2a"]
    diff = {}
    for key in one:
        x, y = np.asarray(one[key][1]), np.asarray(two[key][1])
        assert x.shape == y.shape
        diff[key] = float(np.max(np.abs(x - y)) / np.max(np.abs(y)))
    print("relative differences 1 vs 2 threads:", diff)
    assert diff["solid_frequencies"] <= 1e-8
    assert diff["solid_static"] <= 1e-9
    assert diff["beam_transfer"] <= 1e-9
    assert diff["chain_force"] <= 1e-6
