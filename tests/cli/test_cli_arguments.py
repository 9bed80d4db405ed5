"""Bad arguments are one line, ``p2p CMD: error: ...``, and exit 2: no usage block."""

from __future__ import annotations

import pytest

from p2p_flows.cli.main import main

from p2p_test_support import REPO

PEDESTAL = str(REPO / "examples" / "faucet_pedestal.json")


@pytest.mark.parametrize(("argv", "says"), [
    (["generate", "a chair", "--heads", "100000000", "--out", "x"],
     "p2p generate: error: argument --heads: 100000000 is out of range: choose 1..64"),
    (["generate", "a chair", "--workers", "-5", "--out", "x"],
     "p2p generate: error: argument --workers: -5 is out of range: choose 1..256"),
    (["generate", "a chair", "--seed", "many", "--out", "x"],
     "p2p generate: error: argument --seed: 'many' is not a whole number"),
    (["serve", "--max-runs", "0"],
     "p2p serve: error: argument --max-runs: 0 is out of range: choose 1..64"),
    (["sequence", PEDESTAL, "--time-budget", "nan"],
     "p2p sequence: error: argument --time-budget: 'nan': must be more than 0 seconds"),
    (["stability", PEDESTAL, "--load", "0,0,0,-5"],
     "p2p stability: error: --load '0,0,0,-5': the mass must be more than 0 kg (got -5)"),
    (["stability", PEDESTAL, "--press", "0,0,-1"],
     "p2p stability: error: --press '0,0,-1': z: Input should be greater than or equal to 0"),
    (["run"], "p2p run: error: the following arguments are required: prompt"),
    (["info", PEDESTAL, "--bogus"], "p2p: error: unrecognized arguments: --bogus"),
    (["nosuch"], "p2p: error: argument COMMAND: invalid choice: 'nosuch'"),
])
def test_a_bad_argument_is_one_line_and_exit_2(argv, says, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith(says), err
    assert "usage:" not in err and not list(tmp_path.iterdir())


def test_help_still_shows_the_usage(capsys):
    assert main(["generate", "--help"]) == 0
    assert capsys.readouterr().out.startswith("usage: p2p generate")
