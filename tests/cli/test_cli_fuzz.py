"""Fuzzing the commands that read a design: the committed corpus of hostile files, special
files, and Hypothesis mutations of good designs in every format.

The contract (DESIGN.md, command line): exit 0, or exit 2 with exactly one line on stderr,
no traceback and nothing on stdout; never a hang. Each run is in this process (the CLI's
``main``) in a worker thread that must finish within :data:`HANG_S`: a guard against a hang,
not a timing assertion (a refusal takes milliseconds).
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

import pytest
from fuzz_corpus import CORPUS, CORPUS_DIR, chain_mpd, deep_json
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from p2p_core.formats import serialize_design

from p2p_test_support import main_within
from strategies import non_overlapping_designs

HANG_S = 20.0


def run_guarded(capsys: pytest.CaptureFixture[str], *args: str | Path) -> tuple[int, str, str]:
    """``p2p ARGS`` in this process; fails the test if it has not returned in HANG_S."""
    code = main_within(args, HANG_S)
    out = capsys.readouterr()
    return code, out.out, out.err


def assert_contract(code: int, stdout: str, stderr: str, command: str) -> None:
    assert code in (0, 2), (code, stderr)
    assert "Traceback" not in stderr, stderr
    if code == 2:
        assert stderr.count("\n") == 1 and stderr.endswith("\n"), stderr
        assert stderr.startswith(f"p2p {command}: error: "), stderr
        assert "internal error" not in stderr and stdout == "", (stdout, stderr)


def command_lines(design: Path, out: Path) -> dict[str, list[str | Path]]:
    """Every command that reads a design file, with the arguments it needs."""
    return {
        "info": ["info", design, "--json"],
        "convert": ["convert", design, out / "converted.ldr"],
        "stability": ["stability", design, "--json", "--solver", "connectivity"],
        "sequence": ["sequence", design, "--json", "--time-budget", "2"],
        "repair": ["repair", design, "--out", out / "fixed.json", "--json"],
        "render": ["render", design, "-o", out / "picture.png"],
        "allocate": ["allocate", design, "--json"],
        "plan": ["plan", design, "--out", out / "plan", "--json"],
        "instructions": ["instructions", design, "-o", out / "booklet"],
    }


COMMANDS = sorted(command_lines(Path("x"), Path("y")))


@pytest.mark.parametrize("command", COMMANDS)
def test_every_corpus_file_is_refused_in_one_line_by_every_command(
        command: str, capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    for name in sorted(CORPUS):
        argv = command_lines(CORPUS_DIR / name, tmp_path)[command]
        code, stdout, stderr = run_guarded(capsys, *argv)
        assert_contract(code, stdout, stderr, command)
        assert code == 2, f"{name}: {stderr}"
        assert name in stderr, stderr  # the message names the file
    assert not any(tmp_path.iterdir()), "a refused design must write nothing"


def _special_files(folder: Path) -> dict[str, Path]:
    fifo = folder / "pipe.ldr"
    os.mkfifo(fifo)
    zero = folder / "zero.json"
    zero.symlink_to("/dev/zero")
    chain = folder / "chain3000.mpd"
    chain.write_text(chain_mpd(3000))
    deep = folder / "deep100000.json"
    deep.write_text(deep_json(100_000))
    return {"FIFO": fifo, "/dev/zero": zero, "chain": chain, "deep": deep}


@pytest.mark.parametrize("command", COMMANDS)
def test_special_and_generated_files_are_refused_at_once(
        command: str, capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    inputs, out = tmp_path / "in", tmp_path / "out"
    inputs.mkdir()
    out.mkdir()
    for what, path in _special_files(inputs).items():
        code, stdout, stderr = run_guarded(capsys, *command_lines(path, out)[command])
        assert_contract(code, stdout, stderr, command)
        assert code == 2 and path.name in stderr, (what, stderr)


# Hypothesis mutations: a good design written in one of the formats, then damaged.

SUFFIXES = (".txt", ".ldr", ".mpd", ".json")


@st.composite
def mutated_files(draw: st.DrawFn) -> tuple[str, bytes]:
    design = draw(non_overlapping_designs(max_bricks=6, max_xy=8, max_z=4))
    suffix = draw(st.sampled_from(SUFFIXES))
    data = bytearray(serialize_design(design, suffix).encode("utf-8"))
    for _ in range(draw(st.integers(0, 4))):
        kind = draw(st.sampled_from(("flip", "insert", "delete", "duplicate", "token")))
        at = draw(st.integers(0, max(len(data) - 1, 0)))
        if kind == "flip" and data:
            data[at] = draw(st.integers(0, 255))
        elif kind == "insert":
            data[at:at] = draw(st.binary(min_size=1, max_size=8))
        elif kind == "delete":
            del data[at:at + draw(st.integers(1, 16))]
        elif kind == "duplicate":
            data[at:at] = data[at:at + draw(st.integers(1, 200))] * draw(st.integers(2, 50))
        else:
            data[at:at] = draw(st.sampled_from(HOSTILE_TOKENS))
    return suffix, bytes(data)


HOSTILE_TOKENS = (b"-1", b"1e20", b"1e400", b"NaN", b"Infinity", b"9" * 80, b"[" * 200,
                  b'"\\ud800"', b"\x00", b"\xff\xfe", b"\r", b"0 FILE a.ldr\n", b"{}",
                  b"-2400000", b"0x7fffffff", b"#")


@given(case=mutated_files())
@settings(max_examples=60, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
def test_mutated_designs_keep_the_contract_for_info_and_convert(
        case: tuple[str, bytes], capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    suffix, data = case
    path = tmp_path / f"mutant{suffix}"
    path.write_bytes(data)
    for command in ("info", "convert"):
        argv = command_lines(path, tmp_path)[command]
        code, stdout, stderr = run_guarded(capsys, *argv)
        assert_contract(code, stdout, stderr, command)
        if command == "info" and code == 0:
            assert json.loads(stdout)["n_bricks"] >= 1


def test_a_good_design_still_passes_every_cheap_command(
        capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    """The guard above must not refuse what is fine: a real file in, exit 0."""
    path = tmp_path / "tower.ldr"
    path.write_text("".join(f"1 4 20 {-24 * (z + 1)} 20 1 0 0 0 1 0 0 0 1 3003.dat\n"
                            for z in range(3)))
    for command in ("info", "convert", "stability"):
        code, _, stderr = run_guarded(capsys, *command_lines(path, tmp_path)[command])
        assert code == 0, stderr
    data: Any = json.loads(run_guarded(capsys, "info", path, "--json")[1])
    assert data["n_bricks"] == 3
