"""--json: stdout is the one document, whatever a library prints while the command runs
(a solver's C code writing to file descriptor 1, a stray print): that goes to stderr."""

from __future__ import annotations

import subprocess
import sys

SCRIPT = """
import os
from p2p_flows.cli.output import emit, stdout_for_json_only
with stdout_for_json_only(True):
    os.write(1, b"HighsMipSolverData::transformNewIntegerFeasibleSolution\\n")
    print("a stray print")
    emit({"found": True}, as_json=True, human="")
print("after the command")
"""


def test_only_the_document_reaches_stdout() -> None:
    done = subprocess.run([sys.executable, "-c", SCRIPT], capture_output=True, text=True,
                          check=True)
    assert done.stdout == '{"found": true}\nafter the command\n'
    assert "HighsMipSolverData" in done.stderr and "a stray print" in done.stderr


def test_without_json_stdout_is_left_alone() -> None:
    script = SCRIPT.replace("stdout_for_json_only(True)", "stdout_for_json_only(False)")
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                          check=True)
    assert "HighsMipSolverData" in done.stdout and "a stray print" in done.stdout
