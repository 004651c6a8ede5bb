"""Issue 20: the nine defects found under bad input and faults, one test (or more) each, and the
fault handling that goes with them (memory estimates, atomic writes, Ctrl-C, saved files).

Memory tests run in a subprocess under RLIMIT_AS (ulimit -v), so that they mean the same on a
laptop and on a machine with a terabyte of memory, and can never actually exhaust the host.
"""
import json
import os
import signal
import subprocess
import sys
import time
import warnings
import zipfile
from pathlib import Path

import numpy as np
import pytest

import coilspring
import coilspring.cli as cli
from coilspring import InsufficientMemoryError, InvalidParameterError, presets
from coilspring.spec import load_spec, path_safe_name

from reliability_helpers import ROOT, run_cli, run_python, saved_flexible_model

GiB = 1024 ** 3


def one_line_error(proc_or_code, err=None):
    code, err = (proc_or_code.returncode, proc_or_code.stderr) if err is None else (proc_or_code, err)
    lines = err.strip().splitlines()
    assert code == 2 and lines and lines[-1].startswith("coilspring: error:"), err
    assert "Traceback" not in err, err
    return lines[-1]


# --------------------------------------------------------------------------- 1. booleans as moduli

def test_boolean_elastic_constants_are_rejected():
    with pytest.raises(InvalidParameterError, match="material.shear_modulus: must be a number, got True"):
        coilspring.Material(shear_modulus=True, poisson_ratio=0.3)
    with pytest.raises(InvalidParameterError, match="material.poisson_ratio: must be a number, got False"):
        coilspring.Material(youngs_modulus=206e9, poisson_ratio=False)


def test_boolean_modulus_in_a_toml_file_is_rejected(tmp_path):
    text = (ROOT / "examples" / "paper.toml").read_text()
    assert "shear_modulus" in text
    lines = [("shear_modulus = true" if line.strip().startswith("shear_modulus") else line)
             for line in text.splitlines()]
    (tmp_path / "s.toml").write_text("\n".join(lines) + "\n")
    with pytest.raises(InvalidParameterError, match="material.shear_modulus: must be a number, got True"):
        load_spec(tmp_path / "s.toml")


def test_cpp_validation_rejects_a_modulus_of_one_pascal():
    """Defence in depth: a modulus of 1 Pa (what True became) fails the C++ plausibility range."""
    with pytest.raises(InvalidParameterError, match=r"material.shear_modulus: must be in \[1e\+06, 1e\+13\] Pa"):
        coilspring.Material(shear_modulus=1.0, poisson_ratio=0.3)
    with pytest.raises(InvalidParameterError, match=r"material.density: must be in \[100, 100000\]"):
        coilspring.Material(shear_modulus=78.5e9, poisson_ratio=0.3, density=1.0)


# --------------------------------------------------------------------------- 2. names becoming paths

@pytest.mark.parametrize("name, safe", [("../../evil", "evil"), ("..", "spring"), ("a/b\\c", "a_b_c"),
                                        ("paper", "paper"), ("Feder 1 (neu)", "Feder_1_neu"), ("/etc/x", "etc_x")])
def test_path_safe_name(name, safe):
    assert path_safe_name(name) == safe


def test_report_default_folder_stays_inside_the_working_folder(tmp_path, monkeypatch, capsys):
    work = tmp_path / "work"
    work.mkdir()
    spec = presets.paper().replace(name="../../escaped")
    coilspring.save_spec(spec, work / "s.json")
    monkeypatch.chdir(work)
    code = cli.main(["report", "s.json", "--models", "linear", "--no-sweep", "--quiet"])
    assert code == 0, capsys.readouterr().err
    assert (work / "coilspring-report-escaped" / "index.html").is_file()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["work"]


def test_control_characters_in_a_name_are_rejected():
    with pytest.raises(InvalidParameterError, match="name: must be 1..100 printable characters"):
        presets.paper().replace(name="a\x00b")
    with pytest.raises(InvalidParameterError, match="name: must be a string"):
        presets.paper().replace(name=3)


# --------------------------------------------------------------------------- 3, 4. memory

def test_huge_simulation_is_refused_before_allocating():
    """simulate(duration=1e6) once grew to 15 GB before bad_alloc; now refused at once, under a
    4 GiB address-space limit, with the estimate and the option to lower."""
    code = """
import time, coilspring
from coilspring.excitation import LinearSweep
m = coilspring.ChainModel(coilspring.presets.paper(), n_masses=12)
start = time.perf_counter()
try:
    m.simulate(LinearSweep(amplitude=1e-3, f_start=1.0, f_end=200.0, duration=1e6), duration=1e6)
except coilspring.InsufficientMemoryError as err:
    print("REFUSED", round(time.perf_counter() - start, 3), err)
"""
    r = run_python(code, address_space=4 * GiB)
    assert "REFUSED" in r.stdout, r.stdout + r.stderr
    message = r.stdout
    assert "duration:" in message and "needs about" in message and "available" in message
    assert "lower duration or sample_rate" in message
    assert "address space free (ulimit -v)" in message
    assert float(message.split()[1]) < 5.0  # refused, not computed


def test_huge_mesh_is_refused_before_meshing():
    """MeshOptions(600, 2000) is inside the per-option ranges but would need terabytes."""
    with pytest.raises(InsufficientMemoryError, match="mesh: the solid mesh and its matrices .* needs about .*TiB|"
                                                      "mesh: the solid mesh and its matrices .* needs about"):
        coilspring.SolidModel(presets.paper(), mesh=coilspring.models.solid.MeshOptions(600, 2000))


def test_cli_sweep_with_a_huge_duration_is_one_line():
    r = run_cli("sweep", "--duration", "1e9", "--quiet", address_space=4 * GiB)
    line = one_line_error(r)
    assert "--duration:" in line and "needs about" in line and "lower --duration or --sample-rate" in line


def test_factorization_refused_under_a_memory_limit_with_the_estimate():
    """The factor's size is known after CHOLMOD's analysis: under a limit that leaves room for
    the coarse mesh but not its factor, the error names the factor, the estimate, what is
    available and the mesh options, instead of CHOLMOD's status -2."""
    code = """
import re, coilspring
from coilspring import _core
free = _core.memory_limits().available()
print("FREE", free)
"""
    probe = run_python(code, address_space=8 * GiB)
    free_at_start = int(probe.stdout.split()[1])
    used = 8 * GiB - free_at_start
    # The medium mesh (24 307 nodes): mesh and matrices 440 MB by the estimate (333 MB measured
    # at the peak, 230 MB kept), the factor 29 M entries = 414 MiB. Leave 520 MB: the mesh fits,
    # the factor does not.
    limit = used + 520 * 2 ** 20
    code = """
import coilspring
try:
    coilspring.SolidModel(coilspring.presets.paper(), mesh="medium").static_stiffness()
    print("RAN")
except coilspring.InsufficientMemoryError as err:
    print("REFUSED", err)
except MemoryError as err:
    print("BAD_ALLOC", err)
"""
    r = run_python(code, address_space=limit, timeout=300)
    assert "REFUSED" in r.stdout, r.stdout + r.stderr[-2000:]
    assert "mesh: the sparse Cholesky factor" in r.stdout and "needs about" in r.stdout
    assert "address space free (ulimit -v)" in r.stdout and "section_divisions" in r.stdout


def test_memory_limits_report_the_address_space_limit():
    r = run_python("from coilspring import _core; m = _core.memory_limits(); print(m.address_space_free, "
                   "m.available(), m.describe())", address_space=6 * GiB)
    free, available = (int(v) for v in r.stdout.split()[:2])
    assert 0 < free < 6 * GiB and available <= free
    assert "MemAvailable" in r.stdout and "cgroup" in r.stdout


def test_report_exit_code_says_when_a_model_did_not_fit(tmp_path):
    r = run_cli("report", "--models", "linear,solid", "--mesh", "default", "--no-sweep", "--quiet", "--out",
                str(tmp_path / "r"), address_space=_limit_for_solid(), timeout=300)
    assert r.returncode == 2, r.stdout + r.stderr
    assert "the report is incomplete" in r.stderr and "Traceback" not in r.stderr
    assert (tmp_path / "r" / "index.html").is_file()


def _limit_for_solid():
    probe = run_python("import coilspring.report, coilspring.cli, matplotlib.pyplot\n"
                       "from coilspring import _core; print(_core.memory_limits().available())", address_space=8 * GiB)
    return 8 * GiB - int(probe.stdout.split()[0]) + 520 * 2 ** 20


# --------------------------------------------------------------------------- 5. chain size

def test_chain_maximum_is_1000_masses_checked_before_work():
    start = time.perf_counter()
    with pytest.raises(InvalidParameterError, match=r"n_masses: must be an integer in 3..1000"):
        coilspring.ChainModel(presets.paper(), n_masses=5000)
    assert time.perf_counter() - start < 1.0


# --------------------------------------------------------------------------- 6. unresolved peak

def test_compare_refuses_peak_errors_from_a_record_too_short_for_the_peak():
    """The chain against its own sweep: 5 s cannot resolve the first peak (0.2 Hz bins, peak
    0.4 Hz wide) and gave +262 %; now the peak errors are None with a note. 40 s resolves it
    (8 bins across), and the peak height then agrees to a few per cent."""
    from coilspring.excitation import LinearSweep
    from coilspring.workbench.compare import compare_stiffness, half_power_width, find_peak
    from coilspring.workbench.measured import MeasuredSweep, measured_stiffness

    chain = coilspring.ChainModel(presets.paper(), n_masses=12)
    results = {}
    for duration in (5.0, 40.0):
        r = chain.simulate(LinearSweep(amplitude=1e-3, f_start=1.0, f_end=100.0, duration=duration), sample_rate=1000.0)
        sweep = MeasuredSweep(r.t, r.displacement, r.force_bottom)
        est = measured_stiffness(sweep)
        band = (est.frequencies > 2) & (est.frequencies < 95)
        f = np.linspace(2, 95, 4000)
        h = chain.harmonic(f, damping="viscous")
        results[duration] = compare_stiffness(est.frequencies[band], est.stiffness[band], chain.static_stiffness(),
                                              "chain", chain.static_stiffness(), h.frequencies, h.transfer,
                                              resolution=1.0 / duration)
        width = half_power_width(h.frequencies, h.transfer, find_peak(h.frequencies, h.transfer))
    short, long = results[5.0], results[40.0]
    assert not short.peak_resolved and short.peak_magnitude_error is None and "peak not resolved" in short.note
    assert 4 / width > 5.0  # the note's "record of at least" is above 5 s
    assert long.peak_resolved and abs(long.peak_magnitude_error) < 0.1 and abs(long.peak_frequency_error) < 0.01


# --------------------------------------------------------------------------- 7. saved model files

def _mutated(tmp_path, edit):
    with np.load(saved_flexible_model()) as z:
        d = {k: z[k] for k in z.files}
    edit(d)
    path = tmp_path / "m.npz"
    np.savez(path, **d)
    return path


def _file(path, data):
    path.write_bytes(data)
    return path


@pytest.mark.parametrize("make, message", [
    (lambda p: p / "missing.npz", "no such file"),
    (lambda p: p, "is a directory"),
    (lambda p: _file(p / "e.npz", b""), "is empty"),
    (lambda p: _file(p / "t.npz", saved_flexible_model().read_bytes()[:5000]), "truncated or corrupted"),
    (lambda p: _file(p / "x.npz", b"hello, not a zip" * 10), "truncated or corrupted"),
])
def test_load_rejects_bad_files_naming_the_problem(tmp_path, make, message):
    with pytest.raises(InvalidParameterError, match=message):
        coilspring.FlexibleModel.load(make(tmp_path))


@pytest.mark.parametrize("edit, message", [
    (lambda d: d.pop("stiffness"), "lacks the array 'stiffness'"),
    (lambda d: d.__setitem__("format", np.array("coilspring.models.flexible/9")), "format version '9'"),
    (lambda d: d.__setitem__("format", np.array("something else")), "not a coilspring.models.flexible/1 file"),
    (lambda d: d["mass"].__setitem__((0, 0), np.nan), "'mass' has NaN"),
    (lambda d: d.__setitem__("stiffness", d["stiffness"][:-1]), r"'stiffness' must have shape"),
    (lambda d: d.__setitem__("frequencies_hz", d["frequencies_hz"][:-1]), "'frequencies_hz' must have shape"),
    (lambda d: d.__setitem__("mesh_elements", d["mesh_elements"] + 10 ** 6), "'mesh_elements' must index"),
    (lambda d: d.__setitem__("interface_count", np.array(0)), "'interface_count' must be in"),
    (lambda d: d.__setitem__("spec_json", np.array('{"wire_diameter": true}')), "'spec_json' is not a valid"),
    (lambda d: d.__setitem__("mass", d["mass"].astype(str)), "'mass' must be numeric"),
])
def test_load_rejects_bad_arrays_naming_them(tmp_path, edit, message):
    with pytest.raises(InvalidParameterError, match=message):
        coilspring.FlexibleModel.load(_mutated(tmp_path, edit))


def test_save_is_atomic_and_a_killed_save_leaves_no_file(tmp_path, monkeypatch):
    model = coilspring.FlexibleModel.load(saved_flexible_model())
    path = tmp_path / "m.npz"
    model.save(path)
    first = path.read_bytes()

    def killed(*args, **kwargs):
        raise KeyboardInterrupt
    monkeypatch.setattr(np, "savez", killed)
    with pytest.raises(KeyboardInterrupt):
        model.save(path)
    assert path.read_bytes() == first  # the old file, untouched
    assert sorted(p.name for p in tmp_path.iterdir()) == ["m.npz"]  # no temporary left


# --------------------------------------------------------------------------- 8. Ctrl-C

def _default_sigint():
    # A test runner started in the background inherits SIGINT ignored, and so would the CLI:
    # give it the disposition a terminal gives.
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _maps(pid):
    try:
        return Path(f"/proc/{pid}/maps").read_text()
    except OSError:
        return ""


def _interrupt_after(argv, marker, cwd):
    """Starts the CLI, waits for ``marker`` on its stderr (the work has begun), sends SIGINT."""
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1", PYTHONPATH=str(ROOT / "python"))
    p = subprocess.Popen([sys.executable, "-m", "coilspring", *argv], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         text=True, env=env, cwd=cwd, preexec_fn=_default_sigint)
    deadline = time.time() + 60
    seen = ""
    if marker:
        while marker not in seen and time.time() < deadline and p.poll() is None:
            seen += p.stderr.readline()
        time.sleep(0.5)
    else:  # no line to wait for: wait until the C++ module is loaded, then 3 s into the work
        while time.time() < deadline and p.poll() is None and "_core.cpython" not in _maps(p.pid):
            time.sleep(0.05)
        time.sleep(3.0)
    assert p.poll() is None, "the command ended before it could be interrupted"
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=60)
    return p.returncode, seen + err


def test_ctrl_c_during_cpp_work_exits_130_without_traceback(tmp_path):
    # The flexible spring over 600 s of sweep: its build (about 3 s here) and about 5 s of exact
    # integration, C++ throughout; interrupted 3 s in. (The chain's 2000 s sweep, used before,
    # now integrates in 1.8 s: the interrupt could land after the C++ work.)
    code, err = _interrupt_after(["sweep", "--duration", "600", "--model", "flexible"], "", tmp_path)
    assert code == 130, err
    assert "coilspring: interrupted" in err and "Traceback" not in err


def test_ctrl_c_during_python_work_exits_130_without_traceback(tmp_path):
    # A measured file big enough that reading it (Python) takes seconds.
    n = 1_500_000
    t = np.arange(n) / 1000.0
    with open(tmp_path / "big.csv", "w") as f:
        f.write("time,displacement,force\n")
        f.write("\n".join(f"{v:.6f},0.001,1.0" for v in t))
    code, err = _interrupt_after(["compare", str(tmp_path / "big.csv"), "--models", "linear"], "reading big.csv",
                                 tmp_path)
    assert code == 130, err
    assert "coilspring: interrupted" in err and "Traceback" not in err


# --------------------------------------------------------------------------- 9. the smaller ones

def _paper_dict():
    return presets.paper().to_dict()


def test_missing_material_and_damping_tables_warn_with_the_defaults():
    d = _paper_dict()
    del d["material"], d["damping"]
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        spec = coilspring.SpringSpec.from_dict(d)
    texts = [str(w.message) for w in caught]
    assert any(t.startswith("material: no [material] table") and "78.5 GPa" in t for t in texts), texts
    assert any(t.startswith("damping: no [damping] table") for t in texts), texts
    assert spec.material.shear_modulus == 78.5e9


@pytest.mark.parametrize("changes, field", [
    (dict(free_height=100.0), "free_height: too large: the end pitch"),
    (dict(total_coils=0.1, active_coils=0.1), "total_coils: must be in \\[1, 1000\\]"),
    (dict(active_coils=0.5), "active_coils: must be in \\[1, 1000\\]"),
    (dict(active_pitch=2.0, free_height=2.0 * 3.8 + 0.5), "active_pitch: must be <= pi \\* mean_diameter"),
    (dict(wire_diameter=2.0, mean_diameter=8.0, active_pitch=2.5, free_height=12.0), "wire_diameter: must be in"),
    (dict(total_coils=5000.0, active_coils=4999.0), "total_coils: must be in"),
])
def test_absurd_springs_fail_validation_with_their_limit(changes, field):
    with pytest.raises(InvalidParameterError, match=field):
        presets.paper().replace(**changes)


def test_spec_that_is_a_directory_is_named_so(tmp_path):
    (tmp_path / "d.toml").mkdir()
    with pytest.raises(InvalidParameterError, match="is a directory"):
        load_spec(tmp_path / "d.toml")


def test_tiny_element_size_is_blamed_on_element_size():
    with pytest.raises(InvalidParameterError, match="element_size: too small for this spring.*use at least"):
        coilspring.SolidModel(presets.paper(), mesh=coilspring.models.solid.MeshOptions(element_size=1e-5))


@pytest.mark.parametrize("argv, fragment", [
    (["--band", "200:1"], "--band: need 0 <= F0 < F1"),
    (["--min-coherence", "2"], "--min-coherence: must be in [0, 1)"),
    (["--segment", "0"], "--segment: must be a number > 0"),
    (["--models", "nosuch"], "--models: unknown model 'nosuch'"),
])
def test_compare_options_are_checked_before_the_file_is_read(tmp_path, capsys, argv, fragment):
    # The file does not exist: the option error must come first.
    code = cli.main(["compare", str(tmp_path / "none.csv"), *argv])
    line = one_line_error(code, capsys.readouterr().err)
    assert fragment in line


def test_out_that_is_a_file_is_refused_before_computing(tmp_path, capsys):
    (tmp_path / "f").write_text("x")
    code = cli.main(["report", "--models", "linear", "--out", str(tmp_path / "f"), "--quiet"])
    assert "--out: " in one_line_error(code, capsys.readouterr().err)
    code = cli.main(["modes", "--models", "linear", "--csv", str(tmp_path / "nodir" / "x.csv"), "--quiet"])
    assert "--csv: the folder" in one_line_error(code, capsys.readouterr().err)


def test_os_errors_have_no_errno_text(tmp_path, capsys, monkeypatch):
    def denied(args):
        raise PermissionError(13, "Permission denied", str(tmp_path / "x"))
    monkeypatch.setattr(cli.commands, "modes", denied)
    code = cli.main(["modes", "--models", "linear"])
    line = one_line_error(code, capsys.readouterr().err)
    assert "[Errno" not in line and "Permission denied" in line and str(tmp_path / "x") in line


def test_frequency_range_too_long_is_refused_before_allocating(capsys):
    code = cli.main(["stiffness", "--models", "linear", "--frequencies", "1:1e12:1e-3"])
    assert "more than 100000 frequencies" in one_line_error(code, capsys.readouterr().err)


def test_a_large_csv_needs_about_its_own_size_in_memory(tmp_path):
    """The CSV reader keeps float64 columns only: reading a 20 MB file raises the peak memory by
    less than 1.5 times the file size (it was 17 times: 5.3 GB for 316 MB; docs/reliability.md
    has the 312 MB measurement)."""
    n = 700_000
    path = tmp_path / "s.csv"
    rng = np.random.default_rng(1)
    np.savetxt(path, np.column_stack([np.arange(n) * 1e-4, rng.normal(size=n), rng.normal(size=n)]),
               delimiter=",", header="time,displacement,force", comments="", fmt="%.9g")
    size = path.stat().st_size
    code = f"""
import resource
from coilspring.workbench.measured import load_sweep_csv
before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
s = load_sweep_csv({str(path)!r})
after = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
print(len(s.t), after - before)
"""
    r = run_python(code, timeout=300)
    samples, grown = (int(v) for v in r.stdout.split())
    assert samples == n, r.stderr
    assert grown < 1.5 * size, (grown, size)


def test_mesh_option_beyond_a_cpp_int_is_named():
    """Found by the long fuzz run (scripts/fuzz.sh --cases 10000): 2**31 section divisions
    ended in pybind11's TypeError."""
    with pytest.raises(InvalidParameterError, match="section_divisions: out of range"):
        coilspring.models.solid.MeshOptions(2 ** 31).to_core()
