"""An independent check of an assembly sequence, step by step, as a robot would live it.

Shares no code with the search: it rebuilds each prefix from cells and asks the stability
checker directly (one ``check`` per question, no shortcut), so a bug in the search's
shortcuts shows up here. With ``batch=True`` the same questions, every one of them, go to
the checker's batch method instead (``check_many``: one model of the design for a chunk of
questions, as the search asks them), which is how the sequencer replays an order the
generator found. For every step it checks:

- the order places every movable brick exactly once and no fixed brick;
- the skill's tool volume is free: nothing above the brick's footprint for place-down; for
  place-up nothing in the layers right below it (and not on the plate); with a tool wider
  than the brick (``tool_side_studs``), nothing beside it more than ``tool_side_layers``
  above it for place-down; the press lies on the brick;
- a bottom support stands in an empty column from the plate up to a brick; a top support sits
  on a brick with nothing above it (and off the footprint being pressed from above);
- place-up has a support from the top over an unbroken stack above the press cell;
- the structure after the step stands on its own;
- the structure under the press stands: place-down with the 2.2 kg virtual press brick on
  the press footprint and the stated support (and on each press option, which only an
  unsupported place-down may have); place-up with the stated support from the top
  (the upward push runs up the stack into it in compression).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import partial

from p2p_core.artifacts.sequence import AssemblySequence, AssemblyStep, Support
from p2p_core.artifacts.stability import (
    StabilityReport,
    StabilityRequest,
    StabilityVariant,
    SupportPillar,
    VirtualLoad,
)
from p2p_core.bricks import Brick, BrickDesign
from p2p_core.physics.batch import check_many
from p2p_core.protocols import StabilityChecker
from p2p_core.side_by_side import run_side_by_side

Cell = tuple[int, int, int]
BATCH = 32  # questions per check_many call with batch=True


@dataclass(frozen=True)
class _Question:
    """Does this structure stand (``request``: the press, the support)? Asked at the end."""

    step: int
    brick: int
    indices: tuple[int, ...]  # the bricks placed, ascending design indices
    request: StabilityRequest
    check: str


@dataclass(frozen=True)
class ReplayProblem:
    step: int
    brick: int
    check: str
    detail: str

    def __str__(self) -> str:
        return f"step {self.step} (brick {self.brick}) {self.check}: {self.detail}"


@dataclass(frozen=True)
class ReplayReport:
    ok: bool
    problems: tuple[ReplayProblem, ...]
    evaluations: int

    def summary(self) -> str:
        return "ok" if self.ok else "; ".join(str(p) for p in self.problems[:5])


def replay_sequence(
    design: BrickDesign,
    sequence: AssemblySequence,
    checker: StabilityChecker | None,
    *,
    press_mass_kg: float = 2.2,
    place_up_clearance_layers: int = 1,
    stability_every: int = 1,
    tool_side_studs: int = 0,
    tool_side_layers: int = 2,
    batch: bool = False,
    workers: int = 1,
) -> ReplayReport:
    """Every problem of ``sequence`` for ``design``, in step order.

    ``checker=None`` checks geometry only; ``stability_every=k`` asks the checker about every
    k-th step and the last one only (geometry is checked at every step), for designs whose
    full replay would take minutes; ``batch``: through the checker's ``check_many``, its
    chunks answered by ``workers`` processes at once (:mod:`p2p_core.side_by_side`: the
    same answers whatever the number).
    """
    replay = _Replay(design, checker, press_mass_kg, place_up_clearance_layers, stability_every)
    replay.tool_side = (tool_side_studs, tool_side_layers)
    replay.workers = workers
    replay.run(sequence)
    replay.answer(batch)
    problems = sorted(replay.problems, key=lambda p: p.step)  # stable: geometry first
    return ReplayReport(ok=not problems, problems=tuple(problems),
                        evaluations=replay.evaluations)


class _Replay:
    def __init__(self, design: BrickDesign, checker: StabilityChecker | None, mass: float,
                 clearance: int, every: int = 1):
        self.design = design
        self.clearance = clearance
        self.every = max(1, every)
        self.last_step = -1
        self.checker = checker
        self.mass = mass
        self.problems: list[ReplayProblem] = []
        self.questions: list[_Question] = []
        self.evaluations = 0
        self.tool_side = (0, 2)
        self.workers = 1

    def fail(self, step: int, brick: int, check: str, detail: str) -> None:
        self.problems.append(ReplayProblem(step, brick, check, detail))

    def run(self, sequence: AssemblySequence) -> None:
        if not sequence.found:
            self.fail(-1, -1, "found", "the sequence says no order was found")
            return
        if not self._order_is_complete(sequence):
            return
        self.last_step = len(sequence.steps) - 1
        placed = [k for k, b in enumerate(self.design.bricks) if b.fixed]
        if placed:
            self._stands(-1, -1, placed, StabilityRequest(), "fixed bricks stand")
        for number, step in enumerate(sequence.steps):
            placed.append(step.brick)
            self._step(number, step, placed)

    def _order_is_complete(self, sequence: AssemblySequence) -> bool:
        bricks = self.design.bricks
        movable = {k for k, b in enumerate(bricks) if not b.fixed}
        order = list(sequence.order)
        if order != [s.brick for s in sequence.steps]:
            self.fail(-1, -1, "order", "order and steps name different bricks")
        if len(set(order)) != len(order):
            self.fail(-1, -1, "order", "a brick is placed twice")
        if set(order) != movable:
            missing = sorted(movable - set(order))
            extra = sorted(set(order) - movable)
            self.fail(-1, -1, "order", f"missing movable bricks {missing}, extra {extra}")
        return not self.problems

    def _step(self, number: int, step: AssemblyStep, placed: list[int]) -> None:
        cells = _cells_of(self.design.bricks, placed)
        brick = self.design.bricks[step.brick]
        self._tool_room(number, step, brick, cells)
        if step.support is not None:
            self._support_room(number, step, brick, step.support, cells)
        for option in step.press_options if step.skill == "place_up" else ():
            if option.support is not None:
                self._held_up(number, step, brick, (option.x, option.y), option.support, cells)
                self._support_room(number, step, brick, option.support, cells)
        if number % self.every and number != self.last_step:
            return
        self._stands(number, step.brick, placed, StabilityRequest(), "the structure stands")
        supports = (_pillar(step.support),) if step.support is not None else ()
        if step.skill != "place_down":
            self._stands(number, step.brick, placed, StabilityRequest(supports=supports),
                         "the press is survived")
            for option in step.press_options:
                if option.support is not None:
                    self._stands(number, step.brick, placed,
                                 StabilityRequest(supports=(_pillar(option.support),)),
                                 f"the press option at ({option.x},{option.y}) is survived")
            return
        for x, y, h, w in _press_footprints(step):
            load = VirtualLoad(x=x, y=y, z=brick.z + 1, mass_kg=self.mass, h=h, w=w)
            check = ("the press is survived" if (x, y, h, w) == _press_footprints(step)[0]
                     else f"the press option at ({x},{y}) {h}x{w} is survived")
            self._stands(number, step.brick, placed,
                         StabilityRequest(loads=(load,), supports=supports), check)

    def _tool_room(self, number: int, step: AssemblyStep, brick: Brick,
                   cells: dict[Cell, int]) -> None:
        me = step.brick
        footprint = set(_footprint(brick))
        for x, y, h, w in _press_footprints(step):
            press = [(i, j) for i in range(x, x + h) for j in range(y, y + w)]
            if not set(press) <= footprint:
                self.fail(number, me, "press", f"press footprint {press} is not on the brick")
        if step.skill == "place_down" and step.press_options and (
                step.support is not None or any(o.support for o in step.press_options)):
            self.fail(number, me, "press", "press options of a place-down are only for one "
                      "with no support")
        if step.skill == "place_up" and any(o.support is None or o.h * o.w != 1
                                            for o in step.press_options):
            self.fail(number, me, "press", "a place-up option is one cell held from the top")
        self._tool_side(number, step, brick, cells)
        if step.skill == "place_down":
            if step.press_side != "top":
                self.fail(number, me, "press", "place-down presses the top")
            blockers = {b for (i, j, z), b in cells.items()
                        if (i, j) in footprint and z > brick.z and b != me}
            if blockers:
                self.fail(number, me, "tool room", f"bricks {sorted(blockers)} are above it")
            return
        if step.press_side != "bottom":
            self.fail(number, me, "press", "place-up presses the bottom")
        if brick.z == 0:
            self.fail(number, me, "tool room", "place-up on the plate")
        blockers = {b for (i, j, z), b in cells.items()
                    if (i, j) in footprint and brick.z - self.clearance <= z < brick.z}
        if blockers:
            self.fail(number, me, "tool room", f"bricks {sorted(blockers)} are right below it")
        if step.support is None:
            self.fail(number, me, "support", "place-up needs a support from the top")
            return
        self._held_up(number, step, brick, (step.press_x, step.press_y), step.support, cells)

    def _held_up(self, number: int, step: AssemblyStep, brick: Brick, press: tuple[int, int],
                 support: Support, cells: dict[Cell, int]) -> None:
        """A place-up press cell held from the top over an unbroken stack above it."""
        me = step.brick
        if support.kind != "top":
            self.fail(number, me, "support", "place-up needs a support from the top")
            return
        column_ok = (support.x, support.y) == press and support.z > brick.z and all(
            (support.x, support.y, z) in cells for z in range(brick.z + 1, support.z + 1))
        if not column_ok:
            self.fail(number, me, "support",
                      f"the top support at {press} is not on an unbroken stack above the "
                      "press cell")

    def _tool_side(self, number: int, step: AssemblyStep, brick: Brick,
                   cells: dict[Cell, int]) -> None:
        studs, layers = self.tool_side
        if studs <= 0 or step.skill != "place_down":
            return
        footprint = set(_footprint(brick))
        blockers = {b for (i, j, z), b in cells.items()
                    if (i, j) not in footprint
                    and brick.x - studs <= i < brick.x + brick.h + studs
                    and brick.y - studs <= j < brick.y + brick.w + studs
                    and z > brick.z + layers}
        if blockers:
            self.fail(number, step.brick, "tool room",
                      f"bricks {sorted(blockers)} beside it stand more than {layers} layers "
                      "above it, where the tool comes down")

    def _support_room(self, number: int, step: AssemblyStep, brick: Brick, support: Support,
                      cells: dict[Cell, int]) -> None:
        me = step.brick
        x, y, z = support.x, support.y, support.z
        if (x, y, z) not in cells:
            self.fail(number, me, "support", f"no brick at the support cell {(x, y, z)}")
        if support.kind == "bottom":
            if not self._arm_fits_under(cells, x, y, z):
                self.fail(number, me, "support room",
                          f"no room for an arm under {(x, y, z)} (the column must be empty "
                          f"to the plate, or a gap of {self.clearance}+ layers over solid "
                          "bricks)")
            return
        top = max((k for (i, j, k) in cells if (i, j) == (x, y)), default=-1)
        if top != z:
            self.fail(number, me, "support room", f"bricks above the top support {(x, y, z)}")
        if step.skill == "place_down" and (x, y) in set(_footprint(brick)):
            self.fail(number, me, "support room", "a top support where the tool presses")

    def _arm_fits_under(self, cells: dict[Cell, int], x: int, y: int, z: int) -> bool:
        occupied = [k for k in range(z) if (x, y, k) in cells]
        if not occupied:
            return z > 0
        top = max(occupied)
        return z - 1 - top >= self.clearance and len(occupied) == top + 1

    def _stands(self, number: int, me: int, placed: list[int], request: StabilityRequest,
                check: str) -> None:
        if self.checker is not None:
            self.questions.append(_Question(number, me, tuple(sorted(placed)), request, check))

    def answer(self, batch: bool) -> None:
        """Ask the checker every question the steps raised; a structure that falls is a
        problem of its step."""
        if self.checker is None or not self.questions:
            return
        reports = self._batched() if batch else [self._alone(q) for q in self.questions]
        self.evaluations += len(reports)
        for question, report in zip(self.questions, reports, strict=True):
            if not report.stable:
                self.fail(question.step, question.brick, question.check,
                          f"fails ({report.status}; failing bricks {list(report.failing)}) "
                          f"{report.message}")

    def _alone(self, question: _Question) -> StabilityReport:
        """One ``check`` of the structure itself; its failing bricks as design indices."""
        assert self.checker is not None
        indices = question.indices
        sub = self.design.with_bricks([self.design.bricks[k] for k in indices])
        report = self.checker.check(sub, question.request)
        failing = tuple(indices[k] for k in report.failing if 0 <= k < len(indices))
        return report.model_copy(update={"failing": failing})

    def _batched(self) -> list[StabilityReport]:
        checker = self.checker
        assert checker is not None
        variants = [StabilityVariant(bricks=q.indices, request=q.request)
                    for q in self.questions]
        chunks = [variants[start:start + BATCH] for start in range(0, len(variants), BATCH)]
        # the last chunks hold the largest structures, the longest to solve: taken first
        jobs = [partial(check_many, checker, self.design, chunk) for chunk in reversed(chunks)]
        answers = run_side_by_side(jobs, self.workers)
        return [report for chunk in reversed(answers) for report in chunk]


def _press_footprints(step: AssemblyStep) -> list[tuple[int, int, int, int]]:
    """(x, y, h, w) of the step's press, then of each of its options."""
    return [(step.press_x, step.press_y, step.press_h, step.press_w),
            *((o.x, o.y, o.h, o.w) for o in step.press_options)]


def _footprint(brick: Brick) -> list[tuple[int, int]]:
    return [(i, j) for i in range(brick.x, brick.x + brick.h)
            for j in range(brick.y, brick.y + brick.w)]


def _cells_of(bricks: tuple[Brick, ...], placed: list[int]) -> dict[Cell, int]:
    return {(i, j, bricks[k].z): k for k in placed for i, j in _footprint(bricks[k])}


def _pillar(support: Support) -> SupportPillar:
    if support.kind == "top":
        return SupportPillar(x=support.x, y=support.y, top_z=support.z + 1, from_above=True)
    return SupportPillar(x=support.x, y=support.y, top_z=support.z - 1)
