"""Acceptance: published designs, planned by the default stages, run in the twin.

The faucet (on its pedestal) and the vessel are the issue's acceptance designs;
nelegolizer_school (10 bricks, both arms) is a smaller one. Each must plan with the default
stages (a failure names the stage and its reason); the twin's checks are the assertions.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from twin_cases import backend, full_plan

from p2p_plugins.robot_pybullet import PybulletBackend, PybulletParams
from p2p_plugins.robot_pybullet.settings import ExecutionParams

pytestmark = pytest.mark.slow  # full planning of a design: tens of seconds

DESIGNS = ["apexmr_faucet_pedestal", "apexmr_vessel", "nelegolizer_school"]


def _plan(structure: str):  # type: ignore[no-untyped-def]
    design, motion, tpg, reason = full_plan(structure)
    assert not reason, f"{structure} did not plan: {reason}"
    return design, motion, tpg


@pytest.mark.parametrize("structure", DESIGNS)
def test_the_plan_runs_to_success_on_schedule(structure: str) -> None:
    design, motion, tpg = _plan(structure)
    report = backend().execute(design, motion, tpg, seed=0)
    assert report.success, report.notes
    assert report.collisions == 0 and report.bricks_off_target == ()
    assert report.makespan_s == pytest.approx(tpg.makespan_tpg_s, rel=0.05)
    assert report.real_time_factor > 1.0


@pytest.mark.parametrize("structure", DESIGNS)
def test_injected_failures_are_detected_recovered_and_the_design_is_built(
        structure: str) -> None:
    design, motion, tpg = _plan(structure)
    robot = PybulletBackend(PybulletParams(execution=ExecutionParams(
        inject={"drop": 0.1, "offset": 0.1, "knock": 0.1})))  # type: ignore[arg-type]
    report = robot.execute(design, motion, tpg, seed=1)
    counts = report.failure_counts()
    assert counts["injected"] >= 1
    assert counts == {"injected": counts["injected"], "detected": counts["injected"],
                      "recovered": counts["injected"], "unexpected": 0}
    assert report.bricks_off_target == () and report.success


def _slow_restock_cell(folder: Path, restock_s: float) -> Path:
    """The default cell with another operator restock time (URDF paths made absolute)."""
    import yaml

    from p2p_core.robotics.cell import default_cell_path

    source = default_cell_path()
    data = yaml.safe_load(source.read_text(encoding="utf-8"))
    for robot in data["robots"]:
        robot["urdf"] = str((source.parent / robot["urdf"]).resolve())
    data["supply"]["restock_s"] = restock_s
    path = folder / "slow_restock.yaml"
    path.write_text(yaml.safe_dump(data), encoding="utf-8")
    return path


def test_stations_are_restocked_between_picks_in_motion_and_in_the_twin(tmp_path) -> None:
    from p2p_core.config import load_config
    from p2p_core.formats import load_design
    from p2p_core.tpg.verify import verify_execution
    from p2p_flows.cli.commands.plan import planning_config
    from p2p_flows.stages import Stages

    from p2p_test_support import structure_path

    design = load_design(structure_path("apexmr_tower")).design
    cell = _slow_restock_cell(tmp_path, restock_s=30.0)  # longer than a pick-to-pick cycle
    stages = Stages(planning_config(load_config(
        None, overrides=["allocator.params.supply_mode=stations",
                         f"allocator.params.cell={cell}", f"robot.params.cell={cell}"]), 0))
    sequence = stages.sequence(design)
    moved = stages.move(design, sequence, stages.allocate(design, sequence))
    plan, motion = moved.plan, moved.motion
    assert motion.found, motion.failure
    stations = {s.id for s in plan.supply if s.station}
    picks = [s for s in plan.steps if s.supply in stations]
    assert any(s.supply_use > 0 for s in picks), "a station is picked more than once"
    restocks = [e for s in motion.segments for e in s.events if e.kind == "restock"]
    assert len(restocks) == len(picks)
    tpg = stages.schedule(plan, motion)
    strict = PybulletBackend(PybulletParams(scene_margin_m=0.0, arm_margin_m=0.0))
    assert verify_execution(plan, motion, tpg, strict.world(design), dt_s=0.01).ok
    # skipped home visits shorten an arm's own time between picks: the waits make up for it
    assert tpg.homes_skipped > 0
    assert any("restock" in s.message for s in tpg.replaced)
    # the operator's restock time passes before a station is picked again, in the schedule
    supply_of = {c.id: c.supply for c in plan.skills if c.skill == "pick"}
    restock_s = {s.id: s.restock_s for s in plan.supply}
    refilled: dict[str, float] = {}
    waited = 0
    for k, segment in enumerate(motion.segments):
        start = tpg.segment_start_s[k]
        supply = supply_of.get(segment.skill)
        key = f"supply:{supply}"
        if segment.kind == "contact" and supply in stations and key in refilled:
            assert start >= refilled.pop(key) + restock_s[supply] - 1e-4, segment
            waited += 1
        for event in segment.events:
            if event.kind == "restock":
                refilled[event.key] = start + segment.duration_s
    assert waited > 0
    assert any("restock station" in s.message for s in motion.segments if s.kind == "dwell")
    report = backend().execute(design, motion, tpg, seed=0)
    assert report.success and report.collisions == 0 and report.bricks_off_target == ()
