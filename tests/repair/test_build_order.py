"""Build orders made with the design: the generator's check, the sequencer's replay, the
cell's support rules on a given order, and the candidates with an order tried first."""

from __future__ import annotations

import pytest

from p2p_core.artifacts import Candidate
from p2p_core.artifacts.sequence import AssemblySequence, AssemblyStep, Support
from p2p_core.bricks import Brick, BrickDesign
from p2p_core.chain_order import verified_first
from p2p_core.generation.constraints import Constraints
from p2p_core.sequencing import replay_sequence
from p2p_core.sequencing.cell_rules import cell_rule_problems
from p2p_plugins.gen_procedural import ProceduralGenerator
from p2p_plugins.seq_disassembly import DisassemblyParams, DisassemblySequencer
from p2p_plugins.stability_lp import PiqpStability

CELL = DisassemblyParams(time_budget_s=20, small_press=True, support_from_below_min_layer=7,
                         top_hold_min_distance_studs=16)
TOWER = BrickDesign(bricks=(Brick(h=2, w=4, x=0, y=0, z=0), Brick(h=2, w=4, x=0, y=1, z=1),
                            Brick(h=2, w=4, x=0, y=2, z=2)))


@pytest.fixture(scope="module")
def checker() -> PiqpStability:
    return PiqpStability()


@pytest.fixture(scope="module")
def table(checker: PiqpStability) -> Candidate:
    constraints = Constraints(stability=checker, sequencer=DisassemblySequencer(CELL))
    return ProceduralGenerator().generate("a small table", 0, constraints)


def test_the_generator_hands_over_an_order_that_replays(table: Candidate,
                                                         checker: PiqpStability) -> None:
    order = table.build_order
    assert order is not None and order.found
    assert sorted(order.order) == table.design.movable_indices
    assert replay_sequence(table.design, order, checker, tool_side_studs=3).ok
    assert "buildability_edits" in table.metrics


def test_without_a_sequencer_nothing_is_checked(checker: PiqpStability) -> None:
    candidate = ProceduralGenerator().generate("a small table", 0,
                                               Constraints(stability=checker))
    assert candidate.build_order is None


def test_the_sequencer_replays_a_given_order(table: Candidate, checker: PiqpStability) -> None:
    sequencer = DisassemblySequencer(CELL)
    replayed = sequencer.sequence(table.design, checker, 0, given=table.build_order)
    assert replayed.found and replayed.replayed
    assert replayed.order == table.build_order.order  # type: ignore[union-attr]


def test_a_broken_given_order_is_searched_again(checker: PiqpStability) -> None:
    sequencer = DisassemblySequencer(CELL)
    found = sequencer.sequence(TOWER, checker, 0)
    backwards = found.model_copy(update={"steps": found.steps[::-1],
                                         "order": found.order[::-1]})
    again = sequencer.sequence(TOWER, checker, 0, given=backwards)
    assert again.found and not again.replayed
    assert again.order == found.order


def _step(support: Support) -> AssemblyStep:
    return AssemblyStep(brick=0, skill="place_down", press_x=0, press_y=0, press_side="top",
                        margin=1.0, support=support)


def test_the_cell_rules_name_supports_the_arms_cannot_give() -> None:
    low_push = AssemblySequence(found=True, order=(0,), steps=(
        _step(Support(kind="bottom", x=0, y=0, z=3)),))
    near_hold = AssemblySequence(found=True, order=(0,), steps=(
        _step(Support(kind="top", x=2, y=0, z=3)),))
    far_hold = AssemblySequence(found=True, order=(0,), steps=(
        _step(Support(kind="top", x=17, y=0, z=3)),))
    assert "layer 3" in cell_rule_problems(TOWER, low_push, 7, 16)[0]
    assert "closer than the tools allow" in cell_rule_problems(TOWER, near_hold, 7, 16)[0]
    assert cell_rule_problems(TOWER, far_hold, 7, 16) == []
    assert cell_rule_problems(TOWER, low_push, 0, 0) == []


def test_the_quick_check_keeps_the_rules_and_shortens_the_search() -> None:
    quick = DisassemblySequencer(CELL).quick_check(5, place_up_min_layer=7)
    assert quick.params.time_budget_s == 5
    assert quick.params.give_up_after == 10
    assert quick.params.place_up_min_layer == 7
    assert quick.params.support_from_below_min_layer == 7
    assert quick.params.top_hold_min_distance_studs == 16


def _candidate(found: bool | None) -> Candidate:
    order = None if found is None else AssemblySequence(found=found)
    return Candidate(prompt="p", design=TOWER, generator="g", seed=0, build_order=order)


def test_candidates_with_an_order_go_first_in_rank_order() -> None:
    candidates = [_candidate(False), _candidate(None), _candidate(True), _candidate(True)]
    assert verified_first([0, 1, 3, 2], candidates) == [3, 2, 1, 0]
