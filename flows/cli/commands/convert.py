"""p2p convert IN OUT: between .txt, .ldr/.mpd, .json, and .xml (BrickLink, out only)."""

from __future__ import annotations

import argparse
from pathlib import Path

from p2p_core.formats import save_design
from p2p_flows.cli.common import add_design_argument, read_design
from p2p_flows.cli.out_paths import check_output_file
from p2p_flows.cli.output import emit


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    parser = sub.add_parser("convert", help="convert a design between formats by extension")
    add_design_argument(parser)
    parser.add_argument("out", type=Path, help="output: .txt, .ldr, .mpd, .json or .xml")
    parser.add_argument("--json", action="store_true", help="print one JSON document")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    check_output_file(args.out, "")  # the positional OUT
    loaded = read_design(args)
    path = save_design(loaded.design, args.out)
    emit(
        {"in": str(args.file), "out": str(path), "n_bricks": len(loaded.design.bricks),
         "skipped_lines": [str(p) for p in loaded.problems]},
        as_json=args.json,
        human=f"wrote {path} ({len(loaded.design.bricks)} bricks)",
    )
    return 0
