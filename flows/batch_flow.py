"""The ``p2p-batch`` flow: every item of a job; one failing item never stops the rest."""

from __future__ import annotations

import contextvars
import csv
import io
import json
import os
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any

from prefect import flow
from prefect.artifacts import create_table_artifact

from p2p_core.atomic import write_text_atomic
from p2p_core.batch import BatchItem, BatchJob
from p2p_core.config import ConfigSources, P2PConfig, build_config, config_sources, read_yaml
from p2p_core.runs import new_run_dir
from p2p_flows.design_flow import run_design
from p2p_flows.prompt_flow import run_prompt

SUMMARY_COLUMNS = (
    "id", "status", "error", "stable", "buildable", "simulated", "repaired", "run_dir",
    "seconds",
)


def _config_source(job: BatchJob, base_dir: Path) -> str:
    return str(base_dir / job.config) if isinstance(job.config, str) else "config"


def item_config(job: BatchJob, base_dir: Path, item: BatchItem) -> P2PConfig:
    """The effective config of one item: the job's config with the item's ``set``."""
    source = _config_source(job, base_dir)
    data = read_yaml(source) if isinstance(job.config, str) else dict(job.config or {})
    # A problem is blamed on the config file, the item's ``set:`` or a P2P__ variable.
    return build_config(data, environ=os.environ, overrides=item.overrides(),
                        source=source, set_label="set")


def item_sources(job: BatchJob, base_dir: Path, item: BatchItem) -> ConfigSources:
    """Who set what in :func:`item_config`'s config, for its plugin checks."""
    return config_sources(_config_source(job, base_dir), os.environ, item.overrides(),
                          set_label="set")


def _run_item(job: BatchJob, base_dir: Path, item: BatchItem, item_id: str,
              out: Path) -> dict[str, Any]:
    start = time.perf_counter()
    row: dict[str, Any] = {"id": item_id, "status": "failed", "error": None, "stable": None,
                           "buildable": None, "simulated": None, "repaired": None,
                           "run_dir": None}
    try:
        config = item_config(job, base_dir, item)
        run_dir = out / item_id
        run_dir.mkdir(parents=True, exist_ok=True)
        row["run_dir"] = str(run_dir)
        if item.prompt is not None:
            summary = run_prompt(config, item.prompt, run_dir)
        else:
            summary = run_design(config, base_dir / str(item.design), run_dir)
        row["stable"], row["buildable"] = summary.stable, summary.buildable
        row["simulated"] = summary.simulated
        row["repaired"] = summary.repaired  # the design built is the repairer's edit
        row["status"] = "succeeded" if summary.status == "completed" else "failed"
        row["error"] = summary.error if summary.status != "completed" else None
    except Exception as exc:  # an item's error is its row, never the batch's end
        row["error"] = f"{exc.__class__.__name__}: {exc}".splitlines()[0]
    row["seconds"] = round(time.perf_counter() - start, 3)
    return row


def run_batch(job: BatchJob, base_dir: Path, out: Path) -> dict[str, Any]:
    ids = job.item_ids()
    with ThreadPoolExecutor(max_workers=job.concurrency) as pool:
        futures = [
            pool.submit(contextvars.copy_context().run, _run_item, job, base_dir, item, i, out)
            for item, i in zip(job.items, ids, strict=True)
        ]
        rows = [f.result() for f in futures]
    succeeded = sum(r["status"] == "succeeded" for r in rows)
    buildable = sum(bool(r["buildable"]) for r in rows)
    report = {
        "out_dir": str(out), "items": rows, "succeeded": succeeded,
        "failed": len(rows) - succeeded,
        "buildable_share": buildable / len(rows) if rows else 0.0,
    }
    write_text_atomic(out / "batch.json", json.dumps(report, indent=1) + "\n")
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=SUMMARY_COLUMNS, extrasaction="ignore")
    writer.writeheader()
    writer.writerows(rows)
    write_text_atomic(out / "batch.csv", buffer.getvalue())
    create_table_artifact(key="p2p-batch", table=rows, description="p2p batch items")
    return report


@flow(name="p2p-batch")
def p2p_batch(job: dict[str, Any], base_dir: str = ".", out_dir: str = "runs") -> dict[str, Any]:
    """Run a batch job (the YAML's content as a mapping); relative paths are from base_dir."""
    parsed = BatchJob.model_validate(job)
    out = new_run_dir(Path(out_dir), "batch")
    return run_batch(parsed, Path(base_dir), out)
