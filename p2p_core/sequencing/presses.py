"""Where and how a candidate brick is pressed in: its press footprints (*windows*) in the
order likeliest to pass, presses proven by the column argument (with no support or one
pillar), place-up held from the top of a stack, and presses with a support point checked
in the force model a growing batch at a time."""

from __future__ import annotations

from p2p_core.artifacts.stability import StabilityRequest, SupportPillar
from p2p_core.sequencing.budget import Budget
from p2p_core.sequencing.evaluator import Evaluator, VariantKey
from p2p_core.sequencing.moves import Candidate, Move
from p2p_core.sequencing.operability import (
    Press,
    column_kind,
    press_neighbours,
    support_candidates,
    top_support_over,
)
from p2p_core.sequencing.relations import Relations, mask_of
from p2p_core.sequencing.search_settings import SearchSettings
from p2p_core.sequencing.substructure import touching


class Presses:
    def __init__(self, rel: Relations, evaluator: Evaluator, settings: SearchSettings,
                 budget: Budget):
        self.rel, self.evaluator, self.settings, self.budget = rel, evaluator, settings, budget

    def by_columns(self, cand: Candidate, state: int, margin: float,
                   with_support: bool) -> Move | None:
        """A press proven by the column argument: every press cell over a solid column,
        or (``with_support``) all but one, which a pillar under its overhang makes solid."""
        if not self.settings.column_argument:
            return None
        rel = self.rel
        windows = self.windows(cand, state)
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

    def place_up(self, cand: Candidate, margin: float) -> Move | None:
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

    def free_lp_move(self, cand: Candidate) -> Move | None:
        """The unsupported press the LP passed, if it did."""
        free = self.evaluator.known(cand.free_key) if cand.free_key else None
        if free is None or not free.stable or cand.window is None:
            return None
        return Move(cand.brick, "place_down", cand.window, None, free.margin, "lp")

    def lp_window(self, cand: Candidate, state: int) -> Press:
        return self.window_order(cand, state)[0]

    def window_order(self, cand: Candidate, state: int) -> list[Press]:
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

        return [press for press, _ in sorted(self.windows(cand, state), key=score)]

    def windows(self, cand: Candidate, state: int) -> list[tuple[Press, tuple[int, ...]]]:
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

    def key(self, cand: Candidate, state: int, press: Press,
            support: SupportPillar | None) -> VariantKey:
        """The force-model question of pressing ``cand`` at ``press`` (with ``support``)."""
        rel = self.rel
        z = rel.z[cand.brick]
        seeds = 1 << cand.brick | press_neighbours(rel, press, z, state)
        region = touching(rel, state, seeds)
        request = StabilityRequest(
            loads=(press.load(z, self.settings.press_mass_kg),),
            supports=(support,) if support is not None else (),
        )
        return (region, request)

    def with_support(self, cand: Candidate, state: int) -> Move | None:
        """The press with a support, trying support points a batch at a time."""
        rel = self.rel
        press = cand.window or self.lp_window(cand, state)
        z = rel.z[cand.brick]
        region = touching(rel, state, 1 << cand.brick | press_neighbours(rel, press, z, state))
        free = self.evaluator.known(cand.free_key) if cand.free_key else None
        failing = mask_of(free.failing) if free is not None else 0
        pillars = support_candidates(rel, cand.brick, press, state, region, failing)
        plans = self._support_plans(cand, state, press, pillars)[:self.settings.max_supports]
        size = self.settings.support_candidates
        start = 0
        while start < len(plans):
            self.budget.check()
            chunk = plans[start:start + size]
            start += size
            size = min(2 * size, self.settings.max_batch_size)
            keys = [self.key(cand, state, w, p) for w, p in chunk]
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

    def _support_plans(self, cand: Candidate, state: int, press: Press,
                       pillars: list[SupportPillar]) -> list[tuple[Press, SupportPillar]]:
        """Each support point with two presses: the likeliest press over its column when it
        is under the brick (a single-column support carries a press in its own column far
        better than one beside it), else the default press; then the likeliest press of
        the other shape (1x2 along x instead of y, or the next one over the column)."""
        rank = self.window_order(cand, state)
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
