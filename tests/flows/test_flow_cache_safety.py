"""A stage cache that someone else wrote to runs none of their code: a planted pickle and a
tampered JSON entry are cache misses with a warning, and those stages are computed again."""

from __future__ import annotations

import asyncio
import base64
import json
import logging
import re
import time
from pathlib import Path

import cloudpickle
import pytest

from p2p_core.config import load_config

pytestmark = pytest.mark.slow

# The smallest real run: one head, no robot chain; it still caches a Candidate, two renders
# (bytes), a Ranking and a StabilityReport.
OVERRIDES = ["run.heads=1", "sequencer=null"]


class TouchOnLoad:
    """What an attacker plants: unpickling it creates ``marker``."""

    def __init__(self, marker: Path):
        self.marker = marker

    def __reduce__(self):  # type: ignore[no-untyped-def]
        return (Path.touch, (self.marker,))


def entries_by_type(cache: Path) -> dict[str, list[Path]]:
    found: dict[str, list[Path]] = {}
    for record in sorted((cache / "index").iterdir()):
        tag = json.loads((cache / record.name).read_text())["result"]["type"]
        found.setdefault(tag, []).append(cache / record.name)
    return found


# what a task run's name adds to its task's (flows/tasks.py named(), or Prefect's 3 hex digits)
TASK_RUN_SUFFIX = re.compile(r"-(head-\d+|candidate\d+|c\d+(-repaired)?|best-heatmap|[0-9a-f]{3})$")


def task_states_by_name(flow_run_id) -> dict[str, list[str]]:  # type: ignore[no-untyped-def]
    from prefect.client.orchestration import get_client
    from prefect.client.schemas.filters import FlowRunFilter, FlowRunFilterId

    async def read() -> dict[str, list[str]]:
        async with get_client() as client:
            runs = await client.read_task_runs(
                flow_run_filter=FlowRunFilter(id=FlowRunFilterId(any_=[flow_run_id])))
        states: dict[str, list[str]] = {}
        for run in runs:
            name = TASK_RUN_SUFFIX.sub("", run.name)  # the task's own name
            states.setdefault(name, []).append(run.state.name if run.state else "?")
        return {k: sorted(v) for k, v in states.items()}

    for _ in range(100):  # the server records the final states asynchronously
        states = asyncio.run(read())
        if not {"Pending", "Running", "Scheduled"} & {s for v in states.values() for s in v}:
            return states
        time.sleep(0.2)
    return states


class Collect(logging.Handler):
    def __init__(self) -> None:
        super().__init__(logging.WARNING)
        self.messages: list[str] = []

    def emit(self, record: logging.LogRecord) -> None:
        self.messages.append(record.getMessage())


@pytest.fixture
def cache_warnings():  # type: ignore[no-untyped-def]
    # Prefect's logging set-up keeps records from pytest's caplog; listen on the logger itself
    logger, handler = logging.getLogger("p2p_flows.cache"), Collect()
    logger.addHandler(handler)
    yield handler.messages
    logger.removeHandler(handler)


def test_a_planted_pickle_and_a_tampered_entry_are_recomputed_not_run(
    prefect_api_url, tmp_path: Path, cache_warnings: list[str]
) -> None:
    from prefect.settings import PREFECT_RESULTS_LOCAL_STORAGE_PATH, temporary_settings

    from p2p_flows.cache_serializer import ArtifactJSONSerializer
    from p2p_flows.prompt_flow import prompt_to_product

    config = load_config(None, overrides=OVERRIDES).model_dump(mode="json")
    cache, run_dir, marker = tmp_path / ".p2p-cache", tmp_path / "run", tmp_path / "pwned"
    with temporary_settings({PREFECT_RESULTS_LOCAL_STORAGE_PATH: cache}):
        first = prompt_to_product(prompt="a small table", config=config, run_dir=str(run_dir),
                                  return_state=True).result()
        entries = entries_by_type(cache)
        assert {"Candidate", "bytes", "Ranking", "StabilityReport"} <= set(entries)
        # every entry is JSON: no pickle is written, and none is needed to read one back
        serializer = ArtifactJSONSerializer()
        for paths in entries.values():
            for path in paths:
                serializer.loads(path.read_bytes())

        # a pickle in place of the stability report, with a record that names pickle
        (stability,), (ranking,) = entries["StabilityReport"], entries["Ranking"]
        record_file = cache / "index" / stability.name
        record = json.loads(record_file.read_text())
        record["serializer"] = {"type": "pickle", "picklelib": "cloudpickle"}
        record_file.write_text(json.dumps(record))
        stability.write_bytes(base64.encodebytes(cloudpickle.dumps(TouchOnLoad(marker))))
        # a ranking whose JSON no longer fits the Ranking model
        tampered = json.loads(ranking.read_text())
        tampered["result"]["value"]["entries"][0]["score"] = "import os"
        ranking.write_text(json.dumps(tampered))

        state = prompt_to_product(prompt="a small table", config=config,
                                  run_dir=str(run_dir), return_state=True)
        again = state.result()
        healed = entries_by_type(cache)

    assert not marker.exists()
    states = task_states_by_name(state.state_details.flow_run_id)
    assert states["verify"] == ["Completed"] and states["rank"] == ["Completed"]
    assert states["generate"] == ["Cached"] and set(states["render"]) == {"Cached"}
    assert len(cache_warnings) == 2, cache_warnings
    assert any("serializer is not" in w for w in cache_warnings)
    assert any("not a valid Ranking" in w for w in cache_warnings)
    # the stages ran again with the right result, and their entries are valid again
    for key in ("status", "best", "stable", "buildable", "files"):
        assert again[key] == first[key], key
    assert serializer.loads(healed["StabilityReport"][0].read_bytes()).stable is first["stable"]
    assert serializer.loads(healed["Ranking"][0].read_bytes()).entries[0].candidate == 0
