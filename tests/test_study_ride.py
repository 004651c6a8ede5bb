"""Design studies with ride settings: each variant's fatigue damage per km (study/ride.py)
against the `coilspring ride` path (vehicle.study.run_model) on the same spring, track and seed.
Both run the same engine and rainflow count in the same process and thread layout, so they agree
to rounding; the tolerance (1e-12 relative) only allows a different order of the final sums."""
import pytest

import coilspring as cs
from coilspring.errors import InvalidParameterError
from coilspring.study import load_study, make_definition, parse_vary, run_study, table

#: A pure Basquin line (no fatigue limit), so that a 3 s ride gives non-zero damage at every
#: gauge; measured in von Mises stress (the override of the set's measure is exercised).
SN = {"reference_amplitude": 180e6, "reference_cycles": 2e6, "slope": 6.0, "fatigue_limit": 0.0,
      "ultimate_strength": 1000e6, "measure": "max_shear", "label": "test line"}
RIDE = {"model": "chain", "speed_kmh": 120.0, "duration": 3.0, "seed": 3, "track": "german-high",
        "sn": SN, "measure": "von_mises"}


def test_damage_per_km_is_what_the_ride_command_computes(tmp_path):
    import dataclasses

    from coilspring.fatigue import SNCurve
    from coilspring.vehicle.config import RideConfig
    from coilspring.vehicle.ride import ride_profile
    from coilspring.vehicle.study import run_model

    d = make_definition(cs.presets.paper().to_dict(), [parse_vary("active_coils=3.7,3.7")], models=("chain",),
                        analyses=("stiffness",), ride=RIDE)
    r = run_study(d, tmp_path, workers=0, quiet=True, report=False)
    assert [x["status"] for x in r.rows] == ["ok", "ok"] and len(r.computed) == 1
    row = r.rows[0]

    # The ride command's path, set up as `coilspring ride --track german-high --seed 3 --speed 120
    # --duration 3 --models chain` with this S-N line does it.
    spec = cs.SpringSpec.from_dict({**cs.presets.paper().to_dict(), "active_coils": 3.7})
    cfg = RideConfig()
    cfg.track = dataclasses.replace(cfg.track, spectrum="german-high", seed=3)
    cfg.sn = SNCurve(**{**SN, "measure": "von_mises"})
    speed = 120.0 / 3.6
    profile = ride_profile(cfg.track, speed, 3.0, cfg.vehicle.half_wheelbase)
    mr = run_model("chain", spec, cfg, profile, speed, 3.0)
    assert len(mr.fatigue) == cfg.vehicle.spring_count  # one gauge per chain spring
    worst = 0.0
    for g in mr.fatigue:
        rf = g["rainflow"]
        assert g["measure"] == "von_mises" and rf["damage_per_km"] > 0
        assert row[f"fatigue_damage_per_km.{g['gauge']}"] == pytest.approx(rf["damage_per_km"], rel=1e-12)
        assert row[f"fatigue_life_km.{g['gauge']}"] == pytest.approx(rf["life_km"], rel=1e-12)
        # per km of the counted record: the speed times the time after the start-up (at most half the ride)
        assert rf["distance"] == pytest.approx(speed * (3.0 - min(cfg.ride.skip, 1.5)), rel=1e-9)
        worst = max(worst, rf["damage_per_km"])
    assert row["fatigue_damage_per_km"] == pytest.approx(worst, rel=1e-12)
    assert row["fatigue_life_km"] == pytest.approx(1.0 / worst, rel=1e-12)
    back = table.read_csv(tmp_path / "results.csv")[0]
    assert back["fatigue_damage_per_km"] == row["fatigue_damage_per_km"]  # repr: read back exactly


def test_ride_settings_from_the_study_file_and_their_errors(tmp_path):
    (tmp_path / "sn.toml").write_text("[sn]\n" + "".join(
        f"{k} = {v!r}\n" if not isinstance(v, str) else f'{k} = "{v}"\n' for k, v in SN.items()))
    f = tmp_path / "s.toml"
    body = ('[study]\nmodels = ["chain"]\n[vary]\nactive_coils = {values = [3.6]}\n'
            '[limits]\n"fatigue_life_km" = {min = 1e5}\n'
            '[ride]\nmodel = "linear"\nspeed_kmh = 100.0\nduration = 5.0\nsn = "sn.toml"\nseed = 7\n')
    f.write_text(body)
    d = load_study(f)
    assert d.ride["model"] == "linear" and d.ride["config"]["sn"]["label"] == "test line"
    assert d.ride["config"]["track"]["seed"] == 7 and d.limits[0].column == "fatigue_life_km"
    assert d.settings()["ride"] == d.ride  # part of every variant's hash
    for bad, message in (('speed = 100.0', r"ride\.speed: unknown key"),
                         ('model = "wave"', r"ride\.model: unknown spring model 'wave'"),
                         ('speed_kmh = 0.0', r"ride\.speed_kmh: must be a number in \(0, 600\] km/h"),
                         ('measure = "tresca"', r"ride\.measure: must be one of"),
                         ('method = "dirlik"', r"ride\.method: must be one of rainflow"),
                         ('track = "bumpy"', r"--track: unknown spectrum 'bumpy'"),
                         ('sn = "missing.toml"', r"--sn: no such file")):
        key = bad.split(" = ")[0]
        lines = [ln for ln in body.splitlines() if not ln.startswith(key + " =")]
        f.write_text("\n".join(lines + [bad]) + "\n")
        with pytest.raises(InvalidParameterError, match=message):
            load_study(f)
    f.write_text(body.replace('"fatigue_life_km"', '"fatigue_life_km.spring1:seat"'))
    assert load_study(f).limits[0].column == "fatigue_life_km.spring1:seat"  # a gauge's column
    f.write_text(body.replace("[ride]\n", "[rides]\n"))
    with pytest.raises(InvalidParameterError, match="rides: unknown table"):
        load_study(f)


def test_the_report_shows_the_damage_per_km():
    """The worst gauge's damage per km goes into the sensitivities and the scatter matrix."""
    from coilspring.report.study import matrix_columns
    from coilspring.study import sensitivity

    d = make_definition(cs.presets.paper().to_dict(), [parse_vary("active_coils=3.6:3.8:3")], models=("chain",),
                        analyses=("stiffness",), ride=RIDE)
    rows = [{"status": "ok", "hash": str(i), "active_coils": 3.6 + 0.1 * i, "chain.k_N_per_m": 5e5 - 1e4 * i,
             "fatigue_damage_per_km": 1e-9 * (i + 1)} for i in range(3)]
    assert "fatigue_damage_per_km" in matrix_columns(rows, d)
    assert "fatigue_damage_per_km" in sensitivity.output_columns(rows, d.models)
