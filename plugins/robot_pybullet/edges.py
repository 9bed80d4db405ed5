"""Straight joint-space motions checked at samples no point of the arm moves more than the
world's resolution between. A few samples spread along the edge go first: most blocked
edges (RRT's extensions, the simplifier's shortcuts) fail there, before the full check
costs anything."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from p2p_core.motion.timing import displacement_bound, samples_needed
from p2p_core.protocols import Joints
from p2p_core.robotics.spatial import Array

COARSE_SAMPLES = 8  # samples of an edge checked before the rest (valid_motion)
ValidMany = Callable[[int, Array, bool], Array]  # (arm, qs, others) -> ok per row


class EdgeCheck:
    def __init__(self, valid_many: ValidMany, levers: list[Array], resolution_m: float):
        self.valid_many, self.levers, self.resolution_m = valid_many, levers, resolution_m

    def first_blocked(self, arm: int, q0: Joints, q1: Joints,
                      others: bool) -> tuple[bool, float]:
        """Whether the motion is free, and the path fraction of its first blocked sample
        (1.0 when free)."""
        s, samples = self.samples(arm, q0, q1)
        blocked, coarse = self._blocked_sample(arm, samples, others)
        if blocked is None:
            return True, 1.0
        if not coarse:  # every sample before it was checked and valid
            return False, float(s[blocked])
        # blocked among the coarse samples: the first blocked one may be any sample before
        unchecked = np.setdiff1d(np.arange(blocked), coarse_samples(len(samples) - 1))
        ok = self.valid_many(arm, samples[unchecked], others) if unchecked.size else \
            np.ones(0, dtype=bool)
        first = int(unchecked[np.argmin(ok)]) if not ok.all() else blocked
        return False, float(s[first])

    def free(self, arm: int, q0: Joints, q1: Joints, others: bool) -> bool:
        """Whether the motion is free, without locating its first blocked sample."""
        _, samples = self.samples(arm, q0, q1)
        return self._blocked_sample(arm, samples, others)[0] is None

    def samples(self, arm: int, q0: Joints, q1: Joints) -> tuple[Array, Array]:
        """Path fractions ``(K,)`` and configurations ``(K, n)`` of a straight motion, no
        point of the arm moving more than ``resolution_m`` between two of them."""
        start, end = np.asarray(q0, dtype=float), np.asarray(q1, dtype=float)
        length = float(displacement_bound(end - start, self.levers[arm]))
        s = np.linspace(0.0, 1.0, samples_needed(length, self.resolution_m) + 1)
        return s, start + s[:, None] * (end - start)

    def _blocked_sample(self, arm: int, samples: Array, others: bool) -> tuple[int | None, bool]:
        """A blocked sample (None when all are valid), and whether it was found among the
        coarse samples (else it is the first blocked one)."""
        coarse = coarse_samples(len(samples) - 1)
        ok = self.valid_many(arm, samples[coarse], others)
        if not ok.all():
            return int(coarse[np.argmin(ok)]), True
        rest = np.setdiff1d(np.arange(len(samples)), coarse)
        if rest.size == 0:
            return None, False
        ok_rest = self.valid_many(arm, samples[rest], others)
        return (None if ok_rest.all() else int(rest[np.argmin(ok_rest)])), False


def coarse_samples(count: int) -> Array:
    """Up to :data:`COARSE_SAMPLES` indices spread evenly over ``0..count``."""
    result: Array = np.unique(np.linspace(0, count, min(count + 1, COARSE_SAMPLES)).round()
                              ).astype(int)
    return result
