"""The clock that search budgets are counted on: this thread's CPU seconds.

A budget in wall seconds gives a different answer on a busy machine than on an idle one: a
batch running four items on two cores, or a generator's checks beside a benchmark, found
fewer orders than the same search run alone, because each search got a fraction of a core
for the same seconds. Counted in the searching thread's own CPU time, a search gets the same
work done whatever runs beside it, so its answer depends on the design, the seed and the
budget only. On an idle machine the two clocks agree. What a user waits for (a stage's
wall-time budget, reported times) stays on the wall clock.
"""

from __future__ import annotations

import time


def search_seconds() -> float:
    """Seconds of CPU this thread has used: compare two readings, never with wall time."""
    return time.thread_time()
