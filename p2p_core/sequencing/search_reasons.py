"""Why the search found no order, in words: bricks no order can place, the bricks whose
press failed wherever they were tried, or why each brick left in the deepest sub-structure
could not be placed last there."""

from __future__ import annotations

from p2p_core.sequencing.evaluator import Outcome
from p2p_core.sequencing.record import NO_ROOM, PRESS_FAILS, Reason, SearchRecord
from p2p_core.sequencing.relations import Relations, bits


def never_placeable(rel: Relations) -> list[tuple[int, str]]:
    """Bricks no order can place: a fixed brick covers them from above, and place-up is
    ruled out for good (too near the plate, a fixed brick in the room under them, or
    nothing above that could hold them)."""
    found = []
    for brick in bits(rel.movable):
        above = rel.over[brick] & rel.fixed
        if not above:
            continue
        no_up = _why_never_up(rel, brick)
        if no_up:
            found.append((brick, f"sealed: fixed bricks {_names(above)} are above it and "
                                 f"{no_up}, so no tool can press it in"))
    return found


def _why_never_up(rel: Relations, brick: int) -> str:
    if rel.z[brick] == 0:
        return "the plate is below it"
    if rel.z[brick] < rel.place_up_min_layer:
        return f"no tool presses up under layer {rel.place_up_min_layer}"
    below = rel.near_under[brick] & rel.fixed
    if below:
        return f"fixed bricks {_names(below)} are right below it"
    if not rel.carries[brick]:
        return "nothing above it could hold it for place-up"
    return ""


def stuck(rel: Relations, record: SearchRecord, deepest: int, *,
          timed_out: bool) -> list[tuple[int, str]]:
    """Why the search failed: the bricks whose press failed in every sub-structure it
    tried them in, or else the bricks left in the deepest sub-structure it reached."""
    never = [b for b in bits(rel.movable & ~record.placed) if b in record.press_failures]
    if never:
        found = []
        for brick in never:
            count = record.press_failures[brick][0]
            where = (f" (in each of the {count} sub-structures it was tried in)"
                     if count > 1 else "")
            found.append((brick, PRESS_FAILS + where))
        return found
    reasons = record.reasons.get(deepest, {})
    default = ("not tried before the time budget ran out" if timed_out
               else "every order that places it fails")
    return [(b, _render(rel, reasons.get(b, default), b, deepest))
            for b in bits(deepest & rel.movable)]


def _render(rel: Relations, reason: Reason, brick: int, state: int) -> str:
    if isinstance(reason, Outcome):
        return _static_reason(reason)
    if reason is NO_ROOM:
        return _no_room_reason(rel, brick, state)
    return reason


def _no_room_reason(rel: Relations, brick: int, state: int) -> str:
    above = rel.over[brick] & state
    below = rel.near_under[brick] & state
    if rel.z[brick] == 0:
        below_text = "the plate is below it"
    elif below:
        below_text = f"bricks {_names(below)} are right below it"
    else:
        below_text = "nothing above holds it for place-up"
    return f"no room for a tool: bricks {_names(above)} are above it and {below_text}"


def _static_reason(outcome: Outcome) -> str:
    if outcome.proof == "graph":
        return f"bricks {_names_list(outcome.failing)} hang from it (no stud chain to the plate)"
    failing = _names_list(outcome.failing) if outcome.failing else "some bricks"
    extra = f" ({outcome.message})" if outcome.message else ""
    return f"without it the structure falls: {failing} fail{extra}"


def _names(mask: int) -> str:
    return _names_list(tuple(bits(mask)))


def _names_list(indices: tuple[int, ...]) -> str:
    return ", ".join(str(i) for i in indices)
