"""The order a booklet follows: the run's sequence, the sequencer (through Stages), or the
bottom-up layer order with a note that says why."""

from __future__ import annotations

from dataclasses import dataclass

from p2p_core import registry
from p2p_core.artifacts import AssemblySequence
from p2p_core.artifacts.sequence import AssemblyStep
from p2p_core.bricks import BrickDesign
from p2p_core.config import P2PConfig
from p2p_core.instructions import OrderSource, bottom_up_order
from p2p_flows.stages import Stages

UNCHECKED = ("bricks are in bottom-up layer order, not checked for physics: hold overhangs "
             "and hanging bricks while you build")


@dataclass(frozen=True)
class PlannedOrder:
    order: tuple[int, ...]
    steps: tuple[AssemblyStep, ...] | None
    source: OrderSource
    note: str


def no_sequencer(config: P2PConfig) -> str | None:
    """Why no sequencer can order the booklet (None: the configured one can): the config
    sets it to null (skipped, as everywhere), or no sequencer plugin can load at all."""
    if config.sequencer is None:
        return "the config sets sequencer to null"
    if not registry.installed("sequencer", allow=config.plugins.allow,
                              deny=config.plugins.deny):
        return "no sequencer plugin is installed"
    return None


def from_sequence(sequence: AssemblySequence, where: str) -> PlannedOrder:
    return PlannedOrder(
        order=sequence.order, steps=sequence.steps, source="sequencer",
        note=f"the assembly order of the {sequence.sequencer or 'configured'} sequencer "
             f"({where}), checked for stability at every step",
    )


def bottom_up(design: BrickDesign, why: str) -> PlannedOrder:
    return PlannedOrder(order=tuple(bottom_up_order(design)), steps=None, source="bottom_up",
                        note=f"{why}; {UNCHECKED}")


def plan_order(
    design: BrickDesign,
    config: P2PConfig,
    *,
    known: AssemblySequence | None = None,
    use_sequencer: bool = True,
) -> PlannedOrder:
    """The run's own sequence when it found one; else the sequencer; else bottom-up."""
    if known is not None:
        if known.found:
            return from_sequence(known, "from the run")
        return bottom_up(design, f"the run's {known.sequencer or ''} sequencer found no order "
                                 f"({known.reason or 'no reason given'})")
    if not use_sequencer:
        return bottom_up(design, "no sequencer was asked for")
    why = no_sequencer(config)
    if why is not None:
        return bottom_up(design, why)
    sequence = Stages(config, needed_by="a booklet's order").sequence(design)
    if not sequence.found:
        return bottom_up(design, f"the {sequence.sequencer} sequencer found no order "
                                 f"({sequence.reason or 'no reason given'})")
    return from_sequence(sequence, "computed for this booklet")
