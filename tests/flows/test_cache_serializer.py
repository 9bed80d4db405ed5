"""The stage cache's JSON serializer and record vetting, without a flow run (milliseconds)."""

from __future__ import annotations

import base64
import json
from pathlib import Path

import cloudpickle
import pytest

from p2p_core.artifacts import Candidate
from p2p_core.errors import CacheEntryError
from p2p_core.formats import load_design
from p2p_flows.cache_index import vet_record
from p2p_flows.cache_serializer import ArtifactJSONSerializer

from p2p_test_support import REPO

KEY = "ab" * 32


@pytest.fixture
def candidate() -> Candidate:
    design = load_design(REPO / "examples" / "tiny.txt").design
    return Candidate(prompt="a tiny thing", design=design, generator="procedural", seed=3)


def test_every_result_kind_comes_back_equal(candidate: Candidate) -> None:
    serializer = ArtifactJSONSerializer()
    for value in (candidate, candidate.design, b"\x89PNG\x00", None, [candidate, b"x"],
                  (candidate, None)):
        blob = serializer.dumps(value)
        json.loads(blob)  # plain JSON on disk
        assert serializer.loads(blob) == value


def test_what_is_not_an_artifact_is_refused_on_write(candidate: Candidate) -> None:
    for value in (Path("/etc"), {"status": "completed"}, [candidate.model_dump()]):
        with pytest.raises(TypeError):
            ArtifactJSONSerializer().dumps(value)


@pytest.mark.parametrize("result", [
    {"type": "PurePosixPath", "value": "/etc"},           # a class off the allow-list
    {"__class__": "pathlib.PurePosixPath", "data": "/"},  # what Prefect's json would build
    {"type": "Candidate", "value": {"kind": "Candidate"}},
    {"type": "bytes", "value": "not base64!"},
    {"type": "json", "value": {"__class__": "pathlib.PurePosixPath", "data": "/"}},
])
def test_a_tampered_entry_is_an_error_not_an_object(result: dict[str, object]) -> None:
    blob = json.dumps({"p2p_cache": 1, "result": result}).encode()
    with pytest.raises(CacheEntryError):
        ArtifactJSONSerializer().loads(blob)


def _record(results: Path, **changes: object) -> bytes:
    record = {"storage_key": str(results / KEY), "expiration": None,
              "serializer": {"type": "p2p-artifact-json"}, "prefect_version": "3",
              "storage_block_id": None, **changes}
    return json.dumps(record).encode()


def test_a_record_is_vetted_with_its_result(tmp_path: Path, candidate: Candidate) -> None:
    (tmp_path / KEY).write_bytes(ArtifactJSONSerializer().dumps(candidate))
    vet_record(KEY, _record(tmp_path), tmp_path)  # the record Prefect writes: accepted
    bad = [
        _record(tmp_path, serializer={"type": "pickle", "picklelib": "cloudpickle"}),
        _record(tmp_path, serializer={"type": "json"}),
        _record(tmp_path, storage_key=str(tmp_path / "elsewhere")),
        _record(tmp_path, storage_block_id="00000000-0000-0000-0000-000000000000"),
        base64.encodebytes(cloudpickle.dumps(candidate)),
    ]
    for content in bad:
        with pytest.raises(CacheEntryError):
            vet_record(KEY, content, tmp_path)
    # a record that is fine but whose result is a symlink (to /dev/zero: an endless read)
    (tmp_path / KEY).unlink()
    (tmp_path / KEY).symlink_to("/dev/zero")
    with pytest.raises(CacheEntryError):
        vet_record(KEY, _record(tmp_path), tmp_path)


def test_an_entry_rewritten_after_its_vetting_is_vetted_again(
    tmp_path: Path, candidate: Candidate
) -> None:
    from prefect.settings import PREFECT_RESULTS_LOCAL_STORAGE_PATH, temporary_settings

    from p2p_flows.cache_index import VettedCacheIndex

    results = tmp_path.resolve()
    with temporary_settings({PREFECT_RESULTS_LOCAL_STORAGE_PATH: results}):
        index = VettedCacheIndex()
        (results / KEY).write_bytes(ArtifactJSONSerializer().dumps(candidate))
        index.write_path(KEY, _record(results))
        assert index.read_path(KEY) == index.read_path(KEY) == _record(results)
        (results / KEY).write_bytes(b'{"p2p_cache": 1, "result": {"type": "Candidate"}}')
        with pytest.raises(CacheEntryError):
            index.read_path(KEY)
        with pytest.raises(ValueError):  # no such entry: a plain miss
            index.read_path("cd" * 32)
