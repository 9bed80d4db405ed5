"""The search's time budget: a deadline from the start, checked before each costly step.

Every check of the budget reads :attr:`Budget.clock`: the searching thread's CPU seconds
(:func:`p2p_core.search_clock.search_seconds`), so a search on a busy machine gets as much
work done as alone; the times a search reports are wall time, measured by the caller.
"""

from __future__ import annotations

from collections.abc import Callable

from p2p_core.search_clock import search_seconds


class OutOfTime(Exception):
    """The time budget ran out (the search ends with what it knows)."""


class Budget:
    def __init__(self, seconds: float, clock: Callable[[], float] = search_seconds):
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
