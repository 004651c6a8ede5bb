"""The study's table: one row per variant (in design order), written as CSV and, when pyarrow is
installed, as Parquet. Columns: variant, hash, status (ok / invalid / failed / missing), error, warnings (the spring
validator's, for a valid but unusual spring), the varied
fields, the full spring definition (dotted names for material and damping), the outputs of
evaluate.py, fatigue_damage_per_km when computed, seconds (wall time of the variant in its worker), cpu_seconds
(its CPU time: the cost without other load), attempts (runs started) and retries (runs lost to
a worker's death: attempts - 1 for local processes, the scheduler's count on Dask).
"""
from __future__ import annotations

import csv
import math
import threading
from pathlib import Path
from typing import Dict, List

from coilspring.spec import atomic_path
from coilspring.study.definition import VARIABLE_FIELDS

LEAD = ("variant", "hash", "status", "error", "warnings")
TAIL = ("seconds", "cpu_seconds", "attempts", "retries")
TEXT_COLUMNS = ("hash", "status", "error", "warnings", "ends", "name")


def flat_spec(spec: dict) -> dict:
    out = {}
    for name in VARIABLE_FIELDS:
        if "." in name:
            group, key = name.split(".", 1)
            out[name] = (spec.get(group) or {}).get(key)
        else:
            out[name] = spec.get(name)
    return out


def rows(variants, hashes, records: Dict[str, dict]) -> List[dict]:
    """One dict per variant; a variant without a record (not run yet) says status 'missing'."""
    table = []
    for v, key in zip(variants, hashes):
        rec = records.get(key) or {"status": "missing", "error": "no result (the study was interrupted)"}
        row = {"variant": v.index, "hash": key, "status": rec.get("status"), "error": rec.get("error"),
               "warnings": "; ".join(rec.get("warnings") or v.warnings) or None}
        row.update(flat_spec(v.spec))
        row.update(rec.get("outputs") or {})
        for c in TAIL:
            row[c] = rec.get(c)
        table.append(row)
    cols = columns(table)
    return [{c: row.get(c) for c in cols} for row in table]  # rectangular: a column for every output


def columns(table: List[dict]) -> List[str]:
    seen = {}
    for row in table:
        for c in row:
            if c not in LEAD and c not in TAIL:
                seen.setdefault(c, None)
    return list(LEAD) + list(seen) + list(TAIL)


def _cell(v):
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return ""
    return repr(v) if isinstance(v, float) else v  # repr: the shortest text that reads back exactly


def write_csv(table: List[dict], path) -> Path:
    path = Path(path)
    cols = columns(table)
    with atomic_path(path) as tmp, open(tmp, "w", newline="") as fh:  # temp + rename (issue 20)
        w = csv.writer(fh)
        w.writerow(cols)
        for row in table:
            w.writerow([_cell(row.get(c)) for c in cols])
    return path


def _import_pyarrow():
    try:
        import pyarrow  # noqa: F401
        import pyarrow.parquet  # noqa: F401
    except ImportError:
        pass


def preload_parquet() -> threading.Thread:
    """Imports pyarrow on a background thread (while the parent waits for its workers)."""
    thread = threading.Thread(target=_import_pyarrow, name="coilspring-preload-pyarrow", daemon=True)
    thread.start()
    return thread


def write_parquet(table: List[dict], path):
    """Writes Parquet if pyarrow is importable; returns the path or None."""
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        return None
    cols = columns(table)
    data = {c: [row.get(c) for row in table] for c in cols}
    arrays = {}
    for c, values in data.items():
        kinds = {type(v) for v in values if v is not None}
        if kinds <= {int, float} and float in kinds:
            values = [None if v is None else float(v) for v in values]
        elif len(kinds) > 1:
            values = [None if v is None else str(v) for v in values]
        arrays[c] = values
    with atomic_path(path) as tmp:
        pq.write_table(pa.table(arrays), tmp)
    return Path(path)


def read_csv(path) -> List[dict]:
    """The table back, numbers as float (ints for variant and attempts), empty cells as None."""
    out = []
    with open(path, newline="") as fh:
        for raw in csv.DictReader(fh):
            row = {}
            for k, v in raw.items():
                if v == "":
                    row[k] = None
                elif k in TEXT_COLUMNS or k.endswith("_label"):
                    row[k] = v
                elif k in ("variant", "attempts", "retries"):
                    row[k] = int(v)
                else:
                    try:
                        row[k] = float(v)
                    except ValueError:
                        row[k] = v
            out.append(row)
    return out
