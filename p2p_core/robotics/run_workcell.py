"""The run's workcell: loaded and validated once, then handed to the plugins that take it.

The flows load it from the config (:func:`load_run_workcell`) and pass it to a plugin's verb
as ``workcell=`` (:func:`with_workcell`), the way the robot backend's collision world is
passed to the planners: the allocator, the motion planner and the robot backend then work in
the same cell, and none of them reads a cell file of its own. A plugin whose verb has no
``workcell`` parameter (written before it was injected) is called as before.
"""

from __future__ import annotations

import functools
import inspect
import logging
from collections.abc import Callable
from typing import Any, TypeVar

from p2p_core.config import P2PConfig
from p2p_core.errors import ConfigError
from p2p_core.robotics.cell import Workcell
from p2p_core.robotics.cell_files import cell_reference_path, resolve_cell
from p2p_core.robotics.workcell_settings import LEGACY_CELL_PARAMS, legacy_cell

log = logging.getLogger(__name__)
Result = TypeVar("Result")


def legacy_cell_keys(config: P2PConfig) -> list[tuple[str, str]]:
    """(key, cell) of every old-style ``params.cell`` the config sets, in stage order."""
    found = [(f"{stage}.params.cell", legacy_cell(stage, getattr(config, stage)))
             for stage in LEGACY_CELL_PARAMS]
    return [(key, cell) for key, cell in found if cell is not None]


# The stages whose plugins work in the cell: a config without them needs none.
WORKCELL_STAGES = ("allocator", "motion_planner", "robot")


def needs_workcell(config: P2PConfig) -> bool:
    return any(getattr(config, stage) is not None for stage in WORKCELL_STAGES)


def run_cell_reference(config: P2PConfig) -> tuple[str, str | None]:
    """The config key that names the run's cell and its value: ``workcell.cell``, else an
    old-style ``params.cell`` (the config's own check has made sure they agree), else
    ``workcell.cell`` None (the default)."""
    legacy = legacy_cell_keys(config)
    if legacy:
        keys = " and ".join(key for key, _ in legacy)
        log.warning("%s: deprecated, the run's workcell is set once, in workcell.cell "
                    "(docs/workcell.md)", keys)
    if config.workcell.cell is None and legacy:
        return legacy[0]
    return "workcell.cell", config.workcell.cell


def load_run_workcell(config: P2PConfig) -> Workcell:
    """The run's workcell, read and validated: a bad file is a one-line
    :class:`~p2p_core.errors.ConfigError` naming the file and the key (a missing file: the
    config key that names it)."""
    key, reference = run_cell_reference(config)
    try:
        path = resolve_cell(reference)
    except ConfigError as exc:
        raise ConfigError(f"{key}: {exc}") from None
    return Workcell.load(path)


def check_same_cell(owner: str, reference: str | None, workcell: Workcell) -> None:
    """A plugin's own (deprecated) ``params.cell`` must name the workcell handed to it: two
    cells in one run is an error, not a silent choice."""
    if reference is None or workcell.path is None:
        return
    if cell_reference_path(reference) != workcell.path.resolve():
        raise ConfigError(f"{owner}: params.cell ({reference}) is not the run's workcell "
                          f"({workcell.path}); set the cell once, in workcell.cell")


def takes_workcell(method: Callable[..., Any]) -> bool:
    try:
        return "workcell" in inspect.signature(method).parameters
    except (TypeError, ValueError):  # a builtin or C callable: it cannot take one
        return False


def with_workcell(method: Callable[..., Result],
                  workcell: Callable[[], Workcell]) -> Callable[..., Result]:
    """``method`` given the run's workcell (``workcell=``, loaded only then) when it takes
    one; else ``method`` itself, which keeps its own cell."""
    if not takes_workcell(method):
        return method
    return functools.partial(method, workcell=workcell())
