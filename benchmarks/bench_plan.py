"""Benchmark of `p2p plan`: sequence -> allocation -> motions -> TPG, against the targets.

    .venv/bin/python benchmarks/bench_plan.py [--repeats N] [--designs a,b] [--verify]
                                              [--set KEY=VALUE ...]

Per design, the whole plan runs in this process (the CLI's stages and default plugins), and
every stage is timed in wall-clock and CPU seconds (the machine is shared: CPU time is what
this process used). Baselines measured in the same run: the sequential plan's makespan (one
arm moving at a time), the TPG without shortcuts or skipped homes ("plain mk"), and the
published planning times. Targets:
<= 10 s per full plan and a TPG makespan >= 40 % below the sequential one.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from p2p_core.config import load_config
from p2p_core.formats import load_design
from p2p_flows.cli.commands.plan import planning_config
from p2p_flows.stages import Stages

STRUCTURES = Path(__file__).resolve().parents[2] / "shared" / "data" / "structures"
DESIGNS = {  # name -> published planning time (s): sequence + task + motion + TPG
    "apexmr_faucet_pedestal": 27.2,
    "apexmr_fish_high_pedestal": 83.4,
    "apexmr_vessel": 58.1,
    "apexmr_guitar": 42.9,
}
STAGES = ("sequence", "allocation", "motion", "tpg")


@dataclass
class Run:
    found: bool = False
    failed: str = ""
    wall: dict[str, float] = field(default_factory=dict)
    cpu: dict[str, float] = field(default_factory=dict)
    sequential: float | None = None
    tpg: float | None = None
    tpg_plain: float | None = None
    waiting: tuple[float, ...] = ()
    busy: tuple[float, ...] = ()
    verified: str = ""
    reallocations: int = 0


def _timed(run: Run, key: str, call: Any) -> Any:
    wall, cpu = time.perf_counter(), time.process_time()
    result = call()
    run.wall[key] = run.wall.get(key, 0.0) + time.perf_counter() - wall
    run.cpu[key] = run.cpu.get(key, 0.0) + time.process_time() - cpu
    return result


def plan_once(name: str, verify: bool, overrides: tuple[str, ...] = ()) -> Run:
    design = load_design(STRUCTURES / f"{name}.json").design
    stages = Stages(planning_config(load_config(None, overrides=list(overrides)), 0))
    stages.plugin("robot").world(design)  # build the world before timing (pybullet start-up)
    run = Run()
    sequence = _timed(run, "sequence", lambda: stages.sequence(design))
    if not sequence.found:
        run.failed = f"sequence: {sequence.reason}"
        return _total(run)
    plan = _timed(run, "allocation", lambda: stages.allocate(design, sequence))
    if not plan.feasible:
        run.failed = f"allocation: {plan.reason}"
        return _total(run)
    moved = stages.move(
        design, sequence, plan,
        allocate=lambda avoid: _timed(run, "allocation",
                                      lambda: stages.allocate(design, sequence, avoid)),
        plan_motion=lambda p: _timed(run, "motion", lambda: stages.plan_motion(design, p)))
    plan, motion = moved.plan, moved.motion
    run.reallocations = moved.reallocations
    if not motion.found:
        run.failed = f"motion: {motion.failure}"
        return _total(run)
    tpg = _timed(run, "tpg", lambda: stages.schedule(plan, motion))
    _total(run)
    run.found = tpg.found
    run.sequential, run.tpg = motion.sequential_makespan_s, tpg.makespan_tpg_s
    run.waiting, run.busy = tpg.waiting_s, tpg.busy_s
    plain = _plain_tpg(stages, plan, motion)
    run.tpg_plain = plain.makespan_tpg_s
    if verify:
        run.verified = _verify(plan, motion, tpg)
    return run


def _total(run: Run) -> Run:
    run.wall["total"] = sum(run.wall.get(k, 0.0) for k in STAGES)
    run.cpu["total"] = sum(run.cpu.get(k, 0.0) for k in STAGES)
    return run


def _plain_tpg(stages: Stages, plan: Any, motion: Any) -> Any:
    from p2p_plugins.sched_tpg import TpgParams, TpgScheduler

    world = stages.plugin("robot").world(motion.design)
    return TpgScheduler(TpgParams(shortcuts=False, skip_homes=False)).build(plan, motion, world)


def _verify(plan: Any, motion: Any, tpg: Any) -> str:
    from p2p_core.tpg.verify import verify_execution
    from p2p_plugins.robot_pybullet import PybulletBackend, PybulletParams

    world = PybulletBackend(PybulletParams(scene_margin_m=0.0, arm_margin_m=0.0)).world(
        motion.design)
    report = verify_execution(plan, motion, tpg, world, dt_s=0.01)
    return "ok" if report.ok else report.summary()


def _median(values: list[float | None]) -> float | None:
    present = [v for v in values if v is not None]
    return statistics.median(present) if present else None


def _fmt(value: float | None, digits: int = 1) -> str:
    return "-" if value is None else f"{value:.{digits}f}"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=1)
    parser.add_argument("--designs", default=",".join(DESIGNS))
    parser.add_argument("--verify", action="store_true",
                        help="also run the independent execution check on each plan")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="config override, as for p2p (e.g. allocator.params.x=1)")
    args = parser.parse_args(argv)
    names = [n for n in args.designs.split(",") if n]
    print(f"p2p plan benchmark: {args.repeats} run(s) per design, medians; "
          "times wall (CPU) in s", flush=True)
    header = (f"{'design':<28}{'found':<7}" + "".join(f"{k:>14}" for k in (*STAGES, "total"))
              + f"{'published':>10}{'seq mk':>9}{'tpg mk':>9}{'plain mk':>9}{'cut':>7}"
              f"{'wait r1/r2':>14}{'realloc':>8}  targets")
    print(header)
    failures = []
    for name in names:
        runs = [plan_once(name, args.verify, tuple(args.set)) for _ in range(args.repeats)]
        found = all(r.found for r in runs)
        cells = []
        for key in (*STAGES, "total"):
            wall = _median([r.wall.get(key) for r in runs])
            cpu = _median([r.cpu.get(key) for r in runs])
            cells.append(f"{_fmt(wall, 2)} ({_fmt(cpu, 2)})")
        sequential = _median([r.sequential for r in runs])
        scheduled = _median([r.tpg for r in runs])
        plain = _median([r.tpg_plain for r in runs])
        cut = None if not (sequential and scheduled) else 1.0 - scheduled / sequential
        waits = "-" if not runs[0].waiting else "/".join(f"{w:.0f}" for w in runs[0].waiting)
        wall_total = _median([r.wall.get("total") for r in runs]) or 0.0
        targets = "-" if not found else (
            f"time {'ok' if wall_total <= 10 else 'MISSED'}, "
            f"cut {'ok' if cut is not None and cut >= 0.40 else 'MISSED'}")
        if runs[0].verified:
            targets += f", check {runs[0].verified}"
        print(f"{name:<28}{'yes' if found else 'no':<7}" + "".join(f"{c:>14}" for c in cells)
              + f"{DESIGNS.get(name, float('nan')):>10.1f}{_fmt(sequential):>9}"
              f"{_fmt(scheduled):>9}{_fmt(plain):>9}"
              f"{'-' if cut is None else f'{cut:.1%}':>7}{waits:>14}"
              f"{runs[0].reallocations:>8}  {targets}", flush=True)
        if not found:
            failures.append(f"{name}: {runs[0].failed}")
    for line in failures:
        print(f"  not planned: {line}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
