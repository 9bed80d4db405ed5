"""A design the repairer edited is never shown as if it were the one uploaded: the page
says what was changed, lists each edit, and offers the repaired design beside the original."""

from __future__ import annotations

import json
import urllib.request
from pathlib import Path
from typing import Any

import pytest
from browser_helpers import MISSING, chromium, live_server, wait_until
from fastapi.testclient import TestClient
from web_helpers import TINY, FakePipelines, tiny_design

from p2p_core.artifacts import RepairReport, RunSummary
from p2p_core.artifacts.repair import RepairEdit
from p2p_core.bricks import Brick
from p2p_core.config import P2PConfig
from p2p_core.formats import load_design
from p2p_core.runs import RunFolder
from p2p_flows.web.app import create_app, wait_for_runs
from p2p_flows.web.settings import WebSettings

PROP = Brick(h=1, w=1, x=3, y=7, z=0)  # under the 2x4 at layer 1 (examples/tiny.txt)


class RepairingPipelines(FakePipelines):
    """Writes a design run as the chain does after a repair: the original as ``best``, the
    edited design as ``repaired``, the report, ``repaired: true``."""

    def design(self, design_file: Path, config: P2PConfig, run_dir: Path) -> None:
        self.calls.append(("design", str(design_file)))
        folder = RunFolder(run_dir)
        original = load_design(design_file).design
        repaired = original.with_bricks([*original.bricks, PROP])
        folder.design("best", original, "best")
        folder.design("repaired", repaired, "repaired")
        edit = RepairEdit(kind="prop", targets=(1,), bricks_removed=0, bricks_added=1,
                          voxels_added=1, voxels_removed=0, note="props under bricks 1")
        report = RepairReport(buildable=True, repaired=True, design=repaired, edits=(edit,),
                              original_bricks=len(original.bricks), bricks_changed=1,
                              share_changed=1 / 3, voxels_added=1, repairer="retile")
        folder.artifact("repair", report, "repair.json")
        RunSummary(run_dir=str(run_dir), design_file=str(design_file), status="completed",
                   best=0, repaired=True, files=folder.files).save(run_dir / "summary.json")


def _app(tmp_path: Path) -> Any:
    settings = WebSettings(runs_dir=tmp_path / "runs", configs_dir=tmp_path)
    return create_app(settings, RepairingPipelines([tiny_design()]))


def test_the_view_lists_the_edits_and_offers_the_repaired_design(tmp_path: Path) -> None:
    app = _app(tmp_path)
    with TestClient(app, base_url="http://127.0.0.1") as web:
        body = web.post("/api/designs", json={"filename": "tiny.txt",
                                              "content": TINY.read_text()}).json()
        wait_for_runs(app, 60)
        view = web.get(f"/api/runs/{body['run_id']}").json()
        repair = view["repair"]
        assert repair["repaired"] and repair["bricks_changed"] == 1
        assert [e["kind"] for e in repair["edits"]] == ["prop"]
        names = [d["name"] for d in view["downloads"]]
        assert {"design.json", "repaired.json"} <= set(names)
        fixed = web.get(f"/api/runs/{body['run_id']}/files/repaired.json").json()
        original = web.get(f"/api/runs/{body['run_id']}/files/design.json").json()
        assert len(fixed["bricks"]) == len(original["bricks"]) + 1


def test_a_run_with_no_repair_shows_none(tmp_path: Path) -> None:
    settings = WebSettings(runs_dir=tmp_path / "runs", configs_dir=tmp_path)
    app = create_app(settings, FakePipelines([tiny_design()]))
    with TestClient(app, base_url="http://127.0.0.1") as web:
        body = web.post("/api/designs", json={"filename": "tiny.txt",
                                              "content": TINY.read_text()}).json()
        wait_for_runs(app, 60)
        view = web.get(f"/api/runs/{body['run_id']}").json()
        assert view["repair"] is None
        assert "repaired.json" not in {d["name"] for d in view["downloads"]}


@pytest.mark.skipif(MISSING is not None, reason=MISSING or "")
def test_the_page_says_the_design_was_edited(tmp_path: Path,
                                             monkeypatch: pytest.MonkeyPatch) -> None:
    from selenium.webdriver.common.by import By

    monkeypatch.setenv("SE_OFFLINE", "true")
    app = _app(tmp_path)
    with live_server(app) as url, chromium(tmp_path) as driver:
        request = urllib.request.Request(
            f"{url}/api/designs", method="POST", headers={"Content-Type": "application/json"},
            data=json.dumps({"filename": "tiny.txt", "content": TINY.read_text()}).encode())
        with urllib.request.urlopen(request) as response:
            run_id = json.load(response)["run_id"]
        wait_for_runs(app, 60)
        driver.get(f"{url}/#/run/{run_id}")
        wait_until(driver, 30, lambda d: d.find_element(By.ID, "repair").is_displayed())
        text = driver.find_element(By.ID, "repair-summary").text
        assert "edited" in text and "1 bricks changed" in text
        edits = driver.find_elements(By.CSS_SELECTOR, "#repair-edits li")
        assert [e.get_attribute("data-kind") for e in edits] == ["prop"]
        labels = [a.text for a in driver.find_elements(By.CSS_SELECTOR, "#downloads a")]
        assert any("Repaired design" in label for label in labels)
