"""YAML for configs, batch jobs and cell files: plain values, lists and mappings, bounded.

``yaml.safe_load`` runs no code, but it still builds whatever a file asks for, and the rest of
p2p expects JSON-like data. Refused here, each as one :class:`ConfigError` naming the file,
line and key path:

- aliases that expand to more than :data:`MAX_VALUES` values (a 500-byte "billion laughs"
  file is a DAG that pyyaml builds cheaply; the first JSON copy or validation of it would
  expand it and never return), and an alias that contains itself;
- nesting deeper than :data:`MAX_DEPTH` (pyyaml's composer recurses, so a deep file is a
  ``RecursionError``);
- tags other than plain values, lists and mappings (``!!binary``, ``!!set``, ``!!omap``,
  ``!!python/...``, ``!custom``): their values (bytes, sets) are no config value;
- integers of more than :data:`MAX_INT_DIGITS` digits (Python refuses to parse 4,300);
- files over :data:`MAX_FILE_BYTES` or that are not regular files (``/dev/zero``, a FIFO).

Unquoted dates (``seed: 2024-01-01``) stay strings, as in JSON and YAML 1.2: the model then
says what it wanted at that key, and a date-like name (``out_dir: 2024-01-01``) just works.
"""

from __future__ import annotations

import os
import stat
from pathlib import Path
from typing import Any

import yaml
from yaml.nodes import MappingNode, Node, ScalarNode, SequenceNode

from p2p_core.errors import ConfigError
from p2p_core.pydantic_errors import key_path, one_line

MAX_FILE_BYTES = 1 << 20
MAX_VALUES = 100_000
MAX_DEPTH = 64
MAX_INT_DIGITS = 100

_TAG = "tag:yaml.org,2002:"
_PLAIN_TAGS = {_TAG + t for t in ("str", "int", "float", "bool", "null", "seq", "map")}
_CHECKED_SCALARS = {_TAG + t for t in ("int", "float", "bool")}
# Resolvers of YAML 1.1 that make values which are not JSON (dates) or no value at all
# (``=`` resolves to !!value, which safe_load cannot even construct).
_DROPPED_RESOLVERS = {_TAG + "timestamp", _TAG + "value"}


class _Refused(Exception):
    def __init__(self, node: Node | None, path: tuple[str, ...], reason: str,
                 line: int | None = None):
        self.line = node.start_mark.line + 1 if node is not None else line
        self.path = path
        self.reason = reason


class _ConfigLoader(yaml.SafeLoader):
    """SafeLoader without dates, with a depth bound while composing."""

    def __init__(self, stream: str):
        super().__init__(stream)
        self._depth = 0

    def compose_node(self, parent: Node | None, index: Any) -> Node | None:
        self._depth += 1
        try:
            if self._depth > MAX_DEPTH:
                line = self.peek_event().start_mark.line + 1  # type: ignore[no-untyped-call]
                raise _Refused(None, (), f"nested deeper than {MAX_DEPTH} levels", line)
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1


# Its own copy: SafeLoader keeps resolving dates for everyone else.
_ConfigLoader.yaml_implicit_resolvers = {
    first: [(tag, regexp) for tag, regexp in resolvers if tag not in _DROPPED_RESOLVERS]
    for first, resolvers in yaml.SafeLoader.yaml_implicit_resolvers.items()
}


def _key_name(node: Node) -> str:
    return str(node.value) if isinstance(node, ScalarNode) else "?"


class _Checker:
    """Walks the composed node graph once per node (aliases share nodes) and counts the
    values the document would expand to, before anything is built."""

    def __init__(self, loader: _ConfigLoader) -> None:
        self.loader = loader
        self.sizes: dict[int, int] = {}
        self.open: set[int] = set()

    def size(self, node: Node, path: tuple[str, ...]) -> int:
        known = self.sizes.get(id(node))
        if known is not None:
            return known
        if id(node) in self.open:
            raise _Refused(node, path, "an alias that contains itself")
        self.open.add(id(node))
        total = 1 + self._children(node, path)
        self.open.discard(id(node))
        if total > MAX_VALUES:
            raise _Refused(node, path, f"aliases expand to more than {MAX_VALUES} values")
        self.sizes[id(node)] = total
        return total

    def _construct(self, node: ScalarNode, path: tuple[str, ...]) -> None:
        # Only an explicit tag (``!!int x``) makes a value that does not fit; pyyaml then
        # raises whatever int() or its lookup table raise.
        try:
            self.loader.construct_object(node)
        except (ValueError, KeyError, TypeError, ArithmeticError):
            tag = node.tag.replace(_TAG, "!!")
            raise _Refused(node, path, f"{one_line(node.value)!r} is not a valid {tag}") from None

    def _children(self, node: Node, path: tuple[str, ...]) -> int:
        if node.tag not in _PLAIN_TAGS and not (
            isinstance(node, ScalarNode) and node.tag == _TAG + "merge"
        ):
            tag = node.tag.replace(_TAG, "!!")
            raise _Refused(node, path, f"the tag {tag} is not allowed here "
                           "(plain values, lists and mappings only)")
        if isinstance(node, ScalarNode):
            if node.tag == _TAG + "int" and len(node.value) > MAX_INT_DIGITS:
                raise _Refused(node, path, f"an integer of {len(node.value)} characters "
                               f"(at most {MAX_INT_DIGITS})")
            if node.tag in _CHECKED_SCALARS:
                self._construct(node, path)
            return 0
        total = 0
        if isinstance(node, SequenceNode):
            for index, child in enumerate(node.value):
                total += self.size(child, (*path, str(index)))
                if total > MAX_VALUES:
                    break
        elif isinstance(node, MappingNode):
            for key, value in node.value:
                if not isinstance(key, ScalarNode):
                    raise _Refused(key, path, "a key must be a plain value")
                total += self.size(key, path)
                total += self.size(value, (*path, _key_name(key)))
                if total > MAX_VALUES:
                    break
        return total


def parse_yaml(text: str) -> Any:
    """The document in ``text`` as JSON-like data; :class:`yaml.YAMLError` on bad syntax,
    ``ValueError`` (with ``line``, ``path``, ``reason``) on what this module refuses."""
    loader = _ConfigLoader(text)
    try:
        node = loader.get_single_node()
        if node is None:
            return None
        _Checker(loader).size(node, ())
        return loader.construct_document(node)
    except _Refused as refused:
        raise YamlRefused(refused.line, refused.path, refused.reason) from None
    finally:
        loader.dispose()


class YamlRefused(ValueError):
    """Valid YAML that a config may not hold; ``line`` is 1-based where known."""

    def __init__(self, line: int | None, path: tuple[str, ...], reason: str):
        self.line = line
        self.path = path
        self.reason = reason
        key = key_path(path)
        super().__init__(f"{key}: {reason}" if key else reason)


def load_yaml_text(text: str, source: str) -> Any:
    """:func:`parse_yaml`, every error a :class:`ConfigError` naming ``source`` and line."""
    try:
        return parse_yaml(text)
    except YamlRefused as exc:
        line = f":{exc.line}" if exc.line is not None else ""
        raise ConfigError(f"{source}{line}: {exc}") from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        line = f":{mark.line + 1}" if mark is not None else ""
        # A ReaderError (a control character) has a reason and no problem.
        problem = getattr(exc, "problem", None) or getattr(exc, "reason", None) or "invalid YAML"
        raise ConfigError(f"{source}{line}: {one_line(str(problem))}") from None


def read_yaml_file(path: str | Path, what: str = "config") -> Any:
    """The YAML document of a regular file of at most :data:`MAX_FILE_BYTES`."""
    path = Path(path)
    try:
        # O_NONBLOCK: opening a FIFO with no writer returns at once instead of waiting;
        # it is then refused as not a regular file.
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    except OSError as exc:
        raise ConfigError(f"{path}: cannot read {what} ({_reason(exc)})") from None
    mode = os.fstat(fd).st_mode
    if not stat.S_ISREG(mode):
        os.close(fd)
        kind = "a folder" if stat.S_ISDIR(mode) else "not a regular file"
        raise ConfigError(f"{path}: cannot read {what} ({kind})")
    with os.fdopen(fd, "rb") as handle:
        try:
            raw = handle.read(MAX_FILE_BYTES + 1)
        except OSError as exc:
            raise ConfigError(f"{path}: cannot read {what} ({_reason(exc)})") from None
    if len(raw) > MAX_FILE_BYTES:
        raise ConfigError(f"{path}: {what} larger than {MAX_FILE_BYTES} bytes")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        raise ConfigError(f"{path}: cannot read {what} (not UTF-8 text)") from None
    return load_yaml_text(text, str(path))


def _reason(exc: OSError) -> str:
    return exc.strerror or exc.__class__.__name__
