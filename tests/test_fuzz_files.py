"""Fuzz: measured-sweep CSV files and saved model files (issue 20). Every case reads (then the
arrays are finite and of the shape asked for) or is an InvalidParameterError naming the problem.
"""
import io
import zipfile

import numpy as np
from hypothesis import given, strategies as st

import coilspring
from coilspring import InvalidParameterError
from coilspring.workbench.measured import load_sweep_csv, measured_stiffness

from fuzz_profile import fuzz_settings, seeded
from reliability_helpers import saved_flexible_model

cell = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.floats(-1e3, 1e3).map(lambda v: f"{v:.6g}"),
    st.sampled_from(["", " ", "nan", "inf", "-inf", "1e400", "abc", "1,5", "0x10", "\u00e9", '"3"', "1e-400"]),
)


def good_lines(n):
    t = np.arange(n) * 1e-3
    return ["time,displacement,force"] + [f"{a:.6f},{np.sin(40 * a):.6f},{1e5 * np.sin(40 * a + 0.1):.6f}"
                                          for a in t]


@st.composite
def csv_texts(draw):
    n = draw(st.integers(0, 300))
    lines = good_lines(n)
    for _ in range(draw(st.integers(0, 4))):  # damage a few lines
        if not lines:
            break
        k = draw(st.integers(0, len(lines) - 1))
        kind = draw(st.sampled_from(["cell", "drop", "swap", "comment", "blank", "extra", "short", "dup"]))
        row = lines[k].split(",")
        if kind == "cell":
            row[draw(st.integers(0, len(row) - 1))] = draw(cell)
            lines[k] = ",".join(row)
        elif kind == "drop":
            del lines[k]
        elif kind == "swap" and k + 1 < len(lines):
            lines[k], lines[k + 1] = lines[k + 1], lines[k]
        elif kind == "comment":
            lines.insert(k, "# " + draw(st.text(max_size=10)))
        elif kind == "blank":
            lines.insert(k, "")
        elif kind == "extra":
            lines[k] += "," + draw(cell)
        elif kind == "short":
            lines[k] = row[0]
        elif kind == "dup":
            lines.insert(k, lines[k])
    sep = draw(st.sampled_from(["\n", "\r\n"]))
    return sep.join(lines) + draw(st.sampled_from(["", "\n"]))


@seeded
@fuzz_settings(120)
@given(text=csv_texts(), delimiter=st.sampled_from([",", ",", ",", ";", "\t", "", ",,", "a", "\n"]),
       columns=st.sampled_from([("time", "displacement", "force"), (0, 1, 2), ("2", "1", "0"), (0, 1, 7),
                                ("time", "x", "force")]),
       unit=st.sampled_from(["s", "ms", "h"]))
def test_fuzz_measured_csv(tmp_path_factory, text, delimiter, columns, unit):
    path = tmp_path_factory.mktemp("csv") / "s.csv"
    path.write_text(text, encoding="utf-8")
    try:
        s = load_sweep_csv(path, *columns, time_unit=unit, delimiter=delimiter)
    except InvalidParameterError as err:
        assert str(err).split(":")[0] in {"file", "time", "displacement", "force", "delimiter", "time_column",
                                          "displacement_column", "force_column", "time_unit", "measured"}, str(err)
        return
    assert len(s.t) == len(s.displacement) == len(s.force) >= 64
    assert np.all(np.isfinite(s.t)) and np.all(np.diff(s.t) > 0)
    try:
        est = measured_stiffness(s)
    except InvalidParameterError:
        return
    assert not np.any(np.isnan(est.frequencies))


def _arrays():
    with np.load(saved_flexible_model()) as z:
        return {k: z[k] for k in z.files}


ARRAYS = None


@seeded
@fuzz_settings(60)
@given(data=st.data())
def test_fuzz_saved_model_files(tmp_path_factory, data):
    """Damaged saved models: arrays dropped, replaced (other shape, dtype, NaN), the archive's
    bytes cut or flipped. load() gives a working model or a clear error."""
    global ARRAYS
    if ARRAYS is None:
        ARRAYS = _arrays()
    d = dict(ARRAYS)
    path = tmp_path_factory.mktemp("model") / "m.npz"
    mode = data.draw(st.sampled_from(["arrays", "bytes"]))
    if mode == "arrays":
        for _ in range(data.draw(st.integers(1, 3))):
            key = data.draw(st.sampled_from(sorted(d)))
            action = data.draw(st.sampled_from(["drop", "nan", "shape", "dtype", "scalar", "empty", "neg"]))
            a = d[key]
            if action == "drop":
                d.pop(key)
            elif action == "nan" and a.dtype.kind == "f" and a.size:
                a = a.copy()
                a.flat[data.draw(st.integers(0, a.size - 1))] = data.draw(st.sampled_from([np.nan, np.inf, -np.inf]))
                d[key] = a
            elif action == "shape" and a.ndim:
                d[key] = a[: max(0, a.shape[0] - data.draw(st.integers(1, 3)))]
            elif action == "dtype":
                try:
                    d[key] = a.astype(data.draw(st.sampled_from([str, np.float32, np.int8, bool, complex])))
                except (ValueError, TypeError):  # text that is no number stays as it was
                    pass
            elif action == "scalar":
                d[key] = np.array(data.draw(st.one_of(st.floats(), st.text(max_size=5), st.integers(-5, 5))))
            elif action == "empty":
                d[key] = np.zeros((0,))
            elif action == "neg" and a.dtype.kind in "iuf":
                d[key] = -a
        try:
            np.savez(path, **d)
        except (TypeError, ValueError):
            return
    else:
        raw = bytearray(saved_flexible_model().read_bytes())
        cut = data.draw(st.integers(0, len(raw)))
        raw = raw[:cut] if data.draw(st.booleans()) else raw
        for _ in range(data.draw(st.integers(0, 5))):
            if raw:
                raw[data.draw(st.integers(0, len(raw) - 1))] ^= data.draw(st.integers(1, 255))
        path.write_bytes(bytes(raw))
    try:
        model = coilspring.FlexibleModel.load(path)
    except InvalidParameterError as err:
        assert str(err).startswith("path:"), str(err)
        return
    # Loaded: it must compute finite answers.
    h = model.harmonic([5.0, 50.0])
    assert np.all(np.isfinite(h.point)) and np.all(np.isfinite(h.transfer))
