"""The command line end to end: every subcommand, every error path (one line, exit code 2).

The real models run on the coarse mesh; the stand-in model (tests/fake_models.py) gives
closed-form answers where a test needs them fast.
"""
import json
import subprocess
import sys

import numpy as np
import pytest

import coilspring.cli as cli
import fake_models
from sdof_reference import sdof_sweep_stiffness


def run(capsys, *argv):
    code = cli.main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def one_line_error(code, err, *fragments):
    lines = err.strip().splitlines()
    assert code == 2 and len(lines) == 1 and lines[0].startswith("coilspring: error:"), err
    for f in fragments:
        assert f in lines[0], lines[0]


def test_report_default_spring(tmp_path, capsys):
    code, out, _ = run(capsys, "report", "--models", "linear", "--out", str(tmp_path / "r"), "--quiet")
    assert code == 0 and "spring 'paper'" in out and "478.2" in out
    assert (tmp_path / "r" / "index.html").is_file()


def test_report_with_models_and_sweep(tmp_path, capsys, monkeypatch):
    fake_models.install(monkeypatch)
    code, out, err = run(capsys, "report", "examples/paper.toml", "--models", "linear,chain,solid", "--mesh",
                         "coarse", "--out", str(tmp_path / "r"), "--sweep-duration", "4")
    assert code == 0 and "Report:" in out
    assert "chain simulate" in err  # the progress lines (stderr is not a terminal here)
    summary = json.loads((tmp_path / "r" / "report.json").read_text())
    assert summary["models"]["chain"]["static_stiffness_N_per_m"] == pytest.approx(478192.0, rel=1e-5)


def test_report_bad_spec_is_one_line_exit_2(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text("wire_diameter = -1\n")
    one_line_error(*run(capsys, "report", str(bad))[::2], "required field missing")


@pytest.mark.parametrize("argv, fragment", [
    (["report", "nosuch.toml"], "spec: no such file"),
    (["report", "--models", "chain,foo"], "--models: unknown model 'foo'"),
    (["report", "--mesh", "ultra"], "--mesh"),
    (["report", "--sweep-duration", "-1"], "--sweep-duration: must be a number > 0"),
    (["modes", "--count", "0"], "--count: must be >= 1"),
    (["stiffness", "--frequencies", "10:1:1"], "--frequencies: expected start:stop:step"),
    (["stiffness", "--frequencies", "0,10"], "--frequencies: frequencies must be finite and > 0"),
    (["sweep", "--f-end", "0.5"], "--f-end: must exceed --f-start"),
    (["sweep", "--sample-rate", "100"], "--sample-rate: must be at least 4 x --f-end"),
    (["stress", "--model", "linear"], "--model: the linear model returns no stress"),
    (["export", "--model", "linear", "--out", "/tmp/coilspring-test-export"], "nothing to export"),
    (["rosette", "--e0", "100"], "--e45: give --e0, --e45 and --e90"),
    (["rosette", "--single", "100", "--poisson-ratio", "0.7", "--e0", "1", "--e45", "1", "--e90", "1"], None),
    (["rosette", "--e0", "1", "--e45", "1", "--e90", "1", "--poisson-ratio", "0.7"], "poisson_ratio: must be in"),
    (["compare", "nosuch.csv", "--models", "linear"], "file: cannot read"),
    (["frobnicate"], "invalid choice: 'frobnicate'"),
    (["stiffness", "--frequencies"], "expected one argument"),
])
def test_error_paths_are_one_line_exit_2(capsys, argv, fragment):
    code, _, err = run(capsys, *argv)
    if fragment is None:  # --single wins over the rosette: a valid call
        assert code == 0
    else:
        one_line_error(code, err, fragment)


def test_debug_shows_the_traceback(capsys):
    with pytest.raises(ValueError):
        cli.main(["--debug", "report", "--models", "nosuch"])


def test_every_subcommand_has_help(capsys):
    for command in ("report", "modes", "stiffness", "sweep", "stress", "export", "rosette", "compare"):
        with pytest.raises(SystemExit) as exit_:
            cli.main([command, "--help"])
        assert exit_.value.code == 0
        out = capsys.readouterr().out
        assert "usage: coilspring " + command in out and "--" in out


def test_modes_stiffness_stress_export_with_the_stand_in(tmp_path, capsys, monkeypatch):
    fake_models.install(monkeypatch)
    code, out, _ = run(capsys, "modes", "--models", "chain,linear", "--count", "8", "--csv", str(tmp_path / "m.csv"),
                       "--quiet")
    assert code == 0 and out.count("expansion") == 8 and (tmp_path / "m.csv").is_file()
    code, out, _ = run(capsys, "stiffness", "--models", "linear,chain", "--frequencies", "1,30,64.9", "--quiet",
                       "--csv", str(tmp_path / "k.csv"))
    assert code == 0 and "478.19 N/mm" in out and out.count("chain") >= 4
    code, out, _ = run(capsys, "stress", "--model", "chain", "--frequencies", "1:5:2", "--quiet")
    assert code == 0 and "1.2 coils from the lower end" in out and len(out.strip().splitlines()) == 5
    code, out, _ = run(capsys, "export", "--model", "solid", "--out", str(tmp_path / "e"), "--quiet")
    assert code == 0 and (tmp_path / "e" / "solid.vtu").is_file()


def test_sweep_then_compare_round_trip(tmp_path, capsys, monkeypatch):
    """A simulated sweep written as a measured file and compared with the model that made it."""
    fake_models.install(monkeypatch)
    csv_path = tmp_path / "sweep.csv"
    code, out, _ = run(capsys, "sweep", "--model", "chain", "--f-start", "5", "--f-end", "100", "--duration", "8",
                       "--out", str(csv_path), "--quiet")
    assert code == 0 and "K_t from the sweep" in out and csv_path.is_file()
    code, out, _ = run(capsys, "compare", str(csv_path), "--models", "chain,linear", "--method", "spectral-ratio",
                       "--out", str(tmp_path / "c"), "--quiet")
    assert code == 0, out
    result = json.loads((tmp_path / "c" / "comparison.json").read_text())
    chain = next(m for m in result["models"] if m["model"] == "chain")
    assert abs(chain["peak_frequency_error"]) < 0.01 and abs(chain["static_error"]) < 0.01
    assert (tmp_path / "c" / "comparison.png").stat().st_size > 1000


def test_compare_bench_file_with_units_and_welch(tmp_path, capsys):
    t, x, Ftop, Fbot, fi, analytic = sdof_sweep_stiffness(1.0, 70.0, 30.0, 1000.0)
    path = tmp_path / "bench.csv"
    np.savetxt(path, np.column_stack([t * 1e3, x * 1e3, Fbot * 1e-3]), delimiter=";",
               header="t_ms;x_mm;F_kN", comments="")
    code, out, err = run(capsys, "compare", str(path), "--models", "linear", "--time-column", "t_ms",
                         "--displacement-column", "x_mm", "--force-column", "F_kN", "--time-unit", "ms",
                         "--displacement-unit", "mm", "--force-unit", "kN", "--delimiter", ";", "--method", "welch",
                         "--quiet")
    assert code == 0, err
    assert "welch" in out and "averages" in out and "linear" in out
    code, _, err = run(capsys, "compare", str(path), "--force-unit", "lbf", "--models", "linear")
    one_line_error(code, err, "force_unit: unknown unit 'lbf'")


def test_rosette_csv(tmp_path, capsys):
    path = tmp_path / "gauges.csv"
    path.write_text("e0,e45,e90\n500,300,-100\n0,0,0\n")
    code, out, _ = run(capsys, "rosette", "--csv", str(path), "--youngs-modulus", "200e9", "--out", str(tmp_path / "s.csv"))
    assert code == 0 and "von Mises max 101.813 MPa" in out
    rows = (tmp_path / "s.csv").read_text().splitlines()
    assert rows[0].startswith("sigma_1_MPa") and float(rows[1].split(",")[0]) == pytest.approx(105.793, rel=1e-5)


def test_entry_point_runs(tmp_path):
    r = subprocess.run([sys.executable, "-m", "coilspring", "report", "helix", "--models", "linear", "--quiet",
                        "--out", str(tmp_path / "h")], capture_output=True, text=True)
    assert r.returncode == 0 and "spring 'helix'" in r.stdout


def test_compare_measured_stress_with_the_models_stress(tmp_path, capsys, monkeypatch):
    """A record whose stress column is the stand-in's own von Mises response: errors ~ 0."""
    fake_models.install(monkeypatch)
    import coilspring

    model = fake_models.AxialWaveModel(coilspring.presets.paper())
    fs, T = 1000.0, 16.0
    t = np.arange(int(fs * T)) / fs
    x = 1e-3 * np.sin(2 * np.pi * (5 * t + 0.5 * (95 / T) * t ** 2))
    f = np.fft.rfftfreq(t.size, 1 / fs)
    X = np.fft.rfft(x)
    force = np.fft.irfft(model._wave(f, 0.0) * X, t.size)
    stress = np.fft.irfft(np.sqrt(3) * model.tau_per_force * model._wave(f, 0.25) * X, t.size)
    path = tmp_path / "bench.csv"
    np.savetxt(path, np.column_stack([t, x, force, stress * 1e-6]), delimiter=",",
               header="time,displacement,force,sigma", comments="")
    code, out, err = run(capsys, "compare", str(path), "--models", "chain", "--stress-columns", "sigma",
                         "--method", "spectral-ratio", "--stress-point", "1.2 coils from the lower end",
                         "--out", str(tmp_path / "c"), "--quiet")
    assert code == 0, err
    rows = json.loads((tmp_path / "c" / "comparison.json").read_text())["stress"]
    assert len(rows) == 1 and rows[0]["point"] == "1.2 coils from the lower end"
    assert abs(rows[0]["static_error"]) < 0.01 and abs(rows[0]["peak_frequency_error"]) < 0.01
    assert abs(rows[0]["peak_magnitude_error"]) < 0.05
    code, _, err = run(capsys, "compare", str(path), "--models", "chain", "--stress-columns", "sigma",
                       "--stress-point", "nowhere", "--quiet")
    one_line_error(code, err, "--stress-point: the chain model has no point 'nowhere'")
