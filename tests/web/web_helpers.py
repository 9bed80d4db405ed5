"""Helpers of the web tests: a fake pipeline (no Prefect) and a file-tree snapshot."""

from __future__ import annotations

import threading
from collections.abc import Sequence
from pathlib import Path

from p2p_core.artifacts import Candidate, RunSummary
from p2p_core.bricks import BrickDesign
from p2p_core.config import P2PConfig
from p2p_core.formats import load_design
from p2p_core.runs import RunFolder

from p2p_test_support import REPO

TINY = REPO / "examples" / "tiny.txt"


def tree(root: Path) -> dict[str, int]:
    """Every file under ``root`` with its size: compare before and after a request."""
    return {str(p.relative_to(root)): p.stat().st_size for p in root.rglob("*") if p.is_file()}


class FakePipelines:
    """Writes a run folder as the flows do (candidates, best design, summary), no Prefect.

    ``hold`` (an Event) keeps every run going until it is set, to fill the run slots;
    ``started`` is set once a held run is inside its pipeline, after the server's last write
    before it, so a test may snapshot the run folders without racing that write.
    """

    def __init__(self, designs: Sequence[BrickDesign], hold: threading.Event | None = None):
        self.designs = list(designs)
        self.hold = hold
        self.calls: list[tuple[str, str]] = []
        self.started = threading.Event()

    def _wait(self) -> None:
        self.started.set()
        if self.hold is not None:
            assert self.hold.wait(30), "the test never released the run"

    def prompt(self, prompt: str, config: P2PConfig, run_dir: Path) -> None:
        self.calls.append(("prompt", prompt))
        self._wait()
        folder = RunFolder(run_dir)
        for i, design in enumerate(self.designs):
            folder.design(f"candidate{i}", design, f"candidates/{i}")
            folder.artifact(f"candidate{i}", Candidate(prompt=prompt, design=design,
                                                       generator="fake", seed=i, stable=True),
                            f"candidates/{i}.candidate.json")
        folder.design("best", self.designs[0], "best")
        RunSummary(run_dir=str(run_dir), prompt=prompt, status="completed", best=0,
                   files=folder.files).save(run_dir / "summary.json")

    def design(self, design_file: Path, config: P2PConfig, run_dir: Path) -> None:
        self.calls.append(("design", str(design_file)))
        self._wait()
        folder = RunFolder(run_dir)
        folder.design("best", load_design(design_file).design, "best")
        RunSummary(run_dir=str(run_dir), design_file=str(design_file), status="completed",
                   best=0, files=folder.files).save(run_dir / "summary.json")


def tiny_design() -> BrickDesign:
    return load_design(TINY).design
