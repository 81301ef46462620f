"""RESULTS/units/<unit>.json (the unit's CAL.json) and <unit>.record.json (how it was made: the
input's hash, the flags, what the command printed): written atomically, so an interrupted run
leaves every finished unit whole, and a re-run knows what it need not redo."""
from __future__ import annotations

import json
import os
import tempfile
from typing import Any, Optional


def write_atomically(path: str, text: str) -> None:
    folder = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(prefix=".tmp-", dir=folder)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise


class UnitStore:
    def __init__(self, results: str):
        self.folder = os.path.join(results, "units")
        os.makedirs(self.folder, exist_ok=True)

    def cal_path(self, unit: str) -> str:
        return os.path.join(self.folder, unit + ".json")

    def record_path(self, unit: str) -> str:
        return os.path.join(self.folder, unit + ".record.json")

    def save(self, record: dict[str, Any], cal_text: Optional[str]) -> None:
        """The CAL.json first, the record last: a record names a CAL.json that is complete."""
        if cal_text is not None:
            write_atomically(self.cal_path(record["unit"]), cal_text)
        else:
            try:
                os.unlink(self.cal_path(record["unit"]))  # a failed re-run leaves no stale result
            except FileNotFoundError:
                pass
        write_atomically(self.record_path(record["unit"]), json.dumps(record, indent=1) + "\n")

    def load(self, unit: str) -> Optional[tuple[dict[str, Any], Optional[str]]]:
        """The unit's record and CAL.json text, or None when there is no whole result."""
        try:
            with open(self.record_path(unit), encoding="utf-8") as f:
                record = json.load(f)
            cal = None
            if record.get("exit_status") == 0 and record.get("failure") is None:
                with open(self.cal_path(unit), encoding="utf-8") as f:
                    cal = f.read()
            return record, cal
        except (OSError, ValueError):
            return None
