"""RRT-Connect (OMPL 2.x nanobind bindings) in one arm's joint space, world injected.

The state validity checker is the world's ``valid``; the motion validator (a Python
subclass of ``ob.MotionValidator``) checks each straight edge with the world's
``valid_edge``, so edges are checked at the world's displacement resolution rather than
at a fraction of the joint-space extent. Seeding: ``ou.RNG.setSeed`` right before the
planner and its samplers are made, so a fixed seed gives the same tree and path (a query
that runs into its time limit may still differ between runs). Simplification (same RNG):
``rope``, OMPL's ``reduceVertices`` then ``ropeShortcutPath``; or ``max``, ``simplifyMax``
(vertex reduction and shortcuts until no progress). On the fish's 24 queries rope paths were
0.7 % longer in joint space for 28 % of the simplification time (10.2 s with max).
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou

from p2p_core.protocols import PlannerWorld
from p2p_core.robotics.spatial import Array

RRTStatus = Literal["exact", "approximate", "timeout", "invalid_goal", "invalid_start"]

ou.setLogLevel(ou.LogLevel.LOG_NONE)  # OMPL logs to stderr; the status says what happened


@dataclass(frozen=True)
class RRTResult:
    status: RRTStatus
    vertices: Array  # (k, n); the best path found (may end short of the goal)
    time_s: float


class _EdgeValidator(ob.MotionValidator):  # type: ignore[misc]
    def __init__(self, si: Any, world: PlannerWorld, arm: int, dof: int):
        super().__init__(si)
        self.world, self.arm, self.dof = world, arm, dof

    def checkMotion(self, s1: Any, s2: Any, *_: Any) -> bool:
        start = [float(s1[i]) for i in range(self.dof)]
        end = [float(s2[i]) for i in range(self.dof)]
        return self.world.valid_edge(self.arm, start, end)


def plan_rrt(world: PlannerWorld, arm: int, start: Array, goal: Array, *, seed: int,
             time_limit_s: float, range_rad: float, simplify: str = "rope") -> RRTResult:
    began = time.perf_counter()
    lower, upper, _ = world.joint_limits(arm)
    dof = len(lower)
    ou.RNG.setSeed(max(1, seed))
    space = ob.RealVectorStateSpace(dof)
    bounds = ob.RealVectorBounds(dof)
    for k in range(dof):
        bounds.setLow(k, float(lower[k]))
        bounds.setHigh(k, float(upper[k]))
    space.setBounds(bounds)
    si = ob.SpaceInformation(space)
    si.setStateValidityChecker(
        lambda s: world.valid(arm, [s[i] for i in range(dof)]))
    validator = _EdgeValidator(si, world, arm, dof)
    si.setMotionValidator(validator)
    si.setup()
    start_state, goal_state = space.allocState(), space.allocState()
    for k in range(dof):
        start_state[k], goal_state[k] = float(start[k]), float(goal[k])
    # OMPL does not reject an out-of-bounds goal: it burns the whole budget (stack.md).
    if not space.satisfiesBounds(goal_state):
        return RRTResult("invalid_goal", np.asarray([start]), time.perf_counter() - began)
    if not space.satisfiesBounds(start_state):
        return RRTResult("invalid_start", np.asarray([start]), time.perf_counter() - began)
    problem = ob.ProblemDefinition(si)
    problem.setStartAndGoalStates(start_state, goal_state)
    planner = og.RRTConnect(si)
    planner.setRange(range_rad)
    planner.setProblemDefinition(problem)
    planner.setup()
    deadline = time.perf_counter() + time_limit_s
    status = planner.solve(ob.PlannerTerminationCondition(
        lambda: time.perf_counter() > deadline))
    text = str(status)
    if not problem.hasSolution():
        return RRTResult("timeout", np.asarray([start]), time.perf_counter() - began)
    path = problem.getSolutionPath()
    simplifier = og.PathSimplifier(si)
    if simplify == "max":
        simplifier.simplifyMax(path)
    else:
        simplifier.reduceVertices(path)
        simplifier.ropeShortcutPath(path)
    vertices = np.array([[path.getState(k)[j] for j in range(dof)]
                         for k in range(path.getStateCount())])
    exact = "Exact" in text and problem.hasExactSolution()
    result: RRTStatus = "exact" if exact else "approximate"
    if exact:
        vertices[0], vertices[-1] = start, goal
    return RRTResult(result, vertices, time.perf_counter() - began)
