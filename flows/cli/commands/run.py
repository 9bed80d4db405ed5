"""p2p run "PROMPT": the whole prompt-to-product flow, through Prefect (no server needed)."""

from __future__ import annotations

import argparse
import subprocess
import time
from pathlib import Path
from typing import Any

from p2p_core.config import P2PConfig
from p2p_core.errors import InputError
from p2p_core.generation.prompt import validate_prompt
from p2p_core.runs import new_run_dir
from p2p_flows.cli.common import add_config_arguments, config_sources_of, read_config
from p2p_flows.cli.out_paths import check_output_dir
from p2p_flows.cli.output import emit
from p2p_flows.cli.progress_display import progress_display, shorten
from p2p_flows.early_server import EarlyServer, start_server_early, startup_timeout_s
from p2p_flows.environment import prefect_defaults
from p2p_flows.interrupt import InterruptGuard
from p2p_flows.stages import Stages

FALLBACK_WIDTH = 100  # a fallback's reason on one line of about this much (all: --verbose)


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    parser = sub.add_parser(
        "run", help="the whole flow: prompt -> designs -> robot plan",
        description="Generate designs for the prompt, rank them, and take the best through "
                    "stability, assembly sequence, task allocation, motion planning, the "
                    "temporal plan graph and the digital twin, into a run folder.")
    parser.add_argument("prompt",
                        help='what to build, in words, e.g. "a small table" (quote it)')
    add_config_arguments(parser)
    parser.add_argument("--out", type=Path, default=None, help="parent of run folders")
    parser.add_argument("--run-dir", type=Path, default=None,
                        help="exact run folder (reusing one resumes from its cache)")
    parser.add_argument("--json", action="store_true", help="print one JSON document")
    parser.add_argument("--quiet", action="store_true",
                        help="plain progress lines, no live display, even on a terminal")
    # also after the command; SUPPRESS keeps a `p2p --verbose run` given before it
    parser.add_argument("--verbose", action="store_true", default=argparse.SUPPRESS,
                        help="whole failure reasons, and tracebacks on errors")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    config = read_config(args)
    prompt = validate_prompt(args.prompt, config.run.max_prompt_chars)
    # A wrong plugin name or param: one line, before Prefect, naming the file or --set.
    stages, sources = Stages(config), config_sources_of(args)
    stages.check_choices(names_only=True, sources=sources)
    out = args.out or Path(config.run.out_dir)
    check_output_dir(out, "--out" if args.out else "run.out_dir")  # the cache lives there too
    if args.run_dir is not None:
        check_output_dir(args.run_dir, "--run-dir")
    cache = out / ".p2p-cache"
    prefect_defaults(results_dir=cache)
    # the temporary server boots on the other core while the plugins and Prefect import
    early = start_server_early()
    servers = early.processes() if early is not None else []
    verbose = bool(getattr(args, "verbose", False))
    # Ctrl-C / SIGTERM from here on: stopped in seconds, the server with it, exit 130 / 143
    with InterruptGuard(lambda: servers, message=lambda signal: (
            f"p2p run: interrupted ({signal}); the stages that finished are kept in "
            f"{cache}, and the same command picks up from them")) as guard:
        stages.check_choices(sources=sources)  # the params too, before any folder is made
        run_dir = args.run_dir or new_run_dir(out, prompt)
        try:
            run_dir.mkdir(parents=True, exist_ok=True)
        except OSError as exc:  # made or taken in the moment since the check
            raise InputError(f"{run_dir}: cannot make the run folder ({exc.strerror})"
                             ) from None
        with progress_display(quiet=args.quiet, verbose=verbose) as display:
            guard.on_stop(display.stop)  # the live display ends before the one line
            summary = _run_flow(config, prompt, run_dir, early, servers)
    keys = ("run_dir", "status", "best", "buildable", "simulated", "repaired", "times_s",
            "fallbacks", "error", "flow_run_id")
    data = {k: summary.get(k) for k in keys}
    twin = {True: "built", False: "failed", None: "not run"}[summary.get("simulated")]
    human = [f"{summary['status']}: {run_dir}", f"best candidate: {summary['best']}, "
             f"robot-buildable: {summary['buildable']}, digital twin: {twin}"
             + (" (the repaired design)" if summary.get("repaired") else "")]
    human += [f"  fell back from candidate {f['candidate']} at {f['stage']}: "
              + (f["reason"] if verbose else shorten(f["reason"], FALLBACK_WIDTH))
              for f in summary["fallbacks"]]
    if summary["fallbacks"] and not verbose:
        human.append("  (--verbose for the whole of each reason)")
    human.append("times: " + ", ".join(f"{k} {v:.2f}s" for k, v in summary["times_s"].items()))
    emit(data, as_json=args.json, human="\n".join(human))
    return 0 if summary["status"] == "completed" else 1


def _run_flow(config: P2PConfig, prompt: str, run_dir: Path, early: EarlyServer | None,
              servers: list[subprocess.Popen[bytes]]) -> dict[str, Any]:
    from p2p_flows.progress import ended, started

    began = time.perf_counter()
    started("setup")  # Prefect's imports and its server: seconds before the first stage
    from p2p_flows.prompt_flow import prompt_to_product
    from p2p_flows.runners import make_task_runner
    from p2p_flows.temporary_server import start_temporary_server

    if early is not None:
        early.wait(startup_timeout_s())
    else:  # one that dies with this process, even by SIGKILL
        servers.extend(start_temporary_server())
    ended("setup", "Prefect and the plugins are ready", time.perf_counter() - began)
    flow = prompt_to_product.with_options(task_runner=make_task_runner(config.run.task_runner))
    summary: dict[str, Any] = flow(prompt=prompt, config=config.model_dump(mode="json"),
                                   run_dir=str(run_dir))
    return summary
