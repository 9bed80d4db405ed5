"""Independent jobs run at the same time: the first here, the others in forked processes.

For CPU-bound numpy and Python work that the GIL would serialise (the two directions of a
temporal plan graph's collision edges). A forked child inherits everything the job reads
(no pickling of the inputs, only of the result), so a job may close over live objects such
as a collision world: the child works on its own copy of it.

Results never depend on how the jobs ran: a child that fails, dies or does not answer in
time is killed and its job is run again here, so its exception (if that was the cause) is
raised from this process with its own traceback. Where ``fork`` is not available, or one
worker is asked for, the jobs simply run here one after the other.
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
    """Every job's result, in the jobs' order. With ``workers > 1``, jobs after the first go
    to up to ``workers - 1`` forked processes; the rest run here. A child may take
    ``grace_s`` plus ten times what the jobs here took."""
    if workers <= 1 or len(jobs) < 2 or "fork" not in multiprocessing.get_all_start_methods():
        return [job() for job in jobs]
    context = multiprocessing.get_context("fork")
    forked = set(range(1, min(len(jobs), workers)))
    children: dict[int, tuple[Any, Connection]] = {}
    for k in sorted(forked):
        receive, send = context.Pipe(duplex=False)
        process = context.Process(target=_child, args=(jobs[k], send), daemon=True)
        process.start()
        send.close()
        children[k] = (process, receive)
    began = time.perf_counter()
    results: dict[int, T] = {k: jobs[k]() for k in range(len(jobs)) if k not in forked}
    patience = grace_s + PATIENCE_FACTOR * (time.perf_counter() - began)
    for k, (process, receive) in children.items():
        answer = _answer(process, receive, patience)
        results[k] = answer[1] if answer is not None else jobs[k]()
    return [results[k] for k in range(len(jobs))]


def _child(job: Callable[[], Any], send: Connection) -> None:
    try:
        result = job()
    except BaseException:  # the parent runs the job again and raises it there
        send.close()
        return
    send.send(("ok", result))
    send.close()


def _answer(process: Any, receive: Connection, patience: float) -> tuple[str, Any] | None:
    """The child's ``("ok", result)``, or None where it failed or kept silent too long."""
    try:
        if receive.poll(patience):
            answer: tuple[str, Any] = receive.recv()
            return answer
        return None
    except (EOFError, OSError):
        return None
    finally:
        receive.close()
        if process.is_alive():
            process.join(0.5)
        if process.is_alive():
            process.kill()
        process.join()
