"""The spring FMU between two masses, driven through fmpy, against the massless linear spring.

A quarter car of a bogie: an unsprung mass (axle box) on a track stiffness excited by a vertical
track sweep, the spring FMU (the chain with coil contact, preloaded by the sprung mass's weight)
and the sprung mass (the bogie frame's share) on top. The co-simulation loop is the one a
multibody code runs (docs/fmu.md): the masses advance over the step with the spring force at its
start, then the FMU gets the seats' motion at the step's end and returns the force there. The
same loop with F = F0 + k (z_u - z_s) (the massless linear spring) is the comparison.

    .venv/bin/python examples/fmu_quarter_car.py [--plot]
"""
import argparse
import tempfile
from pathlib import Path

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

import coilspring as cs
from coilspring.excitation import LinearSweep
from coilspring.io.fmu import export_fmu
from coilspring.io.reduced_model import ReducedModelFile

G = 9.81
M_UNSPRUNG, K_TRACK = 100.0, 1.0e8   # axle-box share [kg], track stiffness [N/m]
H = 1e-4                             # communication step [s]
PRELOAD_SHARE = 0.6                  # static deflection / travel to solid: the sprung mass is chosen for it


def run(force_of, road, n, m_sprung):
    """Symplectic Euler for the two masses, z from the static equilibrium (gravity balanced by
    the preload). force_of(t, z_u, v_u, z_s, v_s) -> (force on the unsprung, on the sprung mass)
    at the end of each step."""
    z_u = v_u = z_s = v_s = 0.0
    f_u, f_s = force_of(0.0, 0.0, 0.0, 0.0, 0.0, first=True)
    weight = m_sprung * G
    out = np.zeros((n, 3))
    for k in range(1, n):
        a_u = (K_TRACK * (road[k - 1] - z_u) + f_u + weight) / M_UNSPRUNG  # the track carries the preload
        a_s = (f_s - weight) / m_sprung
        v_u += H * a_u
        v_s += H * a_s
        z_u += H * v_u
        z_s += H * v_s
        f_u, f_s = force_of(k * H, z_u, v_u, z_s, v_s)
        out[k] = (z_s, a_s, f_s)
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--plot", action="store_true")
    args = ap.parse_args()
    spec = cs.presets.paper()
    chain = cs.ChainModel(spec, n_masses=20, contact=True)
    k = chain.static_stiffness()
    preload = PRELOAD_SHARE * cs.classical_figures(spec).travel_to_solid * k
    m_sprung = preload / G
    duration = 2.0
    n = int(duration / H) + 1
    t = np.arange(n) * H
    road = LinearSweep(2e-3, 1.0, 40.0, duration, fade_in=0.1).evaluate(t)[0]

    with tempfile.TemporaryDirectory() as tmp:
        fmu_path = export_fmu(ReducedModelFile.from_chain(chain), Path(tmp) / "spring.fmu", fmi_version=2,
                              preload_force=preload)
        md = read_model_description(fmu_path)
        vr = {v.name: v.valueReference for v in md.modelVariables}
        fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(fmu_path), modelIdentifier=md.coSimulation.modelIdentifier,
                        instanceName="spring")
        fmu.instantiate()
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        inputs = [vr[name] for name in ("bottom.uz", "bottom.vz", "top.uz", "top.vz")]
        outputs = [vr["bottom.Fz"], vr["top.Fz"]]

        def spring_fmu(time, z_u, v_u, z_s, v_s, first=False):
            if not first:   # the motion at the step's end, then the step (docs/fmu.md)
                fmu.setReal(inputs, [z_u, v_u, z_s, v_s])
                fmu.doStep(time - H, H)
            return tuple(fmu.getReal(outputs))

        with_fmu = run(spring_fmu, road, n, m_sprung)
        fmu.terminate()
        fmu.freeInstance()

    def linear(time, z_u, v_u, z_s, v_s, first=False):
        f = preload + k * (z_u - z_s)   # compression pushes the top up and the bottom down
        return -f, f

    with_linear = run(linear, road, n, m_sprung)
    print(f"quarter car: sprung mass {m_sprung:.0f} kg on one paper spring (k = {k / 1e3:.0f} N/mm, "
          f"preload {preload / 1e3:.1f} kN), track sweep 1-40 Hz, 2 mm")
    for label, r in (("spring FMU (chain, coil contact)", with_fmu), ("linear massless spring", with_linear)):
        print(f"{label:<34} body acceleration rms {np.sqrt(np.mean(r[:, 1] ** 2)):7.3f} m/s^2, "
              f"peak {np.abs(r[:, 1]).max():7.3f} m/s^2, body displacement peak {1e3 * np.abs(r[:, 0]).max():6.3f} mm")
    if args.plot:
        import matplotlib.pyplot as plt

        plt.plot(t, with_fmu[:, 1], label="spring FMU")
        plt.plot(t, with_linear[:, 1], label="linear spring", alpha=0.7)
        plt.xlabel("t [s]"), plt.ylabel("body acceleration [m/s²]"), plt.legend()
        plt.show()


if __name__ == "__main__":
    main()
