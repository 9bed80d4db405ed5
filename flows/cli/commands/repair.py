"""p2p repair FILE --out FIXED: minimal edits that make a design robot-buildable.

Runs the configured repairer (``repairer:``, default ``retile``) through
:class:`p2p_flows.stages.Stages`, judged by the configured sequencer and stability plugins
(a config that sets one of the three to null is told so in one line, exit 2).
FIXED is written (atomically, format by extension) only when the design is buildable, as
given or after the edits; it is never the input file. When edits were made and a renderer
is configured, the pictures before and after go beside it (FIXED's stem + ``.before.png``
and ``.after.png``). A design that stays unbuildable is an
answer (exit 0, ``buildable: false`` with the reason), not an error. See docs/repair.md.
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path
from typing import Any

from p2p_core.artifacts import RepairReport
from p2p_core.atomic import write_bytes_atomic
from p2p_core.bricks import BrickDesign
from p2p_core.config import P2PConfig
from p2p_core.errors import InputError
from p2p_core.formats import save_design
from p2p_core.stage_table import spec
from p2p_flows.cli.arguments import seed
from p2p_flows.cli.commands.sequence import ldraw_steps
from p2p_flows.cli.common import (
    add_config_arguments,
    add_design_argument,
    read_config,
    read_design,
    with_seed,
)
from p2p_flows.cli.out_paths import check_output_file
from p2p_flows.cli.output import emit
from p2p_flows.stages import Stages

# the stages a repair runs: the repairer and the judges of its edits
NEEDED = ("repairer", *spec("repairer").uses)
# A fixed design must load again: the BrickLink parts list (.xml) is not a design.
OUT_SUFFIXES = (".json", ".ldr", ".mpd", ".txt")


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    parser = sub.add_parser("repair", help="minimal edits that make a design robot-buildable")
    add_design_argument(parser)
    parser.add_argument("--out", type=Path, required=True, metavar="FIXED",
                        help="where the buildable design goes (.json, .ldr, .mpd or .txt); "
                             "written only when buildable, never over FILE")
    parser.add_argument("--json", action="store_true", help="print one JSON document")
    parser.add_argument("--seed", type=seed, default=None, metavar="S",
                        help="repair and search seed (default: run.seed)")
    parser.add_argument("--verbose", action="store_true", help="show tracebacks on errors")
    add_config_arguments(parser)
    parser.set_defaults(func=run)


def repair_config(config: P2PConfig, seed: int | None) -> P2PConfig:
    """The config with ``--seed`` applied."""
    return with_seed(config, seed)


def check_out(file: Path, out: Path) -> None:
    """Refuse an output repair cannot or must not write: another format, a folder, FILE."""
    if out.suffix.lower() not in OUT_SUFFIXES:
        raise InputError(f"--out {out}: the file must end in {', '.join(OUT_SUFFIXES)}")
    check_output_file(out, "--out")
    same = out.resolve() == file.resolve()
    if not same and out.exists() and file.exists():
        same = os.path.samefile(out, file)  # a hard link to the input
    if same:
        raise InputError(f"--out {out}: is the input file; repair never writes over its input")


def run(args: argparse.Namespace) -> int:
    config = repair_config(read_config(args), args.seed)
    check_out(args.file, args.out)
    loaded = read_design(args, config)
    design = loaded.design
    stages = Stages(config, needed_by="this command")
    for stage in NEEDED:  # a null one is said in one line before any work
        stages.plugin(stage)
    report: RepairReport = stages.repair(design)
    written: Path | None = None
    pictures: dict[str, Path] = {}
    if report.buildable:
        steps = None
        if args.out.suffix.lower() in (".ldr", ".mpd") and report.sequence is not None:
            steps = ldraw_steps(report.design, report.sequence)
        try:
            written = save_design(report.design, args.out, steps=steps,
                                  inventory=config.inventory)
            pictures = before_after(stages, design, report, args.out)
        except OSError as exc:
            raise InputError(f"--out {args.out}: cannot write ({exc.strerror or exc})") from None
    data = summary(report, design, str(args.file), written)
    data["pictures"] = {k: str(v) for k, v in pictures.items()} or None
    data["skipped_lines"] = [str(p) for p in loaded.problems]
    emit(data, as_json=args.json, human=human(report, str(args.file), str(args.out), written))
    return 0


def before_after(stages: Stages, original: BrickDesign, report: RepairReport,
                 out: Path) -> dict[str, Path]:
    """The design before and after the edits as pictures beside ``out`` (none when nothing
    was changed or no renderer is configured)."""
    if not report.repaired or not stages.enabled("renderer"):
        return {}
    return {when: write_bytes_atomic(out.with_name(f"{out.stem}.{when}.png"),
                                     stages.render(design))
            for when, design in (("before", original), ("after", report.design))}


def summary(report: RepairReport, original: BrickDesign, file: str,
            written: Path | None) -> dict[str, Any]:
    sequence = report.sequence
    return {
        "buildable": report.buildable,
        "changed": report.repaired,
        "original": file,
        "repaired": str(written) if written is not None else None,
        "edits": [edit.model_dump(mode="json") for edit in report.edits],
        "bricks_changed": report.bricks_changed,
        "share_changed": report.share_changed,
        "voxels_added": report.voxels_added,
        "voxels_removed": report.voxels_removed,
        "reason": report.reason,
        "unplaceable": [u.model_dump(mode="json") for u in report.unplaceable],
        "sequence_found": bool(sequence is not None and sequence.found),
        "n_steps": len(sequence.steps) if sequence is not None else 0,
        "time_s": report.time_s,
        "rounds": report.rounds,
        "sequencer_calls": report.sequencer_calls,
        "original_bricks": len(original.bricks),
        "n_bricks": len(report.design.bricks),
        "repairer": report.repairer,
        "sequencer": sequence.sequencer if sequence is not None else None,
        "seed": report.seed,
    }


def _plural(count: int, word: str) -> str:
    return f"{count} {word}{'' if count == 1 else 's'}"


def human(report: RepairReport, file: str, out: str, written: Path | None) -> str:
    if not report.buildable:
        lines = [f"{file}: buildable: false; nothing written to {out}", report.reason]
        bricks = report.design.bricks
        for u in report.unplaceable:
            # indices into the original: an unbuildable report gives back the original
            brick = f" {bricks[u.brick].to_text()}" if u.brick < len(bricks) else ""
            lines.append(f"  brick {u.brick}{brick}: {u.reason}")
        return "\n".join(lines)
    wrote = f"wrote {written}"
    if not report.edits:
        return f"{file}: buildable as given (no edit); {wrote}"
    lines = [f"{file}: buildable after {_plural(len(report.edits), 'edit')}: "
             f"{_plural(report.bricks_changed, 'brick')} changed "
             f"({100 * report.share_changed:.1f} %), "
             f"{_plural(report.voxels_added, 'voxel')} added, {report.voxels_removed} removed; "
             f"{wrote}"]
    for number, edit in enumerate(report.edits, start=1):
        targets = ", ".join(map(str, edit.targets))
        lines.append(f"{number:4d}. {edit.kind} for brick{'s' if len(edit.targets) != 1 else ''} "
                     f"{targets}: {_plural(edit.bricks_removed, 'brick')} removed, "
                     f"{edit.bricks_added} added, {_plural(edit.voxels_added, 'voxel')} added, "
                     f"{edit.voxels_removed} removed"
                     + (f" ({edit.note})" if edit.note else ""))
    return "\n".join(lines)
