"""Worker processes for the heads of a pure-Python generator.

The task runner runs the K head tasks in threads. A generator that is pure Python and numpy
(``HEAD_EXECUTOR = "process"``: procedural, mesh) would then take turns at the GIL, so K
heads share one core and each head's time budgets (its build-order check) get a fraction of
the time they name. While :meth:`Stages.head_workers` is open, each head task hands its call
to one of these processes instead; the tasks, their cache and their logs stay as they are.
Each worker builds the run's plugins once, from the config (spawned, never forked: the
parent runs threads).
"""

from __future__ import annotations

import multiprocessing
import signal
import threading
import time
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from typing import TYPE_CHECKING, Any

from p2p_core.artifacts import Candidate
from p2p_core.config import P2PConfig
from p2p_flows.interrupt import leave_interrupts_to_parent, sigint_blocked, signal_tree

if TYPE_CHECKING:
    from p2p_flows.stages import Stages

END_GRACE_S = 2.0  # an abandoned worker's time to end on SIGTERM before SIGKILL

# Lives only in a worker process: the stages it built in its initializer.
_WORKER: dict[str, Stages] = {}


def _init_worker(config: P2PConfig) -> None:
    from p2p_flows.stages import Stages

    leave_interrupts_to_parent()  # a Ctrl-C is the parent's to handle: it ends the workers
    _WORKER["stages"] = Stages(config)


def _generate(prompt: str, seed: int, check: bool) -> Candidate:
    return _WORKER["stages"].generate(prompt, seed, check=check)


class HeadWorkers:
    """``workers`` processes that each run ``Stages(config).generate``."""

    def __init__(self, config: P2PConfig, workers: int):
        self.workers = workers
        self._pool = ProcessPoolExecutor(
            workers, mp_context=multiprocessing.get_context("spawn"),
            initializer=_init_worker, initargs=(config,))
        # a head is handed over only when a worker is free, so what it is told to do
        # (``may_check``) is decided when it really starts
        self._free = threading.Semaphore(workers)

    def generate(self, prompt: str, seed: int, may_check: Callable[[], bool]) -> Candidate:
        with self._free:
            # a worker is started by the submit that needs it; one that a Ctrl-C reaches
            # before its initializer has it ignore them would print a traceback: it starts
            # with SIGINT blocked (the mask is inherited), and the initializer unblocks it
            with sigint_blocked():
                future = self._pool.submit(_generate, prompt, seed, may_check())
            return future.result()

    def close(self) -> None:
        self._pool.shutdown(wait=True, cancel_futures=True)

    def abandon(self, terminate: bool) -> None:
        """Stop on an interrupt or error without waiting for the heads being made (close()
        would wait for each, seconds of a build-order check). ``terminate``: drop the heads
        not started and end the worker processes now, which fails their heads' tasks (errors
        Prefect logs, unless an interrupt guard silenced logging first)."""
        # the pool's own processes (private; Python 3.14 has terminate_workers()): the
        # mapping, before shutdown() forgets it, read after shutdown() has waited for a
        # worker being started at this moment
        workers = getattr(self._pool, "_processes", None)
        workers = {} if workers is None else workers  # the pool's own mapping, even empty
        self._pool.shutdown(wait=False, cancel_futures=terminate)
        if terminate:
            _end_workers(workers)


def _end_workers(workers: dict[int, Any]) -> None:
    """SIGTERM every worker until none is alive, read again each time (one the pool was
    starting as it shut down joins the mapping late); SIGKILL what is left after
    ``END_GRACE_S``."""
    deadline = time.monotonic() + END_GRACE_S
    while time.monotonic() < deadline:
        alive = [process for process in list(workers.values()) if process.is_alive()]
        if not alive:
            return
        for process in alive:
            signal_tree(process.pid, signal.SIGTERM)
        time.sleep(0.05)
    for process in list(workers.values()):
        if process.is_alive():
            signal_tree(process.pid, signal.SIGKILL)
