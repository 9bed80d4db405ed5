"""Test helpers shared by every test folder: the shared structures and a CLI runner.

Import these as ``from p2p_test_support import ...`` (never ``from conftest import``: a
sub-folder's own conftest.py would shadow the name).
"""

from __future__ import annotations

import asyncio
import json
import os
import subprocess
import sys
import threading
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
STRUCTURES = Path(os.environ.get("P2P_STRUCTURES", REPO.parent / "shared" / "data" / "structures"))
GOLDEN = Path(__file__).parent / "golden"


def structure_path(name: str) -> Path:
    path = STRUCTURES / f"{name}.json"
    if not path.exists():
        # also called while a module is collected; set P2P_STRUCTURES to run these tests
        pytest.skip(f"shared structure {name} not found at {STRUCTURES} (set P2P_STRUCTURES)",
                    allow_module_level=True)
    return path


def all_structure_names() -> list[str]:
    return sorted(p.stem for p in STRUCTURES.glob("*.json"))


@dataclass
class CliResult:
    code: int
    stdout: str
    stderr: str

    def json(self) -> dict:  # type: ignore[type-arg]
        return json.loads(self.stdout)


def run_cli(*args: str | Path, cwd: Path | None = None, env: dict[str, str] | None = None,
            timeout: float = 300) -> CliResult:
    """Run the installed ``p2p`` entry point in a subprocess, as a user would."""
    full_env = {**os.environ, **(env or {})}
    proc = subprocess.run(
        [sys.executable, "-P", "-m", "p2p_flows.cli.main", *map(str, args)],
        capture_output=True, text=True, cwd=cwd, env=full_env, timeout=timeout,
    )
    return CliResult(proc.returncode, proc.stdout, proc.stderr)


def task_states(flow_run_id) -> list[str]:
    """Final task-run states of a flow run (the server records them asynchronously)."""
    for _ in range(100):
        states = read_task_states(flow_run_id)
        if states and not {"Pending", "Running", "Scheduled"} & set(states):
            return states
        time.sleep(0.2)
    return states


def read_task_states(flow_run_id) -> list[str]:
    from prefect.client.orchestration import get_client
    from prefect.client.schemas.filters import FlowRunFilter, FlowRunFilterId, TaskRunFilter

    async def read() -> list[str]:
        async with get_client() as client:
            runs = await client.read_task_runs(
                flow_run_filter=FlowRunFilter(id=FlowRunFilterId(any_=[flow_run_id])),
                task_run_filter=TaskRunFilter(),
            )
            return [r.state.name for r in runs if r.state is not None]

    return asyncio.run(read())


def main_within(args: Sequence[str | Path], hang_s: float,
                success: tuple[type[BaseException], ...] = ()) -> int:
    """``p2p ARGS`` through ``main`` in this process, in a thread that must return within
    ``hang_s`` (a hang guard, not a timing check); main must never raise, except one of
    ``success`` (a tripwire reached), which counts as exit 0."""
    from p2p_flows.cli.main import main

    result: list[int] = []
    errors: list[BaseException] = []

    def call() -> None:
        try:
            result.append(main([str(a) for a in args]))
        except success:
            result.append(0)
        except BaseException as exc:  # reported below: main must never raise
            errors.append(exc)

    worker = threading.Thread(target=call, daemon=True)
    worker.start()
    worker.join(hang_s)
    assert not worker.is_alive(), f"p2p {args[0]} did not return within {hang_s} s"
    assert not errors, f"p2p {args[0]} raised {errors[0]!r}"
    return result[0]
