"""From a search result to the :class:`AssemblySequence` artifact."""

from __future__ import annotations

from p2p_core.artifacts.sequence import (
    AssemblySequence,
    AssemblyStep,
    PressFootprint,
    Support,
    UnplaceableBrick,
)
from p2p_core.artifacts.stability import SupportPillar
from p2p_core.bricks import BrickDesign
from p2p_core.protocols import StabilityChecker
from p2p_core.sequencing.search import DisassemblySearch, Move, SearchSettings


def sequence_design(
    design: BrickDesign,
    checker: StabilityChecker,
    seed: int = 0,
    settings: SearchSettings | None = None,
    *,
    sequencer: str = "disassembly",
) -> AssemblySequence:
    """An executable assembly order of ``design`` (fixed bricks stay), or why there is none."""
    result = DisassemblySearch(design, checker, seed, settings).run()
    return AssemblySequence(
        found=result.found,
        order=tuple(m.brick for m in result.moves),
        steps=tuple(step_of(m, design) for m in result.moves),
        unplaceable=tuple(UnplaceableBrick(brick=b, reason=r) for b, r in result.unplaceable),
        reason=result.reason,
        sequencer=sequencer,
        seed=seed,
        stability_evaluations=result.evaluations,
        stability_batches=result.batches,
        stability_solver=getattr(checker, "name", type(checker).__name__),
        states_expanded=result.states_expanded,
        backtracks=result.backtracks,
        timed_out=result.timed_out,
        time_s=result.time_s,
        press_options_time_s=result.options_time_s,
        press_options_evaluations=result.options_evaluations,
    )


def step_of(move: Move, design: BrickDesign) -> AssemblyStep:
    return AssemblyStep(
        brick=move.brick,
        skill=move.skill,
        press_x=move.press.x,
        press_y=move.press.y,
        press_side=move.press.side,
        press_h=move.press.h,
        press_w=move.press.w,
        support=support_of(move.support, design) if move.support is not None else None,
        margin=move.margin,
        proof="columns" if move.proof == "columns" else "lp",
        press_options=tuple(
            PressFootprint(x=p.x, y=p.y, h=p.h, w=p.w,
                           support=None if hold is None else support_of(hold, design))
            for p, hold in move.options),
    )


def support_of(pillar: SupportPillar, design: BrickDesign) -> Support:
    z = pillar.top_z - 1 if pillar.from_above else pillar.top_z + 1
    held = next((k for k, b in enumerate(design.bricks)
                 if b.z == z and b.x <= pillar.x < b.x + b.h and b.y <= pillar.y < b.y + b.w),
                None)
    return Support(kind="top" if pillar.from_above else "bottom", x=pillar.x, y=pillar.y,
                   z=z, brick=held)


def pillar_of(support: Support) -> SupportPillar:
    """The force-model support of an artifact's support (inverse of :func:`support_of`)."""
    if support.kind == "top":
        return SupportPillar(x=support.x, y=support.y, top_z=support.z + 1, from_above=True)
    return SupportPillar(x=support.x, y=support.y, top_z=support.z - 1)
