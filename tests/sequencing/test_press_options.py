"""Press options: the other footprints a step may be pressed at, so the allocation can grasp
a brick from more than one side; each one is covered by the column proof or the force model,
and the replay checks every one."""

from __future__ import annotations

from seq_fakes import FakeLeverStability

from p2p_core import registry
from p2p_core.artifacts.sequence import AssemblyStep, PressFootprint
from p2p_core.bricks import Brick, BrickDesign
from p2p_core.formats import load_design
from p2p_core.robotics.allocation.problem import grasp_window, press_grasps
from p2p_core.robotics.placement import BrickPose
from p2p_core.sequencing import SearchSettings, replay_sequence, sequence_design

from p2p_test_support import structure_path

COLUMN = BrickDesign(bricks=(Brick(h=2, w=2, x=0, y=0, z=0), Brick(h=2, w=2, x=0, y=0, z=1)))
# the top 2x2 hangs one stud row past the one under it
OVERHANG = BrickDesign(bricks=(Brick(h=2, w=2, x=0, y=0, z=0), Brick(h=2, w=2, x=1, y=0, z=1)))


def footprints(step: AssemblyStep) -> set[tuple[int, int, int, int]]:
    return {(step.press_x, step.press_y, step.press_h, step.press_w),
            *((o.x, o.y, o.h, o.w) for o in step.press_options)}


def test_a_2x2_on_solid_columns_may_be_pressed_along_any_side_without_an_lp() -> None:
    fake = FakeLeverStability()
    sequence = sequence_design(COLUMN, fake, seed=0)
    top = sequence.steps[-1]
    assert footprints(top) == {(0, 0, 1, 2), (1, 0, 1, 2), (0, 0, 2, 1), (0, 1, 2, 1)}
    assert fake.calls == 0 and sequence.press_options_evaluations == 0
    assert replay_sequence(COLUMN, sequence, FakeLeverStability()).ok


def test_checked_options_are_only_those_the_force_model_passes() -> None:
    sequence = sequence_design(OVERHANG, FakeLeverStability(), seed=0)
    top = sequence.steps[-1]
    # the stand-in passes a press only over solid columns: the overhanging row and the
    # footprints across the overhang fail, so only the solid row is left
    assert footprints(top) == {(1, 0, 1, 2)}
    assert sequence.press_options_evaluations == 3

    solid = sequence_design(OVERHANG, FakeLeverStability(), seed=0,
                            settings=SearchSettings(press_options="solid"))
    assert solid.press_options_evaluations == 0 and not solid.steps[-1].press_options


def test_the_real_force_model_adds_options_and_the_replay_checks_each() -> None:
    design = load_design(structure_path("apexmr_guitar")).design
    checked = sequence_design(design, registry.create("stability", "piqp"), seed=0)
    solid = sequence_design(design, registry.create("stability", "piqp"), seed=0,
                            settings=SearchSettings(press_options="solid"))
    assert checked.order == solid.order  # options never change the order
    extra = sum(len(a.press_options) - len(b.press_options)
                for a, b in zip(checked.steps, solid.steps, strict=True))
    assert extra > 0 and checked.press_options_evaluations >= extra
    plain = solid.model_copy(update={"steps": tuple(
        s.model_copy(update={"press_options": ()}) for s in solid.steps)})
    piqp = registry.create("stability", "piqp")
    report = replay_sequence(design, checked, piqp)
    assert report.ok, report.summary()
    # one force-model question more per option
    options = sum(len(s.press_options) for s in checked.steps)
    assert report.evaluations == replay_sequence(design, plain, piqp).evaluations + options


def test_the_replay_names_an_option_that_breaks_the_structure() -> None:
    sequence = sequence_design(OVERHANG, FakeLeverStability(), seed=0)
    top = sequence.steps[-1].model_copy(update={
        "press_options": (PressFootprint(x=2, y=0, h=1, w=2),)})
    bad = sequence.model_copy(update={"steps": (*sequence.steps[:-1], top)})
    report = replay_sequence(OVERHANG, bad, FakeLeverStability())
    assert not report.ok
    assert "press option at (2,0) 1x2" in report.summary()
    assert report.problems[0].brick == 1


def test_the_allocation_grasps_along_every_side_an_option_serves() -> None:
    sequence = sequence_design(COLUMN, FakeLeverStability(), seed=0)
    top = sequence.steps[-1]
    pose = BrickPose.of(COLUMN.bricks[1], (10, 10))
    grasps, note = press_grasps(top, pose, (10, 10), match=True)
    assert not note
    assert {g.side for g in grasps} == {0, 1, 2, 3}
    only_press = top.model_copy(update={"press_options": ()})
    single, _ = press_grasps(only_press, pose, (10, 10), match=True)
    assert len({g.side for g in single}) == 1
    press = {(top.press_x + 10, top.press_y + 10), (top.press_x + 10, top.press_y + 11)}
    assert all(grasp_window(pose, g) == press for g in single)


# a 4x2 on a 2x2 pillar; a 2x2 hangs under its free half: every cell of it is held from the top
HANGING = BrickDesign(bricks=(Brick(h=2, w=2, x=0, y=0, z=0), Brick(h=2, w=2, x=0, y=0, z=1),
                              Brick(h=4, w=2, x=0, y=0, z=2), Brick(h=2, w=2, x=2, y=0, z=1)))


def test_a_place_up_may_be_held_over_any_of_its_stacks() -> None:
    sequence = sequence_design(HANGING, FakeLeverStability(), seed=0)
    assert sequence.found, sequence.reason
    up = next(s for s in sequence.steps if s.brick == 3)
    assert up.skill == "place_up" and up.support is not None and up.support.kind == "top"
    cells = {(up.press_x, up.press_y), *((o.x, o.y) for o in up.press_options)}
    assert cells == {(2, 0), (3, 0), (2, 1), (3, 1)}
    for option in up.press_options:
        assert option.support is not None and option.support.kind == "top"
        assert (option.support.x, option.support.y) == (option.x, option.y)
    assert replay_sequence(HANGING, sequence, FakeLeverStability()).ok

    wrong = up.press_options[0].model_copy(update={"support": up.support})
    bad_step = up.model_copy(update={"press_options": (wrong, *up.press_options[1:])})
    bad = sequence.model_copy(update={"steps": tuple(
        bad_step if s.brick == 3 else s for s in sequence.steps)})
    report = replay_sequence(HANGING, bad, FakeLeverStability())
    assert not report.ok
    assert f"the top support at ({wrong.x}, {wrong.y}) is not on an unbroken stack" in \
        report.summary()
