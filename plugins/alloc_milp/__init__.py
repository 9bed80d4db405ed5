"""``p2p.allocators`` plugin ``milp``: task allocation as a MILP on scipy's HiGHS.

Which arm picks, places, supports and hands over each step of an assembly sequence, in the
run's workcell, handed to :meth:`MilpAllocator.allocate` as ``workcell=`` (the config's
``workcell:`` section, :mod:`p2p_core.robotics.run_workcell`); called without one it reads
its own (``params.cell``, deprecated, else the default cell shipped with p2p). All the model
lives in :mod:`p2p_core.robotics.allocation`; this class only maps params onto it.
"""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field

from p2p_core.artifacts import AssemblySequence, TaskPlan
from p2p_core.artifacts.taskplan import AvoidedChoice
from p2p_core.bricks import BrickDesign
from p2p_core.robotics.allocation import AllocationOptions, allocate
from p2p_core.robotics.allocation.choices import Penalties
from p2p_core.robotics.allocation.milp import Weights
from p2p_core.robotics.allocation.tables import ChainMemo
from p2p_core.robotics.cell import Workcell
from p2p_core.robotics.cell_files import resolve_cell
from p2p_core.robotics.ik import IKOptions
from p2p_core.robotics.run_workcell import check_same_cell


class MilpParams(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")

    cell: str | None = Field(
        default=None,
        description="deprecated: set the run's workcell.cell instead; used only when no "
        "workcell is handed to allocate (a cell YAML path, or a shipped cell's name)",
    )
    time_limit_s: float = Field(default=10.0, gt=0, description="HiGHS time limit")
    balance_window: int = Field(default=2, ge=1, description="steps per load-balance window")
    balance_weight: float = Field(default=20.0, ge=0, description="rad per unit of imbalance "
                                  "in a window")
    total_balance_weight: float = Field(default=0.0, ge=0, description="rad per unit of "
                                        "imbalance over the whole plan")
    balance_formulation: Literal["pairs", "windows"] = Field(
        default="pairs", description="the MILP's load-balance terms as flows over pairs of "
        "consecutive steps' states (tight), or as zmax/zmin per window (APEX-MR's, weak)")
    handoff_weight: float = Field(default=10.0, ge=0, description="rad per pair of "
                                  "consecutive steps where the arm picking the second brick "
                                  "places or supports the first (it cannot pick ahead)")
    cost_balance_weight: float = Field(default=0.1, ge=0, description="per rad of "
                                       "difference between the arms' summed choice costs "
                                       "(their joint travel) over the whole plan")
    handover_penalty: float = Field(default=2.0, ge=0, description="rad added per handover")
    relay_penalty: float = Field(default=4.0, ge=0, description="rad added per relay")
    approach_penalty: float = Field(default=30.0, ge=0, description="rad added to a place-up "
                                    "or support-bottom whose approach box meets a brick "
                                    "already on the plate")
    joint_weights: tuple[float, ...] | None = Field(
        default=None, description="weight of each joint in the L1 joint distance")
    prune_grasps: bool = Field(default=True, description="keep only the cheapest grasp of "
                               "each (arm, step, supply brick): exact")
    match_press: bool = Field(default=True, description="place with the grasps over the "
                              "sequence's press footprint")
    plate_offset_studs: tuple[int, int] | None = Field(
        default=None, description="where design stud (0, 0) goes; default: centred, then "
        "moved where more steps are reachable")
    search_placement: bool = Field(default=True, description="move the design on the plate "
                                   "when steps are unreachable at the centre")
    spares_per_type: int | None = Field(default=None, ge=0,
                                        description="override the cell's spare supply bricks")
    supply_mode: Literal["auto", "single", "stations"] | None = Field(
        default=None, description="single bricks, restocked stations, or auto (single bricks "
        "when they fit, else stations); default: the cell's")
    ik_seeds: int = Field(default=8, ge=1, description="IK seeds (the first is the reference)")
    ik_seed: int = Field(default=0, ge=0, description="random seed of the IK seed set")


class MilpAllocator:
    """Implements :class:`p2p_core.protocols.Allocator`."""

    name = "milp"
    Params = MilpParams

    def __init__(self, params: MilpParams | None = None):
        self.params = params or MilpParams()
        self._own_cell: Workcell | None = None
        # (the cell handed in, it with this allocator's IK options): asked again per call
        self._given: tuple[Workcell, Workcell] | None = None
        # this allocator's cell's solved chains: a re-allocation asks for the same ones
        self._chains = ChainMemo()

    @property
    def ik(self) -> IKOptions:
        return IKOptions(n_seeds=self.params.ik_seeds, seed=self.params.ik_seed)

    @property
    def cell(self) -> Workcell:
        """The cell this allocator reads itself, where none is handed in."""
        if self._own_cell is None:
            self._own_cell = Workcell.load(resolve_cell(self.params.cell), ik=self.ik)
        return self._own_cell

    def cell_for(self, workcell: Workcell | None) -> Workcell:
        """The cell to allocate in: the one handed in (with this allocator's IK options),
        else its own; ``params.cell`` naming another cell than the one handed in is an
        error, not a silent choice."""
        if workcell is None:
            return self.cell
        if self._given is None or self._given[0] is not workcell:
            check_same_cell("allocator milp", self.params.cell, workcell)
            self._given = (workcell, workcell.with_ik(self.ik))
            self._chains = ChainMemo()  # solved chains belong to one cell
        return self._given[1]

    def options(self, avoid: tuple[AvoidedChoice, ...] = ()) -> AllocationOptions:
        p = self.params
        return AllocationOptions(
            joint_weights=p.joint_weights,
            weights=Weights(p.balance_window, p.balance_weight, p.total_balance_weight,
                            p.balance_formulation, p.handoff_weight, p.cost_balance_weight),
            penalties=Penalties(p.handover_penalty, p.relay_penalty, p.approach_penalty),
            time_limit_s=p.time_limit_s,
            prune_grasps=p.prune_grasps,
            match_press=p.match_press,
            plate_offset=p.plate_offset_studs,
            search_placement=p.search_placement,
            spares_per_type=p.spares_per_type,
            supply_mode=p.supply_mode,
            allocator=self.name,
            avoid=avoid,
            chain_memo=self._chains,
        )

    def allocate(self, design: BrickDesign, sequence: AssemblySequence,
                 avoid: tuple[AvoidedChoice, ...] = (), *,
                 workcell: Workcell | None = None) -> TaskPlan:
        """The task plan in ``workcell`` (the run's), else in this allocator's own cell."""
        return allocate(design, sequence, self.cell_for(workcell), self.options(avoid))


__all__ = ["MilpAllocator", "MilpParams"]
