"""Design studies (coilspring.study): the definition and design, the table, and execution
serially, on local worker processes and on a local Dask cluster, with workers killed and runs
interrupted. The study composes the models; its physics checks are that every row equals what
the models give directly (and the chain's k the closed form), and that sensitivities recover
the closed-form exponents."""
import json
import os
import signal
import sys
from pathlib import Path

import numpy as np
import pytest

import coilspring as cs
from coilspring.errors import InvalidParameterError
from coilspring.study import design, make_definition, parse_vary, run_study, load_study, sensitivity, table
from coilspring.study.evaluate import THREAD_VARIABLES, first_peak

sys.path.insert(0, str(Path(__file__).parent))
import study_faults  # noqa: E402

#: 3 x 4 = 12 variants of the paper spring; at 40 and 42 mm with 3.95 active coils the coils do
#: not fit in the free height: those two are invalid (kept as rows with the validator's message).
VARY = ("wire_diameter=0.038:0.042:3", "active_coils=3.5:3.95:4")
N_INVALID = 2
#: Columns that differ between runs by nature.
RUN_COLUMNS = ("seconds", "cpu_seconds", "attempts", "retries")


def chain_wave_study(**kw):
    return make_definition(cs.presets.paper().to_dict(), [parse_vary(v) for v in VARY], models=("chain", "wave"),
                           mesh="coarse", **kw)


def assert_same_table(a, b):
    """Same rows, same values. The runs differ only in process and thread layout, so the numbers
    agree to the solvers' stopping tolerances, at 10x: the wave model bisects its natural
    frequencies to 1e-12 relative (a last step may go the other way when rounding changes with
    the thread count), the K_t peak is refined to 1e-7 relative (evaluate.PEAK_XTOL)."""
    assert [r["hash"] for r in a] == [r["hash"] for r in b]
    for ra, rb in zip(a, b):
        assert set(ra) == set(rb)
        for c in ra:
            if c in RUN_COLUMNS:
                continue
            va, vb = ra[c], rb[c]
            if isinstance(va, float) and isinstance(vb, float):
                rtol = 1e-6 if "kt_peak" in c else 1e-11
                assert vb == pytest.approx(va, rel=rtol), (ra["variant"], c)
            else:
                assert va == vb, (ra["variant"], c)


@pytest.fixture(scope="module")
def serial(tmp_path_factory):
    return run_study(chain_wave_study(), tmp_path_factory.mktemp("serial"), workers=0, quiet=True)


# ---------------------------------------------------------------- definition and design


def test_vary_shorthand_and_its_errors_name_the_field():
    v = parse_vary("wire_diameter=0.038:0.042:5")
    assert (v.low, v.high, v.count) == (0.038, 0.042, 5)
    assert v.levels()[0] == 0.038 and v.levels()[-1] == pytest.approx(0.042) and len(v.levels()) == 5
    assert parse_vary("ends=closed,open").values == ("closed", "open")
    assert parse_vary("active_coils=3.5,3.8").values == (3.5, 3.8)
    for text, where in (("colour=1:2:3", "vary.colour"), ("wire_diameter=0.04:0.03:3", "vary.wire_diameter"),
                        ("wire_diameter=a:b:c", "--vary wire_diameter"), ("ends=closed,round", "vary.ends.values"),
                        ("wire_diameter", "--vary"), ("active_coils=3:4:0", "vary.active_coils.count")):
        with pytest.raises(InvalidParameterError, match=where.replace(".", r"\.")):
            parse_vary(text)
    with pytest.raises(InvalidParameterError, match="vary.wire_diameter.count"):
        make_definition(cs.presets.paper().to_dict(), [parse_vary("wire_diameter=0.038:0.042")])
    with pytest.raises(InvalidParameterError, match="study.samples"):
        make_definition(cs.presets.paper().to_dict(), [parse_vary("wire_diameter=0.038:0.042")], design="sobol")


def test_study_file_with_limits_and_bad_keys(tmp_path):
    f = tmp_path / "s.toml"
    f.write_text('[study]\nmodels = ["chain"]\ndesign = "latin-hypercube"\nsamples = 7\nseed = 3\n'
                 '[base]\npreset = "paper"\nname = "mine"\n'
                 '[vary]\nwire_diameter = {min = 0.038, max = 0.042}\nends = {values = ["closed", "open"]}\n'
                 '[limits]\n"chain.f1_Hz" = {min = 60.0}\n')
    d = load_study(f, [parse_vary("active_coils=3.5:3.8")])
    assert d.name == "s" and d.base["name"] == "mine" and d.samples == 7 and d.models == ("chain",)
    assert [v.name for v in d.variables] == ["wire_diameter", "ends", "active_coils"]
    assert d.limits[0].column == "chain.f1_Hz" and d.limits[0].low == 60.0
    f.write_text(f.read_text().replace('"chain.f1_Hz"', '"chain.f11_Hz"'))
    with pytest.raises(InvalidParameterError, match=r"limits\.chain\.f11_Hz: not a column"):
        load_study(f)
    f.write_text('[study]\nworkers = 3\n[vary]\nwire_diameter = {values = [0.04]}\n')
    with pytest.raises(InvalidParameterError, match=r"study\.workers: unknown key"):
        load_study(f)
    f.write_text('[vary]\nwire_diameter = {values = [0.04]}\n[ride]\nspeed = 44.4\n')
    with pytest.raises(InvalidParameterError, match=r"ride\.speed: unknown key"):
        load_study(f)


def test_designs_cover_the_ranges():
    base = cs.presets.paper().to_dict()
    full = design.points(make_definition(base, [parse_vary("wire_diameter=0.038:0.042:3"),
                                                parse_vary("ends=closed,open")]))
    assert len(full) == 6 and full[0] == {"wire_diameter": 0.038, "ends": "closed"} and full[1]["ends"] == "open"
    n = 16
    for kind in ("latin-hypercube", "sobol"):
        d = make_definition(base, [parse_vary("wire_diameter=0.038:0.042"), parse_vary("active_coils=3.4:4.2")],
                            design=kind, samples=n, seed=1)
        pts = design.points(d)
        assert len(pts) == n and pts == design.points(d)  # reproducible from the seed
        for v in d.variables:
            u = np.array([(p[v.name] - v.low) / (v.high - v.low) for p in pts])
            assert np.all((u >= 0) & (u < 1))
            # both designs put exactly one point in each of the n equal strata of every axis
            # (Latin hypercube by construction, a scrambled Sobol net for n = 2^4)
            assert sorted(np.floor(u * n).astype(int)) == list(range(n))


def test_invalid_and_unusual_variants_keep_their_rows_with_the_validators_words():
    d = make_definition(cs.presets.paper().to_dict(), [parse_vary("wire_diameter=0.011,0.04,0.075")])
    vs = design.variants(d)
    assert "spring index D/d" in vs[0].warnings[0] and vs[0].error is None
    assert vs[1].error is None and not vs[1].warnings
    assert vs[2].error.startswith("active_pitch: must exceed wire_diameter")
    rows = table.rows(vs, ["a", "b", "c"], {"c": {"status": "invalid", "error": vs[2].error}})
    assert [r["status"] for r in rows] == ["missing", "missing", "invalid"]
    assert "spring index" in rows[0]["warnings"] and rows[2]["error"] == vs[2].error


def test_material_constant_variation_keeps_the_material_consistent():
    d = make_definition(cs.presets.paper().to_dict(), [parse_vary("material.shear_modulus=70e9,80e9")])
    vs = design.variants(d)
    assert all(v.error is None for v in vs)
    m = vs[1].spec["material"]
    assert m["shear_modulus"] == 80e9 and m["youngs_modulus"] == pytest.approx(2 * 80e9 * (1 + m["poisson_ratio"]))


def test_count_bar_eta_is_the_mean_time_per_variant_times_those_left():
    import io

    from coilspring.cli.progressbar import CountBar

    now = [0.0]
    out = io.StringIO()
    bar = CountBar(4, stream=out, clock=lambda: now[0], log_every=0.0)
    assert bar.eta() is None and "ETA --" in bar.line()
    now[0] = 10.0
    bar.update()
    assert bar.eta() == pytest.approx(30.0) and "1/4 variants, 10 s elapsed, ETA 30 s" in out.getvalue()
    now[0] = 100.0
    bar.update(failed=True)
    assert "2/4 variants, 1 failed, 1 min 40 s elapsed, ETA 1 min 40 s" in out.getvalue()
    bar.update()
    bar.update()
    assert out.getvalue().splitlines()[-1].endswith("done")


# ---------------------------------------------------------------- one variant's numbers


def test_kt_peak_is_the_first_resonance_and_the_maximum_near_it():
    """For hysteretic damping a single mode's |K_t| peaks at its natural frequency: the first
    peak lies within the mode's half-power band (f1 +- eta f1 / 2), and the refined height is the
    largest |K_t| on a fine grid across the bracket (up to the search's tolerance)."""
    from coilspring.models import registry

    spec = cs.presets.paper()
    chain = registry.build("chain", spec, "coarse").model
    f1 = chain.modes(count=1).frequencies[0]
    grid = np.linspace(1, 200, 400)
    kt = np.abs(chain.harmonic(grid).transfer)
    kt_of = lambda f: float(np.abs(chain.harmonic(np.array([f])).transfer[0]))
    f, h = first_peak(grid, kt, chain.static_stiffness(), kt_of)
    eta = spec.damping.loss_factor
    assert abs(f - f1) < 0.5 * eta * f1
    i = int(np.argmin(np.abs(grid - f)))
    fine = np.abs(chain.harmonic(np.linspace(grid[i - 1], grid[i + 1], 2001)).transfer)
    assert h >= fine.max() * (1 - 1e-6) and h > 50 * chain.static_stiffness()
    assert first_peak(grid, np.full_like(grid, 5.0), 1.0, kt_of) == (None, None)  # no resonance, no peak


def test_first_prominent_peak_is_scipys_first_peak():
    """study/peaks.py against scipy.signal.find_peaks(x, prominence=p)[0][0] on random curves
    with plateaus (rounded values), noise and smooth resonances, over a range of thresholds."""
    from scipy.signal import find_peaks

    from coilspring.study.peaks import first_prominent_peak

    rng = np.random.default_rng(7)
    f = np.linspace(1, 200, 400)
    curves = [np.round(rng.normal(size=n), 1) for n in (3, 5, 40, 200)]
    curves += [rng.random(300), np.full(50, 2.0), np.arange(30.0), np.arange(30.0)[::-1]]
    curves += [np.abs(1.0 / (1 - (f / f0) ** 2 + 0.05j)) + 0.01 * rng.random(f.size) for f0 in (30.0, 90.0, 150.0)]
    checked = 0
    for x in curves:
        for p in (0.0, 0.05, 0.3, 1.0, 5.0, 50.0):
            idx, _ = find_peaks(x, prominence=p)
            assert first_prominent_peak(x, p) == (int(idx[0]) if idx.size else None), (x.size, p)
            checked += idx.size > 0
    assert checked > 20  # most cases do have a peak


def test_golden_section_finds_closed_form_maxima_to_its_bracket_width():
    """maximise_bracketed against maxima known in closed form: a parabola, and the hysteretic
    resonance 1 / |1 - r^2 + i eta| whose peak is at r = 1 (the study's |K_t| peak). The
    maximum stays in the final bracket, which is at most xatol wide."""
    from coilspring.study.peaks import maximise_bracketed

    for x0, lo, hi in ((0.3, 0.0, 1.0), (0.999, 0.0, 1.0), (-2.5, -3.0, 7.0)):
        x, fx = maximise_bracketed(lambda x: -(x - x0) ** 2, lo, hi, 1e-9)
        assert abs(x - x0) <= 1e-9 and fx == -(x - x0) ** 2
    f0, eta = 47.3, 0.02
    res = lambda f: 1.0 / abs(1 - (f / f0) ** 2 + 1j * eta)
    for lo, hi in ((46.0, 47.5), (47.2999, 49.0)):
        x, h = maximise_bracketed(res, lo, hi, 1e-7 * f0)
        assert abs(x - f0) <= 1e-7 * f0 and h == res(x) and h <= 1 / eta
    with pytest.raises(ValueError, match="lo < hi"):
        maximise_bracketed(res, 2.0, 1.0, 1e-3)


def test_rows_are_what_the_models_give(serial):
    """Each row against the models called directly on its spec, and the chain's k against the
    closed form G d^4 / (8 D^3 n_a) (the chain reproduces it to rounding)."""
    from coilspring.models import registry

    ok = [r for r in serial.rows if r["status"] == "ok"]
    assert len(serial.rows) == 12 and len(ok) == 12 - N_INVALID
    for r in (ok[0], ok[-1]):
        spec = cs.SpringSpec.from_dict(json.loads((serial.out / "variants" / f"{r['hash']}.json").read_text())["spec"])
        assert spec.wire_diameter == r["wire_diameter"] and spec.active_coils == r["active_coils"]
        for name in ("chain", "wave"):
            m = registry.build(name, spec, "coarse").model
            assert r[f"{name}.k_N_per_m"] == m.static_stiffness()
            modes = m.modes(count=10)
            assert [r[f"{name}.f{j + 1}_Hz"] for j in range(10)] == list(modes.frequencies[:10])
            assert [r[f"{name}.f{j + 1}_label"] for j in range(10)] == list(modes.labels[:10])
            kt = abs(m.harmonic([r[f"{name}.kt_peak_Hz"]]).transfer[0])
            assert r[f"{name}.kt_peak_N_per_m"] == pytest.approx(kt, rel=1e-12)
    for r in ok:
        assert r["chain.k_N_per_m"] == pytest.approx(
            cs.classical_figures(cs.SpringSpec.from_dict(
                table_spec(serial, r))).rate_textbook, rel=1e-12)
    bad = [r for r in serial.rows if r["status"] == "invalid"]
    assert len(bad) == N_INVALID and all("free_height" in r["error"] for r in bad)
    assert all(r["active_coils"] == pytest.approx(3.95) for r in bad)


def table_spec(result, row):
    return json.loads((result.out / "variants" / f"{row['hash']}.json").read_text())["spec"]


def test_table_files_and_report(serial):
    back = table.read_csv(serial.out / "results.csv")
    assert_same_table(serial.rows, back)
    assert {"index.html", "sensitivities.csv", "candidates.csv", "study.json"} <= set(serial.files)
    html = (serial.out / "index.html").read_text()
    assert "scatter matrix" in html and "Sensitivities" in html and "free_height" in html


def test_parquet_matches_the_csv(serial):
    pq = pytest.importorskip("pyarrow.parquet", reason="pyarrow not installed: the Parquet table is optional")
    t = pq.read_table(serial.out / "results.parquet").to_pylist()
    assert_same_table(serial.rows, t)


def test_sensitivities_recover_the_closed_form_exponents(serial):
    """k = G d^4 / (8 D^3 n_a) exactly for the chain: the log-log fit gives +4 and -1 to rounding."""
    s = {(x["output"], x["input"]): x for x in sensitivity.sensitivities(
        serial.rows, ["wire_diameter", "active_coils"], ["chain.k_N_per_m", "chain.f1_Hz"])}
    assert s[("chain.k_N_per_m", "wire_diameter")]["elasticity"] == pytest.approx(4.0, abs=1e-9)
    assert s[("chain.k_N_per_m", "active_coils")]["elasticity"] == pytest.approx(-1.0, abs=1e-9)
    assert s[("chain.k_N_per_m", "wire_diameter")]["r2_log"] == pytest.approx(1.0, abs=1e-12)
    # the surge frequency sqrt(k/m)/2 ~ d / (n_a D^2): f1 rises with d, falls with n_a
    assert s[("chain.f1_Hz", "wire_diameter")]["spearman"] > 0 > s[("chain.f1_Hz", "active_coils")]["spearman"]


def test_limits_pick_the_candidates(tmp_path, serial):
    limits = [cs.study.Limit("chain.k_N_per_m", 4.5e5, 5.5e5), cs.study.Limit("wave.f1_Hz", 60.0, None)]
    chosen = sensitivity.candidates(serial.rows, limits)
    expect = [r["variant"] for r in serial.rows if r["status"] == "ok" and 4.5e5 <= r["chain.k_N_per_m"] <= 5.5e5
              and r["wave.f1_Hz"] >= 60.0]
    assert [r["variant"] for r in chosen] == expect and 0 < len(expect) < 10


def test_flexible_stress_columns_are_the_models_stress_per_mm(tmp_path):
    """One flexible variant: the stress columns against FlexibleModel.harmonic at 0 Hz and at the
    row's K_t peak, von Mises per unit top-seat displacement (Pa/m = 1e-9 MPa/mm)."""
    from coilspring.models import registry

    d = make_definition(cs.presets.paper().to_dict(), [parse_vary("wire_diameter=0.040,0.040")],
                        models=("flexible",))
    r = run_study(d, tmp_path, workers=0, quiet=True, report=False)
    assert len(r.rows) == 2 and r.rows[0]["hash"] == r.rows[1]["hash"] and len(r.computed) == 1  # computed once
    row = r.rows[0]
    model = registry.build("flexible", cs.presets.paper(), "coarse").model
    h = model.harmonic([0.0, row["flexible.kt_peak_Hz"]])
    assert abs(h.transfer[1]) == pytest.approx(row["flexible.kt_peak_N_per_m"], rel=1e-12)
    for p, (static, peak) in zip(model.point_names, np.asarray(h.stress["von_mises"])):
        assert row[f"flexible.stress_static_MPa_per_mm.{p}"] == pytest.approx(static * 1e-9, rel=1e-12)
        assert row[f"flexible.stress_kt_peak_MPa_per_mm.{p}"] == pytest.approx(peak * 1e-9, rel=1e-12)
    assert row["flexible.f1_label"] == "expansion" and row["flexible.k_N_per_m"] == model.static_stiffness()


def test_a_flexible_variant_runs_on_one_thread_in_its_worker(tmp_path):
    """The flexible model's reduction factorises with CHOLMOD, whose supernodal code asks for
    OpenMP teams of 4 whatever OMP_NUM_THREADS says: in a study worker (OMP_THREAD_LIMIT=1) the
    process still has one thread after the variant."""
    d = make_definition(cs.presets.paper().to_dict(), [parse_vary("wire_diameter=0.040")], models=("flexible",),
                        analyses=("stiffness",))
    r = run_study(d, tmp_path, workers=1, quiet=True, report=False)
    assert r.count("ok") == 1 and r.executor == "1 local worker processes"
    worker = json.loads(next((tmp_path / "variants").glob("*.json")).read_text())["worker"]
    assert worker["env"]["OMP_THREAD_LIMIT"] == "1" and worker["threads"] == 1


def test_cli_study_and_its_errors(tmp_path, capsys):
    from coilspring.cli import main

    out = tmp_path / "s"
    assert main(["study", "--vary", "active_coils=3.6,3.8", "--models", "chain", "--workers", "0", "--quiet",
                 "--out", str(out)]) == 0
    assert "2 variants, 2 ok" in capsys.readouterr().out
    rows = table.read_csv(out / "results.csv")
    assert [r["active_coils"] for r in rows] == [3.6, 3.8] and (out / "index.html").exists()
    assert main(["study", "--vary", "active_coils=3.6,3.8", "--models", "chain", "--workers", "0", "--quiet",
                 "--no-report", "--out", str(out)]) == 0
    assert "computed 0, 2 already done" in capsys.readouterr().out
    assert main(["study", "--vary", "coils=1:2:3", "--out", str(out)]) == 2
    assert "vary.coils: not a field" in capsys.readouterr().err
    assert main(["study", "--out", str(out)]) == 2
    assert "--vary" in capsys.readouterr().err
    assert main(["study", "--vary", "active_coils=3.6,3.8", "--scheduler", "localhost", "--out", str(out)]) == 2


# ---------------------------------------------------------------- execution


def test_two_local_processes_give_the_same_table(tmp_path, serial):
    r = run_study(chain_wave_study(), tmp_path, workers=2, quiet=True, report=False)
    assert r.executor == "2 local worker processes" and len(r.computed) == 12 - N_INVALID
    assert_same_table(serial.rows, r.rows)
    envs = [json.loads(p.read_text())["worker"] for p in (tmp_path / "variants").glob("*.json")
            if json.loads(p.read_text())["status"] == "ok"]
    assert len({w["pid"] for w in envs}) == 2
    assert all(w["env"][v] == "1" for w in envs for v in THREAD_VARIABLES)
    assert all(w["threads"] == 1 for w in envs)  # no BLAS or OpenMP pool in a worker


def test_dead_workers_cost_no_variant(tmp_path, serial):
    """One worker is killed (SIGKILL) halfway: its variant runs again on a fresh worker. One
    variant kills its worker every time: after two attempts it is recorded as failed, with the
    signal. Every other row is as in the serial run."""
    doomed = next(r["hash"] for r in serial.rows if study_faults.is_doomed(r))
    started, killed = [], []

    def kill_sixth(key, pid, pool):
        started.append(key)
        if not killed and len(started) >= 6 and key != doomed:
            os.kill(pid, signal.SIGKILL)
            killed.append(key)

    r = run_study(chain_wave_study(), tmp_path, workers=2, quiet=True, report=False,
                  evaluate=study_faults.evaluate_or_die, on_start=kill_sixth)
    assert len(killed) == 1 and len(r.rows) == 12
    retried = next(x for x in r.rows if x["hash"] == killed[0])
    assert retried["status"] == "ok" and retried["attempts"] == 2 and retried["retries"] == 1
    failed = [x for x in r.rows if x["status"] == "failed"]
    assert [x["hash"] for x in failed] == [doomed]
    assert "SIGKILL" in failed[0]["error"] and failed[0]["attempts"] == 2 and failed[0]["retries"] == 1
    others = [x for x in r.rows if x["status"] == "ok" and x["hash"] != killed[0]]
    assert others and all(x["attempts"] == 1 and x["retries"] == 0 for x in others)
    assert table.read_csv(tmp_path / "results.csv")[retried["variant"]]["retries"] == 1
    assert_same_table([x for x in serial.rows if x["hash"] != doomed], [x for x in r.rows if x["hash"] != doomed])


def test_an_interrupted_study_goes_on_where_it_stopped(tmp_path, serial):
    written = []

    def stop_after_four(record):
        written.append(record["hash"])
        if sum(1 for h in written if h) == 4 + N_INVALID:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_study(chain_wave_study(), tmp_path, workers=2, quiet=True, report=False, on_record=stop_after_four)
    files = {p.stem: p.stat().st_mtime_ns for p in (tmp_path / "variants").glob("*.json")}
    assert len(files) == 4 + N_INVALID and not list((tmp_path / "variants").glob(".*.tmp"))
    r = run_study(chain_wave_study(), tmp_path, workers=2, quiet=True, report=False)
    valid = {x["hash"] for x in serial.rows if x["status"] == "ok"}
    assert set(r.computed) == valid - set(files) and len(r.computed) == 12 - N_INVALID - 4
    assert {p.stem: p.stat().st_mtime_ns for p in (tmp_path / "variants").glob("*.json") if p.stem in files} == files
    assert_same_table(serial.rows, r.rows)
    again = run_study(chain_wave_study(), tmp_path, workers=2, quiet=True, report=False)
    assert again.computed == [] and again.executor == "nothing to compute"


# ---------------------------------------------------------------- Dask

distributed = pytest.importorskip("distributed", reason="dask.distributed not installed (pip install "
                                                        "'dask[distributed]'); the Dask runner is not tested")


@pytest.fixture(scope="module")
def dask_client():
    from coilspring.study.dask_runner import local_cluster

    cluster = local_cluster(2)
    client = distributed.Client(cluster)
    yield client
    client.close()
    cluster.close()


def test_two_dask_workers_give_the_same_table_even_when_one_is_killed(tmp_path, serial, dask_client):
    """A 2-worker local Dask cluster; halfway through, a worker process that is running a
    variant is killed (SIGKILL): the scheduler runs its variant again on the other worker (the
    nanny restarts the dead one), the table is complete and equal to the serial one, and the
    variants it was running say retries >= 1 (the scheduler's count)."""
    pid_of = dask_client.run(os.getpid)
    assert len(pid_of) == 2
    count, killed = [], []

    def kill_halfway(record):
        count.append(record["hash"])
        if len(count) >= N_INVALID + 5 and not killed:
            busy = [a for a, keys in dask_client.processing().items() if keys and a in pid_of]
            if busy:
                killed.append(pid_of[busy[0]])
                os.kill(pid_of[busy[0]], signal.SIGKILL)

    r = run_study(chain_wave_study(), tmp_path, scheduler=dask_client, quiet=True, report=False,
                  on_record=kill_halfway)
    assert r.executor.startswith("Dask scheduler tcp://127.0.0.1:")
    assert len(killed) == 1
    assert len(r.rows) == 12 and r.count("failed") == 0 and len(count) == 12
    assert_same_table(serial.rows, r.rows)
    records = [json.loads(p.read_text()) for p in (tmp_path / "variants").glob("*.json")]
    workers = [x["worker"] for x in records if x["status"] == "ok"]
    assert all(w["env"][v] == "1" for w in workers for v in THREAD_VARIABLES)
    assert {w["pid"] for w in workers} & set(pid_of.values())
    ok = [x for x in r.rows if x["status"] == "ok"]
    # The variants the dead worker was running come back with retries >= 1 (more if the
    # restarted worker dies again: Dask's nanny may be closed and its worker killed meanwhile).
    retried = [x for x in ok if x["retries"] >= 1]
    assert retried and all(isinstance(x["retries"], int) and x["retries"] >= 0 for x in ok)
    by_hash = {x["hash"]: x for x in records}
    assert all(by_hash[x["hash"]]["worker"]["pid"] != killed[0] for x in retried)  # finished elsewhere


def test_an_installed_study_varies_the_ground_arc_on_contact_seats(tmp_path):
    """The spring as installed (preload, contact seats) in a study of the ground arc: each row
    is the solid model built directly with the same preload and seats; the rows differ (the
    flat's extent moves the contact points); the settings that define it are checked."""
    from coilspring.models import registry

    base = dict(cs.presets.paper().to_dict(), ends="closed_ground")
    d = make_definition(base, [parse_vary("ground_arc=0.2,0.25")], models=("solid",),
                        analyses=("stiffness", "modes"), preload="50mm", seats="contact")
    assert d.settings()["preload"] == "50mm" and d.settings()["seats"] == "contact"
    r = run_study(d, tmp_path, workers=0, quiet=True, report=True)
    assert [row["status"] for row in r.rows] == ["ok", "ok"]
    spec = cs.SpringSpec.from_dict(table_spec(r, r.rows[1]))
    assert spec.ground_arc == 0.25
    m = registry.build("solid", spec, "coarse", preload="50mm", seats="contact").model
    assert m.preload["force"] > 0 and m.seats == "contact"
    # The same computation; Newton's tolerance (1e-9 of the force) bounds what rounding in the
    # threads' assembly order could change.
    assert r.rows[1]["solid.k_N_per_m"] == pytest.approx(m.static_stiffness(), rel=1e-8)
    np.testing.assert_allclose([r.rows[1][f"solid.f{j}_Hz"] for j in range(1, 11)], m.modes(10).frequencies[:10],
                               rtol=1e-8)
    assert r.rows[0]["solid.k_N_per_m"] != r.rows[1]["solid.k_N_per_m"]
    assert "installed: preload 50mm, contact seats" in (tmp_path / "index.html").read_text()
    # An unloaded study's settings (its variants' hashes) are as before.
    assert set(make_definition(base, [parse_vary("ground_arc=0.2,0.25")]).settings()) == {
        "models", "mesh", "analyses", "band", "ride"}


def test_installed_study_settings_are_checked():
    base = cs.presets.paper().to_dict()
    vary = [parse_vary("wire_diameter=0.038:0.042:2")]
    for kwargs, words in (({"preload": "50"}, "study.preload"), ({"preload": 50.0}, "study.preload"),
                          ({"seats": "glued", "preload": "50mm"}, "study.seats"),
                          ({"seats": "contact"}, "study.seats: contact seats need study.preload"),
                          ({"seats": "contact", "preload": "50mm", "models": ("chain",)}, "study.seats"),
                          ({"preload": "50mm", "models": ("wave",)}, "study.preload: none of the models")):
        with pytest.raises(InvalidParameterError, match=words):
            make_definition(base, vary, **kwargs)
    with pytest.raises(InvalidParameterError, match="vary.ground_arc: the base spring's ends are 'closed'"):
        make_definition(base, [parse_vary("ground_arc=0.2,0.25")])
    with pytest.raises(InvalidParameterError, match="vary.ends.values: ends are"):
        parse_vary("ends=closed,ground")


def test_installed_study_from_a_file_and_the_command_line(tmp_path, capsys):
    from coilspring.cli import main

    path = tmp_path / "installed.toml"
    path.write_text('[study]\nmodels = ["solid"]\npreload = "40kN"\nseats = "contact"\n'
                    '[base]\npreset = "paper"\nends = "closed_ground"\nground_arc = 0.25\n[vary]\nground_arc = {values = [0.2, 0.25]}\n')
    d = load_study(path)
    assert (d.preload, d.seats, d.models) == ("40kN", "contact", ("solid",))
    assert load_study(path, seats="tied").seats == "tied"  # --seats replaces the file's
    assert main(["study", "--vary", "active_coils=3.6,3.8", "--models", "chain", "--seats", "contact",
                 "--out", str(tmp_path / "s")]) == 2
    assert "study.seats: contact seats need study.preload" in capsys.readouterr().err
    assert main(["study", "--vary", "active_coils=3.6,3.8", "--models", "chain", "--preload", "five mm",
                 "--out", str(tmp_path / "s")]) == 2
    assert "study.preload" in capsys.readouterr().err
