"""The sequential planner's settings: the plugin's params as the planner reads them."""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class Settings:
    velocity_scale: float = 0.5
    contact_speed_scale: float = 0.2
    acceleration_per_velocity: float = 2.0
    dwell_s: dict[str, float] = field(default_factory=lambda: {
        "detect_error": 0.3, "detect_pick": 0.3, "detect_place": 0.3, "detect_anomaly": 0.5,
        "wait": 0.0})
    sample_spacing_m: float = 0.008
    rrt_time_limit_s: float = 2.0
    total_time_limit_s: float = 120.0
    rrt_range_rad: float = 0.6
    simplify: str = "rope"  # rope: reduceVertices + ropeShortcutPath; max: simplifyMax
    timing: str = "auto"  # auto: closed form for straight paths, toppra otherwise
    back_off_m: float = 0.08
    entry_lifts_m: tuple[float, ...] = (0.01, 0.02, 0.03, 0.05, 0.08)
    # A probe checks every skill's waypoints and contact moves, scene events included, but
    # jumps over free moves and times nothing: a failing waypoint shows in a fraction of
    # the full plan's time (the RRT queries), and the allocation can be re-solved without it.
    probe: bool = False
