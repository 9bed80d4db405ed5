"""Stage results as JSON with a type tag from an allow-list, never pickle.

Prefect's own serializers will not do for a cache anyone may write to: ``pickle`` runs code
on load, and the ``json`` one instantiates any importable class a ``__class__`` key names.
This one writes ``{"type": TAG, "value": ...}`` where TAG is a p2p artifact (validated by its
own pydantic model on load), ``bytes`` (a picture), ``list``/``tuple`` of those, or ``none``.
Anything else is refused on write, and on load is a :class:`CacheEntryError` (see
cache_index.py: a cache miss, never code).
"""

from __future__ import annotations

import base64
import binascii
import json
from typing import Any, ClassVar

from prefect.serializers import Serializer
from pydantic import Field

from p2p_core.artifact import Artifact
from p2p_core.artifacts import (
    AssemblySequence,
    Candidate,
    ExecutionReport,
    MotionPlan,
    Ranking,
    RepairReport,
    StabilityReport,
    TaskPlan,
    TemporalPlanGraph,
)
from p2p_core.bricks import BrickDesign
from p2p_core.errors import CacheEntryError, P2PError

SERIALIZER_TYPE = "p2p-artifact-json"
ARTIFACT_TYPES: dict[str, type[Artifact]] = {
    cls.__name__: cls
    for cls in (Candidate, Ranking, StabilityReport, AssemblySequence, RepairReport, TaskPlan,
                MotionPlan, TemporalPlanGraph, ExecutionReport, BrickDesign)
}


def encode(value: Any) -> dict[str, Any]:
    """The tagged JSON form of a result; a TypeError for anything off the allow-list."""
    if value is None:
        return {"type": "none"}
    if isinstance(value, bytes):
        return {"type": "bytes", "value": base64.b64encode(value).decode("ascii")}
    if ARTIFACT_TYPES.get(type(value).__name__) is type(value):  # exactly, no subclass
        return {"type": type(value).__name__, "value": value.model_dump(mode="json")}
    if isinstance(value, list | tuple):
        return {"type": type(value).__name__, "value": [encode(v) for v in value]}
    raise TypeError(f"{type(value).__name__} is not a p2p artifact the stage cache stores")


def decode(node: Any, where: str = "result") -> Any:
    """The result a tagged node stands for, validated; CacheEntryError for anything else."""
    if not isinstance(node, dict) or not isinstance(node.get("type"), str):
        raise CacheEntryError(f"{where}: not a tagged p2p cache value")
    tag, value = node["type"], node.get("value")
    if set(node) - {"type", "value"}:
        raise CacheEntryError(f"{where}: unexpected keys {sorted(set(node) - {'type', 'value'})}")
    if tag == "none" and "value" not in node:
        return None
    if tag == "bytes" and isinstance(value, str):
        try:
            return base64.b64decode(value, validate=True)
        except binascii.Error:
            raise CacheEntryError(f"{where}: bytes that are not base64") from None
    if tag in ("list", "tuple") and isinstance(value, list):
        items = [decode(v, f"{where}[{i}]") for i, v in enumerate(value)]
        return items if tag == "list" else tuple(items)
    if tag in ARTIFACT_TYPES:
        try:
            return ARTIFACT_TYPES[tag].from_dict(value, source=where)
        except P2PError as exc:  # FormatError, SchemaVersionError: not this code's artifact
            raise CacheEntryError(f"not a valid {tag}: {exc}") from None
    raise CacheEntryError(f"{where}: type {tag[:40]!r} is not one the stage cache stores")


class ArtifactJSONSerializer(Serializer):
    """Prefect result serializer of p2p's stage results (see the module's text)."""

    type: str = Field(default=SERIALIZER_TYPE, frozen=True)
    FORMAT: ClassVar[int] = 1

    def dumps(self, obj: Any) -> bytes:
        envelope = {"p2p_cache": self.FORMAT, "result": encode(obj)}
        return json.dumps(envelope, separators=(",", ":"), allow_nan=False).encode()

    def loads(self, blob: bytes) -> Any:
        try:
            envelope = json.loads(blob)
        except (ValueError, RecursionError):  # not JSON, not UTF-8, or nested without end
            raise CacheEntryError("not a JSON cache entry") from None
        if not isinstance(envelope, dict) or set(envelope) != {"p2p_cache", "result"} \
                or envelope["p2p_cache"] != self.FORMAT:
            raise CacheEntryError(f"not a p2p cache entry of format {self.FORMAT}")
        try:
            return decode(envelope["result"])
        except RecursionError:
            raise CacheEntryError("a cache entry nested without end") from None
