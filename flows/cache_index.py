"""Where Prefect keeps the record of each cached stage result, vetted before Prefect reads it.

Prefect loads a stored result with whatever serializer the stored record names, pickle
included, so a serializer of our own (cache_serializer.py) is not enough: whoever can write
the cache folder writes the record too. The stage tasks give their cache policy this block as
``key_storage``; Prefect then keeps each record (its "metadata") here, under
``<results>/index/<key>``, and the result itself beside it, ``<results>/<key>``. Before a
record reaches Prefect it must name our serializer and the result file of its own key, and
that result must decode and validate; otherwise it is reported as a warning and refused, which
Prefect takes for a cache miss: the stage runs again and overwrites both files.
"""

from __future__ import annotations

import json
import logging
import os
import re
import stat
from pathlib import Path

from prefect.filesystems import WritableFileSystem
from prefect.settings import get_current_settings
from pydantic import PrivateAttr

from p2p_core.atomic import write_bytes_atomic
from p2p_core.errors import CacheEntryError
from p2p_flows.cache_serializer import SERIALIZER_TYPE, ArtifactJSONSerializer

INDEX_DIR = "index"
# The keys are sha256 hex digests (tasks.stage_cache_key); nothing else names a file here.
KEY = re.compile(r"[0-9a-f]{64}")
# Far above any real entry (a motion plan is tens of MB); only stops an endless read.
MAX_ENTRY_BYTES = 1024 * 1024 * 1024
RECORD_KEYS = {"storage_key", "expiration", "serializer", "prefect_version", "storage_block_id"}

logger = logging.getLogger("p2p_flows.cache")


def results_dir() -> Path:
    """The folder Prefect writes results to (``PREFECT_RESULTS_LOCAL_STORAGE_PATH``),
    resolved the way Prefect's local storage resolves it."""
    return Path(get_current_settings().results.local_storage_path).expanduser().resolve()


def read_entry_file(path: Path) -> bytes:
    """A regular file's bytes (no symlink, no FIFO, bounded); CacheEntryError otherwise."""
    try:
        info = os.lstat(path)
    except FileNotFoundError:
        raise
    except OSError as exc:
        raise CacheEntryError(f"{path.name}: cannot read ({exc.__class__.__name__})") from None
    if not stat.S_ISREG(info.st_mode):
        raise CacheEntryError(f"{path.name}: not a regular file")
    if info.st_size > MAX_ENTRY_BYTES:
        raise CacheEntryError(f"{path.name}: larger than {MAX_ENTRY_BYTES} bytes")
    with open(path, "rb") as handle:
        return handle.read(MAX_ENTRY_BYTES + 1)


def vet_record(key: str, content: bytes, results: Path) -> None:
    """Raise CacheEntryError unless ``content`` is a record Prefect may read for ``key``."""
    try:
        record = json.loads(content)
    except (ValueError, RecursionError):
        raise CacheEntryError("record: not JSON") from None
    if not isinstance(record, dict) or set(record) - RECORD_KEYS:
        raise CacheEntryError("record: not a Prefect result record")
    if record.get("serializer") != {"type": SERIALIZER_TYPE}:
        raise CacheEntryError(f"record: serializer is not {SERIALIZER_TYPE!r}")
    if record.get("storage_block_id") is not None or record.get("expiration") is not None:
        raise CacheEntryError("record: names a storage block or an expiration")
    if record.get("storage_key") != str(results / key):
        raise CacheEntryError("record: points to another file than its own result")
    ArtifactJSONSerializer().loads(read_entry_file(results / key))


def _identity(path: Path) -> tuple[int, int, int]:
    info = os.lstat(path)  # a result replaced or rewritten since gets another one
    return info.st_ino, info.st_size, info.st_mtime_ns


class VettedCacheIndex(WritableFileSystem):
    """Prefect ``key_storage`` that hands Prefect only records it has vetted (module text)."""

    _block_type_name = "p2p vetted cache index"
    # Prefect reads a record twice on a hit (does it exist, then the read): the record and
    # the result file's identity when last vetted, so an unchanged entry is decoded once here.
    _vetted: dict[str, tuple[bytes, tuple[int, int, int]]] = PrivateAttr(default_factory=dict)

    def _path(self, key: str) -> Path:
        if not KEY.fullmatch(key):
            raise CacheEntryError(f"{key[:80]!r} is not a stage cache key")
        return results_dir() / INDEX_DIR / key

    def read_path(self, path: str, _sync: bool = True) -> bytes:  # type: ignore[override]
        # Prefect calls this to ask whether an entry exists (any error: a miss) and to read it.
        file, results = self._path(path), results_dir()
        try:
            content = read_entry_file(file)
            seen = (content, _identity(results / path))  # before the result is read
            if self._vetted.get(str(file)) != seen:
                vet_record(path, content, results)
                self._vetted[str(file)] = seen
        except FileNotFoundError:
            raise ValueError(f"no cache entry {path}") from None  # a plain miss
        except CacheEntryError as exc:
            self._vetted.pop(str(file), None)
            logger.warning("p2p stage cache: ignoring entry %s (%s); the stage runs again",
                           file, exc)
            raise
        return content

    async def aread_path(self, path: str) -> bytes:
        return self.read_path(path)

    def write_path(self, path: str, content: bytes, _sync: bool = True) -> str:  # type: ignore[override]
        return str(write_bytes_atomic(self._path(path), content))

    async def awrite_path(self, path: str, content: bytes) -> str:
        return self.write_path(path, content)
