"""Resuming a batch: which items a batch folder already holds, finished, as they would run now.

An item is taken as it was when its run folder's ``summary.json`` says ``completed`` for the
same config hash (which covers the seed and every plugin's params) and the same input: the
prompt as the run read it, or the bytes of the design file (its sha256, so an edited file
runs again even where its name stayed). Anything else (no summary, a failed or unreadable
one, another config, another input) runs again into the same folder.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path
from typing import Any

from p2p_core.artifacts import RunSummary
from p2p_core.atomic import write_text_atomic
from p2p_core.bounded import loads_json, read_regular_file
from p2p_core.errors import P2PError

# A batch.json of 100,000 rows is tens of MB; the bound only stops an endless read.
MAX_REPORT_BYTES = 512 * 1024 * 1024


def file_sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def finished_summary(run_dir: Path, *, config_hash: str, prompt: str | None = None,
                     design_sha256: str | None = None) -> RunSummary | None:
    """The completed summary in ``run_dir`` for these inputs, else None."""
    try:
        summary = RunSummary.load(run_dir / "summary.json")
    except (OSError, P2PError):
        return None
    if summary.status != "completed" or summary.config_hash != config_hash:
        return None
    if prompt is not None:
        return summary if summary.prompt == prompt else None
    if design_sha256 is None or summary.design_sha256 != design_sha256:
        return None
    return summary


def previous_rows(out: Path) -> dict[str, dict[str, Any]]:
    """The item rows of the batch report in ``out`` by id (none where it is missing or
    unreadable: the summaries are what counts, these only keep the rows as they were)."""
    try:
        data = loads_json(read_regular_file(out / "batch.json", MAX_REPORT_BYTES).decode(),
                          source=str(out / "batch.json"))
    except (OSError, UnicodeDecodeError, P2PError):
        return {}
    items = data.get("items") if isinstance(data, dict) else None
    if not isinstance(items, list):
        return {}
    return {row["id"]: row for row in items
            if isinstance(row, dict) and isinstance(row.get("id"), str)}


def row_as_it_was(item_id: str, summary: RunSummary,
                  previous: dict[str, Any] | None) -> dict[str, Any]:
    """The report row of an item taken from the folder: its verdicts from its summary, and
    where its earlier row succeeded, that row's seconds, worker and retries (a row edited
    into another shape is not trusted beyond those values' types)."""
    row: dict[str, Any] = {
        "id": item_id, "status": "succeeded", "error": None, "stable": summary.stable,
        "buildable": summary.buildable, "simulated": summary.simulated,
        "repaired": summary.repaired, "run_dir": item_id,
        "seconds": round(summary.times_s.get("total", 0.0), 3), "worker": None, "retries": 0,
    }
    if previous is None or previous.get("status") != "succeeded":
        return row
    for key, kinds in (("seconds", (int, float)), ("worker", (str,)), ("retries", (int,))):
        value = previous.get(key)
        if isinstance(value, kinds) and not isinstance(value, bool):
            row[key] = value
    return row


# An item's attempts in this batch run, in its run folder: a task that is run again after
# its worker was lost (Dask reschedules it) finds the count its first attempt left there.
ATTEMPT_FILE = ".p2p-attempt.json"


def clear_attempts(run_dir: Path) -> None:
    """Before an item is sent out: no attempt of this batch run has begun."""
    (run_dir / ATTEMPT_FILE).unlink(missing_ok=True)


def begin_attempt(run_dir: Path, worker: str) -> int:
    """Record that ``worker`` begins an attempt at the item; returns the retries before it."""
    path = run_dir / ATTEMPT_FILE
    try:
        earlier = loads_json(read_regular_file(path, 4096).decode(), source=str(path))
        attempt = int(earlier["attempt"]) + 1 if isinstance(earlier, dict) else 1
    except (OSError, UnicodeDecodeError, P2PError, KeyError, TypeError, ValueError):
        attempt = 1  # none yet (or unreadable: counted as the first)
    write_text_atomic(path, json.dumps({"attempt": attempt, "worker": worker}) + "\n")
    return attempt - 1
