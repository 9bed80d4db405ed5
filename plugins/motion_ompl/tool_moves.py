"""Small moves of the tool by inverse kinematics: backed off along its axis, lifted, moved
clear; each answer kept (the same back-offs and exits recur: a support's way in and out,
home's legs, the probe's again in the plan, and each costs an inverse-kinematics solve)."""

from __future__ import annotations

from collections.abc import Iterator, MutableMapping
from typing import Any

import numpy as np

from p2p_core.robotics.spatial import Array
from p2p_plugins.motion_ompl.context import PlanContext

MoveKey = tuple[int, bytes, bytes]  # (arm, q, move) as bytes
_UNKNOWN: Any = object()  # a tool move not worked out yet (None: unreachable)


class ToolMoves:
    def __init__(self, context: PlanContext,
                 cache: MutableMapping[MoveKey, Array | None] | None = None):
        self.context = context
        # (arm, q, move) -> moved's answer; may be shared by the planners of a cell
        self.cache: MutableMapping[MoveKey, Array | None] = {} if cache is None else cache

    def moved(self, arm: int, q: Array, move: Array) -> Array | None:
        """The configuration with the tool moved by ``move`` (world metres, orientation kept;
        inverse kinematics from ``q`` alone), or None where there is none: a solution only
        another seed would find is on another branch of the arm, no small move away."""
        key = (arm, np.asarray(q, dtype=float).tobytes(), np.asarray(move, dtype=float).tobytes())
        found = self.cache.get(key, _UNKNOWN)  # one lookup: the cache may be shared
        if found is _UNKNOWN:
            robot = self.context.cell.arms[arm]
            target = robot.fk_world(q)
            target[:3, 3] += move
            result = robot.ik_world(target[None], q[None], reference_only=True)
            found = result.q[0] if bool(result.reachable[0]) else None
            self.cache[key] = found
        return None if found is None else np.array(found)

    def backed_off(self, arm: int, q: Array) -> Array | None:
        """The configuration with the tool moved back along its axis by ``back_off_m``
        (inverse kinematics nearest ``q``), or None where there is none."""
        axis = self.context.cell.arms[arm].fk_world(q)[:3, 2]
        return self.moved(arm, q, -axis * self.context.settings.back_off_m)

    def lifts(self) -> list[Array]:
        """Straight up by each of ``entry_lifts_m``."""
        return [np.array([0.0, 0.0, d]) for d in self.context.settings.entry_lifts_m]

    def free_pose(self, arm: int, q: Array, moves: list[Array]) -> Array | None:
        """The first configuration with the tool moved by one of ``moves`` (world metres,
        orientation kept; inverse kinematics nearest ``q``) that keeps the margins."""
        return next(self.free_poses(arm, q, moves), None)

    def free_poses(self, arm: int, q: Array, moves: list[Array]) -> Iterator[Array]:
        """The configurations with the tool moved by each of ``moves`` in turn that keep
        the margins in the current scene (worked out one at a time, as they are asked for)."""
        for move in moves:
            moved = self.moved(arm, q, move)
            if moved is not None and self.context.world.valid(arm, moved):
                yield moved
