"""Arm against arm at many pairs of configurations (arms 0 and 1, with the scene's held
bricks; no scene): what the scheduler builds the plan graph's edges from. Each distinct
configuration is posed once; the near body pairs of every row go through oriented boxes,
then pybullet's exact distance query."""

from __future__ import annotations

import numpy as np
import pybullet

from p2p_core.robotics.spatial import Array, near_body_pairs, unique_rows
from p2p_plugins.robot_pybullet.arm_posing import ArmPoser
from p2p_plugins.robot_pybullet.bodies import obb_overlap, quaternions
from p2p_plugins.robot_pybullet.client import SimClient
from p2p_plugins.robot_pybullet.masks import ContactMasks


class PairCheck:
    def __init__(self, sim: SimClient, poser: ArmPoser, masks: ContactMasks):
        self.sim, self.poser, self.masks = sim, poser, masks

    def valid_pairs(self, qa: Array, qb: Array, margin: float) -> Array:
        poser = self.poser
        qa, qb = np.atleast_2d(qa), np.atleast_2d(qb)
        unique_a, inverse_a = unique_rows(qa)
        unique_b, inverse_b = unique_rows(qb)
        poses_ua, _ = poser.posed(0, unique_a)
        poses_ub, _ = poser.posed(1, unique_b)
        boxes_ua, boxes_ub = poser.boxes(0, poses_ua), poser.boxes(1, poses_ub)
        poses_a, poses_b = poses_ua[inverse_a], poses_ub[inverse_b]
        boxes_a, boxes_b = boxes_ua[inverse_a], boxes_ub[inverse_b]
        mask = self.masks.cross[(0, 1)]
        ok = np.ones(len(qa), dtype=bool)
        c = self.sim.id
        rows, bodies_a, bodies_b = near_body_pairs(boxes_a, boxes_b, margin)
        allowed = mask[bodies_a, bodies_b]
        rows, bodies_a, bodies_b = rows[allowed], bodies_a[allowed], bodies_b[allowed]
        if rows.size:
            close = obb_overlap(poses_a[rows, bodies_a], poser.halves(0)[bodies_a],
                                poses_b[rows, bodies_b], poser.halves(1)[bodies_b], margin)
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
                body_a, body_b = poser.proxy(0, a), poser.proxy(1, b)
                reset(body_a, poses_a[n, a, :3, 3].tolist(), quat_a[k].tolist(),
                      physicsClientId=c)
                reset(body_b, poses_b[n, b, :3, 3].tolist(), quat_b[k].tolist(),
                      physicsClientId=c)
                if pybullet.getClosestPoints(body_a, body_b, margin, physicsClientId=c):
                    ok[n] = False
        return ok
