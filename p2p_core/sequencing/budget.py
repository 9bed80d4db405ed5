"""The search's time budget: a deadline from the start, checked before each costly step.

Every check of the budget reads :attr:`Budget.clock` (one place to say which seconds a
budget counts); the times a search reports are wall time, measured by the caller.
"""

from __future__ import annotations

import time
from collections.abc import Callable


class OutOfTime(Exception):
    """The time budget ran out (the search ends with what it knows)."""


class Budget:
    def __init__(self, seconds: float, clock: Callable[[], float] = time.perf_counter):
        self.seconds, self.clock = seconds, clock
        self.deadline = 0.0

    def start(self) -> None:
        self.deadline = self.clock() + self.seconds

    def expired(self) -> bool:
        return self.clock() > self.deadline

    def check(self) -> None:
        """Raise :class:`OutOfTime` once the deadline has passed."""
        if self.expired():
            raise OutOfTime
