"""The base of every typed artifact: frozen, strict, versioned, exact JSON round trip."""

from __future__ import annotations

from pathlib import Path
from typing import Any, ClassVar, Self

from pydantic import BaseModel, ConfigDict, ValidationError

from p2p_core.bounded import loads_json, read_regular_file
from p2p_core.errors import FormatError, SchemaVersionError
from p2p_core.pydantic_errors import describe

# A motion plan of a large design is tens of MB; the bound only stops an endless read (a
# file symlinked to /dev/zero) and a file that could never fit in memory.
MAX_ARTIFACT_BYTES = 1024 * 1024 * 1024


class Artifact(BaseModel):
    """A stage's output. Subclasses set ``kind`` (a Literal) and ``SCHEMA_VERSION``.

    Named *artifact* in our docs; Prefect's UI artifacts are a different thing and are only
    made from these by the flows.
    """

    model_config = ConfigDict(frozen=True, extra="forbid")
    SCHEMA_VERSION: ClassVar[int] = 1

    schema_version: int = 1

    @classmethod
    def from_json_text(cls, text: str, *, source: str = "<input>") -> Self:
        # nesting, integer digits, finite numbers and text bounded as for design files
        return cls.from_dict(loads_json(text, source=source), source=source)

    @classmethod
    def from_dict(cls, raw: Any, *, source: str = "<input>") -> Self:
        if not isinstance(raw, dict):
            raise FormatError(f"expected a JSON object for {cls.__name__}", file=source)
        kind = raw.get("kind", cls.model_fields["kind"].default)
        if kind != cls.model_fields["kind"].default:
            raise FormatError(
                f"this file holds a {repr(kind)[:60]}, not a {cls.__name__}", file=source
            )
        version = raw.get("schema_version", cls.SCHEMA_VERSION)
        if version != cls.SCHEMA_VERSION:
            raise SchemaVersionError(
                f"{source}: {cls.__name__} schema version {version} is not readable by this "
                f"p2p (it reads version {cls.SCHEMA_VERSION}); regenerate the file"
            )
        try:
            return cls.model_validate(raw)
        except ValidationError as exc:
            raise FormatError(describe(exc), file=source) from None

    @classmethod
    def load(cls, path: str | Path) -> Self:
        path = Path(path)
        data = read_regular_file(path, MAX_ARTIFACT_BYTES)  # a FIFO or device is refused
        try:
            text = data.decode("utf-8")
        except UnicodeDecodeError as exc:
            raise FormatError(f"not UTF-8 text (byte {exc.start})", file=str(path)) from None
        return cls.from_json_text(text, source=str(path))

    def to_json_text(self) -> str:
        return self.model_dump_json(indent=1)

    def save(self, path: str | Path) -> Path:
        from p2p_core.atomic import write_text_atomic

        return write_text_atomic(Path(path), self.to_json_text() + "\n")

