"""Station restock times kept after a plan's timing changed on an arm's own chain.

A station's slot is refilled by an operator within ``restock_s`` of the pick that emptied
it, and the planner's wait before the next pick of that slot counts on the picking arm's own
time (one arm picks each station): a schedule of the graph can only stretch that time, never
shorten it. A change that shortens a segment between the two picks (a skipped home, a
shortcut) can: a skipped home's arm then waits the difference where it stood still; a
shortcut that would shorten it is not taken.
"""

from __future__ import annotations

from collections.abc import Iterator

from p2p_core.artifacts.motion import MotionSegment
from p2p_core.artifacts.taskplan import TaskPlan
from p2p_core.tpg.moves import resting_segment, segment_end

ROUNDING_S = 1e-6  # the schedule rounds times to the microsecond


def restock_times(task_plan: TaskPlan) -> dict[str, float]:
    """Per station slot (``supply:N``, as scene events name it), the operator's time."""
    return {f"supply:{s.id}": s.restock_s for s in task_plan.supply if s.station}


def keeps_restock_times(segments: list[MotionSegment], restock_s: dict[str, float]) -> bool:
    """Whether every pick of a station slot comes the operator's time after its refill, on
    the picking arm's own time (to the microsecond)."""
    return all(short <= ROUNDING_S for _, short in _gaps(segments, restock_s))


def wait_for_restocks(segments: list[MotionSegment], standing: list[int],
                      restock_s: dict[str, float]) -> dict[int, MotionSegment]:
    """The segments among ``standing`` (where an arm stands still) that must last longer,
    and their longer versions: for each pick of a station slot (``supply:N`` in
    ``restock_s``), the time on its arm from the segment that started the refill to the
    pick's first contact is at least the operator's; the latest standing segment in between
    takes up what is missing. ``segments`` is left as it was."""
    timed = list(segments)
    longer: dict[int, MotionSegment] = {}
    for between, short in _gaps(timed, restock_s):
        waits = [j for j in between if j in standing]
        if short > ROUNDING_S and waits:  # else the plan as planned was that short
            j = waits[-1]
            timed[j] = longer[j] = _waiting(timed[j], short + ROUNDING_S)
    return longer


def _gaps(segments: list[MotionSegment], restock_s: dict[str, float]
          ) -> Iterator[tuple[list[int], float]]:
    """Per pick of a station slot after its refill: the arm's segments in between and how
    much shorter they are than the operator's time (negative: longer). Durations are read
    as each gap is reached, so a caller may lengthen segments of the gaps it was given."""
    for arm in sorted({s.arm for s in segments}):
        own = [k for k, s in enumerate(segments) if s.arm == arm]
        refilled: dict[str, int] = {}
        for k in own:
            for key in (e.object for e in segments[k].events if e.kind == "attach"):
                since = refilled.pop(key, None)
                if since is None or key not in restock_s:
                    continue
                first = next((j for j in own if segments[j].skill == segments[k].skill
                              and segments[j].kind == "contact"), k)
                between = [j for j in own if since < j < first]
                yield between, restock_s[key] - sum(segments[j].duration_s for j in between)
            refilled.update({e.key: k for e in segments[k].events if e.kind == "restock"})


def _waiting(segment: MotionSegment, extra_s: float) -> MotionSegment:
    return resting_segment(segment, segment_end(segment), segment.duration_s + extra_s,
                           "waits for the operator to restock a station (its home visit was "
                           "skipped)")
