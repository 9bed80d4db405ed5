"""Output paths that cannot be written are refused before any work: one line naming the path."""

from __future__ import annotations

import json

import pytest

from p2p_flows.cli.main import main

from p2p_test_support import REPO

TINY = str(REPO / "examples" / "tiny.txt")


@pytest.mark.parametrize(("argv", "says"), [
    (["run", "a chair", "--out", "{file}"], "p2p run: error: --out {file}: exists and is not"),
    (["run", "a chair", "--run-dir", "{file}"], "--run-dir {file}: exists and is not a folder"),
    (["run", "a chair", "--out", "{file}/sub"], "--out {file}/sub: {file} is a file, not a"),
    (["run", "a chair", "--out", "/proc/p2p-runs"], "--out /proc/p2p-runs: cannot write in /proc"),
    (["batch", "{job}", "--out", "{file}"], "p2p batch: error: --out {file}: exists and is not"),
    (["generate", "a chair", "--out", "{file}"], "p2p generate: error: --out {file}: exists"),
    (["plan", TINY, "--out", "{file}"], "p2p plan: error: --out {file}: exists and is not"),
    (["convert", TINY, "/proc/p2p.ldr"], "p2p convert: error: /proc/p2p.ldr: cannot write"),
    (["convert", TINY, "/dev/null"], "p2p convert: error: /dev/null: exists and is not a regul"),
    (["sequence", TINY, "--out", "{tmp}"], "p2p sequence: error: --out {tmp}: is a folder"),
    (["eval", "{eval}", "--out", "{file}"], "p2p eval: error: --out {file}: exists and is not"),
])
def test_an_output_path_that_cannot_be_written_is_refused_first(argv, says, tmp_path, capsys):
    names = {"file": str(tmp_path / "afile"), "tmp": str(tmp_path),
             "job": str(tmp_path / "job.yaml"), "eval": str(tmp_path / "eval.yaml")}
    (tmp_path / "afile").write_text("not a folder\n")
    (tmp_path / "job.yaml").write_text(json.dumps({"items": [{"prompt": "a mug"}]}))
    (tmp_path / "eval.yaml").write_text(json.dumps(
        {"prompts": ["a mug"], "generators": [{"label": "a", "generator": {"name": "mesh"}}]}))
    before = sorted(tmp_path.iterdir())
    assert main([a.format(**names) for a in argv]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("p2p ") and says.format(**names) in err, err
    assert sorted(tmp_path.iterdir()) == before  # nothing made, no Prefect cache
