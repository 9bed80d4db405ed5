"""Batch jobs: many prompts or designs in one YAML file, validated like any config.

```yaml
config: configs/default.yaml      # a path (relative to the job file) or a mapping; optional
concurrency: 2
items:
  - {id: chair, prompt: "a red armchair", seed: 3}
  - {design: designs/tower.ldr, set: {run.heads: 2}}
```
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from p2p_core.config import read_yaml
from p2p_core.errors import ConfigError
from p2p_core.pydantic_errors import describe


class BatchItem(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")

    id: str | None = Field(default=None, pattern=r"^[A-Za-z0-9_.\-]{1,64}$")
    prompt: str | None = None
    design: str | None = None
    seed: int | None = Field(default=None, ge=0)
    set: dict[str, Any] = Field(default_factory=dict, description="key.path -> value")

    @model_validator(mode="after")
    def _one_input(self) -> BatchItem:
        if (self.prompt is None) == (self.design is None):
            raise ValueError("give exactly one of 'prompt' or 'design'")
        return self

    def overrides(self) -> list[str]:
        pairs = [f"{key}={_yaml_scalar(value)}" for key, value in self.set.items()]
        if self.seed is not None:
            pairs.append(f"run.seed={self.seed}")
        return pairs


def _yaml_scalar(value: Any) -> str:
    import json

    return json.dumps(value)


class BatchJob(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")

    items: list[BatchItem] = Field(min_length=1)
    config: str | dict[str, Any] | None = None
    concurrency: int = Field(default=1, ge=1, le=64)

    @model_validator(mode="after")
    def _unique_ids(self) -> BatchJob:
        ids = [item.id for item in self.items if item.id]
        duplicates = sorted({i for i in ids if ids.count(i) > 1})
        if duplicates:
            raise ValueError(f"duplicate item id {duplicates[0]!r}")
        return self

    def item_ids(self) -> list[str]:
        return [item.id or f"item-{n:04d}" for n, item in enumerate(self.items)]


def load_batch_job(path: str | Path) -> BatchJob:
    path = Path(path)
    data = read_yaml(path)
    try:
        return BatchJob.model_validate(data)
    except ValidationError as exc:
        raise ConfigError(describe(exc, str(path))) from None
