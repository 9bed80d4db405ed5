"""YAML configs of ``p2p train`` and ``p2p eval``, validated like the run config.

Unknown keys are errors with their key path; relative paths in a config are read from the
config file's folder. See docs/learning.md for annotated examples.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from p2p_core.bricks import Inventory, WorldSize
from p2p_core.config import PluginChoice, PluginFilter, apply_overrides, read_yaml
from p2p_core.errors import ConfigError
from p2p_core.generation.lexicon import CATEGORIES
from p2p_core.learning.admission import BrickOrder
from p2p_core.learning.splits import SplitFractions
from p2p_core.pydantic_errors import describe

BuildStage = Literal["sequencer", "allocator", "motion_planner", "scheduler", "robot"]
DEFAULT_BUILDABLE_STAGES: tuple[BuildStage, ...] = ("sequencer", "allocator")
TRAIN_ENV_PREFIX = "P2P_TRAIN__"
EVAL_ENV_PREFIX = "P2P_EVAL__"


class _Strict(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")


class FileSource(_Strict):
    """StableText2Brick-format rows a user has locally (.parquet or .jsonl)."""

    kind: Literal["stabletext2brick"] = "stabletext2brick"
    path: str = Field(description="a file, a folder of .parquet/.jsonl files, or a glob")
    limit: int | None = Field(default=None, ge=1, description="read at most this many rows")
    name: str | None = Field(default=None, description="source label in the examples")


class SyntheticSource(_Strict):
    """Structures built by an offline generator from templated captions."""

    kind: Literal["synthetic"] = "synthetic"
    count: int = Field(ge=1, le=1_000_000)
    seed: int = Field(default=0, ge=0)
    generator: PluginChoice = Field(default_factory=lambda: PluginChoice(name="procedural"))
    captions_per_structure: int = Field(default=3, ge=1, le=5)
    categories: tuple[str, ...] = CATEGORIES
    modifier_rate: float = Field(default=0.5, ge=0, le=1)

    @model_validator(mode="after")
    def _known_categories(self) -> SyntheticSource:
        unknown = sorted(set(self.categories) - set(CATEGORIES))
        if unknown:
            raise ValueError(f"unknown categories {unknown}; known: {', '.join(CATEGORIES)}")
        return self


DataSource = Annotated[FileSource | SyntheticSource, Field(discriminator="kind")]


class DataConfig(_Strict):
    sources: list[DataSource] = Field(min_length=1)
    splits: SplitFractions = SplitFractions()
    stability: PluginChoice | None = Field(
        default_factory=lambda: PluginChoice(name="piqp"),
        description="p2p.stability plugin that re-checks every structure; null: not checked",
    )
    max_bricks: int | None = Field(default=None, ge=1)
    workers: int = Field(default=1, ge=1, le=256,
                         description="processes that re-check structures in parallel")
    order: BrickOrder = Field(
        default="keep", description="'raster': rewrite bricks in the published order")
    inventory: Inventory = Inventory()
    world: WorldSize = WorldSize()

    def fingerprint(self) -> str:
        text = json.dumps(self.model_dump(mode="json"), sort_keys=True)
        return hashlib.sha256(text.encode()).hexdigest()[:16]


class TrainConfig(_Strict):
    """``p2p train CONFIG.yaml``."""

    data: DataConfig
    trainer: PluginChoice = Field(default_factory=lambda: PluginChoice(name="causal_lm"))
    out_dir: str = Field(default="runs/train", description="training output folder")
    plugins: PluginFilter = PluginFilter()
    base_dir: str = Field(default=".", description="folder that relative paths start from")


class EvalGenerator(_Strict):
    """One row group of the table: a generator (and its params) under a label."""

    label: str = Field(min_length=1, max_length=80)
    generator: PluginChoice
    set: dict[str, Any] = Field(
        default_factory=dict,
        description="more run-config overrides for this row: key.path -> value")


class EvalConfig(_Strict):
    """``p2p eval CONFIG.yaml``: generators x heads over one prompt set."""

    prompts: list[str] | str = Field(
        description="the prompts, or a text file of them (one a line, # comments)")
    generators: list[EvalGenerator] = Field(min_length=1)
    heads: list[int] = Field(default_factory=lambda: [1, 8], min_length=1)
    config: str | dict[str, Any] | None = Field(
        default=None, description="the run config (a path or a mapping) every row starts from")
    clip: PluginChoice | None = Field(
        default=None, description="a ranker that scores a design against its prompt with a "
        "'clip' term (the clip ranker); null: no CLIP column")
    buildable_stages: list[BuildStage] = Field(
        default_factory=lambda: list(DEFAULT_BUILDABLE_STAGES),
        description="stages that must all be configured and pass for 'robot-buildable'")
    out_dir: str = Field(default="runs/eval")
    base_dir: str = Field(default=".", description="folder that relative paths start from")

    @model_validator(mode="after")
    def _unique(self) -> EvalConfig:
        labels = [g.label for g in self.generators]
        if len(set(labels)) != len(labels):
            raise ValueError("generator labels must be unique")
        if any(k < 1 or k > 64 for k in self.heads) or len(set(self.heads)) != len(self.heads):
            raise ValueError("heads must be distinct numbers from 1 to 64")
        return self

    def prompt_list(self) -> list[str]:
        if isinstance(self.prompts, list):
            found = [p.strip() for p in self.prompts if p.strip()]
        else:
            path = resolve(self.prompts, self.base_dir)
            try:
                lines = path.read_text(encoding="utf-8").splitlines()
            except OSError as exc:
                raise ConfigError(
                    f"prompts: cannot read {path} ({exc.__class__.__name__})") from None
            found = [s for s in (line.strip() for line in lines) if s and not s.startswith("#")]
        if not found:
            raise ConfigError("prompts: no prompt given")
        return found


def resolve(path: str, base_dir: str) -> Path:
    full = Path(path).expanduser()
    return full if full.is_absolute() else Path(base_dir) / full


def _load(model: type[BaseModel], path: Path, prefix: str, environ: Mapping[str, str] | None,
          overrides: Iterable[str]) -> Any:
    data = read_yaml(path)
    # Relative paths of the config start from its folder (or from base_dir, itself
    # relative to that folder).
    data["base_dir"] = str((path.resolve().parent / str(data.get("base_dir", "."))).resolve())
    origins = apply_overrides(data, environ, overrides, env_prefix=prefix)
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        raise ConfigError(describe(exc, str(path), origins=origins)) from None


def load_train_config(path: str | Path, *, environ: Mapping[str, str] | None = None,
                      overrides: Iterable[str] = ()) -> TrainConfig:
    """YAML file, then ``P2P_TRAIN__SECTION__KEY`` variables, then ``--set`` overrides."""
    config: TrainConfig = _load(TrainConfig, Path(path), TRAIN_ENV_PREFIX, environ, overrides)
    return config


def load_eval_config(path: str | Path, *, environ: Mapping[str, str] | None = None,
                     overrides: Iterable[str] = ()) -> EvalConfig:
    """YAML file, then ``P2P_EVAL__SECTION__KEY`` variables, then ``--set`` overrides."""
    config: EvalConfig = _load(EvalConfig, Path(path), EVAL_ENV_PREFIX, environ, overrides)
    return config
