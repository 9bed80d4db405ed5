"""Where cell files are: the cells shipped with p2p (package data), or a file a user names.

A reference to a cell is a path to its YAML (``my_cells/lab.yaml``), the name of a shipped
cell (``gp4_dual``), or None for the default. Shipped cells live in ``p2p_core/data/cells/``
with their URDFs, so an installed p2p finds them wherever it runs. Nothing here reads a cell;
:mod:`p2p_core.robotics.cell` does.
"""

from __future__ import annotations

import logging
from importlib import resources
from pathlib import Path

from p2p_core.errors import ConfigError

log = logging.getLogger(__name__)
DEFAULT_CELL = "gp4_dual"
CELL_SUFFIXES = (".yaml", ".yml")
# Where the shipped cells were before they became package data: an old config's path there
# still means the shipped cell of that name.
FORMER_FOLDER = ("configs", "cells")


def shipped_cells_folder() -> Path:
    """The folder of the cells shipped with p2p (a real folder: p2p is never run zipped)."""
    return Path(str(resources.files("p2p_core") / "data" / "cells")).resolve()


def shipped_cell_names() -> list[str]:
    return sorted(p.stem for p in shipped_cells_folder().glob("*.yaml"))


def default_cell_path() -> Path:
    """The default cell's file, ``gp4_dual.yaml`` shipped with p2p."""
    return shipped_cells_folder() / f"{DEFAULT_CELL}.yaml"


def is_cell_path(reference: str) -> bool:
    """Whether a reference is a path to a YAML file (else it is a shipped cell's name)."""
    return Path(reference).suffix in CELL_SUFFIXES


def _former_shipped(path: Path) -> Path | None:
    """The shipped cell an old ``configs/cells/NAME.yaml`` path meant, where that file is
    gone and a cell of that name is shipped."""
    if path.exists() or tuple(path.parent.parts[-2:]) != FORMER_FOLDER:
        return None
    shipped = shipped_cells_folder() / f"{path.stem}.yaml"
    return shipped if shipped.exists() else None


def cell_reference_path(reference: str | None) -> Path:
    """The file a reference means, resolved (two references to one file compare equal),
    without checking that it exists."""
    if reference is None:
        return default_cell_path()
    if not is_cell_path(reference):
        return shipped_cells_folder() / f"{reference}.yaml"
    path = Path(reference).expanduser()
    return (_former_shipped(path) or path).resolve()


def resolve_cell(reference: str | None) -> Path:
    """The cell file of a path, a shipped cell's name (``gp4_dual``) or None (the default);
    a :class:`ConfigError` when there is no such file."""
    path = cell_reference_path(reference)
    if path.exists():
        if reference is not None and is_cell_path(reference) and not Path(reference).exists():
            log.warning("%s: the cells shipped with p2p are package data now; name this one "
                        "%r (docs/workcell.md)", reference, path.stem)
        return path
    if reference is not None and is_cell_path(reference):
        raise ConfigError(f"cell file {reference} does not exist")
    raise ConfigError(f"no cell named {reference!r} is shipped with p2p (cells: "
                      f"{', '.join(shipped_cell_names())}); name a cell file by its path")
