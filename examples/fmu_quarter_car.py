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
from fmpy.fmi3 import FMU3Slave

import coilspring as cs
from coilspring.excitation import LinearSweep
from coilspring.io.fmu import export_fmu
from coilspring.io.reduced_model import ReducedModelFile

G = 9.81
M_UNSPRUNG, K_TRACK = 100.0, 1.0e8   # axle-box share [kg], track stiffness [N/m]
# Communication step [s]. The loop is explicit (the masses advance with the force at the step's
# start) and the FMU's force includes the inertia of the spring's end masses from the seats'
# acceleration, so the step must be short: 1e-4 s is stable and accurate, 1e-3 s diverges.
H = 1e-4
PRELOAD_SHARE = 0.6                  # static deflection / travel to solid: the sprung mass is chosen for it


def run(force_of, road, n, m_sprung, h=H):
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
        v_u += h * a_u
        v_s += h * a_s
        z_u += h * v_u
        z_s += h * v_s
        f_u, f_s = force_of(k * h, z_u, v_u, z_s, v_s)
        out[k] = (z_s, a_s, f_s)
    return out


def quarter_car(duration=2.0, f0=1.0, f1=40.0, amplitude=2e-3, n_masses=20, fmi_version=2, step=H):
    """The quarter car with the spring FMU and with the linear spring over a track sweep f0-f1 Hz
    (communication step `step`).
    Returns (t, with_fmu, with_linear, info): per step the body displacement, body acceleration
    and spring force on the body (columns), and the set-up (sprung mass, k, preload)."""
    spec = cs.presets.paper()
    chain = cs.ChainModel(spec, n_masses=n_masses, contact=True)
    k = chain.static_stiffness()
    preload = PRELOAD_SHARE * cs.classical_figures(spec).travel_to_solid * k
    m_sprung = preload / G
    n = int(round(duration / step)) + 1
    t = np.arange(n) * step
    road = LinearSweep(amplitude, f0, f1, duration, fade_in=min(0.1, 0.25 * duration)).evaluate(t)[0]

    with tempfile.TemporaryDirectory() as tmp:
        fmu_path = export_fmu(ReducedModelFile.from_chain(chain), Path(tmp) / "spring.fmu", fmi_version=fmi_version,
                              preload_force=preload)
        md = read_model_description(fmu_path)
        vr = {v.name: v.valueReference for v in md.modelVariables}
        fmu = (FMU2Slave if fmi_version == 2 else FMU3Slave)(
            guid=md.guid, unzipDirectory=extract(fmu_path), modelIdentifier=md.coSimulation.modelIdentifier,
            instanceName="spring")
        fmu.instantiate()
        if fmi_version == 2:
            fmu.setupExperiment(startTime=0.0)
            fmu.enterInitializationMode()
        else:
            fmu.enterInitializationMode(startTime=0.0)
        fmu.exitInitializationMode()
        set_real, get_real = (fmu.setReal, fmu.getReal) if fmi_version == 2 else (fmu.setFloat64, fmu.getFloat64)
        inputs = [vr[name] for name in ("bottom.uz", "bottom.vz", "top.uz", "top.vz")]
        outputs = [vr["bottom.Fz"], vr["top.Fz"]]

        def spring_fmu(time, z_u, v_u, z_s, v_s, first=False):
            if not first:   # the motion at the step's end, then the step (docs/fmu.md)
                set_real(inputs, [z_u, v_u, z_s, v_s])
                fmu.doStep(time - step, step)
            return tuple(get_real(outputs))

        with_fmu = run(spring_fmu, road, n, m_sprung, step)
        fmu.terminate()
        fmu.freeInstance()

    def linear(time, z_u, v_u, z_s, v_s, first=False):
        f = preload + k * (z_u - z_s)   # compression pushes the top up and the bottom down
        return -f, f

    with_linear = run(linear, road, n, m_sprung, step)
    info = dict(m_sprung=m_sprung, k=k, preload=preload, spring_mass=cs.classical_figures(spec).mass_total)
    return t, with_fmu, with_linear, info


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--plot", action="store_true")
    args = ap.parse_args()
    t, with_fmu, with_linear, info = quarter_car()
    m_sprung, k, preload = info["m_sprung"], info["k"], info["preload"]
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
