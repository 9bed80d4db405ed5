"""Which body pairs the checks look at in a scene: a skill's contact sets are not checked
at all, nor the links that never move; kept per scene content and contact sets."""

from __future__ import annotations

import numpy as np

from p2p_core.memo import BoundedMemo
from p2p_core.motion.scene import Scene, arm_part
from p2p_core.robotics.spatial import Array
from p2p_plugins.robot_pybullet.arm_posing import ArmPoser
from p2p_plugins.robot_pybullet.statics import StaticObjects

MASKS_KEPT = 4096  # contact masks per scene content and contact sets (a few kB each)


class ContactMasks:
    def __init__(self, poser: ArmPoser, statics: StaticObjects):
        self.poser, self.statics = poser, statics
        self.n_arms = len(poser.bodies)
        self.env: list[Array] = []  # per arm, (B, M): arm body vs static object
        self.cross: dict[tuple[int, int], Array] = {}  # per arm pair, (Ba, Bb)
        self._kept: BoundedMemo[object, tuple[list[Array], dict[tuple[int, int], Array]]] = \
            BoundedMemo(MASKS_KEPT)

    def update(self, scene: Scene) -> None:
        """The masks of ``scene`` (its held bricks already on the poser, its boxes in the
        static objects)."""
        self.scene = scene
        counts = [self.poser.count(a) for a in range(self.n_arms)]
        key = (tuple(counts), scene.allowed, scene.allowed_held, self.statics.keys)
        if key not in self._kept:
            self._kept[key] = (
                [self._env_mask(a, counts[a]) for a in range(self.n_arms)],
                {(a, b): self._cross_mask(a, counts[a], b, counts[b])
                 for a in range(self.n_arms) for b in range(self.n_arms) if a != b})
        self.env, self.cross = self._kept[key]

    def _allowed(self, arm: int, part: str) -> frozenset[str]:
        sets = self.scene.allowed if part == "tool" else self.scene.allowed_held
        return sets[arm] if arm < len(sets) else frozenset()

    def _env_mask(self, arm: int, n_bodies: int) -> Array:
        """(B, M) which (arm body, static object) pairs are checked at all."""
        bodies = self.poser.bodies[arm]
        objects = self.statics.objects
        mask = np.ones((n_bodies, len(objects)), dtype=bool)
        for b in range(n_bodies):
            if b < len(bodies) and bodies.links[b] in bodies.static_links:
                mask[b] = False
                continue
            part = self.poser.part(arm, b)
            if part is not None:
                allowed = self._allowed(arm, part)
                mask[b] = [s.key not in allowed for s in objects]
        return mask

    def _cross_mask(self, arm: int, n_a: int, other: int, n_b: int) -> Array:
        """(Ba, Bb) which body pairs of two arms are checked (handover contacts excepted)."""
        mask = np.ones((n_a, n_b), dtype=bool)
        for a in range(n_a):
            part_a = self.poser.part(arm, a)
            if part_a is None:
                continue
            for b in range(n_b):
                part_b = self.poser.part(other, b)
                if part_b is None:
                    continue
                if (arm_part(other, part_b) in self._allowed(arm, part_a)
                        or arm_part(arm, part_a) in self._allowed(other, part_b)):
                    mask[a, b] = False
        return mask
