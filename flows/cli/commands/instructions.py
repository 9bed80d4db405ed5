"""p2p instructions FILE_OR_RUN -o DIR: building instructions for people (HTML, PDF, parts).

FILE_OR_RUN is a design file (.txt, .ldr, .mpd, .json) or a run folder (its best design and
the sequence the run found for it). Without a sequence the configured sequencer runs (the
``disassembly`` plugin when the config names none); with no sequencer installed, or
``--no-sequencer``, the booklet follows the bottom-up layer order and says so.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import Any

from p2p_core.errors import InputError
from p2p_flows.cli.common import add_config_arguments, read_config
from p2p_flows.cli.out_paths import check_output_dir
from p2p_flows.cli.output import emit


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    parser = sub.add_parser("instructions",
                            help="building instructions (HTML, PDF), parts list, LDraw, BrickLink")
    parser.add_argument("source", type=Path, metavar="FILE_OR_RUN",
                        help="a design file, or a run folder (p2p run / p2p serve)")
    parser.add_argument("-o", "--out", type=Path, required=True, metavar="DIR",
                        help="folder for the booklet and the parts files")
    parser.add_argument("--no-sequencer", action="store_true",
                        help="do not run a sequencer: bottom-up layer order (fast, unchecked)")
    parser.add_argument("--per-page", type=int, default=6, metavar="N",
                        help="steps per PDF page (default 6)")
    add_config_arguments(parser)
    parser.add_argument("--json", action="store_true", help="print one JSON document")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from p2p_flows.instructions import plan_order, read_source, write_instructions

    start = time.perf_counter()
    if not 1 <= args.per_page <= 12:
        raise InputError(f"--per-page {args.per_page}: choose 1..12 steps per page")
    if not args.source.exists():
        raise InputError(f"{args.source}: no such file or folder")
    check_output_dir(args.out, "-o")
    config = read_config(args)
    source = read_source(args.source, config.inventory)
    planned = plan_order(source.design, config, known=source.sequence,
                         use_sequencer=not args.no_sequencer)
    written = write_instructions(source.design, planned, args.out, config, title=source.title,
                                 steps_per_page=args.per_page)
    booklet = written.booklet
    data: dict[str, Any] = {
        "out": str(args.out), "source": source.origin, "title": booklet.title,
        "files": {role: str(path) for role, path in written.files.items()},
        "n_steps": len(booklet.steps), "n_pages": len(booklet.pages),
        "n_parts": booklet.n_parts, "n_held": booklet.n_held,
        "parts": [line.model_dump(mode="json") for line in booklet.parts],
        "order_source": booklet.order_source, "order_note": booklet.order_note,
        "time_s": round(time.perf_counter() - start, 3),
    }
    human = [f"{source.origin}: {len(booklet.steps)} steps on {len(booklet.pages)} pages, "
             f"{booklet.n_parts} bricks, {booklet.n_held} steps with a hand to hold",
             f"order: {booklet.order_note}"]
    human += [f"wrote {path}" for path in written.files.values()]
    emit(data, as_json=args.json, human="\n".join(human))
    return 0
