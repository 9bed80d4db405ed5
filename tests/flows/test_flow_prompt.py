"""The prompt-to-product flow end to end on the offline default, and its cache on rerun."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from p2p_core.artifacts import Candidate, RunSummary
from p2p_core.chain_order import verified_first
from p2p_core.config import load_config

from p2p_test_support import REPO, task_states

pytestmark = pytest.mark.slow


@pytest.fixture
def prefect_harness(prefect_api_url):
    return prefect_api_url


def test_default_run_folder_holds_everything_and_a_rerun_is_all_cache_hits(
    prefect_harness, tmp_path: Path
):
    from p2p_flows.prompt_flow import prompt_to_product

    config = load_config(REPO / "configs" / "default.yaml").model_dump(mode="json")
    run_dir = tmp_path / "run"
    state = prompt_to_product(prompt="a small table", config=config, run_dir=str(run_dir),
                              return_state=True)
    summary = RunSummary.model_validate(state.result())
    assert summary.status == "completed" and summary.stable is True
    # the main job ends in a product: the first candidate in ranked order that every stage
    # passes is planned and built in the digital twin; those tried before it say why not
    assert summary.buildable is True and summary.simulated is True
    assert all(f.stage and f.reason for f in summary.fallbacks)
    files = set(summary.files.values())
    heads = load_config(None).run.heads
    for index in range(heads):
        for suffix in (".txt", ".ldr", ".json", ".png", ".candidate.json"):
            assert f"candidates/{index}{suffix}" in files
    assert {"best.txt", "best.ldr", "best.json", "ranking.json", "best-heatmap.png"} <= files
    assert any(name.endswith("stability.json") for name in files)
    for name in files:
        assert (run_dir / name).is_file(), name
    on_disk = RunSummary.load(run_dir / "summary.json")
    assert on_disk == summary
    ranking = json.loads((run_dir / "ranking.json").read_text())
    ranked = [entry["candidate"] for entry in ranking["entries"]]
    candidates = [Candidate.load(run_dir / f"candidates/{i}.candidate.json")
                  for i in range(heads)]
    # the candidates whose generator found a build order go first, in ranked order
    tried = verified_first(ranked, candidates)
    assert [f.candidate for f in summary.fallbacks] == tried[:tried.index(summary.best)]
    assert candidates[tried[0]].build_order is not None
    assert candidates[summary.best].build_order.found  # type: ignore[union-attr]
    assert task_states(state.state_details.flow_run_id).count("Completed") >= heads

    again = prompt_to_product(prompt="a small table", config=config, run_dir=str(run_dir),
                              return_state=True)
    assert set(task_states(again.state_details.flow_run_id)) == {"Cached"}
    rerun = RunSummary.model_validate(again.result())
    assert rerun.best == summary.best and rerun.files == summary.files


def test_a_changed_config_recomputes(prefect_harness, tmp_path: Path):
    from p2p_flows.prompt_flow import prompt_to_product

    # the cache keys are the same for every stage: the chain may stop after the allocation
    config = load_config(None, overrides=["run.heads=2", "run.seed=11", "motion_planner=null"]
                         ).model_dump(mode="json")
    first = prompt_to_product(prompt="a mug", config=config, run_dir=str(tmp_path / "a"),
                              return_state=True)
    config["run"]["seed"] = 12
    second = prompt_to_product(prompt="a mug", config=config, run_dir=str(tmp_path / "b"),
                               return_state=True)
    assert "Cached" not in task_states(second.state_details.flow_run_id)
    assert first.result()["status"] == second.result()["status"] == "completed"
