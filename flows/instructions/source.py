"""What a booklet is built from: a design file, or a run folder's best design and sequence.

A run folder is read through its ``summary.json`` (a :class:`RunSummary`); every path in it
is resolved inside the folder, so a summary that points elsewhere is refused.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from p2p_core.artifacts import AssemblySequence, RunSummary
from p2p_core.bricks import DEFAULT_INVENTORY, BrickDesign, Inventory
from p2p_core.errors import InputError
from p2p_core.formats import load_design
from p2p_core.run_folder import SUMMARY, read_summary, summary_file
from p2p_core.run_folder import inside as path_inside
from p2p_core.stage_table import spec


@dataclass(frozen=True)
class BookletSource:
    design: BrickDesign
    title: str
    origin: str
    sequence: AssemblySequence | None = None
    run_dir: Path | None = None


def inside(root: Path, relative: str) -> Path:
    """``root / relative``, refused when it leaves ``root`` (``..``, absolute, symlinks)."""
    path = path_inside(root, relative)
    if path is None:
        raise InputError(f"{root}: the run summary points outside the run folder ({relative!r})")
    return path


def read_source(path: Path, inventory: Inventory = DEFAULT_INVENTORY) -> BookletSource:
    """A design file (any input format) or a run folder (its best design and sequence)."""
    if path.is_dir():
        return read_run(path, inventory)
    design = load_design(path, inventory=inventory).design
    return BookletSource(design=design, title=path.stem,
                         origin=f"design file {path.name}")


def read_run(run_dir: Path, inventory: Inventory = DEFAULT_INVENTORY) -> BookletSource:
    summary = read_summary(run_dir)
    if summary is None:
        raise InputError(f"{run_dir}: not a run folder (no {SUMMARY}) and not a design file")
    if "best.json" not in summary.files:
        raise InputError(f"{run_dir}: the run has no best design ({summary.status}: "
                         f"{summary.error or 'no candidate'})")
    design = load_design(inside(run_dir, summary.files["best.json"]), inventory=inventory).design
    title = summary.prompt or (Path(summary.design_file).stem if summary.design_file else None)
    best = summary.best if summary.best is not None else 0
    label = f"candidate {best}" if summary.prompt else "its design"
    return BookletSource(
        design=design, title=title or design.source or run_dir.name,
        origin=f"run {run_dir.name} ({label})",
        sequence=run_sequence(run_dir, summary), run_dir=run_dir,
    )


def run_sequence(run_dir: Path, summary: RunSummary) -> AssemblySequence | None:
    """The sequence the run found for its best design (a prompt run's ``c<best>-``)."""
    relative = summary_file(summary, spec("sequencer").role)
    return AssemblySequence.load(inside(run_dir, relative)) if relative is not None else None
