"""The FMI 2.0 / 3.0 co-simulation FMUs through fmpy: validation, a sampled sine sweep at
10 kHz communication against the model's simulate() on the same sampled input, independent
instances, rollback, bad input, and a fresh environment with fmpy only (coilspring absent)."""
import importlib.metadata
import os
import subprocess
import sys
import zipfile
from ctypes import byref

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.validation import validate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (FMU2Slave, calloc, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                       fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, free)
from fmpy.fmi3 import FMU3Slave, fmi3LogMessageCallback

from coilspring.io.fmu import export_fmu
from coilspring.io.reduced_model import ReducedModelFile
from force_element_cases import TRAVEL, beam, chain, contact_window, flexible, reference, sampled_sweep

FS = 10_000.0   # communication rate of the sweep [Hz]


@pytest.fixture(scope="module")
def models():
    return {"chain": chain(contact=True), "flexible": flexible(), "beam": beam()}


@pytest.fixture(scope="module")
def fmus(models, tmp_path_factory):
    d = tmp_path_factory.mktemp("fmu")
    out = {}
    build = {"chain": ReducedModelFile.from_chain, "flexible": ReducedModelFile.from_flexible,
             "beam": ReducedModelFile.from_beam}
    for name, model in models.items():
        rm = build[name](model)
        for version in (2, 3):
            out[name, version] = export_fmu(rm, d / f"{name}{version}.fmu", fmi_version=version,
                                            dofs="axial" if name == "chain" else "all")
    return out


class Driven:
    """One FMU instance driven by fmpy's FMU2Slave / FMU3Slave; log messages are collected."""

    def __init__(self, path, version, name="spring", unzip=None):
        self.md = read_model_description(path)
        self.version, self.log = version, []
        self.unzip = unzip or extract(path)
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        mid = self.md.coSimulation.modelIdentifier
        if version == 2:
            self.fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=self.unzip, modelIdentifier=mid, instanceName=name)
            cb = fmi2CallbackFunctions()
            cb.logger = fmi2CallbackLoggerTYPE(lambda env, inst, status, cat, msg: self.log.append((status, msg.decode())))
            cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
            cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
            self.callbacks = cb
            self.fmu.instantiate(callbacks=cb)
        else:
            self.fmu = FMU3Slave(guid=self.md.guid, unzipDirectory=self.unzip,
                                 modelIdentifier=mid, instanceName=name)
            self.fmu.instantiate(logMessage=lambda env, status, cat, msg: self.log.append((status, msg.decode())))

    def set(self, names, values):
        vrs = [self.vr[n] for n in names]
        (self.fmu.setReal if self.version == 2 else self.fmu.setFloat64)(vrs, list(values))

    def get(self, names):
        vrs = [self.vr[n] for n in names]
        return np.array((self.fmu.getReal if self.version == 2 else self.fmu.getFloat64)(vrs))

    def initialize(self, x0=0.0, v0=0.0, preload=0.0):
        if self.version == 2:
            self.fmu.setupExperiment(startTime=0.0)
            self.fmu.enterInitializationMode()
        else:
            self.fmu.enterInitializationMode(startTime=0.0)
        self.set(["preload.deflection", "top.uz", "top.vz"], [preload, x0, v0])
        self.fmu.exitInitializationMode()

    def step(self, t, h, x, v):
        self.set(["top.uz", "top.vz"], [x, v])
        self.fmu.doStep(t, h)
        return self.get(["top.Fz", "bottom.Fz"])

    def sweep(self, t, x, v, preload):
        self.initialize(x[0], v[0], preload)
        F = [self.get(["top.Fz", "bottom.Fz"])]
        for k in range(1, len(t)):
            F.append(self.step(t[k - 1], t[k] - t[k - 1], x[k], v[k]))
        return np.array(F)

    def close(self):
        self.fmu.terminate()
        self.fmu.freeInstance()


@pytest.mark.parametrize("version", [2, 3])
@pytest.mark.parametrize("name", ["chain", "flexible", "beam"])
def test_validate_fmu_finds_no_problem(fmus, name, version):
    assert validate_fmu(str(fmus[name, version])) == []
    with zipfile.ZipFile(fmus[name, version]) as z:
        names = z.namelist()
    assert "resources/model.csrm" in names
    assert f"binaries/{'linux64' if version == 2 else 'x86_64-linux'}/coilspring_spring.so" in names


@pytest.mark.parametrize("version", [2, 3])
@pytest.mark.parametrize("name", ["chain", "flexible", "beam"])
def test_sweep_through_fmpy_equals_simulate(models, fmus, name, version):
    """1-200 Hz sweep sampled at 10 kHz; inputs set before doStep(t, h) are the motion at t + h.
    The beam: its Craig-Bampton reduction (the one its simulate() integrates), all 12 seat DOFs
    as inputs, the top seat moved axially."""
    preload, amp, duration = ((0.8 * TRAVEL, 0.25 * TRAVEL, 0.15) if name == "chain" else (0.0, 1e-3, 0.25))
    # With contact only the contact window is compared (the first 4 ms of contact events).
    t, x, v = sampled_sweep(FS, duration, amp, record=0.05 if name == "chain" else None)
    r = reference(models[name], t, x, preload)
    w = contact_window(t, r)   # the whole record without contact
    d = Driven(fmus[name, version], version)
    F = d.sweep(t, x, v, preload)
    d.close()
    peak = max(np.abs(r.force_top).max(), np.abs(r.force_bottom).max())
    assert np.abs(F[:w, 0] + r.force_top[:w]).max() <= 1e-6 * peak
    assert np.abs(F[:w, 1] - r.force_bottom[:w]).max() <= 1e-6 * peak
    if name == "chain":
        assert len(r.events) > 10 and w < len(t)   # the sweep runs the coils into contact


def test_two_instances_are_independent(fmus):
    t, x, v = sampled_sweep(FS, 0.1, 0.2 * TRAVEL, 20.0, 150.0, record=0.04)
    path = fmus["chain", 2]
    alone = Driven(path, 2, "alone")
    ref_a = alone.sweep(t, x, v, 0.8 * TRAVEL)
    alone.close()
    a, b = Driven(path, 2, "a"), Driven(path, 2, "b")
    a.initialize(x[0], v[0], 0.8 * TRAVEL)
    b.initialize(0.0, 0.0, 0.5 * TRAVEL)
    Fa = [a.get(["top.Fz", "bottom.Fz"])]
    for k in range(1, len(t)):
        Fa.append(a.step(t[k - 1], t[k] - t[k - 1], x[k], v[k]))
        b.step(t[k - 1], t[k] - t[k - 1], -x[k], -v[k])      # the other instance moves differently
    np.testing.assert_array_equal(np.array(Fa), ref_a)
    a.close(), b.close()


@pytest.mark.parametrize("version", [2, 3])
def test_get_state_step_set_state_step_gives_the_same(fmus, version):
    t, x, v = sampled_sweep(FS, 0.05, 0.2 * TRAVEL, 50.0, 150.0)
    d = Driven(fmus["chain", version], version)
    d.sweep(t, x, v, 0.85 * TRAVEL)
    fmu = d.fmu
    state = fmu.getFMUstate() if version == 2 else fmu.getFMUState()
    h = 1.0 / FS
    first = d.step(t[-1], h, 0.9 * x[-1], 0.0)
    later = d.step(t[-1] + h, h, 0.5 * x[-1], 0.0)
    (fmu.setFMUstate if version == 2 else fmu.setFMUState)(state)
    assert np.array_equal(d.step(t[-1], h, 0.9 * x[-1], 0.0), first)
    assert np.array_equal(d.step(t[-1] + h, h, 0.5 * x[-1], 0.0), later)
    # Serialized and back: the same again.
    if version == 2:
        blob = fmu.serializeFMUstate(state)
        fmu.setFMUstate(fmu.deSerializeFMUstate(blob))
    else:
        blob = fmu.serializeFMUState(state)
        fmu.setFMUState(fmu.deserializeFMUState(blob))
    assert np.array_equal(d.step(t[-1], h, 0.9 * x[-1], 0.0), first)
    d.close()


@pytest.mark.parametrize("version", [2, 3])
def test_bad_input_gives_an_error_status_and_a_logged_message(fmus, version, tmp_path):
    d = Driven(fmus["chain", version], version)
    d.initialize()
    with pytest.raises(FMICallException, match="error"):
        d.set(["top.uz"], [float("nan")])
    assert "must be finite" in d.log[-1][1] and d.log[-1][0] == 3
    with pytest.raises(FMICallException, match="error"):
        d.fmu.doStep(0.0, -1e-3)
    assert "communicationStepSize" in d.log[-1][1]
    d.step(0.0, 1e-3, 0.0, 0.0)     # still usable afterwards
    d.close()

    for damage in ("missing", "corrupted"):
        unzip = extract(fmus["chain", version])
        model = os.path.join(unzip, "resources", "model.csrm")
        if damage == "missing":
            os.remove(model)
        else:
            data = bytearray(open(model, "rb").read())
            data[len(data) // 2] ^= 0xFF
            open(model, "wb").write(bytes(data))
        log = []
        with pytest.raises(Exception, match="instantiate"):
            e = Driven.__new__(Driven)
            e.log = log
            Driven.__init__(e, fmus["chain", version], version, unzip=unzip)
        assert any(("cannot be opened" if damage == "missing" else "checksum mismatch") in m for _, m in e.log)


def _fmpy_only_site(tmp_path):
    """A folder with fmpy and the distributions it requires (recursively), nothing else."""
    site = tmp_path / "site"
    site.mkdir()
    seen, todo = set(), ["fmpy"]
    while todo:
        name = todo.pop()
        try:
            dist = importlib.metadata.distribution(name)
        except importlib.metadata.PackageNotFoundError:
            continue
        key = dist.metadata["Name"].lower().replace("_", "-")
        if key in seen:
            continue
        seen.add(key)
        for req in dist.requires or []:
            if "extra ==" not in req:
                todo.append(req.split(";")[0].split("[")[0].split("<")[0].split(">")[0].split("=")[0].split("!")[0]
                            .split("~")[0].strip())
        for f in dist.files or []:
            top = f.parts[0]
            src = dist.locate_file(top)
            if top.endswith(".dist-info") or top == ".." or top.endswith(".pth") or top.startswith("__"):
                continue
            if src.exists() and not (site / top).exists():
                (site / top).symlink_to(src)
    assert "coilspring" not in seen
    return site


def test_fresh_environment_with_fmpy_only_runs_the_fmu(fmus, tmp_path):
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True)
    py = venv / "bin" / "python"
    purelib = subprocess.run([str(py), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                             check=True, capture_output=True, text=True).stdout.strip()
    with open(os.path.join(purelib, "fmpy_only.pth"), "w") as f:
        f.write(str(_fmpy_only_site(tmp_path)) + "\n")
    script = (
        "import importlib.util, sys\n"
        "assert importlib.util.find_spec('coilspring') is None, 'coilspring is importable'\n"
        "import numpy as np\nfrom fmpy import simulate_fmu\n"
        "t = np.linspace(0, 0.2, 201)\n"
        "sig = np.array(list(zip(t, 1e-3 * np.sin(2 * np.pi * 20 * t), 2e-3 * np.pi * 20 * np.cos(2 * np.pi * 20 * t))),"
        " dtype=[('time', float), ('top.uz', float), ('top.vz', float)])\n"
        f"for path in {[str(fmus['chain', 2]), str(fmus['chain', 3])]!r}:\n"
        "    r = simulate_fmu(path, stop_time=0.2, output_interval=1e-3, input=sig, output=['top.Fz', 'bottom.Fz'])\n"
        "    assert np.all(np.isfinite(r['top.Fz'])) and np.abs(r['top.Fz']).max() > 0\n"
        "print('ok')\n")
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "COILSPRING_FMU_BINARY")}
    out = subprocess.run([str(py), "-c", script], capture_output=True, text=True, env=env, cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip().endswith("ok")
