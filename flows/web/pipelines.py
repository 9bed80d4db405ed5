"""How a web run is carried out: the Prefect flows, then the booklet and the 3D viewer.

:class:`PrefectPipelines` runs the ``prompt-to-product`` and ``plan-design`` flows (they
write the run folder as each stage finishes); tests may pass any object with the same two
methods. :func:`run_job` is the body of every web job: the flow, then the instructions.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from pathlib import Path
from typing import Protocol

from p2p_core.artifacts import RunSummary
from p2p_core.config import P2PConfig
from p2p_core.errors import P2PError
from p2p_flows.instructions import plan_order, read_source, write_instructions
from p2p_flows.web.records import WebRun, save_record

INSTRUCTIONS_DIR = "instructions"
_PREFECT_START = threading.Lock()


class Pipelines(Protocol):
    def prompt(self, prompt: str, config: P2PConfig, run_dir: Path) -> None: ...

    def design(self, design_file: Path, config: P2PConfig, run_dir: Path) -> None: ...


def ensure_prefect_api() -> None:
    """Start (or reach) the Prefect API once, under a lock: Prefect's temporary server is
    started by the first client, and two runs starting it at once race (one fails)."""
    from prefect.client.orchestration import get_client

    from p2p_flows.temporary_server import start_temporary_server

    with _PREFECT_START:
        start_temporary_server()  # one that dies with this process, even by SIGKILL
        with get_client(sync_client=True) as client:
            client.api_healthcheck()


class PrefectPipelines:
    """The run goes through the Prefect flows, with their caching and Prefect's UI records."""

    def prompt(self, prompt: str, config: P2PConfig, run_dir: Path) -> None:
        ensure_prefect_api()
        from p2p_flows.prompt_flow import prompt_to_product

        prompt_to_product(prompt=prompt, config=config.model_dump(mode="json"),
                          run_dir=str(run_dir))

    def design(self, design_file: Path, config: P2PConfig, run_dir: Path) -> None:
        ensure_prefect_api()
        from p2p_flows.design_flow import plan_design

        plan_design(design_file=str(design_file), config=config.model_dump(mode="json"),
                    run_dir=str(run_dir))


def one_line(exc: BaseException, limit: int = 400) -> str:
    text = str(exc) if isinstance(exc, P2PError) else f"{exc.__class__.__name__}: {exc}"
    text = " ".join(text.split())
    return text[:limit]


def write_outputs(run_dir: Path, config: P2PConfig, title: str | None = None) -> None:
    """The booklet, parts files and 3D viewer of the run's best design (instructions/)."""
    source = read_source(run_dir, config.inventory)
    planned = plan_order(source.design, config, known=source.sequence)
    write_instructions(source.design, planned, run_dir / INSTRUCTIONS_DIR, config,
                       title=title or source.title)


def run_job(
    run_dir: Path, record: WebRun, config: P2PConfig, flow: Callable[[], None],
    *, title: str | None = None,
) -> None:
    """The flow, then the instructions; the record says how far it got and what failed."""
    record = _update(run_dir, record, state="running", stage="flow")
    try:
        flow()
    except Exception as exc:  # a job's failure is its record's, never the server's
        _update(run_dir, record, state="failed", stage=None, error=one_line(exc),
                finished_s=time.time())
        return
    summary = RunSummary.load(run_dir / "summary.json")
    if summary.status == "failed" or "best.json" not in summary.files:
        _update(run_dir, record, state="failed", stage=None,
                error=summary.error or "the run produced no design", finished_s=time.time())
        return
    record = _update(run_dir, record, stage="instructions")
    error = None
    try:
        write_outputs(run_dir, config, title)
    except Exception as exc:  # the plan stands without its booklet; say why
        error = f"instructions: {one_line(exc)}"
    _update(run_dir, record, state="completed", stage=None, error=error,
            finished_s=time.time())


def _update(run_dir: Path, record: WebRun, **changes: object) -> WebRun:
    record = record.model_copy(update=changes)
    save_record(run_dir, record)
    return record
