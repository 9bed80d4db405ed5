"""What an arm is too close to, by name, for failure messages (not on any hot path)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from p2p_core.protocols import Joints

if TYPE_CHECKING:
    from p2p_plugins.robot_pybullet.world import PybulletWorld


def obstacles(world: PybulletWorld, arm: int, q: Joints) -> list[str]:
    """Names of what the arm at ``q`` is too close to: static objects, the other arms,
    its own links."""
    poser, sim, margin = world.poser, world.sim, world.scene_margin_m
    poses, _ = poser.posed(arm, np.asarray(q, dtype=float)[None])
    found: list[str] = []
    env = world.masks.env[arm]
    bodies = world.bodies[arm]
    for b in range(poses.shape[1]):
        body = poser.proxy(arm, b)
        sim.place(body, poses[0, b])
        label = "held brick" if b >= len(bodies) else bodies.links[b]
        for m, static in enumerate(world.statics.objects):
            if env[b, m] and sim.near(body, static.body, margin):
                found.append(f"{label} vs {static.key}")
    for other in range(world.n_arms):
        if other != arm and not world.valid_pair(
                *((q, world.scene.arm_q[other]) if arm == 0 else
                  (world.scene.arm_q[other], q))):
            found.append(f"arm {world.cell.arms[other].name}")
    for a, b in world.configurations.self_pairs[arm]:
        if sim.near(poser.proxy(arm, a), poser.proxy(arm, b), margin):
            found.append(f"{bodies.links[a]} vs {bodies.links[b]} (self)")
    return found
