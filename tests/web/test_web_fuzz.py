"""Fuzzing the web API: the committed corpus and mutated designs as uploads, hostile paths,
methods and bodies on every route. The contract: a success, or JSON ``{"error": one line}``
with a 4xx status; never a 500, never plain text."""

from __future__ import annotations

import json
from typing import Any
from urllib.parse import quote

import pytest
from fastapi.testclient import TestClient
from fuzz_corpus import CORPUS, CORPUS_DIR
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from web_helpers import FakePipelines, tiny_design

from p2p_core.formats import serialize_design
from p2p_flows.web.app import create_app, wait_for_runs
from p2p_flows.web.settings import WebSettings

from strategies import non_overlapping_designs

FUZZ = settings(max_examples=40, deadline=None,
                suppress_health_check=[HealthCheck.function_scoped_fixture,
                                       HealthCheck.too_slow])


@pytest.fixture(scope="module")
def web(tmp_path_factory: pytest.TempPathFactory):  # type: ignore[no-untyped-def]
    root = tmp_path_factory.mktemp("fuzzweb")
    app = create_app(WebSettings(runs_dir=root / "runs", max_active_runs=64),
                     FakePipelines([tiny_design()]))
    with TestClient(app, base_url="http://127.0.0.1", raise_server_exceptions=False) as client:
        yield client
    wait_for_runs(app, 60)


def assert_answer(response: Any) -> None:
    """A success, or a JSON error in one line with a 4xx."""
    assert response.status_code < 500, response.text
    if response.status_code >= 400:
        assert response.headers["content-type"].startswith("application/json"), response.text
        message = response.json()["error"]
        assert isinstance(message, str) and message and "\n" not in message


@pytest.mark.parametrize("name", sorted(CORPUS))
def test_every_corpus_file_uploaded_is_a_json_400(web: TestClient, name: str) -> None:
    response = web.post("/api/designs", json={
        "filename": name, "content": (CORPUS_DIR / name).read_text(encoding="utf-8")})
    assert_answer(response)
    assert response.status_code == 400 and "upload" in response.json()["error"]


SUFFIXES = (".txt", ".ldr", ".mpd", ".json")
HOSTILE = ("-1", "1e20", "1e400", "NaN", "9" * 80, "[" * 100, '"\\ud800"', "\x00", "\ufffe",
           "0 FILE a.ldr\n1 16 0 0 0 1 0 0 0 1 0 0 0 1 a.ldr\n", "{}", "-2400000")


@st.composite
def mutated_uploads(draw: st.DrawFn) -> dict[str, str]:
    design = draw(non_overlapping_designs(max_bricks=6, max_xy=8, max_z=4))
    suffix = draw(st.sampled_from(SUFFIXES))
    text = serialize_design(design, suffix)
    for _ in range(draw(st.integers(0, 4))):
        at = draw(st.integers(0, len(text)))
        piece = draw(st.one_of(st.sampled_from(HOSTILE), st.text(max_size=6)))
        cut = draw(st.integers(0, 8))
        text = text[:at] + piece + text[at + cut:]
    return {"filename": "design" + suffix, "content": text}


@given(body=mutated_uploads())
@FUZZ
def test_mutated_uploads_get_202_or_a_json_4xx(web: TestClient, body: dict[str, str]) -> None:
    raw = json.dumps(body).encode("ascii")  # lone surrogates travel as escapes
    response = web.post("/api/designs", content=raw,
                        headers={"Content-Type": "application/json"})
    assert_answer(response)
    assert response.status_code in (202, 400, 413, 429), response.text


SEGMENTS = st.one_of(st.sampled_from(["..", "%2e%2e", "20260101-000000-x", "0", "-1",
                                      "9" * 30, "summary.json", "%00", "a" * 300]),
                     st.text(min_size=1, max_size=20))


@given(method=st.sampled_from(["GET", "POST", "PUT", "DELETE", "PATCH"]),
       route=st.sampled_from(["/api/runs/{a}", "/api/runs/{a}/files/{b}",
                              "/api/runs/{a}/candidates/{b}/plan", "/api/{a}", "/{a}",
                              "/static/{a}", "/api/runs", "/api/designs", "/api/info"]),
       a=SEGMENTS, b=SEGMENTS,
       body=st.one_of(st.none(), st.binary(max_size=40),
                      st.sampled_from([b"{}", b"[]", b'{"prompt": 5}', b"[" * 5000,
                                       b'{"filename": "a.ldr", "content": 1}'])))
@FUZZ
def test_any_route_method_and_body_gets_an_answer_or_a_json_4xx(
        web: TestClient, method: str, route: str, a: str, b: str, body: bytes | None) -> None:
    path = route.format(a=quote(a, safe="%."), b=quote(b, safe="%."))
    headers = {"Content-Type": "application/json"} if body is not None else {}
    assert_answer(web.request(method, path, content=body, headers=headers))


@given(host=st.text(max_size=30).filter(lambda h: h.isascii() and "\r" not in h
                                        and "\n" not in h))
@FUZZ
def test_any_host_header_gets_an_answer_or_a_json_400(web: TestClient, host: str) -> None:
    response = web.get("/api/info", headers={"Host": host})
    assert_answer(response)
    assert response.status_code in (200, 400)


def test_the_guards_pass_what_is_fine(web: TestClient) -> None:
    """The page and the info answer are no errors: the checks above refuse only the bad."""
    assert web.get("/").status_code == 200
    assert web.get("/api/info").json()["max_active_runs"] == 64
