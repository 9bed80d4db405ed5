"""Pieces shared by several commands: reading a design, reading a config."""

from __future__ import annotations

import argparse
import os
from pathlib import Path

from p2p_core.bricks import BrickDesign
from p2p_core.config import ConfigSources, P2PConfig, config_sources, load_config
from p2p_core.formats import LoadedDesign, load_design


def add_design_argument(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("file", type=Path, help="design file: .txt, .ldr, .mpd or .json")
    parser.add_argument(
        "--lenient", action="store_true",
        help="BrickGPT text only: keep the good lines and report the bad ones",
    )


def add_config_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--config", type=Path, default=None, help="YAML config file")
    parser.add_argument(
        "--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
        help="override a config value, e.g. --set run.seed=3 (repeatable)",
    )


def read_config(args: argparse.Namespace) -> P2PConfig:
    return load_config(args.config, environ=os.environ, overrides=args.overrides)


def config_sources_of(args: argparse.Namespace, path: Path | None = None) -> ConfigSources:
    """Who set what in :func:`read_config`'s config (``path``: a command's own config file
    argument), to blame a plugin's name or params found wrong later on the right layer."""
    path = path if path is not None else args.config
    return config_sources(str(path) if path is not None else "defaults", os.environ,
                          args.overrides)


def read_design(args: argparse.Namespace, config: P2PConfig | None = None) -> LoadedDesign:
    inventory = config.inventory if config is not None else None
    if inventory is None:
        return load_design(args.file, lenient=args.lenient)
    return load_design(args.file, lenient=args.lenient, inventory=inventory)


def design_of(args: argparse.Namespace) -> BrickDesign:
    return read_design(args).design


def with_seed(config: P2PConfig, seed: int | None) -> P2PConfig:
    """``config`` with a command's ``--seed`` applied (None: as it is)."""
    if seed is None:
        return config
    return config.model_copy(update={"run": config.run.model_copy(update={"seed": seed})})
