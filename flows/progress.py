"""Progress of a long run, as events: in Prefect's run log, and for whoever displays them.

The flows say when a stage starts and ends (:func:`started`, :func:`ended`) and how many
heads are in (:func:`heads_done`). Each event goes to the ``p2p.progress`` logger as a
:class:`StageEvent` (the record's ``p2p_event``), where the command line attaches its
display (a live one on a terminal, plain lines otherwise: flows/cli/progress_display.py);
with no display attached nothing is printed. Stage ends go to Prefect's run log as well.
"""

from __future__ import annotations

import logging
import sys
from dataclasses import dataclass
from typing import Literal

LOGGER = "p2p.progress"

EventState = Literal["start", "advance", "done", "failed"]


@dataclass(frozen=True)
class Attempt:
    """A candidate in the robot chain: its index, and its place among those tried."""

    candidate: int
    n: int  # 1 for the first candidate tried
    of: int  # how many are tried at most


@dataclass(frozen=True)
class StageEvent:
    stage: str  # "generate", "rank", "stability", "sequence", "repair", "allocation", ...
    state: EventState
    message: str = ""  # what came out: "ok", or the whole of a failure's reason
    attempt: Attempt | None = None
    done: int | None = None  # heads in so far (generate)
    total: int | None = None  # heads asked for
    seconds: float | None = None

    @property
    def subject(self) -> str:
        """Which candidate, or which part of the work, in words."""
        if self.attempt is not None:
            a = self.attempt
            return f"candidate {a.candidate} ({a.n} of {a.of} tried)"
        if self.total is not None:
            return f"{self.done or 0} of {self.total} heads"
        return ""


def _run_logger() -> logging.Logger | logging.LoggerAdapter[logging.Logger]:
    if "prefect" not in sys.modules:  # no flow is running: nothing to import it for
        return logging.getLogger("p2p")
    try:
        from prefect.exceptions import MissingContextError
        from prefect.logging import get_run_logger

        try:
            return get_run_logger()
        except MissingContextError:
            pass
    except ImportError:
        pass
    return logging.getLogger("p2p")


def emit(event: StageEvent) -> None:
    logger = logging.getLogger(LOGGER)
    logger.info("%s %s: %s", event.stage, event.state, event.message,
                extra={"p2p_event": event})
    if event.state in ("done", "failed"):
        where = f"{event.subject}: " if event.subject else ""
        _run_logger().info("%s: %s%s", event.stage, where, event.message)


def started(stage: str, attempt: Attempt | None = None, total: int | None = None) -> None:
    emit(StageEvent(stage, "start", attempt=attempt, done=0 if total else None,
                    total=total))


def heads_done(done: int, total: int) -> None:
    emit(StageEvent("generate", "advance", done=done, total=total))


def ended(stage: str, message: str, seconds: float, *, failed: bool = False,
          attempt: Attempt | None = None) -> None:
    emit(StageEvent(stage, "failed" if failed else "done", message, attempt=attempt,
                    seconds=seconds))


def progress(stage: str, message: str) -> None:
    """A stage's end with no timing or candidate (kept for callers outside the flows)."""
    emit(StageEvent(stage, "done", message))
