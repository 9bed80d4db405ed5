"""The effective config of a batch item: the command line's layers, then the job's.

Lowest first (docs/orchestration.md, batch jobs): the defaults; ``--config F``; the job
file's ``config:`` (a path relative to the job file, or a mapping); the ``P2P__``
variables; ``--set key=value``; the item's ``set:`` and ``seed``. The job is more specific
than the config file it is run with, and what the user types (``--set``) beats what the
files say, except an item's own ``set:``, which is the most specific of all. Every problem
is blamed on the layer that set the key.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from p2p_core.batch import BatchItem, BatchJob
from p2p_core.config import ConfigSources, P2PConfig, build_layered_config, read_yaml


@dataclass(frozen=True)
class CommandLayers:
    """What the command line lays under a job: ``--config FILE`` and ``--set key=value``."""

    config_file: str | None = None
    overrides: tuple[str, ...] = ()


def job_config_label(job: BatchJob, base_dir: Path) -> str:
    """How problems in the job's ``config:`` are blamed: its file, or ``config``."""
    return str(base_dir / job.config) if isinstance(job.config, str) else "config"


def _files(job: BatchJob, base_dir: Path,
           layers: CommandLayers) -> list[tuple[str, Mapping[str, Any]]]:
    files: list[tuple[str, Mapping[str, Any]]] = []
    if layers.config_file is not None:
        files.append((layers.config_file, read_yaml(layers.config_file)))
    if job.config is not None:
        label = job_config_label(job, base_dir)
        data = read_yaml(label) if isinstance(job.config, str) else dict(job.config)
        files.append((label, data))
    return files


def batch_config(
    job: BatchJob, base_dir: Path, layers: CommandLayers, environ: Mapping[str, str],
    item: BatchItem | None = None,
) -> tuple[P2PConfig, ConfigSources]:
    """The config of ``item`` (None: what every item starts from) and who set what in it,
    for the plugin checks that come later."""
    overrides: list[tuple[str, tuple[str, ...]]] = [("--set", layers.overrides)]
    if item is not None:
        overrides.append(("set", tuple(item.overrides())))
    return build_layered_config(_files(job, base_dir, layers), environ=environ,
                                overrides=overrides)
