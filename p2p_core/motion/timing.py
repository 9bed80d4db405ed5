"""Time-optimal timing of a straight joint-space motion, and sampling by displacement.

Along a straight line ``q(s) = q0 + s (q1 - q0)``, ``s`` in [0, 1], joint velocity limits
``|ds/dt (q1 - q0)_k| <= v_k`` and acceleration limits ``|d2s/dt2 (q1 - q0)_k| <= a_k``
become one bound each on the path speed and acceleration, ``V = min_k v_k / |dq_k|`` and
``A = min_k a_k / |dq_k|``. The time-optimal rest-to-rest motion is then a trapezoid (or a
triangle when ``V`` is not reached): exactly what time-optimal path parameterisation (TOPP,
e.g. toppra) computes for a straight line, in closed form. Multi-vertex paths are timed by
toppra in the planner plugin.

Samples are placed so that no point of the arm moves more than ``spacing_m`` between two
consecutive samples: the displacement of a point under a joint change ``dq`` is at most
``sum_k lever_k |dq_k|``, with ``lever_k`` an upper bound on the distance of any point of
the arm (and what it holds) from joint ``k``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from p2p_core.robotics.spatial import Array

# Straight moves are sampled this much finer than the sample spacing, then thinned with the
# arm's actual motion (:func:`thin_samples`): the planner's and the graph's alike.
FINE_FRACTION = 0.25


@dataclass(frozen=True)
class PathProfile:
    """Path parameter ``s(t)`` of a trapezoidal rest-to-rest motion from 0 to 1."""

    speed: float  # peak ds/dt
    accel: float  # ds2/dt2
    duration_s: float

    @property
    def ramp_s(self) -> float:
        return self.speed / self.accel if self.accel > 0 else 0.0

    def s_at(self, t: Array) -> Array:
        t = np.clip(np.asarray(t, dtype=float), 0.0, self.duration_s)
        if self.duration_s <= 0:
            ones: Array = np.ones_like(t)
            return ones
        ramp, a, v, total = self.ramp_s, self.accel, self.speed, self.duration_s
        up = 0.5 * a * t**2
        cruise = 0.5 * a * ramp**2 + v * (t - ramp)
        down = 1.0 - 0.5 * a * (total - t) ** 2
        result: Array = np.where(t < ramp, up, np.where(t <= total - ramp, cruise, down))
        return np.clip(result, 0.0, 1.0)

    def t_at(self, s: Array) -> Array:
        """Inverse of :meth:`s_at`."""
        s = np.clip(np.asarray(s, dtype=float), 0.0, 1.0)
        if self.duration_s <= 0:
            zeros: Array = np.zeros_like(s)
            return zeros
        ramp, a, v, total = self.ramp_s, self.accel, self.speed, self.duration_s
        s_ramp = 0.5 * a * ramp**2
        up = np.sqrt(2.0 * s / a)
        cruise = ramp + (s - s_ramp) / v
        down = total - np.sqrt(np.maximum(2.0 * (1.0 - s) / a, 0.0))
        result: Array = np.where(s < s_ramp, up, np.where(s <= 1.0 - s_ramp, cruise, down))
        return result


def straight_profile(dq: Array, velocity: Array, acceleration: Array) -> PathProfile:
    """The time-optimal rest-to-rest profile of the straight motion ``dq``."""
    moving = np.abs(dq) > 1e-12
    if not moving.any():
        return PathProfile(0.0, 0.0, 0.0)
    speed = float(np.min(velocity[moving] / np.abs(dq[moving])))
    accel = float(np.min(acceleration[moving] / np.abs(dq[moving])))
    if speed * speed / accel >= 1.0:  # triangle: the speed limit is never reached
        peak = math.sqrt(accel)
        return PathProfile(peak, accel, 2.0 / peak)
    return PathProfile(speed, accel, 1.0 / speed + speed / accel)


def displacement_bound(dq: Array, levers: Array) -> Array:
    """Upper bound (m) on how far any point moves under joint changes ``dq (..., n)``."""
    result: Array = np.abs(dq) @ np.asarray(levers, dtype=float)
    return result


def samples_needed(length_m: float, spacing_m: float) -> int:
    """Intervals so that each is at most ``spacing_m`` long (at least one)."""
    return max(1, math.ceil(length_m / spacing_m - 1e-9))


def sample_straight(q0: Array, q1: Array, velocity: Array, acceleration: Array,
                    levers: Array, spacing_m: float) -> tuple[Array, Array]:
    """Times ``(k,)`` and joints ``(k, n)`` of the timed straight motion, equally spaced in
    the path parameter so that consecutive samples are within ``spacing_m``."""
    q0, q1 = np.asarray(q0, dtype=float), np.asarray(q1, dtype=float)
    dq = q1 - q0
    profile = straight_profile(dq, velocity, acceleration)
    count = samples_needed(float(displacement_bound(dq, levers)), spacing_m)
    s = np.linspace(0.0, 1.0, count + 1)
    times = profile.t_at(s)
    times[0], times[-1] = 0.0, profile.duration_s
    positions = q0 + s[:, None] * dq
    positions[-1] = q1
    return times, positions


def resample_by_displacement(times: Array, positions: Array, levers: Array,
                             spacing_m: float) -> tuple[Array, Array]:
    """Keep a subset of dense samples (a timed curve) so that consecutive kept samples are
    within ``spacing_m``; the first and last are always kept. Dense input must itself be
    finer than ``spacing_m``."""
    steps = displacement_bound(np.diff(positions, axis=0), levers)
    keep = [0]
    travelled = 0.0
    for index, step in enumerate(steps, start=1):
        if travelled + step > spacing_m:
            if keep[-1] != index - 1:
                keep.append(index - 1)
            travelled = step
        else:
            travelled += step
    if keep[-1] != len(times) - 1:
        keep.append(len(times) - 1)
    chosen = np.asarray(keep)
    return times[chosen], positions[chosen]


def thin_samples(times: Array, positions: Array, points: Array, fine_bound_m: float,
                 spacing_m: float) -> tuple[Array, Array]:
    """Keep a subset of a straight path's samples so that no point of the arm moves more
    than ``spacing_m`` between consecutive kept samples.

    ``points (N, P, 3)``: the world's body corners at every sample; ``fine_bound_m`` bounds
    the displacement between two consecutive given samples (they are that dense). Between
    kept samples ``a`` and ``b`` a point moves at most the sum, over the given steps, of the
    farthest corner's step, plus one fine step for the part between samples.
    """
    if len(times) <= 2:
        return times, positions
    steps = np.linalg.norm(np.diff(points, axis=0), axis=-1).max(axis=1)
    travelled = np.concatenate([[0.0], np.cumsum(steps)])
    budget = max(spacing_m - fine_bound_m, 1e-9)
    keep = [0]
    for index in range(1, len(times)):
        if travelled[index] - travelled[keep[-1]] > budget and keep[-1] != index - 1:
            keep.append(index - 1)
    if keep[-1] != len(times) - 1:
        keep.append(len(times) - 1)
    chosen = np.asarray(keep)
    return times[chosen], positions[chosen]
