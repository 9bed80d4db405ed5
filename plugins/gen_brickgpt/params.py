"""Settings of the ``brickgpt`` generator, with the published defaults (``BrickGPTConfig``)."""

from __future__ import annotations

from typing import Literal

from pydantic import Field, field_validator

from p2p_core.learning.prompt_format import check_template
from p2p_core.repair.buildability import BuildabilityParams
from p2p_plugins.gen_brickgpt.prompt import (
    PLAIN_TEMPLATE,
    PUBLISHED_INSTRUCTION,
    PUBLISHED_SYSTEM_PROMPT,
)

PUBLISHED_MODEL = "AvaLovelace/BrickGPT"


class BrickGPTParams(BuildabilityParams):
    """``generator.params`` of ``generator: {name: brickgpt}``; see docs/brickgpt.md."""

    # -- the model -------------------------------------------------------------------------
    model: str = Field(
        default=PUBLISHED_MODEL,
        description="local folder or Hugging Face hub id: a merged causal LM, or a LoRA "
        "adapter (folder with adapter_config.json; needs the 'llm' extra)",
    )
    base_model: str | None = Field(
        default=None,
        description="for an adapter: folder or hub id of its base model, instead of the "
        "base_model_name_or_path written in adapter_config.json",
    )
    revision: str | None = Field(default=None, description="hub branch, tag or commit")
    device: Literal["auto", "cpu", "cuda", "mps"] = "auto"
    dtype: Literal["auto", "float32", "bfloat16", "float16"] = Field(
        default="auto", description="'auto' keeps the dtype the checkpoint was saved in"
    )

    # -- the prompt ------------------------------------------------------------------------
    system_prompt: str = PUBLISHED_SYSTEM_PROMPT
    instruction: str = Field(
        default=PUBLISHED_INSTRUCTION,
        description="user message; {sizes} becomes the inventory's sizes, {prompt} the prompt",
    )
    use_chat_template: bool = Field(
        default=True, description="use the tokenizer's chat template when it has one"
    )
    plain_template: str = Field(
        default=PLAIN_TEMPLATE,
        description="prompt layout without a chat template; fields {system} and {user}",
    )

    # -- decoding --------------------------------------------------------------------------
    temperature: float = Field(default=0.6, gt=0)
    temperature_increase: float = Field(
        default=0.01, ge=0, description="added after each already-rejected brick"
    )
    max_temperature: float = Field(default=2.0, gt=0)
    top_k: int | None = Field(default=None, ge=1, description="among grammar-allowed tokens")
    top_p: float = Field(default=1.0, gt=0, le=1, description="among grammar-allowed tokens")
    max_bricks: int = Field(default=2000, ge=1)
    max_brick_rejections: int = Field(
        default=500, ge=1, description="rejections of one brick before the head stops"
    )
    max_regenerations: int = Field(
        default=100, ge=0, description="stability rollbacks followed by regeneration; 0: none"
    )

    buildability_resamples: int = Field(
        default=8, ge=0, description="with ``buildable``: times the design is cut before the "
        "first brick the cell cannot place, that brick forbidden there and the rest "
        "resampled by the model, before the remaining bricks are re-tiled")

    @field_validator("instruction")
    @classmethod
    def _instruction_fields(cls, value: str) -> str:
        return check_template(value, allowed={"sizes", "prompt"}, required={"prompt"})

    @field_validator("plain_template")
    @classmethod
    def _plain_fields(cls, value: str) -> str:
        return check_template(value, allowed={"system", "user"}, required={"user"})

