"""Reading a run folder: its summary, and each candidate's artifacts by stage.

What a run writes (:class:`p2p_core.runs.RunFolder`) is listed in its ``summary.json`` by
role. A stage's role and file are the stage table's (:mod:`p2p_core.stage_table`:
``sequence`` -> ``sequence.json``); candidate ``i`` of a prompt run prefixes both with
``c<i>-`` (:func:`candidate_prefix`), a run of one design (``p2p plan``) does not. This
module is the one place that knows that naming: a reader asks for a role of a candidate (by
default the run's best) and gets the file, checked to lie inside the folder, or None.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TypeVar

from p2p_core.artifact import Artifact
from p2p_core.artifacts import RunSummary
from p2p_core.errors import InputError
from p2p_core.stage_table import STAGES

A = TypeVar("A", bound=Artifact)
SUMMARY = "summary.json"
# a role's file when no summary lists it: the stage table's, and what older versions wrote
DEFAULT_FILES: dict[str, tuple[str, ...]] = {
    **{spec.role: (spec.file,) for spec in STAGES if spec.file is not None},
    "allocation": ("allocation.json", "taskplan.json"),  # `p2p plan` before the table
    "design": ("design.json",),
}


def candidate_prefix(index: int | None) -> str:
    """What candidate ``index``'s roles and files start with (``c5-``; none for None)."""
    return "" if index is None else f"c{index}-"


def inside(root: Path, relative: str) -> Path | None:
    """``root / relative`` when that stays inside ``root`` (no ``..``, absolute path or
    symlink out of it), else None."""
    base = root.resolve()
    path = (base / relative).resolve()
    return path if path.is_relative_to(base) else None


def read_summary(root: Path) -> RunSummary | None:
    """The folder's summary; None when it has none (a bad one is an :class:`InputError`)."""
    path = root / SUMMARY
    return RunSummary.load(path) if path.is_file() else None


def summary_file(summary: RunSummary, role: str, candidate: int | None = None) -> str | None:
    """The summary's file of ``role`` (relative to the folder): the candidate's (default:
    the run's best), else the run's own (unprefixed); None when it lists neither."""
    index = summary.best if candidate is None else candidate
    prefixed = f"{candidate_prefix(index)}{role}"
    if index is not None and prefixed in summary.files:
        return summary.files[prefixed]
    return summary.files.get(role)


@dataclass(frozen=True)
class RunFiles:
    """A run folder's files by role, for one candidate at a time."""

    root: Path
    summary: RunSummary | None

    @classmethod
    def read(cls, root: Path) -> RunFiles:
        return cls(root, read_summary(root))

    @property
    def best(self) -> int | None:
        """The candidate the run took on (None: a run of one design, or none was)."""
        return self.summary.best if self.summary is not None else None

    def relative(self, role: str, candidate: int | None = None) -> str | None:
        """:func:`summary_file` of this folder's summary (None without one)."""
        return summary_file(self.summary, role, candidate) if self.summary is not None else None

    def path(self, role: str, candidate: int | None = None) -> Path | None:
        """The file of ``role`` (see :meth:`relative`) inside the folder; without a summary
        entry, the role's default file when it exists; None otherwise."""
        relative = self.relative(role, candidate)
        if relative is not None:
            return inside(self.root, relative)
        for name in DEFAULT_FILES.get(role, ()):
            if (self.root / name).is_file():
                return self.root / name
        return None

    def expected(self, role: str, candidate: int | None = None) -> Path:
        """Where ``role``'s file is or would be (for a message that names it)."""
        found = self.path(role, candidate)
        if found is not None:
            return found
        relative = self.relative(role, candidate)
        return self.root / (relative or DEFAULT_FILES.get(role, (f"{role}.json",))[0])

    def load(self, role: str, kind: type[A], candidate: int | None = None) -> A | None:
        """The artifact of ``role`` as ``kind``; None when there is no such file (a file
        that is not a ``kind`` is an :class:`InputError`)."""
        path = self.path(role, candidate)
        if path is None or not path.is_file():
            return None
        return kind.load(path)

    def require(self, role: str, kind: type[A], candidate: int | None = None) -> A:
        """:meth:`load`, where a missing file is an :class:`InputError` that names it and,
        when the run stopped, why."""
        artifact = self.load(role, kind, candidate)
        if artifact is None:
            error = self.summary.error if self.summary is not None else None
            why = f" (the plan stopped: {error})" if error else ""
            raise InputError(f"{self.root}: no {kind.__name__} "
                             f"({self.expected(role, candidate).name}) in the plan{why}")
        return artifact
