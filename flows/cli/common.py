"""Pieces shared by several commands: reading a design, reading a config."""

from __future__ import annotations

import argparse
import os
from pathlib import Path
from typing import Any

from p2p_core.bricks import BrickDesign
from p2p_core.config import ConfigSources, P2PConfig, PluginChoice, config_sources, load_config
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


def with_stage_defaults(config: P2PConfig, defaults: dict[str, str],
                        seed: int | None) -> P2PConfig:
    """``config`` with each stage it leaves null filled from ``defaults`` (stage -> plugin
    name), for a command that asks for those stages explicitly; and ``--seed`` applied."""
    update: dict[str, Any] = {stage: PluginChoice(name=name)
                              for stage, name in defaults.items() if getattr(config, stage) is None}
    if seed is not None:
        update["run"] = config.run.model_copy(update={"seed": seed})
    return config.model_copy(update=update)
