"""A stand-in model for the workbench tests: the closed-form axial wave of a uniform spring
(shared physics notes: K_p = k beta cot beta, K_t = k beta / sin beta, beta = pi f / f1), with
the verbs every model offers, so the report and CLI can be tested without the real models'
run times. It is not one of the product's models.
"""
from types import SimpleNamespace

import numpy as np

from coilspring.classical import classical_figures
from coilspring.results import HarmonicResponse, Modes

STRESS_POINTS = ("1.2 coils from the lower end", "mid-height")


class AxialWaveModel:
    def __init__(self, spec, n_masses=10, progress=None):
        fig = classical_figures(spec)
        self.k, self.f1, self.eta = fig.rate_textbook, fig.surge_frequency, spec.damping.loss_factor
        self.tau_per_force = fig.shear_stress_per_force
        self.n_masses = n_masses
        if progress:
            progress(0.5, "meshing")
            progress(1.0, "meshing")
        z = np.linspace(0, spec.free_height, 200)
        th = 2 * np.pi * spec.total_coils * z / spec.free_height
        R = spec.mean_diameter / 2
        self.mesh = SimpleNamespace(nodes=np.column_stack([R * np.cos(th), R * np.sin(th), z]))

    def static_stiffness(self):
        return self.k

    def modes(self, count=10, progress=None):
        n = np.arange(1, count + 1)
        nodes = self.mesh.nodes
        s = np.linspace(0, 1, len(nodes))
        shapes = np.zeros((3 * len(nodes), count))
        for j in range(count):
            shapes[2::3, j] = np.sin((j + 1) * np.pi * s)
        return Modes(frequencies=self.f1 * n, labels=["expansion"] * count, shapes=shapes)

    def _wave(self, f, position):
        """Axial force per unit x_b at a height fraction (0 bottom, 1 top)."""
        kc = self.k * (1 + 1j * self.eta)
        beta = np.pi * np.asarray(f, dtype=float) / self.f1 * np.sqrt(self.k / kc)
        beta = np.where(np.abs(beta) < 1e-9, 1e-9, beta)
        return kc * beta * np.cos(beta * position) / np.sin(beta)

    def harmonic(self, frequencies, progress=None):
        f = np.asarray(frequencies, dtype=float)
        stress = {}
        for name, pos in zip(STRESS_POINTS, (0.25, 0.5)):
            comp = np.zeros((f.size, 6), dtype=complex)
            comp[:, 3] = self.tau_per_force * self._wave(f, pos)
            stress[name] = comp
        return HarmonicResponse(frequencies=f, point=self._wave(f, 1.0), transfer=self._wave(f, 0.0), stress=stress)

    def simulate(self, excitation, sample_rate=2000.0, progress=None):
        """Steady periodic response by FFT filtering of a linear sweep (a test fixture only)."""
        t = np.arange(int(excitation.duration * sample_rate)) / sample_rate
        rate = (excitation.f_end - excitation.f_start) / excitation.duration
        x = excitation.amplitude * np.sin(2 * np.pi * (excitation.f_start * t + 0.5 * rate * t ** 2))
        f = np.fft.rfftfreq(t.size, 1 / sample_rate)
        X = np.fft.rfft(x)
        Ft = np.fft.irfft(self._wave(f, 0.0) * X, t.size)
        Fp = np.fft.irfft(self._wave(f, 1.0) * X, t.size)
        if progress:
            progress(1.0, "integrating")
        return SimpleNamespace(t=t, displacement=x, force_top=Fp, force_bottom=Ft)

    def export_vtu(self, path, progress=None):
        with open(path, "w") as fh:
            fh.write('<?xml version="1.0"?><VTKFile type="UnstructuredGrid"></VTKFile>\n')


class SweepExcitation(SimpleNamespace):
    pass


def fake_entry(label):
    """A registry row that builds and calls AxialWaveModel."""
    from coilspring.models.registry import ModelEntry

    return ModelEntry(
        label=label, settings={"coarse": {}, "default": {}, "fine": {}},
        build=lambda spec, settings, progress, cache: AxialWaveModel(spec, progress=progress),
        static_stiffness=lambda m, progress: m.static_stiffness(),
        modes=lambda m, count, progress: m.modes(count=count, progress=progress),
        harmonic=lambda m, f, progress: m.harmonic(f, progress=progress),
        simulate=lambda m, excitation, sample_rate, progress: m.simulate(excitation, sample_rate, progress),
        export_vtu=lambda m, path, fields, progress: m.export_vtu(path, progress=progress))


def install(monkeypatch, names=("chain", "solid")):
    """Makes the registry build AxialWaveModel for these model names, and gives the report a
    sweep excitation without the dynamics engine."""
    from coilspring.models import registry
    from coilspring.report import compute

    for name in names:
        monkeypatch.setitem(registry.MODELS, name, fake_entry(registry.LABELS[name]))
    monkeypatch.setattr(compute, "_sweep_excitation", lambda s: SweepExcitation(
        f_start=s.f_start, f_end=s.f_end, duration=s.duration, amplitude=s.amplitude))
