"""p2p plan FILE: assembly sequence -> task allocation -> motions -> temporal plan graph.

Runs the robot chain's middle stages directly (no Prefect) through
:class:`p2p_flows.stages.Stages`, in the stage table's order (sequencer, allocator, motion
planner, scheduler; the robot backend answers the collision checks). A stage the config sets
to null ends the plan there (``found: false``, the reason says which); a configured plugin
that is not installed fails with the installed names (exit 2). The artifacts go into
``--out`` (default: a new folder under the config's ``run.out_dir``) under the stage table's
file names (``sequence.json``, ``allocation.json``, ``motion.json``, ``tpg.json``), with
``summary.json`` listing them; ``plan_path`` is that summary.
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from p2p_core import registry
from p2p_core.artifacts import MotionPlan, TaskPlan, TemporalPlanGraph
from p2p_core.artifacts.run import RunSummary
from p2p_core.bricks import BrickDesign
from p2p_core.config import P2PConfig
from p2p_core.errors import PluginNotFoundError
from p2p_core.runs import RunFolder, new_run_dir
from p2p_core.stage_table import CHAIN, StageSpec
from p2p_flows.cli.arguments import seed
from p2p_flows.cli.common import (
    add_config_arguments,
    add_design_argument,
    read_config,
    read_design,
    with_seed,
)
from p2p_flows.cli.out_paths import check_output_dir
from p2p_flows.cli.output import emit
from p2p_flows.stages import Stages

# the chain without its first (stability) and last (simulation) stage
PLAN_STAGES: tuple[StageSpec, ...] = CHAIN[1:-1]
# the stages a plan runs, and those their plugins use (stability, the robot's world)
NEEDED = tuple(dict.fromkeys(name for s in PLAN_STAGES for name in (s.name, *s.uses)))


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    parser = sub.add_parser("plan", help="sequence + allocation + motions + TPG of a design")
    add_design_argument(parser)
    parser.add_argument("--out", type=Path, default=None, metavar="DIR",
                        help="folder for the artifacts (default: a new run folder)")
    parser.add_argument("--json", action="store_true", help="print one JSON document")
    parser.add_argument("--seed", type=seed, default=None, metavar="S",
                        help="run seed (RRT-Connect and any randomised stage)")
    add_config_arguments(parser)
    parser.set_defaults(func=run)


def planning_config(config: P2PConfig, seed: int | None) -> P2PConfig:
    """The config with ``--seed`` applied (a null stage stays null: the plan ends there)."""
    return with_seed(config, seed)


def check_installed(config: P2PConfig) -> None:
    """Every configured stage's plugin must be installed; say which are, before any work."""
    for stage in NEEDED:
        choice = getattr(config, stage)
        if choice is None:
            continue
        names = [p.name for p in registry.installed(stage, allow=config.plugins.allow,
                                                    deny=config.plugins.deny)]
        if choice.name not in names:
            raise PluginNotFoundError(
                f"the {stage} plugin {choice.name!r} is not installed (installed "
                f"{registry.GROUPS[stage]} plugins: {', '.join(names) or 'none'})")


def _timed(times: dict[str, float], key: str, call: Any) -> Any:
    began = time.perf_counter()
    result = call()
    times[key] = times.get(key, 0.0) + time.perf_counter() - began  # re-allocations add up
    return result


def _calls(stages: Stages, design: BrickDesign, artifacts: dict[str, Any],
           times: dict[str, float]) -> dict[str, Callable[[], Any]]:
    """Each plan stage's call, timed under its step (motion planning re-allocates without
    each choice it fails on: the task plan kept is the one the motions were planned for)."""
    def move() -> MotionPlan:
        sequence = artifacts["sequence"]
        moved = stages.move(
            design, sequence, artifacts["allocation"],
            allocate=lambda avoid: _timed(
                times, "allocation", lambda: stages.allocate(design, sequence, avoid)),
            plan_motion=lambda p: _timed(times, "motion", lambda: stages.plan_motion(design, p)))
        artifacts["allocation"] = moved.plan
        return moved.motion

    return {
        "sequencer": lambda: _timed(times, "sequence", lambda: stages.sequence(design)),
        "allocator": lambda: _timed(times, "allocation", lambda: stages.allocate(
            design, artifacts["sequence"])),
        "motion_planner": move,
        "scheduler": lambda: _timed(times, "tpg", lambda: stages.schedule(
            artifacts["allocation"], artifacts["motion"])),
    }


def plan_chain(stages: Stages, design: BrickDesign, times: dict[str, float]
               ) -> tuple[dict[str, Any], str]:
    """The plan's artifacts by role, and why it stopped ("" when a TPG was found)."""
    artifacts: dict[str, Any] = {}
    calls = _calls(stages, design, artifacts, times)
    for stage in PLAN_STAGES:
        if not stages.enabled(stage.name):
            return artifacts, (f"the config sets {stage.name} to null: the plan stops before "
                               f"the {stage.step}")
        artifacts[stage.role] = calls[stage.name]()
        reason = stage.reason(artifacts[stage.role])
        if reason is not None:
            return artifacts, reason
    return artifacts, ""


def run(args: argparse.Namespace) -> int:
    config = planning_config(read_config(args), args.seed)
    check_installed(config)
    if args.out is not None:
        check_output_dir(args.out, "--out")
    else:
        check_output_dir(Path(config.run.out_dir), "run.out_dir")
    loaded = read_design(args, config)
    design = loaded.design
    stages = Stages(config, needed_by="p2p plan")
    times: dict[str, float] = {}
    began = time.perf_counter()
    artifacts, reason = plan_chain(stages, design, times)
    times["total"] = time.perf_counter() - began
    for stage in PLAN_STAGES:
        times.setdefault(stage.step, 0.0)
    out = args.out if args.out is not None else new_run_dir(Path(config.run.out_dir),
                                                            f"plan-{args.file.stem}")
    summary_path = _write(out, design, artifacts, config, args, times, reason)
    data = _summary(artifacts, times, reason, summary_path)
    emit(data, as_json=args.json, human=_human(data))
    return 0


def _write(out: Path, design: Any, artifacts: dict[str, Any], config: P2PConfig,
           args: argparse.Namespace, times: dict[str, float], reason: str) -> Path:
    out.mkdir(parents=True, exist_ok=True)
    folder = RunFolder(out)
    folder.artifact("design", design, "design.json")
    for stage in PLAN_STAGES:
        if stage.role in artifacts:
            folder.artifact(stage.role, artifacts[stage.role], stage.file or "")
    found = not reason
    summary = RunSummary(
        run_dir=str(out), design_file=str(args.file), seed=config.run.seed,
        config_hash=config.fingerprint(), status="completed" if found else "failed",
        buildable=found, files=folder.files, times_s={k: round(v, 4) for k, v in times.items()},
        error=reason or None,
    )
    return summary.save(out / "summary.json")


def _summary(artifacts: dict[str, Any], times: dict[str, float], reason: str,
             summary_path: Path) -> dict[str, Any]:
    motion: MotionPlan | None = artifacts.get("motion")
    tpg: TemporalPlanGraph | None = artifacts.get("tpg")
    sequential = motion.sequential_makespan_s if motion is not None and motion.found else None
    scheduled = tpg.makespan_tpg_s if tpg is not None and tpg.found else None
    data: dict[str, Any] = {
        "found": not reason,
        "reason": reason,
        "times_s": {k: round(v, 4) for k, v in times.items()},
        "makespan_s": {"sequential": sequential, "tpg": scheduled},
        "plan_path": str(summary_path),
    }
    if sequential and scheduled is not None:
        data["makespan_reduction"] = round(1.0 - scheduled / sequential, 4)
    if tpg is not None and tpg.found:
        data["waiting_s"] = list(tpg.waiting_s)
        data["busy_s"] = list(tpg.busy_s)
        data["tpg"] = {"nodes": len(tpg.nodes), "task_edges": tpg.n_task_edges,
                       "collision_edges": tpg.n_collision_edges, "shortcuts": tpg.shortcuts,
                       "homes_skipped": tpg.homes_skipped, "margin_m": tpg.margin_m}
    if motion is not None:
        data["motion"] = {"found": motion.found, "failure": motion.failure,
                          "failed_step": motion.failed_step,
                          "failed_status": motion.failed_status,
                          "segments": len(motion.segments), "planned": motion.n_planned,
                          "straight": motion.n_straight}
    plan: TaskPlan | None = artifacts.get("allocation")
    if plan is not None:
        data["steps"] = len(plan.steps)
        data["arms"] = list(plan.arms)
        data["avoided_choices"] = len(plan.avoided)
    return data


def _human(data: dict[str, Any]) -> str:
    t = data["times_s"]
    lines = [f"plan {'found' if data['found'] else 'not found'}"
             + (f": {data['reason']}" if data["reason"] else "")]
    lines.append(f"times: sequence {t['sequence']:.2f} s, allocation {t['allocation']:.2f} s, "
                 f"motion {t['motion']:.2f} s, TPG {t['tpg']:.2f} s, total {t['total']:.2f} s")
    makespan = data["makespan_s"]
    if makespan["sequential"] is not None and makespan["tpg"] is not None:
        waiting = ", ".join(f"{a} {w:.1f} s" for a, w in zip(data.get("arms", []),
                                                              data.get("waiting_s", []),
                                                              strict=False))
        skipped = data.get("tpg", {}).get("homes_skipped", 0)
        lines.append(f"makespan: sequential {makespan['sequential']:.1f} s, TPG "
                     f"{makespan['tpg']:.1f} s ({data['makespan_reduction']:.1%} shorter"
                     + (f", {skipped} home visits skipped" if skipped else "")
                     + f"); waiting {waiting}")
    lines.append(f"artifacts: {data['plan_path']}")
    return "\n".join(lines)
