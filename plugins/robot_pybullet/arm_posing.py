"""The arms' collision bodies posed at many configurations at once, the held brick of the
current scene included (last): world poses, boxes and half extents, and the free *proxy*
body of each in the client, which the exact checks pose one at a time."""

from __future__ import annotations

import numpy as np

from p2p_core.memo import BoundedMemo
from p2p_core.motion.scene import Held
from p2p_core.protocols import Joints
from p2p_core.robotics.spatial import Array
from p2p_plugins.robot_pybullet.bodies import ArmBodies
from p2p_plugins.robot_pybullet.client import SimClient
from p2p_plugins.robot_pybullet.statics import size_key

POSES_KEPT = 64  # body poses of an arm standing still, per configuration


class ArmPoser:
    def __init__(self, sim: SimClient, bodies: list[ArmBodies]):
        self.sim, self.bodies = sim, bodies
        self.held: tuple[Held | None, ...] = (None,) * len(bodies)  # the scene's
        self._proxies = [[sim.body(s.kind, s.size) for s in b.specs] for b in bodies]
        self._held_bodies: dict[tuple[int, tuple[float, float, float]], int] = {}
        self._at_rest: BoundedMemo[tuple[int, tuple[float, ...]],
                                   tuple[object, tuple[Array, Array]]] = BoundedMemo(POSES_KEPT)

    def posed(self, arm: int, qs: Array) -> tuple[Array, Array]:
        """Poses ``(N, B, 4, 4)`` of the arm's bodies, its held box last if any, and tips."""
        poses, tip = self.bodies[arm].poses(qs)
        held = self.held[arm] if arm < len(self.held) else None
        if held is not None:
            poses = np.concatenate([poses, (tip @ held.tool_from_box)[:, None]], axis=1)
        return poses, tip

    def boxes(self, arm: int, poses: Array) -> Array:
        """Axis-aligned boxes ``(N, B, 6)`` around the bodies at ``poses``."""
        bodies = self.bodies[arm]
        out = np.empty((*poses.shape[:2], 6))
        out[:, :len(bodies)] = bodies.boxes(poses[:, :len(bodies)])
        held = self.held[arm]
        if held is not None:
            half = np.abs(poses[:, -1, :3, :3]) @ (np.asarray(held.size) / 2.0)
            centre = poses[:, -1, :3, 3]
            out[:, -1, :3], out[:, -1, 3:] = centre - half, centre + half
        return out

    def halves(self, arm: int) -> Array:
        """Half extents ``(B, 3)`` of boxes around the arm's bodies (held brick last)."""
        halves: Array = self.bodies[arm].half_extents
        held = self.held[arm]
        if held is None:
            return halves
        result: Array = np.concatenate([halves, np.asarray(held.size)[None] / 2.0])
        return result

    def at_rest(self, arm: int, q: Joints, held: object) -> tuple[Array, Array]:
        """Body poses and boxes of an arm standing at ``q`` (the other arm, for checks),
        kept for the last few configurations (an arm at rest is asked for again and again)."""
        key = (arm, tuple(q))
        cached = self._at_rest.get(key)
        if cached is not None and cached[0] is held:
            return cached[1]
        poses, _ = self.posed(arm, np.asarray(q, dtype=float)[None])
        found = (poses[0], self.boxes(arm, poses)[0])
        self._at_rest[key] = (held, found)
        return found

    def proxy(self, arm: int, index: int) -> int:
        """The free body standing in for body ``index`` of the arm (the held brick last)."""
        if index < len(self.bodies[arm]):
            return self._proxies[arm][index]
        held = self.held[arm]
        assert held is not None
        key = (arm, size_key(held.size))
        if key not in self._held_bodies:
            self._held_bodies[key] = self.sim.body("box", held.size)
        return self._held_bodies[key]

    def part(self, arm: int, index: int) -> str | None:
        """'held', 'tool' (end-effector bodies) or None for the arm's other bodies."""
        bodies = self.bodies[arm]
        if index >= len(bodies):
            return "held"
        return "tool" if bodies.links[index] in bodies.end_effector else None

    def count(self, arm: int) -> int:
        """The arm's bodies, its held brick included."""
        return len(self.bodies[arm]) + (self.held[arm] is not None)
