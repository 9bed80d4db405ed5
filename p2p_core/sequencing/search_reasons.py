"""Why the search found no order, in words: bricks no order can place, the bricks whose
press failed wherever they were tried, or why each brick left in the deepest sub-structure
could not be placed last there."""

from __future__ import annotations

from p2p_core.sequencing.evaluator import Outcome
from p2p_core.sequencing.record import NO_ROOM, PRESS_FAILS, Reason, SearchRecord
from p2p_core.sequencing.relations import Relations, bits, mask_of

# A brick below the lowest place-up layer with no chain of bricks under it down to the plate
# (or a fixed brick): pressed down it rests on nothing, and no tool presses it up.
HANGS = "hangs: "


def never_placeable(rel: Relations) -> list[tuple[int, str]]:
    """Bricks no order can place: a fixed brick covers them from above, and place-up is
    ruled out for good (too near the plate, a fixed brick in the room under them, or
    nothing above that could hold them); or they hang below the lowest place-up layer."""
    found = hanging(rel)
    for brick in bits(rel.movable & ~mask_of(b for b, _ in found)):
        above = rel.over[brick] & rel.fixed
        if not above:
            continue
        no_up = _why_never_up(rel, brick)
        if no_up:
            found.append((brick, f"sealed: fixed bricks {_names(above)} are above it and "
                                 f"{no_up}, so no tool can press it in"))
    return found


def hanging(rel: Relations) -> list[tuple[int, str]]:
    """Movable bricks under ``rel.place_up_min_layer`` that no chain of bricks below them
    joins to the plate or to a fixed brick.

    Such a brick can only be pressed down (place-up starts at that layer), and a brick
    pressed down has every cell above it empty, so it is held only by what lies under it.
    What lies under it is lower still, so it too was pressed down onto something under it:
    each brick in the chain needs one below it placed before, down to the plate. With no
    such chain every order fails, whatever the force model says; one proof instead of a
    search that tries the brick in every sub-structure until the budget runs out.
    """
    grounded = rel.fixed
    for brick in sorted(range(rel.n), key=lambda b: rel.z[b]):
        if rel.z[brick] == 0 or rel.rests_on[brick] & grounded:
            grounded |= 1 << brick
    low = rel.place_up_min_layer
    return [(brick, f"{HANGS}no chain of bricks under it reaches the plate, so pressed "
                    f"down it rests on nothing, and no tool presses up under layer {low}")
            for brick in bits(rel.movable & ~grounded) if rel.z[brick] < low]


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
