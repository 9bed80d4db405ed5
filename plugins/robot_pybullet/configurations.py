"""Whether an arm at many configurations keeps its margins, in three phases: the bounding
boxes of all its bodies at once against the static objects, its own bodies and the other
arms where they stand (broad); oriented boxes of the pairs that come near (middle); and
pybullet's exact distance query (``getClosestPoints`` with the margin as its threshold) on
the proxies of the pairs still near, one configuration at a time (narrow)."""

from __future__ import annotations

import numpy as np
import pybullet

from p2p_core.robotics.spatial import Array, boxes_overlap
from p2p_plugins.robot_pybullet.arm_posing import ArmPoser
from p2p_plugins.robot_pybullet.bodies import obb_overlap, quaternions
from p2p_plugins.robot_pybullet.client import SimClient
from p2p_plugins.robot_pybullet.masks import ContactMasks
from p2p_plugins.robot_pybullet.statics import StaticObjects

# (per-sample flags (N, K), body index a (K,), body or object index b (K,),
#  other arm (None: static objects, -1: own body), other poses, margin)
Check = tuple[Array, Array, Array, int | None, Array | None, float]


class _Placements:
    """Positions and quaternions (as lists, what pybullet takes) of bodies ``(N, B, 4, 4)``,
    worked out for all of them at once rather than body by body."""

    def __init__(self, poses: Array):
        self.positions: list[list[list[float]]] = poses[..., :3, 3].tolist()
        self.quaternions: list[list[list[float]]] = quaternions(poses[..., :3, :3]).tolist()


class ConfigurationCheck:
    def __init__(self, sim: SimClient, poser: ArmPoser, statics: StaticObjects,
                 masks: ContactMasks, scene_margin_m: float, arm_margin_m: float):
        self.sim, self.poser, self.statics, self.masks = sim, poser, statics, masks
        self.scene_margin_m, self.arm_margin_m = scene_margin_m, arm_margin_m
        self.n_arms = len(poser.bodies)
        self.self_pairs = [np.asarray(b.self_pairs(), dtype=int).reshape(-1, 2)
                           for b in poser.bodies]
        self.others: list[tuple[Array, Array]] = []  # each arm's body poses and boxes now

    def valid_many(self, arm: int, qs: Array, others: bool = True) -> Array:
        qs = np.atleast_2d(np.asarray(qs, dtype=float))
        poses, _ = self.poser.posed(arm, qs)
        checks = self._near_pairs(arm, poses, others)
        ok = np.ones(len(qs), dtype=bool)
        if checks:
            rows = np.flatnonzero(self._suspects(arm, poses, checks))
            if rows.size:
                own = _Placements(poses[rows])
                partners = {entry[3]: _Placements(entry[4][None]) for entry in checks
                            if entry[3] is not None and entry[3] >= 0 and entry[4] is not None}
                for r, n in enumerate(rows):
                    ok[n] = self._exact_sample(arm, own, r, int(n), checks, partners)
        return ok

    def _near_pairs(self, arm: int, poses: Array, others: bool) -> list[Check]:
        """The broad phase: per kind of partner, which body pairs' boxes come near."""
        boxes = self.poser.boxes(arm, poses)
        union = np.concatenate([boxes[..., :3].min(axis=0), boxes[..., 3:].max(axis=0)], axis=1)
        statics, margin = self.statics, self.scene_margin_m
        checks: list[Check] = []
        cand = boxes_overlap(union[:, None], statics.boxes[None], margin)
        b_idx, m_idx = np.nonzero(cand & self.masks.env[arm])
        if b_idx.size:
            flags = boxes_overlap(boxes[:, b_idx], statics.boxes[m_idx], margin)
            checks.append((flags, b_idx, m_idx, None, None, margin))
        pairs = self.self_pairs[arm]
        if pairs.size:
            flags = boxes_overlap(boxes[:, pairs[:, 0]], boxes[:, pairs[:, 1]], margin)
            checks.append((flags, pairs[:, 0], pairs[:, 1], -1, None, margin))
        for other in range(self.n_arms):
            if other == arm or not others:
                continue
            other_poses, other_boxes = self.others[other]
            cand = boxes_overlap(union[:, None], other_boxes[None], self.arm_margin_m)
            a_idx, o_idx = np.nonzero(cand & self.masks.cross[(arm, other)])
            if a_idx.size:
                flags = boxes_overlap(boxes[:, a_idx], other_boxes[o_idx], self.arm_margin_m)
                checks.append((flags, a_idx, o_idx, other, other_poses, self.arm_margin_m))
        return checks

    def _suspects(self, arm: int, poses: Array, checks: list[Check]) -> Array:
        """The middle phase: the configurations with a pair whose oriented boxes come near
        (the pairs that do not are cleared from the flags)."""
        halves = self.poser.halves(arm)
        suspect = np.zeros(len(poses), dtype=bool)
        for flags, firsts, seconds, partner, partner_poses, limit in checks:
            n_idx, k_idx = np.nonzero(flags)
            if n_idx.size:
                pose_b, half_b = self._partner_obbs(arm, partner, partner_poses, poses,
                                                    n_idx, seconds[k_idx])
                close = obb_overlap(poses[n_idx, firsts[k_idx]], halves[firsts[k_idx]],
                                    pose_b, half_b, limit)
                flags[n_idx[~close], k_idx[~close]] = False
            suspect |= flags.any(axis=1)
        return suspect

    def _partner_obbs(self, arm: int, other: int | None, other_poses: Array | None,
                      poses: Array, n_idx: Array, b_idx: Array) -> tuple[Array, Array]:
        if other is None:
            return self.statics.poses[b_idx], self.statics.halves[b_idx]
        if other == -1:
            return poses[n_idx, b_idx], self.poser.halves(arm)[b_idx]
        assert other_poses is not None
        return other_poses[b_idx], self.poser.halves(other)[b_idx]

    def _exact_sample(self, arm: int, own: _Placements, row: int, n: int,
                      checks: list[Check], partners: dict[int, _Placements]) -> bool:
        """The narrow phase for configuration ``n`` (row ``row`` of ``own``)."""
        placed: set[tuple[int, int]] = set()
        c = self.sim.id
        reset = pybullet.resetBasePositionAndOrientation
        proxy = self.poser.proxy

        def ready(which: int, index: int, where: _Placements, at: int) -> int:
            body = proxy(which, index)
            if (which, index) not in placed:
                reset(body, where.positions[at][index], where.quaternions[at][index],
                      physicsClientId=c)
                placed.add((which, index))
            return body

        objects = self.statics.objects
        for flags, a_idx, b_idx, other, _, margin in checks:
            for k in np.flatnonzero(flags[n]):
                a, b = int(a_idx[k]), int(b_idx[k])
                body_a = ready(arm, a, own, row)
                if other is None:
                    body_b = objects[b].body
                elif other == -1:
                    body_b = ready(arm, b, own, row)
                else:
                    body_b = ready(other, b, partners[other], 0)
                if pybullet.getClosestPoints(body_a, body_b, margin, physicsClientId=c):
                    return False
        return True
