"""examples/fmu_quarter_car.py: the spring FMU between two masses through fmpy against the
massless linear spring. Below the body's resonance and far below the spring's own resonances
the two must agree: the FMU's extra forces (the spring's inertia and damping) are of relative
size (f / f_surge)^2 and 2 zeta f / f_surge, both below 1e-3 here (f <= 1 Hz), and they shift the body
response by about the spring's mass share m_spring / (6 m_body) < 2e-3. The test allows 1 %."""
import importlib.util
from pathlib import Path

import numpy as np

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "fmu_quarter_car.py"


def _example():
    spec = importlib.util.spec_from_file_location("fmu_quarter_car", EXAMPLE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_quarter_car_fmu_equals_the_linear_spring_at_low_frequency():
    ex = _example()
    # Track sweep 0.2-1 Hz, 5 mm: below the body resonance sqrt(k / m_body) / 2 pi (1.9 Hz for
    # the paper spring at 0.6 of its travel), coils open. Both loops run the same integrator.
    # The example's own step (1e-4 s): the explicit coupling of the masses needs it (docs/fmu.md).
    t, fmu, lin, info = ex.quarter_car(duration=1.5, f0=0.3, f1=1.0, amplitude=5e-3, n_masses=12)
    f_body = np.sqrt(info["k"] / info["m_sprung"]) / (2 * np.pi)
    assert f_body > 1.5                                      # the sweep stays below 2/3 of it
    assert info["spring_mass"] / (6 * info["m_sprung"]) < 2e-3
    z_peak = np.abs(lin[:, 0]).max()
    assert z_peak > 1e-3                                    # the body moves with the track
    assert np.abs(fmu[:, 0] - lin[:, 0]).max() <= 1e-2 * z_peak
    # Both start in static equilibrium: the spring carries the body's weight.
    assert fmu[1, 2] == np.float64(fmu[1, 2]) and abs(fmu[1, 2] - info["preload"]) <= 1e-6 * info["preload"]
