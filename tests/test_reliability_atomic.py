"""Files written whole or not at all (issue 20, docs/reliability.md "Files written whole or not
at all"): the ParaView export (C++ write_vtu) and the study's files (study.json, the variant
records, results.csv / .parquet, sensitivities.csv, candidates.csv, index.html) and the ride
report (config.json, the CSV and npz files, fatigue.json, index.html).

A write is interrupted at an exact point by a file-size limit (RLIMIT_FSIZE) in a child
process: with SIGXFSZ at its default the kernel kills the process in the middle of the write
(like a kill -9 at that byte), with SIGXFSZ ignored the write fails with EFBIG (like a full
disk), which the writer sees as an error. Afterwards the target holds its old content or does
not exist, every file that looks finished is complete (parses, whole rows), and only hidden
temporaries (".<name>.*.part*") may be left behind by a kill.
"""
import csv
import json
import os
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

PREAMBLE = """
import resource, signal, sys
def limit(nbytes, kill):
    signal.signal(signal.SIGXFSZ, signal.SIG_DFL if kill else signal.SIG_IGN)
    resource.setrlimit(resource.RLIMIT_CORE, (0, 0))
    resource.setrlimit(resource.RLIMIT_FSIZE, (nbytes, resource.RLIM_INFINITY))
"""


def run_child(code: str, cwd: Path, timeout=120):
    env = dict(os.environ, PYTHONDONTWRITEBYTECODE="1", OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1")
    return subprocess.run([sys.executable, "-c", PREAMBLE + textwrap.dedent(code)], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=timeout)


def visible(folder: Path):
    return sorted(p for p in folder.rglob("*") if p.is_file() and not p.name.startswith("."))


def hidden_temporaries(folder: Path):
    return sorted(p.name for p in folder.rglob(".*") if p.is_file())


VTU = """
import coilspring
from coilspring.errors import SolverError
model = coilspring.SolidModel(coilspring.presets.paper(), mesh="coarse")
limit(32 * 1024, kill={kill})
try:
    model.export_vtu("spring.vtu")
except SolverError as e:
    print("SolverError:", e)
    sys.exit(3)
"""


@pytest.mark.parametrize("kill", [True, False], ids=["killed", "write-error"])
def test_interrupted_vtu_export_leaves_the_old_file(tmp_path, kill):
    old = "<?xml version=\"1.0\"?>\n<!-- the previous export -->\n"
    (tmp_path / "spring.vtu").write_text(old)
    r = run_child(VTU.format(kill=kill), tmp_path)
    if kill:
        assert r.returncode == -signal.SIGXFSZ, (r.returncode, r.stderr[-2000:])
    else:  # EFBIG: a named error, the temporary removed
        assert r.returncode == 3, (r.returncode, r.stdout, r.stderr[-2000:])
        assert "spring.vtu" in r.stdout and "File too large" in r.stdout, r.stdout
        assert hidden_temporaries(tmp_path) == []
    assert (tmp_path / "spring.vtu").read_text() == old
    assert [p.name for p in visible(tmp_path)] == ["spring.vtu"]
    assert all(n.startswith(".spring.vtu.") and n.endswith(".part") for n in hidden_temporaries(tmp_path))


def test_vtu_export_replaces_the_file_whole(tmp_path):
    r = run_child("""
        import coilspring
        model = coilspring.SolidModel(coilspring.presets.paper(), mesh="coarse")
        open("spring.vtu", "w").write("old")
        model.export_vtu("spring.vtu")
        print(len(model.mesh.nodes))
    """, tmp_path)
    assert r.returncode == 0, r.stderr[-2000:]
    text = (tmp_path / "spring.vtu").read_text()
    assert text.rstrip().endswith("</VTKFile>") and f'NumberOfPoints="{int(r.stdout)}"' in text
    assert hidden_temporaries(tmp_path) == []
    assert oct((tmp_path / "spring.vtu").stat().st_mode & 0o777) == oct(0o666 & ~_umask())


def _umask():
    mask = os.umask(0)
    os.umask(mask)
    return mask


STUDY = """
from coilspring.study import make_definition, parse_vary, run_study
import coilspring
definition = make_definition(coilspring.presets.paper().to_dict(),
                             [parse_vary("active_coils=3.6,3.8"), parse_vary("wire_diameter=0.039,0.040")],
                             models=("chain",), mesh="coarse")
limit({limit}, kill=True)
run_study(definition, "study", workers=0, quiet=True)
print("finished")
"""


def assert_complete(path: Path):
    """A visible file of the study folder is whole: JSON parses, CSV rows have the header's
    width, the HTML page is closed."""
    if path.suffix == ".npz":
        import numpy as np
        with np.load(path) as data:  # a cut-off zip does not open
            assert data.files, path
        return
    if path.suffix == ".parquet":
        data = path.read_bytes()
        assert data[:4] == data[-4:] == b"PAR1", path
        return
    text = path.read_text(encoding="utf-8")
    if path.suffix == ".json":
        json.loads(text)
    elif path.suffix == ".csv":
        rows = list(csv.reader(text.splitlines()))
        assert rows and all(len(r) == len(rows[0]) for r in rows), path
        assert text.endswith("\n"), path
    elif path.suffix == ".html":
        assert text.rstrip().endswith("</html>"), path


def killed_while_writing(code: str, folder: Path) -> Path:
    """Runs `code` (which sets a file-size limit that kills it) in folder's parent; checks that
    it was killed inside a write and that every visible file of `folder` is complete."""
    r = run_child(code, folder.parent)
    assert r.returncode == -signal.SIGXFSZ, (r.returncode, r.stdout, r.stderr[-2000:])
    for p in visible(folder):
        assert_complete(p)
    assert all(".part" in n or n.endswith(".tmp") for n in hidden_temporaries(folder))
    assert hidden_temporaries(folder), "the kill should have caught a write in progress"
    return folder


# Each limit kills the child inside another file (seen on this machine; the test does not rely
# on which): 1 KiB in study.json, 8 KiB in results.parquet, 48 KiB in the report's index.html
# with its embedded scatter matrix. Written directly, each of them was left cut off.
@pytest.mark.parametrize("limit", [1024, 8 * 1024, 48 * 1024])
def test_killed_study_never_leaves_a_file_that_looks_complete(tmp_path, limit):
    folder = killed_while_writing(STUDY.format(limit=limit), tmp_path / "study")
    if (folder / "index.html").exists():  # written last: its presence means the study is complete
        assert (folder / "results.csv").exists()


def test_study_write_error_is_named_and_leaves_no_temporary(tmp_path):
    r = run_child("""
        from coilspring.study import table
        rows = [{"variant": i, "status": "ok", "hash": "%020d" % i, "value": 0.1 * i} for i in range(5000)]
        table.write_csv(rows[:3], "results.csv")
        limit(16 * 1024, kill=False)
        try:
            table.write_csv(rows, "results.csv")
        except OSError as e:
            print("OSError", e.errno)
            sys.exit(3)
    """, tmp_path)
    assert r.returncode == 3 and "OSError 27" in r.stdout, (r.returncode, r.stdout, r.stderr[-2000:])  # EFBIG
    assert hidden_temporaries(tmp_path) == []
    rows = list(csv.DictReader((tmp_path / "results.csv").read_text().splitlines()))
    assert [int(r["variant"]) for r in rows] == [0, 1, 2]  # the old table, whole


RIDE = """
from coilspring import cli
limit({limit}, kill=True)
cli.main(["ride", "--models", "linear", "--duration", "1", "--speed", "120", "--out", "ride", "--quiet"])
print("finished")
"""


# The limit is per file: the first file that outgrows it is cut. For this 1 s ride (sizes seen on
# this machine: config.json 1.4 KB, time_linear.csv 270 KB, outputs_linear.npz 470 KB, index.html
# 890 KB) 1 KiB cuts config.json, 300 KiB the outputs, 600 KiB index.html; written directly,
# each was left cut off. The test does not rely on which file it catches.
@pytest.mark.parametrize("limit", [1024, 300 * 1024, 600 * 1024])
def test_killed_ride_report_never_leaves_a_file_that_looks_complete(tmp_path, limit):
    folder = killed_while_writing(RIDE.format(limit=limit), tmp_path / "ride")
    assert not (folder / "index.html").exists()  # written last: only a complete report has it
