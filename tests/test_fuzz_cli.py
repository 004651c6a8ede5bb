"""Fuzz: the command line, every command and option (issue 20). Each case ends with exit 0, or
exit 2 and exactly one line ``coilspring: error: ...`` on stderr, never a traceback or another
code. The chain, beam, wave, solid and flexible models are replaced by the closed-form stand-in
(tests/fake_models.py): the surface under test is the option handling, not the physics.

Numbers come from a pool of odd values. Durations and sample rates are either small or beyond
any memory (their product is <= 1e6 samples or >= 1e299), so that no case can run for minutes
or exhaust the host: the memory refusal is what the huge ones test.
"""
import argparse
import contextlib
import io
import os
import tempfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import example, given, strategies as st

import coilspring.cli as cli
import fake_models
from coilspring.models.registry import MODEL_NAMES
from coilspring.spec import save_spec
from coilspring import presets

from coilspring.report import plots
from fuzz_profile import fuzz_settings, seeded

#: A 1 x 1 PNG.
PNG = bytes.fromhex("89504e470d0a1a0a0000000d4948445200000001000000010806000000 1f15c4890000000d49444154789c6360000002000154a24f5d0000000049454e44ae426082".replace(" ", ""))


def _no_png(fig):
    import matplotlib.pyplot as plt

    plt.close(fig)
    return PNG

NUMBERS = ["0", "-1", "1", "2", "3", "12", "0.5", "nan", "inf", "-inf", "1e300", "-0", "abc", "", "1e-300",
           "0x10", "١٢", "10", "200", "1:200:1", "5,10", "200:1", "1:1e12:1e-3", "1:2:0", ",", "e0"]
TEXT = ["linear", "chain", "all", "linear,chain", "nosuch", "", ",", "linear,,", "../x", "out", "a/b/c", "f",
        "\u00e9", "-", "--", "time", "0", "7", "e0,e45,e90", "x,y", "1,2", "kN", "mm", "ms", "MPa", "h", ";",
        "nope.csv", "nope.toml", "s.toml", "measured.csv", "dir"]
SMALL_DURATIONS = ["0.5", "1", "2", "-1", "0", "nan", "inf", "abc", "1e300", ""]
SMALL_RATES = ["400", "1000", "2000", "1", "0", "-5", "nan", "1e300", ""]


def _options(command):
    parser = cli.build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    p = sub.choices[command]
    return [a for a in p._actions if a.option_strings and a.dest != "help"]


COMMANDS = ["report", "modes", "stiffness", "sweep", "stress", "export", "rosette", "compare"]
OPTIONS = {c: _options(c) for c in COMMANDS}


@st.composite
def argvs(draw):
    command = draw(st.sampled_from(COMMANDS))
    argv = [command]
    if command == "compare":
        argv.append(draw(st.sampled_from(["measured.csv", "measured.csv", "nope.csv", "dir", "s.toml"])))
    if command != "rosette" and draw(st.booleans()):
        argv.append(draw(st.sampled_from(["paper", "helix", "s.toml", "nope.toml", "dir", "measured.csv", "x"])))
    for action in draw(st.lists(st.sampled_from(OPTIONS[command]), max_size=5, unique_by=lambda a: a.dest)):
        flag = action.option_strings[-1]
        if action.nargs == 0:
            argv.append(flag)
        elif flag == "--duration" or flag == "--sweep-duration":
            argv += [flag, draw(st.sampled_from(SMALL_DURATIONS))]
        elif flag == "--sample-rate":
            argv += [flag, draw(st.sampled_from(SMALL_RATES))]
        elif action.choices:
            argv += [flag, draw(st.sampled_from(list(action.choices) + ["bogus"]))]
        else:
            argv += [flag, draw(st.sampled_from(NUMBERS + TEXT))]
    if command in ("report", "modes", "stiffness", "compare") and "--models" not in argv:
        argv += ["--models", draw(st.sampled_from(["linear", "linear,chain"]))]
    if command == "report" and "--no-sweep" not in argv and draw(st.booleans()):
        argv.append("--no-sweep")
    if "--quiet" not in argv:
        argv.append("--quiet")
    return argv


@pytest.fixture(scope="module")
def workdir():
    """A folder with the files the argument pool names (a spec, a measured sweep, a folder)."""
    folder = Path(tempfile.mkdtemp(prefix="coilspring-fuzz-cli-"))
    save_spec(presets.paper(), folder / "s.toml")
    t = np.arange(4000) / 1000.0
    x = 1e-3 * np.sin(2 * np.pi * (1.0 * t + 10.0 * t ** 2))
    np.savetxt(folder / "measured.csv", np.column_stack([t, x, 3e5 * x, 1e3 * x, 2e3 * x, 3e3 * x]),
               delimiter=",", header="time,displacement,force,e0,e45,e90", comments="")
    (folder / "dir").mkdir()
    (folder / "f").write_text("a file")
    return folder


@seeded
@fuzz_settings(170)
@given(argv=argvs())
@example(argv=["stress", "--csv", "nan", "--quiet"])
def test_fuzz_cli(workdir, monkeypatch, argv):
    with monkeypatch.context() as m:
        fake_models.install(m, names=tuple(n for n in MODEL_NAMES if n != "linear"))
        m.setattr(plots, "png", _no_png)  # the figures are not the surface under test; saves ~1 s a report
        m.chdir(workdir)
        out, err = io.StringIO(), io.StringIO()
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            code = cli.main(argv)
    text = err.getvalue()
    assert "Traceback" not in text, (argv, text)
    assert code in (0, 2), (argv, code, text)
    if code == 2:
        lines = [line for line in text.strip().splitlines() if line.startswith("coilspring: error:")]
        assert len(lines) == 1, (argv, text)
    else:
        # No NaN among the printed numbers; the words the user typed (a file named "nan", found
        # by the long profile: "wrote nan") are echoed, not computed.
        typed = {a.lower() for a in argv}
        assert "nan" not in [w for w in out.getvalue().lower().split() if w not in typed], (argv, out.getvalue())
