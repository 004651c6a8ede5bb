"""Worker process of tests/test_fuzz_capi.py: drives the C ABI (libcoilspring_c.so, through
ctypes) with the calls the test sends, one JSON case a line on stdin, and answers one JSON line
a case: every call's status, whether a failed call left a message, and any output that is not
finite. It runs in its own process so that a crash (segfault, abort) in the library ends this
process only; the test sees the dead worker and fails with the case that killed it.

Usage: python capi_fuzz_worker.py LIBRARY"""
import ctypes as C
import json
import math
import sys

lib = C.CDLL(sys.argv[1])
P = C.c_void_p
D = C.c_double
DP = C.POINTER(C.c_double)
IP = C.POINTER(C.c_int)
SIGS = {
    "cs_last_error": ([], C.c_char_p),
    "cs_element_open": ([C.c_char_p, C.POINTER(P)], C.c_int),
    "cs_element_free": ([P], None),
    "cs_element_seat_dof_count": ([P, IP], C.c_int),
    "cs_element_seat_dof_name": ([P, C.c_int, C.POINTER(C.c_char_p)], C.c_int),
    "cs_element_point_count": ([P, IP], C.c_int),
    "cs_element_point_name": ([P, C.c_int, C.POINTER(C.c_char_p)], C.c_int),
    "cs_element_contact_count": ([P, IP], C.c_int),
    "cs_element_kind": ([P, C.POINTER(C.c_char_p)], C.c_int),
    "cs_element_set_preload_deflection": ([P, D], C.c_int),
    "cs_element_set_preload_force": ([P, D], C.c_int),
    "cs_element_preload_deflection": ([P, DP], C.c_int),
    "cs_element_set_seat_motion": ([P, DP, DP], C.c_int),
    "cs_element_reset": ([P, D], C.c_int),
    "cs_element_do_step": ([P, D, D], C.c_int),
    "cs_element_time": ([P, DP], C.c_int),
    "cs_element_seat_forces": ([P, DP], C.c_int),
    "cs_element_stress": ([P, DP], C.c_int),
    "cs_element_closed_contacts": ([P, IP], C.c_int),
    "cs_element_force_jacobian": ([P, DP], C.c_int),
    "cs_element_state_size": ([P, C.POINTER(C.c_size_t)], C.c_int),
    "cs_element_get_state": ([P, DP, C.c_size_t], C.c_int),
    "cs_element_set_state": ([P, DP, C.c_size_t], C.c_int),
}
for name, (args, res) in SIGS.items():
    f = getattr(lib, name)
    f.argtypes, f.restype = args, res

#: Calls that take (element, pointer to one output): a NULL element and a NULL output are both
#: defined (CS_INVALID_ARGUMENT) by the API.
ONE_OUTPUT = {"cs_element_seat_dof_count": C.c_int, "cs_element_point_count": C.c_int,
              "cs_element_contact_count": C.c_int, "cs_element_kind": C.c_char_p,
              "cs_element_preload_deflection": C.c_double, "cs_element_time": C.c_double,
              "cs_element_closed_contacts": C.c_int, "cs_element_state_size": C.c_size_t}


class Case:
    def __init__(self):
        self.calls = []      # [name, status, has_message]
        self.nonfinite = []  # outputs of successful calls that are not finite

    def call(self, name, *args):
        status = getattr(lib, name)(*args)
        msg = lib.cs_last_error().decode("utf-8", "replace") if status != 0 else ""
        self.calls.append([name, status, bool(msg.strip()), msg[:200]])
        return status

    def finite(self, name, values):
        bad = [v for v in values if not math.isfinite(v)]
        if bad:
            self.nonfinite.append([name, repr(bad[:3])])


def doubles(values, n):
    """n doubles from the given values, repeated (the API's arrays always have the model's size)."""
    values = values or [0.0]
    return (C.c_double * n)(*[values[i % len(values)] for i in range(n)])


def sizes(h):
    n, p, c = C.c_int(0), C.c_int(0), C.c_size_t(0)
    lib.cs_element_seat_dof_count(h, C.byref(n))
    lib.cs_element_point_count(h, C.byref(p))
    lib.cs_element_state_size(h, C.byref(c))
    return n.value, p.value, c.value


def outputs(case, h):
    m, p, s = sizes(h)
    f = (C.c_double * max(m, 1))()
    if case.call("cs_element_seat_forces", h, f) == 0:
        case.finite("seat_forces", f[:m])
    st = (C.c_double * max(7 * p, 1))()
    if case.call("cs_element_stress", h, st) == 0:
        case.finite("stress", st[:7 * p])
    J = (C.c_double * max(m * m, 1))()
    if case.call("cs_element_force_jacobian", h, J) == 0:
        case.finite("force_jacobian", J[:m * m])
    t = C.c_double()
    if case.call("cs_element_time", h, C.byref(t)) == 0:
        case.finite("time", [t.value])
    k = C.c_int()
    case.call("cs_element_closed_contacts", h, C.byref(k))


def run_op(case, h, op):
    kind = op[0]
    m, p, s = sizes(h)
    if kind == "preload_deflection":
        case.call("cs_element_set_preload_deflection", h, op[1])
    elif kind == "preload_force":
        case.call("cs_element_set_preload_force", h, op[1])
    elif kind == "motion":
        case.call("cs_element_set_seat_motion", h, doubles(op[1], max(m, 1)), doubles(op[2], max(m, 1)))
    elif kind == "reset":
        case.call("cs_element_reset", h, op[1])
    elif kind == "step":  # op[1]: None = from the element's time, else this start time
        t = C.c_double()
        lib.cs_element_time(h, C.byref(t))
        case.call("cs_element_do_step", h, t.value if op[1] is None else op[1], op[2])
    elif kind == "outputs":
        outputs(case, h)
    elif kind == "name":
        name = C.c_char_p()
        case.call("cs_element_seat_dof_name", h, op[1], C.byref(name))
        case.call("cs_element_point_name", h, op[1], C.byref(name))
    elif kind == "get_state":  # op[1]: size offset from the right one (0 = right)
        n = max(0, s + op[1])
        buf = (C.c_double * max(n, s, 1))()
        case.call("cs_element_get_state", h, buf, n)
    elif kind == "set_state":  # op[1]: mode, op[2]: index, op[3]: value
        buf = (C.c_double * max(s, 1))()
        lib.cs_element_get_state(h, buf, s)
        mode, n = op[1], s
        if mode == "poke" and s:
            buf[op[2] % s] = op[3]
        elif mode == "shorter":
            n = max(0, s - 1 - op[2] % max(s, 1))
        elif mode == "random":
            for i in range(s):
                buf[i] = op[3] * (i + 1)
        case.call("cs_element_set_state", h, buf, n)
    elif kind == "null":  # a NULL element or a NULL output pointer
        fn, which = op[1], op[2]
        if fn in ONE_OUTPUT:
            out = ONE_OUTPUT[fn]()
            case.call(fn, None if which == "element" else h, None if which == "output" else C.byref(out))
        elif fn in ("cs_element_seat_forces", "cs_element_force_jacobian", "cs_element_stress"):
            buf = (C.c_double * max(7 * p, m * m, 1))()
            case.call(fn, None if which == "element" else h, None if which == "output" else buf)
        elif fn == "cs_element_set_seat_motion":
            buf = doubles([0.0], max(m, 1))
            case.call(fn, None if which == "element" else h, None if which == "output" else buf, buf)
        elif fn in ("cs_element_set_state", "cs_element_get_state"):
            buf = (C.c_double * max(s, 1))()
            case.call(fn, None if which == "element" else h, None if which == "output" else buf, s)
        elif fn == "cs_element_do_step":
            case.call(fn, None, 0.0, 1e-3)
        elif fn == "cs_element_reset":
            case.call(fn, None, 0.0)
        elif fn == "cs_element_free":
            lib.cs_element_free(None)
    else:
        raise ValueError(f"unknown op {kind}")


def run_case(case_in):
    case = Case()
    h = P()
    path = case_in["path"]
    status = case.call("cs_element_open", None if path is None else path.encode("utf-8", "surrogateescape"),
                       C.byref(h))
    opened = status == 0
    if opened:
        try:
            for op in case_in.get("ops", []):
                run_op(case, h, op)
            outputs(case, h)
        finally:
            lib.cs_element_free(h)
    return {"opened": opened, "calls": case.calls, "nonfinite": case.nonfinite}


def main():
    for line in sys.stdin:
        print(json.dumps(run_case(json.loads(line))), flush=True)


if __name__ == "__main__":
    main()
