"""Reading and writing the flexible model's NPZ file safely (issue 20; format in docs/flexible.md).

``write_model_file`` writes to a temporary name and renames it, so a process killed halfway never
leaves a file that looks complete. ``read_model_file`` checks everything before the model uses
it: the file itself (missing, a directory, empty, not an NPZ archive, truncated), the format tag
and its version, that every array is present, numeric where it must be, finite, and of the shape
the others imply. Each failure is an InvalidParameterError that says which.
"""
from __future__ import annotations

import json
import zipfile
from pathlib import Path

import numpy as np

from coilspring.errors import InvalidParameterError
from coilspring.spec import atomic_path

FORMAT_NAME = "coilspring.models.flexible"

#: Every array the file holds (docs/flexible.md, "File format").
REQUIRED = ("format", "spec_json", "mass", "stiffness", "damping", "modal_ratios", "loss_factor", "fmax",
            "frequencies_hz", "interface_master_dofs", "interface_extra_nodes", "interface_count",
            "coordinate_labels", "mode_labels", "mode_energy_fractions", "point_names", "point_coils",
            "point_angles", "point_nodes", "point_stress_modes", "mesh_nodes", "mesh_elements")


def write_model_file(path: Path, arrays: dict) -> None:
    """np.savez to ``path`` (which must end in .npz) through a temporary file and a rename."""
    with atomic_path(path) as tmp:
        with open(tmp, "wb") as f:
            np.savez(f, **arrays)


def read_model_file(path, file_format: str) -> dict:
    """The arrays of a saved flexible model, checked; raises InvalidParameterError naming the problem."""
    path = Path(path)
    name = str(path)
    if path.is_dir():
        raise InvalidParameterError(f"path: {name!r} is a directory, not a saved model (.npz)")
    if not path.exists():
        raise InvalidParameterError(f"path: no such file {name!r}")
    if path.stat().st_size == 0:
        raise InvalidParameterError(f"path: {name!r} is empty (0 bytes), not a saved model")
    try:
        with np.load(path, allow_pickle=False) as z:
            if not isinstance(z, np.lib.npyio.NpzFile):
                raise InvalidParameterError(f"path: {name!r} is a single .npy array, not a saved model (.npz)")
            files = set(z.files)
            if "format" not in files:
                raise InvalidParameterError(f"path: {name!r} is an NPZ archive but not a coilspring model "
                                            f"(no 'format' tag)")
            tag = str(z["format"])
            if tag != file_format:
                if tag.startswith(FORMAT_NAME + "/"):
                    raise InvalidParameterError(f"path: {name!r} has format version {tag.split('/', 1)[1]!r}; "
                                                f"this coilspring reads {file_format!r}")
                raise InvalidParameterError(f"path: {name!r} is not a {file_format} file (format tag {tag[:60]!r})")
            missing = [k for k in REQUIRED if k not in files]
            if missing:
                raise InvalidParameterError(f"path: {name!r} lacks the array {missing[0]!r} "
                                            f"(truncated or written by something else)")
            d = {k: z[k] for k in REQUIRED}
    except InvalidParameterError:
        raise
    except (zipfile.BadZipFile, EOFError, OSError, ValueError, KeyError, zipfile.LargeZipFile) as err:
        # numpy reports a non-archive as "Cannot load file containing pickled data" / "invalid
        # load key"; a cut-off archive as BadZipFile or EOFError.
        raise InvalidParameterError(f"path: {name!r} is truncated or corrupted, or not a saved model "
                                    f"({type(err).__name__}: {err})") from None
    _check_arrays(name, d)
    return d


def _fail(name, key, what):
    raise InvalidParameterError(f"path: {name!r}: array {key!r} {what}")


def _numeric(name, d, key, shape, integer=False):
    a = d[key]
    kind = "iu" if integer else "fiu"
    if a.dtype.kind not in kind:
        _fail(name, key, f"must be {'integer' if integer else 'numeric'}, has dtype {a.dtype}")
    if a.shape != shape:
        _fail(name, key, f"must have shape {shape}, has {a.shape}")
    if not integer and not np.all(np.isfinite(a)):
        _fail(name, key, "has NaN or infinite entries")
    return a


def _text(name, d, key, shape):
    a = d[key]
    if a.dtype.kind != "U" or a.shape != shape:
        _fail(name, key, f"must be text of shape {shape}, has dtype {a.dtype} and shape {a.shape}")
    return a


def _check_arrays(name: str, d: dict) -> None:
    from coilspring.spec import SpringSpec

    _text(name, d, "spec_json", ())
    try:
        d["spec"] = SpringSpec.from_dict(json.loads(str(d["spec_json"])))
    except (ValueError, TypeError, RecursionError) as err:
        _fail(name, "spec_json", f"is not a valid spring definition ({err})")
    m = d["mass"]
    if m.ndim != 2 or m.shape[0] != m.shape[1] or m.shape[0] == 0:
        _fail(name, "mass", f"must be a non-empty square matrix, has shape {m.shape}")
    r = m.shape[0]
    for key in ("mass", "stiffness", "damping"):
        a = _numeric(name, d, key, (r, r))
        if not np.allclose(a, a.T, rtol=1e-9, atol=1e-12 * max(1.0, float(np.max(np.abs(a))))):
            _fail(name, key, "must be symmetric")
    nb = int(_numeric(name, d, "interface_count", (), integer=True))
    if not 0 < nb < r:
        _fail(name, "interface_count", f"must be in 1..{r - 1} (the matrices are {r} x {r}), is {nb}")
    modes = r - nb
    f = _numeric(name, d, "frequencies_hz", (modes,))
    if np.any(f <= 0) or np.any(np.diff(f) < 0):
        _fail(name, "frequencies_hz", "must be positive and ascending")
    ratios = _numeric(name, d, "modal_ratios", (modes,))
    if np.any(ratios < 0) or np.any(ratios >= 1):
        _fail(name, "modal_ratios", "must be in [0, 1)")
    eta = float(_numeric(name, d, "loss_factor", ()))
    if not 0 <= eta < 2:
        _fail(name, "loss_factor", f"must be in [0, 2), is {eta}")
    if float(_numeric(name, d, "fmax", ())) <= 0:
        _fail(name, "fmax", "must be > 0 Hz")
    masters = d["interface_master_dofs"]
    extra = d["interface_extra_nodes"]
    if masters.ndim != 1 or extra.ndim != 1:
        _fail(name, "interface_master_dofs", "and interface_extra_nodes must be 1-D")
    _numeric(name, d, "interface_master_dofs", masters.shape, integer=True)
    _numeric(name, d, "interface_extra_nodes", extra.shape, integer=True)
    if masters.size + 3 * extra.size != nb:
        _fail(name, "interface_count", f"is {nb} but the interface lists {masters.size} master DOFs and "
                                        f"{extra.size} extra nodes (x 3)")
    if np.any(masters < 0) or np.any(masters >= 12):
        _fail(name, "interface_master_dofs", "must index the 12 master DOFs (0..11)")
    _text(name, d, "coordinate_labels", (r,))
    _text(name, d, "mode_labels", (modes,))
    fractions = _numeric(name, d, "mode_energy_fractions", (modes, 3))
    if np.any(fractions < -1e-12) or np.any(fractions > 1 + 1e-12):
        _fail(name, "mode_energy_fractions", "must be in [0, 1]")
    names = d["point_names"]
    if names.ndim != 1:
        _fail(name, "point_names", f"must be 1-D, has shape {names.shape}")
    p = names.shape[0]
    _text(name, d, "point_names", (p,))
    _numeric(name, d, "point_coils", (p,))
    _numeric(name, d, "point_angles", (p,))
    _numeric(name, d, "point_stress_modes", (6 * p, r))
    nodes = d["mesh_nodes"]
    if nodes.ndim != 2 or nodes.shape[1] != 3 or nodes.shape[0] < 10:
        _fail(name, "mesh_nodes", f"must be an N x 3 array of node positions (N >= 10), has shape {nodes.shape}")
    _numeric(name, d, "mesh_nodes", nodes.shape)
    n = nodes.shape[0]
    elements = d["mesh_elements"]
    if elements.ndim != 2 or elements.shape[1] != 10:
        _fail(name, "mesh_elements", f"must be an E x 10 array (TET10), has shape {elements.shape}")
    _numeric(name, d, "mesh_elements", elements.shape, integer=True)
    if elements.size and (elements.min() < 0 or elements.max() >= n):
        _fail(name, "mesh_elements", f"must index the {n} mesh nodes")
    point_nodes = _numeric(name, d, "point_nodes", (p,), integer=True)
    if np.any(point_nodes < 0) or np.any(point_nodes >= n):
        _fail(name, "point_nodes", f"must index the {n} mesh nodes")
    if np.any(extra < 0) or np.any(extra >= n):
        _fail(name, "interface_extra_nodes", f"must index the {n} mesh nodes")
