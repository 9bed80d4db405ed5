"""The stage table: everything that lists stages agrees with it, and its verdicts read the
artifacts the way the chain reports them."""

from __future__ import annotations

from p2p_core import registry
from p2p_core.artifacts import AssemblySequence, TaskPlan
from p2p_core.config import P2PConfig, PluginChoice
from p2p_core.stage_table import CHAIN, CONFIGURED, STAGES, spec


def test_every_stage_has_a_registry_group_and_every_configured_one_a_config_key() -> None:
    assert {s.name: s.group for s in STAGES} == registry.GROUPS
    stage_fields = {name for name, field in P2PConfig.model_fields.items()
                    if "PluginChoice" in str(field.annotation)}
    assert stage_fields == set(CONFIGURED)
    assert list(P2PConfig().stage_choices()) == list(CONFIGURED)


def test_a_null_stage_is_left_out_of_the_choices() -> None:
    config = P2PConfig(repairer=None)
    assert "repairer" not in config.stage_choices()
    assert config.model_copy(update={"repairer": PluginChoice(name="retile")}).stage_choices()


def test_the_robot_chain_runs_from_stability_to_simulation_with_its_run_folder_files() -> None:
    assert [s.step for s in CHAIN] == ["stability", "sequence", "allocation", "motion", "tpg",
                                       "simulation"]
    assert [s.file for s in CHAIN] == ["stability.json", "sequence.json", "allocation.json",
                                       "motion.json", "tpg.json", "simulation.json"]
    assert spec("ranker").file == "ranking.json" and spec("generator").file is None


def test_verdicts_say_why_a_result_says_no() -> None:
    found = AssemblySequence(found=True)
    missing = AssemblySequence(found=False, reason="brick 3 floats")
    assert spec("sequencer").reason(found) is None
    assert spec("sequencer").reason(missing) == "no assembly sequence: brick 3 floats"
    plan = TaskPlan.model_construct(feasible=False, reason="no arm reaches brick 2")
    assert spec("allocator").reason(plan) == "task allocation infeasible: no arm reaches brick 2"


def test_only_the_stages_whose_no_ends_the_chain_say_so() -> None:
    assert [s.name for s in CHAIN if s.ends_chain] == ["stability", "sequencer", "allocator",
                                                       "motion_planner"]
