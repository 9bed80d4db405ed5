"""The web API's limits and routes, with TestClient and a fake pipeline (no Prefect)."""

from __future__ import annotations

import hashlib
import json
import threading
from pathlib import Path

import pytest
from fastapi.testclient import TestClient
from web_helpers import TINY, FakePipelines, tiny_design, tree

from p2p_flows.web.app import create_app, wait_for_runs
from p2p_flows.web.settings import WebSettings

PASSWD = Path("/etc/passwd")


def _digest(path: Path) -> str | None:
    return hashlib.sha256(path.read_bytes()).hexdigest() if path.is_file() else None


@pytest.fixture
def web(tmp_path: Path):  # type: ignore[no-untyped-def]
    configs = tmp_path / "configs"
    configs.mkdir()
    (configs / "fast.yaml").write_text("run: {heads: 2}\n")
    settings = WebSettings(runs_dir=tmp_path / "runs", configs_dir=configs, max_prompt_chars=80,
                           max_upload_bytes=4000, max_active_runs=1)
    pipelines = FakePipelines([tiny_design(), tiny_design().with_bricks(
        tiny_design().bricks[:2])])
    app = create_app(settings, pipelines)
    with TestClient(app, base_url="http://127.0.0.1") as client:
        client.app_ = app  # type: ignore[attr-defined]
        client.pipelines_ = pipelines  # type: ignore[attr-defined]
        yield client
    wait_for_runs(app, 30)


def _post(client: TestClient, path: str, body: object) -> tuple[int, dict]:  # type: ignore[type-arg]
    response = client.post(path, json=body)
    return response.status_code, response.json()


def _finish(client: TestClient) -> None:
    wait_for_runs(client.app_, 60)  # type: ignore[attr-defined]


def test_an_oversized_prompt_is_refused_and_nothing_is_written(web: TestClient,
                                                               tmp_path: Path) -> None:
    before = tree(tmp_path)
    status, body = _post(web, "/api/runs", {"prompt": "a chair " * 20})
    assert status == 400
    assert body["error"] == "the prompt has 159 characters, over the limit of 80"
    assert tree(tmp_path) == before and not any((tmp_path / "runs").iterdir())
    assert web.pipelines_.calls == []  # type: ignore[attr-defined]


@pytest.mark.parametrize("filename, content, message", [
    ("chair.ldr", "1 16 0 0 0 1 0 0 0 1 0 0 0 1 3001.dat\n1 16 0 0 x\n", "upload.ldr:2"),
    ("chair.txt", "2x4 (0,0,0)\n2x4 (0,0,0)\n", "upload.txt"),
    ("chair.json", '{"bricks": [{"h": 2}]}', "upload.json"),
    ("chair.txt", "   \n", "empty file"),
    ("chair.ldr", "0 just a comment\n", "no bricks"),
])
def test_a_malformed_upload_gets_a_clear_error_and_nothing_is_written(
    web: TestClient, tmp_path: Path, filename: str, content: str, message: str
) -> None:
    before = tree(tmp_path)
    status, body = _post(web, "/api/designs", {"filename": filename, "content": content})
    assert status == 400 and message in body["error"], body
    assert "\n" not in body["error"]
    assert tree(tmp_path) == before


def test_an_upload_named_like_a_path_is_never_used_as_a_path(web: TestClient,
                                                              tmp_path: Path) -> None:
    passwd = _digest(PASSWD)
    before = tree(tmp_path)
    status, body = _post(web, "/api/designs", {"filename": "../../etc/passwd",
                                               "content": "root:x:0:0:root:/root:/bin/bash\n"})
    assert status == 400 and "unsupported file type (no extension)" in body["error"]
    assert tree(tmp_path) == before and _digest(PASSWD) == passwd

    # with a design extension it is parsed as a design, and saved under the server's name
    status, body = _post(web, "/api/designs", {"filename": "../../etc/passwd.txt",
                                               "content": TINY.read_text()})
    assert status == 202
    _finish(web)
    run_dir = tmp_path / "runs" / body["run_id"]
    after = tree(tmp_path)
    new = set(after) - set(before)
    assert new and all(name.startswith(f"runs/{body['run_id']}/") for name in new)
    assert not any("passwd" in name for name in after)
    assert (run_dir / "input.json").is_file() and _digest(PASSWD) == passwd


def test_bodies_over_the_cap_and_bodies_that_are_not_json(web: TestClient,
                                                           tmp_path: Path) -> None:
    status, body = _post(web, "/api/designs", {"filename": "big.txt",
                                               "content": "2x4 (0,0,0)\n" * 20_000})
    assert status == 413 and "over the limit" in body["error"]
    response = web.post("/api/runs", content=b"prompt=a+chair",
                        headers={"Content-Type": "application/x-www-form-urlencoded"})
    assert response.status_code == 415 and "JSON" in response.json()["error"]
    response = web.post("/api/runs", content=b"{not json",
                        headers={"Content-Type": "application/json"})
    assert response.status_code == 400 and "malformed request" in response.json()["error"]
    status, body = _post(web, "/api/runs", {"prompt": "a chair", "preset": "../default"})
    assert status == 400 and "unknown preset" in body["error"] and "fast" in body["error"]
    assert not any((tmp_path / "runs").iterdir())


def response_id(client: TestClient) -> str:
    return str(client.get("/api/runs").json()["runs"][0]["run_id"])


def test_a_full_server_answers_busy_and_writes_nothing(tmp_path: Path) -> None:
    hold = threading.Event()
    pipelines = FakePipelines([tiny_design()], hold=hold)
    app = create_app(WebSettings(runs_dir=tmp_path / "runs", max_active_runs=1), pipelines)
    with TestClient(app, base_url="http://127.0.0.1") as client:
        assert client.post("/api/runs", json={"prompt": "a bed"}).status_code == 202
        assert pipelines.started.wait(30)
        before = tree(tmp_path)
        response = client.post("/api/runs", json={"prompt": "a mug"})
        assert response.status_code == 429 and response.headers["Retry-After"]
        assert response.json()["error"].startswith("busy: 1 run in progress")
        assert tree(tmp_path) == before
        assert client.get("/api/info").json()["active_runs"] == 1
        assert app.state.server.jobs.running() == [response_id(client)]
        hold.set()
        wait_for_runs(app, 60)
        assert client.post("/api/runs", json={"prompt": "a mug"}).status_code == 202
        wait_for_runs(app, 60)


@pytest.mark.parametrize("path", [
    "/api/runs/..%2F..%2Fetc",
    "/api/runs/20260101-000000-nothing",
    "/api/runs/20260101-000000-nothing/files/summary.json",
    "/api/runs/%2Fetc%2Fpasswd/files/design.txt",
])
def test_unknown_or_hostile_run_ids_are_404(web: TestClient, path: str) -> None:
    response = web.get(path)
    assert response.status_code == 404 and "error" in response.json()


def test_a_prompt_run_shows_candidates_and_another_one_can_be_planned(web: TestClient) -> None:
    status, body = _post(web, "/api/runs", {"prompt": "a small table", "preset": "fast"})
    assert status == 202
    _finish(web)
    view = web.get(f"/api/runs/{body['run_id']}").json()
    assert view["state"] == "completed", view["error"]
    assert [c["chosen"] for c in view["candidates"]] == [True, False]
    assert view["candidates"][0]["image"] is None  # the fake draws no pictures
    assert {p["stage"]: p["state"] for p in view["progress"]}["generate"] == "done"
    names = {d["name"] for d in view["downloads"]}
    assert {"design.ldr", "design.txt", "design.json", "instructions.pdf",
            "bricklink.xml", "design-steps.ldr"} <= names
    plan = view["plan"]
    assert plan["viewer"] and len(plan["steps"]) == 3
    assert plan["gantt"] is None and plan["gantt_note"].startswith("not available")
    assert plan["video"] is None and plan["video_note"].startswith("not available")

    status, missing = _post(web, f"/api/runs/{body['run_id']}/candidates/7/plan", {})
    assert status == 404 and "no candidate 7" in missing["error"]
    status, chosen = _post(web, f"/api/runs/{body['run_id']}/candidates/1/plan", {})
    assert status == 202
    _finish(web)
    other = web.get(f"/api/runs/{chosen['run_id']}").json()
    assert other["kind"] == "candidate" and other["state"] == "completed", other["error"]
    assert other["parent"] == {"run_id": body["run_id"], "candidate": 1}
    assert len(other["plan"]["steps"]) == 2  # candidate 1 has two bricks
    runs = web.get("/api/runs").json()["runs"]
    assert [r["run_id"] for r in runs][:2] == sorted([body["run_id"], chosen["run_id"]],
                                                     reverse=True)


def test_downloads_are_attachments_of_the_right_type(web: TestClient) -> None:
    status, body = _post(web, "/api/designs", {"filename": "tiny.txt",
                                               "content": TINY.read_text()})
    assert status == 202
    _finish(web)
    base = f"/api/runs/{body['run_id']}/files"
    pdf = web.get(f"{base}/instructions.pdf?download=1")
    assert pdf.status_code == 200 and pdf.content.startswith(b"%PDF")
    assert pdf.headers["content-type"] == "application/pdf"
    assert "attachment" in pdf.headers["content-disposition"]
    xml = web.get(f"{base}/bricklink.xml")
    assert xml.status_code == 200 and b"<INVENTORY>" in xml.content
    viewer = web.get(f"{base}/viewer.html")
    assert viewer.status_code == 200 and "script-src 'unsafe-inline'" in \
        viewer.headers["content-security-policy"]
    assert web.get(f"{base}/..%2Fsummary.json").status_code == 404
    assert web.get(f"{base}/web.json").status_code == 404  # only files the table names


def test_the_page_and_its_headers(web: TestClient) -> None:
    page = web.get("/")
    assert page.status_code == 200 and 'id="prompt-form"' in page.text
    assert "http://" not in page.text and "https://" not in page.text
    assert "script-src 'self'" in page.headers["content-security-policy"]
    assert web.get("/static/app.js").status_code == 200
    info = web.get("/api/info").json()
    assert info["presets"] == ["fast"] and info["max_prompt_chars"] == 80


def test_requests_for_another_host_name_are_refused(web: TestClient) -> None:
    """A page of another site that resolves its name to 127.0.0.1 (DNS rebinding)."""
    response = web.get("/api/info", headers={"Host": "evil.example"})
    assert response.status_code == 400


def test_the_record_holds_the_effective_config(web: TestClient, tmp_path: Path) -> None:
    status, body = _post(web, "/api/runs", {"prompt": "a mug", "preset": "fast"})
    assert status == 202
    _finish(web)
    record = json.loads((tmp_path / "runs" / body["run_id"] / "web.json").read_text())
    assert record["kind"] == "prompt" and record["preset"] == "fast"
    assert record["config"]["run"]["heads"] == 2 and record["state"] == "completed"


def test_runs_a_stopped_server_left_going_are_marked_interrupted(tmp_path: Path) -> None:
    from p2p_flows.web.records import WebRun, load_record, save_record

    run_dir = tmp_path / "runs" / "20260101-000000-a-chair"
    run_dir.mkdir(parents=True)
    save_record(run_dir, WebRun(kind="prompt", state="running", prompt="a chair"))
    app = create_app(WebSettings(runs_dir=tmp_path / "runs"), FakePipelines([tiny_design()]))
    record = load_record(run_dir)
    assert record is not None and record.state == "failed"
    assert record.error is not None and record.error.startswith("interrupted")
    with TestClient(app, base_url="http://127.0.0.1") as client:
        view = client.get("/api/runs/20260101-000000-a-chair").json()
    assert view["state"] == "failed" and "interrupted" in view["error"]


def test_stopping_the_server_marks_its_unfinished_runs_interrupted(tmp_path: Path) -> None:
    from p2p_flows.web.records import load_record

    hold = threading.Event()
    pipelines = FakePipelines([tiny_design()], hold=hold)
    app = create_app(WebSettings(runs_dir=tmp_path / "runs"), pipelines)
    with TestClient(app, base_url="http://127.0.0.1") as client:
        run_id = client.post("/api/runs", json={"prompt": "a bed"}).json()["run_id"]
        assert pipelines.started.wait(30)
    record = load_record(tmp_path / "runs" / run_id)  # the lifespan ended with the client
    assert record is not None and record.state == "failed" and "interrupted" in str(record.error)
    hold.set()
    wait_for_runs(app, 60)
