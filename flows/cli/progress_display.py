"""What ``p2p run`` shows while it runs, on stderr: live on a terminal, plain lines otherwise.

The flows emit :class:`~p2p_flows.progress.StageEvent` records on the ``p2p.progress``
logger; :func:`progress_display` attaches one of two handlers for the run:

* a live board (rich, which comes with Prefect) when stderr is a terminal: a line per stage
  with a spinner while it runs, which candidate (N of M tried), its time or result, and a
  header with the elapsed time and an estimate of what is left;
* plain lines when stderr is not a terminal or with ``--quiet``: one when the generation
  starts (the first stage takes seconds, and silence read as a hang) and one per stage as it
  ends.

A failure's reason (an allocation's names every step and arm: a paragraph) is cut to one
line; ``--verbose`` prints the whole of it.
"""

from __future__ import annotations

import logging
import sys
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any, Protocol, TextIO

from p2p_core.stage_table import STAGES
from p2p_flows.progress import LOGGER, StageEvent

# setup, then each configured stage with an artifact, by its step name (the stage table's)
STAGE_ORDER = ("setup", *(s.step for s in STAGES if s.configured and s.artifact is not None))
CHAIN_STAGES = STAGE_ORDER[3:]
# Rough seconds of each stage on the default config (2-core machine, "a small table",
# benchmarks/bench_run.py): the estimate for a stage not yet timed in this run.
TYPICAL_S = {"setup": 8.0, "generate": 15.0, "rank": 3.0, "stability": 0.5, "sequence": 4.0,
             "repair": 10.0, "allocation": 2.0, "motion": 12.0, "tpg": 6.0, "simulation": 8.0}
SPINNER = "⠋⠙⠹⠸⠼⠴⠦⠧⠇⠏"
LINE_WIDTH = 100


def shorten(text: str, width: int) -> str:
    """``text`` on one line of at most ``width`` characters, cut at a word with "…"."""
    flat = " ".join(text.split())
    if len(flat) <= width:
        return flat
    cut = flat[: max(width - 1, 1)]
    if " " in cut[width // 2:]:
        cut = cut[: cut.rindex(" ")]
    return cut.rstrip(" ,;:") + "…"


def clock(seconds: float) -> str:
    whole = max(round(seconds), 0)
    return f"{whole // 60}:{whole % 60:02d}"


@dataclass
class Row:
    stage: str
    state: str = "start"  # start (running), advance (running), done, failed
    subject: str = ""
    message: str = ""
    began: float = 0.0
    seconds: float | None = None


@dataclass
class Board:
    """What the live display shows: the rows by stage, and the run's own clock."""

    began: float
    rows: dict[str, Row] = field(default_factory=dict)
    measured_s: dict[str, float] = field(default_factory=dict)
    attempt: str = ""
    heads: tuple[int, int] | None = None  # (done, total) while generating
    passed_over: list[str] = field(default_factory=list)  # candidates that failed, why

    def update(self, event: StageEvent, now: float) -> None:
        row = self.rows.get(event.stage)
        if event.state == "start" or row is None:
            if event.stage == "stability" and event.attempt is not None:
                self._next_candidate()
            row = self.rows[event.stage] = Row(event.stage, began=now)
        row.state = event.state
        if event.attempt is not None:
            row.subject = f"candidate {event.attempt.candidate}"
            self.attempt = f"candidate {event.attempt.n} of {event.attempt.of}"
        if event.total is not None:
            self.heads = (event.done or 0, event.total)
        if event.state in ("done", "failed"):
            row.message = event.message
            row.seconds = event.seconds if event.seconds is not None else now - row.began
            self.measured_s[event.stage] = row.seconds
            if event.stage == "generate":
                self.heads = None

    def _next_candidate(self) -> None:
        """A new candidate's chain starts afresh; the one before, if it failed, keeps a
        line saying where."""
        chain = [self.rows.pop(stage) for stage in CHAIN_STAGES if stage in self.rows]
        failed = [row for row in chain if row.state == "failed"]
        if failed:
            last = failed[-1]
            self.passed_over.append(f"{last.subject}: {last.stage}: {last.message}")

    def eta_s(self, now: float) -> float | None:
        """Seconds left of the stage running and the stages after it, for this candidate;
        None when nothing runs. Heads: from the share of heads already in."""
        running = [r for r in self.rows.values() if r.state in ("start", "advance")]
        if not running:
            return None
        current = running[-1]
        spent = now - current.began
        if current.stage == "generate" and self.heads and self.heads[0] > 0:
            done, total = self.heads
            left = spent / done * (total - done)
        else:
            expected = self.measured_s.get(current.stage, TYPICAL_S.get(current.stage, 0.0))
            left = max(expected - spent, 0.0)
        later = STAGE_ORDER[STAGE_ORDER.index(current.stage) + 1:] \
            if current.stage in STAGE_ORDER else ()
        for stage in later:
            if stage != "repair":  # only where a sequence fails
                left += self.measured_s.get(stage, TYPICAL_S.get(stage, 0.0))
        return left

    def lines(self, now: float, width: int = LINE_WIDTH) -> list[str]:
        """The board as text: a header, then one line per stage in pipeline order."""
        eta = self.eta_s(now)
        header = f"p2p run  elapsed {clock(now - self.began)}"
        if self.attempt:
            header += f"  {self.attempt}"
        if eta is not None:
            header += f"  ETA ~{clock(eta)}"
        out = [header]
        out += [f"  passed over {shorten(text, max(width - 14, 20))}"
                for text in self.passed_over]
        frame = SPINNER[int(now * 10) % len(SPINNER)]
        for stage in sorted(self.rows, key=_order):
            row = self.rows[stage]
            if row.state in ("start", "advance"):
                icon, when = frame, clock(now - row.began)
                text = "running"
                if stage == "generate" and self.heads:
                    text = f"{self.heads[0]} of {self.heads[1]} heads in"
            else:
                icon = "✓" if row.state == "done" else "✗"
                when, text = f"{row.seconds or 0.0:.1f}s", row.message
            start = f"{icon} {stage:<11} "
            subject = f"{row.subject}: " if row.subject and stage in CHAIN_STAGES else ""
            tail = f"  {when}"
            room = max(width - len(start) - len(subject) - len(tail), 10)
            out.append(f"{start}{subject}{shorten(text, room)}{tail}")
        return out


def _order(stage: str) -> int:
    return STAGE_ORDER.index(stage) if stage in STAGE_ORDER else len(STAGE_ORDER)


def plain_line(event: StageEvent, verbose: bool, width: int = LINE_WIDTH) -> str | None:
    """The plain line for ``event``, or None where it gets none (a stage's start other than
    the generation's, a head coming in)."""
    if event.stage == "setup":  # the generation's line comes a moment later
        return None
    if event.state == "start":
        if event.stage != "generate":
            return None
        return f"[p2p] {'generate':<11} {event.total} heads started"
    if event.state == "advance":
        return None
    subject = f"{event.subject}: " if event.attempt is not None else ""
    tail = f" ({event.seconds:.1f}s)" if event.seconds is not None else ""
    start = f"[p2p] {event.stage:<11} {subject}"
    message = " ".join(event.message.split()) if verbose else shorten(
        event.message, max(width - len(start) - len(tail), 20))
    return f"{start}{message}{tail}"


class _Display(Protocol):
    def handle(self, event: StageEvent) -> None: ...

    def stop(self) -> None: ...


class PlainLines:
    def __init__(self, stream: TextIO, verbose: bool):
        self.stream, self.verbose = stream, verbose
        self.stopped = False

    def handle(self, event: StageEvent) -> None:
        line = plain_line(event, self.verbose)
        if line is not None and not self.stopped:
            self.stream.write(line + "\n")
            self.stream.flush()

    def stop(self) -> None:
        self.stopped = True


class LiveBoard:
    """The board drawn by rich's Live on ``stream`` (a terminal), redrawn 8 times a second
    so the spinner and the clocks move between events."""

    def __init__(self, stream: TextIO, verbose: bool):
        from rich.console import Console
        from rich.live import Live
        from rich.text import Text

        self.verbose = verbose
        self.board = Board(began=time.monotonic())
        self._lock = threading.Lock()  # the board changes here, is drawn in rich's thread
        self.console = Console(file=stream, highlight=False)
        self._text = Text
        self.live = Live(console=self.console, get_renderable=self._render,
                         refresh_per_second=8, transient=False, redirect_stdout=False,
                         redirect_stderr=False)
        self.live.start()
        self.stopped = False

    def _render(self) -> Any:
        width = max(self.console.width - 1, 40)
        with self._lock:
            return self._text("\n".join(self.board.lines(time.monotonic(), width)))

    def handle(self, event: StageEvent) -> None:
        with self._lock:
            self.board.update(event, time.monotonic())
        if self.verbose and event.state == "failed" and not self.stopped:
            self.console.print(f"[p2p] {event.stage}: {event.subject}: {event.message}",
                               markup=False, highlight=False)

    def stop(self) -> None:
        if not self.stopped:
            self.stopped = True
            self.live.stop()


class _Handler(logging.Handler):
    def __init__(self, display: _Display):
        super().__init__(logging.INFO)
        self.display = display

    def emit(self, record: logging.LogRecord) -> None:
        event = getattr(record, "p2p_event", None)
        if isinstance(event, StageEvent):
            try:
                self.display.handle(event)
            except Exception:  # a display that fails never fails the run
                self.handleError(record)


@contextmanager
def progress_display(*, quiet: bool, verbose: bool,
                     stream: TextIO | None = None) -> Iterator[_Display]:
    """Show the run's progress on ``stream`` (stderr) while open; yields the display (its
    ``stop()`` for an interrupt)."""
    out = stream or sys.stderr
    live = not quiet and _is_terminal(out)
    display: _Display = LiveBoard(out, verbose) if live else PlainLines(out, verbose)
    logger = logging.getLogger(LOGGER)
    handler = _Handler(display)
    level, propagate = logger.level, logger.propagate
    logger.addHandler(handler)
    logger.setLevel(logging.INFO)
    logger.propagate = False  # Prefect's console handler would print each event again
    try:
        yield display
    finally:
        logger.removeHandler(handler)
        logger.setLevel(level)
        logger.propagate = propagate
        display.stop()


def _is_terminal(stream: TextIO) -> bool:
    try:
        return stream.isatty()
    except (AttributeError, ValueError):
        return False
