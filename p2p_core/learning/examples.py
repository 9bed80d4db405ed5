"""The one training format: a caption, the brick text of its structure, and provenance.

Every source (a StableText2Brick file, our synthetic generator) becomes
:class:`RawStructure` rows; rows that pass re-validation become :class:`TrainingExample`
records, one per caption, written as JSON Lines (one ``model_dump_json`` a line).
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError

from p2p_core.atomic import write_text_atomic
from p2p_core.errors import FormatError
from p2p_core.pydantic_errors import describe

Split = Literal["train", "validation", "test"]
SPLITS: tuple[Split, ...] = ("train", "validation", "test")


@dataclass(frozen=True)
class RawStructure:
    """One structure as a source gives it, not yet checked.

    ``bricks`` is BrickGPT text (``2x4 (3,5,0)`` a line) exactly as read; ``group_id`` is
    what keeps related structures in one split (the object a structure was made from, when
    the source says), ``None`` meaning the structure is its own group.
    """

    structure_id: str
    bricks: str
    captions: tuple[str, ...]
    source: str
    category: str | None = None
    group_id: str | None = None
    license: str | None = None


class TrainingExample(BaseModel):
    """One (caption, structure) pair of the training set."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    caption: str = Field(min_length=1)
    bricks: str = Field(min_length=1, description="brick text, one brick a line")
    source: str
    structure_id: str
    group_id: str = Field(description="split key: every example of a group is in one split")
    category: str | None = None
    split: Split
    n_bricks: int = Field(ge=1)
    license: str | None = None


def write_examples(path: Path, examples: Iterable[TrainingExample]) -> int:
    """Write JSON Lines atomically; returns the number of examples written."""
    lines = [example.model_dump_json() for example in examples]
    write_text_atomic(path, "".join(line + "\n" for line in lines))
    return len(lines)


def read_examples(path: Path) -> Iterator[TrainingExample]:
    """Read a file written by :func:`write_examples`; a bad line is a FormatError."""
    with path.open(encoding="utf-8") as handle:
        for number, line in enumerate(handle, start=1):
            if not line.strip():
                continue
            try:
                yield TrainingExample.model_validate_json(line)
            except ValidationError as exc:
                raise FormatError(describe(exc), file=str(path), line=number) from None
