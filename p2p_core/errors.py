"""The one error hierarchy of p2p.

Expected outcomes ("unstable", "no path found", "ILP infeasible") are *values* in the
artifacts, never exceptions. Exceptions are for real errors::

    P2PError                      base of everything p2p raises on purpose
    ├── InputError                the user gave us something we cannot use (CLI exit code 2)
    │   ├── FormatError           a design file cannot be parsed (names file and line)
    │   ├── DesignError           a parsed design is invalid (names the bricks and cells)
    │   ├── ConfigError           a config file or override is invalid (names the key path)
    │   ├── SchemaVersionError    an artifact file has another schema version
    │   └── PluginNotFoundError   a plugin name is not installed (lists the installed names)
    ├── StageError                a stage failed for a reason that is not the input's fault
    │   └── SolverError           a numerical solver crashed (not: "no solution")
    └── CacheEntryError           a stored stage result that is not a valid p2p artifact

    RunInterrupted                Ctrl-C or SIGTERM: a KeyboardInterrupt, so that no
                                  ``except Exception`` on its way up catches it

Every message is one line that names what failed.
"""

from __future__ import annotations


class P2PError(Exception):
    """Base of every error p2p raises on purpose."""

    def __reduce__(self) -> tuple[object, ...]:
        # Sent back from a worker process: the same class, message and attributes (the
        # default would call __init__ again with the finished message).
        return (_rebuild, (type(self), self.args, dict(self.__dict__)))


def _rebuild(cls: type[P2PError], args: tuple[object, ...],
             state: dict[str, object]) -> P2PError:
    error = cls.__new__(cls)
    Exception.__init__(error, *args)
    error.__dict__.update(state)
    return error


class InputError(P2PError):
    """Bad input from the user: the command line exits with code 2."""


class FormatError(InputError):
    """A file that cannot be parsed. Carries the file and line where known."""

    def __init__(self, reason: str, *, file: str | None = None, line: int | None = None):
        self.reason = reason
        self.file = file
        self.line = line
        where = file or "<input>"
        if line is not None:
            where = f"{where}:{line}"
        super().__init__(f"{where}: {reason}")


class DesignError(InputError):
    """A design whose bricks break a rule (overlap, unknown size, out of bounds)."""

    def __init__(self, reason: str, *, file: str | None = None, bricks: tuple[int, ...] = ()):
        self.reason = reason
        self.file = file
        self.bricks = bricks
        super().__init__(f"{file}: {reason}" if file else reason)


class ConfigError(InputError):
    """An invalid configuration value; the message names the key path."""


class SchemaVersionError(InputError):
    """An artifact file written with a schema version this code does not read."""


class PluginNotFoundError(InputError):
    """A plugin name that no installed distribution provides."""


class StageError(P2PError):
    """A stage failed for a reason that is not the input's fault."""

    def __init__(self, message: str, *, stage: str = "", plugin: str = "", item: str = ""):
        self.stage = stage
        self.plugin = plugin
        self.item = item
        context = "/".join(p for p in (stage, plugin) if p)
        prefix = f"[{context}] " if context else ""
        suffix = f" (input: {item})" if item else ""
        super().__init__(f"{prefix}{message}{suffix}")


class SolverError(StageError):
    """A numerical solver crashed or could not be called."""


class CacheEntryError(P2PError):
    """A stored stage result that is not a valid p2p artifact: it is never loaded, and the
    stage is computed again."""


class RunInterrupted(KeyboardInterrupt):
    """The user stopped a run (a signal). Not a P2PError: a KeyboardInterrupt passes every
    ``except Exception`` (a failing head, a failing stage) on its way to the command line,
    which exits with 128 + the signal's number (130 for Ctrl-C, 143 for SIGTERM)."""

    def __init__(self, signum: int):
        self.signum = signum
        super().__init__(f"interrupted by signal {signum}")

    @property
    def exit_code(self) -> int:
        return 128 + self.signum
