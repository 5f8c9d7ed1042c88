"""The files of a spec sweep: DIR/results.csv written row by row as points finish (so a crash loses none and a
rerun skips them) and DIR/sweep.json (the spec, counts, timings)."""
from __future__ import annotations

import csv
import math
import os
from pathlib import Path

from dcsim.foundations.jsonfile import write_json

FIXED_HEAD = ["point", "cycle"]
FIXED_TAIL = ["status", "error", "wall_s"]


class ResumeError(ValueError):
    """An output folder that holds another sweep."""


def _cell(value) -> str:
    """Floats with 17 significant digits (they read back bit for bit), NaN as 'nan', None as empty."""
    if value is None:
        return ""
    if isinstance(value, float):
        return "nan" if math.isnan(value) else repr(value)
    return str(value)


def read_cell(text: str):
    if text == "":
        return None
    try:
        return int(text)
    except ValueError:
        pass
    try:
        return float(text)
    except ValueError:
        return text


class ResultsFile:
    """DIR/results.csv: one row per point and cycle. Opening it keeps the complete rows of an earlier run of the
    same sweep (a half-written last line from a crash is dropped) and appends each new row, flushed to disk."""

    def __init__(self, out: Path, columns: list[str], digest: str):
        self.out, self.columns, self.digest = Path(out), list(columns), digest
        self.path = self.out / "results.csv"
        self.rows: list[dict] = []
        self.out.mkdir(parents=True, exist_ok=True)
        if self.path.exists():
            self._check_same_sweep()
            self.rows = self._read()
        # rewrite the kept rows cleanly, then append
        tmp = self.path.with_suffix(".csv.tmp")
        with open(tmp, "w", newline="") as fh:
            writer = csv.writer(fh)
            writer.writerow(self.columns)
            for r in self.rows:
                writer.writerow([_cell(r.get(c)) for c in self.columns])
        os.replace(tmp, self.path)
        self._fh = open(self.path, "a", newline="")
        self._writer = csv.writer(self._fh)

    def _check_same_sweep(self):
        info = self.out / "sweep.json"
        old = None
        if info.exists():
            import json

            try:
                old = json.loads(info.read_text()).get("spec_digest")
            except ValueError:
                old = None
        if old != self.digest:
            raise ResumeError(f"{self.path}: holds the rows of another sweep (its sweep.json has spec digest "
                              f"{old}, this spec {self.digest}); give another --out or remove the folder")

    def _read(self) -> list[dict]:
        with open(self.path, newline="") as fh:
            table = list(csv.reader(fh))
        if not table:
            return []
        head = table[0]
        if head != self.columns:
            raise ResumeError(f"{self.path}: its columns differ from this sweep's; give another --out")
        return [dict(zip(head, map(read_cell, line))) for line in table[1:] if len(line) == len(head)
                and line[head.index("status")] in ("ok", "failed")]

    def done(self) -> set:
        """(point, cycle) of the rows already there."""
        return {(r["point"], str(r["cycle"])) for r in self.rows}

    def append(self, row: dict):
        self.rows.append(row)
        self._writer.writerow([_cell(row.get(c)) for c in self.columns])
        self._fh.flush()
        os.fsync(self._fh.fileno())

    def close(self):
        self._fh.close()


def write_info(out: Path, info: dict) -> Path:
    return write_json(Path(out) / "sweep.json", info)
