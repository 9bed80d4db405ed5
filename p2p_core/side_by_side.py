"""Independent jobs run at the same time, in this process and in forked ones.

For CPU-bound numpy and Python work that the GIL would serialise (the collision edges of a
temporal plan graph). A forked child inherits everything the jobs read (no pickling of
the inputs, only of the results), so a job may close over live objects such as a
collision world: the child works on its own copy of it.

This process and up to ``workers - 1`` children take the jobs in the given order, each
taking the next one nobody has taken yet (a counter in shared memory), so the work
balances itself; put the longest jobs first. Results never depend on how the jobs ran: a
child that fails, dies or does not answer in time is killed and every job it did not
report is run here, so a job's exception (if that was the cause) is raised from this
process with its own traceback. Where ``fork`` is not available, or one worker is asked
for, the jobs simply run here one after the other.
"""

from __future__ import annotations

import multiprocessing
import time
from collections.abc import Callable, Sequence
from multiprocessing.connection import Connection
from typing import Any, TypeVar

T = TypeVar("T")

PATIENCE_S = 30.0  # a child's grace beyond the time the jobs here took, before it is killed
PATIENCE_FACTOR = 10.0


def run_side_by_side(jobs: Sequence[Callable[[], T]], workers: int,
                     grace_s: float = PATIENCE_S) -> list[T]:
    """Every job's result, in the jobs' order. A child may take ``grace_s`` plus ten times
    what the jobs here took to report."""
    if workers <= 1 or len(jobs) < 2 or "fork" not in multiprocessing.get_all_start_methods():
        return [job() for job in jobs]
    context = multiprocessing.get_context("fork")
    counter = context.Value("i", 0)
    children: list[tuple[Any, Connection]] = []
    try:
        for _ in range(min(workers, len(jobs)) - 1):
            started = _start(context, jobs, counter)
            if started is None:
                break
            children.append(started)
        began = time.perf_counter()
        results: dict[int, T] = _take(jobs, counter)
        patience = grace_s + PATIENCE_FACTOR * (time.perf_counter() - began)
        for process, receive in children:
            results.update(_answer(process, receive, patience))
    finally:
        for process, _ in children:
            _stop(process)
    for k in range(len(jobs)):
        if k not in results:
            results[k] = jobs[k]()
    return [results[k] for k in range(len(jobs))]


def _start(context: Any, jobs: Sequence[Callable[[], Any]], counter: Any
           ) -> tuple[Any, Connection] | None:
    """A child taking jobs, or None where none can start (a daemonic process, such as a
    pool's worker, may not have children; the jobs then run here)."""
    receive, send = context.Pipe(duplex=False)
    process = context.Process(target=_child, args=(jobs, counter, send), daemon=True)
    try:
        process.start()
    except (AssertionError, OSError):
        receive.close()
        send.close()
        return None
    send.close()
    return process, receive


def _take(jobs: Sequence[Callable[[], T]], counter: Any) -> dict[int, T]:
    """Run the next job nobody has taken, until none is left; results by job index."""
    done: dict[int, T] = {}
    while True:
        with counter.get_lock():
            k = counter.value
            counter.value = k + 1
        if k >= len(jobs):
            return done
        done[k] = jobs[k]()


def _child(jobs: Sequence[Callable[[], Any]], counter: Any, send: Connection) -> None:
    try:
        done = _take(jobs, counter)
    except BaseException:  # the parent runs the unreported jobs again and raises there
        send.close()
        return
    send.send(done)
    send.close()


def _answer(process: Any, receive: Connection, patience: float) -> dict[int, Any]:
    """The child's results by job index; none where it failed or kept silent too long."""
    try:
        if receive.poll(patience):
            answer: dict[int, Any] = receive.recv()
            return answer
        return {}
    except (EOFError, OSError):
        return {}
    finally:
        receive.close()
        _stop(process)


def _stop(process: Any) -> None:
    if process.is_alive():
        process.join(0.5)
    if process.is_alive():
        process.kill()
    process.join()
