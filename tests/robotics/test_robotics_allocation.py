"""The allocation MILP: plans on APEX-MR tasks, the independent checker, infeasible cases."""

from __future__ import annotations

import numpy as np
import pytest
from apexmr_sequences import apexmr_sequence

from p2p_core.artifacts.sequence import AssemblySequence, AssemblyStep, Support
from p2p_core.bricks import Brick, BrickDesign
from p2p_core.errors import DesignError
from p2p_core.formats import load_design
from p2p_core.robotics.allocation import (
    AllocationOptions,
    allocate,
    check_plan,
    file_order_sequence,
)
from p2p_core.robotics.cell import Workcell, default_cell_path

from p2p_test_support import structure_path


def _design(name: str) -> BrickDesign:
    return load_design(structure_path(name)).design


@pytest.fixture(scope="module")
def faucet(cell):
    design = _design("apexmr_faucet_pedestal")
    sequence = apexmr_sequence("apexmr_faucet_pedestal", design)
    return design, sequence, allocate(design, sequence, cell)


def _assert_sound(plan, design, sequence, cell):
    assert plan.feasible, plan.reason
    assert plan.checked
    assert check_plan(plan, design, sequence, cell) == []
    assert {s.place_arm for s in plan.steps} == {0, 1}, "both arms place"


@pytest.mark.parametrize("name", ["apexmr_faucet_pedestal", "apexmr_cliff"])
def test_apexmr_tasks_with_supports(cell, name, faucet):
    design = _design(name)
    sequence = apexmr_sequence(name, design)
    plan = faucet[2] if name == "apexmr_faucet_pedestal" else allocate(design, sequence, cell)
    _assert_sound(plan, design, sequence, cell)
    for step, wanted in zip(plan.steps, sequence.steps, strict=True):
        if wanted.support is not None:
            assert step.support_arm is not None and step.support_arm != step.place_arm
            kind = "support_top" if wanted.support.kind == "top" else "support_bottom"
            assert any(c.skill == kind and c.step == step.step and c.arm == step.support_arm
                       for c in plan.skills)
        else:
            assert step.support_arm is None
        if wanted.skill == "place_up":
            assert step.transfer == "handover" and step.pick_arm != step.place_arm
    assert plan.plate_offset_studs == (25, 20) or name != "apexmr_faucet_pedestal"


def test_plan_structure(faucet):
    _, sequence, plan = faucet
    skills = [c.skill for c in plan.skills]
    assert skills.count("place_down") + skills.count("place_up") == len(sequence.steps)
    assert {"detect_error", "detect_pick", "detect_place", "detect_anomaly"} <= set(skills)
    reasons = {d.reason for d in plan.dependencies}
    assert "the support holds before the press" in reasons
    assert "the receiving tool is in place" in reasons
    assert all(plan.skills[d.before].arm != plan.skills[d.after].arm for d in plan.dependencies)
    used = [s.supply for s in plan.steps]
    assert len(used) == len(set(used))
    assert len(plan.supply) >= len(sequence.steps)
    assert plan.n_variables > 0 and plan.solver_status == "optimal"


@pytest.mark.slow
def test_vessel_in_file_order(cell):
    design = _design("apexmr_vessel")
    sequence = file_order_sequence(design)
    plan = allocate(design, sequence, cell)
    _assert_sound(plan, design, sequence, cell)
    counts = np.bincount([s.place_arm for s in plan.steps])
    assert abs(counts[0] - counts[1]) <= 2, "load balance"


def _mutate_step(plan, index, **change):
    steps = list(plan.steps)
    steps[index] = steps[index].model_copy(update=change)
    return plan.model_copy(update={"steps": tuple(steps)})


def _with_waypoint(plan, call_id, index, waypoint):
    calls = list(plan.skills)
    points = list(calls[call_id].waypoints)
    points[index] = waypoint
    calls[call_id] = calls[call_id].model_copy(update={"waypoints": tuple(points)})
    return plan.model_copy(update={"skills": tuple(calls)})


def test_the_checker_catches_broken_plans(faucet, cell):
    design, sequence, plan = faucet
    supported = next(s for s in plan.steps if s.support_arm is not None)
    plain = [s for s in plan.steps if s.support_arm is None]
    broken = {
        "place and support": _mutate_step(plan, supported.step, support_arm=supported.place_arm),
        "support": _mutate_step(plan, supported.step, support_arm=None),
        "supply used once": _mutate_step(plan, plain[0].step, supply=plain[1].supply),
        "order": _mutate_step(plan, 0, brick=plan.steps[1].brick),
    }
    place = next(c for c in plan.skills if c.skill == "place_down")
    down = place.waypoints[2]
    bent = down.model_copy(update={"q_rad": tuple(v + 0.01 for v in down.q_rad)})
    broken["reachability"] = _with_waypoint(plan, place.id, 2, bent)
    moved = down.model_copy(update={"position_m": (0.1, 0.1, 0.1)})
    broken["geometry"] = _with_waypoint(plan, place.id, 2, moved)
    no_check = [c for c in plan.skills if not (c.skill == "detect_pick" and c.step == 0)]
    renumbered = tuple(c.model_copy(update={"id": i}) for i, c in enumerate(no_check))
    broken["perception"] = plan.model_copy(update={"skills": renumbered, "dependencies": ()})
    for check, bad in broken.items():
        found = check_plan(bad, design, sequence, cell)
        assert any(v.check == check for v in found), (check, found)


def test_pruning_grasps_keeps_the_optimum(faucet, cell):
    design, sequence, plan = faucet
    full = allocate(design, sequence, cell, AllocationOptions(prune_grasps=False))
    assert full.feasible and full.checked
    assert full.n_variables > plan.n_variables
    assert np.isclose(full.objective, plan.objective, rtol=1e-6)


def test_both_milp_formulations_find_the_same_optimum(faucet, procedural, cell):
    from p2p_core.robotics.allocation.milp import Weights

    design, sequence, plan = faucet
    cases = [(design, sequence, plan, {}), (*procedural("pot_s0"), {})]
    for window in (1, 2):
        cases.append((design, sequence, None, {"window": window}))
        cases.append((design, sequence, None, {"window": window, "handoff_weight": 10.0}))
    for design, sequence, pairs, weights in cases:
        if pairs is None:
            pairs = allocate(design, sequence, cell, AllocationOptions(weights=Weights(**weights)))
        windows = allocate(design, sequence, cell, AllocationOptions(
            weights=Weights(**weights, formulation="windows"), time_limit_s=60))
        assert pairs.solver_status == windows.solver_status == "optimal"
        assert windows.checked and pairs.checked
        assert np.isclose(pairs.objective, windows.objective, rtol=1e-6), weights


def _tall_corner_cell() -> Workcell:
    """The default cell with its build area stretched to the plate's far y edge."""
    default = Workcell.load(default_cell_path())
    area = default.spec.build_area.model_copy(update={"y_studs": (8, 48)})
    spec = default.spec.model_copy(update={"build_area": area})
    return Workcell.from_spec(spec, root=default_cell_path().parent)


def test_a_brick_no_arm_reaches_names_its_step():
    cell = _tall_corner_cell()
    design = BrickDesign(bricks=tuple(Brick(h=2, w=2, x=0, y=0, z=z) for z in range(18)))
    plan = allocate(design, file_order_sequence(design), cell,
                    AllocationOptions(plate_offset=(27, 46)))
    assert not plan.feasible
    first = plan.issues[0]
    assert first.step > 0 and first.brick == first.step
    assert f"step {first.step} (brick {first.brick}" in plan.reason
    assert "no arm can place-down it" in plan.reason and "no IK solution" in plan.reason


def test_a_support_no_arm_reaches_is_named(cell):
    design = BrickDesign(bricks=(Brick(h=2, w=4, x=0, y=0, z=0), Brick(h=2, w=4, x=0, y=2, z=1)))
    steps = (
        AssemblyStep(brick=0, skill="place_down", press_x=0, press_y=0, press_side="top",
                     margin=1.0),
        AssemblyStep(brick=1, skill="place_down", press_x=0, press_y=4, press_side="top",
                     margin=1.0, support=Support(kind="bottom", x=0, y=5, z=1)),
    )
    sequence = AssemblySequence(found=True, order=(0, 1), steps=steps, sequencer="test")
    plan = allocate(design, sequence, cell)
    assert not plan.feasible
    assert plan.issues[0].step == 1
    assert "needs a support-bottom under plate cell" in plan.reason
    assert "no arm reaches it" in plan.reason


def test_relay_when_only_the_other_arm_reaches_the_supply():
    default = Workcell.load(default_cell_path())
    robots = tuple(r.model_copy(update={"supply_edge": "x_min"}) for r in default.spec.robots)
    cell = Workcell.from_spec(default.spec.model_copy(update={"robots": robots}),
                              root=default_cell_path().parent)
    design = _design("apexmr_tower")
    sequence = file_order_sequence(design)
    plan = allocate(design, sequence, cell)
    assert plan.feasible and plan.checked
    relays = [s for s in plan.steps if s.transfer == "relay"]
    assert relays and all(s.pick_arm == 0 and s.place_arm == 1 for s in relays)
    assert any(c.role == "relay_put" for c in plan.skills)
    assert any(d.reason == "the brick waits on the relay slot" for d in plan.dependencies)


def test_bad_or_unusable_inputs(cell):
    design = _design("apexmr_tower")
    sequence = file_order_sequence(design)
    bad_step = sequence.steps[0].model_copy(update={"brick": 99})
    wrong = sequence.model_copy(update={"steps": (bad_step,)})
    with pytest.raises(DesignError, match="names brick 99"):
        allocate(design, wrong, cell)
    twice = sequence.model_copy(update={"steps": (sequence.steps[0], sequence.steps[0])})
    with pytest.raises(DesignError, match="a second time"):
        allocate(design, twice, cell)
    nothing = AssemblySequence(found=False, reason="brick 3 can never be placed")
    plan = allocate(design, nothing, cell)
    assert not plan.feasible and "brick 3 can never be placed" in plan.reason
    huge = BrickDesign(bricks=(Brick(h=2, w=4, x=0, y=0, z=0), Brick(h=2, w=4, x=60, y=0, z=0)))
    plan = allocate(huge, file_order_sequence(huge), cell)
    assert not plan.feasible and "outside the build area" in plan.reason


def test_every_supply_brick_is_reachable_by_its_own_arm(faucet, cell):
    from p2p_core.robotics.allocation.problem import Geometry
    from p2p_core.robotics.placement import BrickPose, part_grasps
    from p2p_core.robotics.waypoints import solve_chains

    _, _, plan = faucet
    geometry = Geometry(cell)
    band = cell.spec.supply.band_depth_studs
    for item in plan.supply:
        short, long = sorted((item.h, item.w))
        pose = BrickPose(short, long, item.x, item.y, 0, item.h > item.w)
        grasps = list(part_grasps(short, long))
        chains = geometry.on_bricks("pick", [pose] * len(grasps), grasps)
        assert solve_chains(cell, cell.arms[item.arm], chains).ok.any(), item
        edge = item.x + item.h <= band if item.arm == 0 else item.x >= 48 - band
        assert edge, f"supply brick {item.id} is not in arm {item.arm}'s band"


def test_the_task_plan_round_trips_exactly(faucet, tmp_path):
    from p2p_core.artifacts import TaskPlan, load_artifact

    plan = faucet[2]
    again = load_artifact(plan.save(tmp_path / "plan.json"))
    assert isinstance(again, TaskPlan) and again == plan


def test_the_handoff_term_lets_the_next_picker_pick_ahead(cell):
    from p2p_core import registry
    from p2p_core.robotics.allocation.milp import Weights
    from p2p_core.sequencing import SearchSettings, sequence_design

    design = _design("apexmr_cliff")
    sequence = sequence_design(design, registry.create("stability", "piqp"), 0,
                               SearchSettings(small_press=True))

    def blocked(weight: float) -> int:
        plan = allocate(design, sequence, cell,
                        AllocationOptions(weights=Weights(handoff_weight=weight)))
        assert plan.feasible and plan.checked
        pairs = zip(plan.steps, plan.steps[1:], strict=False)
        return sum(b.pick_arm in (a.place_arm, a.support_arm) for a, b in pairs)

    # the arm that picks the next brick is busy placing or holding this one: it cannot pick
    # while the other arm works, and the two-arm schedule loses that overlap
    assert blocked(10.0) < blocked(0.0)


def test_a_hold_the_next_step_needs_too_is_kept_not_taken_again(cell):
    from p2p_core import registry
    from p2p_core.sequencing import SearchSettings, sequence_design

    design = _design("apexmr_faucet_pedestal")
    sequence = sequence_design(design, registry.create("stability", "piqp"), 0,
                               SearchSettings(small_press=True, support_from_below_min_layer=7))
    same = [j for j in range(len(sequence.steps) - 1)
            if sequence.steps[j].support is not None
            and sequence.steps[j].support == sequence.steps[j + 1].support]
    assert same, "the faucet's pedestal column is held at one cell for two presses"
    plan = allocate(design, sequence, cell)
    assert plan.feasible and plan.checked
    j = same[0]
    first, second = plan.steps[j], plan.steps[j + 1]
    assert first.support_arm == second.support_arm is not None
    holds = [c for c in plan.skills if c.skill.startswith("support")
             and c.step in (j, j + 1)]
    assert [c.step for c in holds] == [j], "one support call for both presses"
    press = next(c for c in plan.skills if c.step == j + 1 and c.skill == "place_down")
    assert any(d.before == holds[0].id and d.after == press.id for d in plan.dependencies)
    released = [c for c in plan.skills if c.skill == "home" and c.arm == first.support_arm
                and c.step in (j, j + 1)]
    assert [c.step for c in released] == [j + 1]


def test_the_cost_balance_term_gives_the_cheap_picks_to_the_busier_arm():
    """Two single supply bricks, one step per arm: both ways of sharing them out cost the
    same in total; with ``cost_weight`` the MILP takes the one whose arms' totals are
    closer (3 and 2 rad, not 1 and 4), in both formulations, and the total stays 5."""
    from p2p_core.robotics.allocation.choices import PlaceChoice
    from p2p_core.robotics.allocation.milp import Weights, solve_allocation

    def per_arm(costs: dict[tuple[int, int], float], weights: Weights) -> list[float]:
        place = [PlaceChoice(arm=arm, step=arm, supply=brick, grasp=0, transfer="none",
                             pick_arm=arm, pick_grasp=0, cost=cost)
                 for (arm, brick), cost in costs.items()]  # (arm, supply brick): cost
        solution = solve_allocation(2, 2, [False, False], place, [], weights, 10.0)
        assert solution.status == "optimal"
        return [solution.place[step].cost for step in (0, 1)]

    # without the term HiGHS breaks the first layout's tie the lopsided way (1 and 4)
    layouts = [{(0, 0): 3.0, (0, 1): 1.0, (1, 0): 4.0, (1, 1): 2.0},
               {(0, 0): 1.0, (0, 1): 3.0, (1, 0): 2.0, (1, 1): 4.0}]
    for formulation in ("pairs", "windows"):
        for costs in layouts:
            assert per_arm(costs, Weights(cost_weight=0.1, formulation=formulation)) == [3.0, 2.0]
