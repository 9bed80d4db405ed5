"""An arm's collision bodies as numpy data: world poses and bounding boxes, batched.

The bodies are the URDF's collision primitives (as read by :mod:`p2p_core.robotics.urdf`),
posed by the chain's forward kinematics for many configurations at once. Pybullet is used
only for the exact distance between two bodies whose boxes come near (the narrow phase); the
broad phase is these boxes. ``tests/motion`` checks the poses against pybullet's own links.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from p2p_core.robotics.cell import Arm
from p2p_core.robotics.spatial import Array, axis_angle_matrices, matrices_to_quaternions


@dataclass(frozen=True)
class BodySpec:
    link: str
    kind: str  # box | cylinder | sphere
    size: tuple[float, ...]
    local: Array  # pose in the link frame


class ArmBodies:
    """The collision bodies of one arm: which link, which primitive, where on the link."""

    def __init__(self, arm: Arm):
        self.arm = arm
        chain = arm.chain
        self.specs: list[BodySpec] = []
        for link in [chain.base_link, *(s.child_link for s in chain.segments)]:
            for shape in chain.shapes.get(link, ()):
                self.specs.append(BodySpec(link, shape.kind, shape.size, shape.origin))
        self.links = [s.link for s in self.specs]
        self.end_effector = frozenset(_rigid_with_tip(arm))
        self.static_links = frozenset(_static_links(arm))
        self.tip_link = arm.chain.segments[-1].child_link
        self._locals = np.array([spec.local for spec in self.specs])
        kinds = np.array([spec.kind for spec in self.specs])
        self._box_index = np.flatnonzero(kinds == "box")
        self._cyl_index = np.flatnonzero(kinds == "cylinder")
        self._sphere_index = np.flatnonzero(kinds == "sphere")
        self._box_half = np.array([np.asarray(self.specs[i].size) / 2.0
                                   for i in self._box_index]).reshape(-1, 3)
        self._cyl_size = np.array([self.specs[i].size for i in self._cyl_index]).reshape(-1, 2)
        self._sphere_radius = np.array([self.specs[i].size[0] for i in self._sphere_index])
        self.half_extents = np.array([_half(spec) for spec in self.specs])  # body frames
        self._corners = np.array([_local_corners(spec) for spec in self.specs])  # (B, 8, 4)
        self._corners_body = self._corners @ np.linalg.inv(self._locals).transpose(0, 2, 1)
        self._corners_body_t = np.ascontiguousarray(np.swapaxes(self._corners_body, 1, 2))
        self._movable = [(k, s.child_link, s.axis) for k, s in enumerate(arm.chain.segments)
                         if s.axis is not None]
        depth = _depths(arm)
        self._body_depth = np.array([depth[spec.link] for spec in self.specs])

    def __len__(self) -> int:
        return len(self.specs)

    def link_frames(self, qs: Array) -> dict[str, Array]:
        """World pose ``(N, 4, 4)`` of every link of the chain (a lean copy of
        :meth:`KinematicChain.link_frames`, which is slow for single configurations)."""
        chain = self.arm.chain
        current = np.broadcast_to(self.arm.base, (len(qs), 4, 4))
        frames = {chain.base_link: current}
        k = 0
        for segment in chain.segments:
            current = current @ segment.origin
            if segment.axis is not None:
                current = _rotate_about(current, segment.axis, qs[:, k])
                k += 1
            frames[segment.child_link] = current
        return frames

    def poses(self, qs: Array) -> tuple[Array, Array]:
        """World poses ``(N, S, 4, 4)`` of every body and of the tip ``(N, 4, 4)``."""
        qs = np.atleast_2d(np.asarray(qs, dtype=float))
        frames = self.link_frames(qs)
        stacked = np.stack([frames[link] for link in self.links], axis=1)
        out: Array = stacked @ self._locals
        return out, frames[self.tip_link]

    def boxes(self, poses: Array) -> Array:
        """Axis-aligned boxes ``(N, S, 6)`` (min xyz, max xyz) around the posed bodies."""
        rotation = np.abs(poses[..., :3, :3])
        half = np.empty((*poses.shape[:2], 3))
        boxes = rotation[:, self._box_index] @ self._box_half[..., None]
        half[:, self._box_index] = boxes[..., 0]
        if self._cyl_index.size:
            axis = rotation[:, self._cyl_index][..., 2]
            radius, length = self._cyl_size[:, 0, None], self._cyl_size[:, 1, None]
            half[:, self._cyl_index] = axis * length / 2.0 + radius * np.sqrt(
                np.clip(1.0 - axis**2, 0.0, 1.0))
        half[:, self._sphere_index] = self._sphere_radius[:, None]
        centre = poses[..., :3, 3]
        return np.concatenate([centre - half, centre + half], axis=-1)

    def corner_points(self, qs: Array) -> tuple[Array, Array]:
        """World corners ``(N, B * 8, 3)`` of boxes around every body, and the tips."""
        poses, tip = self.poses(qs)
        corners = np.matmul(poses, self._corners_body_t)  # (N, B, 4, 8)
        return np.swapaxes(corners[:, :, :3], 2, 3).reshape(len(poses), -1, 3), tip

    def axis_distances(self, qs: Array, extra: Array | None = None) -> Array:
        """``(N, n)``: for each joint, the largest distance from its axis to any corner of a
        body it moves (and to ``extra (N, P, 3)`` points, e.g. a held brick's corners)."""
        qs = np.atleast_2d(np.asarray(qs, dtype=float))
        frames = self.link_frames(qs)
        stacked = np.stack([frames[link] for link in self.links], axis=1)  # (N, B, 4, 4)
        corners = np.swapaxes(np.matmul(stacked, np.swapaxes(self._corners_body, 1, 2))
                              [:, :, :3], 2, 3)
        out = np.zeros((len(qs), len(self._movable)))
        for j, (_, link, axis) in enumerate(self._movable):
            frame = frames[link]
            origin = frame[:, :3, 3]
            direction = frame[:, :3, :3] @ axis
            moved = corners[:, self._body_depth >= j + 1].reshape(len(qs), -1, 3)
            if extra is not None:
                moved = np.concatenate([moved, extra], axis=1)
            rel = moved - origin[:, None]
            dist = np.linalg.norm(np.cross(rel, direction[:, None]), axis=-1)
            out[:, j] = dist.max(axis=1) if dist.shape[1] else 0.0
        return out

    def self_pairs(self) -> list[tuple[int, int]]:
        """Body pairs that can meet: links three or more joints apart on the chain."""
        depth = _depths(self.arm)
        pairs = []
        for a in range(len(self.specs)):
            for b in range(a + 1, len(self.specs)):
                da, db = depth[self.specs[a].link], depth[self.specs[b].link]
                if abs(da - db) >= 3:
                    pairs.append((a, b))
        return pairs


def _half(spec: BodySpec) -> Array:
    """Half extents of a box around the body, in the body's own frame."""
    if spec.kind == "box":
        half: Array = np.asarray(spec.size) / 2.0
        return half
    if spec.kind == "cylinder":
        return np.array([spec.size[0], spec.size[0], spec.size[1] / 2.0])
    return np.full(3, spec.size[0])


def _local_corners(spec: BodySpec) -> Array:
    """The 8 corners (homogeneous, in the link frame) of a box around the body."""
    half = _half(spec)
    signs = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)])
    local = np.concatenate([signs * half, np.ones((8, 1))], axis=1)
    result: Array = local @ spec.local.T
    return result


def _depths(arm: Arm) -> dict[str, int]:
    """Number of movable joints between the base and each link."""
    depth = {arm.chain.base_link: 0}
    level = 0
    for segment in arm.chain.segments:
        if segment.axis is not None:
            level += 1
        depth[segment.child_link] = level
    return depth


def _rotate_about(frames: Array, axis: Array, angles: Array) -> Array:
    """``frames @ R(axis, angle)`` for a batch; about local z without building matrices."""
    c, s = np.cos(angles)[:, None], np.sin(angles)[:, None]
    if abs(axis[2] - 1.0) < 1e-12:
        out = frames.copy()
        x, y = frames[:, :, 0], frames[:, :, 1]
        out[:, :, 0] = x * c + y * s
        out[:, :, 1] = y * c - x * s
        return out
    rotation = np.zeros((len(angles), 4, 4))
    rotation[:, :3, :3] = axis_angle_matrices(axis, angles)
    rotation[:, 3, 3] = 1.0
    result: Array = frames @ rotation
    return result


def _rigid_with_tip(arm: Arm) -> list[str]:
    """The links rigidly attached to the tip: the child of the last movable joint onward."""
    segments = arm.chain.segments
    last = max(k for k, s in enumerate(segments) if s.axis is not None)
    return [s.child_link for s in segments[last:]]


def _static_links(arm: Arm) -> list[str]:
    """Links that never move in the world (before the first movable joint)."""
    links = [arm.chain.base_link]
    for segment in arm.chain.segments:
        if segment.axis is not None:
            break
        links.append(segment.child_link)
    return links


def quaternions(rotations: Array) -> Array:
    """Quaternions ``(..., 4)`` (x, y, z, w, pybullet's order) of rotation matrices."""
    return matrices_to_quaternions(rotations)


def obb_overlap(pose_a: Array, half_a: Array, pose_b: Array, half_b: Array,
                margin: float) -> Array:
    """Whether oriented boxes ``(K, 4, 4)`` / ``(K, 3)`` come within ``margin`` of each other
    (separating-axis test on the boxes grown by half the margin on every side: never says
    apart for boxes that are closer than ``margin``)."""
    ha, hb = half_a + margin / 2.0, half_b + margin / 2.0
    ra, rb = pose_a[:, :3, :3], pose_b[:, :3, :3]
    rel = np.einsum("kji,kjl->kil", ra, rb)  # b's axes in a's frame
    t = np.einsum("kji,kj->ki", ra, pose_b[:, :3, 3] - pose_a[:, :3, 3])
    abs_rel = np.abs(rel) + 1e-9
    apart = np.any(np.abs(t) > ha + np.einsum("kij,kj->ki", abs_rel, hb), axis=1)
    apart |= np.any(np.abs(np.einsum("kji,kj->ki", rel, t))
                    > np.einsum("kji,kj->ki", abs_rel, ha) + hb, axis=1)
    for i in range(3):
        for j in range(3):
            i1, i2 = (i + 1) % 3, (i + 2) % 3
            j1, j2 = (j + 1) % 3, (j + 2) % 3
            distance = np.abs(t[:, i2] * rel[:, i1, j] - t[:, i1] * rel[:, i2, j])
            reach = (ha[:, i1] * abs_rel[:, i2, j] + ha[:, i2] * abs_rel[:, i1, j]
                     + hb[:, j1] * abs_rel[:, i, j2] + hb[:, j2] * abs_rel[:, i, j1])
            apart |= distance > reach
    result: Array = ~apart
    return result
