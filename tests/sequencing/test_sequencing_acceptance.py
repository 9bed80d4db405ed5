"""Acceptance with the real force model (piqp): every sequence replays through the
independent checker; the APEX-MR tasks all get one; supports go where overhangs grow."""

from __future__ import annotations

from functools import cache

import pytest

from p2p_core import registry
from p2p_core.artifacts.sequence import AssemblySequence
from p2p_core.bricks import Brick, BrickDesign
from p2p_core.formats import load_design
from p2p_core.protocols import StabilityChecker
from p2p_core.sequencing import SearchSettings, replay_sequence, sequence_design

from p2p_test_support import STRUCTURES, structure_path

APEXMR = sorted(p.stem for p in STRUCTURES.glob("apexmr_*.json"))
# Replaying all 2 x 258 steps of the big chair takes minutes: every 16th step there.
EVERY = {"apexmr_big_chair": 16}


def piqp() -> StabilityChecker:
    checker: StabilityChecker = registry.create("stability", "piqp")
    return checker


@cache
def planned(name: str) -> tuple[BrickDesign, AssemblySequence]:
    design = load_design(structure_path(name)).design
    return design, sequence_design(design, piqp(), seed=0,
                                   settings=SearchSettings(time_budget_s=120))


@pytest.mark.slow
@pytest.mark.parametrize("name", APEXMR)
def test_every_apexmr_task_gets_a_sequence_that_replays(name: str) -> None:
    design, sequence = planned(name)
    assert sequence.found, (sequence.reason, sequence.unplaceable[:3])
    report = replay_sequence(design, sequence, piqp(), stability_every=EVERY.get(name, 1))
    assert report.ok, report.summary()
    search = sequence.stability_evaluations - sequence.press_options_evaluations
    assert search <= 4 * len(design.bricks)


def _rests_on(design: BrickDesign, placed: list[int], brick: Brick) -> list[Brick]:
    cells = {(i, j) for i, j, _ in brick.cells()}
    return [design.bricks[k] for k in placed if design.bricks[k].z == brick.z - 1
            and cells & {(i, j) for i, j, _ in design.bricks[k].cells()}]


@pytest.mark.slow
@pytest.mark.parametrize("name", ["apexmr_cliff", "apexmr_stairs_rotated"])
def test_overhangs_get_supports_where_they_grow(name: str) -> None:
    design, sequence = planned(name)
    assert sequence.found
    supported = [k for k, s in enumerate(sequence.steps) if s.support is not None]
    assert len(supported) >= 2
    placed = [k for k, b in enumerate(design.bricks) if b.fixed]
    for number, step in enumerate(sequence.steps):
        brick = design.bricks[step.brick]
        below = _rests_on(design, placed, brick)
        placed.append(step.brick)
        if step.support is None:
            continue
        under = {(i, j) for b in below for i, j, _ in b.cells()}
        own = {(i, j) for i, j, _ in brick.cells()}
        where = (step.support.x, step.support.y)
        if step.skill == "place_down":
            # The placed brick reaches past what holds it, and the arm holds that overhang
            # (under the new brick, or under the brick it was pressed onto).
            assert own - under, f"step {number}: brick {step.brick} does not overhang"
            assert where in own | under, f"step {number}: support {where} is elsewhere"
        else:
            assert step.support.kind == "top" and where in own


def test_a_brick_sealed_by_fixed_bricks_is_reported_with_the_real_model() -> None:
    sealed = BrickDesign(bricks=(
        Brick(h=2, w=4, x=0, y=0, z=0, fixed=True), Brick(h=2, w=2, x=0, y=0, z=1, fixed=True),
        Brick(h=2, w=4, x=0, y=0, z=2, fixed=True), Brick(h=2, w=2, x=0, y=2, z=1),
        Brick(h=2, w=2, x=6, y=6, z=0)))
    sequence = sequence_design(sealed, piqp(), seed=0)
    assert not sequence.found
    assert [(u.brick, "sealed" in u.reason) for u in sequence.unplaceable] == [(3, True)]


def _first_floating_in_file_order(design: BrickDesign) -> int | None:
    from p2p_core.geometry import DesignGeometry

    for count in range(1, len(design.bricks) + 1):
        if DesignGeometry(design.with_bricks(design.bricks[:count])).floating():
            return count - 1
    return None


# BrickGPT outputs whose listed order leaves a brick hanging in the air when it is placed.
REORDERED = ["brickgpt_fewshot_chair", "brickgpt_texture_guitar", "brickgpt_texture_chair",
             "brickgpt_demo_train"]


@pytest.mark.slow
@pytest.mark.parametrize("name", REORDERED)
def test_brickgpt_orders_that_cannot_be_built_one_at_a_time_are_reordered(name: str) -> None:
    design = load_design(structure_path(name)).design
    assert _first_floating_in_file_order(design) is not None
    sequence = sequence_design(design, piqp(), seed=0, settings=SearchSettings(time_budget_s=120))
    assert sequence.found, (sequence.reason, sequence.unplaceable[:3])
    assert list(sequence.order) != list(range(len(design.bricks)))
    report = replay_sequence(design, sequence, piqp())
    assert report.ok, report.summary()


@pytest.mark.slow
def test_a_brick_held_by_one_stud_is_named_and_the_small_press_builds_it() -> None:
    design = load_design(structure_path("brickgpt_demo_car")).design
    strict = sequence_design(design, piqp(), seed=0,
                             settings=SearchSettings(time_budget_s=120, give_up_after=5))
    assert not strict.found
    assert [u.brick for u in strict.unplaceable] == [84]     # a 4x1 held by its end stud
    assert "press" in strict.unplaceable[0].reason
    small = sequence_design(design, piqp(), seed=0,
                            settings=SearchSettings(time_budget_s=120, small_press=True))
    assert small.found
    assert any(s.press_h * s.press_w == 1 and s.skill == "place_down" for s in small.steps)
    report = replay_sequence(design, small, piqp())
    assert report.ok, report.summary()


def _top_holds_beside_top_presses(sequence: AssemblySequence) -> list[float]:
    """Press centre to held cell centre, in studs, of every hold from the top beside a press
    from the top."""
    found = []
    for step in sequence.steps:
        if step.support is None or step.support.kind != "top" or step.skill != "place_down":
            continue
        cx, cy = step.press_x + step.press_h / 2, step.press_y + step.press_w / 2
        found.append(((step.support.x + 0.5 - cx) ** 2 + (step.support.y + 0.5 - cy) ** 2)
                     ** 0.5)
    return found


@pytest.mark.slow
def test_holds_from_the_top_keep_the_distance_two_tools_need() -> None:
    design = load_design(structure_path("brickgpt_demo_train")).design
    cell = {"time_budget_s": 120, "small_press": True, "support_from_below_min_layer": 7}
    near = sequence_design(design, piqp(), seed=0, settings=SearchSettings(**cell))
    assert near.found and min(_top_holds_beside_top_presses(near)) < 5
    apart = sequence_design(design, piqp(), seed=0, settings=SearchSettings(
        **cell, top_hold_min_distance_studs=5))
    assert apart.found, apart.reason
    distances = _top_holds_beside_top_presses(apart)
    assert distances and min(distances) >= 5
    report = replay_sequence(design, apart, piqp())
    assert report.ok, report.summary()
