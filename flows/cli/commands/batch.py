"""p2p batch JOB.yaml: many prompts or designs; exit 0 all ok, 1 some failed, 2 bad job."""

from __future__ import annotations

import argparse
from pathlib import Path

from p2p_core.batch import BatchJob, load_batch_job
from p2p_core.config import ConfigSources
from p2p_core.errors import InputError
from p2p_flows.cli.out_paths import check_output_dir
from p2p_flows.cli.output import emit
from p2p_flows.environment import prefect_defaults


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    parser = sub.add_parser("batch", help="run a YAML batch job of prompts and designs")
    parser.add_argument("job", type=Path)
    parser.add_argument("--out", type=Path, default=Path("runs"), help="parent folder")
    parser.add_argument("--json", action="store_true", help="print one JSON document")
    parser.set_defaults(func=run)


def check_items(job: BatchJob, path: Path) -> None:
    """Every item's config builds and names installed plugins with valid params, before
    any item runs (an invalid job exits 2, naming the item)."""
    from p2p_flows.batch_flow import item_config, item_sources
    from p2p_flows.stages import Stages

    items: list[tuple[str, Stages, ConfigSources]] = []
    for item, item_id in zip(job.items, job.item_ids(), strict=True):
        try:
            items.append((item_id, Stages(item_config(job, path.parent, item)),
                          item_sources(job, path.parent, item)))
        except InputError as exc:
            raise InputError(f"{path}: item {item_id}: {exc}") from None
    for names_only in (True, False):  # every name before any plugin is imported
        for item_id, stages, sources in items:
            try:
                stages.check_choices(names_only=names_only, sources=sources)
            except InputError as exc:
                raise InputError(f"{path}: item {item_id}: {exc}") from None


def run(args: argparse.Namespace) -> int:
    job = load_batch_job(args.job)
    check_output_dir(args.out, "--out")
    prefect_defaults(results_dir=args.out / ".p2p-cache")
    from p2p_flows.batch_flow import p2p_batch

    check_items(job, args.job)
    from p2p_flows.temporary_server import start_temporary_server

    start_temporary_server()  # one that dies with this process, even by SIGKILL
    report = p2p_batch(job=job.model_dump(mode="json"), base_dir=str(args.job.parent),
                       out_dir=str(args.out))
    lines = [f"{r['id']}: {r['status']}" + (f" ({r['error']})" if r["error"] else "")
             for r in report["items"]]
    lines.append(f"{report['succeeded']} succeeded, {report['failed']} failed; "
                 f"robot-buildable {report['buildable_share']:.0%}; report in {report['out_dir']}")
    emit(report, as_json=args.json, human="\n".join(lines))
    return 0 if report["failed"] == 0 else 1
