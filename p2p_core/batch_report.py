"""A batch's report, ``batch.json`` and ``batch.csv``, kept up to date as items end.

Both files are rewritten whole and atomically (:mod:`p2p_core.atomic`) each time an item
ends, so whoever reads them (a spreadsheet, ``tail``, a dashboard) sees the rows of every
item that has ended, in the job's order, and never half a row. Run-folder paths in the
report are relative to the batch folder, so the folder can be moved or copied whole.
"""

from __future__ import annotations

import csv
import io
import json
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from p2p_core.atomic import write_text_atomic

CSV_COLUMNS = (
    "id", "status", "error", "stable", "buildable", "simulated", "repaired", "run_dir",
    "seconds", "worker", "retries",
)


class BatchReport:
    """The rows of a batch's items by id; :meth:`write` puts them in the batch folder."""

    def __init__(self, out: Path, ids: list[str]):
        self.out = out
        self.ids = ids
        self.rows: dict[str, dict[str, Any]] = {}
        self.skipped: list[str] = []

    def skip(self, row: dict[str, Any]) -> None:
        """An item taken from the folder as it was (a resume)."""
        self.rows[row["id"]] = row
        self.skipped.append(row["id"])

    def add(self, row: dict[str, Any]) -> None:
        self.rows[row["id"]] = row

    def as_dict(self) -> dict[str, Any]:
        rows = [self.rows[i] for i in self.ids if i in self.rows]
        succeeded = sum(r["status"] == "succeeded" for r in rows)
        buildable = sum(bool(r["buildable"]) for r in rows)
        return {
            "out_dir": str(self.out), "items": rows, "succeeded": succeeded,
            "failed": len(rows) - succeeded,
            "skipped": [i for i in self.ids if i in self.skipped],
            "pending": len(self.ids) - len(rows),
            "buildable_share": buildable / len(rows) if rows else 0.0,
        }

    def write(self) -> dict[str, Any]:
        report = self.as_dict()
        buffer = io.StringIO()
        writer = csv.DictWriter(buffer, fieldnames=CSV_COLUMNS, extrasaction="ignore")
        writer.writeheader()
        writer.writerows(report["items"])
        write_text_atomic(self.out / "batch.csv", buffer.getvalue())
        write_text_atomic(self.out / "batch.json", json.dumps(report, indent=1) + "\n")
        return report


@dataclass
class BatchTally:
    """Done, failed and running counts of the items that run, and when the rest will be
    done at the pace so far."""

    total: int
    concurrency: int
    started_s: float = field(default_factory=time.monotonic)
    done: int = 0
    failed: int = 0

    def finish(self, status: str) -> None:
        self.done += 1
        self.failed += status != "succeeded"

    def eta_s(self, now_s: float | None = None) -> float | None:
        if self.done == 0:
            return None
        elapsed = (time.monotonic() if now_s is None else now_s) - self.started_s
        return elapsed * (self.total - self.done) / self.done

    def line(self, now_s: float | None = None) -> str:
        running = min(self.concurrency, self.total - self.done)
        eta = self.eta_s(now_s)
        return (f"{self.done}/{self.total} done, {self.failed} failed, {running} running"
                + ("" if eta is None or self.done == self.total else f", ETA {_clock(eta)}"))


def _clock(seconds: float) -> str:
    minutes, secs = divmod(round(seconds), 60)
    hours, minutes = divmod(minutes, 60)
    return f"{hours}h{minutes:02d}m" if hours else f"{minutes}m{secs:02d}s"
