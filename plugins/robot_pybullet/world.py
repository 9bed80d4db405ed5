"""The pybullet collision world of a workcell: implements :class:`CollisionWorld`.

The world owns one pybullet client in DIRECT mode (no module state). It loads the cell's
robot URDFs at their base poses (the simulation of a later stage drives these), the plate
and the table as boxes, and one box per brick of the current scene.

Collision queries do not move the loaded robots: every collision primitive of an arm also
exists as a free *proxy* body, posed from the chain's forward kinematics in numpy
(:mod:`.bodies`), so that many configurations can be culled at once on their bounding boxes
and only the body pairs that come near reach pybullet's exact distance query
(``getClosestPoints`` with the margin as its threshold).
"""

from __future__ import annotations

import contextlib
from dataclasses import dataclass

import numpy as np
import pybullet  # prints its build banner on stderr, not stdout

from p2p_core.memo import BoundedMemo
from p2p_core.motion.geometry import PLATE, TABLE
from p2p_core.motion.limits import chain_lever_arms, urdf_velocity_limits
from p2p_core.motion.scene import Box, Scene, arm_part
from p2p_core.motion.timing import displacement_bound, samples_needed
from p2p_core.protocols import Joints
from p2p_core.robotics.cell import Workcell
from p2p_core.robotics.spatial import (
    Array,
    box_of_box,
    boxes_overlap,
    matrix_to_quaternion,
    near_body_pairs,
    pose,
    unique_rows,
)
from p2p_plugins.robot_pybullet.answers import Answers, joints_key
from p2p_plugins.robot_pybullet.bodies import ArmBodies, obb_overlap, quaternions

AWAY = (0.0, 0.0, -100.0)
TABLE_THICKNESS_M = 0.02
# Anything an arm holds reaches at most this far past its tool centre point (a 2x8 brick
# held at one end): bounds the held brick in the lever arms.
HELD_REACH_M = 0.08


COARSE_SAMPLES = 8  # samples of an edge checked before the rest (valid_motion)
MASKS_KEPT = 4096  # contact masks per scene content and contact sets (a few kB each)
POSES_KEPT = 64  # body poses of an arm standing still, per configuration


class _Placements:
    """Positions and quaternions (as lists, what pybullet takes) of bodies ``(N, B, 4, 4)``,
    worked out for all of them at once rather than body by body."""

    def __init__(self, poses: Array):
        self.positions: list[list[list[float]]] = poses[..., :3, 3].tolist()
        self.quaternions: list[list[list[float]]] = quaternions(poses[..., :3, :3]).tolist()


@dataclass
class _Static:
    key: str
    body: int
    size: tuple[float, float, float]
    box: Array
    source: Box | None = None  # the scene box it was last placed from
    pose: Array | None = None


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
        self.client = pybullet.connect(pybullet.DIRECT)
        self.bodies = [ArmBodies(arm) for arm in cell.arms]
        self.robots = [self._load_robot(index) for index in range(self.n_arms)]
        self._shape_cache: dict[tuple[str, tuple[float, ...]], int] = {}
        self._proxies = [[self._body(s.kind, s.size) for s in b.specs] for b in self.bodies]
        self._self_pairs = [np.asarray(b.self_pairs(), dtype=int).reshape(-1, 2)
                            for b in self.bodies]
        self._velocity = [urdf_velocity_limits(self._urdf(i), a.chain.joint_names)
                          for i, a in enumerate(cell.arms)]
        self._levers = [chain_lever_arms(a.chain, HELD_REACH_M) for a in cell.arms]
        self._fixed = self._surfaces()
        self._bricks: dict[str, _Static] = {}
        self._pool: dict[tuple[float, float, float], list[int]] = {}
        self._held_bodies: dict[tuple[int, tuple[float, float, float]], int] = {}
        self.scene = Scene(held=(None,) * self.n_arms,
                           arm_q=tuple(tuple(a.home_q) for a in cell.arms),
                           allowed=(frozenset(),) * self.n_arms,
                           allowed_held=(frozenset(),) * self.n_arms)
        self._others: list[tuple[Array, Array]] = []
        self._pose_cache: BoundedMemo[tuple[int, tuple[float, ...]],
                                      tuple[object, tuple[Array, Array]]] = BoundedMemo(
            POSES_KEPT)
        self._mask_cache: BoundedMemo[object, tuple[list[Array], dict[tuple[int, int], Array]]] = \
            BoundedMemo(MASKS_KEPT)
        self.checks = 0
        self._answers = Answers()  # repeated valid / valid_motion / valid_edge queries
        self.set_scene(self.scene)

    # -- set-up -------------------------------------------------------------------------------

    def _urdf(self, index: int) -> str:
        root = self.cell.path.parent if self.cell.path is not None else None
        path = self.cell.spec.robots[index].urdf
        return str(root / path) if root is not None else path

    def _load_robot(self, index: int) -> int:
        arm = self.cell.arms[index]
        position = arm.base[:3, 3]
        quat = matrix_to_quaternion(arm.base[:3, :3])
        return int(pybullet.loadURDF(self._urdf(index), list(position), list(quat),
                                     useFixedBase=True, physicsClientId=self.client))

    def _shape(self, kind: str, size: tuple[float, ...]) -> int:
        key = (kind, tuple(round(v, 9) for v in size))
        if key not in self._shape_cache:
            c = self.client
            if kind == "box":
                shape = pybullet.createCollisionShape(
                    pybullet.GEOM_BOX, halfExtents=[v / 2.0 for v in size], physicsClientId=c)
            elif kind == "cylinder":
                shape = pybullet.createCollisionShape(
                    pybullet.GEOM_CYLINDER, radius=size[0], height=size[1], physicsClientId=c)
            else:
                shape = pybullet.createCollisionShape(
                    pybullet.GEOM_SPHERE, radius=size[0], physicsClientId=c)
            self._shape_cache[key] = int(shape)
        return self._shape_cache[key]

    def _body(self, kind: str, size: tuple[float, ...], where: Array | None = None) -> int:
        body = int(pybullet.createMultiBody(0, self._shape(kind, size), basePosition=AWAY,
                                            physicsClientId=self.client))
        if where is not None:
            self._place(body, where)
        return body

    def _place(self, body: int, where: Array) -> None:
        pybullet.resetBasePositionAndOrientation(
            body, where[:3, 3].tolist(), matrix_to_quaternion(where[:3, :3]).tolist(),
            physicsClientId=self.client)

    def _surfaces(self) -> list[_Static]:
        plate, table = self.cell.spec.plate, self.cell.spec.table
        side = np.asarray(plate.size_studs) * plate.stud_pitch_m
        plate_size = (float(side[0]), float(side[1]), plate.thickness_m)
        plate_pose = pose(None, [plate.center_m[0], plate.center_m[1],
                                 plate.center_m[2] - plate.thickness_m / 2.0])
        plate_pose[:3, :3] = np.array([[np.cos(plate.yaw_rad), -np.sin(plate.yaw_rad), 0.0],
                                       [np.sin(plate.yaw_rad), np.cos(plate.yaw_rad), 0.0],
                                       [0.0, 0.0, 1.0]])
        table_size = (table.size_m[0], table.size_m[1], TABLE_THICKNESS_M)
        table_pose = pose(None, [table.center_m[0], table.center_m[1],
                                 table.center_m[2] - TABLE_THICKNESS_M / 2.0])
        return [
            _Static(PLATE, self._body("box", plate_size, plate_pose), plate_size,
                    box_of_box(plate_size, plate_pose), None, plate_pose),
            _Static(TABLE, self._body("box", table_size, table_pose), table_size,
                    box_of_box(table_size, table_pose), None, table_pose),
        ]

    def close(self) -> None:
        if self.client >= 0:
            pybullet.disconnect(physicsClientId=self.client)
            self.client = -1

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

    # -- CollisionWorld: scene ------------------------------------------------------------------

    def set_scene(self, scene: Scene) -> None:
        moved = self._move_bricks(scene)
        self.scene = scene
        self._answers.new_scene()
        if moved or not hasattr(self, "_statics"):
            # in key order: the same scene content gives the same masks, however it came
            self._statics = [*self._fixed, *(self._bricks[k] for k in sorted(self._bricks))]
            self._static_boxes = np.array([s.box for s in self._statics]).reshape(-1, 6)
            self._static_poses = np.array([s.pose for s in self._statics]).reshape(-1, 4, 4)
            self._static_halves = np.array([s.size for s in self._statics]).reshape(-1, 3) / 2.0
            self._static_keys = tuple(s.key for s in self._statics)
        self._others = [self._arm_posed(arm, scene.arm_q[arm], scene.held[arm])
                        for arm in range(self.n_arms)]
        counts = [len(b) + (self.scene.held[a] is not None) for a, b in enumerate(self.bodies)]
        mask_key = (tuple(counts), scene.allowed, scene.allowed_held, self._static_keys)
        if mask_key not in self._mask_cache:
            self._mask_cache[mask_key] = (
                [self._env_mask(a, counts[a]) for a in range(self.n_arms)],
                {(a, b): self._cross_mask(a, counts[a], b, counts[b])
                 for a in range(self.n_arms) for b in range(self.n_arms) if a != b})
        self._env_masks, self._cross_masks = self._mask_cache[mask_key]

    def _move_bricks(self, scene: Scene) -> bool:
        """Put the scene's boxes in place; whether any was added, moved or removed."""
        wanted = {box.key: box for box in scene.boxes}
        gone = [k for k in self._bricks if k not in wanted]
        for key in gone:
            self._remove(key)
        moved = bool(gone)
        for key, box in wanted.items():
            current = self._bricks.get(key)
            if current is not None and current.source is box:
                continue  # the same box as before: nothing moved
            moved = True
            if current is None or current.size != box.size:
                if current is not None:
                    self._remove(key)
                self._add(box)
            else:
                self._place(current.body, box.pose)
                current.box = box_of_box(box.size, box.pose)
                current.source, current.pose = box, box.pose
        return moved

    def _arm_posed(self, arm: int, q: Joints, held: object) -> tuple[Array, Array]:
        """Body poses and boxes of an arm standing at ``q`` (the other arm, for checks),
        kept for the last few configurations (an arm at rest is asked for again and again)."""
        key = (arm, tuple(q))
        cached = self._pose_cache.get(key)
        if cached is not None and cached[0] is held:
            return cached[1]
        poses, _ = self._posed(arm, np.asarray(q, dtype=float)[None])
        found = (poses[0], self._boxes(arm, poses)[0])
        self._pose_cache[key] = (held, found)
        return found

    def _add(self, box: Box) -> None:
        size = _size_key(box.size)
        free = self._pool.get(size)
        body = free.pop() if free else self._body("box", box.size)
        self._place(body, box.pose)
        self._bricks[box.key] = _Static(box.key, body, box.size, box_of_box(box.size, box.pose),
                                        box, box.pose)

    def _remove(self, key: str) -> None:
        gone = self._bricks.pop(key)
        pybullet.resetBasePositionAndOrientation(gone.body, AWAY, (0, 0, 0, 1),
                                                 physicsClientId=self.client)
        self._pool.setdefault(_size_key(gone.size), []).append(gone.body)

    # -- bodies of an arm at many configurations ------------------------------------------------

    def _posed(self, arm: int, qs: Array) -> tuple[Array, Array]:
        """Poses ``(N, B, 4, 4)`` of the arm's bodies, its held box last if any, and tips."""
        poses, tip = self.bodies[arm].poses(qs)
        held = self.scene.held[arm] if arm < len(self.scene.held) else None
        if held is not None:
            poses = np.concatenate([poses, (tip @ held.tool_from_box)[:, None]], axis=1)
        return poses, tip

    def _boxes(self, arm: int, poses: Array) -> Array:
        bodies = self.bodies[arm]
        out = np.empty((*poses.shape[:2], 6))
        out[:, :len(bodies)] = bodies.boxes(poses[:, :len(bodies)])
        held = self.scene.held[arm]
        if held is not None:
            half = np.abs(poses[:, -1, :3, :3]) @ (np.asarray(held.size) / 2.0)
            centre = poses[:, -1, :3, 3]
            out[:, -1, :3], out[:, -1, 3:] = centre - half, centre + half
        return out

    def _halves(self, arm: int) -> Array:
        """Half extents ``(B, 3)`` of boxes around the arm's bodies (held brick last)."""
        halves: Array = self.bodies[arm].half_extents
        held = self.scene.held[arm]
        if held is None:
            return halves
        result: Array = np.concatenate([halves, np.asarray(held.size)[None] / 2.0])
        return result

    def _proxy(self, arm: int, index: int) -> int:
        if index < len(self.bodies[arm]):
            return self._proxies[arm][index]
        held = self.scene.held[arm]
        assert held is not None
        key = (arm, _size_key(held.size))
        if key not in self._held_bodies:
            self._held_bodies[key] = self._body("box", held.size)
        return self._held_bodies[key]

    def _part(self, arm: int, index: int) -> str | None:
        """'held', 'tool' (end-effector bodies) or None for the arm's other bodies."""
        bodies = self.bodies[arm]
        if index >= len(bodies):
            return "held"
        return "tool" if bodies.links[index] in bodies.end_effector else None

    def link_boxes(self, arm: int, qs: Array) -> Array:
        poses, _ = self._posed(arm, np.atleast_2d(np.asarray(qs, dtype=float)))
        return self._boxes(arm, poses)

    # -- candidate pairs (broad phase) ------------------------------------------------------------

    def _allowed(self, arm: int, part: str) -> frozenset[str]:
        sets = self.scene.allowed if part == "tool" else self.scene.allowed_held
        return sets[arm] if arm < len(sets) else frozenset()

    def _env_mask(self, arm: int, n_bodies: int) -> Array:
        """(B, M) which (arm body, static object) pairs are checked at all."""
        bodies = self.bodies[arm]
        mask = np.ones((n_bodies, len(self._statics)), dtype=bool)
        for b in range(n_bodies):
            if b < len(bodies) and bodies.links[b] in bodies.static_links:
                mask[b] = False
                continue
            part = self._part(arm, b)
            if part is not None:
                allowed = self._allowed(arm, part)
                mask[b] = [s.key not in allowed for s in self._statics]
        return mask

    def _cross_mask(self, arm: int, n_a: int, other: int, n_b: int) -> Array:
        """(Ba, Bb) which body pairs of two arms are checked (handover contacts excepted)."""
        mask = np.ones((n_a, n_b), dtype=bool)
        for a in range(n_a):
            part_a = self._part(arm, a)
            if part_a is None:
                continue
            for b in range(n_b):
                part_b = self._part(other, b)
                if part_b is None:
                    continue
                if (arm_part(other, part_b) in self._allowed(arm, part_a)
                        or arm_part(arm, part_a) in self._allowed(other, part_b)):
                    mask[a, b] = False
        return mask

    # -- CollisionWorld: queries ----------------------------------------------------------------

    def valid(self, arm: int, q: Joints) -> bool:
        return self._answers.get(self.scene, ("valid", arm, *joints_key(q)), lambda: bool(
            self.valid_many(arm, np.asarray(q, dtype=float)[None])[0]))

    def valid_many(self, arm: int, qs: Array, others: bool = True) -> Array:
        qs = np.atleast_2d(np.asarray(qs, dtype=float))
        poses, _ = self._posed(arm, qs)
        boxes = self._boxes(arm, poses)
        union = np.concatenate([boxes[..., :3].min(axis=0), boxes[..., 3:].max(axis=0)], axis=1)
        checks: list[tuple[Array, Array, Array, int | None, Array | None, float]] = []
        # (per-sample flags (N, K), body index a (K,), body or object index b (K,),
        #  other arm (None: static objects, -1: own body), other poses, margin)
        cand = boxes_overlap(union[:, None], self._static_boxes[None], self.scene_margin_m)
        b_idx, m_idx = np.nonzero(cand & self._env_masks[arm])
        if b_idx.size:
            flags = boxes_overlap(boxes[:, b_idx], self._static_boxes[m_idx], self.scene_margin_m)
            checks.append((flags, b_idx, m_idx, None, None, self.scene_margin_m))
        pairs = self._self_pairs[arm]
        if pairs.size:
            flags = boxes_overlap(boxes[:, pairs[:, 0]], boxes[:, pairs[:, 1]],
                                  self.scene_margin_m)
            checks.append((flags, pairs[:, 0], pairs[:, 1], -1, None, self.scene_margin_m))
        for other in range(self.n_arms):
            if other == arm or not others:
                continue
            other_poses, other_boxes = self._others[other]
            cand = boxes_overlap(union[:, None], other_boxes[None], self.arm_margin_m)
            a_idx, o_idx = np.nonzero(cand & self._cross_masks[(arm, other)])
            if a_idx.size:
                flags = boxes_overlap(boxes[:, a_idx], other_boxes[o_idx], self.arm_margin_m)
                checks.append((flags, a_idx, o_idx, other, other_poses, self.arm_margin_m))
        ok = np.ones(len(qs), dtype=bool)
        if checks:
            halves = self._halves(arm)
            suspect = np.zeros(len(qs), dtype=bool)
            for entry in checks:
                flags, firsts, seconds, partner, partner_poses, limit = entry
                n_idx, k_idx = np.nonzero(flags)
                if n_idx.size:
                    pose_b, half_b = self._partner_obbs(arm, partner, partner_poses, poses,
                                                        n_idx, seconds[k_idx])
                    close = obb_overlap(poses[n_idx, firsts[k_idx]], halves[firsts[k_idx]],
                                        pose_b, half_b, limit)
                    flags[n_idx[~close], k_idx[~close]] = False
                suspect |= flags.any(axis=1)
            rows = np.flatnonzero(suspect)
            if rows.size:
                own = _Placements(poses[rows])
                partners = {entry[3]: _Placements(entry[4][None]) for entry in checks
                            if entry[3] is not None and entry[3] >= 0 and entry[4] is not None}
                for r, n in enumerate(rows):
                    ok[n] = self._exact_sample(arm, own, r, int(n), checks, partners)
        self.checks += len(qs)
        return ok

    def _partner_obbs(self, arm: int, other: int | None, other_poses: Array | None,
                      poses: Array, n_idx: Array, b_idx: Array) -> tuple[Array, Array]:
        if other is None:
            return self._static_poses[b_idx], self._static_halves[b_idx]
        if other == -1:
            return poses[n_idx, b_idx], self._halves(arm)[b_idx]
        assert other_poses is not None
        return other_poses[b_idx], self._halves(other)[b_idx]

    def _exact_sample(self, arm: int, own: _Placements, row: int, n: int,
                      checks: list[tuple[Array, Array, Array, int | None, Array | None, float]],
                      partners: dict[int | None, _Placements]) -> bool:
        placed: set[tuple[int, int]] = set()
        c = self.client
        reset = pybullet.resetBasePositionAndOrientation

        def ready(which: int, index: int, where: _Placements, at: int) -> int:
            body = self._proxy(which, index)
            if (which, index) not in placed:
                reset(body, where.positions[at][index], where.quaternions[at][index],
                      physicsClientId=c)
                placed.add((which, index))
            return body

        for flags, a_idx, b_idx, other, _, margin in checks:
            for k in np.flatnonzero(flags[n]):
                a, b = int(a_idx[k]), int(b_idx[k])
                body_a = ready(arm, a, own, row)
                if other is None:
                    body_b = self._statics[b].body
                elif other == -1:
                    body_b = ready(arm, b, own, row)
                else:
                    body_b = ready(other, b, partners[other], 0)
                if pybullet.getClosestPoints(body_a, body_b, margin, physicsClientId=c):
                    return False
        return True

    def valid_motion(self, arm: int, q0: Joints, q1: Joints,
                     others: bool = True) -> tuple[bool, float]:
        return self._answers.get(self.scene, ("motion", arm, others, *joints_key(q0, q1)),
                                 lambda: self._first_blocked(arm, q0, q1, others))

    def _first_blocked(self, arm: int, q0: Joints, q1: Joints,
                       others: bool) -> tuple[bool, float]:
        s, samples = self._edge_samples(arm, q0, q1)
        blocked, coarse = self._blocked_sample(arm, samples, others)
        if blocked is None:
            return True, 1.0
        if not coarse:  # every sample before it was checked and valid
            return False, float(s[blocked])
        # blocked among the coarse samples: the first blocked one may be any sample before
        unchecked = np.setdiff1d(np.arange(blocked), self._coarse(len(samples) - 1))
        ok = self.valid_many(arm, samples[unchecked], others) if unchecked.size else \
            np.ones(0, dtype=bool)
        first = int(unchecked[np.argmin(ok)]) if not ok.all() else blocked
        return False, float(s[first])

    def valid_edge(self, arm: int, q0: Joints, q1: Joints, others: bool = True) -> bool:
        def free() -> bool:
            _, samples = self._edge_samples(arm, q0, q1)
            return self._blocked_sample(arm, samples, others)[0] is None

        return self._answers.get(self.scene, ("edge", arm, others, *joints_key(q0, q1)), free)

    def _edge_samples(self, arm: int, q0: Joints, q1: Joints) -> tuple[Array, Array]:
        """Path fractions ``(K,)`` and configurations ``(K, n)`` of a straight motion, no
        point of the arm moving more than ``resolution_m`` between two of them."""
        start, end = np.asarray(q0, dtype=float), np.asarray(q1, dtype=float)
        length = float(displacement_bound(end - start, self._levers[arm]))
        s = np.linspace(0.0, 1.0, samples_needed(length, self.resolution_m) + 1)
        return s, start + s[:, None] * (end - start)

    @staticmethod
    def _coarse(count: int) -> Array:
        result: Array = np.unique(np.linspace(0, count, min(count + 1, COARSE_SAMPLES)).round()
                                  ).astype(int)
        return result

    def _blocked_sample(self, arm: int, samples: Array, others: bool) -> tuple[int | None, bool]:
        """A blocked sample (None when all are valid), and whether it was found among the
        coarse samples (else it is the first blocked one).

        A few samples spread along the edge go first: most blocked edges (RRT's extensions,
        the simplifier's shortcuts) fail there, before the full check costs anything."""
        coarse = self._coarse(len(samples) - 1)
        ok = self.valid_many(arm, samples[coarse], others)
        if not ok.all():
            return int(coarse[np.argmin(ok)]), True
        rest = np.setdiff1d(np.arange(len(samples)), coarse)
        if rest.size == 0:
            return None, False
        ok_rest = self.valid_many(arm, samples[rest], others)
        return (None if ok_rest.all() else int(rest[np.argmin(ok_rest)])), False

    def valid_pair(self, qa: Joints, qb: Joints,
                   margin_m: float | None = None) -> bool:
        return bool(self.valid_pairs(np.asarray(qa, dtype=float)[None],
                                     np.asarray(qb, dtype=float)[None], margin_m)[0])

    def valid_pairs(self, qa: Array, qb: Array, margin_m: float | None = None) -> Array:
        margin = self.arm_margin_m if margin_m is None else margin_m
        qa, qb = np.atleast_2d(qa), np.atleast_2d(qb)
        unique_a, inverse_a = unique_rows(qa)
        unique_b, inverse_b = unique_rows(qb)
        poses_ua, _ = self._posed(0, unique_a)
        poses_ub, _ = self._posed(1, unique_b)
        boxes_ua, boxes_ub = self._boxes(0, poses_ua), self._boxes(1, poses_ub)
        poses_a, poses_b = poses_ua[inverse_a], poses_ub[inverse_b]
        boxes_a, boxes_b = boxes_ua[inverse_a], boxes_ub[inverse_b]
        mask = self._cross_masks[(0, 1)]
        ok = np.ones(len(qa), dtype=bool)
        c = self.client
        rows, bodies_a, bodies_b = near_body_pairs(boxes_a, boxes_b, margin)
        allowed = mask[bodies_a, bodies_b]
        rows, bodies_a, bodies_b = rows[allowed], bodies_a[allowed], bodies_b[allowed]
        if rows.size:
            close = obb_overlap(poses_a[rows, bodies_a], self._halves(0)[bodies_a],
                                poses_b[rows, bodies_b], self._halves(1)[bodies_b], margin)
            rows, bodies_a, bodies_b = rows[close], bodies_a[close], bodies_b[close]
        if rows.size:
            quat_a = quaternions(poses_a[rows, bodies_a, :3, :3])
            quat_b = quaternions(poses_b[rows, bodies_b, :3, :3])
            reset = pybullet.resetBasePositionAndOrientation
            for k in range(len(rows)):
                n = rows[k]
                if not ok[n]:
                    continue
                a, b = bodies_a[k], bodies_b[k]
                body_a, body_b = self._proxy(0, a), self._proxy(1, b)
                reset(body_a, poses_a[n, a, :3, 3].tolist(), quat_a[k].tolist(),
                      physicsClientId=c)
                reset(body_b, poses_b[n, b, :3, 3].tolist(), quat_b[k].tolist(),
                      physicsClientId=c)
                if pybullet.getClosestPoints(body_a, body_b, margin, physicsClientId=c):
                    ok[n] = False
        self.checks += len(qa)
        return ok

    # -- diagnostics ----------------------------------------------------------------------------

    def obstacles(self, arm: int, q: Joints) -> list[str]:
        """Names of what the arm at ``q`` is too close to (for failure messages)."""
        poses, _ = self._posed(arm, np.asarray(q, dtype=float)[None])
        found: list[str] = []
        c = self.client
        env = self._env_masks[arm]
        for b in range(poses.shape[1]):
            body = self._proxy(arm, b)
            self._place(body, poses[0, b])
            label = "held brick" if b >= len(self.bodies[arm]) else self.bodies[arm].links[b]
            for m, static in enumerate(self._statics):
                if env[b, m] and pybullet.getClosestPoints(body, static.body,
                                                           self.scene_margin_m,
                                                           physicsClientId=c):
                    found.append(f"{label} vs {static.key}")
        for other in range(self.n_arms):
            if other != arm and not self.valid_pair(
                    *((q, self.scene.arm_q[other]) if arm == 0 else
                      (self.scene.arm_q[other], q))):
                found.append(f"arm {self.cell.arms[other].name}")
        pairs = self._self_pairs[arm]
        for a, b in pairs:
            if pybullet.getClosestPoints(self._proxy(arm, a), self._proxy(arm, b),
                                         self.scene_margin_m, physicsClientId=c):
                bodies = self.bodies[arm]
                found.append(f"{bodies.links[a]} vs {bodies.links[b]} (self)")
        return found



def _size_key(size: tuple[float, ...]) -> tuple[float, float, float]:
    return (round(size[0], 9), round(size[1], 9), round(size[2], 9))
