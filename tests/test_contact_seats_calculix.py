"""Contact seats against CalculiX's own unilateral contact (issue 18, part 2): frictionless plates
on a ground-end spring, with ccx deciding which nodes close and what each carries, in two
independent contact formulations: its GAPUNI gap element on every candidate node (calculix.
write_gap_contact_deck) and *CONTACT PAIR, node to surface, against rigid plates (calculix.
write_pair_contact_deck). The comparison: the seat force at 10, 15 and 20 mm (the issue's 1 %),
the closed nodes (and their forces), and the first 8 preloaded frequencies (the issue's 0.5 %).
docs/validation.md, "Contact seats and ground ends"."""
import dataclasses
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

import coilspring as cs
from coilspring.io import calculix
from coilspring.models.solid import MeshOptions, SolidModel

pytestmark = pytest.mark.skipif(calculix.ccx_executable() is None, reason="CalculiX (ccx) not installed")

COARSE = MeshOptions(section_divisions=6, segments_per_coil=16)
GROUND = dataclasses.replace(cs.presets.paper(), ends="closed_ground", ground_arc=0.25, name="paper-ground")
STEP = 5e-3
# Frictionless seats below 10 mm keep a pulling node (a plate keeps two closed nodes: the spring
# is not seated, path_seated), which is no contact solution: the compared states are the load
# steps at 10, 15 and 20 mm. Between 10 and 20 mm both wire tips come down onto their plates
# (two closed nodes per plate at 10 mm, three at 20 mm), a change of contact state that ccx
# finds by itself.
COMPARED = (2, 3, 4)
GAP_COMPARED = (2, 4)  # the gap elements at 10 and 20 mm only: ccx's slowest run, 15 mm is the pair's
RESIDUAL = 0.5  # N, the largest residual force ccx is given (run_gap_contact_frequencies' default)


@pytest.fixture(scope="module")
def seated():
    return SolidModel(GROUND, mesh=COARSE, preload=f"{COMPARED[-1] * STEP * 1e3:g}mm", preload_steps=COMPARED[-1],
                      seats="contact", friction="frictionless")


@pytest.fixture(scope="module")
def seating():
    # Our closed nodes at the first compared step only seat ccx's spring (held there, then
    # released); from the release on ccx's contact alone holds it.
    first = SolidModel(GROUND, mesh=COARSE, preload=f"{COMPARED[0] * STEP * 1e3:g}mm", preload_steps=COMPARED[0],
                       seats="contact", friction="frictionless").preload
    return np.concatenate([first["bottom_contact"], first["top_contact"]])


@pytest.fixture(scope="module")
def ccx_runs(seating, tmp_path_factory):
    """ccx's three contact runs at once (each on one thread: on two cores 120 s instead of 220 s
    one after the other): its gap elements and its *CONTACT PAIR, both seated with our closed nodes
    at the first compared step and released there, and its frictional *CONTACT PAIR from the
    free state."""
    free = SolidModel(GROUND, mesh=COARSE)
    deflections = STEP * np.array(COMPARED)
    dirs = {name: tmp_path_factory.mktemp(name) for name in ("ccx_gap", "ccx_pair", "ccx_stick")}
    jobs = {
        "gap": lambda: calculix.run_gap_contact_frequencies(free, STEP * np.array(GAP_COMPARED), seating, n_modes=8,
                                                            residual=RESIDUAL, workdir=dirs["ccx_gap"]),
        # c0 = 1 and a penalty of 1e16 N/m^3: ccx gives the wire tips' corner nodes (almost) no
        # contact area (write_pair_contact_deck), so they need a contact element from afar and a
        # large penalty not to sink (0.2 um here).
        "pair": lambda: calculix.run_pair_contact_frequencies(free, deflections, seating, n_modes=8,
                                                              residual=RESIDUAL, workdir=dirs["ccx_pair"]),
        # Sticking plates seat the spring by themselves: ccx goes from the free state to the
        # first compared deflection with its frictional contact alone and chooses every contact
        # itself. One mode only: ccx's sticking frequencies are no reference (they exceed the
        # bound that holding the stuck nodes sets; docs/validation.md, "*CONTACT PAIR, sticking").
        "sticking": lambda: calculix.run_pair_contact_frequencies(free, deflections[:1], None, friction="sticking",
                                                                  n_modes=1, residual=RESIDUAL,
                                                                  workdir=dirs["ccx_stick"]),
    }
    with ThreadPoolExecutor(max_workers=3) as pool:
        futures = {name: pool.submit(job) for name, job in jobs.items()}
        return {name: f.result() for name, f in futures.items()}


@pytest.fixture(scope="module")
def reference(seating, ccx_runs):
    return dict(ccx_runs["gap"], seating=seating, steps=GAP_COMPARED)


@pytest.fixture(scope="module")
def pair_reference(ccx_runs):
    return dict(ccx_runs["pair"], steps=COMPARED)


@pytest.fixture(scope="module")
def sticking_reference(ccx_runs):
    return ccx_runs["sticking"]


@pytest.fixture(params=["reference", "pair_reference"])
def either_reference(request):
    """Each of ccx's two contact formulations in turn."""
    return request.getfixturevalue(request.param)


def test_the_compared_state_is_a_contact_solution(seated):
    p = seated.preload
    assert p["path_seated"] == [False] * (COMPARED[0] - 1) + [True] * len(COMPARED)
    for side in ("bottom", "top"):
        assert min(p[f"{side}_contact_force"]) > 0
    assert p["max_penetration"] <= 1e-6 * GROUND.wire_diameter


def test_force_deflection_against_calculix_contact(seated, either_reference):
    ours = np.asarray(seated.preload["path_force"])[np.array(either_reference["steps"]) - 1]
    # The 1 %. The differences come from ccx's residual (0.5 N allowed, 3e-4 of the
    # seat force) and its 7 printed digits; the gaps' penalty (1e13 N/m) lets a closed node sink
    # by 1e-10 m, 1e-8 of the deflection, the contact pair's a corner node by 0.2 um.
    np.testing.assert_allclose(either_reference["force"], ours, rtol=1e-2)


def test_calculix_closes_the_same_nodes_with_the_same_forces(seated, reference):
    p = seated.preload
    force = reference["gap_force"][-1]
    pressing = force > 1e-6 * p["force"]
    ours = dict(zip(list(p["bottom_contact"]) + list(p["top_contact"]),
                    list(p["bottom_contact_force"]) + list(p["top_contact_force"])))
    assert set(reference["candidates"][pressing].tolist()) == set(ours)
    # ... which are more than those it was seated with: the wire tips closed on the way, by ccx's
    # own contact law.
    assert set(reference["seating"].tolist()) < set(ours)
    np.testing.assert_allclose(force[pressing], [ours[i] for i in reference["candidates"][pressing]], rtol=1e-2)
    # Every other candidate is open: its gap carries no more than ccx's residual allows (0.5 N,
    # 3e-4 of the seat force; an open gap pulls with ccx's 1e-3 N at infinite clearance).
    assert np.abs(force[~pressing]).max() <= RESIDUAL


def test_calculix_contact_pair_presses_the_same_nodes(seated, pair_reference):
    p = seated.preload
    pressing = pair_reference["pressure"][-1] > 0  # every other candidate is open (no pressure)
    assert set(pair_reference["candidates"][pressing].tolist()) == set(p["bottom_contact"]) | set(p["top_contact"])


def test_preloaded_frequencies_against_calculix_contact(seated, either_reference):
    # The 0.5 % on the first 8; ccx's perturbation step takes each contact's tangent at
    # the state (gaps: closed, the penalty 1e13 N/m, open, 1e-3 N over the clearance; the pair:
    # the penalty times each node's contact area).
    np.testing.assert_allclose(either_reference["frequencies"], seated.modes(8).frequencies, rtol=5e-3)


def test_sticking_seats_close_the_nodes_calculix_chooses_with_its_force(sticking_reference):
    seated = SolidModel(GROUND, mesh=COARSE, preload=f"{COMPARED[0] * STEP * 1e3:g}mm", preload_steps=COMPARED[0],
                        seats="contact", friction="sticking")
    p = seated.preload
    # The 1 % (measured: -1.3e-4, ccx's corner nodes sinking 0.2 um on their tiny areas).
    np.testing.assert_allclose(sticking_reference["force"], [p["force"]], rtol=1e-2)
    pressing = sticking_reference["pressure"][0] > 0
    assert set(sticking_reference["candidates"][pressing].tolist()) == set(p["bottom_contact"]) | set(p["top_contact"])


def test_gap_deck_options_are_checked(tmp_path):
    free = SolidModel(GROUND, mesh=COARSE)
    candidate = int(calculix.seat_gap_candidates(free)[0][0])
    mid_height = int(np.argmin(np.abs(free.mesh.nodes[:, 2] - GROUND.free_height / 2)))
    for kwargs, word in (({"deflections": [0.01, 0.005]}, "deflections"), ({"seating": [mid_height]}, "seating"),
                         ({"seating": None}, "seating"), ({"stiffness": -1.0}, "stiffness"), ({"n_modes": 0}, "n_modes"),
                         ({"deflections": [float("nan")]}, "deflections"), ({"tension": float("nan")}, "tension"),
                         ({"residual": "0.5"}, "residual"), ({"n_modes": 2.5}, "n_modes")):
        args = {"deflections": [0.01], "seating": [candidate], **kwargs}
        with pytest.raises(cs.InvalidParameterError, match=word):
            calculix.write_gap_contact_deck(tmp_path / "x.inp", free, **args)


def test_pair_deck_options_are_checked(tmp_path):
    free = SolidModel(GROUND, mesh=COARSE)
    candidate = int(calculix.seat_gap_candidates(free)[0][0])
    for kwargs, word in (({"friction": "coulomb"}, "friction"), ({"penalty": 0.0}, "penalty"),
                         ({"clearance_ratio": float("inf")}, "clearance_ratio"), ({"divisions": 0}, "divisions"),
                         ({"stick_slope": "1e15"}, "stick_slope"), ({"deflections": [-0.01]}, "deflections"),
                         ({"friction": "sticking"}, "seating_displacements"),
                         ({"friction": "sticking", "seating_displacements": [[0.0, 0.0]]}, "seating_displacements"),
                         ({"seating": None}, "seating")):
        args = {"deflections": [0.01], "seating": [candidate], **kwargs}
        with pytest.raises(cs.InvalidParameterError, match=word):
            calculix.write_pair_contact_deck(tmp_path / "x.inp", free, **args)
