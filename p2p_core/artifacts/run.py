"""A run folder's table of contents."""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field

from p2p_core.artifact import Artifact


class Fallback(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")
    candidate: int
    stage: str
    reason: str


class RunSummary(Artifact):
    kind: Literal["RunSummary"] = "RunSummary"
    run_dir: str
    prompt: str | None = None
    design_file: str | None = None
    design_sha256: str | None = Field(default=None, description="sha256 of the design file's "
                                      "bytes the run started from (a batch resume runs an "
                                      "edited file again)")
    seed: int = 0
    config_hash: str = ""
    status: Literal["completed", "failed", "partial"]
    best: int | None = None
    stable: bool | None = Field(default=None, description="the best design's verdict")
    buildable: bool = False
    simulated: bool | None = None
    repaired: bool | None = Field(default=None, description="the best design is the "
                                  "repairer's edit of the one generated or given (the "
                                  "original stays in the run folder)")
    files: dict[str, str] = Field(default_factory=dict, description="role -> relative path")
    times_s: dict[str, float] = Field(default_factory=dict)
    fallbacks: tuple[Fallback, ...] = ()
    error: str | None = None
    flow_run_id: str | None = Field(default=None, description="the Prefect flow run, if any")
