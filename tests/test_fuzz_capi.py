"""Fuzz: the C ABI (cpp/include/coilspring/coilspring.h, libcoilspring_c.so) through ctypes
(issue 20). Hypothesis draws reduced-model files (the valid ones of a chain with coil contact
and one without, corrupted: bytes flipped, cut, inserted, zeroed, with or without the CRC and
length repaired so the damage reaches the record parser; and non-files: empty, a folder, a
missing path, NULL) and call sequences on an opened element (NaN, infinite and huge preloads,
seat motions, start times and steps, negative and zero steps, steps from the wrong time, names
by out-of-range index, states of the wrong size or with poked values, NULL elements and NULL
output pointers where the API defines them).

Every call must end in one of the five cs_status codes, a failed call must leave a message in
cs_last_error(), a successful call's outputs must be finite, and nothing may crash or hang: the
calls run in a worker process (tests/capi_fuzz_worker.py), so a segfault or abort ends the
worker, not pytest, and fails the case that caused it; a case that takes longer than
CASE_TIMEOUT seconds fails as a hang.
"""
import json
import os
import subprocess
import sys
import zlib
from pathlib import Path

import pytest
from hypothesis import example, given, strategies as st

import coilspring
from coilspring.io.reduced_model import ReducedModelFile

from fuzz_profile import fuzz_settings, seeded

ROOT = Path(__file__).resolve().parent.parent
WORKER = Path(__file__).with_name("capi_fuzz_worker.py")
CASE_TIMEOUT = 20.0  # s: far above a case's few milliseconds; a hang fails the case
STATUSES = {0, 1, 2, 3, 4}  # CS_OK .. CS_INTERNAL_ERROR


def find_library():
    for d in (ROOT / "build" / "python", ROOT / "build"):
        hits = sorted(d.glob("libcoilspring_c.so*")) if d.is_dir() else []
        if hits:
            return hits[0]
    return None


class Worker:
    """The ctypes worker; restarted after a crash (the test fails first)."""

    def __init__(self, library):
        self.library = library
        self.proc = None

    def start(self):
        self.proc = subprocess.Popen([sys.executable, str(WORKER), str(self.library)], stdin=subprocess.PIPE,
                                     stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)

    def run(self, case):
        if self.proc is None or self.proc.poll() is not None:
            self.start()
        import selectors

        self.proc.stdin.write(json.dumps(case) + "\n")
        self.proc.stdin.flush()
        sel = selectors.DefaultSelector()
        sel.register(self.proc.stdout, selectors.EVENT_READ)
        ready = sel.select(CASE_TIMEOUT)
        sel.close()
        if not ready:
            self.proc.kill()
            self.proc.wait()
            self.proc = None
            pytest.fail(f"C ABI hang: no answer within {CASE_TIMEOUT} s for case {case}")
        line = self.proc.stdout.readline()
        if not line:
            code = self.proc.wait()
            err = self.proc.stderr.read()[-2000:]
            self.proc = None
            pytest.fail(f"C ABI crash: the worker died (exit {code}) on case {case}\n{err}")
        return json.loads(line)

    def close(self):
        if self.proc is not None and self.proc.poll() is None:
            self.proc.stdin.close()
            self.proc.wait(timeout=30)


@pytest.fixture(scope="module")
def worker(tmp_path_factory):
    library = find_library()
    if library is None:
        pytest.skip("libcoilspring_c.so is not built (scripts/setup.sh builds it in build/python): "
                    "the C ABI was NOT fuzzed")
    w = Worker(library)
    w.tmp = tmp_path_factory.mktemp("capi")
    w.files = valid_files(w.tmp)
    yield w
    w.close()


def valid_files(d: Path):
    """name -> bytes of a valid reduced-model file: the chain with coil contact and without."""
    spec = coilspring.presets.paper()
    out = {}
    for name, contact in (("contact", True), ("free", False)):
        path = d / f"{name}.csrm"
        ReducedModelFile.from_chain(coilspring.ChainModel(spec, n_masses=6, contact=contact)).write(path)
        out[name] = path.read_bytes()
    return out


def repaired(data: bytes) -> bytes:
    """The length field and the CRC-32 trailer made to match (docs/reduced_model_file.md)."""
    if len(data) < 28 or data[:8] != b"COILSPRM":
        return data
    body = bytearray(data)
    body[16:24] = (len(data) - 28).to_bytes(8, "little")
    body[-4:] = zlib.crc32(bytes(body[:-4])).to_bytes(4, "little")
    return bytes(body)


@st.composite
def damaged(draw, data: bytes) -> bytes:
    b = bytearray(data)
    for _ in range(draw(st.integers(1, 4))):
        kind = draw(st.sampled_from(["flip", "cut", "insert", "zero", "word", "garbage"]))
        k = draw(st.integers(0, max(len(b) - 1, 0)))
        if kind == "flip" and b:
            b[k] ^= 1 << draw(st.integers(0, 7))
        elif kind == "cut":
            del b[k:k + draw(st.integers(1, 64)) if draw(st.booleans()) else len(b)]
        elif kind == "insert":
            b[k:k] = draw(st.binary(min_size=1, max_size=32))
        elif kind == "zero":
            b[k:k + 8] = bytes(len(b[k:k + 8]))
        elif kind == "word":  # a size or count field set to something extreme
            b[k:k + 8] = draw(st.sampled_from([2**64 - 1, 2**63, 2**32, 2**31 - 1, 0, 1])).to_bytes(8, "little")
        else:
            b = bytearray(draw(st.binary(max_size=200)))
    out = bytes(b)
    return repaired(out) if draw(st.booleans()) else out


value = st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.floats(-1.0, 1.0),
                  st.sampled_from([0.0, -0.0, 1e300, -1e300, 1e-300, 5e-324, 1e6, -1e6, 0.05]))
step = st.one_of(value, st.sampled_from([1e-4, 1e-3, 1e-2, 0.0, -1e-3]))
ONE_OUTPUT = ["cs_element_seat_dof_count", "cs_element_point_count", "cs_element_contact_count", "cs_element_kind",
              "cs_element_preload_deflection", "cs_element_time", "cs_element_closed_contacts",
              "cs_element_state_size", "cs_element_seat_forces", "cs_element_force_jacobian",
              "cs_element_set_seat_motion", "cs_element_set_state", "cs_element_get_state"]
op = st.one_of(
    st.tuples(st.just("preload_deflection"), value),
    st.tuples(st.just("preload_force"), st.one_of(value, st.floats(-1e6, 1e6))),
    st.tuples(st.just("motion"), st.lists(value, max_size=6), st.lists(value, max_size=6)),
    st.tuples(st.just("reset"), value),
    st.tuples(st.just("step"), st.one_of(st.none(), value), step),
    st.tuples(st.just("outputs")),
    st.tuples(st.just("name"), st.integers(-2**31, 2**31 - 1) | st.integers(-2, 20)),
    st.tuples(st.just("get_state"), st.integers(-3, 3)),
    st.tuples(st.just("set_state"), st.sampled_from(["same", "poke", "shorter", "random"]),
              st.integers(0, 10**6), value),
    st.tuples(st.just("null"), st.sampled_from(ONE_OUTPUT + ["cs_element_stress", "cs_element_do_step",
                                                             "cs_element_reset", "cs_element_free"]),
              st.sampled_from(["element", "output"])),
)


@st.composite
def cases(draw, files, tmp):
    source = draw(st.sampled_from(["valid", "damaged", "damaged", "empty", "folder", "missing", "null"]))
    name = draw(st.sampled_from(sorted(files)))
    path = str(tmp / "case.csrm")
    if source == "valid":
        Path(path).write_bytes(files[name])
    elif source == "damaged":
        Path(path).write_bytes(draw(damaged(files[name])))
    elif source == "empty":
        Path(path).write_bytes(b"")
    elif source == "folder":
        path = str(tmp)
    elif source == "missing":
        path = str(tmp / "no such.csrm")
    else:
        path = None
    return {"source": source, "path": path, "ops": draw(st.lists(op, max_size=12))}


def check(case, answer):
    for name, status, has_message, message in answer["calls"]:
        assert status in STATUSES, (name, status, case)
        if status != 0:
            assert has_message, f"{name} returned {status} without a message in cs_last_error(): {case}"
    assert answer["nonfinite"] == [], (answer["nonfinite"], case)
    open_status = answer["calls"][0][1]
    if case["source"] in ("empty", "missing", "folder"):
        assert open_status == 2, answer["calls"][0]  # CS_FILE_ERROR
    if case["source"] == "null":
        assert open_status == 1, answer["calls"][0]  # CS_INVALID_ARGUMENT: path must not be NULL
    if case["source"] == "valid":
        assert answer["opened"], answer["calls"][0]


@fuzz_settings(120)
@seeded
@given(data=st.data())
@example(data=None)
def test_c_abi_never_crashes_and_always_names_the_error(worker, data):
    tmp, files = worker.tmp, worker.files
    if data is None:  # the calls a careful caller makes, plus each documented misuse once
        case = {"source": "valid", "path": str(tmp / "case.csrm"),
                "ops": [["preload_deflection", 0.01], ["reset", 0.0], ["motion", [0.001], [0.0]], ["step", None, 1e-3],
                        ["outputs"], ["step", 1.0, 1e-3], ["step", None, -1e-3], ["step", None, float("nan")],
                        ["get_state", 1], ["set_state", "shorter", 0, 0.0], ["set_state", "poke", 0, float("nan")],
                        ["name", 99]] + [["null", f, w] for f in ONE_OUTPUT for w in ("element", "output")]}
        Path(case["path"]).write_bytes(files["contact"])
    else:
        case = data.draw(cases(files, tmp))
    answer = worker.run(case)
    check(case, answer)
    if data is None:  # the misuses are refused, each with its own status
        statuses = {name: status for name, status, _, _ in answer["calls"]}
        assert statuses["cs_element_reset"] == 0 and statuses["cs_element_get_state"] == 1
        assert statuses["cs_element_seat_dof_name"] == 1


def test_c_abi_names_a_folder_an_empty_and_a_missing_file(worker):
    """Regression (found by the fuzz test above): opening a folder gave CS_INTERNAL_ERROR with
    "basic_filebuf::underflow error reading the file: Is a directory"."""
    tmp = worker.tmp
    (tmp / "empty.csrm").write_bytes(b"")
    for path, words in ((str(tmp), "is a directory"), (str(tmp / "empty.csrm"), "truncated"),
                        (str(tmp / "none.csrm"), "cannot be opened")):
        answer = worker.run({"source": "x", "path": path, "ops": []})
        name, status, has_message, message = answer["calls"][0]
        assert status == 2 and words in message and path in message, answer["calls"][0]  # CS_FILE_ERROR


def test_c_abi_refuses_a_step_too_small_to_compute(worker):
    """Regression (found by the long profile of the fuzz test above): a 1e-300 s step was taken
    and gave NaN seat forces (the step's interpolation divides by h^2, which underflows)."""
    path = worker.tmp / "valid.csrm"
    path.write_bytes(worker.files["contact"])
    answer = worker.run({"source": "valid", "path": str(path),
                         "ops": [["step", None, 1e-300], ["step", None, 1e-13], ["step", None, 1e-12]]})
    steps = [c for c in answer["calls"] if c[0] == "cs_element_do_step"]
    assert [s[1] for s in steps] == [1, 1, 0], steps  # CS_INVALID_ARGUMENT twice, then a picosecond step
    assert all("step size" in s[3] and "1e-12" in s[3] for s in steps[:2]), steps
    assert answer["nonfinite"] == []
