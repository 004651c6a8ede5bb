"""The text progress bar: redraws in place on a terminal, one line per stage elsewhere."""
import io

from coilspring.cli.progressbar import ProgressBar, step


class Terminal(io.StringIO):
    def isatty(self):
        return True


def test_terminal_bar_redraws_and_closes_each_stage():
    out = Terminal()
    bar = ProgressBar("solid build", stream=out)
    assert bar(0.0, "meshing") is True and bar(1.0, "meshing") is True
    assert bar(0.5, "assembly") is True
    bar.close()
    text = out.getvalue()
    assert "\r  [" in text and "100.0%" in text and "solid build: meshing (" in text
    assert text.rstrip().endswith("s)") and "solid build: assembly (" in text


def test_log_mode_prints_one_line_per_stage_and_quiet_prints_nothing():
    out = io.StringIO()
    with step("chain simulate", stream=out) as bar:
        for i in range(100):
            bar(i / 100, "integrating")
    lines = out.getvalue().splitlines()
    assert len(lines) == 1 and lines[0].startswith("  chain simulate: integrating (")
    quiet = io.StringIO()
    with step("x", enabled=False, stream=quiet) as bar:
        assert bar(0.5, "y") is True
    assert quiet.getvalue() == ""
