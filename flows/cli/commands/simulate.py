"""p2p simulate PLAN: execute a plan in the digital twin (or export it for a controller).

PLAN is what ``p2p plan --out DIR`` wrote (the folder, its summary.json, motion.json or
tpg.json; see :mod:`p2p_flows.twin.plan_files`). The robot backend is ``--backend`` (default:
the config's robot stage, ``pybullet``; a config that sets it to null needs ``--backend``),
built through :class:`p2p_flows.stages.Stages` with the config's params where they apply
to it, then the flags below on top. The ExecutionReport is written
to ``--out`` (default: ``simulation.json`` in the plan folder, which the folder's summary then
lists).
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from p2p_core.artifacts import ExecutionReport, RunSummary
from p2p_core.artifacts.execution import InjectionSpec
from p2p_core.config import PluginChoice
from p2p_core.errors import InputError
from p2p_core.resolution import required, resolve
from p2p_core.stage_table import spec
from p2p_flows.cli.arguments import seconds, seed
from p2p_flows.cli.common import add_config_arguments, read_config
from p2p_flows.cli.out_paths import check_output_file
from p2p_flows.cli.output import emit, warn
from p2p_flows.stages import Stages
from p2p_flows.twin.plan_files import PlanFiles, read_plan

SIMULATION = spec("robot")  # the report's role and file in the plan folder


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    parser = sub.add_parser("simulate", help="execute a plan in the digital twin")
    parser.add_argument("plan", type=Path, metavar="PLAN",
                        help="folder written by `p2p plan --out DIR`, or its motion/TPG JSON")
    parser.add_argument("--video", type=Path, default=None, metavar="FILE",
                        help="write a video of the execution (.mp4 or .gif)")
    parser.add_argument("--inject", default=None, metavar="SPEC",
                        help="failures per placed brick, e.g. drop=0.1,offset=0.05,knock=0.05")
    parser.add_argument("--seed", type=seed, default=None, metavar="S",
                        help="seed of the failure injection (default: the config's run.seed)")
    parser.add_argument("--backend", default=None, metavar="NAME",
                        help="p2p.robots backend (default: the config's, pybullet): pybullet "
                             "or trajectory-export")
    parser.add_argument("--out", type=Path, default=None, metavar="REPORT.json",
                        help="where to write the ExecutionReport")
    parser.add_argument("--export", type=Path, default=None, metavar="FILE.json",
                        help="trajectory-export: the file to write (default: "
                             "trajectories.json in the plan folder)")
    parser.add_argument("--frame-period", type=seconds, default=None, metavar="S",
                        help="simulated seconds between video frames (default 0.1)")
    parser.add_argument("--frame-size", default=None, metavar="WxH",
                        help="video frame size in pixels (default 320x240)")
    parser.add_argument("--key-frames", type=Path, default=None, metavar="DIR",
                        help="folder for PNG key frames (default with --video: beside it)")
    parser.add_argument("--recovery", default=None, metavar="NAME",
                        help="p2p.recovery plugin called on a detected failure (operator)")
    parser.add_argument("--json", action="store_true", help="print one JSON document")
    add_config_arguments(parser)
    parser.set_defaults(func=run)


def _frame_size(text: str) -> tuple[int, int]:
    width, sep, height = text.lower().partition("x")
    if not sep or not width.isdigit() or not height.isdigit():
        raise InputError(f"--frame-size {text!r}: expected WIDTHxHEIGHT, e.g. 320x240")
    return int(width), int(height)


def backend_params(choice: PluginChoice, args: argparse.Namespace,
                   plan: PlanFiles) -> dict[str, Any]:
    """The resolved backend's params, with the command's flags on top."""
    params: dict[str, Any] = dict(choice.params)
    if choice.name == "trajectory-export":
        params["out"] = str(args.export or plan.folder / "trajectories.json")
        return params
    execution = dict(params.get("execution", {}))
    if args.inject is not None:
        execution["inject"] = InjectionSpec.parse(args.inject).model_dump()
    if args.video is not None:
        execution["video"] = str(args.video)
    if args.frame_period is not None:
        execution["frame_period_s"] = args.frame_period
    if args.frame_size is not None:
        execution["frame_width"], execution["frame_height"] = _frame_size(args.frame_size)
    if args.key_frames is not None:
        execution["key_frames"] = str(args.key_frames)
    if args.recovery is not None:
        execution["recovery"] = {"name": args.recovery}
    if execution:
        params["execution"] = execution
    return params


def run(args: argparse.Namespace) -> int:
    config = read_config(args)
    for flag, path in (("--out", args.out), ("--video", args.video)):
        if path is not None:
            check_output_file(path, flag)
    plan = read_plan(args.plan)
    resolved = resolve(config, "robot", args.backend, flag="--backend")
    if resolved.note:
        warn(resolved.note)
    choice = required(resolved, "--backend")
    if choice.name != "trajectory-export" and (args.export is not None):
        raise InputError("--export is an option of the trajectory-export backend")
    robot = PluginChoice(name=choice.name, params=backend_params(choice, args, plan))
    seed = args.seed if args.seed is not None else config.run.seed
    run_settings = config.run.model_copy(update={"seed": seed})
    stages = Stages(config.model_copy(update={"robot": robot, "run": run_settings}),
                    needed_by="this command")
    # through Stages, as in a run: the robot gets the run's workcell (workcell.cell)
    report: ExecutionReport = stages.execute(plan.design, plan.motion, plan.tpg)
    out = args.out if args.out is not None else plan.folder / (SIMULATION.file or "")
    report.save(out)
    _record(plan, out, report)
    data = summary(report, out)
    emit(data, as_json=args.json, human=_human(data))
    return 0


def _record(plan: PlanFiles, out: Path, report: ExecutionReport) -> None:
    """A report inside the plan folder joins the folder's summary (``simulation``)."""
    if plan.summary is None:
        return
    try:
        relative = out.resolve().relative_to(plan.folder.resolve())
    except ValueError:
        return
    files = {**plan.summary.files, SIMULATION.role: str(relative)}
    if report.video_path:
        files["video"] = report.video_path
    updated = plan.summary.model_copy(update={"files": files, "simulated": report.success})
    RunSummary.model_validate(updated.model_dump()).save(plan.folder / "summary.json")


def summary(report: ExecutionReport, out: Path) -> dict[str, Any]:
    counts = report.failure_counts()
    planned = report.planned_makespan_s
    return {
        "success": report.success,
        "backend": report.backend,
        "executed": report.executed,
        "makespan_s": report.makespan_s,
        "planned_makespan_s": planned,
        "makespan_deviation": round(report.makespan_s / planned - 1.0, 6) if planned else None,
        "collisions": report.collisions,
        "failures": {k: counts[k] for k in ("injected", "detected", "recovered")},
        "unexpected_failures": counts["unexpected"],
        "bricks_off_target": list(report.bricks_off_target),
        "busy_s": list(report.busy_s),
        "waiting_s": list(report.waiting_s),
        "blocked_s": list(report.blocked_s),
        "real_time_factor": report.real_time_factor,
        "wall_time_s": report.wall_time_s,
        "video": report.video_path,
        "frames": report.frames,
        "key_frames": len(report.key_frames),
        "output_path": report.output_path,
        "report_path": str(out),
        "notes": list(report.notes),
    }


def _human(data: dict[str, Any]) -> str:
    failures = data["failures"]
    verb = "simulated" if data["executed"] else "exported"
    lines = [f"{verb} with {data['backend']}: {'success' if data['success'] else 'FAILED'}"]
    if data["executed"]:
        lines.append(f"makespan {data['makespan_s']:.1f} s (planned "
                     f"{data['planned_makespan_s']:.1f} s), {data['collisions']} collisions, "
                     f"{data['real_time_factor']:.1f}x real time ({data['wall_time_s']:.1f} s)")
        lines.append(f"failures: {failures['injected']} injected, {failures['detected']} "
                     f"detected, {failures['recovered']} recovered"
                     + (f", {data['unexpected_failures']} unexpected"
                        if data["unexpected_failures"] else ""))
        if data["bricks_off_target"]:
            lines.append(f"bricks off target: {data['bricks_off_target']}")
        if data["video"]:
            lines.append(f"video: {data['video']} ({data['frames']} frames)")
    if data["output_path"]:
        lines.append(f"wrote {data['output_path']}")
    lines.append(f"report: {data['report_path']}")
    if not data["success"]:
        lines.extend(f"note: {n}" for n in data["notes"][-1:])
    return "\n".join(lines)
