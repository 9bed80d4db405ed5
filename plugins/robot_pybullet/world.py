"""The pybullet collision world of a workcell: implements :class:`CollisionWorld`.

The world owns one pybullet client in DIRECT mode (no module state). It loads the cell's
robot URDFs at their base poses (the simulation of a later stage drives these), the plate
and the table as boxes, and one box per brick of the current scene.

Collision queries do not move the loaded robots: every collision primitive of an arm also
exists as a free *proxy* body, posed from the chain's forward kinematics in numpy
(:mod:`.bodies`), so that many configurations can be culled at once on their bounding boxes
and only the body pairs that come near reach pybullet's exact distance query
(``getClosestPoints`` with the margin as its threshold).

:class:`PybulletWorld` answers the protocol and keeps repeated answers; the work is done
by one module each: the client and its bodies (:mod:`.client`), the static objects
(:mod:`.statics`), posing the arms (:mod:`.arm_posing`), which pairs are checked
(:mod:`.masks`), configurations (:mod:`.configurations`), straight motions (:mod:`.edges`),
arm against arm (:mod:`.pairs`) and what is too close (:mod:`.diagnostics`).
"""

from __future__ import annotations

import contextlib

import numpy as np

from p2p_core.motion.limits import chain_lever_arms, urdf_velocity_limits
from p2p_core.motion.scene import Scene
from p2p_core.protocols import Joints
from p2p_core.robotics.cell import Workcell
from p2p_core.robotics.spatial import Array
from p2p_plugins.robot_pybullet.answers import Answers, joints_key
from p2p_plugins.robot_pybullet.arm_posing import ArmPoser
from p2p_plugins.robot_pybullet.bodies import ArmBodies
from p2p_plugins.robot_pybullet.client import AWAY, SimClient
from p2p_plugins.robot_pybullet.configurations import ConfigurationCheck
from p2p_plugins.robot_pybullet.diagnostics import obstacles
from p2p_plugins.robot_pybullet.edges import COARSE_SAMPLES, EdgeCheck
from p2p_plugins.robot_pybullet.masks import MASKS_KEPT, ContactMasks
from p2p_plugins.robot_pybullet.pairs import PairCheck
from p2p_plugins.robot_pybullet.statics import TABLE_THICKNESS_M, StaticObjects

# Anything an arm holds reaches at most this far past its tool centre point (a 2x8 brick
# held at one end): bounds the held brick in the lever arms.
HELD_REACH_M = 0.08

__all__ = ["AWAY", "COARSE_SAMPLES", "HELD_REACH_M", "MASKS_KEPT", "TABLE_THICKNESS_M",
           "PybulletWorld"]


class PybulletWorld:
    """Collision world of one cell. Call :meth:`close` (or use ``with``) to free the client."""

    def __init__(self, cell: Workcell, *, scene_margin_m: float = 0.004,
                 arm_margin_m: float = 0.004, resolution_m: float = 0.004):
        self.cell = cell
        self.name = cell.name
        self.n_arms = len(cell.arms)
        self.scene_margin_m = scene_margin_m
        self.arm_margin_m = arm_margin_m
        self.resolution_m = resolution_m
        self.sim = SimClient()
        self.bodies = [ArmBodies(arm) for arm in cell.arms]
        self.robots = [self._load_robot(index) for index in range(self.n_arms)]
        self.poser = ArmPoser(self.sim, self.bodies)
        self._velocity = [urdf_velocity_limits(self._urdf(i), a.chain.joint_names)
                          for i, a in enumerate(cell.arms)]
        self._levers = [chain_lever_arms(a.chain, HELD_REACH_M) for a in cell.arms]
        self.statics = StaticObjects(self.sim, cell)
        self.masks = ContactMasks(self.poser, self.statics)
        self.configurations = ConfigurationCheck(self.sim, self.poser, self.statics,
                                                 self.masks, scene_margin_m, arm_margin_m)
        self.edges = EdgeCheck(self.valid_many, self._levers, resolution_m)
        self.pairs = PairCheck(self.sim, self.poser, self.masks)
        self.scene = Scene(held=(None,) * self.n_arms,
                           arm_q=tuple(tuple(a.home_q) for a in cell.arms),
                           allowed=(frozenset(),) * self.n_arms,
                           allowed_held=(frozenset(),) * self.n_arms)
        self.checks = 0
        self._answers = Answers()  # repeated valid / valid_motion / valid_edge queries
        self.set_scene(self.scene)

    @property
    def client(self) -> int:
        """The pybullet client id (-1 once closed)."""
        return self.sim.id

    # -- set-up -------------------------------------------------------------------------------

    def _urdf(self, index: int) -> str:
        root = self.cell.path.parent if self.cell.path is not None else None
        path = self.cell.spec.robots[index].urdf
        return str(root / path) if root is not None else path

    def _load_robot(self, index: int) -> int:
        return self.sim.load_urdf(self._urdf(index), self.cell.arms[index].base)

    def close(self) -> None:
        self.sim.close()

    def __enter__(self) -> PybulletWorld:
        return self

    def __exit__(self, *_: object) -> None:
        self.close()

    def __del__(self) -> None:  # the client is a process resource: free it with the object
        with contextlib.suppress(Exception):  # at interpreter exit pybullet may be gone
            self.close()

    # -- CollisionWorld: facts ------------------------------------------------------------------

    def joint_names(self, arm: int) -> tuple[str, ...]:
        return self.cell.arms[arm].chain.joint_names

    def joint_limits(self, arm: int) -> tuple[Array, Array, Array]:
        chain = self.cell.arms[arm].chain
        return chain.lower.copy(), chain.upper.copy(), self._velocity[arm].copy()

    def tool_pose(self, arm: int, q: Joints) -> Array:
        result: Array = self.cell.arms[arm].fk_world(np.asarray(q, dtype=float))
        return result

    def lever_arms(self, arm: int) -> Array:
        return self._levers[arm].copy()

    def body_points(self, arm: int, qs: Array) -> Array:
        """Corners ``(N, P, 3)`` of boxes around every collision body of the arm (the held
        brick of the current scene included) at each configuration."""
        qs = np.atleast_2d(np.asarray(qs, dtype=float))
        corners, tip = self.bodies[arm].corner_points(qs)
        held = self.scene.held[arm]
        if held is None:
            result: Array = corners
            return result
        half = np.asarray(held.size) / 2.0
        signs = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)])
        local = held.tool_from_box @ np.concatenate([signs * half, np.ones((8, 1))], 1).T
        extra = np.einsum("nij,jk->nki", tip, local)[..., :3]
        return np.concatenate([corners, extra], axis=1)

    def link_boxes(self, arm: int, qs: Array) -> Array:
        poses, _ = self.poser.posed(arm, np.atleast_2d(np.asarray(qs, dtype=float)))
        return self.poser.boxes(arm, poses)

    # -- CollisionWorld: scene ------------------------------------------------------------------

    def set_scene(self, scene: Scene) -> None:
        self.statics.update(scene)
        self.scene = scene
        self.poser.held = scene.held
        self._answers.new_scene()
        self.configurations.others = [self.poser.at_rest(arm, scene.arm_q[arm], scene.held[arm])
                                      for arm in range(self.n_arms)]
        self.masks.update(scene)

    # -- CollisionWorld: queries ----------------------------------------------------------------

    def valid(self, arm: int, q: Joints) -> bool:
        return self._answers.get(self.scene, ("valid", arm, *joints_key(q)), lambda: bool(
            self.valid_many(arm, np.asarray(q, dtype=float)[None])[0]))

    def valid_many(self, arm: int, qs: Array, others: bool = True) -> Array:
        ok = self.configurations.valid_many(arm, qs, others)
        self.checks += len(ok)
        return ok

    def valid_motion(self, arm: int, q0: Joints, q1: Joints,
                     others: bool = True) -> tuple[bool, float]:
        return self._answers.get(self.scene, ("motion", arm, others, *joints_key(q0, q1)),
                                 lambda: self.edges.first_blocked(arm, q0, q1, others))

    def valid_edge(self, arm: int, q0: Joints, q1: Joints, others: bool = True) -> bool:
        return self._answers.get(self.scene, ("edge", arm, others, *joints_key(q0, q1)),
                                 lambda: self.edges.free(arm, q0, q1, others))

    def valid_pair(self, qa: Joints, qb: Joints,
                   margin_m: float | None = None) -> bool:
        return bool(self.valid_pairs(np.asarray(qa, dtype=float)[None],
                                     np.asarray(qb, dtype=float)[None], margin_m)[0])

    def valid_pairs(self, qa: Array, qb: Array, margin_m: float | None = None) -> Array:
        margin = self.arm_margin_m if margin_m is None else margin_m
        ok = self.pairs.valid_pairs(qa, qb, margin)
        self.checks += len(ok)
        return ok

    # -- diagnostics ----------------------------------------------------------------------------

    def obstacles(self, arm: int, q: Joints) -> list[str]:
        """Names of what the arm at ``q`` is too close to (for failure messages)."""
        return obstacles(self, arm, q)
