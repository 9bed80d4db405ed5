"""Repair: props, changes, the edit loop, and the typed answer when nothing helps."""

from __future__ import annotations

import pytest
from hypothesis import given, settings

from p2p_core.bricks import DEFAULT_INVENTORY, Brick, BrickDesign
from p2p_core.generation.repair import owner_grid
from p2p_core.repair import RepairSettings, change_between, prop_cells, props_for, repair_design
from p2p_core.repair.props import press_footprints
from p2p_core.repair.search import shape_of
from p2p_core.sequencing import SearchSettings, ToolSide, replay_sequence, sequence_design
from p2p_plugins.stability_lp import PiqpStability

from strategies import stacked_designs

# The GP4 cell's rules, as configs/default.yaml sets them for the sequencer.
CELL = SearchSettings(time_budget_s=5, small_press=True, support_from_below_min_layer=7,
                      top_hold_min_distance_studs=16, tool_side=ToolSide(3, 2))

# A 2x2 on the tip of a 2x6 that overhangs its tower by four studs: pressing it in breaks the
# cantilever, and no arm can push up under layer 3.
CANTILEVER = BrickDesign(bricks=(
    Brick(h=2, w=2, x=0, y=0, z=0), Brick(h=2, w=2, x=0, y=0, z=1),
    Brick(h=2, w=6, x=0, y=0, z=2), Brick(h=2, w=2, x=0, y=4, z=3),
), source="test", license="CC0-1.0")


@pytest.fixture(scope="module")
def checker() -> PiqpStability:
    return PiqpStability()


def _cell_order(checker: PiqpStability):  # type: ignore[no-untyped-def]
    return lambda design: sequence_design(design, checker, 0, CELL)


def test_the_cantilever_has_no_order_in_the_cell(checker: PiqpStability) -> None:
    sequence = sequence_design(CANTILEVER, checker, 0, CELL)
    assert not sequence.found
    assert [u.brick for u in sequence.unplaceable] == [3]


def test_a_prop_under_the_tip_makes_it_buildable(checker: PiqpStability) -> None:
    report = repair_design(CANTILEVER, _cell_order(checker), DEFAULT_INVENTORY, 0,
                           RepairSettings(max_share_changed=0.6))
    assert report.buildable and report.repaired
    assert [e.kind for e in report.edits] == ["prop"]
    added = report.design.bricks[len(CANTILEVER.bricks):]
    assert report.design.bricks[:4] == CANTILEVER.bricks  # the original bricks stay
    assert {b.z for b in added} == {0, 1} and all(b.y >= 4 for b in added)
    assert report.voxels_added == 4 and report.voxels_removed == 0
    assert report.design.source == "test" and report.design.license == "CC0-1.0"
    assert report.sequence is not None
    assert replay_sequence(report.design, report.sequence, checker, press_mass_kg=2.2,
                           tool_side_studs=3).ok


def test_too_large_an_edit_is_refused_with_the_reason(checker: PiqpStability) -> None:
    report = repair_design(CANTILEVER, _cell_order(checker), DEFAULT_INVENTORY, 0,
                           RepairSettings(max_share_changed=0.25))
    assert not report.buildable and not report.repaired and report.edits == ()
    assert report.design == CANTILEVER
    assert "25%" in report.reason
    assert [u.brick for u in report.unplaceable] == [3]  # the original's own indices


def test_a_buildable_design_is_left_alone(checker: PiqpStability) -> None:
    tower = BrickDesign(bricks=tuple(Brick(h=2, w=4, x=0, y=0, z=z) for z in range(4)))
    report = repair_design(tower, _cell_order(checker), DEFAULT_INVENTORY, 0)
    assert report.buildable and not report.repaired
    assert report.edits == () and report.design == tower and report.sequencer_calls == 1


def test_props_only_off_gives_a_typed_no(checker: PiqpStability) -> None:
    report = repair_design(CANTILEVER, _cell_order(checker), DEFAULT_INVENTORY, 0,
                           RepairSettings(props=False, retile=False))
    assert not report.buildable
    assert report.reason.startswith("no edit applies")


def test_an_empty_design_is_refused() -> None:
    with pytest.raises(ValueError, match="at least one brick"):
        repair_design(BrickDesign(bricks=()), lambda d: None, DEFAULT_INVENTORY)  # type: ignore[arg-type,return-value]


@settings(max_examples=60, deadline=None)
@given(stacked_designs(max_bricks=8))
def test_props_fill_one_footprint_down_to_the_plate(design: BrickDesign) -> None:
    bricks = list(design.bricks)
    shape = shape_of(design)
    for index, brick in enumerate(bricks):
        props = props_for(bricks, index, shape)
        cells = prop_cells(bricks, index, shape)
        assert sum(p.h * p.w for p in props) == len(cells)
        if not cells:
            continue
        owner = owner_grid(bricks + props, shape)
        # no prop overlaps a brick, and some footprint now stands on solid columns
        assert len({c for p in props for c in p.cells()}) == len(cells)
        assert not {c for p in props for c in p.cells()} & {c for b in bricks for c in b.cells()}
        assert any(all(owner[i, j, k] >= 0 for i, j in fp for k in range(brick.z))
                   for fp in press_footprints(brick))


@settings(max_examples=60, deadline=None)
@given(stacked_designs(max_bricks=8))
def test_change_counts_are_exact(design: BrickDesign) -> None:
    same = change_between(design.bricks, design.bricks[::-1])
    assert (same.bricks_changed, same.voxels_added, same.voxels_removed) == (0, 0, 0)
    top = max(b.z for b in design.bricks) + 1
    extra = Brick(h=1, w=1, x=0, y=0, z=top)
    grown = change_between(design.bricks, (*design.bricks[1:], extra))
    assert grown.bricks_added == 1 and grown.bricks_removed == 1
    assert grown.voxels_added == 1
    assert grown.voxels_removed == design.bricks[0].h * design.bricks[0].w


def test_props_for_part_of_the_targets_are_made_when_all_would_be_too_many(
        checker: PiqpStability) -> None:
    # nelegolizer's tower: its two top bricks bridge a gap whose columns are hollow for three
    # layers; props under both (6 bricks) exceed a quarter of 22 bricks, props under the first
    # (3) do not, and with them the second one's press holds too.
    from p2p_core.formats import load_design

    from p2p_test_support import structure_path

    tower = load_design(structure_path("nelegolizer_tower")).design
    rules = SearchSettings(**{**CELL.__dict__, "place_up_min_layer": 7})
    report = repair_design(tower, lambda d: sequence_design(d, checker, 0, rules),
                           DEFAULT_INVENTORY, 0, RepairSettings(max_share_changed=0.25))
    assert report.buildable and report.repaired
    assert [e.kind for e in report.edits] == ["prop"]
    assert report.bricks_changed == 3 and report.share_changed <= 0.25
    assert report.design.bricks[:len(tower.bricks)] == tower.bricks


def test_a_round_keeps_the_props_when_they_leave_fewer_bricks_stuck_than_the_retile() -> None:
    # A scripted sequencer: the design as given has two hanging bricks, any other layout of
    # the same voxels one, and a design with props an order. The first round judges both
    # edits and keeps the props (fewer stuck: none), so the report has one edit, not a
    # re-tiling that a prop round then had to follow.
    from p2p_core.artifacts.sequence import AssemblySequence, UnplaceableBrick

    design = BrickDesign(bricks=(
        Brick(h=2, w=6, x=0, y=0, z=0), Brick(h=2, w=6, x=0, y=0, z=1),
        Brick(h=1, w=1, x=0, y=0, z=3), Brick(h=1, w=1, x=1, y=5, z=3)))
    voxels = sum(b.h * b.w for b in design.bricks)

    def scripted(candidate: BrickDesign) -> AssemblySequence:
        if sum(b.h * b.w for b in candidate.bricks) > voxels:
            return AssemblySequence(found=True)
        stuck = (2, 3) if candidate.bricks == design.bricks else (2,)
        return AssemblySequence(found=False, reason="some bricks can be placed in no order",
                                unplaceable=tuple(UnplaceableBrick(brick=k, reason="hangs: x")
                                                  for k in stuck))

    report = repair_design(design, scripted, DEFAULT_INVENTORY, 0,
                           RepairSettings(max_share_changed=1.0))
    assert report.buildable and [e.kind for e in report.edits] == ["prop"]
    assert report.sequencer_calls == 3  # the original, the retile, the props
