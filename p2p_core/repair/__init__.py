"""Repair: minimal edits (re-tiling, props) that make a design robot-buildable.

:func:`repair_design` is the entry point; the sequencer is injected as a function from a
design to its :class:`~p2p_core.artifacts.sequence.AssemblySequence`.
"""

from p2p_core.repair.changes import Change, change_between
from p2p_core.repair.props import prop_cells, props_for
from p2p_core.repair.search import FindOrder, RepairSettings, repair_design, targets_of

__all__ = [
    "Change",
    "FindOrder",
    "RepairSettings",
    "change_between",
    "prop_cells",
    "props_for",
    "repair_design",
    "targets_of",
]
