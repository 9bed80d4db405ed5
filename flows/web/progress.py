"""Live progress per stage, read from the files a run has written so far.

The flows write each stage's artifact into the run folder as soon as it finishes (prompt
runs prefix the chain's files with ``c<candidate>-``), so the files present say which
stages are done; the run's record says whether it is still going and which stages its
config switched off.
"""

from __future__ import annotations

import re
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any, Literal

from p2p_core.stage_table import CHAIN as ROBOT_CHAIN
from p2p_flows.web.records import WebRun

StageState = Literal["done", "running", "pending", "skipped", "not reached"]

# chain stage -> the config key of its plugin
CHAIN: tuple[tuple[str, str], ...] = tuple((stage.step, stage.name) for stage in ROBOT_CHAIN)
CANDIDATE_FILE = re.compile(r"^\d+\.candidate\.json$")


@dataclass(frozen=True)
class StageProgress:
    stage: str
    state: StageState
    detail: str = ""


def _chain_count(names: set[str], stage: str, prompt_run: bool) -> int:
    if not prompt_run:
        return int(f"{stage}.json" in names)
    pattern = re.compile(rf"^c\d+-{stage}\.json$")
    return sum(bool(pattern.match(n)) for n in names)


def _stages(run_dir: Path, record: WebRun | None, config: dict[str, Any]) -> list[
        tuple[str, bool, int, str]]:
    """(stage, enabled, files done, detail) in pipeline order."""
    names = {p.name for p in run_dir.iterdir()} if run_dir.is_dir() else set()
    prompt_run = (record is None and "ranking.json" in names) or (
        record is not None and record.kind == "prompt")
    rows: list[tuple[str, bool, int, str]] = []
    if prompt_run:
        heads = int(config.get("run", {}).get("heads", 0) or 0)
        folder = run_dir / "candidates"
        made = sum(bool(CANDIDATE_FILE.match(p.name)) for p in folder.iterdir()) \
            if folder.is_dir() else 0
        finished = made >= heads > 0 or "ranking.json" in names or "summary.json" in names
        rows.append(("generate", True, int(finished), f"{made} / {heads or '?'} candidates"))
        rows.append(("rank", config.get("ranker", True) is not None,
                     int("ranking.json" in names), ""))
    for stage, plugin in CHAIN:
        count = _chain_count(names, stage, prompt_run)
        detail = f"{count} candidates" if prompt_run and count > 1 else ""
        rows.append((stage, config.get(plugin, True) is not None, count, detail))
    booklet = (run_dir / "instructions" / "instructions.pdf").is_file()
    rows.append(("instructions", True, int(booklet), ""))
    return rows


def run_progress(run_dir: Path, record: WebRun | None) -> list[dict[str, str]]:
    config = record.config if record is not None else {}
    going = record is not None and record.state in ("queued", "running")
    flow_done = (run_dir / "summary.json").is_file()
    result: list[StageProgress] = []
    current_found = False
    for stage, enabled, done, detail in _stages(run_dir, record, config):
        # the flow's stages are over once its summary exists; then only the booklet is left
        live = going and (flow_done if stage == "instructions" else not flow_done)
        if done:
            state: StageState = "done"
        elif not enabled:
            state = "skipped"
        elif live and not current_found:
            state, current_found = "running", True
        elif going and not flow_done:
            state = "pending"
        else:
            state = "not reached"
        result.append(StageProgress(stage, state, detail))
    return [asdict(p) for p in result]
