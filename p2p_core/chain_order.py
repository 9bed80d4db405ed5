"""Which candidates go through the robot chain first: those with a verified build order."""

from __future__ import annotations

from collections.abc import Sequence

from p2p_core.artifacts.candidate import Candidate


def order_rank(candidate: Candidate) -> int:
    """0: its generator found an executable build order; 1: not checked; 2: checked, none."""
    if candidate.build_order is None:
        return 1
    return 0 if candidate.build_order.found else 2


def verified_first(ranked: Sequence[int], candidates: Sequence[Candidate]) -> list[int]:
    """``ranked`` (best first) with the candidates that carry a found build order first,
    then the unchecked ones, then those whose generator found none; the ranking decides
    within each group."""
    return sorted(ranked, key=lambda index: order_rank(candidates[index]))
