"""The booklet's pictures, drawn by a renderer plugin (through the registry): the cover and
one step picture per step (the bricks standing after it, the new one in colour)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from p2p_core.bricks import BrickDesign
from p2p_core.config import P2PConfig
from p2p_core.instructions import InstructionBooklet
from p2p_core.resolution import resolve
from p2p_flows.stages import Stages

PICTURE_RENDERER = "raster"
COVER_SIZE = 720
STEP_SIZE = 360


@dataclass(frozen=True)
class Pictures:
    cover: bytes
    steps: tuple[bytes, ...]  # one PNG per booklet step, in step order


def picture_renderer(config: P2PConfig) -> Any:
    """The configured renderer when it draws PNG pictures, else (null, or a viewer) the
    built-in raster one: a booklet's pages need pictures."""
    stages = Stages(config)
    if stages.enabled("renderer"):
        plugin = stages.plugin("renderer")
        if getattr(plugin, "media_type", "") == "image/png":
            return plugin
    raster = resolve(config, "renderer", PICTURE_RENDERER).choice
    return Stages(config.model_copy(update={"renderer": raster})).plugin("renderer")


def build_order(design: BrickDesign, booklet: InstructionBooklet) -> list[int]:
    """Fixed (base) bricks first, then the steps: what stands after each step."""
    fixed = [k for k, b in enumerate(design.bricks) if b.fixed]
    return fixed + [step.brick for step in booklet.steps]


def draw_pictures(
    design: BrickDesign, booklet: InstructionBooklet, renderer: Any,
    *, cover_size: int = COVER_SIZE, step_size: int = STEP_SIZE,
) -> Pictures:
    order = build_order(design, booklet)
    steps = tuple(
        renderer.render(design, size=step_size, highlight=step.brick, order=order)
        for step in booklet.steps
    )
    return Pictures(cover=renderer.render(design, size=cover_size), steps=steps)
