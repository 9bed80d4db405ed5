"""The batch loop without Prefect's server or the stages: rows and progress as items end,
and what a resume runs again. The item runs are stand-ins that write a summary as the real
ones do (the real ones: test_flow_batch_resume.py)."""

from __future__ import annotations

import csv
import os
import socket
from pathlib import Path

from p2p_core.artifacts import RunSummary
from p2p_core.batch import BatchJob
from p2p_core.batch_resume import file_sha256
from p2p_flows import batch_flow


class StandIn:
    """run_design for the batch: records what ran and what batch.csv held meanwhile."""

    def __init__(self, out: Path, failing: tuple[str, ...] = ()):
        self.out, self.failing = out, failing
        self.ran: list[str] = []
        self.rows_seen: list[list[str]] = []

    def __call__(self, config, design_file: Path, run_dir: Path) -> RunSummary:
        self.ran.append(run_dir.name)
        csv_path = self.out / "batch.csv"
        with csv_path.open(newline="") as handle:
            self.rows_seen.append([r["id"] for r in csv.DictReader(handle)])
        if run_dir.name in self.failing:
            raise ValueError("the stand-in fails here")
        summary = RunSummary(run_dir=str(run_dir), design_file=str(design_file),
                             design_sha256=file_sha256(design_file),
                             config_hash=config.fingerprint(), status="completed",
                             buildable=True, stable=True, times_s={"total": 0.1})
        summary.save(run_dir / "summary.json")
        return summary


def make_job(folder: Path, names: list[str], concurrency: int = 1,
             sets: dict[str, dict[str, object]] | None = None) -> BatchJob:
    for name in names:
        path = folder / f"{name}.txt"
        if not path.exists():
            path.write_text("2x4 (0,0,0)\n")
    return BatchJob.model_validate({
        "concurrency": concurrency, "config": {"sequencer": None},
        "items": [{"id": n, "design": f"{n}.txt", "set": (sets or {}).get(n, {})}
                  for n in names]})


def test_each_row_is_in_batch_csv_as_soon_as_its_item_ends(tmp_path, monkeypatch, capsys):
    out = tmp_path / "out"
    out.mkdir()
    stand_in = StandIn(out)
    monkeypatch.setattr(batch_flow, "run_design", stand_in)
    monkeypatch.setenv(batch_flow.PROGRESS_ENV, "1")
    report = batch_flow.run_batch(make_job(tmp_path, ["a", "b", "c"]), tmp_path, out)
    assert stand_in.rows_seen == [[], ["a"], ["a", "b"]]
    assert [r["id"] for r in report["items"]] == ["a", "b", "c"]
    assert {r["worker"] for r in report["items"]} == {f"{socket.gethostname()}:{os.getpid()}"}
    assert {r["retries"] for r in report["items"]} == {0}
    assert [r["run_dir"] for r in report["items"]] == ["a", "b", "c"]  # relative to out
    lines = [line for line in capsys.readouterr().err.splitlines() if "[p2p] batch" in line]
    assert lines[0].startswith("[p2p] batch 1/3 done, 0 failed, 1 running, ETA ")
    assert lines[-1].startswith("[p2p] batch 3/3 done, 0 failed, 0 running: c succeeded")


def test_a_resume_runs_only_what_the_folder_lacks(tmp_path, monkeypatch):
    out = tmp_path / "out"
    out.mkdir()
    names = ["a", "b", "c", "d"]
    first = StandIn(out, failing=("d",))
    monkeypatch.setattr(batch_flow, "run_design", first)
    report = batch_flow.run_batch(make_job(tmp_path, names, concurrency=2), tmp_path, out,
                                  resume=True)
    assert sorted(first.ran) == names and report["failed"] == 1 and report["skipped"] == []

    again = StandIn(out)
    monkeypatch.setattr(batch_flow, "run_design", again)
    resumed = batch_flow.run_batch(make_job(tmp_path, names), tmp_path, out, resume=True)
    assert again.ran == ["d"]  # only the failed item ran again
    assert resumed["skipped"] == ["a", "b", "c"] and resumed["failed"] == 0
    assert resumed["items"][:3] == report["items"][:3]  # taken as they were

    idle = StandIn(out)
    monkeypatch.setattr(batch_flow, "run_design", idle)
    finished = batch_flow.run_batch(make_job(tmp_path, names), tmp_path, out, resume=True)
    assert idle.ran == []
    assert finished["items"] == resumed["items"] and finished["skipped"] == names

    (tmp_path / "b.txt").write_text("2x2 (0,0,0)\n")  # an edited design
    changed = StandIn(out)
    monkeypatch.setattr(batch_flow, "run_design", changed)
    batch_flow.run_batch(make_job(tmp_path, names, sets={"c": {"run.seed": 4}}), tmp_path,
                         out, resume=True)
    assert sorted(changed.ran) == ["b", "c"]  # another input, another config

