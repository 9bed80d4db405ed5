"""The ``p2p-batch`` flow: every item of a job; one failing item never stops the rest."""

from __future__ import annotations

import contextvars
import logging
import os
import socket
import sys
import threading
import time
from concurrent.futures import ThreadPoolExecutor, as_completed
from pathlib import Path
from typing import Any, cast
from uuid import UUID

from prefect import flow, task
from prefect.artifacts import (
    create_progress_artifact,
    create_table_artifact,
    update_progress_artifact,
)
from prefect.cache_policies import NO_CACHE
from prefect.context import FlowRunContext
from prefect.exceptions import MissingContextError
from prefect.futures import as_completed as prefect_as_completed
from prefect.logging import get_run_logger

from p2p_core.batch import BatchItem, BatchJob
from p2p_core.batch_config import CommandLayers, batch_config
from p2p_core.batch_report import BatchReport, BatchTally
from p2p_core.batch_resume import (
    begin_attempt,
    clear_attempts,
    file_sha256,
    finished_summary,
    previous_rows,
    row_as_it_was,
)
from p2p_core.config import TaskRunnerSettings
from p2p_core.errors import P2PError
from p2p_core.generation.prompt import validate_prompt
from p2p_core.runs import new_run_dir
from p2p_flows.design_flow import run_design
from p2p_flows.prompt_flow import run_prompt
from p2p_flows.runners import make_task_runner

# Set by ``p2p batch`` without --json: a line on stderr as each item ends.
PROGRESS_ENV = "P2P_BATCH_PROGRESS"


def worker_name() -> str:
    """Who ran an item: the host and process (the threads of one process share it), and
    on a Dask cluster the worker's name too."""
    here = f"{socket.gethostname()}:{os.getpid()}"
    try:
        from distributed import get_worker

        return f"dask {get_worker().name} {here}"
    except (ImportError, ValueError):  # not installed, or not on a Dask worker
        return here


def _say(message: str) -> None:
    try:
        get_run_logger().info("batch: %s", message)
    except MissingContextError:  # run_batch called outside a flow run
        logging.getLogger("p2p").info("batch: %s", message)
    if os.environ.get(PROGRESS_ENV) == "1":
        sys.stderr.write(f"[p2p] batch {message}\n")
        sys.stderr.flush()


def _run_item(job: BatchJob, base_dir: Path, layers: CommandLayers, item: BatchItem,
              item_id: str, out: Path) -> dict[str, Any]:
    start = time.perf_counter()
    row: dict[str, Any] = {"id": item_id, "status": "failed", "error": None, "stable": None,
                           "buildable": None, "simulated": None, "repaired": None,
                           "run_dir": None, "worker": worker_name(), "retries": 0}
    try:
        config, _ = batch_config(job, base_dir, layers, os.environ, item)
        run_dir = out / item_id
        run_dir.mkdir(parents=True, exist_ok=True)
        row["run_dir"] = item_id  # relative to the batch folder
        row["retries"] = begin_attempt(run_dir, row["worker"])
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


def taken_as_it_was(job: BatchJob, base_dir: Path, layers: CommandLayers, item: BatchItem,
                    item_id: str, out: Path,
                    previous: dict[str, dict[str, Any]]) -> dict[str, Any] | None:
    """The row of an item ``out`` already holds finished for the same config and input."""
    try:
        config, _ = batch_config(job, base_dir, layers, os.environ, item)
        if item.prompt is not None:
            prompt = validate_prompt(item.prompt, config.run.max_prompt_chars)
            summary = finished_summary(out / item_id, config_hash=config.fingerprint(),
                                       prompt=prompt)
        else:
            summary = finished_summary(out / item_id, config_hash=config.fingerprint(),
                                       design_sha256=file_sha256(base_dir / str(item.design)))
    except (OSError, P2PError):  # no input to compare with: the item runs and says why
        return None
    return None if summary is None else row_as_it_was(item_id, summary, previous.get(item_id))


def run_batch(job: BatchJob, base_dir: Path, out: Path, layers: CommandLayers | None = None,
              resume: bool = False) -> dict[str, Any]:
    """Run the job's items into ``out`` (``resume``: those it does not hold finished)."""
    layers = layers or CommandLayers()
    ids = job.item_ids()
    report = BatchReport(out, ids)
    previous = previous_rows(out) if resume else {}
    todo: list[tuple[BatchItem, str]] = []
    for item, item_id in zip(job.items, ids, strict=True):
        row = taken_as_it_was(job, base_dir, layers, item, item_id, out, previous) \
            if resume else None
        if row is None:
            todo.append((item, item_id))
        else:
            report.skip(row)
    report.write()
    if report.skipped:
        _say(f"{len(report.skipped)} of {len(ids)} items taken from {out} as they were")
    for _, item_id in todo:
        clear_attempts(out / item_id)
    ended = _Ended(report, BatchTally(total=len(todo), concurrency=job.concurrency))
    if todo and FlowRunContext.get() is not None:  # the UI's bar; none outside a flow run
        # async_dispatch types it UUID | Coroutine; called from sync code it is the UUID
        ended.artifact = cast(UUID, create_progress_artifact(
            progress=0.0, key="p2p-batch-progress", description=ended.tally.line()))

    def run_one(item: BatchItem, item_id: str) -> None:
        ended(_run_item(job, base_dir, layers, item, item_id, out))

    runner = batch_config(job, base_dir, layers, os.environ)[0].run.task_runner
    if runner.kind == "dask" and todo:
        _on_dask(runner, todo, job, base_dir, layers, out, ended)
        return report.write()
    with ThreadPoolExecutor(max_workers=job.concurrency) as pool:
        futures = [pool.submit(contextvars.copy_context().run, run_one, item, item_id)
                   for item, item_id in todo]
        for future in as_completed(futures):
            future.result()  # an item's own error is its row; this is the report's
    return report.write()


@task(name="batch-item", cache_policy=NO_CACHE, persist_result=False)
def batch_item(job: BatchJob, base_dir: Path, layers: CommandLayers, item: BatchItem,
               item_id: str, out: Path) -> dict[str, Any]:
    """One item as a task of its own, for a task runner that spreads them over machines.
    Never cached: whether an item has run is the batch folder's to say (a resume)."""
    return _run_item(job, base_dir, layers, item, item_id, out)


def _on_dask(runner: TaskRunnerSettings, todo: list[tuple[BatchItem, str]], job: BatchJob,
             base_dir: Path, layers: CommandLayers, out: Path, ended: _Ended) -> None:
    """The items as tasks on a Dask cluster (``run.task_runner``: an address, or a local
    one of ``max_workers`` workers); the stages of each run in its worker's threads."""
    with make_task_runner(runner) as dask_runner:
        futures = {
            dask_runner.submit(batch_item, {"job": job, "base_dir": base_dir,
                                            "layers": layers, "item": item,
                                            "item_id": item_id, "out": out}): item_id
            for item, item_id in todo
        }
        for future in prefect_as_completed(list(futures)):
            try:
                row = future.result()
            except Exception as exc:  # the task itself was lost (its worker, the cluster)
                row = {"id": futures[future], "status": "failed", "buildable": None,
                       "error": f"{exc.__class__.__name__}: {exc}".splitlines()[0],
                       "run_dir": futures[future], "seconds": None, "worker": None,
                       "retries": 0}
            ended(row)


class _Ended:
    """What is done as an item ends, one item at a time: its row into the batch files, a
    progress line. With threads, in the thread that ran the item (so before that thread
    takes the next); with Dask, in the batch's own as each result comes in."""

    def __init__(self, report: BatchReport, tally: BatchTally):
        self.report, self.tally = report, tally
        self.lock = threading.Lock()
        self.artifact: UUID | None = None  # Prefect's progress artifact of the batch

    def __call__(self, row: dict[str, Any]) -> None:
        with self.lock:
            self.report.add(row)
            self.report.write()
            self.tally.finish(row["status"])
            took = f" in {row['seconds']:.1f}s" if row["seconds"] is not None else ""
            _say(f"{self.tally.line()}: {row['id']} {row['status']}{took}")
            if self.artifact is not None:
                update_progress_artifact(self.artifact, 100 * self.tally.done / self.tally.total,
                                         description=self.tally.line())


@flow(name="p2p-batch")
def p2p_batch(job: dict[str, Any], base_dir: str = ".", out_dir: str = "runs",
              resume_dir: str | None = None, config_file: str | None = None,
              overrides: list[str] | None = None) -> dict[str, Any]:
    """Many prompts or designs; one failing item never stops the rest.

    Args:
        job: The batch job as a mapping: the content of a job YAML (items, config,
            concurrency; docs/orchestration.md, batch jobs).
        base_dir: The folder the job's relative paths (designs, a config file) start from.
        out_dir: The folder the batch folder is made in (runs/<timestamp>-batch/).
        resume_dir: Run into this batch folder instead (made if missing), skipping the
            items it holds finished for the same config and input.
        config_file: A config file under the job's own config: (like --config).
        overrides: key=value settings over the job's config: and under each item's set:
            (like --set).
    """
    parsed = BatchJob.model_validate(job)
    layers = CommandLayers(config_file, tuple(overrides or ()))
    if resume_dir is not None:
        out = Path(resume_dir)
        out.mkdir(parents=True, exist_ok=True)
    else:
        out = new_run_dir(Path(out_dir), "batch")
    report = run_batch(parsed, Path(base_dir), out, layers, resume=resume_dir is not None)
    create_table_artifact(key="p2p-batch", table=report["items"],
                          description="p2p batch items")
    return report
