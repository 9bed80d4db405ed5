"""What a collision world holds at one instant, and how motion-plan events change it.

:class:`Scene` is what :meth:`p2p_core.protocols.CollisionWorld.set_scene` receives: the
static boxes on the plate, the box each arm holds (fixed in its tool frame), where each arm
stands (an obstacle for the others) and, per arm, the keys its tool (``allowed``) and its
held brick (``allowed_held``) may touch: a skill's contact sets
(:mod:`p2p_core.motion.geometry`); ``arm{a}:tool`` / ``arm{a}:held`` name another arm's
tool and held brick (a handover, a supported press).

:class:`Box`, :class:`Held` and :class:`Scene` are defined in :mod:`p2p_core.contract_types`
(the plugin contract's types) and imported from here as before.

:class:`SceneTracker` replays :class:`~p2p_core.artifacts.motion.SceneEvent` s in order.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field

import numpy as np

from p2p_core.artifacts.motion import Pose, SceneBox, SceneEvent
from p2p_core.contract_types import Box as Box
from p2p_core.contract_types import Held as Held
from p2p_core.contract_types import Scene as Scene
from p2p_core.robotics.spatial import (
    Array,
    invert,
    matrix_to_quaternion,
    pose,
    quaternion_to_matrix,
)


def arm_part(arm: int, part: str) -> str:
    """Key of another arm's part in an ``allowed`` set: ``arm1:tool``, ``arm1:held``."""
    return f"arm{arm}:{part}"


# -- artifact <-> arrays ------------------------------------------------------------------------


def pose_to_matrix(value: Pose) -> Array:
    return pose(quaternion_to_matrix(value.quaternion_xyzw), value.position_m)


def matrix_to_pose(matrix: Array) -> Pose:
    quat = matrix_to_quaternion(matrix[:3, :3])
    return Pose(position_m=(float(matrix[0, 3]), float(matrix[1, 3]), float(matrix[2, 3])),
                quaternion_xyzw=(float(quat[0]), float(quat[1]), float(quat[2]),
                                 float(quat[3])))


def box_from_artifact(box: SceneBox) -> Box:
    return Box(box.key, box.size_m, pose_to_matrix(box.pose))


def restocked_box(event: SceneEvent) -> Box:
    """The fresh brick a ``restock`` event puts back in a station's slot."""
    assert event.kind == "restock" and event.size_m is not None
    return Box(event.key, event.size_m, pose_to_matrix(event.world_pose))


def box_to_artifact(box: Box) -> SceneBox:
    return SceneBox(key=box.key, size_m=box.size, pose=matrix_to_pose(box.pose))


# -- replay -------------------------------------------------------------------------------------


@dataclass
class SceneTracker:
    """The scene as events happen: static boxes by key, and what each arm holds."""

    n_arms: int
    boxes: dict[str, Box] = field(default_factory=dict)
    held: list[Held | None] = field(default_factory=list)

    @classmethod
    def start(cls, n_arms: int, boxes: Iterable[Box]) -> SceneTracker:
        tracker = cls(n_arms)
        tracker.boxes = {b.key: b for b in boxes}
        tracker.held = [None] * n_arms
        return tracker

    def copy(self) -> SceneTracker:
        return SceneTracker(self.n_arms, dict(self.boxes), list(self.held))

    def scene(self, arm_q: Sequence[Sequence[float]],
              allowed: Sequence[Iterable[str]] | None = None,
              allowed_held: Sequence[Iterable[str]] | None = None) -> Scene:
        none = tuple(frozenset[str]() for _ in range(self.n_arms))
        tool = tuple(frozenset(a) for a in allowed) if allowed is not None else none
        held = tuple(frozenset(a) for a in allowed_held) if allowed_held is not None else none
        return Scene(tuple(self.boxes.values()), tuple(self.held),
                     tuple(tuple(float(v) for v in q) for q in arm_q), tool, held)

    def scene_moving(self, arm_q: Sequence[Sequence[float]], arm: int,
                     allowed: Iterable[str], allowed_held: Iterable[str]) -> Scene:
        """The scene with one arm's contact sets (the arm that moves), the others' empty."""
        tool = [frozenset[str]() for _ in range(self.n_arms)]
        held = [frozenset[str]() for _ in range(self.n_arms)]
        tool[arm], held[arm] = frozenset(allowed), frozenset(allowed_held)
        return self.scene(arm_q, tool, held)

    def attach(self, arm: int, object_key: str, new_key: str, tool: Array) -> SceneEvent:
        """Box ``object_key`` joins ``arm``'s tool (``tool``: the tool pose now)."""
        box = self.boxes.pop(object_key)
        held = Held(new_key, box.size, invert(tool) @ box.pose)
        self.held[arm] = held
        return SceneEvent(kind="attach", object=object_key, key=new_key, arm=arm,
                          tool_from_object=matrix_to_pose(held.tool_from_box),
                          world_pose=matrix_to_pose(box.pose))

    def restock(self, arm: int, box: Box) -> SceneEvent:
        """A fresh brick in a station's slot (``arm`` picked there and has left)."""
        self.boxes[box.key] = box
        return SceneEvent(kind="restock", object=box.key, key=box.key, arm=arm,
                          world_pose=matrix_to_pose(box.pose),
                          size_m=tuple(float(v) for v in box.size))

    def detach(self, arm: int, tool: Array) -> SceneEvent:
        held = self._holding(arm)
        world = held.world_pose(tool)
        self.boxes[held.key] = Box(held.key, held.size, world)
        self.held[arm] = None
        return SceneEvent(kind="detach", object=held.key, key=held.key, arm=arm,
                          world_pose=matrix_to_pose(world))

    def handover(self, arm: int, to_arm: int, tool: Array, to_tool: Array) -> SceneEvent:
        held = self._holding(arm)
        world = held.world_pose(tool)
        moved = Held(held.key, held.size, invert(to_tool) @ world)
        self.held[arm], self.held[to_arm] = None, moved
        return SceneEvent(kind="handover", object=held.key, key=held.key, arm=arm,
                          to_arm=to_arm, tool_from_object=matrix_to_pose(moved.tool_from_box),
                          world_pose=matrix_to_pose(world))

    def apply(self, event: SceneEvent) -> None:
        """Replay a recorded event (its poses are in the event)."""
        if event.kind == "attach":
            box = self.boxes.pop(event.object)
            assert event.tool_from_object is not None
            self.held[event.arm] = Held(event.key, box.size,
                                        pose_to_matrix(event.tool_from_object))
        elif event.kind == "detach":
            held = self._holding(event.arm)
            self.boxes[event.key] = Box(event.key, held.size, pose_to_matrix(event.world_pose))
            self.held[event.arm] = None
        elif event.kind == "restock":
            self.boxes[event.key] = restocked_box(event)
        else:
            held = self._holding(event.arm)
            assert event.to_arm is not None and event.tool_from_object is not None
            self.held[event.arm] = None
            self.held[event.to_arm] = Held(event.key, held.size,
                                           pose_to_matrix(event.tool_from_object))

    def _holding(self, arm: int) -> Held:
        held = self.held[arm]
        if held is None:
            raise ValueError(f"arm {arm} holds nothing to release")
        return held


def pose_error(a: Array, b: Array) -> tuple[float, float]:
    """Position (m) and rotation (rad) difference of two poses."""
    position = float(np.linalg.norm(a[:3, 3] - b[:3, 3]))
    relative = a[:3, :3].T @ b[:3, :3]
    angle = float(np.arccos(np.clip((np.trace(relative) - 1.0) / 2.0, -1.0, 1.0)))
    return position, angle
