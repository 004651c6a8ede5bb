"""`coilspring ride` and `coilspring fatigue` (issue 17, section 5)."""
import json

import numpy as np
import pytest

from coilspring.cli import main


def test_ride_writes_the_report(tmp_path, capsys):
    vehicle = tmp_path / "v.toml"
    vehicle.write_text("[primary.chain]\nn_masses = 6\n[ride]\nsample_rate = 1000.0\nwelch_segment = 1.0\nskip = 0.5\n")
    out = tmp_path / "ride"
    rc = main(["ride", "--vehicle", str(vehicle), "--models", "linear,chain", "--duration", "3", "--speed", "120",
               "--track", "fra-5", "--seed", "3", "--out", str(out), "--quiet"])
    assert rc == 0
    text = capsys.readouterr().out
    assert "ILLUSTRATIVE" in text and "linear" in text and "chain" in text
    for name in ("index.html", "config.json", "fatigue.json", "runs.csv", "time_linear.csv", "psd_chain.csv",
                 "outputs_chain.npz"):
        assert (out / name).is_file(), name
    html = (out / "index.html").read_text()
    assert "ILLUSTRATIVE" in html and "data:image/png;base64" in html
    fat = json.loads((out / "fatigue.json").read_text())
    assert len(fat["chain"]) == 8 and fat["chain"][0]["measure"] == "max_shear"
    cfg = json.loads((out / "config.json").read_text())
    assert cfg["track"]["spectrum"] == "fra-5" and cfg["track"]["seed"] == 3 and cfg["primary"]["chain"]["n_masses"] == 6
    # The static shear stress of the linear springs: the sprung weight on 8 springs through tau = k 8 F D / (pi d^3)
    static = fat["linear"][0]["static_stress"]
    assert 2.0e8 < static < 3.5e8


def test_fatigue_command_on_a_constant_amplitude_history(tmp_path, capsys):
    t = np.arange(20001) * 1e-3                     # 20 s, 10 Hz: 200 cycles
    x = 400.0 + 120.0 * np.cos(2 * np.pi * 10 * t)  # MPa
    path = tmp_path / "stress.csv"
    np.savetxt(path, np.column_stack((t, x)), delimiter=",", header="t,tau", comments="")
    sn = tmp_path / "sn.toml"
    sn.write_text("[sn]\nreference_amplitude = 200e6\nreference_cycles = 2e6\nslope = 5\nfatigue_limit = 150e6\n"
                  "ultimate_strength = 1000e6\n")
    out = tmp_path / "f.json"
    assert main(["fatigue", str(path), "--sn", str(sn), "--stress-unit", "MPa", "--speed", "72", "--out", str(out)]) == 0
    res = json.loads(out.read_text())["columns"]["tau"]
    # Goodman: 120 / (1 - 400/1000) = 200 MPa = S_ref: N = 2e6 per cycle; 200 cycles over 400 m
    assert res["rainflow"]["damage"] == pytest.approx(200 / 2e6, rel=1e-3)
    assert res["rainflow"]["life_km"] == pytest.approx(0.4 / (200 / 2e6), rel=1e-3)
    assert "tau" in capsys.readouterr().out


@pytest.mark.parametrize("argv, message", [
    (["ride", "--models", "linear,magic", "--duration", "1"], "--models"),
    (["ride", "--models", "linear", "--track", "autobahn", "--duration", "1"], "--track"),
    (["ride", "--models", "linear", "--speed", "-5"], "--speed"),
    (["ride", "--vehicle", "missing.toml"], "--vehicle"),
    (["fatigue", "missing.csv"], "stress"),
])
def test_ride_errors_are_one_line(argv, message, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1
