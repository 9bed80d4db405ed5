"""Constraints and fake stability checkers for the brickgpt tests."""

from __future__ import annotations

from dataclasses import dataclass, field

from p2p_core.artifacts import StabilityReport
from p2p_core.artifacts.stability import BrickFailure, StabilityRequest
from p2p_core.bricks import DEFAULT_INVENTORY, BrickDesign, Inventory, WorldSize
from p2p_core.protocols import Sequencer, StabilityChecker


class AlwaysStable:
    name = "always-stable"

    def __init__(self) -> None:
        self.calls = 0

    def check(
        self, design: BrickDesign, request: StabilityRequest | None = None
    ) -> StabilityReport:
        self.calls += 1
        n = len(design.bricks)
        return StabilityReport(stable=True, scores=(1.0,) * n, solver=self.name, solve_time_s=0.0)


class FailAboveLayer:
    """Marks the first brick (in design order) above ``layer`` as failing."""

    name = "fail-above-layer"

    def __init__(self, layer: int = 5) -> None:
        self.layer = layer
        self.checked: list[int] = []  # design sizes, one per call

    def check(
        self, design: BrickDesign, request: StabilityRequest | None = None
    ) -> StabilityReport:
        self.checked.append(len(design.bricks))
        failing = [i for i, b in enumerate(design.bricks) if b.z > self.layer][:1]
        return StabilityReport(
            stable=not failing,
            scores=tuple(0.0 if i in failing else 1.0 for i in range(len(design.bricks))),
            failing=tuple(failing),
            failures=tuple(BrickFailure(brick=i, reason="no_equilibrium") for i in failing),
            solver=self.name,
            solve_time_s=0.0,
        )


@dataclass(frozen=True)
class Constraints:
    """A GenerationConstraints (p2p_core.protocols) for tests."""

    inventory: Inventory = DEFAULT_INVENTORY
    world: WorldSize = field(default_factory=WorldSize)
    stability: StabilityChecker = field(default_factory=AlwaysStable)
    sequencer: Sequencer | None = None
