"""p2p sequence FILE: a physically executable assembly order (assembly by disassembly)."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from p2p_core.artifacts import AssemblySequence
from p2p_core.bricks import BrickDesign
from p2p_core.errors import InputError
from p2p_core.formats import save_design
from p2p_flows.cli.arguments import seconds, seed
from p2p_flows.cli.common import add_config_arguments, add_design_argument, read_config, read_design
from p2p_flows.cli.out_paths import check_output_file
from p2p_flows.cli.output import emit, warn
from p2p_flows.stages import Stages


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    parser = sub.add_parser("sequence", help="a physically executable assembly order")
    add_design_argument(parser)
    parser.add_argument("--json", action="store_true", help="print one JSON document")
    parser.add_argument("--ldr", type=Path, default=None, metavar="OUT.ldr",
                        help="also write the design as LDraw, one 0 STEP per assembly step")
    parser.add_argument("--out", type=Path, default=None, metavar="SEQ.json",
                        help="also write the AssemblySequence artifact")
    parser.add_argument("--solver", default=None, metavar="NAME",
                        help="the p2p.stability plugin (default: the config's, piqp)")
    parser.add_argument("--sequencer", default=None, metavar="NAME",
                        help="the p2p.sequencers plugin (default: the config's, disassembly)")
    parser.add_argument("--seed", type=seed, default=None, help="search seed (default: run.seed)")
    parser.add_argument("--time-budget", type=seconds, default=None, metavar="S",
                        help="search time limit in seconds (default: the sequencer's params)")
    add_config_arguments(parser)
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    config = read_config(args)
    design = read_design(args, config).design
    if args.time_budget is not None and args.time_budget <= 0:
        raise InputError(f"--time-budget {args.time_budget}: must be more than 0 seconds")
    if args.ldr is not None and args.ldr.suffix.lower() not in (".ldr", ".mpd"):
        raise InputError(f"--ldr {args.ldr}: the file must end in .ldr or .mpd")
    for flag, path in (("--out", args.out), ("--ldr", args.ldr)):
        if path is not None:
            check_output_file(path, flag)
    extra = {"time_budget_s": args.time_budget} if args.time_budget is not None else {}
    stages = Stages.for_command(
        config, {"stability": ("--solver", args.solver),
                 "sequencer": ("--sequencer", args.sequencer)}, warn, {"sequencer": extra})
    checker = stages.plugin("stability", flag="--solver")
    sequencer = stages.plugin("sequencer", flag="--sequencer")
    seed = config.run.seed if args.seed is None else args.seed
    sequence: AssemblySequence = sequencer.sequence(design, checker, seed)
    data = summary(sequence, design)
    if args.out is not None:
        data["sequence_path"] = str(sequence.save(args.out))
    if args.ldr is not None and sequence.found:
        data["ldr_path"] = str(save_design(design, args.ldr, steps=ldraw_steps(design, sequence)))
    emit(data, as_json=args.json, human=human(sequence, design, str(args.file), data))
    return 0


def ldraw_steps(design: BrickDesign, sequence: AssemblySequence) -> list[list[int]]:
    """One step per placed brick; the fixed (pedestal) bricks, if any, are step 0."""
    fixed = [k for k, b in enumerate(design.bricks) if b.fixed]
    return ([fixed] if fixed else []) + [[k] for k in sequence.order]


def summary(sequence: AssemblySequence, design: BrickDesign) -> dict[str, Any]:
    steps = [
        {
            "brick": s.brick,
            "size": design.bricks[s.brick].size,
            "at": [design.bricks[s.brick].x, design.bricks[s.brick].y, design.bricks[s.brick].z],
            "skill": s.skill,
            "press": {"x": s.press_x, "y": s.press_y, "h": s.press_h, "w": s.press_w,
                      "side": s.press_side},
            "support": s.support.model_dump(mode="json") if s.support else None,
            "margin": s.margin,
            "proof": s.proof,
        }
        for s in sequence.steps
    ]
    return {
        "found": sequence.found,
        "order": list(sequence.order),
        "steps": steps,
        "time_s": sequence.time_s,
        "stability_evaluations": sequence.stability_evaluations,
        "stability_batches": sequence.stability_batches,
        "stability_solver": sequence.stability_solver,
        "unplaceable": [u.model_dump(mode="json") for u in sequence.unplaceable],
        "reason": sequence.reason,
        "n_bricks": len(design.bricks),
        "n_fixed": sum(b.fixed for b in design.bricks),
        "n_supported": sum(s.support is not None for s in sequence.steps),
        "n_place_up": sum(s.skill == "place_up" for s in sequence.steps),
        "states_expanded": sequence.states_expanded,
        "backtracks": sequence.backtracks,
        "timed_out": sequence.timed_out,
        "seed": sequence.seed,
        "sequencer": sequence.sequencer,
    }


def human(sequence: AssemblySequence, design: BrickDesign, file: str,
          data: dict[str, Any]) -> str:
    head = (f"{file}: {'sequence found' if sequence.found else 'NO SEQUENCE'}: "
            f"{len(sequence.order)} steps, {data['n_supported']} supported, "
            f"{data['n_place_up']} place-up; {sequence.stability_evaluations} stability "
            f"evaluations ({sequence.stability_solver}), {sequence.time_s:.2f} s")
    lines = [head]
    for number, step in enumerate(sequence.steps, start=1):
        brick = design.bricks[step.brick]
        support = ""
        if step.support is not None:
            support = (f", support {step.support.kind} at ({step.support.x},{step.support.y},"
                       f"{step.support.z})")
        lines.append(f"{number:4d}. brick {step.brick} {brick.to_text()} "
                     f"{step.skill.replace('_', '-')}, press {step.press_h}x{step.press_w} at "
                     f"({step.press_x},{step.press_y}){support}, margin {step.margin:.3f}")
    if not sequence.found:
        lines.append(sequence.reason)
        lines += [f"  brick {u.brick} {design.bricks[u.brick].to_text()}: {u.reason}"
                  for u in sequence.unplaceable]
    for key in ("sequence_path", "ldr_path"):
        if key in data:
            lines.append(f"wrote {data[key]}")
    return "\n".join(lines)
