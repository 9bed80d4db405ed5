"""What `p2p run` shows while it runs: the live board's lines (spinner, candidate N of M,
elapsed, ETA), plain lines off a terminal, and failures cut to one line unless --verbose."""

from __future__ import annotations

import io
import logging
import os
import select
import time

from p2p_flows.cli.progress_display import Board, plain_line, progress_display, shorten
from p2p_flows.progress import Attempt, StageEvent, ended, heads_done, started

ALLOCATION_FAILURE = (
    "task allocation infeasible: step 12 (2x4 at (3,5,1), place-down): no arm can place-down "
    "it: left arm: 0 of 16 grasps reachable (12 out of reach, 4 collide with the tool of the "
    "other arm), right arm: 0 of 16 grasps reachable (16 out of reach); the supply brick "
    "2x4 #3 cannot be picked by either arm")


def test_a_long_reason_is_one_line_cut_at_a_word():
    line = shorten(ALLOCATION_FAILURE, 80)
    assert "\n" not in line and len(line) <= 80 and line.endswith("…")
    assert line.startswith("task allocation infeasible: step 12")
    assert shorten("ok", 80) == "ok"


def test_plain_lines_one_per_stage_end_and_one_at_the_start():
    first = Attempt(candidate=5, n=2, of=8)
    start = plain_line(StageEvent("generate", "start", total=8), verbose=False)
    assert start == "[p2p] generate    8 heads started"
    assert plain_line(StageEvent("generate", "advance", done=3, total=8), False) is None
    assert plain_line(StageEvent("sequence", "start", attempt=first), False) is None
    failed = StageEvent("allocation", "failed", ALLOCATION_FAILURE, attempt=first,
                        seconds=2.34)
    short = plain_line(failed, verbose=False)
    assert short is not None and len(short) <= 100 and short.endswith("… (2.3s)")
    assert short.startswith("[p2p] allocation  candidate 5 (2 of 8 tried): task allocation")
    whole = plain_line(failed, verbose=True)
    assert whole is not None and "cannot be picked by either arm (2.3s)" in whole


def test_the_board_shows_a_spinner_the_candidate_elapsed_time_and_an_eta():
    board = Board(began=0.0)
    board.update(StageEvent("generate", "start", done=0, total=8), now=1.0)
    board.update(StageEvent("generate", "advance", done=2, total=8), now=5.0)
    lines = board.lines(now=5.0)
    assert lines[0].startswith("p2p run  elapsed 0:05")
    assert "ETA ~" in lines[0]
    assert "2 of 8 heads in" in lines[1] and lines[1][0] not in "✓✗"
    board.update(StageEvent("generate", "done", "8 of 8 heads gave a design", seconds=12.0),
                 now=13.0)
    attempt = Attempt(candidate=3, n=1, of=8)
    board.update(StageEvent("stability", "start", attempt=attempt), now=13.0)
    board.update(StageEvent("stability", "done", "ok", attempt=attempt, seconds=0.4), 13.4)
    board.update(StageEvent("sequence", "start", attempt=attempt), now=13.4)
    board.update(StageEvent("sequence", "done", "ok", attempt=attempt, seconds=3.0), 16.4)
    board.update(StageEvent("allocation", "start", attempt=attempt), now=16.4)
    board.update(StageEvent("allocation", "failed", ALLOCATION_FAILURE, attempt=attempt,
                            seconds=1.0), now=17.4)
    second = Attempt(candidate=6, n=2, of=8)
    board.update(StageEvent("stability", "start", attempt=second), now=17.5)
    lines = board.lines(now=18.0, width=90)
    assert "candidate 2 of 8" in lines[0]
    assert all(len(line) <= 90 for line in lines)
    assert lines[1].startswith("  passed over candidate 3: allocation: task allocation")
    assert lines[2].startswith("✓ generate") and lines[2].endswith("12.0s")
    assert lines[3].split()[1:3] == ["stability", "candidate"] and "6: running" in lines[3]
    assert len(lines) == 4  # the first candidate's chain rows made way for the second's


def test_off_a_terminal_the_run_prints_plain_lines_on_stderr():
    stream = io.StringIO()  # not a terminal
    with progress_display(quiet=False, verbose=False, stream=stream):
        started("generate", total=2)
        heads_done(1, 2)
        ended("generate", "2 of 2 heads gave a design", 4.0)
        ended("stability", "ok", 0.5, attempt=Attempt(1, 1, 2))
    ended("rank", "not shown: the display is closed", 1.0)
    assert stream.getvalue().splitlines() == [
        "[p2p] generate    2 heads started",
        "[p2p] generate    2 of 2 heads gave a design (4.0s)",
        "[p2p] stability   candidate 1 (1 of 2 tried): ok (0.5s)",
    ]
    assert logging.getLogger("p2p.progress").handlers == []


def test_on_a_terminal_the_board_is_drawn_live():
    master, slave = os.openpty()
    terminal = os.fdopen(slave, "w", encoding="utf-8")
    try:
        with progress_display(quiet=False, verbose=False, stream=terminal) as display:
            assert type(display).__name__ == "LiveBoard"
            started("generate", total=2)
            time.sleep(0.3)  # a redraw or two with the spinner
            ended("generate", "2 of 2 heads gave a design", 4.0)
        drawn = b""
        while select.select([master], [], [], 0.2)[0]:
            drawn += os.read(master, 65536)
    finally:
        terminal.close()
        os.close(master)
    text = drawn.decode("utf-8", "replace")
    assert "p2p run  elapsed" in text and "0 of 2 heads in" in text
    assert any(frame in text for frame in "⠋⠙⠹⠸⠼⠴⠦⠧⠇⠏")  # the spinner
    assert "✓ generate" in text and "2 of 2 heads gave a design" in text
    with progress_display(quiet=True, verbose=False, stream=io.StringIO()) as display:
        assert type(display).__name__ == "PlainLines"  # --quiet: plain lines
