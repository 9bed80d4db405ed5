"""A serial kinematic chain: forward kinematics, Jacobian and collision shapes, batched.

Every function takes joint vectors with any leading batch shape ``(..., n)`` and returns poses
``(..., 4, 4)`` in the chain's base frame. Fixed joints are folded into the movable joints'
origins once, so forward kinematics costs one matrix product per movable joint.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from functools import cached_property
from typing import Literal

import numpy as np

from p2p_core.errors import ConfigError
from p2p_core.robotics.spatial import Array, axis_angle_matrices


@dataclass(frozen=True)
class CollisionShape:
    """A primitive in its link's frame: box ``(sx, sy, sz)``, cylinder ``(r, length)`` along
    local z, or sphere ``(r,)``."""

    kind: Literal["box", "cylinder", "sphere"]
    size: tuple[float, ...]
    origin: Array


@dataclass(frozen=True)
class Segment:
    """One URDF joint on the path: ``axis`` is None for a fixed joint."""

    joint: str
    child_link: str
    origin: Array
    axis: Array | None
    lower: float
    upper: float


@dataclass(frozen=True, eq=False)
class KinematicChain:
    name: str
    base_link: str
    segments: tuple[Segment, ...]
    joint_names: tuple[str, ...]
    lower: Array
    upper: Array
    axes: Array  # (n, 3) in each joint's frame
    pre: Array  # (n, 4, 4): fixed transform before each movable joint
    tip: Array  # (4, 4): fixed transform after the last movable joint
    shapes: dict[str, tuple[CollisionShape, ...]]
    meshes_skipped: int = 0
    # The same chain with every joint turned into a rotation about its own z axis:
    # pre_rot/pre_trans between joints and tip_rot/tip_trans after the last (see _normalise).
    pre_rot: Array = field(default_factory=lambda: np.zeros((0, 3, 3)))
    pre_trans: Array = field(default_factory=lambda: np.zeros((0, 3)))
    tip_rot: Array = field(default_factory=lambda: np.eye(3))
    tip_trans: Array = field(default_factory=lambda: np.zeros(3))

    @classmethod
    def from_segments(
        cls,
        *,
        name: str,
        base_link: str,
        segments: list[Segment],
        shapes: dict[str, tuple[CollisionShape, ...]],
        meshes_skipped: int = 0,
    ) -> KinematicChain:
        pre, axes, names, lower, upper = [], [], [], [], []
        pending = np.eye(4)
        for segment in segments:
            pending = pending @ segment.origin
            if segment.axis is None:
                continue
            pre.append(pending)
            axes.append(segment.axis)
            names.append(segment.joint)
            lower.append(segment.lower)
            upper.append(segment.upper)
            pending = np.eye(4)
        pre_arr = np.asarray(pre, dtype=float).reshape(-1, 4, 4)
        axes_arr = np.asarray(axes, dtype=float).reshape(-1, 3)
        pre_rot, pre_trans, tip_rot, tip_trans = _normalise(pre_arr, axes_arr, pending)
        return cls(
            pre_rot=pre_rot, pre_trans=pre_trans, tip_rot=tip_rot, tip_trans=tip_trans,
            name=name,
            base_link=base_link,
            segments=tuple(segments),
            joint_names=tuple(names),
            lower=np.asarray(lower, dtype=float),
            upper=np.asarray(upper, dtype=float),
            axes=axes_arr,
            pre=pre_arr,
            tip=pending,
            shapes=shapes,
            meshes_skipped=meshes_skipped,
        )

    @property
    def dof(self) -> int:
        return len(self.joint_names)

    def within_limits(self, q: Array, tolerance: float = 1e-9) -> Array:
        q = np.asarray(q, dtype=float)
        result: Array = np.all(
            (q >= self.lower - tolerance) & (q <= self.upper + tolerance), axis=-1
        )
        return result

    def joint_frames(self, q: Array) -> tuple[Array, Array]:
        """Frames of the movable joints ``(..., n, 4, 4)`` (after rotation) and the tip pose."""
        q = np.asarray(q, dtype=float)
        frames = np.empty((*q.shape, 4, 4))
        current = np.broadcast_to(np.eye(4), (*q.shape[:-1], 4, 4))
        for k in range(self.dof):
            placed = np.matmul(current, self.pre[k])
            rotation = axis_angle_matrices(self.axes[k], q[..., k])
            frame = frames[..., k, :, :]
            frame[..., :3, :3] = np.matmul(placed[..., :3, :3], rotation)
            frame[..., :, 3] = placed[..., :, 3]
            frame[..., 3, :3] = 0.0
            current = frame
        return frames, np.matmul(current, self.tip)

    def fast_frames(self, q: Array) -> tuple[Array, Array, Array, Array]:
        """Joint origins ``(..., n, 3)``, joint axes ``(..., n, 3)`` and the tip rotation
        ``(..., 3, 3)`` and position ``(..., 3)``, all in the base frame (the IK's inner loop).

        Works on component-major arrays (matrix entries first, batch last) so that every
        operation is a long vector operation rather than many tiny matrix products.
        """
        q = np.asarray(q, dtype=float)
        batch = q.shape[:-1]
        flat = q.reshape(-1, self.dof).T
        origins, axes, tip_rot, tip_pos = (_one_frames(self._lists, flat) if flat.shape[1] == 1
                                           else self.many_frames(flat))
        return (origins.reshape(*batch, self.dof, 3), axes.reshape(*batch, self.dof, 3),
                tip_rot.reshape(*batch, 3, 3), tip_pos.reshape(*batch, 3))

    def many_frames(self, flat: Array) -> tuple[Array, Array, Array, Array]:
        """:meth:`fast_frames` of configurations ``flat (n, m)`` (one per column), as
        ``(m, n, 3)``, ``(m, n, 3)``, ``(m, 3, 3)``, ``(m, 3)``."""
        m = flat.shape[1]
        rot = np.zeros((3, 3, m))
        rot[0, 0] = rot[1, 1] = rot[2, 2] = 1.0
        pos = np.zeros((3, m))
        origins = np.empty((self.dof, 3, m))
        axes = np.empty((self.dof, 3, m))
        cos, sin = np.cos(flat), np.sin(flat)
        for k in range(self.dof):
            pos = pos + _rotate(rot, self.pre_trans[k])
            placed = _compose(rot, self.pre_rot[k])
            c, s = cos[k], sin[k]
            x_col, y_col = placed[:, 0], placed[:, 1]
            rot = np.stack([x_col * c + y_col * s, y_col * c - x_col * s, placed[:, 2]], axis=1)
            origins[k] = pos
            axes[k] = placed[:, 2]
        tip_pos = pos + _rotate(rot, self.tip_trans)
        tip_rot = _compose(rot, self.tip_rot)
        return (np.moveaxis(origins, 2, 0), np.moveaxis(axes, 2, 0),
                np.moveaxis(tip_rot, 2, 0), tip_pos.T)

    @cached_property
    def _lists(self) -> _ChainLists:
        return _ChainLists.of(self)

    def fk(self, q: Array) -> Array:
        """Pose of the tip link in the base frame."""
        _, _, rotation, position = self.fast_frames(q)
        out = np.zeros((*rotation.shape[:-2], 4, 4))
        out[..., :3, :3], out[..., :3, 3], out[..., 3, 3] = rotation, position, 1.0
        return out

    def reach_bound(self) -> tuple[Array, float]:
        """A point fixed in the base frame (the first joint's origin) and an upper bound on
        the distance from it to the last joint's origin, whatever the joints."""
        lengths = np.linalg.norm(self.pre_trans[1:], axis=-1).sum() if self.dof > 1 else 0.0
        return self.pre_trans[0].copy(), float(lengths)

    def jacobian_from_frames(self, frames: Array, tip: Array) -> Array:
        """Geometric Jacobian ``(..., 6, n)``: rows vx vy vz wx wy wz in the base frame."""
        world_axes = np.matmul(frames[..., :3, :3], self.axes[:, :, None])[..., 0]
        lever = tip[..., None, :3, 3] - frames[..., :3, 3]
        linear = np.cross(world_axes, lever)
        return np.concatenate(
            [np.swapaxes(linear, -1, -2), np.swapaxes(world_axes, -1, -2)], axis=-2
        )

    def jacobian(self, q: Array) -> Array:
        frames, tip = self.joint_frames(q)
        return self.jacobian_from_frames(frames, tip)

    def link_frames(self, q: Array) -> dict[str, Array]:
        """Pose of every link on the path (base link included), batched like ``q``."""
        q = np.asarray(q, dtype=float)
        base_link = self.base_link
        result = {base_link: np.broadcast_to(np.eye(4), (*q.shape[:-1], 4, 4))}
        current = result[base_link]
        k = 0
        for segment in self.segments:
            current = np.matmul(current, segment.origin)
            if segment.axis is not None:
                rotation = np.zeros((*q.shape[:-1], 4, 4))
                rotation[..., :3, :3] = axis_angle_matrices(segment.axis, q[..., k])
                rotation[..., 3, 3] = 1.0
                current = np.matmul(current, rotation)
                k += 1
            result[segment.child_link] = current
        return result


def with_tool_length(chain: KinematicChain, flange_link: str, length_m: float, where: str
                     ) -> KinematicChain:
    """The chain with its tool centre point ``length_m`` beyond ``flange_link`` along the
    flange's z axis (the tool axis).

    The fixed joints from the flange to the tip must run straight along z (no rotation, no
    sideways offset). The tip joint moves by the change, and the collision shapes of the link
    it hangs from (the tool) grow or shrink along z from their flange-side end, so the tool
    still reaches its centre point (a tool of several shapes keeps its tip's length: the tip
    moves, the others stretch). Everything else (sensor, wrist) stays as written.
    """
    index = next((k for k, s in enumerate(chain.segments) if s.child_link == flange_link), None)
    if index is None:
        raise ConfigError(f"{where}: link {flange_link!r} is not on the chain to the tool centre "
                          "point")
    after = chain.segments[index + 1:]
    if not after or any(s.axis is not None for s in after):
        raise ConfigError(f"{where}: only fixed joints may follow {flange_link!r}, and at "
                          "least one must")
    for segment in after:
        straight = np.allclose(segment.origin[:3, :3], np.eye(3), atol=1e-9)
        if not straight or not np.allclose(segment.origin[:2, 3], 0.0, atol=1e-9):
            raise ConfigError(f"{where}: joint {segment.joint} does not run straight along the "
                              "tool axis, so the tool length cannot be changed")
    change = length_m - float(sum(s.origin[2, 3] for s in after))
    tip = after[-1]
    moved = tip.origin.copy()
    moved[2, 3] += change
    segments = [*chain.segments[:-1], replace(tip, origin=moved)]
    tool_link = chain.segments[-2].child_link if len(chain.segments) > 1 else chain.base_link
    shapes = dict(chain.shapes)
    if tool_link != flange_link and tool_link in shapes:
        shapes[tool_link] = _retooled(shapes[tool_link], change, where)
    return KinematicChain.from_segments(name=chain.name, base_link=chain.base_link,
                                        segments=segments, shapes=shapes,
                                        meshes_skipped=chain.meshes_skipped)


def _retooled(shapes: tuple[CollisionShape, ...], change: float, where: str
              ) -> tuple[CollisionShape, ...]:
    """A tool of one shape stretches; of several, the one reaching farthest (its tip) keeps
    its length and moves with the centre point, and the others stretch."""
    if len(shapes) == 1:
        return (_stretched(shapes[0], change, where),)
    reach = [float(s.origin[2, 3]) + _half_length(s) for s in shapes]
    tip = int(np.argmax(reach))
    return tuple(_shifted(s, change) if k == tip else _stretched(s, change, where)
                 for k, s in enumerate(shapes))


def _half_length(shape: CollisionShape) -> float:
    if shape.kind == "sphere":
        return float(shape.size[0])
    return float(shape.size[2 if shape.kind == "box" else 1]) / 2.0


def _shifted(shape: CollisionShape, change: float) -> CollisionShape:
    origin = shape.origin.copy()
    origin[2, 3] += change
    return CollisionShape(shape.kind, shape.size, origin)


def _stretched(shape: CollisionShape, change: float, where: str) -> CollisionShape:
    """A box or cylinder along its link's z, longer by ``change`` at its far end."""
    if shape.kind == "sphere" or not np.allclose(shape.origin[:3, :3], np.eye(3), atol=1e-9):
        return shape
    size = list(shape.size)
    axis = 2 if shape.kind == "box" else 1
    size[axis] += change
    if size[axis] <= 0:
        raise ConfigError(f"{where}: the tool is too short for its collision shapes")
    origin = shape.origin.copy()
    origin[2, 3] += change / 2.0
    return CollisionShape(shape.kind, tuple(size), origin)


def _rotation_taking_z_to(axis: Array) -> Array:
    z = np.array([0.0, 0.0, 1.0])
    axis = axis / np.linalg.norm(axis)
    cross = np.cross(z, axis)
    sin, cos = np.linalg.norm(cross), float(z @ axis)
    if sin < 1e-12:
        return np.eye(3) if cos > 0 else np.diag([1.0, -1.0, -1.0])
    k = cross / sin
    skew = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    result: Array = np.eye(3) + sin * skew + (1 - cos) * skew @ skew
    return result


def _normalise(pre: Array, axes: Array, tip: Array) -> tuple[Array, Array, Array, Array]:
    """Rewrite rotation about ``axis_k`` as ``A_k Rz(q) A_k^T`` and fold each ``A`` into the
    neighbouring fixed transforms, so the inner loop only ever rotates about z."""
    n = len(axes)
    turns = [_rotation_taking_z_to(a) for a in axes]
    pre_rot, pre_trans = np.empty((n, 3, 3)), np.empty((n, 3))
    previous = np.eye(3)
    for k in range(n):
        pre_rot[k] = previous.T @ pre[k, :3, :3] @ turns[k]
        pre_trans[k] = previous.T @ pre[k, :3, 3]
        previous = turns[k]
    return pre_rot, pre_trans, previous.T @ tip[:3, :3], previous.T @ tip[:3, 3]


_Terms = list[tuple[int, int, float]]  # a fixed rotation's nonzero entries (k, j, value)


@dataclass(frozen=True)
class _ChainLists:
    """The normalised chain's constants as Python floats, for one configuration at a time:
    the nonzero entries of each fixed rotation and translation, in the order the batched
    code meets them."""

    pre_rot: list[_Terms]
    pre_trans: list[list[tuple[int, float]]]
    tip_rot: _Terms
    tip_trans: list[tuple[int, float]]

    @classmethod
    def of(cls, chain: KinematicChain) -> _ChainLists:
        return cls([_matrix_terms(r) for r in chain.pre_rot],
                   [_vector_terms(t) for t in chain.pre_trans],
                   _matrix_terms(chain.tip_rot), _vector_terms(chain.tip_trans))


def _matrix_terms(fixed: Array) -> _Terms:
    return [(k, j, float(fixed[k, j])) for k in range(3) for j in range(3)
            if fixed[k, j] != 0.0]


def _vector_terms(vector: Array) -> list[tuple[int, float]]:
    return [(k, float(vector[k])) for k in range(3) if vector[k] != 0.0]


def _one_frames(chain: _ChainLists, flat: Array) -> tuple[Array, Array, Array, Array]:
    """:meth:`KinematicChain.fast_frames` for one configuration ``flat (n, 1)``, on Python
    floats: a numpy call on one-element arrays costs more than the arithmetic, and the
    motion planner asks for single configurations thousands of times. The same operations
    in the same order (zero terms skipped alike), so the results are the same to the bit."""
    cos, sin = np.cos(flat)[:, 0].tolist(), np.sin(flat)[:, 0].tolist()
    rot = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
    pos = [0.0, 0.0, 0.0]
    origins, axes = [], []
    for k in range(len(cos)):
        moved = _rotate_one(rot, chain.pre_trans[k])
        pos = [pos[0] + moved[0], pos[1] + moved[1], pos[2] + moved[2]]
        placed = _compose_one(rot, chain.pre_rot[k])
        c, s = cos[k], sin[k]
        rot = [[x * c + y * s, y * c - x * s, z] for x, y, z in placed]
        origins.append(pos)
        axes.append([placed[0][2], placed[1][2], placed[2][2]])
    moved = _rotate_one(rot, chain.tip_trans)
    tip_pos = [pos[0] + moved[0], pos[1] + moved[1], pos[2] + moved[2]]
    return (np.array(origins), np.array(axes), np.array(_compose_one(rot, chain.tip_rot)),
            np.array(tip_pos))


def _compose_one(rot: list[list[float]], terms: _Terms) -> list[list[float]]:
    out = [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]
    for k, j, value in terms:
        for r in range(3):
            out[r][j] += rot[r][k] * value
    return out


def _rotate_one(rot: list[list[float]], terms: list[tuple[int, float]]) -> list[float]:
    out = [0.0, 0.0, 0.0]
    for k, value in terms:
        out[0] += rot[0][k] * value
        out[1] += rot[1][k] * value
        out[2] += rot[2][k] * value
    return out


def _compose(rot: Array, fixed: Array) -> Array:
    """``rot @ fixed`` for component-major ``rot (3, 3, m)`` and a constant ``fixed (3, 3)``,
    skipping the zero entries (fixed rotations are mostly axis permutations)."""
    out = np.zeros_like(rot)
    for k in range(3):
        for j in range(3):
            value = fixed[k, j]
            if value != 0.0:
                out[:, j] += rot[:, k] * value
    return out


def _rotate(rot: Array, vector: Array) -> Array:
    out = np.zeros(rot.shape[1:])
    for k in range(3):
        if vector[k] != 0.0:
            out += rot[:, k] * vector[k]
    return out
