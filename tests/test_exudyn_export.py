"""The flexible spring exported to Exudyn (coilspring.io.exudyn) and loaded there as an
ObjectFFRFreducedOrder: Exudyn builds its reduced matrices and invariants from our full M, K,
mesh and basis, so its frequencies and stresses are an independent check of the file."""
import numpy as np
import pytest

exu = pytest.importorskip("exudyn")
pytest.importorskip("scipy")

import exudyn.itemInterface as eii  # noqa: E402
import scipy.linalg  # noqa: E402

import coilspring as cs  # noqa: E402
from coilspring.io.exudyn import add_to_mbs, load_exudyn  # noqa: E402
from coilspring.models import registry  # noqa: E402

# Eigenvalues of 35 x 35 reduced matrices in double precision agree to ~1e-12; the target is 1e-6.
FREQ_TOL = 1e-6


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    cache = {}
    flex = registry.build("flexible", cs.presets.paper(), "coarse", cache=cache).model
    path = flex.to_exudyn(tmp_path_factory.mktemp("exudyn") / "spring.npz")
    return flex, load_exudyn(path)


def _system(loaded, top_joint=True, bottom_joint=True, damping=False):
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    d = add_to_mbs(mbs, loaded=loaded, modal_damping=damping)
    ground = mbs.AddObject(eii.ObjectGround())
    fem = d["fem"]
    out = {"SC": SC, "mbs": mbs, "spring": d}
    if bottom_joint:
        mb = mbs.AddMarker(eii.MarkerNodeRigid(nodeNumber=d["node_rigid"]))
        mg = mbs.AddMarker(eii.MarkerBodyRigid(bodyNumber=ground, localPosition=[0.0, 0.0, 0.0]))
        out["bottom_joint"] = mbs.AddObject(eii.GenericJoint(markerNumbers=[mg, mb], constrainedAxes=[1] * 6))
    if top_joint:
        centre = np.asarray(fem.nodes["Position"])[d["seat_nodes"]["top_seat"]].mean(axis=0)
        out["top_centre"] = centre
        out["top_ground_marker"] = mbs.AddMarker(eii.MarkerBodyRigid(bodyNumber=ground, localPosition=list(centre)))
        out["top_joint"] = mbs.AddObject(eii.GenericJoint(markerNumbers=[out["top_ground_marker"], d["marker_top"]],
                                                          constrainedAxes=[1] * 6))
    return out


def _frequencies(mbs, count):
    mbs.Assemble()
    ev, _ = exu.solver.ComputeODE2Eigenvalues(mbs, ignoreAlgebraicEquations=False, useAbsoluteValues=True)
    f = np.sqrt(np.abs(np.sort(ev))) / (2 * np.pi)
    return f[f > 1e-3][:count]


def test_constrained_frequencies_equal_ours(exported):
    flex, path = exported
    s = _system(path)
    f = _frequencies(s["mbs"], len(flex.frequencies))
    assert len(f) == len(flex.frequencies)
    assert np.max(np.abs(f / flex.frequencies - 1)) < FREQ_TOL


def test_top_free_frequencies_equal_ours(exported):
    flex, path = exported
    s = _system(path, top_joint=False)
    # ours: the reduced model with only the bottom seat held
    keep = list(range(6, flex.size))
    ref = np.sqrt(scipy.linalg.eigh(flex.stiffness[np.ix_(keep, keep)], flex.mass[np.ix_(keep, keep)],
                                    eigvals_only=True)) / (2 * np.pi)
    f = _frequencies(s["mbs"], len(ref))
    assert len(f) == len(ref)
    assert np.max(np.abs(f / ref - 1)) < FREQ_TOL


def test_static_stress_at_the_end_coil_point_matches_ours(exported):
    flex, path = exported
    dz = -0.01
    s = _system(path)
    mbs = s["mbs"]
    # move the top seat's ground marker by dz: the joint then holds the seat there
    mbs.SetMarkerParameter(s["top_ground_marker"], "localPosition", list(s["top_centre"] + [0.0, 0.0, dz]))
    mbs.Assemble()
    settings = exu.SimulationSettings()
    settings.staticSolver.newton.relativeTolerance = 1e-12
    settings.staticSolver.newton.absoluteTolerance = 1e-6
    settings.staticSolver.numberOfLoadSteps = 1
    settings.solutionSettings.writeSolutionToFile = False  # no solution/ folder in the working directory
    exu.SolveStatic(mbs, settings)
    p = flex.point_names.index("lower_1.2coils_inner")
    # Our gauge is interpolated inside its element from the support nodes: take Exudyn's nodal
    # stresses at the same nodes with the same weights.
    nodal = [np.asarray(mbs.GetObjectOutputSuperElement(s["spring"]["object"], exu.OutputVariableType.StressLocal,
                                                        int(node), configuration=exu.ConfigurationType.Current))
             for node in flex.point_support]
    exudyn_to_ours = [0, 1, 2, 5, 3, 4]  # Exudyn xx, yy, zz, yz, xz, xy -> ours xx, yy, zz, xy, yz, zx
    stacked = np.concatenate([t[exudyn_to_ours] for t in nodal])
    theirs = (flex._point_interpolation @ stacked).reshape(-1, 6)[p][[0, 1, 2, 4, 5, 3]]
    ours = flex.stress(flex.static_state(dz))["components"][p]  # xx, yy, zz, xy, yz, zx
    ours_exudyn_order = ours[[0, 1, 2, 4, 5, 3]]
    scale = np.max(np.abs(ours))
    assert np.max(np.abs(theirs - ours_exudyn_order)) < 0.01 * scale
    vm = lambda c: np.sqrt(0.5 * ((c[0] - c[1]) ** 2 + (c[1] - c[2]) ** 2 + (c[2] - c[0]) ** 2)
                           + 3 * (c[3] ** 2 + c[4] ** 2 + c[5] ** 2))
    assert abs(vm(theirs) / vm(ours_exudyn_order) - 1) < 0.01


def test_sweep_bottom_force_matches_ours_away_from_resonances(exported):
    """A 2 s sine sweep of the top seat (1-200 Hz, faded in over 0.2 s) through the GenericJoint's
    prescribed offset, generalized-alpha without numerical damping at h = 0.125 ms (phase error
    (w h)^2 / 12 = 2e-3 at 200 Hz), against our dynamics engine; 1 % in 0.05 s windows away
    from the constrained modes: 10 % or 2 Hz. (At 3 % the window 75.6-80.6 Hz, just after the
    64 and 72 Hz resonances, differed by 1.3 %: at 100 Hz/s the free ringing of those modes,
    decay time 1/(zeta w) = 0.45 s, dominates there and carries the integrator's period error.)"""
    from coilspring.excitation import LinearSweep
    from coilspring.workbench.sweep_windows import off_resonance_windows, windowed_rms_difference

    flex, loaded = exported
    ex = LinearSweep(amplitude=1e-3, f_start=1.0, f_end=200.0, duration=2.0, fade_in=0.2)
    ours = flex.simulate(ex, sample_rate=2000.0)
    s = _system(loaded, damping=True)
    mbs = s["mbs"]
    drive = lambda mbs_, t, item, par: [0.0, 0.0, float(ex.evaluate(np.array([t]))[0][0]), 0.0, 0.0, 0.0]
    drive_t = lambda mbs_, t, item, par: [0.0, 0.0, float(ex.evaluate(np.array([t]))[1][0]), 0.0, 0.0, 0.0]
    mbs.SetObjectParameter(s["top_joint"], "offsetUserFunction", drive)
    mbs.SetObjectParameter(s["top_joint"], "offsetUserFunction_t", drive_t)
    sensor = mbs.AddSensor(eii.SensorObject(objectNumber=s["bottom_joint"], storeInternal=True,
                                            outputVariableType=exu.OutputVariableType.ForceLocal))
    mbs.Assemble()
    settings = exu.SimulationSettings()
    settings.timeIntegration.endTime = 2.0
    settings.timeIntegration.numberOfSteps = 16000
    settings.timeIntegration.generalizedAlpha.spectralRadius = 1.0
    settings.timeIntegration.newton.relativeTolerance = 1e-10
    settings.timeIntegration.verboseMode = 0
    settings.solutionSettings.writeSolutionToFile = False  # deprecated names, still in 1.13.6
    settings.solutionSettings.sensorsWritePeriod = 5e-4
    exu.SolveDynamic(mbs, settings, solverType=exu.DynamicSolverType.GeneralizedAlpha)
    data = np.asarray(mbs.GetSensorStoredData(sensor))
    theirs = np.interp(ours.t, data[:, 0], data[:, 3])  # z component
    # The joint reports the force on the ground side; its sign is fixed by the quasi-static start.
    start = slice(400, 600)
    sign = np.sign(np.dot(theirs[start], ours.force_bottom[start]))
    theirs = sign * theirs
    windows = off_resonance_windows(ours.frequency, flex.frequencies, 100, start=400, margin_ratio=0.10)
    diff = windowed_rms_difference(ours.force_bottom, theirs, windows)
    worst = int(np.argmax(diff))
    assert diff[worst] <= 0.01, f"{ours.frequency[windows[worst]].min():.1f} Hz: {diff[worst]:.3%}"
    assert len(windows) >= 4
