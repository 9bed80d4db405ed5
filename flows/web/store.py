"""Run folders of the web app: ids made here, checked on every request, never a user path.

A run id is the folder name :func:`p2p_core.runs.new_run_dir` makes (a UTC timestamp and a
slug of ``[a-z0-9-]``). A request names a run only by id; an id that does not match the
pattern, or names no folder under the runs folder, is unknown, so no request can reach a
path outside it.
"""

from __future__ import annotations

import re
import threading
from pathlib import Path

from p2p_core.errors import InputError
from p2p_core.run_folder import inside as path_inside
from p2p_core.runs import new_run_dir

RUN_ID = re.compile(r"^[0-9]{8}-[0-9]{6}-[a-z0-9][a-z0-9-]{0,60}$")


class UnknownRun(InputError):
    """No run folder of that id (or not a valid id at all)."""


class RunStore:
    def __init__(self, root: Path):
        root.mkdir(parents=True, exist_ok=True)
        self.root = root.resolve()
        self._lock = threading.Lock()  # two requests in one second would pick one name

    def create(self, label: str) -> tuple[str, Path]:
        with self._lock:
            path = new_run_dir(self.root, label)
        return path.name, path

    def path(self, run_id: str) -> Path:
        if not RUN_ID.fullmatch(run_id):
            raise UnknownRun(f"no run {run_id[:80]!r}")
        path = self.root / run_id
        if not path.is_dir() or path.is_symlink():
            raise UnknownRun(f"no run {run_id!r}")
        return path

    def ids(self, limit: int = 50) -> list[str]:
        """Run ids, newest first."""
        names = [p.name for p in self.root.iterdir()
                 if p.is_dir() and not p.is_symlink() and RUN_ID.fullmatch(p.name)]
        return sorted(names, reverse=True)[:limit]


def inside(run_dir: Path, relative: str) -> Path | None:
    """``run_dir / relative`` if that is a file inside the run folder, else None."""
    path = path_inside(run_dir, relative)
    return path if path is not None and path.is_file() else None
