"""Hostile requests: every error is JSON with a 4xx, and no upload holds the event loop."""

from __future__ import annotations

import json
import threading
from pathlib import Path
from typing import Any

import pytest
from fastapi.testclient import TestClient
from fuzz_corpus import CORPUS_DIR
from web_helpers import FakePipelines, tiny_design, tree

import p2p_flows.web.app as web_app
from p2p_core.bricks import Inventory
from p2p_core.errors import InputError
from p2p_flows.web.app import create_app, wait_for_runs
from p2p_flows.web.hosts import host_allowed, host_name
from p2p_flows.web.settings import WebSettings
from p2p_flows.web.uploads import parse_upload


def _client(tmp_path: Path, **settings: Any) -> TestClient:
    app = create_app(WebSettings(runs_dir=tmp_path / "runs", **settings),
                     FakePipelines([tiny_design()]))
    return TestClient(app, base_url="http://127.0.0.1", raise_server_exceptions=False)


@pytest.fixture
def web(tmp_path: Path):  # type: ignore[no-untyped-def]
    with _client(tmp_path) as client:
        yield client
    wait_for_runs(client.app, 30)  # type: ignore[arg-type]


def _is_json_error(response: Any, status: int) -> str:
    assert response.status_code == status, response.text
    assert response.headers["content-type"].startswith("application/json")
    message = response.json()["error"]
    assert isinstance(message, str) and "\n" not in message
    return message


@pytest.mark.parametrize("host", ["evil.example", "127.0.0.1.evil.example", "a:b:c", "[::1",
                                  "localhost:80x", ""])
def test_a_host_header_not_answered_gets_a_json_400(web: TestClient, host: str) -> None:
    message = _is_json_error(web.get("/api/info", headers={"Host": host}), 400)
    assert "Host header" in message and "127.0.0.1" in message


@pytest.mark.parametrize("host", ["127.0.0.1:8000", "localhost", "LOCALHOST:1", "[::1]:8000"])
def test_loopback_host_headers_are_answered(web: TestClient, host: str) -> None:
    assert web.get("/api/info", headers={"Host": host}).status_code == 200


def test_host_patterns_match_as_starlettes_did() -> None:
    assert host_name("Example.COM:8080") == "example.com"
    assert host_name("[::1]:80") == "[::1]" and host_name("x:y") is None
    assert host_allowed("a.example.com", ["*.example.com"])
    assert not host_allowed("example.com.evil", ["*.example.com"])


def test_unknown_routes_and_methods_answer_json(web: TestClient) -> None:
    _is_json_error(web.get("/api/nothing"), 404)
    _is_json_error(web.delete("/api/runs"), 405)
    _is_json_error(web.get("/static/nothing.js"), 404)
    _is_json_error(web.post("/api/runs/20260101-000000-x/candidates/abc/plan"), 400)
    _is_json_error(web.post("/api/runs/20260101-000000-x/candidates/9" + "9" * 40 + "/plan"),
                   404)


def test_the_mpd_bomb_upload_is_refused_at_the_servers_brick_limit(web: TestClient,
                                                                    tmp_path: Path) -> None:
    before = tree(tmp_path)
    response = web.post("/api/designs", json={
        "filename": "bomb.mpd", "content": (CORPUS_DIR / "bomb.mpd").read_text()})
    message = _is_json_error(response, 400)
    assert message.startswith("upload.mpd:") and "more than 2,000 bricks" in message
    assert tree(tmp_path) == before


@pytest.mark.parametrize("body, where", [
    ({"filename": "a.json", "content": '{"bricks": [], "source": "\\ud800"}'},
     "upload.json:1: a string holds a lone surrogate"),
    ({"filename": "a.txt", "content": "2x2 (0,0,0)\n# \ud800\n"}, "malformed request"),
    ({"filename": "a\ud800.txt", "content": "2x2 (0,0,0)\n"}, "malformed request"),
    ({"prompt": "a chair \udfff"}, "malformed request"),
])
def test_lone_surrogates_anywhere_in_a_request_are_a_json_400(web: TestClient,
                                                               body: dict[str, str],
                                                               where: str) -> None:
    path = "/api/runs" if "prompt" in body else "/api/designs"
    raw = json.dumps(body).encode("ascii")  # the surrogates as JSON escapes, as a page sends
    response = web.post(path, content=raw, headers={"Content-Type": "application/json"})
    message = _is_json_error(response, 400)
    assert where in message


def test_parse_upload_refuses_text_that_cannot_be_written() -> None:
    with pytest.raises(InputError, match=r"^upload\.txt: not text \(a lone surrogate at "
                                         r"character 14\)$"):
        parse_upload("a.txt", "2x2 (0,0,0)\n# \ud800\n", limit=1000, max_bricks=10,
                     inventory=Inventory(), world=None)


def test_an_upload_being_parsed_does_not_hold_the_event_loop(
        monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    entered, release = threading.Event(), threading.Event()

    def slow_parse(*args: Any, **kwargs: Any) -> Any:
        entered.set()
        release.wait(20)
        raise InputError("upload: refused after a long parse")

    monkeypatch.setattr(web_app, "parse_upload", slow_parse)
    answers: list[Any] = []
    with _client(tmp_path) as client:
        upload = threading.Thread(target=lambda: answers.append(client.post(
            "/api/designs", json={"filename": "a.txt", "content": "2x2 (0,0,0)\n"})))
        upload.start()
        assert entered.wait(20)
        info = client.get("/api/info")  # answered while the upload is still being parsed
        still_parsing = not answers
        release.set()
        upload.join(20)
    assert info.status_code == 200 and still_parsing
    assert _is_json_error(answers[0], 400) == "upload: refused after a long parse"


def test_an_upload_over_the_time_bound_is_a_json_400(monkeypatch: pytest.MonkeyPatch,
                                                      tmp_path: Path) -> None:
    release = threading.Event()

    def stuck_parse(*args: Any, **kwargs: Any) -> Any:
        release.wait(20)
        raise InputError("never answered")

    monkeypatch.setattr(web_app, "parse_upload", stuck_parse)
    with _client(tmp_path, upload_parse_timeout_s=0.2) as client:
        response = client.post("/api/designs", json={"filename": "a.txt",
                                                      "content": "2x2 (0,0,0)\n"})
        release.set()
    message = _is_json_error(response, 400)
    assert message.startswith("upload: reading the design took over 0.2 s")
    assert not any((tmp_path / "runs").iterdir())


def test_a_bug_is_a_json_500_without_a_traceback(monkeypatch: pytest.MonkeyPatch,
                                                 tmp_path: Path) -> None:
    with _client(tmp_path) as client:
        def broken(name: str | None) -> Any:
            raise RuntimeError("secret detail")

        monkeypatch.setattr(client.app.state.server.presets, "load", broken)  # type: ignore[attr-defined]
        message = _is_json_error(client.post("/api/runs", json={"prompt": "a chair"}), 500)
    assert message == "internal error: RuntimeError (see the server log)"
