"""Time parameterisation of joint-space paths under velocity and acceleration limits.

- A straight path (two vertices) gets the time-optimal rest-to-rest profile in closed form
  (:mod:`p2p_core.motion.timing`): that is what toppra computes for a straight line, without
  its 15-25 ms per call and seconds of import (``tests/motion`` compares the two).
- A path with more vertices is timed by toppra along a cubic spline through its vertices,
  at rest at both ends. The spline leaves the polyline, so its samples are checked again by
  the caller; if they are not collision-free, each straight piece is timed rest-to-rest.

Every result is a list of samples, linear in time between samples, at most ``spacing_m``
apart in the displacement of any point of the arm.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from p2p_core.motion.timing import (
    FINE_FRACTION,
    displacement_bound,
    resample_by_displacement,
    sample_straight,
    samples_needed,
)
from p2p_core.robotics.spatial import Array

Timing = Literal["closed_form", "toppra"]


@dataclass(frozen=True)
class Limits:
    velocity: Array
    acceleration: Array
    levers: Array




@dataclass(frozen=True)
class TimedPath:
    """Samples of a timed path. ``fine_m > 0``: a straight path sampled ``fine_m`` apart
    (a bound valid for every configuration), to be thinned with the arm's actual motion."""

    times: Array
    positions: Array
    timing: Timing
    fine_m: float = 0.0

    @property
    def duration(self) -> float:
        return float(self.times[-1]) if len(self.times) else 0.0


def time_straight(q0: Array, q1: Array, limits: Limits, spacing_m: float) -> TimedPath:
    fine = spacing_m * FINE_FRACTION
    times, positions = sample_straight(q0, q1, limits.velocity, limits.acceleration,
                                       limits.levers, fine)
    return TimedPath(times, positions, "closed_form", fine)


def time_pieces(vertices: Array, limits: Limits, spacing_m: float) -> TimedPath:
    """Each straight piece rest-to-rest, one after the other."""
    times: list[Array] = [np.zeros(1)]
    positions: list[Array] = [vertices[:1]]
    clock = 0.0
    for start, end in itertools.pairwise(vertices):
        piece = TimedPath(*sample_straight(start, end, limits.velocity, limits.acceleration,
                                           limits.levers, spacing_m), "closed_form")
        times.append(clock + piece.times[1:])
        positions.append(piece.positions[1:])
        clock += piece.duration
    return TimedPath(np.concatenate(times), np.concatenate(positions), "closed_form")


def time_toppra(vertices: Array, limits: Limits, spacing_m: float,
                grid_points: int = 60) -> TimedPath | None:
    """Toppra along a spline through the vertices; None when toppra finds no profile."""
    import toppra
    import toppra.algorithm as algorithm
    import toppra.constraint as constraint

    toppra.setup_logging("ERROR")
    lengths = displacement_bound(np.diff(vertices, axis=0), limits.levers)
    knots = np.concatenate([[0.0], np.cumsum(np.maximum(lengths, 1e-9))])
    knots /= knots[-1]
    path = toppra.SplineInterpolator(knots, vertices, bc_type="clamped")
    velocity = constraint.JointVelocityConstraint(
        np.stack([-limits.velocity, limits.velocity], axis=1))
    acceleration = constraint.JointAccelerationConstraint(
        np.stack([-limits.acceleration, limits.acceleration], axis=1))
    instance = algorithm.TOPPRA([velocity, acceleration], path,
                                gridpoints=np.linspace(0.0, 1.0, grid_points),
                                parametrizer="ParametrizeConstAccel")
    trajectory: Any = instance.compute_trajectory(0.0, 0.0)
    if trajectory is None:
        return None
    duration = float(trajectory.duration)
    total = float(lengths.sum())
    dense = samples_needed(total, spacing_m / 4.0) * 2
    times = np.linspace(0.0, duration, dense + 1)
    positions = np.asarray(trajectory(times))
    positions[0], positions[-1] = vertices[0], vertices[-1]
    kept_t, kept_q = resample_by_displacement(times, positions, limits.levers, spacing_m)
    return TimedPath(kept_t, kept_q, "toppra")
