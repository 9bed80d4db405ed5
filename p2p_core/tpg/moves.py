"""Timed straight moves the graph puts in place of planned ones (shortcuts, skipped homes).

Each piece of a polyline is timed rest-to-rest under the arm's joint limits (closed form),
sampled finely with a bound that holds for every configuration, then thinned with the
actual motion of the arm's body corners, as the motion planner does: no point of the arm
moves more than the plan's ``sample_spacing_m`` between two kept samples.
"""

from __future__ import annotations

import itertools

import numpy as np

from p2p_core.artifacts.motion import MotionPlan, MotionSegment, Trajectory
from p2p_core.motion.timing import (
    FINE_FRACTION,
    sample_straight,
    straight_profile,
    thin_samples,
)
from p2p_core.protocols import SchedulerWorld
from p2p_core.robotics.spatial import Array


def polyline_duration(plan: MotionPlan, arm: int, vertices: Array) -> float:
    """How long :func:`timed_polyline` takes, without sampling it."""
    velocity = np.asarray(plan.velocity_limits_rad_s[arm])
    acceleration = np.asarray(plan.acceleration_limits_rad_s2[arm])
    return sum(straight_profile(end - start, velocity, acceleration).duration_s
               for start, end in itertools.pairwise(np.asarray(vertices, dtype=float)))


def timed_polyline(plan: MotionPlan, world: SchedulerWorld, arm: int, vertices: Array
                   ) -> tuple[Array, Array]:
    """Times ``(k,)`` and joints ``(k, n)`` of the polyline, at rest at every vertex."""
    velocity = np.asarray(plan.velocity_limits_rad_s[arm])
    acceleration = np.asarray(plan.acceleration_limits_rad_s2[arm])
    levers = world.lever_arms(arm)
    fine = plan.sample_spacing_m * FINE_FRACTION
    times: list[Array] = [np.zeros(1)]
    positions: list[Array] = [np.asarray(vertices[:1], dtype=float)]
    clock = 0.0
    for start, end in itertools.pairwise(np.asarray(vertices, dtype=float)):
        t, q = sample_straight(start, end, velocity, acceleration, levers, fine)
        points = world.body_points(arm, q)
        t, q = thin_samples(t, q, points, fine, plan.sample_spacing_m)
        times.append(clock + t[1:])
        positions.append(q[1:])
        clock += float(t[-1])
    return np.concatenate(times), np.concatenate(positions)


def polyline_segment(plan: MotionPlan, world: SchedulerWorld, segment: MotionSegment,
                     vertices: Array, message: str) -> MotionSegment:
    """``segment`` moving along the polyline instead (same skill, arm, contact sets)."""
    times, positions = timed_polyline(plan, world, segment.arm, vertices)
    return with_samples(segment, times, positions, len(vertices) - 1, message)


def resting_segment(segment: MotionSegment, q: Array, duration_s: float,
                    message: str) -> MotionSegment:
    """``segment`` standing still at ``q`` for ``duration_s`` (a dwell elsewhere, or a
    transit that has nothing left to do)."""
    return with_samples(segment, np.array([0.0, duration_s]), np.stack([q, q]), 1, message)


def segment_samples(segment: MotionSegment) -> Array:
    """The segment's joints at every sample ``(k, n)``."""
    assert segment.trajectory is not None
    return np.asarray(segment.trajectory.positions, dtype=float)


def segment_start(segment: MotionSegment) -> Array:
    start: Array = segment_samples(segment)[0]
    return start


def segment_end(segment: MotionSegment) -> Array:
    end: Array = segment_samples(segment)[-1]
    return end


def with_samples(segment: MotionSegment, times: Array, positions: Array, pieces: int,
                 message: str) -> MotionSegment:
    trajectory = segment.trajectory
    assert trajectory is not None
    moving = segment.kind != "dwell"
    return segment.model_copy(update={
        "trajectory": Trajectory(joint_names=trajectory.joint_names,
                                 times_s=tuple(float(t) for t in np.round(times, 6)),
                                 positions=tuple(tuple(float(v) for v in row)
                                                 for row in positions)),
        "duration_s": float(round(float(times[-1]), 6)), "pieces": pieces,
        "status": "straight" if moving else segment.status,
        "timing": "closed_form" if moving else segment.timing,
        "message": message,
    })
