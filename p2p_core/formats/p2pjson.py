"""p2p JSON: ``{"bricks": [{"h","w","x","y","z"[,"fixed"][,"color"]}], "source", ...}``.

Optional top-level keys: ``source``, ``license``, ``meta``, ``world``, ``kind``,
``schema_version``.
"""

from __future__ import annotations

import json
from typing import Any

from pydantic import ValidationError

from p2p_core.bounded import loads_json
from p2p_core.bricks import Brick, BrickDesign
from p2p_core.errors import FormatError, SchemaVersionError
from p2p_core.formats.limits import MAX_BRICKS, make_brick, too_many_bricks

TOP_LEVEL_KEYS = {"kind", "schema_version", "bricks", "world", "source", "license", "meta"}


def parse_json(
    text: str, *, source: str = "<input>", max_bricks: int = MAX_BRICKS
) -> BrickDesign:
    """A design from p2p JSON text, within the bounds of :mod:`p2p_core.bounded` (nesting,
    numbers, text) and ``max_bricks``."""
    raw = loads_json(text, source=source)
    if not isinstance(raw, dict) or "bricks" not in raw:
        raise FormatError('expected a JSON object with a "bricks" list', file=source)
    unknown = sorted(set(raw) - TOP_LEVEL_KEYS)
    if unknown:
        raise FormatError(f"unknown top-level key {unknown[0]!r}", file=source)
    if raw.get("kind", "BrickDesign") != "BrickDesign":
        raise FormatError(f"this file holds a {_short(raw['kind'])}, not a design", file=source)
    if raw.get("schema_version", BrickDesign.SCHEMA_VERSION) != BrickDesign.SCHEMA_VERSION:
        raise SchemaVersionError(
            f"{source}: design schema version {_short(raw['schema_version'])} is not readable "
            f"by this p2p (it reads version {BrickDesign.SCHEMA_VERSION})"
        )
    bricks_raw = raw["bricks"]
    if not isinstance(bricks_raw, list):
        raise FormatError('"bricks" must be a list', file=source)
    if len(bricks_raw) > max_bricks:
        raise too_many_bricks(max_bricks, source=source)
    bricks = tuple(_brick(item, index, source) for index, item in enumerate(bricks_raw))
    try:
        return BrickDesign(
            bricks=bricks,
            world=raw.get("world"),
            source=raw.get("source"),
            license=raw.get("license"),
            meta=raw.get("meta") or {},
        )
    except ValidationError as exc:
        first = exc.errors()[0]
        where = ".".join(str(p) for p in first["loc"])
        raise FormatError(f"{where}: {first['msg']}", file=source) from None


def _brick(item: Any, index: int, source: str) -> Brick:
    if not isinstance(item, dict):
        raise FormatError(f"brick {index}: expected an object like {{\"h\":2,...}}", file=source)
    return make_brick(item, label=f"brick {index}", source=source)


def _short(value: Any) -> str:
    """A value of the file shown in a message: one short line whatever the file holds."""
    return repr(value)[:60]


def format_json(design: BrickDesign) -> str:
    data: dict[str, Any] = {"kind": design.kind, "schema_version": design.schema_version}
    for key in ("source", "license"):
        value = getattr(design, key)
        if value is not None:
            data[key] = value
    if design.world is not None:
        data["world"] = design.world.model_dump()
    if design.meta:
        data["meta"] = design.meta
    data["bricks"] = [b.model_dump(exclude_defaults=True) | _coords(b) for b in design.bricks]
    return json.dumps(data, indent=1) + "\n"


def _coords(brick: Brick) -> dict[str, int]:
    # exclude_defaults would drop a zero coordinate; coordinates are always written.
    return {"h": brick.h, "w": brick.w, "x": brick.x, "y": brick.y, "z": brick.z}
