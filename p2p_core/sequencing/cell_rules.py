"""The supports a cell can give, checked on a finished sequence (the search applies the same
rules as it goes; the replay of an order found elsewhere needs them stated on their own)."""

from __future__ import annotations

import math

from p2p_core.artifacts.sequence import AssemblySequence, AssemblyStep, Support
from p2p_core.bricks import BrickDesign


def _press_centre(step: AssemblyStep) -> tuple[float, float]:
    return step.press_x + step.press_h / 2, step.press_y + step.press_w / 2


def _support_problem(step: AssemblyStep, support: Support, min_layer: int,
                     min_distance: float) -> str | None:
    if support.kind == "bottom" and support.z < min_layer:
        return (f"brick {step.brick}: a push from below at layer {support.z}, under the "
                f"lowest layer the cell reaches ({min_layer})")
    if support.kind == "top" and step.skill == "place_down" and min_distance > 0:
        cx, cy = _press_centre(step)
        distance = math.hypot(support.x + 0.5 - cx, support.y + 0.5 - cy)
        if distance < min_distance:
            return (f"brick {step.brick}: a hold from the top {distance:.1f} studs from the "
                    f"press, closer than the tools allow ({min_distance:g})")
    return None


def cell_rule_problems(design: BrickDesign, sequence: AssemblySequence,
                       support_from_below_min_layer: int = 0,
                       top_hold_min_distance_studs: float = 0.0,
                       place_up_min_layer: int = 0) -> list[str]:
    """Every support of ``sequence`` (steps and press options) the cell cannot give, and
    every press from below lower than the cell's tools reach."""
    problems = []
    for step in sequence.steps:
        z = design.bricks[step.brick].z if 0 <= step.brick < len(design.bricks) else 0
        if step.skill == "place_up" and z < place_up_min_layer:
            problems.append(f"brick {step.brick}: pressed up from below at layer {z}, under "
                            f"the lowest layer the cell reaches ({place_up_min_layer})")
        supports = [step.support, *(o.support for o in step.press_options)]
        for support in supports:
            if support is None:
                continue
            problem = _support_problem(step, support, support_from_below_min_layer,
                                       top_hold_min_distance_studs)
            if problem:
                problems.append(problem)
    return problems
