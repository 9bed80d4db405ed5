"""Free moves (*transits*) between skills: from where the arm is to a skill's first
waypoint, or home to make way, with only the other arm's named parts allowed.

Strategies are tried in order, cheapest first; each answers with a :class:`Route` (its
path and the status of its segment) or None where it does not serve:

1. straight in joint space, where that edge is collision-free;
2. through the home configuration (high above the plate, clear of the build area),
   backing the tool out along its own axis first or in along it last where needed;
3. through a path planned earlier in this plan (:class:`.experience.PathLibrary`);
4. RRT-Connect, which always answers: a failed query's route carries its status.
"""

from __future__ import annotations

import itertools
import time
from collections import Counter
from dataclasses import dataclass
from typing import Literal

import numpy as np

from p2p_core.artifacts.motion import MotionStatus
from p2p_core.artifacts.taskplan import SkillCall
from p2p_core.robotics.spatial import Array
from p2p_plugins.motion_ompl.context import Contacts, PlanContext
from p2p_plugins.motion_ompl.experience import PathLibrary
from p2p_plugins.motion_ompl.failures import PlanFailure
from p2p_plugins.motion_ompl.rrt import plan_rrt
from p2p_plugins.motion_ompl.segments import SegmentBuilder
from p2p_plugins.motion_ompl.timer import PathTimer
from p2p_plugins.motion_ompl.tool_moves import ToolMoves

Strategy = Literal["straight", "via_home", "reused", "planned"]


@dataclass(frozen=True)
class Route:
    """A strategy's path ``(k, n)`` from start to goal and its segment's status; a
    ``reason`` where it failed. ``smooth``: timed along a spline; ``checked``: that timing
    is checked again against the world (a spline leaves the checked polyline)."""

    strategy: Strategy
    status: MotionStatus
    vertices: Array
    smooth: bool = False
    checked: bool = True
    note: str = ""  # the segment's message where its caller gives none
    reason: str = ""


class Transit:
    def __init__(self, context: PlanContext, timer: PathTimer, segments: SegmentBuilder,
                 moves: ToolMoves, seed: int):
        self.context, self.timer, self.segments, self.moves = context, timer, segments, moves
        self.seed = seed
        self.library = PathLibrary()  # this part's planned paths, tried before a new query
        self.counts: Counter[Strategy] = Counter()  # transits each strategy served
        self.queries = 0  # RRT-Connect queries so far: each has its own seed
        self.first_call = 0  # the part's first skill call (in id order): its RRT seeds
        self.strategies = (self._straight, self._via_home, self._reused, self._planned)

    def move(self, call: SkillCall, goal: Array, goal_name: str, arms: frozenset[str],
             message: str = "") -> None:
        """``call``'s arm from where it stands to ``goal``, touching only ``arms``; raises
        :class:`PlanFailure` where the goal or the start is in collision or no route is
        found. A probe only checks both ends."""
        context = self.context
        arm = call.arm
        start = context.q[arm]
        free = Contacts(tool=arms, held=arms)
        context.set_scene(arm, free)
        if np.allclose(start, goal, atol=1e-9):
            return
        world = context.world
        if not world.valid(arm, goal):
            raise context.blocked("invalid_goal", f"waypoint {goal_name} is in collision",
                                  arm, goal)
        if not world.valid(arm, start):
            raise context.blocked("invalid_start", "the arm's current configuration is in "
                                  "collision", arm, start)
        if context.settings.probe:
            context.q[arm] = goal
            return
        began = time.perf_counter()
        route = self._route(arm, start, goal, goal_name)
        if route.reason:
            raise PlanFailure(route.status, route.reason)
        self.counts[route.strategy] += 1
        timed = (self.timer.free_checked(arm, route.vertices, route.smooth) if route.checked
                 else self.timer.free(arm, route.vertices))
        self.segments.add_timed(call, timed, kind="transit", status=route.status,
                                contacts=free, began=began, pieces=len(route.vertices) - 1,
                                goal=goal_name, message=message or route.note)
        context.q[arm] = goal

    def _route(self, arm: int, start: Array, goal: Array, goal_name: str) -> Route:
        for strategy in self.strategies:
            route = strategy(arm, start, goal, goal_name)
            if route is not None:
                return route
        raise AssertionError("RRT-Connect answers every query")

    # -- the strategies, in the order they are tried ----------------------------------------

    def _straight(self, arm: int, start: Array, goal: Array, _: str) -> Route | None:
        if not self.context.world.valid_edge(arm, start, goal):
            return None
        return Route("straight", "straight", np.stack([start, goal]), checked=False)

    def _via_home(self, arm: int, start: Array, goal: Array, _: str) -> Route | None:
        """A path through the home configuration when its straight legs are free, backing
        the tool out along its own axis first (and in along it last) where needed: home is
        high above the plate, clear of the build area, and often all a blocked move needs
        (tried before RRT-Connect, which costs far more)."""
        home = self.context.home(arm)
        if not self.context.world.valid(arm, home):
            return None
        found = None
        if self._free_path(arm, [start, home, goal]):  # before any back-off (an IK solve each)
            found = np.stack([start, home, goal])
        else:
            leave, enter = self.moves.backed_off(arm, start), self.moves.backed_off(arm, goal)
            for path in ([start, leave, home, goal], [start, home, enter, goal],
                         [start, leave, home, enter, goal]):
                if self._free_path(arm, path):
                    found = np.stack([q for q in path if q is not None])
                    break
        if found is None:
            return None
        return Route("via_home", "exact", found, note="via the home configuration")

    def _free_path(self, arm: int, path: list[Array | None]) -> bool:
        """Whether every vertex of ``path`` exists, no two in a row are the same, and its
        inner vertices and its edges are collision-free."""
        world = self.context.world
        points = [q for q in path if q is not None]
        if len(points) != len(path) or any(
                np.allclose(a, b) for a, b in itertools.pairwise(points)):
            return False
        return all(world.valid(arm, q) for q in points[1:-1]) and all(
            world.valid_edge(arm, a, b) for a, b in itertools.pairwise(points))

    def _reused(self, arm: int, start: Array, goal: Array, _: str) -> Route | None:
        vertices = self.library.reuse(self.context.world, arm, start, goal)
        if vertices is None:
            return None
        self.library.add(arm, vertices)
        return Route("reused", "exact", vertices, smooth=True,
                     note="through a path planned earlier in this plan")

    def _planned(self, arm: int, start: Array, goal: Array, goal_name: str) -> Route:
        self.queries += 1
        settings = self.context.settings
        result = plan_rrt(self.context.world, arm, start, goal,
                          seed=self.seed * 100_003 + self.first_call * 1_000 + self.queries,
                          time_limit_s=settings.rrt_time_limit_s,
                          range_rad=settings.rrt_range_rad, simplify=settings.simplify)
        if result.status != "exact":
            return Route("planned", result.status, result.vertices,
                         reason=f"RRT-Connect found no path to waypoint {goal_name} in "
                                f"{result.time_s:.2f} s")
        self.library.add(arm, result.vertices)
        return Route("planned", "exact", result.vertices, smooth=True)
