"""Ctrl-C and SIGTERM during a run: stopped within seconds, one line, exit 130 or 143.

Left to Python and Prefect, a Ctrl-C took 60-100 s and screens of errors: Prefect's engine
takes the KeyboardInterrupt (and its own SIGTERM handler's TerminationSignal) for a crash
and logs "Crash detected!"; its task runner then waits for every stage still running in
its threads (a head's build-order check, a motion plan), the interpreter's exit joins those
threads once more, worker processes finish their heads, and the events worker retries
against a server that is stopping. :class:`InterruptGuard` instead, on the first signal:

* silences logging (the engine's crash report and the retries are about a stop that is
  meant), ends this process's worker processes, and raises :class:`RunInterrupted` in the
  main thread, so the engine records the run as crashed and ``finally`` blocks run;
* a watcher thread, woken by the signal's number on a wakeup descriptor (so it hears a
  SIGTERM while Prefect's own handler is installed, and while the main thread is inside a
  C call), gives that unwinding :data:`GRACE_S`, then prints the one line, stops the
  server, and leaves with ``os._exit``: threads still computing a stage are abandoned, not
  waited for. Finished stages are in the cache already (each is stored when it ends).

Standard library only: the head worker processes import it too.
"""

from __future__ import annotations

import contextlib
import logging
import multiprocessing
import os
import signal
import socket
import subprocess
import sys
import threading
import time
import weakref
from collections.abc import Callable, Iterable, Iterator
from types import FrameType, TracebackType
from typing import Any, TextIO

from p2p_core.errors import RunInterrupted

SIGNALS = (signal.SIGINT, signal.SIGTERM)
Handler = Callable[[int, FrameType | None], Any] | int | signal.Handlers | None
GRACE_S = 2.0  # for the main thread to unwind through Prefect's engine
STOP_S = 1.5  # for the server and worker processes to end on SIGTERM, before SIGKILL
_QUIT = 0  # the byte that tells the watcher its guard has closed (no signal is 0)


def signal_name(signum: int) -> str:
    return "Ctrl-C" if signum == signal.SIGINT else signal.Signals(signum).name


class InterruptGuard:
    """While open in the main thread, SIGINT and SIGTERM end the process within
    ``grace_s + stop_s`` seconds with exit code 128 + the signal's number.

    ``processes``: called once the signal came, the subprocesses to stop besides this
    process's multiprocessing children (the temporary server and its watchdog).
    ``message``: the one line printed, given the signal's name."""

    def __init__(self, processes: Callable[[], Iterable[subprocess.Popen[bytes]]],
                 message: Callable[[str], str], *, stream: TextIO | None = None,
                 grace_s: float = GRACE_S, stop_s: float = STOP_S):
        self._processes = processes
        self._message = message
        self._on_stop: list[Callable[[], None]] = []
        self._stream = stream
        self.grace_s, self.stop_s = grace_s, stop_s
        self.signum: int | None = None
        self._pid = os.getpid()
        self._lock = threading.RLock()  # a second signal inside _begin's work
        self._finishing = threading.Lock()
        self._previous: dict[int, Handler] = {}
        self._wakeup_before = -1
        self._reader: socket.socket | None = None
        self._writer: socket.socket | None = None
        self._watcher: threading.Thread | None = None
        self._active = False
        self._raised = False

    def on_stop(self, callback: Callable[[], None]) -> None:
        """Call ``callback`` first thing once a signal came (a live display to close)."""
        self._on_stop.append(callback)

    # -- opening and closing ---------------------------------------------------------------

    def __enter__(self) -> InterruptGuard:
        if threading.current_thread() is not threading.main_thread():
            # signals reach only the main thread (p2p's main called from another program's
            # thread): its caller handles them
            return self
        self._reader, self._writer = socket.socketpair()
        self._writer.setblocking(False)
        for signum in SIGNALS:
            self._previous[signum] = signal.signal(signum, self._on_signal)
        self._wakeup_before = signal.set_wakeup_fd(self._writer.fileno())
        self._active = True
        # forked children (side-by-side jobs) inherit the handlers and the descriptor: a
        # SIGTERM their parent sends one must not read here as this process's own
        os.register_at_fork(after_in_child=_forget_in_child(weakref.ref(self)))
        self._watcher = threading.Thread(target=self._watch, name="p2p-interrupt",
                                         daemon=True)
        self._watcher.start()
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        if self.signum is None:
            # Prefect's SIGTERM handler raised (its TerminationSignal carries the number)
            # before the watcher woke, or a Ctrl-C came some other way
            number = getattr(exc, "signal", None)
            if number in SIGNALS:
                self._begin(number)
            elif isinstance(exc, KeyboardInterrupt):
                self._begin(signal.SIGINT)
        if self.signum is not None:
            self.finish()
        self._close()

    def _close(self) -> None:
        self._active = False
        with contextlib.suppress(ValueError):  # not in the main thread: nothing was set
            signal.set_wakeup_fd(self._wakeup_before)
        for signum, handler in self._previous.items():
            with contextlib.suppress(ValueError, TypeError):
                signal.signal(signum, handler)
        if self._writer is not None:
            with contextlib.suppress(OSError):
                self._writer.send(bytes([_QUIT]))
        if self._watcher is not None:
            self._watcher.join(timeout=1)
        for sock in (self._reader, self._writer):
            if sock is not None:
                sock.close()

    # -- the signal --------------------------------------------------------------------------

    def _on_signal(self, signum: int, frame: FrameType | None) -> None:
        if os.getpid() != self._pid:  # a forked child before its at-fork hook ran
            os._exit(128 + signum)
        self._begin(signum)  # the watcher may have been first: it hears the signal sooner
        if not self._raised:
            self._raised = True
            raise RunInterrupted(self.signum or signum)

    def _watch(self) -> None:
        assert self._reader is not None
        while True:
            try:
                data = self._reader.recv(64)
            except OSError:
                return
            if not data or _QUIT in data:
                return
            for number in data:
                if number in SIGNALS:
                    self._begin(number)
            if self.signum is not None:
                break
        time.sleep(self.grace_s)  # the main thread's time to get here by itself
        self.finish()

    def _begin(self, signum: int) -> bool:
        """Note the first signal, silence logging and end the worker processes; False for
        any later signal."""
        with self._lock:
            if self.signum is not None:
                return False
            self.signum = signum
        logging.disable(logging.CRITICAL)
        for callback in self._on_stop:
            with contextlib.suppress(Exception):
                callback()
        end_children(0.0)  # SIGTERM now; finish() kills what is left
        return True

    def finish(self) -> None:
        """Print the line, stop the server and worker processes, exit. Never returns."""
        self._finishing.acquire()  # a second caller waits here for the first one's exit
        signum = self.signum if self.signum is not None else signal.SIGINT
        stream = self._stream or sys.stderr
        with contextlib.suppress(Exception):
            sys.stdout.flush()
            stream.write(self._message(signal_name(signum)) + "\n")
            stream.flush()
        with contextlib.suppress(Exception):
            stop_processes(list(self._processes()), self.stop_s)
        _release_shared_locks()
        os._exit(128 + signum)


def _release_shared_locks() -> None:
    """Unlink the named semaphores of this process's multiprocessing queues and locks (the
    worker pools'), as the interpreter's exit would: os._exit skips it, and the resource
    tracker would then warn of "leaked semaphore objects" on stderr. In a thread, bounded:
    the exit never waits on it for long."""
    from multiprocessing import util

    finalize = getattr(util, "_run_finalizers", None)
    if finalize is None:
        return
    helper = threading.Thread(target=finalize, args=(0,), daemon=True)  # exitpriority >= 0
    helper.start()
    helper.join(0.5)


def _forget_in_child(guard: weakref.ref[InterruptGuard]) -> Callable[[], None]:
    def forget() -> None:
        alive = guard()
        if alive is None or not alive._active:
            return
        with contextlib.suppress(ValueError, OSError):
            signal.set_wakeup_fd(-1)
            signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent ends its children
            signal.signal(signal.SIGTERM, signal.SIG_DFL)

    return forget


def stop_processes(processes: list[subprocess.Popen[bytes]], wait_s: float) -> None:
    """SIGTERM each of ``processes`` and of this process's multiprocessing children still
    running, all at once; SIGKILL those not gone after ``wait_s``."""
    running = [p for p in processes if p.poll() is None]
    children = multiprocessing.active_children()
    for process in running:
        with contextlib.suppress(OSError):
            process.terminate()
    for child in children:
        signal_tree(child.pid, signal.SIGTERM)
    deadline = time.monotonic() + wait_s
    while time.monotonic() < deadline:
        running = [p for p in running if p.poll() is None]
        children = [c for c in children if c.is_alive()]
        if not running and not children:
            return
        time.sleep(0.02)
    for process in running:
        with contextlib.suppress(OSError):
            process.kill()
    for child in children:
        signal_tree(child.pid, signal.SIGKILL)


def signal_tree(pid: int | None, signum: int) -> None:
    """Send ``signum`` to a child and, where it leads its own process group (a worker set
    up by :func:`leave_interrupts_to_parent`), to the processes it started as well."""
    if pid is None:
        return
    with contextlib.suppress(OSError):
        if os.getpgid(pid) == pid:
            os.killpg(pid, signum)
            return
    with contextlib.suppress(OSError):
        os.kill(pid, signum)


def end_children(wait_s: float) -> None:
    """SIGTERM this process's multiprocessing children (worker processes, side-by-side
    jobs); SIGKILL those still there after ``wait_s`` (none are killed when it is 0)."""
    children = multiprocessing.active_children()
    for child in children:
        signal_tree(child.pid, signal.SIGTERM)
    if wait_s <= 0:
        return
    deadline = time.monotonic() + wait_s
    while time.monotonic() < deadline and any(c.is_alive() for c in children):
        time.sleep(0.02)
    for child in children:
        if child.is_alive():
            signal_tree(child.pid, signal.SIGKILL)


def leave_interrupts_to_parent() -> None:
    """For a worker process: a terminal's Ctrl-C reaches it too, but its parent decides
    (and ends it), so it ignores SIGINT instead of printing a KeyboardInterrupt traceback.
    It leads a process group of its own, so that the parent's SIGTERM (:func:`signal_tree`)
    reaches the processes it starts too (side-by-side jobs), which would be left running,
    and takes effect at once (a Python handler would wait for a solver's C call to end).
    A worker started within :func:`sigint_blocked` has SIGINT blocked until here."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    with contextlib.suppress(OSError, AttributeError):
        os.setpgid(0, 0)
    if hasattr(signal, "pthread_sigmask"):
        signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})


@contextlib.contextmanager
def sigint_blocked() -> Iterator[None]:
    """SIGINT blocked in this thread while open: a process started here inherits the mask,
    so a Ctrl-C waits (pending) until it has set itself up to ignore it. This process still
    gets its Ctrl-C: the kernel hands it to a thread that does not block it (the main
    thread, where Python runs its handlers)."""
    if not hasattr(signal, "pthread_sigmask") or threading.current_thread() is \
            threading.main_thread():
        yield  # the main thread must not block it: no other thread would take it
        return
    before = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, before)

