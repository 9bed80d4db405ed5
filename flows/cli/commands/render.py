"""p2p render FILE -o OUT.png|OUT.html: a picture or a 3D viewer of a design.

The output's extension picks the renderer: ``.png`` the ``raster`` plugin, ``.html`` the
``html`` viewer (with the config's renderer params where it names the same plugin).
``--heatmap`` colours each brick by its stability score from the ``--solver`` plugin (by
default the config's stability stage, ``piqp``); ``--sequence`` gives an assembly order
(the viewer's step slider; with ``--step K`` a PNG of step K).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import Any

from p2p_core.artifacts import AssemblySequence, StabilityReport
from p2p_core.atomic import write_bytes_atomic
from p2p_core.bricks import BrickDesign
from p2p_core.errors import InputError, PluginNotFoundError
from p2p_core.rendering import NAMED_VIEWS
from p2p_flows.cli.common import add_config_arguments, add_design_argument, read_config, read_design
from p2p_flows.cli.out_paths import check_output_file
from p2p_flows.cli.output import emit, warn
from p2p_flows.stages import Stages

RENDERER_BY_SUFFIX = {".png": "raster", ".html": "html"}


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    parser = sub.add_parser("render", help="picture (.png) or 3D viewer (.html) of a design")
    add_design_argument(parser)
    parser.add_argument("-o", "--out", type=Path, required=True, help="OUT.png or OUT.html")
    parser.add_argument(
        "--view", default="iso",
        help=f"{', '.join(NAMED_VIEWS)}, or AZ:EL in degrees (default iso)",
    )
    parser.add_argument("--size", type=int, default=512, help="picture edge in pixels")
    parser.add_argument("--heatmap", action="store_true",
                        help="colour bricks by stability score (failing bricks red)")
    parser.add_argument("--solver", default=None,
                        help="stability plugin for --heatmap (default: the config's, piqp)")
    parser.add_argument("--sequence", type=Path, default=None,
                        help="an AssemblySequence JSON: the order for steps")
    parser.add_argument("--step", type=int, default=None,
                        help="with --sequence: picture of step K (1 = first brick)")
    parser.add_argument("--json", action="store_true", help="print one JSON document")
    add_config_arguments(parser)
    parser.set_defaults(func=run)


def renderer_name(path: Path) -> str:
    suffix = path.suffix.lower()
    if suffix not in RENDERER_BY_SUFFIX:
        raise InputError(
            f"{path}: unknown output type {suffix or '(no extension)'!r}; use .png or .html"
        )
    return RENDERER_BY_SUFFIX[suffix]


def stability_report(design: BrickDesign, stages: Stages) -> StabilityReport:
    try:
        checker = stages.plugin("stability", flag="--solver", needed_by="--heatmap")
    except (ImportError, AttributeError) as exc:
        raise PluginNotFoundError(
            f"--heatmap: stability plugin {stages.plugin_name('stability')!r} cannot be "
            f"loaded ({exc})"
        ) from None
    report: StabilityReport = checker.check(design)
    return report


def read_order(path: Path | None, step: int | None) -> tuple[list[int] | None, int | None]:
    """The assembly order of a sequence file, and the brick of ``step`` (1-based) if asked."""
    if path is None:
        if step is not None:
            raise InputError("--step needs --sequence FILE (an assembly order)")
        return None, None
    sequence = AssemblySequence.load(path)
    if not sequence.found or not sequence.order:
        raise InputError(f"{path}: the sequence has no order ({sequence.reason or 'not found'})")
    order = list(sequence.order)
    if step is None:
        return order, None
    if not 1 <= step <= len(order):
        raise InputError(f"--step {step}: the sequence has steps 1..{len(order)}")
    return order, order[step - 1]


def run(args: argparse.Namespace) -> int:
    start = time.perf_counter()
    chosen = renderer_name(args.out)
    stages = Stages.for_command(read_config(args), {
        "renderer": ("-o", chosen),
        "stability": ("--solver", args.solver if args.heatmap else None)}, warn)
    renderer = stages.plugin("renderer")
    check_output_file(args.out, "-o")
    design = read_design(args).design
    order, highlight = read_order(args.sequence, args.step)
    report = stability_report(design, stages) if args.heatmap else None
    data = renderer.render(
        design, view=args.view, size=args.size,
        scores=report.scores if report is not None else None,
        highlight=highlight, order=order,
    )
    path = write_bytes_atomic(args.out, data)
    result: dict[str, Any] = {
        "out": str(path), "renderer": renderer.name, "view": args.view, "size": args.size,
        "n_bricks": len(design.bricks), "bytes": len(data),
        "steps": len(order) if order is not None else None, "step_brick": highlight,
        "heatmap": None if report is None else {
            "solver": report.solver, "stable": report.stable,
            "failing": list(report.failing),
            "min_score": min(report.scores) if report.scores else None,
        },
        "time_s": round(time.perf_counter() - start, 4),
    }
    human = f"wrote {path} ({len(design.bricks)} bricks, {renderer.name})"
    if report is not None:
        human += (f"; {'stable' if report.stable else 'UNSTABLE'}, "
                  f"{len(report.failing)} failing bricks in red")
    emit(result, as_json=args.json, human=human)
    return 0
