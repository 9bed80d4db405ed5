"""The voxel generators' check: legs closer together when the first layout gets no order,
and the layouts laid out in turn until one gets an order."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from p2p_core.artifacts import AssemblySequence
from p2p_core.artifacts.sequence import UnplaceableBrick
from p2p_core.bricks import BrickDesign, WorldSize
from p2p_core.generation.build import RepairBudget, build_design
from p2p_core.generation.constraints import Constraints
from p2p_core.protocols import StabilityChecker
from p2p_core.repair.buildability import (
    LayoutBuildabilityParams,
    first_buildable_layout,
    legs_under_low_spans,
)
from p2p_core.testing.fakes import GroundedStability

WORLD = WorldSize(x=20, y=12, z=10)


def _bench() -> np.ndarray:
    grid = np.zeros((20, 12, 10), bool)
    for x in (0, 15):
        for y in (0, 3):
            grid[x, y, :3] = True
    grid[:16, :4, 3:5] = True
    return grid


@dataclass
class NeedsManyLegs:
    """Finds an order only for a design standing on more than ``cells`` plate cells."""

    cells: int
    name: str = "needs-many-legs"

    def sequence(self, design: BrickDesign, stability: StabilityChecker,
                 seed: int) -> AssemblySequence:
        on_plate = sum(b.h * b.w for b in design.bricks if b.z == 0)
        if on_plate > self.cells:
            return AssemblySequence(found=True, order=tuple(range(len(design.bricks))))
        return AssemblySequence(found=False, reason="no order", unplaceable=(
            UnplaceableBrick(brick=0, reason="not tried before the time budget ran out"),))


def test_closer_legs_come_second_and_only_when_they_add_legs() -> None:
    constraints = Constraints(stability=GroundedStability(), sequencer=NeedsManyLegs(0))
    variants = legs_under_low_spans(_bench(), LayoutBuildabilityParams(), constraints)
    assert len(variants) == 2
    (first, first_legs), (closer, closer_legs) = variants
    assert 0 < first_legs < closer_legs
    assert (first & _bench()).sum() == (closer & _bench()).sum() == _bench().sum()
    off = LayoutBuildabilityParams(closer_legs=False)
    assert len(legs_under_low_spans(_bench(), off, constraints)) == 1
    unchecked = Constraints(stability=GroundedStability())
    assert legs_under_low_spans(_bench(), LayoutBuildabilityParams(), unchecked)[0][1] == 0


def test_the_layouts_go_on_to_the_closer_legs_when_the_first_gets_no_order() -> None:
    params = LayoutBuildabilityParams(buildability_rounds=1)
    base = Constraints(stability=GroundedStability(), world=WORLD)
    variants = legs_under_low_spans(_bench(), params, Constraints(
        stability=GroundedStability(), sequencer=NeedsManyLegs(0)))
    wanted = int(variants[0][0][:, :, 0].sum())  # more plate cells than the first legs give
    constraints = Constraints(stability=GroundedStability(), world=WORLD,
                              sequencer=NeedsManyLegs(wanted))

    def build(grid, layout_seed, meta):  # type: ignore[no-untyped-def]
        return build_design(grid, base, np.random.default_rng(layout_seed),
                            budget=RepairBudget(2, 2, 1), meta=meta)

    result, repair, which = first_buildable_layout(
        build, [g for g, _ in variants], np.random.SeedSequence(0), 3, params, constraints,
        0, float("inf"), "test", {})
    assert which == 1 and repair is not None and repair.buildable
    assert result.design.meta["buildability_layouts_tried"] == 2
    assert result.design.meta["last_layout_failure"].startswith("layout 1:")
