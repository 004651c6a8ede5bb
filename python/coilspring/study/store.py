"""Per-variant results on disk: one JSON file per variant under its hash, written atomically.

The hash covers the variant's spring definition (its name aside) and the settings its result
depends on (models, mesh level, analyses, band, ride), so a rerun of the same study finds every
finished variant, a changed setting recomputes, and two studies can share a folder. A file is
written under a temporary name in the same folder and renamed (os.replace is atomic on POSIX),
so a variant killed while writing leaves no half file; stale temporaries are removed on open.
"""
from __future__ import annotations

import hashlib
import json
import os
import tempfile
from pathlib import Path
from typing import Dict, Optional

#: Bumped when the record layout or an output's meaning changes (old records then recompute).
RECORD_FORMAT = 1
#: Records that a rerun keeps; "failed" ones are tried again.
DONE = ("ok", "invalid")


def variant_hash(spec: dict, settings: dict) -> str:
    spec = {k: v for k, v in spec.items() if k != "name"}
    text = json.dumps({"format": RECORD_FORMAT, "spec": spec, "settings": settings}, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:20]


class VariantStore:
    def __init__(self, folder):
        self.folder = Path(folder)
        self.folder.mkdir(parents=True, exist_ok=True)
        for stale in self.folder.glob(".*.tmp"):
            stale.unlink(missing_ok=True)

    def path(self, key: str) -> Path:
        return self.folder / f"{key}.json"

    def read(self, key: str) -> Optional[dict]:
        p = self.path(key)
        if not p.is_file():
            return None
        try:
            return json.loads(p.read_text())
        except (OSError, json.JSONDecodeError):
            return None  # unreadable: computed again

    def done(self) -> Dict[str, dict]:
        """hash -> record of every finished (ok or invalid) variant in the folder."""
        out = {}
        for p in self.folder.glob("*.json"):
            rec = self.read(p.stem)
            if rec is not None and rec.get("status") in DONE:
                out[p.stem] = rec
        return out

    def write(self, record: dict) -> Path:
        target = self.path(record["hash"])
        fd, tmp = tempfile.mkstemp(dir=self.folder, prefix=f".{record['hash']}.", suffix=".tmp")
        try:
            with os.fdopen(fd, "w") as fh:
                json.dump(record, fh, indent=1, allow_nan=True)
                fh.flush()
                os.fsync(fh.fileno())
            os.replace(tmp, target)
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise
        return target
