"""The collision world's own pybullet client (DIRECT mode, no module state): its collision
shapes, kept by kind and size, and free bodies made of them, posed by 4x4 world poses.

Bodies are never destroyed while the client lives: a body no longer needed is parked far
below the table (:data:`AWAY`) and reused."""

from __future__ import annotations

import pybullet  # prints its build banner on stderr, not stdout

from p2p_core.robotics.spatial import Array, matrix_to_quaternion

AWAY = (0.0, 0.0, -100.0)


class SimClient:
    def __init__(self) -> None:
        self.id = int(pybullet.connect(pybullet.DIRECT))
        self._shapes: dict[tuple[str, tuple[float, ...]], int] = {}

    def load_urdf(self, path: str, base: Array) -> int:
        """A robot's URDF at its fixed base pose ``base`` (4x4)."""
        position = base[:3, 3]
        quat = matrix_to_quaternion(base[:3, :3])
        return int(pybullet.loadURDF(path, list(position), list(quat), useFixedBase=True,
                                     physicsClientId=self.id))

    def body(self, kind: str, size: tuple[float, ...], where: Array | None = None) -> int:
        """A free body of one primitive (``box``: full sizes; ``cylinder``: radius, height;
        ``sphere``: radius), at ``where`` or else away."""
        body = int(pybullet.createMultiBody(0, self._shape(kind, size), basePosition=AWAY,
                                            physicsClientId=self.id))
        if where is not None:
            self.place(body, where)
        return body

    def _shape(self, kind: str, size: tuple[float, ...]) -> int:
        key = (kind, tuple(round(v, 9) for v in size))
        if key not in self._shapes:
            c = self.id
            if kind == "box":
                shape = pybullet.createCollisionShape(
                    pybullet.GEOM_BOX, halfExtents=[v / 2.0 for v in size], physicsClientId=c)
            elif kind == "cylinder":
                shape = pybullet.createCollisionShape(
                    pybullet.GEOM_CYLINDER, radius=size[0], height=size[1], physicsClientId=c)
            else:
                shape = pybullet.createCollisionShape(
                    pybullet.GEOM_SPHERE, radius=size[0], physicsClientId=c)
            self._shapes[key] = int(shape)
        return self._shapes[key]

    def place(self, body: int, where: Array) -> None:
        pybullet.resetBasePositionAndOrientation(
            body, where[:3, 3].tolist(), matrix_to_quaternion(where[:3, :3]).tolist(),
            physicsClientId=self.id)

    def park(self, body: int) -> None:
        """Out of the way, for reuse."""
        pybullet.resetBasePositionAndOrientation(body, AWAY, (0, 0, 0, 1),
                                                 physicsClientId=self.id)

    def near(self, a: int, b: int, margin_m: float) -> bool:
        """Whether bodies ``a`` and ``b`` come within ``margin_m`` (pybullet's exact query)."""
        return bool(pybullet.getClosestPoints(a, b, margin_m, physicsClientId=self.id))

    def close(self) -> None:
        if self.id >= 0:
            pybullet.disconnect(physicsClientId=self.id)
            self.id = -1
