"""A skill's waypoints as joints: the allocator's, where they fit the pose, else inverse
kinematics."""

from __future__ import annotations

import numpy as np

from p2p_core.artifacts.motion import Pose
from p2p_core.artifacts.taskplan import SkillCall
from p2p_core.motion.scene import pose_to_matrix
from p2p_core.robotics.cell import Workcell
from p2p_core.robotics.spatial import Array, pose_errors
from p2p_plugins.motion_ompl.failures import PlanFailure

WAYPOINT_TOLERANCE_M = 0.001


def waypoint_joints(cell: Workcell, call: SkillCall, previous: Array) -> list[Array]:
    """The allocator's joints for each waypoint, checked by forward kinematics; inverse
    kinematics (nearest the previous joints, from ``previous`` where the arm stands) where
    they are missing or do not fit."""
    arm = cell.arms[call.arm]
    joints = []
    for waypoint in call.waypoints:
        target = pose_to_matrix_from(waypoint.position_m, waypoint.quaternion_xyzw)
        q = np.asarray(waypoint.q_rad, dtype=float)
        fits = q.shape == (arm.chain.dof,)
        if fits:
            position, _ = pose_errors(arm.fk_world(q)[None], target[None])
            fits = bool(position[0] <= WAYPOINT_TOLERANCE_M)
        if not fits:
            result = arm.ik_world(target[None], previous[None])
            if not bool(result.reachable[0]):
                raise PlanFailure("invalid_goal", f"waypoint {waypoint.name} has no "
                                  "inverse kinematics solution")
            q = result.q[0]
        joints.append(q)
        previous = q
    return joints


def pose_to_matrix_from(position: tuple[float, float, float],
                        quaternion: tuple[float, float, float, float]) -> Array:
    return pose_to_matrix(Pose(position_m=position, quaternion_xyzw=quaternion))
