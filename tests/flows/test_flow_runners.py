"""The task runner chosen in YAML: a local Dask cluster and a process pool run the flow."""

from __future__ import annotations

import pytest

from p2p_core.config import load_config
from p2p_core.errors import ConfigError
from p2p_flows.runners import make_task_runner

pytestmark = pytest.mark.slow


@pytest.mark.parametrize("kind", ["dask", "processes"])
def test_the_flow_runs_on_another_task_runner(kind, prefect_api_url, tmp_path):
    from p2p_flows.prompt_flow import prompt_to_product

    # the runner serves the parallel heads; motion planning would only add time here
    config = load_config(None, overrides=["run.heads=2", f"run.task_runner.kind={kind}",
                                          "run.task_runner.max_workers=2",
                                          "motion_planner=null"])
    flow = prompt_to_product.with_options(task_runner=make_task_runner(config.run.task_runner))
    summary = flow(prompt="a small bed", config=config.model_dump(mode="json"),
                   run_dir=str(tmp_path / kind))
    assert summary["status"] == "completed"
    assert (tmp_path / kind / "candidates" / "1.json").exists()


def test_an_unknown_runner_kind_is_a_config_error():
    with pytest.raises(ConfigError, match=r"run\.task_runner\.kind"):
        load_config(None, overrides=["run.task_runner.kind=ray"])
