"""What the LP plugins share: params, and check/check_many on top of the core's model."""

from __future__ import annotations

from collections.abc import Sequence
from typing import ClassVar

from pydantic import BaseModel, ConfigDict, Field

from p2p_core.artifacts.stability import StabilityReport, StabilityRequest, StabilityVariant
from p2p_core.bricks import DEFAULT_INVENTORY, BrickDesign, Inventory
from p2p_core.physics import PhysicsConstants, check_variants
from p2p_core.physics.lp import LinearProgram, LPSolution


class LpParams(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")

    constants: PhysicsConstants = PhysicsConstants()
    inventory: Inventory | None = Field(default=None, description="masses; None = default")
    accuracy: float = Field(
        default=1e-6, gt=0,
        description="largest constraint violation (N, N·m) of a solution still trusted")
    solve_disconnected: bool = Field(
        default=True,
        description="check(): solve the linked part even when some brick is not linked to "
                    "the ground, so every linked brick gets a real score")
    batch_solve_disconnected: bool = Field(
        default=False,
        description="check_many(): same, for batches (off: such variants are answered from "
                    "the graph alone, status 'skipped')")


class LpStability:
    """Base of the LP plugins; subclasses set ``name``, ``Params`` and :meth:`solve`."""

    name: ClassVar[str] = ""
    Params: ClassVar[type[LpParams]] = LpParams

    def __init__(self, params: LpParams | None = None):
        self.params = params or self.Params()

    @property
    def inventory(self) -> Inventory:
        return self.params.inventory or DEFAULT_INVENTORY

    @property
    def solver_label(self) -> str:
        """What the reports' ``solver`` field says (the plugin's name unless it has several
        backends)."""
        return self.name

    def solve(self, lp: LinearProgram) -> LPSolution:
        raise NotImplementedError

    def check(self, design: BrickDesign, request: StabilityRequest | None = None
              ) -> StabilityReport:
        variant = StabilityVariant(request=request or StabilityRequest())
        return self._run(design, [variant], self.params.solve_disconnected)[0]

    def check_many(self, design: BrickDesign, variants: Sequence[StabilityVariant]
                   ) -> list[StabilityReport]:
        """Every variant from one model build (see ``StabilityChecker`` in p2p_core)."""
        return self._run(design, variants, self.params.batch_solve_disconnected)

    def _run(self, design: BrickDesign, variants: Sequence[StabilityVariant],
             solve_disconnected: bool) -> list[StabilityReport]:
        return check_variants(
            design, variants, self.solve, solver=self.solver_label,
            constants=self.params.constants, inventory=self.inventory,
            accuracy=self.params.accuracy, solve_disconnected=solve_disconnected)
