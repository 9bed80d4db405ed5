"""The build-order check budget the heads of one generation stage share.

Each head checks its design's build order within its own budget (the generator's
``buildability_budget_s``). Eight heads on two cores then take four budgets one after the
other, although the chain nearly always builds the best-ranked head that has an order. So
once ``run.head_check_budget_s`` seconds of the stage have passed and some head has come
back with an order, a head that starts later makes its design without the check; while no
head has an order, every head checks, so a hard prompt loses nothing. The decision is taken
when a head starts (a worker process is free), never in the middle of a check.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable

from p2p_core.artifacts import Candidate

SKIPPED = ("build order not checked: the heads' check budget (run.head_check_budget_s) was "
           "spent and another head has an order")


class HeadCheckBudget:
    """``seconds`` of one generation stage (None: no limit), from its start."""

    def __init__(self, seconds: float | None, clock: Callable[[], float] = time.monotonic):
        self.seconds = seconds
        self.clock = clock
        self.started = clock()
        self.with_order = 0
        self._lock = threading.Lock()

    def may_check(self) -> bool:
        """Whether a head starting now checks its build order."""
        with self._lock:
            return (self.seconds is None or self.with_order == 0
                    or self.clock() - self.started < self.seconds)

    def record(self, candidate: Candidate) -> None:
        order = candidate.build_order
        if order is not None and order.found:
            with self._lock:
                self.with_order += 1


def noted_unchecked(candidate: Candidate) -> Candidate:
    """The candidate that says its build order was not checked, and why."""
    return candidate.model_copy(update={"warnings": (*candidate.warnings, SKIPPED)})
