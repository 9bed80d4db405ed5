"""The search mechanics, with a fast fake force model (acceptance runs use the real one)."""

from __future__ import annotations

import time

import pytest
from hypothesis import HealthCheck, given, settings
from seq_fakes import FakeLeverStability, SingleCheckOnly

from p2p_core.artifacts.sequence import AssemblySequence
from p2p_core.bricks import Brick, BrickDesign
from p2p_core.protocols import Sequencer, StabilityChecker
from p2p_core.sequencing import SearchSettings, replay_sequence, sequence_design
from p2p_core.sequencing.relations import build_relations

from strategies import stacked_designs


def design(*specs: tuple[int, int, int, int, int], fixed: tuple[int, ...] = ()) -> BrickDesign:
    return BrickDesign(bricks=tuple(
        Brick(h=h, w=w, x=x, y=y, z=z, fixed=k in fixed)
        for k, (h, w, x, y, z) in enumerate(specs)))


TOWER = design((2, 4, 0, 0, 2), (2, 4, 0, 0, 0), (2, 4, 0, 0, 1))
# A stair of 2x4s climbing along y: each step overhangs the one below by two studs.
STAIR = design(*[(2, 4, 0, 2 * k, k) for k in range(5)])


def same_plan(a: AssemblySequence, b: AssemblySequence) -> bool:
    clock = {"time_s", "press_options_time_s"}
    return a.model_dump(exclude=clock) == b.model_dump(exclude=clock)


def test_a_tower_is_built_bottom_up_from_geometry_alone() -> None:
    fake = FakeLeverStability()
    sequence = sequence_design(TOWER, fake, seed=0)
    assert sequence.found and sequence.order == (1, 2, 0)
    assert sequence.stability_evaluations == 0 and fake.calls == 0
    assert all(s.proof == "columns" and s.support is None for s in sequence.steps)
    assert replay_sequence(TOWER, sequence, FakeLeverStability()).ok


def test_an_overhanging_stair_gets_supports_under_its_overhangs() -> None:
    sequence = sequence_design(STAIR, FakeLeverStability(), seed=0)
    assert sequence.found
    assert sequence.order == (0, 1, 2, 3, 4)
    supported = [s for s in sequence.steps if s.support is not None]
    assert supported and all(s.support.kind == "bottom" for s in supported)  # type: ignore[union-attr]
    report = replay_sequence(STAIR, sequence, FakeLeverStability())
    assert report.ok, report.summary()


def test_a_brick_sealed_between_fixed_bricks_is_named_unbuildable() -> None:
    # Fixed 2x4 on the plate, a fixed 2x2 pillar, a fixed 2x4 lid; the movable 2x2 (index 3)
    # sits in the gap under the lid and on the base: no tool reaches it, from either side.
    sealed = design((2, 4, 0, 0, 0), (2, 2, 0, 0, 1), (2, 4, 0, 0, 2), (2, 2, 0, 2, 1),
                    (2, 2, 4, 4, 0), fixed=(0, 1, 2))
    sequence = sequence_design(sealed, FakeLeverStability(), seed=0)
    assert not sequence.found
    assert [u.brick for u in sequence.unplaceable] == [3]
    assert "sealed" in sequence.unplaceable[0].reason
    assert "0" in sequence.unplaceable[0].reason and "2" in sequence.unplaceable[0].reason


def test_a_brick_with_no_stud_chain_to_the_plate_is_named() -> None:
    floating = design((2, 4, 0, 0, 0), (2, 2, 6, 6, 2))
    sequence = sequence_design(floating, FakeLeverStability(), seed=0)
    assert not sequence.found
    assert [u.brick for u in sequence.unplaceable] == [1]


def test_a_gap_sealed_by_movable_bricks_is_filled_before_it_closes() -> None:
    # Lid 2 rests on pillar 1 and covers 3: 3 must come before 2 (in file order it comes
    # after, when the lid already seals it from above and the base from below).
    gap = design((2, 4, 0, 0, 0), (2, 2, 0, 0, 1), (2, 4, 0, 0, 2), (2, 2, 0, 2, 1))
    sequence = sequence_design(gap, FakeLeverStability(), seed=0)
    assert sequence.found
    assert sequence.order.index(3) < sequence.order.index(2)
    assert replay_sequence(gap, sequence, FakeLeverStability()).ok


def test_the_same_seed_gives_the_same_plan_and_seeds_are_recorded() -> None:
    first = sequence_design(STAIR, FakeLeverStability(), seed=7)
    again = sequence_design(STAIR, FakeLeverStability(), seed=7)
    assert same_plan(first, again) and first.seed == 7


def test_a_checker_without_the_batch_method_gives_the_same_plan() -> None:
    batch = sequence_design(STAIR, FakeLeverStability(), seed=1)
    single_checker = SingleCheckOnly()
    single = sequence_design(STAIR, single_checker, seed=1)
    assert same_plan(batch.model_copy(update={"stability_solver": ""}),
                     single.model_copy(update={"stability_solver": ""}))
    assert single_checker.calls == single.stability_evaluations > 0


def test_the_time_budget_stops_the_search_with_a_typed_answer() -> None:
    sequence = sequence_design(STAIR, FakeLeverStability(), seed=0,
                               settings=SearchSettings(time_budget_s=1e-9))
    assert not sequence.found and sequence.timed_out
    assert "time budget" in sequence.reason


class WaitingStability(FakeLeverStability):
    """Each batch waits before it answers, as a search does on a busy machine."""

    def check_many(self, design, variants):  # type: ignore[no-untyped-def]
        time.sleep(0.05)
        return super().check_many(design, variants)


def test_waiting_for_a_busy_machine_does_not_spend_the_time_budget() -> None:
    # The stair needs several force-model batches; with 0.05 s of waiting in each, more wall
    # time passes than the budget, but the search's own CPU time stays far below it.
    quiet = sequence_design(STAIR, FakeLeverStability(), seed=0,
                            settings=SearchSettings(time_budget_s=0.1))
    busy_checker = WaitingStability()
    busy = sequence_design(STAIR, busy_checker, seed=0, settings=SearchSettings(time_budget_s=0.1))
    assert busy_checker.calls >= 3 and busy.time_s > 0.1
    assert busy.found and same_plan(busy, quiet)


def test_fixed_bricks_stay_and_are_never_placed() -> None:
    on_pedestal = design((2, 4, 0, 0, 0), (2, 4, 0, 0, 1), (2, 2, 0, 0, 2), fixed=(0,))
    sequence = sequence_design(on_pedestal, FakeLeverStability(), seed=0)
    assert sequence.found and sequence.order == (1, 2)


def test_the_plugin_is_a_sequencer_and_the_fake_a_checker() -> None:
    from p2p_core import registry

    plugin = registry.create("sequencer", "disassembly", {"time_budget_s": 5})
    assert isinstance(plugin, Sequencer) and plugin.name == "disassembly"
    assert isinstance(FakeLeverStability(), StabilityChecker)
    sequence = plugin.sequence(TOWER, FakeLeverStability(), 3)
    assert sequence.found and sequence.sequencer == "disassembly" and sequence.seed == 3


def test_the_replay_rejects_orders_a_robot_could_not_execute() -> None:
    good = sequence_design(TOWER, FakeLeverStability(), seed=0)
    backwards = good.model_copy(update={
        "order": good.order[::-1], "steps": good.steps[::-1]})
    problems = replay_sequence(TOWER, backwards, FakeLeverStability()).problems
    assert any(p.check == "tool room" for p in problems)
    assert any(p.check == "the structure stands" for p in problems)
    short = good.model_copy(update={"order": good.order[:-1], "steps": good.steps[:-1]})
    assert [p.check for p in replay_sequence(TOWER, short, None).problems] == ["order"]


def test_the_replay_rejects_a_support_no_arm_can_reach() -> None:
    sequence = sequence_design(STAIR, FakeLeverStability(), seed=0)
    step = next(k for k, s in enumerate(sequence.steps) if s.support is not None)
    support = sequence.steps[step].support
    assert support is not None
    blocked = support.model_copy(update={"x": 0, "y": 0, "z": 1})  # over brick 0: no room
    steps = list(sequence.steps)
    steps[step] = steps[step].model_copy(update={"support": blocked})
    broken = sequence.model_copy(update={"steps": tuple(steps)})
    assert any(p.check == "support room" for p in replay_sequence(STAIR, broken, None).problems)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(stacked_designs(max_bricks=9))
def test_every_sequence_found_replays_and_every_failure_names_bricks(d: BrickDesign) -> None:
    sequence = sequence_design(d, FakeLeverStability(), seed=0,
                               settings=SearchSettings(time_budget_s=20))
    if sequence.found:
        report = replay_sequence(d, sequence, FakeLeverStability())
        assert report.ok, report.summary()
    else:
        assert sequence.reason and (sequence.unplaceable or sequence.timed_out)
        movable = build_relations(d).movable
        assert all(movable >> u.brick & 1 for u in sequence.unplaceable)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_other_seeds_find_other_valid_plans(seed: int) -> None:
    wide = design((2, 4, 0, 0, 0), (2, 4, 2, 0, 0), (2, 4, 0, 0, 1), (2, 4, 2, 0, 1),
                  (2, 2, 0, 0, 2), (2, 2, 2, 2, 2))
    sequence = sequence_design(wide, FakeLeverStability(), seed=seed)
    assert sequence.found
    assert replay_sequence(wide, sequence, FakeLeverStability()).ok


# A 2x2 on the plate two studs beside a tower four bricks tall (listed last).
BESIDE_A_TOWER = design((2, 2, 0, 0, 0), (2, 2, 0, 0, 1), (2, 2, 0, 0, 2), (2, 2, 0, 0, 3),
                        (2, 2, 0, 4, 0))


def test_a_brick_goes_in_before_its_neighbours_grow_taller_than_the_tool_reaches() -> None:
    from p2p_core.sequencing import ToolSide

    wide = SearchSettings(tool_side=ToolSide(studs=3, layers=2))
    sequence = sequence_design(BESIDE_A_TOWER, FakeLeverStability(), seed=0, settings=wide)
    assert sequence.found
    order = list(sequence.order)
    assert order.index(4) < order.index(3)  # before the tower's 4th brick, 3 layers above it
    assert replay_sequence(BESIDE_A_TOWER, sequence, FakeLeverStability(),
                           tool_side_studs=3).ok
    steps = {s.brick: s for s in sequence.steps}  # as listed: the neighbour after the tower
    file_order = sequence.model_copy(update={
        "order": (0, 1, 2, 3, 4), "steps": tuple(steps[b] for b in (0, 1, 2, 3, 4))})
    problems = replay_sequence(BESIDE_A_TOWER, file_order, None, tool_side_studs=3).problems
    assert [(p.brick, p.check) for p in problems] == [(4, "tool room")]
    assert replay_sequence(BESIDE_A_TOWER, file_order, None).ok  # a brick-wide tool: fine


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(stacked_designs(max_bricks=9))
def test_the_batched_replay_finds_the_same_problems_as_one_check_each(d: BrickDesign) -> None:
    sequence = sequence_design(d, FakeLeverStability(), seed=0,
                               settings=SearchSettings(time_budget_s=20))
    if not sequence.found:
        return
    backwards = sequence.model_copy(update={"order": sequence.order[::-1],
                                            "steps": sequence.steps[::-1]})
    for order in (sequence, backwards):
        alone = replay_sequence(d, order, FakeLeverStability())
        batched = replay_sequence(d, order, FakeLeverStability(), batch=True)
        assert batched == alone


def test_a_replay_answered_by_two_processes_finds_what_one_finds() -> None:
    # 30 bricks raise more questions than one check_many chunk, so the chunks are shared
    wall = BrickDesign(bricks=[Brick(x=2 * (k % 5), y=0, z=k // 5, h=2, w=2)
                               for k in range(30)])
    sequence = sequence_design(wall, FakeLeverStability(), seed=0,
                               settings=SearchSettings(time_budget_s=20))
    assert sequence.found
    backwards = sequence.model_copy(update={"order": sequence.order[::-1],
                                            "steps": sequence.steps[::-1]})
    for order in (sequence, backwards):
        one = replay_sequence(wall, order, FakeLeverStability(), batch=True)
        two = replay_sequence(wall, order, FakeLeverStability(), batch=True, workers=2)
        assert two == one
        assert one.evaluations > 32
    assert not replay_sequence(wall, backwards, FakeLeverStability(), batch=True,
                               workers=2).ok


def test_a_design_whose_generator_found_no_order_gets_a_short_recheck(monkeypatch) -> None:
    import p2p_plugins.seq_disassembly as plugin_module
    from p2p_plugins.seq_disassembly import DisassemblySequencer

    budgets = []
    real = plugin_module.sequence_design

    def spy(*args, **kwargs):
        budgets.append(args[3].time_budget_s)
        return real(*args, **kwargs)

    monkeypatch.setattr(plugin_module, "sequence_design", spy)
    sequencer = DisassemblySequencer(DisassemblySequencer.Params(time_budget_s=20,
                                                                 recheck_budget_s=3))
    none_found = AssemblySequence(found=False, reason="time budget ran out")
    # an order the generator missed is still found by the re-check
    assert sequencer.sequence(TOWER, FakeLeverStability(), 0, given=none_found).found
    sealed = design((2, 4, 0, 0, 0), (2, 2, 0, 0, 1), (2, 4, 0, 0, 2), (2, 2, 0, 2, 1),
                    fixed=(0, 2))
    again = sequencer.sequence(sealed, FakeLeverStability(), 0, given=none_found)
    assert not again.found and "re-check" in again.reason and again.unplaceable
    sequencer.sequence(TOWER, FakeLeverStability(), 0)  # no order given: the full search
    assert budgets == [3, 3, 20]
