"""The knobs of the disassembly search (:class:`SearchSettings`)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

from p2p_core.sequencing.relations import ToolSide


@dataclass(frozen=True)
class SearchSettings:
    time_budget_s: float = 60.0
    batch_size: int = 1
    max_batch_size: int = 16
    support_candidates: int = 1
    max_supports: int = 32
    press_mass_kg: float = 2.2
    place_up_clearance_layers: int = 1
    support_from_below_min_layer: int = 0
    top_hold_min_distance_studs: float = 0.0
    place_up_min_layer: int = 0
    # False: no step is proven by the column argument, every structure and press goes to
    # the force model whole (the benchmark's baseline).
    column_argument: bool = True
    # Stop when a brick never placed has failed its press (even with supports) in this many
    # sub-structures; 0 = search until the time budget.
    give_up_after: int = 40
    # Also press with a 1x1 footprint (the full press mass on one stud) where no 1x2 press
    # rests on the brick at both studs. Off by default: the reference model is the 1x2.
    small_press: bool = False
    # The press tool's reach beside the brick (0 studs: no wider than the brick).
    tool_side: ToolSide = field(default_factory=ToolSide)
    # Press options of unsupported place-down steps (footprints the allocation may press at
    # instead, to grasp the brick from another side): "solid", those over solid columns
    # (free, found with the column proof); "checked", also, once an order is found, one
    # footprint per side of the brick not yet served, checked in the force model (one batch).
    press_options: Literal["solid", "checked"] = "checked"
