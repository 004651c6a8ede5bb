"""The force element (C++ SpringElement) and the reduced-model file from Python: the file's
round trip between the Python and the C++ reader/writer, damaged files, and the element against
the model's own simulate() on the same sampled input (chain with coil contact, flexible spring
with stresses)."""
import numpy as np
import pytest

from coilspring import _core
from coilspring.errors import InvalidParameterError
from coilspring.io.reduced_model import ReducedModelFile
from force_element_cases import TRAVEL, chain, contact_window, flexible, reference, sampled_sweep


@pytest.fixture(scope="module")
def flex():
    return flexible()


def test_file_round_trip_between_python_and_cpp(tmp_path):
    rm = ReducedModelFile.from_chain(chain(contact=True))
    p = rm.write(tmp_path / "chain.csrm")
    core = _core.read_reduced_model(str(p))        # Python writes, C++ reads
    assert core.kind == "chain" and list(core.seat_dofs) == ["bottom_uz", "top_uz"]
    np.testing.assert_array_equal(np.asarray(core.system.K_ff), rm.blocks["K_ff"])
    np.testing.assert_array_equal(np.asarray(core.system.M_pp), rm.blocks["M_pp"])
    assert len(core.contacts) == len(rm.contacts) > 0
    np.testing.assert_array_equal(np.asarray(core.contacts[4].a_free), rm.contacts[4][1])
    q = tmp_path / "chain_cpp.csrm"
    _core.write_reduced_model(str(q), core)         # C++ writes, Python reads: the same bytes
    assert q.read_bytes() == p.read_bytes()
    back = ReducedModelFile.read(q)
    np.testing.assert_array_equal(back.blocks["C_ff"], rm.blocks["C_ff"])
    assert back.contacts[4][0] == rm.contacts[4][0]


def test_damaged_files_are_rejected_by_both_readers(tmp_path):
    data = ReducedModelFile.from_chain(chain(contact=False)).to_bytes()
    bad = bytearray(data)
    bad[len(data) // 2] ^= 0x01
    cases = {"corrupt.csrm": (bytes(bad), "checksum mismatch"), "short.csrm": (data[:-50], "truncated"),
             "foreign.csrm": (b"PK\x03\x04" + data[4:], "not a coilspring reduced-model file")}
    for name, (content, message) in cases.items():
        (tmp_path / name).write_bytes(content)
        with pytest.raises(InvalidParameterError, match=message):
            ReducedModelFile.read(tmp_path / name)
        with pytest.raises(ValueError, match=message):
            _core.read_reduced_model(str(tmp_path / name))
    with pytest.raises(ValueError, match="cannot be opened"):
        _core.SpringElement.from_file(str(tmp_path / "missing.csrm"))


def _element_forces(element, x, v, h, top):
    m = len(element.seat_dofs)
    X, V = np.zeros((len(x), m)), np.zeros((len(x), m))
    X[:, top], V[:, top] = x, v
    element.set_seat_motion(X[0], V[0])
    element.reset(0.0)
    F0, S0 = element.seat_forces(), element.stress()
    F, S = element.run(h, X[1:], V[1:])
    return np.vstack([F0, F]), np.vstack([S0.reshape(1, -1), S])


def test_chain_with_contact_equals_simulate_on_the_same_sampled_input():
    model = chain(contact=True)
    preload = 0.8 * TRAVEL
    # Compared through the contact window (first event ~35 ms, + 4 ms): 60 ms are recorded.
    t, x, v = sampled_sweep(2000.0, 0.2, 0.25 * TRAVEL, record=0.06)
    element = ReducedModelFile.from_chain(model).element()
    element.set_preload_deflection(preload)
    F, _ = _element_forces(element, x, v, t[1] - t[0], element.seat_dof("top_uz"))
    r = reference(model, t, x, preload)
    peak = max(np.abs(r.force_top).max(), np.abs(r.force_bottom).max())
    w = contact_window(t, r)
    assert w < len(t)    # the window ends inside the record
    # Force on the top seat's body = -F_top (the seat's reaction); on the bottom seat = F_bottom.
    assert np.abs(F[:w, 1] + r.force_top[:w]).max() <= 1e-6 * peak
    assert np.abs(F[:w, 0] - r.force_bottom[:w]).max() <= 1e-6 * peak
    assert element.contact_events > 10 and len(r.events) > 10


def test_flexible_forces_and_stresses_equal_simulate(flex):
    t, x, v = sampled_sweep(5000.0, 0.4, 1e-3)
    rm = ReducedModelFile.from_flexible(flex)
    element = rm.element()
    assert element.seat_dofs == [
        "bottom_ux", "bottom_uy", "bottom_uz", "bottom_rx", "bottom_ry", "bottom_rz",
        "top_ux", "top_uy", "top_uz", "top_rx", "top_ry", "top_rz"]
    F, S = _element_forces(element, x, v, t[1] - t[0], element.seat_dof("top_uz"))
    r = reference(flex, t, x, 0.0)
    peak = max(np.abs(r.force_top).max(), np.abs(r.force_bottom).max())
    assert np.abs(F[:, 8] + r.force_top).max() <= 1e-6 * peak
    assert np.abs(F[:, 2] - r.force_bottom).max() <= 1e-6 * peak
    P = len(flex.point_names)
    S = S.reshape(len(t), P, 7)
    vm_peak = np.abs(r.von_mises).max()
    assert np.abs(S[:, :, 0] - r.von_mises).max() <= 1e-6 * vm_peak
    assert np.abs(S[:, :, 1:] - r.stress_components).max() <= 1e-6 * np.abs(r.stress_components).max()


def test_directional_stiffness_is_the_static_stiffness(flex):
    element = ReducedModelFile.from_flexible(flex).element()
    J = element.force_jacobian()
    assert J[8, 8] == pytest.approx(-flex.static_stiffness(), rel=1e-10)
    np.testing.assert_allclose(J, J.T, atol=1e-9 * np.abs(J).max())


def test_bad_input_names_the_parameter():
    element = ReducedModelFile.from_chain(chain(contact=False)).element()
    with pytest.raises(ValueError, match="seat displacement"):
        element.set_seat_motion(np.array([0.0, np.nan]), np.zeros(2))
    with pytest.raises(ValueError, match="step size"):
        element.do_step(element.time, -1e-3)
    with pytest.raises(ValueError, match="state"):
        element.deserialize([1.0, 2.0])
