"""``p2p stability``: the keys scripts depend on, loads from the command line, bad input."""

from __future__ import annotations

import json
from dataclasses import dataclass

import pytest

from p2p_flows.cli.main import main

from p2p_test_support import run_cli, structure_path


@dataclass
class Result:
    code: int
    stdout: str
    stderr: str

    def json(self):
        return json.loads(self.stdout)


@pytest.fixture
def p2p(capsys):
    """The CLI in this process (fast); the subprocess test below covers the real entry."""

    def call(*args):
        code = main([str(a) for a in args])
        out = capsys.readouterr()
        return Result(code, out.out, out.err)

    return call

KEYS = {"stable", "scores", "failing", "solver", "solve_time_s", "worst_brick", "status",
        "failures"}


def test_the_installed_command_prints_exactly_one_json_document():
    result = run_cli("stability", structure_path("apexmr_cliff"), "--json", "--solver", "highs")
    assert result.code == 0, result.stderr
    assert json.loads(result.stdout).keys() >= KEYS


@pytest.mark.parametrize("solver", ["piqp", "highs", "connectivity"])
def test_json_has_the_documented_keys(p2p, solver):
    result = p2p("stability", structure_path("apexmr_cliff"), "--json", "--solver", solver)
    assert result.code == 0, result.stderr
    data = json.loads(result.stdout)  # exactly one JSON document
    assert data.keys() >= KEYS
    assert data["solver"] == solver and data["stable"] is True
    assert len(data["scores"]) == 12


def test_an_unstable_design_prints_its_failure_and_exits_zero(p2p):
    result = p2p("stability", structure_path("stablelego_stair_20"), "--json")
    data = result.json()
    assert result.code == 0
    assert data["stable"] is False and data["failing"] == [1]
    assert data["failures"][0]["reason"] == "clutch_over_capacity"
    human = p2p("stability", structure_path("stablelego_stair_20"))
    assert "UNSTABLE" in human.stdout and "clutch over capacity" in human.stdout


def test_a_heavy_load_from_the_command_line_breaks_a_cantilever(p2p, tmp_path):
    path = tmp_path / "cantilever.txt"
    path.write_text("2x4 (0,0,0)\n2x4 (0,0,1)\n2x4 (0,2,2)\n")
    assert p2p("stability", path, "--json").json()["stable"] is True
    loaded = p2p("stability", path, "--json", "--load", "0,5,3,0.5,2x1").json()
    assert loaded["stable"] is False and 2 in loaded["failing"]
    assert len(loaded["scores"]) == 3
    held = p2p("stability", path, "--json", "--load", "0,5,3,0.5,2x1",
                   "--support", "0,5,2").json()
    assert held["stable"] is True
    pressed = p2p("stability", path, "--json", "--press", "0,4,3").json()
    assert pressed["stable"] is False


@pytest.mark.parametrize("args,message", [
    (("--load", "1,2,3"), "expected 4"),
    (("--load", "1,2,x,0.1"), "not a whole number"),
    (("--load", "1,2,3,-1"), "--load"),
    (("--load", "1,2,3,0.1,2y2"), "footprint"),
    (("--support", "1,2,0"), "layer 1"),
    (("--solver", "gurobi"), "installed: connectivity, highs, lp, piqp"),
])
def test_bad_arguments_exit_2_with_one_line(p2p, args, message):
    result = p2p("stability", structure_path("apexmr_cliff"), *args)
    assert result.code == 2
    assert message in result.stderr and result.stderr.count("\n") == 1
    assert result.stdout == ""


def test_an_invalid_design_gets_the_core_error(p2p):
    result = p2p("stability", structure_path("nelegolizer_simple_mountain_OVERLAP"))
    assert result.code == 2 and "overlap" in result.stderr
