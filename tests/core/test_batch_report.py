"""The batch report as items end, the progress tally, and what a resume takes as it was."""

from __future__ import annotations

import csv
import json

from p2p_core.artifacts import RunSummary
from p2p_core.batch_report import CSV_COLUMNS, BatchReport, BatchTally
from p2p_core.batch_resume import file_sha256, finished_summary, previous_rows, row_as_it_was


def row(item_id: str, status: str = "succeeded") -> dict[str, object]:
    return {"id": item_id, "status": status, "error": None, "stable": True,
            "buildable": status == "succeeded", "simulated": None, "repaired": False,
            "run_dir": item_id, "seconds": 1.5, "worker": "host:1", "retries": 0}


def read_csv(path) -> list[dict[str, str]]:
    with path.open(newline="") as handle:
        return list(csv.DictReader(handle))


def test_the_files_hold_every_ended_item_in_job_order(tmp_path):
    report = BatchReport(tmp_path, ["a", "b", "c"])
    report.add(row("c", "failed"))
    written = report.write()
    assert [r["id"] for r in read_csv(tmp_path / "batch.csv")] == ["c"]
    assert written["pending"] == 2 and written["failed"] == 1
    report.skip(row("a"))
    report.add(row("b"))
    report.write()
    rows = read_csv(tmp_path / "batch.csv")
    assert [r["id"] for r in rows] == ["a", "b", "c"]
    assert list(rows[0]) == list(CSV_COLUMNS) and rows[0]["worker"] == "host:1"
    data = json.loads((tmp_path / "batch.json").read_text())
    assert data["skipped"] == ["a"] and data["succeeded"] == 2 and data["pending"] == 0
    assert not [p for p in tmp_path.iterdir() if p.name.endswith(".tmp")]


def test_the_tally_counts_and_estimates_the_rest_at_the_pace_so_far():
    tally = BatchTally(total=4, concurrency=2, started_s=100.0)
    assert tally.line(now_s=100.0) == "0/4 done, 0 failed, 2 running"
    tally.finish("succeeded")
    tally.finish("failed")
    assert tally.eta_s(now_s=120.0) == 20.0
    assert tally.line(now_s=120.0) == "2/4 done, 1 failed, 2 running, ETA 0m20s"
    tally.finish("succeeded")
    assert tally.line(now_s=130.0).startswith("3/4 done, 1 failed, 1 running, ETA 0m10s")
    tally.finish("succeeded")
    assert tally.line(now_s=140.0) == "4/4 done, 1 failed, 0 running"


def summary(folder, **fields) -> None:
    folder.mkdir(exist_ok=True)
    values = {"run_dir": str(folder), "status": "completed", "config_hash": "h1",
              "buildable": True, "times_s": {"total": 2.25}, **fields}
    RunSummary(**values).save(folder / "summary.json")


def test_only_a_completed_summary_of_the_same_config_and_input_is_taken(tmp_path):
    summary(tmp_path / "p", prompt="a mug")
    assert finished_summary(tmp_path / "p", config_hash="h1", prompt="a mug") is not None
    assert finished_summary(tmp_path / "p", config_hash="h2", prompt="a mug") is None
    assert finished_summary(tmp_path / "p", config_hash="h1", prompt="a cup") is None
    summary(tmp_path / "f", prompt="a mug", status="failed")
    assert finished_summary(tmp_path / "f", config_hash="h1", prompt="a mug") is None
    assert finished_summary(tmp_path / "none", config_hash="h1", prompt="a mug") is None
    (tmp_path / "bad").mkdir()
    (tmp_path / "bad" / "summary.json").write_text("{half")
    assert finished_summary(tmp_path / "bad", config_hash="h1", prompt="a mug") is None

    design = tmp_path / "d.txt"
    design.write_text("2x4 (0,0,0)\n")
    summary(tmp_path / "d", design_file=str(design), design_sha256=file_sha256(design))
    assert finished_summary(tmp_path / "d", config_hash="h1",
                            design_sha256=file_sha256(design)) is not None
    design.write_text("2x4 (0,0,0)\n2x2 (0,0,1)\n")  # edited under the same name
    assert finished_summary(tmp_path / "d", config_hash="h1",
                            design_sha256=file_sha256(design)) is None


def test_an_item_taken_keeps_its_earlier_row(tmp_path):
    summary(tmp_path / "p", prompt="a mug")
    taken = finished_summary(tmp_path / "p", config_hash="h1", prompt="a mug")
    assert taken is not None
    earlier = {**row("p"), "run_dir": "/elsewhere/p", "seconds": 7.0, "worker": "h:9"}
    kept = row_as_it_was("p", taken, earlier)
    assert (kept["seconds"], kept["worker"], kept["run_dir"]) == (7.0, "h:9", "p")
    assert kept["buildable"] is True and kept["status"] == "succeeded"
    odd = row_as_it_was("p", taken, {"status": "succeeded", "seconds": "x", "worker": 3})
    assert (odd["seconds"], odd["worker"]) == (2.25, None)  # only values of the right type
    made = row_as_it_was("p", taken, None)  # no report, or one the batch never finished
    assert made["status"] == "succeeded" and made["seconds"] == 2.25
    assert made["retries"] == 0 and made["run_dir"] == "p"
    report = BatchReport(tmp_path, ["p"])
    report.add(row("p"))
    report.write()
    assert previous_rows(tmp_path)["p"]["worker"] == "host:1"
    (tmp_path / "batch.json").write_text("[1, 2")
    assert previous_rows(tmp_path) == {}


def test_an_attempt_after_a_lost_one_counts_as_a_retry(tmp_path):
    from p2p_core.batch_resume import ATTEMPT_FILE, begin_attempt, clear_attempts

    clear_attempts(tmp_path / "not-made-yet")
    assert begin_attempt(tmp_path, "host:1") == 0
    assert begin_attempt(tmp_path, "host:2") == 1  # the first one's worker was lost
    assert json.loads((tmp_path / ATTEMPT_FILE).read_text()) == {"attempt": 2,
                                                                 "worker": "host:2"}
    clear_attempts(tmp_path)  # a new batch run (a resume) counts from the start
    assert begin_attempt(tmp_path, "host:3") == 0
    (tmp_path / ATTEMPT_FILE).write_text("{half")
    assert begin_attempt(tmp_path, "host:4") == 0
