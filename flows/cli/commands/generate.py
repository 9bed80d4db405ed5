"""p2p generate "PROMPT" [--heads K] [--seed S] [--strict] [--generator NAME] --out DIR.

Runs K heads in parallel (seeds S..S+K-1) and writes every candidate as ``.txt``, ``.ldr``
and ``.json`` plus its Candidate record (``.candidate.json``). One head failing never fails
the others; its error is reported. Exit 0 when at least one candidate was made.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import Any

from p2p_core.artifacts import Candidate
from p2p_core.errors import InputError, StageError
from p2p_core.formats import save_design
from p2p_core.generation.heads import HeadOutcome, HeadPlan, run_heads
from p2p_core.generation.prompt import validate_prompt
from p2p_core.resolution import overridden, required, resolve, with_params
from p2p_flows.cli.arguments import int_in, seed
from p2p_flows.cli.common import add_config_arguments, read_config
from p2p_flows.cli.out_paths import check_output_dir
from p2p_flows.cli.output import emit, warn


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    parser = sub.add_parser("generate", help="stage 1 alone: K candidate designs for a prompt")
    parser.add_argument("prompt", help="what to build (for --generator mesh: a mesh file)")
    parser.add_argument("--heads", type=int_in(1, 64), default=None,
                        help="parallel heads, 1..64 (default 8)")
    parser.add_argument("--seed", type=seed, default=None, help="run seed; head k uses seed+k")
    parser.add_argument("--strict", action="store_true",
                        help="an unknown object is an error instead of the nearest category")
    parser.add_argument("--generator", default=None,
                        help="generator plugin (default: the config's, procedural)")
    parser.add_argument("--stability", default=None,
                        help="stability plugin (default: the config's, piqp)")
    parser.add_argument("--workers", type=int_in(1, 256), default=None,
                        help="parallel workers, 1..256 (default: the CPU cores)")
    parser.add_argument("--out", type=Path, required=True, help="folder for the candidates")
    parser.add_argument("--json", action="store_true", help="print one JSON document")
    add_config_arguments(parser)
    parser.set_defaults(func=run)


def _plan(args: argparse.Namespace) -> HeadPlan:
    """The heads' plugins: the config's generator and stability checker, or the ones the
    options name (each worker builds its own from these names and params)."""
    config, notes = overridden(read_config(args), {
        "generator": ("--generator", args.generator), "stability": ("--stability", args.stability)})
    for note in notes:
        warn(note)
    if args.strict:
        config = with_params(config, "generator", {"strict": True})
    generator = required(resolve(config, "generator"), "--generator")
    stability = required(resolve(config, "stability"), "--stability")
    allow = tuple(config.plugins.allow) if config.plugins.allow is not None else None
    return HeadPlan(generator.name, stability.name, dict(generator.params),
                    dict(stability.params), config.inventory, config.run.world, allow,
                    tuple(config.plugins.deny))


def _write(candidate: Candidate, out: Path) -> dict[str, Any]:
    stem = out / f"head{candidate.head:02d}_seed{candidate.seed}"
    files = {suffix: str(save_design(candidate.design, stem.with_suffix(suffix)))
             for suffix in (".txt", ".ldr", ".json")}
    record = candidate.save(stem.with_suffix(".candidate.json"))
    return {
        "path": files[".json"], "n_bricks": len(candidate.design.bricks),
        "stable": candidate.stable, "generator": candidate.generator, "seed": candidate.seed,
        "head": candidate.head, "record": str(record), "files": files,
        "wall_time_s": round(candidate.wall_time_s, 4), "warnings": list(candidate.warnings),
        "metrics": candidate.metrics,
    }


def _fail_if_none(outcomes: list[HeadOutcome]) -> None:
    if any(o.candidate is not None for o in outcomes):
        return
    first = outcomes[0]
    message = (first.error or "no candidate").split(": ", 1)[-1]
    if all(o.input_error for o in outcomes):
        raise InputError(message)
    raise StageError(f"every head failed; head 0: {first.error}", stage="generator")


def run(args: argparse.Namespace) -> int:
    config = read_config(args)
    prompt = validate_prompt(args.prompt, config.run.max_prompt_chars)
    heads = args.heads if args.heads is not None else config.run.heads
    seed = args.seed if args.seed is not None else config.run.seed
    if heads < 1 or seed < 0:
        raise InputError("--heads must be at least 1 and --seed at least 0")
    plan = _plan(args)
    check_output_dir(args.out, "--out")  # before the heads' work, not after it
    start = time.perf_counter()
    outcomes = run_heads(plan, prompt, seed, heads, workers=args.workers)
    _fail_if_none(outcomes)
    args.out.mkdir(parents=True, exist_ok=True)
    rows = [_write(o.candidate, args.out) for o in outcomes if o.candidate is not None]
    errors = [{"head": o.head, "seed": o.seed, "error": o.error}
              for o in outcomes if o.candidate is None]
    wall = time.perf_counter() - start
    lines = [f"{r['path']}: {r['n_bricks']} bricks, "
             f"{'stable' if r['stable'] else 'NOT stable'} (seed {r['seed']})" for r in rows]
    lines += [f"head {e['head']} (seed {e['seed']}) failed: {e['error']}" for e in errors]
    lines.append(f"{len(rows)} of {heads} candidates in {wall:.1f} s -> {args.out}")
    emit({"candidates": rows, "errors": errors, "prompt": prompt, "out_dir": str(args.out),
          "generator": plan.generator, "stability": plan.stability,
          "wall_time_s": round(wall, 3)},
         as_json=args.json, human="\n".join(lines))
    return 0
