"""Mode labels from the turns' rigid-body motion (docs/modes.md): the rule through Python, the
Modes container, and the beam, wave and solid models agreeing mode by mode on the paper spring."""
import numpy as np
import pytest

import coilspring as cs
from coilspring import _core
from coilspring.models.solid import MeshOptions, SolidModel
from coilspring.results import MIXED_BELOW, Modes

MODES = 10


def _helix(n=400):
    spec = cs.presets.paper()
    theta = np.linspace(0.0, 2 * np.pi * spec.total_coils, n)
    line = _core.Centerline(spec.to_core())
    pos = np.array([line.position(t) for t in theta])
    return pos, theta, np.ones(n)


def test_rule_through_python_tilt_is_bending():
    pos, theta, m = _helix()
    H = cs.presets.paper().free_height
    s = np.sin(np.pi * pos[:, 2] / H)
    surge = _core.classify_mode(pos, theta, np.c_[0 * s, 0 * s, s], m)
    tilt = _core.classify_mode(pos, theta, np.c_[0 * s, 0 * s, pos[:, 1] * s], m)  # axial, one side up
    assert surge.label == "expansion" and not surge.mixed and surge.windows == 5
    assert tilt.label == "bending" and tilt.lateral > 0.9
    # Rigid translation: closed-form shares, mixed below 0.6.
    even = _core.classify_mode(pos, theta, np.tile([1.0, 0.0, 1.0], (len(theta), 1)), m)
    assert even.axial == pytest.approx(0.5, rel=1e-12) and even.mixed
    assert _core.MIXED_BELOW == MIXED_BELOW == 0.6
    with pytest.raises(cs.InvalidParameterError, match="free_begin"):
        _core.classify_mode(pos, theta, np.c_[0 * s, 0 * s, s], m, 2.0, 1.0)


def test_modes_container_shares_and_mixed():
    m = Modes(frequencies=np.array([1.0, 2.0]), labels=["expansion", "bending"],
              energy_fractions=np.array([[0.9, 0.05, 0.05], [0.3, 0.2, 0.5]]))
    assert m.mixed == [False, True]
    np.testing.assert_array_equal(m.shares, m.energy_fractions)
    assert Modes(frequencies=np.array([1.0]), labels=["expansion"]).mixed == [False]


@pytest.fixture(scope="module")
def paper_modes():
    spec = cs.presets.paper()
    beam = cs.BeamModel(spec, elements_per_coil=40).modes(MODES)
    wave = cs.WaveModel(spec).modes(MODES)
    solid = SolidModel(spec, mesh=MeshOptions(12, 24)).modes(MODES)
    return beam, wave, solid


def test_beam_wave_and_solid_agree_mode_by_mode(paper_modes):
    beam, wave, solid = paper_modes
    for m in paper_modes:
        np.testing.assert_allclose(m.energy_fractions.sum(axis=1), 1.0, rtol=1e-12)
    # The mixed flags agree, and so does every label that is not mixed. (A mixed mode's label
    # is a near tie between two shares and may differ between models.)
    assert beam.mixed == wave.mixed == solid.mixed
    clear = [i for i in range(MODES) if not beam.mixed[i]]
    assert len(clear) >= 6
    assert [beam.labels[i] for i in clear] == [wave.labels[i] for i in clear] == [solid.labels[i] for i in clear]
    # The tilting coils of modes 6 and 9 are bending (the former rule said expansion for 6).
    assert beam.labels[5] == beam.labels[8] == "bending"
    # Shares: beam against the exact wave model (the same rod theory) and the solid model
    # against the beam, within 0.02 (discretisation of the shapes: frequencies agree to 0.5-1 %),
    # for modes more than 2 % away from their neighbours: inside a cluster of close modes (the
    # paper spring's 116-119 Hz) the shapes mix differently in each model.
    f = beam.frequencies
    alone = [i for i in range(MODES) if all(abs(f[j] / f[i] - 1) > 0.02 for j in range(MODES) if j != i)]
    assert len(alone) >= 6
    np.testing.assert_allclose(beam.energy_fractions[alone], wave.energy_fractions[alone], atol=0.02)
    np.testing.assert_allclose(solid.energy_fractions[alone], beam.energy_fractions[alone], atol=0.02)
