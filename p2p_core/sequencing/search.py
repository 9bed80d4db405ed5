"""Assembly by disassembly: depth-first search with partial expansion over sub-structures.

Start from the finished design (fixed bricks stay) and repeatedly remove a brick whose
placement, reversed, is executable; the assembly order is the reverse of the removals.

At each sub-structure the removable bricks are ordered (top layers first, place-down before
place-up, seeded random tie-break) and tried cheapest evidence first:

A. bricks whose whole step is proven by geometry alone (tool room, stud chain, solid columns
   under the structure and under the press) are taken at once, in order;
B. the rest are evaluated a sampled chunk at a time through the stability batch: the
   structure without the brick, and the press with no support; the first that passes is
   expanded, the others of the chunk are kept; the chunk grows when none passes;
C. then steps proven by geometry with one support (a pillar under the press column, or
   place-up held from the top);
D. then the press with each of a few support points near it, evaluated at once.

Sub-structures proven dead are remembered (bit masks), so they are never searched twice; a
time budget bounds the search.
"""

from __future__ import annotations

import random
import time
from collections.abc import Iterator
from dataclasses import dataclass, field, replace
from typing import Literal

from p2p_core.artifacts.sequence import Skill
from p2p_core.artifacts.stability import StabilityRequest, SupportPillar
from p2p_core.bricks import BrickDesign
from p2p_core.protocols import StabilityChecker
from p2p_core.sequencing.evaluator import Evaluator, Outcome, VariantKey
from p2p_core.sequencing.operability import (
    BrickGeometry,
    Press,
    Skills,
    column_kind,
    press_neighbours,
    skills,
    support_candidates,
    top_support_over,
)
from p2p_core.sequencing.relations import Relations, ToolSide, bits, build_relations, mask_of
from p2p_core.sequencing.static import StaticJudge
from p2p_core.sequencing.substructure import touching

OPTION_BATCH = 16  # press options checked per force-model batch (see press_options)


@dataclass(frozen=True)
class SearchSettings:
    time_budget_s: float = 60.0
    batch_size: int = 1
    max_batch_size: int = 16
    support_candidates: int = 1
    max_supports: int = 32
    press_mass_kg: float = 2.2
    place_up_clearance_layers: int = 1
    support_from_below_min_layer: int = 0
    top_hold_min_distance_studs: float = 0.0
    place_up_min_layer: int = 0
    # False: no step is proven by the column argument, every structure and press goes to
    # the force model whole (the benchmark's baseline).
    column_argument: bool = True
    # Stop when a brick never placed has failed its press (even with supports) in this many
    # sub-structures; 0 = search until the time budget.
    give_up_after: int = 40
    # Also press with a 1x1 footprint (the full press mass on one stud) where no 1x2 press
    # rests on the brick at both studs. Off by default: the reference model is the 1x2.
    small_press: bool = False
    # The press tool's reach beside the brick (0 studs: no wider than the brick).
    tool_side: ToolSide = field(default_factory=ToolSide)
    # Press options of unsupported place-down steps (footprints the allocation may press at
    # instead, to grasp the brick from another side): "solid", those over solid columns
    # (free, found with the column proof); "checked", also, once an order is found, one
    # footprint per side of the brick not yet served, checked in the force model (one batch).
    press_options: Literal["solid", "checked"] = "checked"


@dataclass(frozen=True)
class Move:
    """One assembly step: place ``brick`` with ``skill``, pressing at ``press``."""

    brick: int
    skill: Skill
    press: Press
    support: SupportPillar | None
    margin: float
    proof: str
    # other footprints the same proof covers (the allocation may press at any of them),
    # each with its own support (a place-up option is held over its own stack)
    options: tuple[tuple[Press, SupportPillar | None], ...] = ()


@dataclass
class SearchResult:
    found: bool
    moves: list[Move]
    unplaceable: list[tuple[int, str]]
    reason: str
    evaluations: int
    batches: int
    states_expanded: int
    backtracks: int
    timed_out: bool
    time_s: float
    options_time_s: float = 0.0
    options_evaluations: int = 0


@dataclass
class _Candidate:
    brick: int
    rank: int
    skills: Skills
    child: int
    geometry: BrickGeometry
    static: Outcome | None = None
    window: Press | None = None
    free_key: VariantKey | None = None
    free_move: Move | None = None


class _OutOfTime(Exception):
    pass


# Why a brick cannot be the last one placed in a sub-structure; rendered to text only for
# the report (most reasons are never read).
_NO_ROOM = "no room for a tool"
_DEAD_END = "every order after placing it here fails"
_PRESS_FAILS = ("pressing it in breaks the structure, with no support and with each support "
                "point tried")
Reason = str | Outcome


@dataclass
class _Stats:
    expanded: int = 0
    backtracks: int = 0
    reasons: dict[int, dict[int, Reason]] = field(default_factory=dict)
    # brick -> sub-structures where the force model rejected it (any reason)
    failures: dict[int, int] = field(default_factory=dict)
    # brick -> (sub-structures where its press failed even with supports, the last one)
    press_failures: dict[int, tuple[int, int]] = field(default_factory=dict)
    placed: int = 0
    options_time_s: float = 0.0
    options_evaluations: int = 0

    def reject(self, brick: int, state: int, reason: Reason, reasons: dict[int, Reason]) -> None:
        reasons[brick] = reason
        self.failures[brick] = self.failures.get(brick, 0) + 1
        if reason is _PRESS_FAILS:
            count = self.press_failures.get(brick, (0, 0))[0]
            self.press_failures[brick] = (count + 1, state)

    def accept(self, brick: int, reasons: dict[int, Reason]) -> None:
        reasons[brick] = _DEAD_END
        self.placed |= 1 << brick


class DisassemblySearch:
    """One search over one design; build it, call :meth:`run` once."""

    def __init__(self, design: BrickDesign, checker: StabilityChecker, seed: int,
                 settings: SearchSettings | None = None):
        self.design = design
        self.settings = settings or SearchSettings()
        self.rel: Relations = build_relations(
            design, self.settings.place_up_clearance_layers,
            self.settings.support_from_below_min_layer, self.settings.tool_side,
            self.settings.top_hold_min_distance_studs, self.settings.place_up_min_layer,
        )
        self.evaluator = Evaluator(design, checker)
        self.static = StaticJudge(self.rel, self.evaluator, self.settings.column_argument)
        self.rng = random.Random(seed)
        self.dead: set[int] = set()
        self.stats = _Stats()
        self._geometry: dict[int, BrickGeometry] = {}
        self._deadline = 0.0

    # -- the search ----------------------------------------------------------------------

    def run(self) -> SearchResult:
        start = time.perf_counter()
        self._deadline = start + self.settings.time_budget_s
        try:
            found, moves, unplaceable, reason, timed_out = self._search()
        except _OutOfTime:
            found, moves, timed_out = False, [], True
            unplaceable, reason = [], "time budget ran out before the finished design was judged"
        return SearchResult(
            found=found, moves=moves, unplaceable=unplaceable, reason=reason,
            evaluations=self.evaluator.evaluations, batches=self.evaluator.batches,
            states_expanded=self.stats.expanded, backtracks=self.stats.backtracks,
            timed_out=timed_out, time_s=time.perf_counter() - start,
            options_time_s=self.stats.options_time_s,
            options_evaluations=self.stats.options_evaluations,
        )

    def _search(self) -> tuple[bool, list[Move], list[tuple[int, str]], str, bool]:
        rel = self.rel
        never = self._never_placeable()
        if never:
            return False, [], never, "some bricks can be placed in no order", False
        full = rel.all
        verdict = self._static_now(full)
        if not verdict.stable:
            why = verdict.message or "fails in the force model"
            return (False, [], [(b, f"the finished design does not stand here: {why}")
                                for b in verdict.failing],
                    "the finished design is not stable", False)
        if not full & rel.movable:
            return True, [], [], "", False
        stack: list[tuple[int, Iterator[Move]]] = [(full, self._expand(full))]
        path: list[Move] = []
        deepest = full
        try:
            while stack:
                state, moves = stack[-1]
                self._check_time()
                move = next(moves, None)
                if self._hopeless():
                    break
                if move is None:
                    self.dead.add(state)
                    stack.pop()
                    if path:
                        path.pop()
                        self.stats.backtracks += 1
                    continue
                child = state & ~(1 << move.brick)
                if child in self.dead:
                    continue
                path.append(move)
                if not child & rel.movable:
                    return True, self._with_press_options(path[::-1]), [], "", False
                if child.bit_count() < deepest.bit_count():
                    deepest = child
                stack.append((child, self._expand(child)))
        except _OutOfTime:
            return (False, [], self._stuck(deepest, timed_out=True),
                    "time budget ran out", True)
        if self._hopeless():
            limit = self.settings.give_up_after
            return (False, [], self._stuck(deepest, timed_out=False),
                    f"gave up: a brick that was never placed failed its press in {limit} "
                    "sub-structures", False)
        return (False, [], self._stuck(deepest, timed_out=False),
                "no executable order exists under this model", False)

    def _with_press_options(self, moves: list[Move]) -> list[Move]:
        """``moves`` (assembly order) with every press footprint the force model passes
        added to the options of each unsupported place-down (see ``press_options``)."""
        if self.settings.press_options != "checked":
            return moves
        began = time.perf_counter()
        state = self.rel.fixed
        asked: list[list[tuple[Press, VariantKey]]] = []
        for move in moves:
            state |= 1 << move.brick
            asked.append([])
            if move.skill != "place_down" or move.support is not None:
                continue
            cand = _Candidate(move.brick, 0, Skills(down=True, up=False),
                              state & ~(1 << move.brick), self._geometry_of(move.brick))
            served = {side for p in (move.press, *(o for o, _ in move.options))
                      for side in self._sides(p, cand)}
            first: dict[str, Press] = {}
            for press, _ in self._windows(cand, state):  # nearest the middle first
                for side in self._sides(press, cand):
                    if side not in served:
                        first.setdefault(side, press)
            asked[-1] = [(press, self._press_key(cand, state, press, None))
                         for press in dict.fromkeys(first.values())]
        before = self.evaluator.evaluations
        # within the search's time budget, in batches: options are a bonus, never a wait
        keys = [key for row in asked for _, key in row]
        for start in range(0, len(keys), OPTION_BATCH):
            if time.perf_counter() > self._deadline:
                break
            self.evaluator.evaluate(keys[start:start + OPTION_BATCH])
        self.stats.options_time_s = time.perf_counter() - began
        self.stats.options_evaluations = self.evaluator.evaluations - before
        return [replace(move, options=(*move.options, *(
            (press, None) for press, key in row
            if (o := self.evaluator.known(key)) and o.stable)))
            for move, row in zip(moves, asked, strict=True)]

    @staticmethod
    def _sides(press: Press, cand: _Candidate) -> list[str]:
        """The brick's sides a press footprint runs along (a tool grasping that side presses
        there): a 1-wide row along x or y on the brick's edge."""
        xs = [i for i, _ in cand.geometry.cells]
        ys = [j for _, j in cand.geometry.cells]
        sides = []
        if press.h == 1:
            sides += [s for s, edge in (("-x", min(xs)), ("+x", max(xs))) if press.x == edge]
        if press.w == 1:
            sides += [s for s, edge in (("-y", min(ys)), ("+y", max(ys))) if press.y == edge]
        return sides

    def _hopeless(self) -> bool:
        """A brick never placed anywhere whose press failed in ``give_up_after`` different
        sub-structures: a heuristic cut-off (like the time budget), not a proof."""
        limit = self.settings.give_up_after
        return bool(limit) and any(
            count >= limit and not self.stats.placed >> brick & 1
            for brick, (count, _) in self.stats.press_failures.items())

    def _expand(self, state: int) -> Iterator[Move]:
        """The executable last placements of ``state``, best first, evaluated lazily."""
        self.stats.expanded += 1
        reasons = self.stats.reasons.setdefault(state, {})
        node_margin = self._static_now(state).margin
        waiting = []
        for cand in self._candidates(state, reasons):
            if cand.skills.down:
                cand.free_move = self._press_by_columns(cand, state, node_margin,
                                                        with_support=False)
            decided = self.static.decide(cand.child)
            if isinstance(decided, Outcome):
                cand.static = decided
                if not decided.stable:
                    self.stats.reject(cand.brick, state, decided, reasons)
                    continue
                if cand.free_move is not None:
                    self.stats.accept(cand.brick, reasons)
                    yield cand.free_move
                    continue
            waiting.append(cand)
        size = self.settings.batch_size
        start = 0
        while start < len(waiting):
            chunk = waiting[start:start + size]
            start += size
            size = min(2 * size, self.settings.max_batch_size)
            yield from self._expand_chunk(state, chunk, node_margin, reasons)

    def _expand_chunk(self, state: int, chunk: list[_Candidate], node_margin: float,
                      reasons: dict[int, Reason]) -> Iterator[Move]:
        """Phases B to D for one sampled chunk: unsupported presses through the LP, then
        presses proven with one support, then supports through the LP."""
        self._resolve(state, chunk)
        rest = []
        for cand in chunk:
            assert cand.static is not None
            if not cand.static.stable:
                self.stats.reject(cand.brick, state, cand.static, reasons)
                continue
            move = cand.free_move or self._free_lp_move(cand)
            if move is not None:
                self.stats.accept(cand.brick, reasons)
                yield move
                continue
            rest.append(cand)
        unsolved = []
        for cand in rest:
            move = None
            if cand.skills.down:
                move = self._press_by_columns(cand, state, node_margin, with_support=True)
            if move is None and cand.skills.up:
                move = self._place_up(cand, node_margin)
            if move is not None:
                self.stats.accept(cand.brick, reasons)
                yield move
            elif cand.skills.down:
                unsolved.append(cand)
            else:
                reasons[cand.brick] = "place-up finds no stack above it to hold from the top"
        for cand in unsolved:
            self._check_time()
            move = self._press_with_support(cand, state)
            if move is None:
                self.stats.reject(cand.brick, state, _PRESS_FAILS, reasons)
                continue
            self.stats.accept(cand.brick, reasons)
            yield move

    # -- candidates ----------------------------------------------------------------------

    def _candidates(self, state: int, reasons: dict[int, Reason]) -> list[_Candidate]:
        rel = self.rel
        found = []
        for brick in bits(state & rel.movable):
            can = skills(rel, brick, state)
            if not (can.down or can.up):
                reasons[brick] = _NO_ROOM
                continue
            found.append((brick, can))
        self.rng.shuffle(found)
        failures = self.stats.failures
        # Bricks that already failed the force model somewhere go last: a brick too weak to
        # press in here is usually too weak one brick later too.
        found.sort(key=lambda bc: (bc[0] in failures, -rel.z[bc[0]], not bc[1].down))
        return [
            _Candidate(brick, rank, can, state & ~(1 << brick), self._geometry_of(brick))
            for rank, (brick, can) in enumerate(found)
        ]

    def _geometry_of(self, brick: int) -> BrickGeometry:
        geometry = self._geometry.get(brick)
        if geometry is None:
            geometry = self._geometry[brick] = BrickGeometry(self.rel, brick)
        return geometry

    def _resolve(self, state: int, chunk: list[_Candidate]) -> None:
        """Evaluate, in as few batches as possible, what ``chunk`` needs for phase B."""
        for _ in range(4):
            keys: list[VariantKey] = []
            for cand in chunk:
                if cand.static is None:
                    decided = self.static.decide(cand.child)
                    if isinstance(decided, Outcome):
                        cand.static = decided
                    else:
                        keys.extend(decided)
                hopeful = cand.static is None or cand.static.stable
                needs_lp = cand.skills.down and cand.free_move is None
                if needs_lp and cand.free_key is None and hopeful:
                    cand.window = self._lp_window(cand, state)
                    cand.free_key = self._press_key(cand, state, cand.window, None)
                    keys.append(cand.free_key)
            if not keys:
                return
            self._check_time()
            self.evaluator.evaluate(keys)

    # -- presses -------------------------------------------------------------------------

    def _press_by_columns(self, cand: _Candidate, state: int, margin: float,
                          with_support: bool) -> Move | None:
        """A press proven by the column argument: every press cell over a solid column,
        or (``with_support``) all but one, which a pillar under its overhang makes solid."""
        if not self.settings.column_argument:
            return None
        rel = self.rel
        windows = self._windows(cand, state)
        for press, positions in windows:
            kinds = [column_kind(rel, cand.brick, k, state) for k in positions]
            open_ones = [(k, top) for k, (kind, top) in zip(positions, kinds, strict=True)
                         if kind != "solid"]
            if not open_ones and not with_support:
                options = tuple((p, None) for p, ks in windows if p != press and all(
                    column_kind(rel, cand.brick, k, state)[0] == "solid" for k in ks))
                return Move(cand.brick, "place_down", press, None, margin, "columns", options)
            if with_support and len(open_ones) == 1:
                k, top = open_ones[0]
                if (column_kind(rel, cand.brick, k, state)[0] == "pillar"
                        and top + 1 >= rel.support_min_layer):
                    i, j = cand.geometry.cells[k]
                    pillar = SupportPillar(x=i, y=j, top_z=top)
                    return Move(cand.brick, "place_down", press, pillar, margin, "columns")
        return None

    def _place_up(self, cand: _Candidate, margin: float) -> Move | None:
        """Place-up held from the top of the stack over the press cell nearest the middle:
        the push runs up that stack into the support, so the step stands iff the structure
        does (known). Without the column argument the LP checks the held structure."""
        geometry = cand.geometry
        cx, cy = geometry.centre
        order = sorted(range(len(geometry.cells)),
                       key=lambda k: ((geometry.cells[k][0] + 0.5 - cx) ** 2
                                      + (geometry.cells[k][1] + 0.5 - cy) ** 2, k))
        state = cand.child | 1 << cand.brick
        held = [(k, pillar) for k in order
                if (pillar := top_support_over(self.rel, cand.brick, k, state)) is not None]
        if self.settings.column_argument and held:
            # every held stack is proof alike: the others are options, each with its hold
            (first, pillar), *rest = [(Press(*geometry.cells[k], 1, 1, "bottom"), p)
                                      for k, p in held]
            return Move(cand.brick, "place_up", first, pillar, margin, "columns", tuple(rest))
        for k, pillar in held:
            i, j = geometry.cells[k]
            press = Press(i, j, 1, 1, "bottom")
            region = touching(self.rel, state, 1 << cand.brick)
            key = (region, StabilityRequest(supports=(pillar,)))
            self.evaluator.evaluate([key])
            outcome = self.evaluator.known(key)
            if outcome is not None and outcome.stable:
                return Move(cand.brick, "place_up", press, pillar, outcome.margin, "lp")
        return None

    def _free_lp_move(self, cand: _Candidate) -> Move | None:
        """The unsupported press the LP passed, if it did."""
        free = self.evaluator.known(cand.free_key) if cand.free_key else None
        if free is None or not free.stable or cand.window is None:
            return None
        return Move(cand.brick, "place_down", cand.window, None, free.margin, "lp")

    def _lp_window(self, cand: _Candidate, state: int) -> Press:
        return self._window_order(cand, state)[0]

    def _window_order(self, cand: _Candidate, state: int) -> list[Press]:
        """Press footprints, the likeliest to pass first: over solid columns, then over cells
        resting on something, then nearest the middle of what the brick rests on."""
        rel = self.rel
        cells = cand.geometry.cells
        z = rel.z[cand.brick]
        rested = [c for c in cells if z == 0 or rel.occupied(state, c[0], c[1], z - 1)]
        mx = sum(i + 0.5 for i, _ in rested) / max(len(rested), 1)
        my = sum(j + 0.5 for _, j in rested) / max(len(rested), 1)

        def score(item: tuple[Press, tuple[int, ...]]) -> tuple[int, int, float]:
            press, positions = item
            solid = sum(column_kind(rel, cand.brick, k, state)[0] == "solid" for k in positions)
            resting = sum(cells[k] in rested for k in positions)
            cx, cy = press.centre
            return (-solid, -resting, (cx - mx) ** 2 + (cy - my) ** 2)

        return [press for press, _ in sorted(self._windows(cand, state), key=score)]

    def _windows(self, cand: _Candidate, state: int) -> list[tuple[Press, tuple[int, ...]]]:
        """The press footprints to try: the 1x2 ones; with ``small_press``, also a 1x1 press
        on each stud the brick rests on when no 1x2 press rests on the brick at both studs
        (a 1x2 brick held by one stud, for example)."""
        windows = list(cand.geometry.windows)
        if not self.settings.small_press or len(cand.geometry.cells) == 1:
            return windows
        rel = self.rel
        z = rel.z[cand.brick]
        cells = cand.geometry.cells
        resting = [z == 0 or rel.occupied(state, i, j, z - 1) for i, j in cells]
        if any(all(resting[k] for k in positions) for _, positions in windows):
            return windows
        return windows + [(p, ks) for p, ks in cand.geometry.single_studs if resting[ks[0]]]

    def _press_key(self, cand: _Candidate, state: int, press: Press,
                   support: SupportPillar | None) -> VariantKey:
        rel = self.rel
        z = rel.z[cand.brick]
        seeds = 1 << cand.brick | press_neighbours(rel, press, z, state)
        region = touching(rel, state, seeds)
        request = StabilityRequest(
            loads=(press.load(z, self.settings.press_mass_kg),),
            supports=(support,) if support is not None else (),
        )
        return (region, request)

    def _press_with_support(self, cand: _Candidate, state: int) -> Move | None:
        """The press with a support, trying support points a batch at a time."""
        rel = self.rel
        press = cand.window or self._lp_window(cand, state)
        z = rel.z[cand.brick]
        region = touching(rel, state, 1 << cand.brick | press_neighbours(rel, press, z, state))
        free = self.evaluator.known(cand.free_key) if cand.free_key else None
        failing = mask_of(free.failing) if free is not None else 0
        pillars = support_candidates(rel, cand.brick, press, state, region, failing)
        plans = self._support_plans(cand, state, press, pillars)[:self.settings.max_supports]
        size = self.settings.support_candidates
        start = 0
        while start < len(plans):
            self._check_time()
            chunk = plans[start:start + size]
            start += size
            size = min(2 * size, self.settings.max_batch_size)
            keys = [self._press_key(cand, state, w, p) for w, p in chunk]
            self.evaluator.evaluate(keys)
            best: tuple[float, int] | None = None
            for rank, key in enumerate(keys):
                outcome = self.evaluator.known(key)
                if outcome is not None and outcome.stable and (
                        best is None or outcome.margin > best[0]):
                    best = (outcome.margin, rank)
            if best is not None:
                window, pillar = chunk[best[1]]
                return Move(cand.brick, "place_down", window, pillar, best[0], "lp")
        return None

    def _support_plans(self, cand: _Candidate, state: int, press: Press,
                       pillars: list[SupportPillar]) -> list[tuple[Press, SupportPillar]]:
        """Each support point with two presses: the likeliest press over its column when it
        is under the brick (a single-column support carries a press in its own column far
        better than one beside it), else the default press; then the likeliest press of
        the other shape (1x2 along x instead of y, or the next one over the column)."""
        rank = self._window_order(cand, state)
        plans: list[tuple[Press, SupportPillar]] = []
        for pillar in pillars:
            over = [w for w in rank if (pillar.x, pillar.y) in w.cells()]
            first = over[0] if over else press
            other = [w for w in (over[1:] if over else rank)
                     if w != first and (over or (w.h, w.w) != (first.h, first.w))]
            plans.append((first, pillar))
            if other:
                plans.append((other[0], pillar))
        return plans

    # -- static verdicts -----------------------------------------------------------------

    def _static_now(self, state: int) -> Outcome:
        """The static verdict of ``state``, evaluating whatever it needs right away."""
        for _ in range(4):
            decided = self.static.decide(state)
            if isinstance(decided, Outcome):
                return decided
            self._check_time()
            self.evaluator.evaluate(decided)
        raise AssertionError("static verdict needs more than the core and one fallback")

    # -- reasons -------------------------------------------------------------------------

    def _never_placeable(self) -> list[tuple[int, str]]:
        """Bricks no order can place: a fixed brick covers them from above, and place-up is
        ruled out for good (too near the plate, a fixed brick in the room under them, or
        nothing above that could hold them)."""
        rel = self.rel
        found = []
        for brick in bits(rel.movable):
            above = rel.over[brick] & rel.fixed
            if not above:
                continue
            no_up = self._why_never_up(brick)
            if no_up:
                found.append((brick, f"sealed: fixed bricks {_names(above)} are above it and "
                                     f"{no_up}, so no tool can press it in"))
        return found

    def _why_never_up(self, brick: int) -> str:
        rel = self.rel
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

    def _no_room_reason(self, brick: int, state: int) -> str:
        rel = self.rel
        above = rel.over[brick] & state
        below = rel.near_under[brick] & state
        if rel.z[brick] == 0:
            below_text = "the plate is below it"
        elif below:
            below_text = f"bricks {_names(below)} are right below it"
        else:
            below_text = "nothing above holds it for place-up"
        return f"no room for a tool: bricks {_names(above)} are above it and {below_text}"

    def _stuck(self, deepest: int, *, timed_out: bool) -> list[tuple[int, str]]:
        """Why the search failed: the bricks whose press failed in every sub-structure it
        tried them in, or else the bricks left in the deepest sub-structure it reached."""
        never = [b for b in bits(self.rel.movable & ~self.stats.placed)
                 if b in self.stats.press_failures]
        if never:
            found = []
            for brick in never:
                count = self.stats.press_failures[brick][0]
                where = (f" (in each of the {count} sub-structures it was tried in)"
                         if count > 1 else "")
                found.append((brick, _PRESS_FAILS + where))
            return found
        reasons = self.stats.reasons.get(deepest, {})
        default = ("not tried before the time budget ran out" if timed_out
                   else "every order that places it fails")
        return [(b, self._render(reasons.get(b, default), b, deepest))
                for b in bits(deepest & self.rel.movable)]

    def _render(self, reason: Reason, brick: int, state: int) -> str:
        if isinstance(reason, Outcome):
            return _static_reason(reason)
        if reason is _NO_ROOM:
            return self._no_room_reason(brick, state)
        return reason

    def _check_time(self) -> None:
        if time.perf_counter() > self._deadline:
            raise _OutOfTime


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
