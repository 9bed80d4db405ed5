"""Make a design robot-buildable with as few edits as the sequencer lets us.

Ask the sequencer for an order. When there is none, edit around the bricks it names, one
round at a time, and ask again:

1. **retile** (first round only): lay the same voxels around those bricks out again with
   other bricks and seams. Kept only when it leaves fewer bricks unplaceable.
2. **prop**: fill the gaps under a press footprint of each named brick down to the plate with
   1x1 bricks, lowest brick first, so its press runs straight down.

The physics is never touched: every design is judged by the same sequencer (press, supports,
tool room) as any other. The loop ends when an order is found, when the rounds, the time or
the allowed share of changed bricks is spent, or when no edit applies, and reports each edit.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from p2p_core.artifacts.repair import EditKind, RepairEdit, RepairReport
from p2p_core.artifacts.sequence import AssemblySequence
from p2p_core.bricks import Brick, BrickDesign, Inventory
from p2p_core.generation.repair import REGION_MARGIN, region_around, retile_region
from p2p_core.repair.changes import change_between
from p2p_core.repair.props import props_for
from p2p_core.search_clock import search_seconds
from p2p_core.sequencing.search_reasons import HANGS  # a prop grounds a hanging brick

FindOrder = Callable[[BrickDesign], AssemblySequence]

# Reasons the sequencer gives for a brick that the edits can help with; the others ("not
# tried before the time budget ran out", "every order that places it fails") name every brick
# left in the deepest sub-structure and say nothing about where the trouble is.
_PRESS = "pressing it in breaks"
_FALLS = "without it the structure falls"


@dataclass(frozen=True)
class RepairSettings:
    rounds: int = 6
    time_budget_s: float = 60.0
    targets_per_round: int = 4
    max_share_changed: float = 0.25
    retile: bool = True
    props: bool = True


def targets_of(sequence: AssemblySequence) -> list[int]:
    """The bricks an edit should be made for: those whose press fails or that hang with
    nothing under them, else those whose removal breaks the structure."""
    press = [u.brick for u in sequence.unplaceable if u.reason.startswith((_PRESS, HANGS))]
    if press:
        return press
    return [u.brick for u in sequence.unplaceable if u.reason.startswith(_FALLS)]


def shape_of(design: BrickDesign) -> tuple[int, int, int]:
    bricks = design.bricks
    world = design.world
    extent = (max(b.x + b.h for b in bricks), max(b.y + b.w for b in bricks),
              max(b.z for b in bricks) + 1)
    if world is None:
        return extent
    return (max(world.x, extent[0]), max(world.y, extent[1]), max(world.z, extent[2]))


@dataclass(frozen=True)
class _Trial:
    """An edit made and judged: the bricks after it and the sequencer's answer for them."""

    kind: EditKind
    bricks: list[Brick]
    trial: AssemblySequence
    targets: list[int]
    note: str


def _better(retiled: _Trial | None, propped: _Trial | None) -> _Trial | None:
    """The edit to keep of a round's two: one with an order, else the one that leaves fewer
    bricks stuck; on a tie the re-tiling, which keeps the voxels."""
    if retiled is None or propped is None:
        return retiled or propped
    return propped if _rank(propped) < _rank(retiled) else retiled


def _rank(edit: _Trial) -> tuple[bool, int]:
    return not edit.trial.found, len(targets_of(edit.trial))


class _Repair:
    def __init__(self, design: BrickDesign, find_order: FindOrder, inventory: Inventory,
                 rng: np.random.Generator, settings: RepairSettings):
        self.original = design
        self.find_order = find_order
        self.inventory = inventory
        self.rng = rng
        self.settings = settings
        self.shape = shape_of(design)
        self.edits: list[RepairEdit] = []
        self.tried = 0  # edits made and judged, kept or not
        self.first: AssemblySequence | None = None  # the original design's own answer
        self.calls = 0
        self.deadline = search_seconds() + settings.time_budget_s

    def order(self, bricks: list[Brick]) -> AssemblySequence:
        self.calls += 1
        return self.find_order(self.original.with_bricks(bricks))

    def run(self) -> tuple[list[Brick], AssemblySequence, int]:
        bricks = list(self.original.bricks)
        sequence = self.first = self.order(bricks)
        rounds = 0
        while not sequence.found and rounds < self.settings.rounds:
            if search_seconds() > self.deadline:
                break
            targets = targets_of(sequence)
            if not targets:
                break
            rounds += 1
            edited = self.edit(bricks, sequence, targets, rounds)
            if edited is None:
                break
            bricks, sequence = edited
        return bricks, sequence, rounds

    def edit(self, bricks: list[Brick], sequence: AssemblySequence, targets: list[int],
             round_: int) -> tuple[list[Brick], AssemblySequence] | None:
        retiled = (self.retile(bricks, targets) if round_ == 1 and self.settings.retile
                   else None)
        propped = None
        if self.settings.props and not (retiled is not None and retiled.trial.found):
            propped = self.prop(bricks, targets)
        if propped is None and retiled is None and round_ > 1 and self.settings.retile:
            # no prop fits in the share: a wider region laid out afresh, keeping the voxels
            retiled = self.retile(bricks, targets, widen=round_ - 1)
        chosen = _better(retiled, propped)
        if chosen is None:
            return None
        self._record(chosen.kind, bricks, chosen.bricks, chosen.targets, chosen.note)
        return chosen.bricks, chosen.trial

    def retile(self, bricks: list[Brick], targets: list[int], widen: int = 0) -> _Trial | None:
        """The region around ``targets`` laid out afresh, when that is better: an order, or
        fewer (but some) bricks stuck."""
        region = region_around(bricks, targets, margin=REGION_MARGIN * (1 + widen),
                               layers=1 + widen)
        retiled, _ = retile_region(bricks, region, self.inventory, self.rng, self.shape)
        if not self._within_share(retiled):
            return None
        self.tried += 1
        trial = self.order(retiled)
        if not trial.found and not 0 < len(targets_of(trial)) < len(targets):
            return None  # no better: as many bricks stuck, or it broke the design
        return _Trial("retile", retiled, trial, targets,
                      f"re-tiled {len(region)} bricks around the unplaceable ones")

    def prop(self, bricks: list[Brick], targets: list[int]) -> _Trial | None:
        chosen = sorted(targets, key=lambda k: (bricks[k].z, k))[:self.settings.targets_per_round]
        if self.inventory.type_of(1, 1) is None:
            return None
        pairs = self.inventory.type_of(1, 2) is not None
        propped = list(bricks)
        used = []
        for target in chosen:  # lowest first, each only while the share allows it
            added = props_for(propped, target, self.shape, pairs)
            if added and self._within_share([*propped, *added]):
                propped.extend(added)
                used.append(target)
        if not used:
            return None
        self.tried += 1
        return _Trial("prop", propped, self.order(propped), used,
                      f"props under bricks {', '.join(map(str, used))}")

    def _within_share(self, bricks: list[Brick]) -> bool:
        change = change_between(self.original.bricks, bricks)
        return change.bricks_changed <= self.settings.max_share_changed * len(
            self.original.bricks)

    def _record(self, kind: EditKind, before: list[Brick], after: list[Brick],
                targets: list[int], note: str) -> None:
        change = change_between(before, after)
        self.edits.append(RepairEdit(
            kind=kind, targets=tuple(targets), bricks_removed=change.bricks_removed,
            bricks_added=change.bricks_added, voxels_added=change.voxels_added,
            voxels_removed=change.voxels_removed, note=note))


def repair_design(design: BrickDesign, find_order: FindOrder, inventory: Inventory,
                  seed: int = 0, settings: RepairSettings | None = None,
                  *, repairer: str = "retile") -> RepairReport:
    """The design made buildable by the fewest edits this loop finds, or why it could not be.

    When no edit helps, the report carries the original design and the sequencer's reasons.
    """
    started = time.perf_counter()
    settings = settings or RepairSettings()
    if not design.bricks:
        raise ValueError("repair needs a design with at least one brick")
    job = _Repair(design, find_order, inventory, np.random.default_rng(seed), settings)
    bricks, sequence, rounds = job.run()
    reason = "" if sequence.found else _why_not(sequence, job.tried, rounds, settings)
    if not sequence.found and job.first is not None:
        # the original is what the report gives back: its own answer, its own indices
        bricks, sequence = list(design.bricks), job.first
    change = change_between(design.bricks, bricks)
    repaired = design.with_bricks(bricks)
    return RepairReport(
        buildable=sequence.found, repaired=sequence.found and bool(job.edits),
        design=repaired, sequence=sequence, edits=tuple(job.edits) if sequence.found else (),
        original_bricks=len(design.bricks), bricks_changed=change.bricks_changed,
        share_changed=change.bricks_changed / len(design.bricks),
        voxels_added=change.voxels_added, voxels_removed=change.voxels_removed,
        reason=reason,
        unplaceable=sequence.unplaceable, rounds=rounds, sequencer_calls=job.calls,
        repairer=repairer, seed=seed, time_s=time.perf_counter() - started,
    )


def _why_not(sequence: AssemblySequence, tried: int, rounds: int,
             settings: RepairSettings) -> str:
    if not tried:
        return (f"no edit applies within {settings.max_share_changed:.0%} of the bricks: "
                f"{sequence.reason}")
    return (f"no order after {rounds} rounds ({tried} edits judged, within "
            f"{settings.max_share_changed:.0%} of the bricks): {sequence.reason}")
