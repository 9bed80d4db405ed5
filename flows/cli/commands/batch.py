"""p2p batch JOB.yaml: many prompts or designs; exit 0 all ok, 1 some failed, 2 bad job."""

from __future__ import annotations

import argparse
import os
from pathlib import Path
from typing import Any

from p2p_core.batch import BatchJob, load_batch_job
from p2p_core.batch_config import CommandLayers, batch_config
from p2p_core.config import ConfigSources
from p2p_core.errors import InputError
from p2p_flows.cli.common import add_config_arguments
from p2p_flows.cli.out_paths import check_output_dir
from p2p_flows.cli.output import emit
from p2p_flows.environment import prefect_defaults


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    parser = sub.add_parser("batch", help="run a YAML batch job of prompts and designs")
    parser.add_argument("job", type=Path)
    add_config_arguments(parser)
    parser.add_argument("--out", type=Path, default=None,
                        help="parent of the batch folder and of its cache (default: runs, "
                        "or the parent of --resume DIR)")
    parser.add_argument("--resume", type=Path, default=None, metavar="DIR",
                        help="run into this batch folder (made if missing), skipping the "
                        "items it holds finished for the same config and input")
    parser.add_argument("--json", action="store_true", help="print one JSON document")
    parser.set_defaults(func=run)


def check_items(job: BatchJob, path: Path, layers: CommandLayers | None = None) -> None:
    """Every item's config builds and names installed plugins with valid params, before
    any item runs (an invalid job exits 2, naming the item)."""
    from p2p_flows.stages import Stages

    layers = layers or CommandLayers()
    try:  # a wrong --config, --set or job config: are every item's, said once
        batch_config(job, path.parent, layers, os.environ)
    except InputError as exc:
        raise InputError(f"{path}: {exc}") from None
    items: list[tuple[str, Stages, ConfigSources]] = []
    for item, item_id in zip(job.items, job.item_ids(), strict=True):
        try:
            config, sources = batch_config(job, path.parent, layers, os.environ, item)
            items.append((item_id, Stages(config), sources))
        except InputError as exc:
            raise InputError(f"{path}: item {item_id}: {exc}") from None
    for names_only in (True, False):  # every name before any plugin is imported
        for item_id, stages, sources in items:
            try:
                stages.check_choices(names_only=names_only, sources=sources)
            except InputError as exc:
                raise InputError(f"{path}: item {item_id}: {exc}") from None


def check_runner(job: BatchJob, path: Path, layers: CommandLayers) -> None:
    """A Dask scheduler the items are to go to answers, before any item runs."""
    settings = batch_config(job, path.parent, layers, os.environ)[0].run.task_runner
    if settings.kind != "dask":
        return
    from p2p_flows.runners import make_task_runner

    make_task_runner(settings)  # prefect-dask not installed: one line
    if settings.dask_address is None:
        return  # a local cluster is started
    from distributed import Client

    try:
        Client(settings.dask_address, timeout=5).close()
    except (OSError, TimeoutError, ValueError) as exc:
        raise InputError(f"run.task_runner.dask_address {settings.dask_address}: no Dask "
                         f"scheduler answers there ({exc.__class__.__name__})") from None


def _human(report: dict[str, Any]) -> str:
    skipped = set(report["skipped"])
    lines = [f"{r['id']}: {r['status']}" + (f" ({r['error']})" if r["error"] else "")
             + (" (taken as it was)" if r["id"] in skipped else "")
             for r in report["items"]]
    lines.append(f"{report['succeeded']} succeeded, {report['failed']} failed"
                 + (f" ({len(skipped)} taken from the folder as they were)" if skipped else "")
                 + f"; robot-buildable {report['buildable_share']:.0%}; "
                 f"report in {report['out_dir']}")
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    job = load_batch_job(args.job)
    layers = CommandLayers(str(args.config) if args.config is not None else None,
                           tuple(args.overrides))
    if args.resume is not None:
        check_output_dir(args.resume, "--resume")
    out = args.out or (args.resume.parent if args.resume is not None else Path("runs"))
    check_output_dir(out, "--out" if args.out else "")  # the cache lives there
    prefect_defaults(results_dir=out / ".p2p-cache")
    check_items(job, args.job, layers)
    check_runner(job, args.job, layers)
    from p2p_flows.batch_flow import PROGRESS_ENV, p2p_batch
    from p2p_flows.temporary_server import start_temporary_server

    start_temporary_server()  # one that dies with this process, even by SIGKILL
    if not args.json:  # a line on stderr as each item ends; stdout stays the report
        os.environ.setdefault(PROGRESS_ENV, "1")
    report = p2p_batch(job=job.model_dump(mode="json"), base_dir=str(args.job.parent),
                       out_dir=str(out),
                       resume_dir=str(args.resume) if args.resume is not None else None,
                       config_file=layers.config_file, overrides=list(layers.overrides))
    emit(report, as_json=args.json, human=_human(report))
    return 0 if report["failed"] == 0 else 1
