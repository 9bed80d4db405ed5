"""Rigid transforms as plain numpy arrays: 4x4 homogeneous matrices, batched on leading axes.

Conventions: a pose ``T`` maps child coordinates to parent coordinates; URDF ``rpy`` is
fixed-axis roll-pitch-yaw, ``R = Rz(yaw) @ Ry(pitch) @ Rx(roll)``; quaternions are
``(x, y, z, w)`` like pybullet's.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from p2p_core.contract_types import Array as Array  # defined beside the plugin contract


def rot_x(angle: float) -> Array:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rot_y(angle: float) -> Array:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rot_z(angle: float) -> Array:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rpy_to_matrix(roll: float, pitch: float, yaw: float) -> Array:
    result: Array = rot_z(yaw) @ rot_y(pitch) @ rot_x(roll)
    return result


def pose(rotation: Array | None = None, translation: Array | Sequence[float] | None = None
         ) -> Array:
    """A 4x4 pose from a 3x3 rotation and a translation (either may be omitted)."""
    result = np.eye(4)
    if rotation is not None:
        result[:3, :3] = rotation
    if translation is not None:
        result[:3, 3] = np.asarray(translation, dtype=float)
    return result


def pose_xyz_yaw(xyz: Array | Sequence[float], yaw: float) -> Array:
    return pose(rot_z(yaw), xyz)


def invert(transform: Array) -> Array:
    """Inverse of (a batch of) rigid transforms."""
    rotation_t = np.swapaxes(transform[..., :3, :3], -1, -2)
    result = np.zeros_like(transform)
    result[..., :3, :3] = rotation_t
    result[..., :3, 3] = -np.einsum("...ij,...j->...i", rotation_t, transform[..., :3, 3])
    result[..., 3, 3] = 1.0
    return result


def axis_angle_matrices(axes: Array, angles: Array) -> Array:
    """Rotation matrices about unit ``axes`` (..., 3) by ``angles`` (...): Rodrigues, batched."""
    x, y, z = axes[..., 0], axes[..., 1], axes[..., 2]
    c, s = np.cos(angles), np.sin(angles)
    t = 1.0 - c
    out = np.empty((*np.shape(angles), 3, 3))
    out[..., 0, 0] = c + x * x * t
    out[..., 0, 1] = x * y * t - z * s
    out[..., 0, 2] = x * z * t + y * s
    out[..., 1, 0] = y * x * t + z * s
    out[..., 1, 1] = c + y * y * t
    out[..., 1, 2] = y * z * t - x * s
    out[..., 2, 0] = z * x * t - y * s
    out[..., 2, 1] = z * y * t + x * s
    out[..., 2, 2] = c + z * z * t
    return out


def rotation_log(rotation: Array) -> Array:
    """Axis-angle vector (..., 3) of rotation matrices (..., 3, 3); robust near 0 and pi."""
    trace = np.einsum("...ii->...", rotation)
    cos_angle = np.clip((trace - 1.0) / 2.0, -1.0, 1.0)
    angle = np.arccos(cos_angle)
    skew = np.stack(
        [
            rotation[..., 2, 1] - rotation[..., 1, 2],
            rotation[..., 0, 2] - rotation[..., 2, 0],
            rotation[..., 1, 0] - rotation[..., 0, 1],
        ],
        axis=-1,
    )
    sin_angle = np.sin(angle)
    small = sin_angle > 1e-6
    scale = np.where(small, angle / np.where(small, 2.0 * sin_angle, 1.0), 0.5)
    result: Array = skew * scale[..., None]
    # Near pi the skew part vanishes: take the axis from the symmetric part instead.
    near_pi = (~small) & (cos_angle < 0.0)
    if np.any(near_pi):
        sym = (rotation[near_pi] + np.eye(3)) / 2.0
        diag = np.clip(np.einsum("...ii->...i", sym), 0.0, None)
        axis = np.sqrt(diag)
        column = np.argmax(diag, axis=-1)
        picked = sym[np.arange(len(column)), :, column]
        signs = np.where(picked >= 0, 1.0, -1.0)
        axis = axis * signs
        axis /= np.linalg.norm(axis, axis=-1, keepdims=True)
        result[near_pi] = axis * angle[near_pi][..., None]
    return result


def rotation_angle(rotation: Array) -> Array:
    """Angle (rad) of rotation matrices: the geodesic distance to the identity."""
    trace = np.einsum("...ii->...", rotation)
    result: Array = np.arccos(np.clip((trace - 1.0) / 2.0, -1.0, 1.0))
    return result


def pose_errors(current: Array, target: Array) -> tuple[Array, Array]:
    """Position error (m) and rotation error (rad) between batches of poses."""
    position = np.linalg.norm(target[..., :3, 3] - current[..., :3, 3], axis=-1)
    relative = np.einsum("...ji,...jk->...ik", current[..., :3, :3], target[..., :3, :3])
    return position, rotation_angle(relative)


def matrix_to_quaternion(rotation: Array) -> Array:
    """Quaternion (x, y, z, w) of one rotation matrix, w >= 0."""
    m = rotation
    trace = m[0, 0] + m[1, 1] + m[2, 2]
    if trace > 0:
        s = 2.0 * np.sqrt(trace + 1.0)
        q = [(m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s, s / 4]
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = 2.0 * np.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2])
        q = [s / 4, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s, (m[2, 1] - m[1, 2]) / s]
    elif m[1, 1] > m[2, 2]:
        s = 2.0 * np.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2])
        q = [(m[0, 1] + m[1, 0]) / s, s / 4, (m[1, 2] + m[2, 1]) / s, (m[0, 2] - m[2, 0]) / s]
    else:
        s = 2.0 * np.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1])
        q = [(m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, s / 4, (m[1, 0] - m[0, 1]) / s]
    quat = np.asarray(q)
    quat /= np.linalg.norm(quat)
    return quat if quat[3] >= 0 else -quat


def matrices_to_quaternions(rotations: Array) -> Array:
    """Quaternions ``(..., 4)`` (x, y, z, w) of rotation matrices ``(..., 3, 3)``, all at
    once (Shepperd's method: per matrix, the form whose square root is largest)."""
    m = np.asarray(rotations, dtype=float).reshape(-1, 3, 3)
    d0, d1, d2 = m[:, 0, 0], m[:, 1, 1], m[:, 2, 2]
    forms = np.stack([d0 + d1 + d2, d0 - d1 - d2, d1 - d0 - d2, d2 - d0 - d1], axis=1)
    pick = np.argmax(forms, axis=1)
    root = np.sqrt(np.maximum(1.0 + forms[np.arange(len(m)), pick], 1e-300))
    r = 0.5 / root
    a21, a12 = m[:, 2, 1], m[:, 1, 2]
    a02, a20 = m[:, 0, 2], m[:, 2, 0]
    a10, a01 = m[:, 1, 0], m[:, 0, 1]
    by_form = [
        np.stack([(a21 - a12) * r, (a02 - a20) * r, (a10 - a01) * r, root / 2], axis=1),
        np.stack([root / 2, (a01 + a10) * r, (a02 + a20) * r, (a21 - a12) * r], axis=1),
        np.stack([(a01 + a10) * r, root / 2, (a12 + a21) * r, (a02 - a20) * r], axis=1),
        np.stack([(a02 + a20) * r, (a12 + a21) * r, root / 2, (a10 - a01) * r], axis=1),
    ]
    quat = np.choose(pick[:, None], by_form)
    quat /= np.linalg.norm(quat, axis=1, keepdims=True)
    result: Array = quat.reshape(*np.shape(rotations)[:-2], 4)
    return result


def quaternion_to_matrix(quat: Array | Sequence[float]) -> Array:
    x, y, z, w = np.asarray(quat, dtype=float) / np.linalg.norm(quat)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def boxes_overlap(a: Array, b: Array, margin: float) -> Array:
    """Whether boxes ``a (..., 6)`` and ``b (..., 6)`` (min xyz, max xyz; broadcast) come
    within ``margin`` of each other."""
    result: Array = np.all(
        (a[..., :3] <= b[..., 3:] + margin) & (b[..., :3] <= a[..., 3:] + margin), axis=-1)
    return result


def near_body_pairs(a: Array, b: Array, margin: float) -> tuple[Array, Array, Array]:
    """Rows ``p`` and bodies ``ka``, ``kb`` where box ``a[p, ka]`` comes within ``margin``
    of box ``b[p, kb]`` (``a (N, Ba, 6)``, ``b (N, Bb, 6)``).

    Axis by axis: y and z are compared only for the body pairs that x left close, which on
    arm-sized boxes is a small fraction of them."""
    close = ((a[:, :, None, 0] <= b[:, None, :, 3] + margin)
             & (b[:, None, :, 0] <= a[:, :, None, 3] + margin))
    p, ka, kb = np.nonzero(close)
    for axis in (1, 2):
        keep = ((a[p, ka, axis] <= b[p, kb, axis + 3] + margin)
                & (b[p, kb, axis] <= a[p, ka, axis + 3] + margin))
        p, ka, kb = p[keep], ka[keep], kb[keep]
    return p, ka, kb


def unique_rows(values: Array) -> tuple[Array, Array]:
    """``np.unique(values, axis=0, return_inverse=True)``'s rows and inverse (not sorted
    alike), by a one-dimensional key: several times faster. Rows that share a key are told
    apart the slow way."""
    values = np.asarray(values, dtype=float)
    weights = 1.0 + np.arange(values.shape[1]) * 0.6180339887
    _, first, inverse = np.unique(values @ weights, return_index=True, return_inverse=True)
    unique = values[first]
    inverse = inverse.reshape(-1)
    if not np.array_equal(unique[inverse], values):
        unique, inverse = np.unique(values, axis=0, return_inverse=True)
        inverse = inverse.reshape(-1)
    return unique, inverse


def box_of_box(size: Sequence[float], pose: Array) -> Array:
    """Axis-aligned box ``(6,)`` around an oriented box of ``size`` centred at ``pose``."""
    half = np.abs(pose[:3, :3]) @ (np.asarray(size) / 2.0)
    result: Array = np.concatenate([pose[:3, 3] - half, pose[:3, 3] + half])
    return result
