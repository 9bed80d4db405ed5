"""What a new user meets first: `p2p --version`, examples in `--help`, help for `run`'s
prompt, `convert --json`, files with the user's umask, and no telemetry."""

from __future__ import annotations

import json
import os
import stat
from importlib.metadata import version

from p2p_core.atomic import current_umask, write_text_atomic
from p2p_flows.cli.main import main
from p2p_flows.environment import prefect_defaults

from p2p_test_support import run_cli


def test_version_is_the_installed_distributions(capsys):
    assert main(["--version"]) == 0
    assert capsys.readouterr().out.strip() == f"p2p {version('prompt-to-product')}"


def test_help_has_examples_and_the_prompt_is_explained(capsys):
    assert main(["--help"]) == 0
    page = capsys.readouterr().out
    assert "examples:" in page and 'p2p run "a small table"' in page
    assert "130 / 143 interrupted" in page
    assert main(["run", "--help"]) == 0
    page = capsys.readouterr().out
    assert "what to build, in words" in page and "--quiet" in page and "--verbose" in page


def test_convert_json_prints_one_document(tmp_path):
    src = tmp_path / "wall.txt"
    src.write_text("2x4 (0,0,0)\n2x4 (0,0,1)\n")
    result = run_cli("convert", src, tmp_path / "wall.ldr", "--json")
    assert result.code == 0, result.stderr
    data = result.json()
    assert data["n_bricks"] == 2 and data["out"].endswith("wall.ldr")
    assert json.loads(result.stdout) == data


def test_files_are_written_with_the_users_umask(tmp_path):
    before = os.umask(0o027)
    try:
        assert current_umask() == 0o027  # and reading it left it as it was
        assert current_umask() == 0o027
        written = write_text_atomic(tmp_path / "a.json", "{}")
    finally:
        os.umask(before)
    assert stat.S_IMODE(written.stat().st_mode) == 0o640  # not mkstemp's 0600


def test_prefect_is_told_not_to_track_unless_the_user_said_otherwise(tmp_path):
    env = {"PREFECT_HOME": str(tmp_path / "home")}
    prefect_defaults(environ=env)
    assert env["DO_NOT_TRACK"] == "1" and env["PREFECT_SERVER_ANALYTICS_ENABLED"] == "false"
    mine = {"PREFECT_HOME": str(tmp_path / "home"), "DO_NOT_TRACK": "0"}
    prefect_defaults(environ=mine)
    assert mine["DO_NOT_TRACK"] == "0"
