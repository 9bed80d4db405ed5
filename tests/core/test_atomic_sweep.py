"""Temp files of atomic writes that a killed run left behind are swept; nothing else is."""

from __future__ import annotations

import os
import tempfile
import time
from pathlib import Path

from p2p_core.atomic import STALE_AFTER_S, sweep_stale_temp_files, write_bytes_atomic


def _temp_of(target: Path) -> Path:
    """A temp file named exactly as an interrupted write_bytes_atomic leaves it."""
    fd, name = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.", suffix=".tmp")
    os.write(fd, b"half a picture")
    os.close(fd)
    return Path(name)


def _age(path: Path, seconds: float) -> None:
    then = time.time() - seconds
    os.utime(path, (then, then), follow_symlinks=False)


def test_only_stale_temp_files_of_atomic_writes_are_removed(tmp_path: Path) -> None:
    (tmp_path / "candidates").mkdir()
    stale = _temp_of(tmp_path / "candidates" / "0.png")
    stale_top = _temp_of(tmp_path / "summary.json")
    fresh = _temp_of(tmp_path / "candidates" / "1.png")  # a writer may still be at it
    kept = [
        tmp_path / "candidates" / "notes.tmp",           # not an atomic write's name
        tmp_path / ".hidden.tmp",
        tmp_path / "candidates" / ".0.png.short.tmp",   # not 8 random characters
        tmp_path / "candidates" / ".0.png.ABCDEFGH.tmp",
        tmp_path / "candidates" / "0.png",
    ]
    for path in kept:
        path.write_bytes(b"keep")
    outside = tmp_path.parent / f"{tmp_path.name}-outside"
    outside.mkdir()
    beyond = _temp_of(outside / "x.json")
    (tmp_path / "link").symlink_to(outside)              # a symlinked folder is not entered
    link = tmp_path / ".best.json.abcd1234.tmp"         # nor is a temp-named symlink removed
    link.symlink_to(beyond)
    for path in (stale, stale_top, *kept, beyond):
        _age(path, STALE_AFTER_S + 60)
    _age(link, STALE_AFTER_S + 60)

    removed = sweep_stale_temp_files(tmp_path)

    assert sorted(removed) == sorted([stale, stale_top])
    assert not stale.exists() and not stale_top.exists()
    assert fresh.exists() and beyond.exists() and link.is_symlink()
    assert all(path.exists() for path in kept)


def test_a_finished_write_leaves_nothing_to_sweep(tmp_path: Path) -> None:
    write_bytes_atomic(tmp_path / "candidates" / "0.png", b"png")
    assert sweep_stale_temp_files(tmp_path, older_than_s=0) == []
    assert [p.name for p in (tmp_path / "candidates").iterdir()] == ["0.png"]


def test_a_folder_that_is_not_there_yet_is_fine(tmp_path: Path) -> None:
    assert sweep_stale_temp_files(tmp_path / "new-run") == []
