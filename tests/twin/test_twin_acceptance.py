"""Acceptance: published designs, planned by the default stages, run in the twin.

The faucet (on its pedestal) and the vessel are the issue's acceptance designs;
nelegolizer_school (10 bricks, both arms) is a smaller one. Each must plan with the default
stages (a failure names the stage and its reason); the twin's checks are the assertions.
"""

from __future__ import annotations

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
