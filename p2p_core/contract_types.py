"""The plain types the plugin contract (:mod:`p2p_core.protocols`) speaks in, beside the
artifacts: numpy arrays, joint vectors, the collision world's scene, and the names a planner
and a scheduler must agree on.

They live here, not in the engines that use them (:mod:`p2p_core.robotics.spatial`,
:mod:`p2p_core.motion.scene` re-export them), so that the contract depends on artifacts and
plain types only: a plugin author reads the Protocols without the planners' internals.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace
from functools import cached_property
from typing import Any, Final

import numpy as np
import numpy.typing as npt

Array = npt.NDArray[Any]
Joints = Sequence[float] | Array  # one configuration of an arm, radians

# ``MotionSegment.goal`` of a transit that takes an arm to its home configuration (the task
# plan's ``home_q_rad``), whether to make way for the other arm or as a ``home`` skill: a
# scheduler may let the arm go past such a visit (``p2p_core.tpg.home_skip``), so a planner
# must name exactly these transits so.
HOME_GOAL: Final = "home"


@dataclass(frozen=True, eq=False)
class Box:
    """A static box of the scene (a brick on the plate): ``pose`` a 4x4 world pose."""

    key: str
    size: tuple[float, float, float]
    pose: Array

    @cached_property
    def content(self) -> bytes:
        """Key, size and pose as bytes: what a world's answers are kept by (a scene's
        boxes are the same objects from one scene to the next, so this is worked out once)."""
        return f"{self.key}:{self.size}".encode() + np.asarray(self.pose, dtype=float).tobytes()


@dataclass(frozen=True, eq=False)
class Held:
    """A box moving with an arm's tool: ``tool_from_box`` is its pose in the tool frame."""

    key: str
    size: tuple[float, float, float]
    tool_from_box: Array

    @cached_property
    def content(self) -> bytes:
        return (f"{self.key}:{self.size}".encode()
                + np.asarray(self.tool_from_box, dtype=float).tobytes())

    def world_pose(self, tool: Array) -> Array:
        result: Array = tool @ self.tool_from_box
        return result


@dataclass(frozen=True, eq=False)
class Scene:
    """What a collision world holds at one instant (see :mod:`p2p_core.motion.scene`)."""

    boxes: tuple[Box, ...] = ()
    held: tuple[Held | None, ...] = ()
    arm_q: tuple[tuple[float, ...], ...] = ()
    allowed: tuple[frozenset[str], ...] = ()
    allowed_held: tuple[frozenset[str], ...] = ()

    def with_arm(self, arm: int, q: Sequence[float]) -> Scene:
        arm_q = list(self.arm_q)
        arm_q[arm] = tuple(float(v) for v in q)
        return replace(self, arm_q=tuple(arm_q))

    def with_held(self, held: Sequence[Held | None]) -> Scene:
        return replace(self, held=tuple(held))


__all__ = ["HOME_GOAL", "Array", "Box", "Held", "Joints", "Scene"]
