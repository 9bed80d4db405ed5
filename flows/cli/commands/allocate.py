"""p2p allocate FILE: assembly sequence + task allocation (which arm places and supports)."""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import Any

from p2p_core import registry
from p2p_core.artifacts import AssemblySequence, TaskPlan
from p2p_core.bricks import BrickDesign
from p2p_core.robotics.allocation import file_order_sequence
from p2p_core.robotics.workcell_settings import WorkcellSettings
from p2p_flows.cli.arguments import seconds
from p2p_flows.cli.common import add_config_arguments, add_design_argument, read_config, read_design
from p2p_flows.cli.out_paths import check_output_file
from p2p_flows.cli.output import emit, warn
from p2p_flows.stages import Stages


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    parser = sub.add_parser("allocate", help="assembly sequence + task allocation to the arms")
    add_design_argument(parser)
    parser.add_argument("--json", action="store_true", help="print one JSON document")
    parser.add_argument(
        "--sequence", type=Path, default=None, metavar="SEQ.json",
        help="an AssemblySequence artifact file to allocate (instead of running a sequencer)",
    )
    parser.add_argument("--cell", default=None,
                        help="the run's workcell: a cell YAML, or the name of a cell shipped "
                             "with p2p (sets workcell.cell; default: the config's, gp4_dual)")
    parser.add_argument("--time-limit", type=seconds, default=None, metavar="S",
                        help="MILP time limit in seconds")
    parser.add_argument("--out", type=Path, default=None, metavar="PLAN.json",
                        help="write the TaskPlan artifact here")
    add_config_arguments(parser)
    parser.set_defaults(func=run)


def obtain_sequence(design: BrickDesign, args: argparse.Namespace, stages: Stages
                    ) -> tuple[AssemblySequence, str]:
    """The sequence and where it came from: --sequence, else the configured sequencer, else
    (the config sets it to null, or no sequencer can load) the file order."""
    if args.sequence is not None:
        return AssemblySequence.load(args.sequence), f"file {args.sequence}"
    config = stages.config
    unchecked = "every brick placed down, no supports, stability not checked"
    if not stages.enabled("sequencer"):
        return file_order_sequence(design), (
            f"design file order (the config sets sequencer to null and no --sequence was "
            f"given): {unchecked}")
    # When no sequencer at all can load (none installed, or the allow/deny lists exclude
    # them all) the file order is the documented fallback.
    if not registry.installed("sequencer", allow=config.plugins.allow, deny=config.plugins.deny):
        return file_order_sequence(design), (
            "design file order (no sequencer plugin is installed and no --sequence was "
            f"given): {unchecked}")
    stages.plugin("stability", needed_by="the sequencer")  # the one-line error comes first
    sequence = stages.sequence(design)
    return sequence, f"sequencer {stages.plugin_name('sequencer')}"


def _allocator_params(args: argparse.Namespace) -> dict[str, Any]:
    params: dict[str, Any] = {}
    if args.time_limit is not None:
        params["time_limit_s"] = args.time_limit
    return params


def summary(plan: TaskPlan, sequence: AssemblySequence, source: str,
            sequence_time_s: float) -> dict[str, Any]:
    return {
        "feasible": plan.feasible,
        "reason": plan.reason,
        "issues": [i.model_dump() for i in plan.issues],
        "arms": list(plan.arms),
        "steps": [
            {"step": s.step, "brick": s.brick, "skill": s.skill, "place_arm": s.place_arm,
             "support_arm": s.support_arm, "pick_arm": s.pick_arm, "transfer": s.transfer,
             "grasp": s.grasp, "supply": s.supply, "supply_use": s.supply_use, "cost": s.cost}
            for s in plan.steps
        ],
        "sequence_source": source,
        "sequence_found": sequence.found,
        "time_s": plan.time_s,
        "sequence_time_s": sequence_time_s,
        "ik_time_s": plan.ik_time_s,
        "solve_time_s": plan.solve_time_s,
        "solver_status": plan.solver_status,
        "cost": plan.cost,
        "objective": plan.objective,
        "plate_offset_studs": list(plan.plate_offset_studs),
        "placement": plan.placement,
        "n_supply": len(plan.supply),
        "supply_mode": "stations" if any(b.station for b in plan.supply) else "single",
        "n_skills": len(plan.skills),
        "n_dependencies": len(plan.dependencies),
        "n_variables": plan.n_variables,
        "checked": plan.checked,
        "cell": plan.cell,
    }


def _human(data: dict[str, Any]) -> str:
    arms = data["arms"]
    lines = [f"sequence: {data['sequence_source']}"]
    if not data["feasible"]:
        lines.append(f"allocation infeasible: {data['reason']}")
        lines += [f"  {i['reason']}" for i in data["issues"][1:]]
        if data["placement"]:
            lines.append(f"placement: {data['placement']}")
        return "\n".join(lines)
    for s in data["steps"]:
        support = f", support {arms[s['support_arm']]}" if s["support_arm"] is not None else ""
        giver = arms[s["pick_arm"]]
        transfer = "" if s["transfer"] == "none" else f", {s['transfer']} from {giver}"
        lines.append(f"step {s['step']:>3}: brick {s['brick']:>3} {s['skill']} by "
                     f"{arms[s['place_arm']]}{support}{transfer}")
    per_arm = {a: sum(1 for s in data["steps"] if arms[s["place_arm"]] == a) for a in arms}
    lines.append("places per arm: " + ", ".join(f"{a} {n}" for a, n in per_arm.items()))
    lines.append(f"allocation {data['time_s']:.2f} s (IK {data['ik_time_s']:.2f} s, MILP "
                 f"{data['solve_time_s']:.2f} s, {data['solver_status']}); "
                 f"design offset on the plate {tuple(data['plate_offset_studs'])}")
    lines.append(f"placement: {data['placement']}; supply: {data['n_supply']} "
                 f"{'stations' if data['supply_mode'] == 'stations' else 'single bricks'}")
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    config = read_config(args)
    if args.cell is not None:
        config = config.model_copy(update={"workcell": WorkcellSettings(cell=args.cell)})
    if args.out is not None:
        check_output_file(args.out, "--out")
    design = read_design(args, config).design
    started = time.perf_counter()
    stages = Stages.for_command(config, {}, warn, {"allocator": _allocator_params(args)})
    stages.plugin("allocator")  # a null allocator fails before any sequence is searched
    sequence, source = obtain_sequence(design, args, stages)
    sequence_time = time.perf_counter() - started
    plan = stages.allocate(design, sequence)
    data = summary(plan, sequence, source, sequence_time)
    if args.out is not None:
        data["plan_path"] = str(plan.save(args.out))
    emit(data, as_json=args.json, human=_human(data))
    return 0
