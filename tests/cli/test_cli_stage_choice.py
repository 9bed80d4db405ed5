"""Every command resolves its stages one way: the config's defaults, a null stage said in one
line, and an option that names another plugin keeping the config's params where they apply."""

from __future__ import annotations

import json
from pathlib import Path

from p2p_core.artifacts import TaskPlan
from p2p_core.config import build_config
from p2p_flows.stages import Stages

from p2p_test_support import run_cli, structure_path


def test_a_stability_plugin_chosen_in_the_config_reaches_the_ranker() -> None:
    stages = Stages(build_config({"stability": {"name": "connectivity"}}))
    assert stages.plugin("ranker").stability is stages.plugin("stability")


def test_the_rankers_own_stability_choice_still_wins() -> None:
    stages = Stages(build_config({"ranker": {"name": "physical",
                                             "params": {"stability": "connectivity"}}}))
    assert stages.plugin("ranker").stability.name == "connectivity"
    assert stages.plugin("stability").name != "connectivity"


def test_solver_keeps_the_params_that_apply_and_says_which_do_not() -> None:
    result = run_cli("stability", structure_path("apexmr_cliff"), "--json", "--solver", "highs",
                     "--set", "stability.params.max_iter=50")
    assert result.code == 0, result.stderr
    assert json.loads(result.stdout)["solver"].startswith("highs")
    notes = result.stderr.strip().splitlines()
    assert len(notes) == 1 and "--solver highs" in notes[0] and "max_iter" in notes[0]


def test_a_stage_the_command_needs_set_to_null_is_one_line_exit_2() -> None:
    for command, stage, flag in (("stability", "stability", "--solver"),
                                 ("sequence", "sequencer", "--sequencer")):
        result = run_cli(command, structure_path("apexmr_cliff"), "--json",
                         "--set", f"{stage}=null")
        assert result.code == 2 and result.stdout == ""
        lines = result.stderr.strip().splitlines()
        assert len(lines) == 1 and f"{stage} to null" in lines[0] and flag in lines[0]


def test_a_null_stage_ends_a_plan_there_under_the_stage_tables_file_names(
        tmp_path: Path) -> None:
    out = tmp_path / "plan"
    result = run_cli("plan", structure_path("apexmr_tower"), "--out", out, "--json",
                     "--set", "motion_planner=null")
    assert result.code == 0, result.stderr
    data = json.loads(result.stdout)
    assert data["found"] is False and "motion_planner to null" in data["reason"]
    summary = json.loads(Path(data["plan_path"]).read_text())
    assert summary["files"]["allocation"] == "allocation.json"
    assert TaskPlan.load(out / "allocation.json").feasible
