"""Which timing each path of the plan gets, under its arm's limits (:mod:`.timing` times).

A free move runs at ``velocity_scale`` of the URDF velocity limits, a move with contacts
allowed at ``contact_speed_scale``; acceleration limits are ``acceleration_per_velocity``
times the velocity limits (URDF has none).
"""

from __future__ import annotations

import itertools

import numpy as np

from p2p_core.motion.timing import displacement_bound, samples_needed
from p2p_core.protocols import PlannerWorld
from p2p_core.robotics.spatial import Array
from p2p_plugins.motion_ompl.context import PlanContext
from p2p_plugins.motion_ompl.timing import (
    Limits,
    TimedPath,
    time_pieces,
    time_straight,
    time_toppra,
)


def arm_limits(world: PlannerWorld, arm: int, scale: float,
               acceleration_per_velocity: float) -> Limits:
    _, _, velocity = world.joint_limits(arm)
    scaled = velocity * scale
    return Limits(scaled, scaled * acceleration_per_velocity, world.lever_arms(arm))


class PathTimer:
    def __init__(self, context: PlanContext):
        self.context = context
        world, settings = context.world, context.settings
        self.limits = [arm_limits(world, a, settings.velocity_scale,
                                  settings.acceleration_per_velocity)
                       for a in range(context.n_arms)]
        self.contact_limits = [arm_limits(world, a, settings.contact_speed_scale,
                                          settings.acceleration_per_velocity)
                               for a in range(context.n_arms)]

    def contact(self, arm: int, start: Array, goal: Array) -> TimedPath:
        """A straight move with contacts allowed: closed form at the contact speed."""
        return time_straight(start, goal, self.contact_limits[arm],
                             self.context.settings.sample_spacing_m)

    def free(self, arm: int, vertices: Array, smooth: bool = False) -> TimedPath:
        """Straight: closed form. Several pieces: toppra along a spline when ``smooth`` (a
        planned path) or when the params ask for toppra, else each piece rest-to-rest."""
        settings = self.context.settings
        spacing = settings.sample_spacing_m
        limits = self.limits[arm]
        if len(vertices) == 2 and settings.timing != "toppra":
            return time_straight(vertices[0], vertices[1], limits, spacing)
        if smooth or settings.timing == "toppra":
            timed = time_toppra(vertices, limits, spacing)
            if timed is not None:
                return timed
        return time_pieces(vertices, limits, spacing)

    def free_checked(self, arm: int, vertices: Array, smooth: bool) -> TimedPath:
        """Toppra's spline leaves the validated polyline: its samples are checked (every
        chord at the world's resolution, in one batch); if that fails, each straight piece
        of the polyline itself is timed rest-to-rest."""
        timed = self.free(arm, vertices, smooth)
        if timed.timing == "toppra" and not self._chords_valid(arm, timed.positions):
            return time_pieces(vertices, self.limits[arm],
                               self.context.settings.sample_spacing_m)
        return timed

    def _chords_valid(self, arm: int, positions: Array) -> bool:
        world = self.context.world
        levers = world.lever_arms(arm)
        dense = [positions[:1]]
        for a, b in itertools.pairwise(positions):
            count = samples_needed(float(displacement_bound(b - a, levers)),
                                   world.resolution_m)
            s = np.linspace(0.0, 1.0, count + 1)[1:, None]
            dense.append(a + s * (b - a))
        return bool(world.valid_many(arm, np.concatenate(dense)).all())
