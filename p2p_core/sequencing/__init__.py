"""Assembly reasoning: a physically executable order by disassembly search with action masks.

:func:`sequence_design` is the entry point (the ``disassembly`` sequencer plugin wraps it);
:func:`replay_sequence` independently re-checks a returned sequence step by step.
"""

from p2p_core.sequencing.plan import pillar_of, sequence_design
from p2p_core.sequencing.relations import ToolSide
from p2p_core.sequencing.replay import ReplayProblem, ReplayReport, replay_sequence
from p2p_core.sequencing.search import DisassemblySearch, SearchSettings

__all__ = [
    "DisassemblySearch",
    "ReplayProblem",
    "ReplayReport",
    "SearchSettings",
    "ToolSide",
    "pillar_of",
    "replay_sequence",
    "sequence_design",
]
