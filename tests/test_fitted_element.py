"""The fitted state-space spring as a force element (reduced-model kind "fitted"): the C++
element against the state-space ODE solved by scipy, the file written alike by Python and
C++, and the FMI 2.0 / 3.0 FMUs through fmpy against the model's simulate() on the same
sampled input. The fit is of a small chain (fast to build); the flexible-model fit's targets
are in test_fitted.py."""
import zipfile

import numpy as np
import pytest

pytest.importorskip("scipy", minversion="1.15")

from scipy.linalg import expm  # noqa: E402

import coilspring as cs  # noqa: E402
from coilspring import _core  # noqa: E402
from coilspring.excitation import SampledMotion  # noqa: E402
from coilspring.io.reduced_model import ReducedModelFile  # noqa: E402
from coilspring.models.fitted import FittedSpring  # noqa: E402
from force_element_cases import sampled_sweep  # noqa: E402

FS = 10_000.0


@pytest.fixture(scope="module")
def fitted():
    chain = cs.ChainModel(cs.presets.paper(), n_masses=8)
    return FittedSpring.from_model(chain, band=(1.0, 200.0), step_hz=1.0, order=12)


def test_element_equals_the_state_space_ode(fitted):
    """Dense A, B, C, D, E (state_space(), checked against harmonic() in test_fitted.py), solved
    exactly on each step for the cubic Hermite motion the element assumes: the state augmented
    by the cubic's derivatives (u, u', u'', u''') is propagated by scipy's expm (Pade), not by
    the element's phi-function weights."""
    t, x, v = sampled_sweep(2000.0, 0.3, 1e-3)
    u, du = np.column_stack([0.3 * x, x]), np.column_stack([0.3 * v, v])
    R = fitted.response(t, u, du)
    ss = fitted.state_space()
    A, B, C, D, E = (ss[k] for k in "ABCDE")
    n, m, h = A.shape[0], B.shape[1], t[1] - t[0]
    # y = [x, u, u', u'', u''']: x' = A x + B u, each derivative the next one's integral
    M = np.zeros((n + 4 * m, n + 4 * m))
    M[:n, :n], M[:n, n:n + m] = A, B
    for k in range(3):
        M[n + k * m:n + (k + 1) * m, n + (k + 1) * m:n + (k + 2) * m] = np.eye(m)
    Phi = expm(M * h)
    X = -np.linalg.solve(A, B @ u[0] + np.linalg.solve(A, B @ du[0]))  # quasi-static start
    ref = [C @ X + D @ u[0] + E @ du[0]]
    for k in range(len(t) - 1):
        d2 = (6 * (u[k + 1] - u[k]) - h * (4 * du[k] + 2 * du[k + 1])) / h ** 2
        d3 = (12 * (u[k] - u[k + 1]) + 6 * h * (du[k] + du[k + 1])) / h ** 3
        X = (Phi @ np.concatenate([X, u[k], du[k], d2, d3]))[:n]
        ref.append(C @ X + D @ u[k + 1] + E @ du[k + 1])
    ref = np.array(ref)
    # both exact: round-off of e^(A h) over 600 steps, a factor 1e3 above double precision
    assert np.abs(R - ref).max() <= 1e-12 * np.abs(ref).max()


def test_file_is_the_same_from_python_and_cpp(fitted, tmp_path):
    rm = ReducedModelFile.from_fitted(fitted)
    p = rm.write(tmp_path / "fitted.csrm")
    core = _core.read_reduced_model(str(p))
    assert core.kind == "fitted" and list(core.seat_dofs) == ["bottom_uz", "top_uz"]
    np.testing.assert_array_equal(np.asarray(core.state_space.poles), rm.state_space["poles"])
    q = tmp_path / "fitted_cpp.csrm"
    _core.write_reduced_model(str(q), core)
    assert q.read_bytes() == p.read_bytes()
    back = ReducedModelFile.read(q)
    np.testing.assert_array_equal(back.state_space["output"], rm.state_space["output"])
    # the element's static stiffness is the fit's K(0)
    k = fitted.static_stiffness()
    J = _core.SpringElement.from_file(str(q)).force_jacobian()
    assert np.allclose(-J, [[k, -k], [-k, k]], rtol=1e-9, atol=1e-9 * k)
    bad = dict(rm.state_space, poles=rm.state_space["poles"] * -1)  # unstable
    with pytest.raises(cs.InvalidParameterError, match="poles"):
        ReducedModelFile(kind="fitted", blocks=rm.blocks, seat_dofs=rm.seat_dofs, state_space=bad)


@pytest.fixture(scope="module")
def fmus(fitted, tmp_path_factory):
    from coilspring.io.fmu import export_fmu

    d = tmp_path_factory.mktemp("fitted_fmu")
    rm = ReducedModelFile.from_fitted(fitted)
    return {v: export_fmu(rm, d / f"fitted{v}.fmu", fmi_version=v) for v in (2, 3)}


@pytest.mark.parametrize("version", [2, 3])
def test_fmu_validates_and_its_sweep_equals_simulate(fitted, fmus, version):
    from fmpy.validation import validate_fmu
    from test_fmu import Driven

    assert validate_fmu(str(fmus[version])) == []
    with zipfile.ZipFile(fmus[version]) as z:
        assert "resources/model.csrm" in z.namelist()
    preload = 0.02
    t, x, v = sampled_sweep(FS, 0.25, 1e-3)
    d = Driven(fmus[version], version)
    F = d.sweep(t, x, v, preload)
    d.close()
    r = fitted.simulate(SampledMotion(t, x - preload), sample_rate=FS, steps_per_sample=1)
    peak = max(np.abs(r.force_top).max(), np.abs(r.force_bottom).max())
    assert np.abs(F[:, 0] + r.force_top).max() <= 1e-6 * peak
    assert np.abs(F[:, 1] - r.force_bottom).max() <= 1e-6 * peak


def test_cli_exports_the_fitted_fmu(tmp_path):
    from coilspring import cli

    with pytest.raises(cs.InvalidParameterError, match="--contact"):
        cli.main(["--debug", "export-fmu", "--model", "fitted", "--contact", "--out", str(tmp_path / "x.fmu")])
