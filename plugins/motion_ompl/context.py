"""What every part of the sequential planner shares: the facts of the task plan in its
world, and the cell's state as the plan goes (where each arm stands, the scene and its
events so far, the support an arm must still back out of).

The planner's parts (:mod:`.interpreter`, :mod:`.transit`, :mod:`.contact_moves`, ...)
each hold the one context of their plan and change it only through what they do: a move
sets its arm's configuration, a scene event changes the tracker's scene.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from p2p_core.artifacts.motion import MotionStatus, SceneEvent
from p2p_core.artifacts.taskplan import SkillCall, TaskPlan
from p2p_core.bricks import BrickDesign
from p2p_core.motion.geometry import (
    brick_box,
    design_footprint,
    design_footprints,
    design_key,
    supply_footprint,
    supply_footprints,
    supply_key,
)
from p2p_core.motion.scene import Box, SceneTracker
from p2p_core.protocols import PlannerWorld
from p2p_core.robotics.cell import Workcell
from p2p_core.robotics.spatial import Array
from p2p_plugins.motion_ompl.failures import PlanFailure
from p2p_plugins.motion_ompl.settings import Settings

Event = Callable[[int, Array], list[SceneEvent]]  # (arm, q at the waypoint) -> its events


@dataclass(frozen=True)
class Contacts:
    """What a skill's tool and held brick may touch, and the scene event at a waypoint.
    ``arms``: the other arm's parts the tools may touch from the transit in (a supported
    press: both tools work side by side on the same bricks)."""

    tool: frozenset[str] = frozenset()
    held: frozenset[str] = frozenset()
    event: Event | None = None
    event_at: str = ""
    arms: frozenset[str] = frozenset()
    # at the skill's last waypoint (a station's slot refilled once the tool has left it)
    finish: Event | None = None


@dataclass
class Trail:
    """How an arm backs out of a contact it ended in: waypoints in reverse, contact sets."""

    names: list[str]
    qs: list[Array]
    contacts: Contacts
    skill: str  # the support skill it backs out of


class PlanContext:
    """One task plan in one world, and the state of the cell as its calls are planned."""

    def __init__(self, world: PlannerWorld, plan: TaskPlan, design: BrickDesign,
                 cell: Workcell, settings: Settings, began: float):
        self.world, self.plan, self.design, self.cell = world, plan, design, cell
        self.settings = settings  # a probe's walk swaps in the probe's (see :mod:`.replay`)
        self.began = began  # the plan's start: one time limit for all its parts
        self.n_arms = len(plan.arms)
        self.q = [np.asarray(q, dtype=float) for q in plan.home_q_rad]
        self.offset = plan.plate_offset_studs
        self.others = [*design_footprints(design, self.offset), *supply_footprints(plan)]
        self.initial = self._initial_boxes()
        # a station's slot as laid out: what each restock puts back, whatever the slot holds
        # now (a pick that failed after its attach still refills it)
        self.slots = {box.key: box for box in self.initial}
        self.tracker = SceneTracker.start(self.n_arms, self.initial)
        self.targets = [self.design_box(i) for i, b in enumerate(design.bricks) if not b.fixed]
        self.trails: list[Trail | None] = [None] * self.n_arms
        self.last_call: list[SkillCall | None] = [None] * self.n_arms
        self.fired: set[tuple[int, str]] = set()  # (skill, waypoint) whose events happened

    def design_box(self, index: int) -> Box:
        brick = self.design.bricks[index]
        size, where = brick_box(self.cell.spec.plate, design_footprint(brick, self.offset))
        return Box(design_key(index, brick), size, where)

    def _initial_boxes(self) -> list[Box]:
        boxes = [self.design_box(i) for i, b in enumerate(self.design.bricks) if b.fixed]
        for brick in self.plan.supply:
            size, where = brick_box(self.cell.spec.plate, supply_footprint(brick))
            boxes.append(Box(supply_key(brick.id), size, where))
        return boxes

    def home(self, arm: int) -> Array:
        return np.asarray(self.plan.home_q_rad[arm], dtype=float)

    # -- the world's scene at this moment ----------------------------------------------------

    def set_scene(self, arm: int, contacts: Contacts) -> None:
        """The scene of now in the world, ``arm`` allowed ``contacts``, the others none."""
        tool = [frozenset[str]() for _ in range(self.n_arms)]
        held = [frozenset[str]() for _ in range(self.n_arms)]
        tool[arm], held[arm] = contacts.tool, contacts.held
        self.world.set_scene(self.tracker.scene([tuple(q) for q in self.q], tool, held))

    def set_free_scene(self, arm: int, arms: frozenset[str]) -> None:
        """The scene of a free move: only the other arm's parts ``arms`` may be touched."""
        self.set_scene(arm, Contacts(tool=arms, held=arms))

    def blocked(self, status: MotionStatus, reason: str, arm: int, q: Array) -> PlanFailure:
        """A collision failure at ``q``, naming what is too close, and the other arm where
        nothing else is (the allocation can then change what that arm does meanwhile)."""
        only_arm = 1 - arm if self.n_arms == 2 and self.clear_but_for_arms(arm, q[None]) \
            else None
        return PlanFailure(status, reason + self._obstacles(arm, q), only_arm)

    def clear_but_for_arms(self, arm: int, qs: Array) -> bool:
        """Whether every configuration ``qs (k, n)`` keeps the margins from all but the
        other arms."""
        return bool(self.world.valid_many(arm, qs, others=False).all())

    def _obstacles(self, arm: int, q: Array) -> str:
        describe = getattr(self.world, "obstacles", None)
        found = describe(arm, q) if describe is not None else []
        return f" (too close: {', '.join(found[:4])})" if found else ""

    def check_time(self) -> None:
        spent = time.perf_counter() - self.began
        if spent > self.settings.total_time_limit_s:
            raise PlanFailure("timeout", f"the planning time limit "
                              f"({self.settings.total_time_limit_s:g} s) ran out")
