"""Bricks that hang below the lowest place-up layer are proven unplaceable at once."""

from __future__ import annotations

from hypothesis import HealthCheck, given, settings
from seq_fakes import FakeLeverStability

from p2p_core.bricks import Brick, BrickDesign
from p2p_core.repair.search import targets_of
from p2p_core.sequencing import SearchSettings, sequence_design

from strategies import stacked_designs

# A table: two 2x2 legs three layers high and a 2x8 top on them, plus a 2x2 hung under
# the top's middle (layer 2, nothing under it): only the top holds it, from above.
TABLE = BrickDesign(bricks=(
    *(Brick(h=2, w=2, x=0, y=0, z=z) for z in range(3)),
    *(Brick(h=2, w=2, x=0, y=6, z=z) for z in range(3)),
    Brick(h=2, w=8, x=0, y=0, z=3),
    Brick(h=2, w=2, x=0, y=3, z=2),
))
HUNG = 7


def test_a_brick_hung_under_a_table_top_below_the_place_up_layer_is_named_at_once() -> None:
    sequence = sequence_design(TABLE, FakeLeverStability(), seed=0,
                               settings=SearchSettings(place_up_min_layer=7))
    assert not sequence.found and not sequence.timed_out
    assert [u.brick for u in sequence.unplaceable] == [HUNG]
    assert sequence.unplaceable[0].reason.startswith("hangs:")
    assert "under layer 7" in sequence.unplaceable[0].reason
    assert sequence.stability_evaluations == 0  # a proof from geometry, no search
    assert targets_of(sequence) == [HUNG]  # and repair knows where to prop


def test_where_tools_press_up_at_that_layer_the_hung_brick_goes_in_from_below() -> None:
    sequence = sequence_design(TABLE, FakeLeverStability(), seed=0,
                               settings=SearchSettings(place_up_min_layer=2))
    assert sequence.found
    assert sequence.steps[sequence.order.index(HUNG)].skill == "place_up"


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(stacked_designs(max_bricks=8))
def test_no_order_is_ever_found_for_a_design_with_a_hanging_brick(d: BrickDesign) -> None:
    # The proof is sound: where it names a brick under a layer-3 rule, an order found with
    # place-up allowed from layer 0 always presses some brick under layer 3 up from below.
    named = sequence_design(d, FakeLeverStability(), seed=0,
                            settings=SearchSettings(place_up_min_layer=3, time_budget_s=20))
    if not any(u.reason.startswith("hangs:") for u in named.unplaceable):
        return
    assert not named.found
    free = sequence_design(d, FakeLeverStability(), seed=0,
                           settings=SearchSettings(place_up_min_layer=0, time_budget_s=20))
    if free.found:
        assert any(step.skill == "place_up" and d.bricks[step.brick].z < 3
                   for step in free.steps)
