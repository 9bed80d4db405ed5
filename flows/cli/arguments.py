"""Command-line parsing that keeps the contract: a bad argument is one line and exit 2.

argparse prints its usage block (4-6 lines) before the message; scripts that read stderr
want the one line ``p2p CMD: error: ...`` that every other refusal gives (``--help`` still
shows the usage). The bounded types turn ``--heads 100000000`` into that line up front,
instead of a run that tries to start a hundred million heads.
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable
from typing import NoReturn

from p2p_core.pydantic_errors import one_line

MAX_SEED = 2**63 - 1


def _shown(text: str, limit: int = 40) -> str:
    return repr(text if len(text) <= limit else text[: limit - 3] + "...")


class OneLineParser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are ``PROG: error: MESSAGE`` alone, exit code 2.

    Sub-command parsers made by ``add_subparsers`` are of the parent's class, so every
    ``p2p CMD`` gets this too (``prog`` is then ``p2p CMD``)."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {one_line(message)}\n")


def int_in(low: int, high: int) -> Callable[[str], int]:
    """An argparse type: a whole number from ``low`` to ``high``."""

    def parse(text: str) -> int:
        try:
            value = int(text.strip())
        except ValueError:
            raise argparse.ArgumentTypeError(f"{_shown(text)} is not a whole number") from None
        if not low <= value <= high:
            raise argparse.ArgumentTypeError(f"{value} is out of range: choose {low}..{high}")
        return value

    return parse


def seconds(text: str) -> float:
    """An argparse type: a finite time above 0 seconds."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{_shown(text)} is not a number of seconds") from None
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"{_shown(text)}: must be more than 0 seconds")
    return value


seed = int_in(0, MAX_SEED)
