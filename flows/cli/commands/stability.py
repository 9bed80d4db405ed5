"""p2p stability FILE: force-balance analysis with optional loads, press and supports."""

from __future__ import annotations

import argparse
import math
from typing import Any

from pydantic import ValidationError

from p2p_core.artifacts.stability import (
    StabilityReport,
    StabilityRequest,
    SupportPillar,
    VirtualLoad,
)
from p2p_core.bricks import BrickDesign
from p2p_core.errors import InputError
from p2p_core.pydantic_errors import describe, one_line
from p2p_flows.cli.common import add_config_arguments, add_design_argument, read_config, read_design
from p2p_flows.cli.output import emit, warn
from p2p_flows.stages import Stages


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    parser = sub.add_parser("stability", help="force-balance stability analysis")
    add_design_argument(parser)
    parser.add_argument("--json", action="store_true", help="print one JSON document")
    parser.add_argument(
        "--load", action="append", default=[], metavar="X,Y,Z,KG[,HxW]",
        help="a virtual load brick (default 1x1) of KG kilograms at cell X,Y on layer Z; "
             "repeatable",
    )
    parser.add_argument(
        "--press", action="append", default=[], metavar="X,Y,Z",
        help="the robot's press: a 2.2 kg virtual 1x2 at X,Y on layer Z; repeatable",
    )
    parser.add_argument(
        "--support", action="append", default=[], metavar="X,Y,Z",
        help="a rigid grounded pillar under column X,Y holding the brick on layer Z; "
             "repeatable",
    )
    parser.add_argument(
        "--solver", default=None, metavar="NAME",
        help="a p2p.stability plugin (default: the config's stability, piqp): piqp, highs, "
             "connectivity",
    )
    add_config_arguments(parser)
    parser.set_defaults(func=run)


def _numbers(text: str, flag: str, count: int) -> list[str]:
    parts = [p.strip() for p in text.split(",")]
    if len(parts) not in (count, count + 1):
        raise InputError(f"{flag} {text!r}: expected {count} comma-separated numbers")
    return parts


def _int(text: str, flag: str, value: str) -> int:
    try:
        return int(text)
    except ValueError:
        raise InputError(f"{flag} {value!r}: {text!r} is not a whole number") from None


def parse_load(value: str) -> VirtualLoad:
    parts = _numbers(value, "--load", 4)
    x, y, z = (_int(p, "--load", value) for p in parts[:3])
    try:
        mass = float(parts[3])
    except ValueError:
        raise InputError(f"--load {value!r}: {parts[3]!r} is not a mass in kg") from None
    if not (math.isfinite(mass) and mass > 0):
        raise InputError(f"--load {value!r}: the mass must be more than 0 kg (got {parts[3]})")
    h = w = 1
    if len(parts) == 5:
        size = parts[4].lower().split("x")
        if len(size) != 2:
            raise InputError(f"--load {value!r}: footprint must look like 2x2")
        h, w = (_int(p, "--load", value) for p in size)
    try:
        return VirtualLoad(x=x, y=y, z=z, mass_kg=mass, h=h, w=w)
    except ValueError as exc:
        raise InputError(f"--load {value!r}: {_problem(exc)}") from None


def _cell(value: str, flag: str) -> tuple[int, int, int]:
    parts = _numbers(value, flag, 3)
    if len(parts) != 3:
        raise InputError(f"{flag} {value!r}: expected X,Y,Z")
    x, y, z = (_int(p, flag, value) for p in parts)
    return x, y, z


def parse_request(args: argparse.Namespace) -> StabilityRequest:
    loads = [parse_load(v) for v in args.load]
    for value in args.press:
        try:
            loads.append(VirtualLoad.press(*_cell(value, "--press")))
        except ValueError as exc:
            raise InputError(f"--press {value!r}: {_problem(exc)}") from None
    supports = []
    for value in args.support:
        x, y, z = _cell(value, "--support")
        if z < 1:
            raise InputError(f"--support {value!r}: the held brick must be on layer 1 or up")
        try:
            supports.append(SupportPillar.under(x, y, z))
        except ValueError as exc:
            raise InputError(f"--support {value!r}: {_problem(exc)}") from None
    return StabilityRequest(loads=tuple(loads), supports=tuple(supports))


def _problem(exc: ValueError) -> str:
    # A pydantic error's own text is several lines ending in a documentation link.
    if isinstance(exc, ValidationError):
        return describe(exc)
    return one_line(str(exc).strip()) or exc.__class__.__name__


def summary(report: StabilityReport, design: BrickDesign) -> dict[str, Any]:
    data = report.model_dump(mode="json")
    data["n_bricks"] = len(design.bricks)
    data["min_score"] = report.min_score
    return data


def human(report: StabilityReport, design: BrickDesign, file: str) -> str:
    verdict = "stable" if report.stable else "UNSTABLE"
    worst = ""
    if report.worst_brick is not None:
        brick = design.bricks[report.worst_brick]
        worst = (f", weakest brick {report.worst_brick} {brick.to_text()} "
                 f"score {report.min_score:.3f}")
    lines = [
        f"{file}: {verdict}{worst}",
        f"solver {report.solver} ({report.status}), {report.solve_time_s * 1e3:.1f} ms, "
        f"{report.n_variables} variables, {report.n_constraints} constraints",
    ]
    if report.message:
        lines.append(report.message)
    for failure in report.failures:
        brick = design.bricks[failure.brick]
        lines.append(f"  brick {failure.brick} {brick.to_text()}: "
                     f"{failure.reason.replace('_', ' ')}: {failure.detail}")
    if report.unheld_loads:
        lines.append(f"loads nothing carries: {list(report.unheld_loads)}")
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    config = read_config(args)
    design = read_design(args, config).design
    request = parse_request(args)
    stages = Stages.for_command(config, {"stability": ("--solver", args.solver)}, warn)
    checker = stages.plugin("stability", flag="--solver")
    report = checker.check(design, request)
    emit(summary(report, design), as_json=args.json, human=human(report, design, str(args.file)))
    return 0
