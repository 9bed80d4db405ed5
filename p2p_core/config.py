"""The run configuration: YAML validated by pydantic, unknown keys rejected with their path.

Precedence, lowest first (stated once, here and in ``docs/config.md``):

1. built-in defaults of these models;
2. the YAML file (``--config F``, else ``configs/default.yaml`` semantics);
3. environment variables ``P2P__SECTION__KEY=value`` (``__`` separates levels);
4. command-line overrides ``--set section.key=value``.

Values from 3 and 4 are parsed as YAML scalars/flow collections (``3`` is an int, ``[1,2]`` a
list, ``true`` a bool). A value that is wrong is blamed on the layer that set it (the file,
``P2P__RUN__SEED``, ``--set run.seed=...``). Each plugin owns the model of its ``params``;
those are checked when the plugin is loaded (``p2p check-config`` does so for every stage).
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, ValidationInfo, field_validator

from p2p_core.bricks import Inventory, WorldSize
from p2p_core.errors import ConfigError
from p2p_core.pydantic_errors import blame, describe
from p2p_core.robotics.workcell_settings import WorkcellSettings, workcell_conflict
from p2p_core.safe_yaml import YamlRefused, parse_yaml, read_yaml_file

ENV_PREFIX = "P2P__"


class _Strict(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")


class PluginChoice(_Strict):
    """Which plugin runs a stage, and its own params (checked by the plugin's model)."""

    name: str
    params: dict[str, Any] = Field(default_factory=dict)


class PluginFilter(_Strict):
    allow: list[str] | None = Field(default=None, description="only these names may load")
    deny: list[str] = Field(default_factory=list, description="these names never load")


class TaskRunnerSettings(_Strict):
    """Where the tasks of a flow run: threads (default), processes, or a Dask cluster."""

    kind: Literal["threads", "processes", "dask"] = "threads"
    max_workers: int = Field(default=4, ge=1, le=256)
    dask_address: str | None = Field(
        default=None, description="a Dask scheduler address; none starts a local cluster"
    )


class RunSettings(_Strict):
    seed: int = Field(default=0, ge=0, description="run seed; head k uses seed + k")
    heads: int = Field(default=8, ge=1, le=64, description="parallel generation heads")
    out_dir: str = Field(default="runs", description="parent folder of run folders")
    world: WorldSize = WorldSize()
    max_prompt_chars: int = Field(default=2000, ge=1)
    task_runner: TaskRunnerSettings = TaskRunnerSettings()
    head_processes: bool = Field(
        default=True, description="run the heads of a pure-Python generator (procedural, "
        "mesh) in one worker process per core, not in the task runner's threads, where they "
        "would share one core and their time budgets would buy a fraction of the work")
    head_check_budget_s: float | None = Field(
        default=12.0, gt=0, le=3600,
        description="seconds of the generation stage the heads' build-order checks share: "
        "once they have passed and a head has come back with an order, a head that starts "
        "later keeps its design unchecked (ranked after the checked ones; the chain searches "
        "its order if it gets there); null: every head checks")
    max_candidates_tried: int = Field(
        default=8, ge=1, le=64,
        description="best-ranked candidates taken through the robot chain before giving up "
        "(the first that passes every stage ends the search)",
    )
    reallocations: int = Field(
        default=4, ge=0, le=50,
        description="times the task plan is re-allocated without the choice (arm, grasp, "
        "supply, transfer) motion planning failed on, before the failure stands",
    )


def _default(name: str) -> Any:
    return Field(default_factory=lambda: PluginChoice(name=name))


class P2PConfig(_Strict):
    """The whole configuration. A stage set to ``null`` is skipped (and the chain ends there).

    The defaults are the offline built-in plugins; ``configs/default.yaml`` spells them out.
    """

    # The stage defaults below are the only ones (every command and flow resolves a stage
    # through p2p_core.resolution.resolve); a command that cannot skip a null stage says so
    # in one line (p2p_core.resolution.required). One field per configured stage of the
    # stage table (p2p_core/stage_table.py).

    run: RunSettings = RunSettings()
    inventory: Inventory = Inventory()
    plugins: PluginFilter = PluginFilter()
    generator: PluginChoice | None = _default("procedural")
    ranker: PluginChoice | None = _default("physical")
    stability: PluginChoice | None = _default("piqp")
    sequencer: PluginChoice | None = Field(
        default_factory=lambda: PluginChoice(name="disassembly", params={
            "time_budget_s": 20.0, "small_press": True, "support_from_below_min_layer": 7,
            "place_up_min_layer": 7, "top_hold_min_distance_studs": 16.0})
    )
    # Used when the sequencer finds no order: minimal edits (re-tiling, props) that the same
    # sequencer then judges; null: a design with no order stays unbuildable.
    repairer: PluginChoice | None = _default("retile")
    # The one workcell of the run, handed to the allocator, the motion planner and the robot
    # (docs/workcell.md); declared before them, so that their old ``params.cell`` is checked.
    workcell: WorkcellSettings = WorkcellSettings()
    # The supply follows the cell's mode (auto: single bricks, stations for long sequences
    # or where single bricks do not fit; docs/workcell.md).
    allocator: PluginChoice | None = _default("milp")
    motion_planner: PluginChoice | None = _default("rrtconnect")
    scheduler: PluginChoice | None = _default("tpg")
    robot: PluginChoice | None = _default("pybullet")
    renderer: PluginChoice | None = _default("raster")

    @field_validator("allocator", "robot")
    @classmethod
    def _one_workcell(cls, choice: PluginChoice | None, info: ValidationInfo) -> Any:
        if (conflict := workcell_conflict(str(info.field_name), choice, info.data)):
            raise ValueError(conflict)
        return choice

    def stage_choices(self) -> dict[str, PluginChoice]:
        """Every stage this config runs (not null) -> its choice, in the stage table's order
        (:data:`p2p_core.stage_table.CONFIGURED`: one field above per stage there)."""
        from p2p_core.stage_table import CONFIGURED  # the table imports the artifacts

        return {s: c for s in CONFIGURED if (c := getattr(self, s)) is not None}

    def fingerprint(self) -> str:
        """A stable hash of the effective config, for cache keys and run records."""
        text = json.dumps(self.model_dump(mode="json"), sort_keys=True)
        return hashlib.sha256(text.encode()).hexdigest()[:16]


def read_yaml(path: str | Path) -> dict[str, Any]:
    """A config file's mapping of sections (bounded and JSON-like: :mod:`p2p_core.safe_yaml`)."""
    data = read_yaml_file(path)
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: the config must be a mapping of sections")
    return data


def _deep_merge(base: dict[str, Any], top: dict[str, Any]) -> dict[str, Any]:
    merged = dict(base)
    for key, value in top.items():
        if isinstance(value, dict) and isinstance(merged.get(key), dict):
            merged[key] = _deep_merge(merged[key], value)
        else:
            merged[key] = value
    return merged


def _parse_value(text: str, origin: str) -> Any:
    """An override's value as YAML (``3`` an int, ``[1,2]`` a list); text that is no YAML
    stays the text, but what no config file may hold is refused here too."""
    try:
        return parse_yaml(text)
    except YamlRefused as exc:
        raise ConfigError(f"{origin}: {exc.reason}") from None
    except yaml.YAMLError:
        return text


def set_dotted(data: dict[str, Any], dotted: str, value: Any, origin: str) -> None:
    """Set ``data[a][b][c] = value`` for ``dotted='a.b.c'``, making missing sections."""
    keys = dotted.split(".")
    if not all(keys):
        raise ConfigError(f"{origin}: {dotted!r} is not a key path like 'run.seed'")
    node = data
    for key in keys[:-1]:
        child = node.get(key)
        if child is None:
            child = node[key] = {}
        if not isinstance(child, dict):
            raise ConfigError(f"{origin}: {'.'.join(keys[:-1])} is not a section")
        node = child
    node[keys[-1]] = value


def _shown(text: str, limit: int = 60) -> str:
    return text if len(text) <= limit else text[: limit - 3] + "..."


def override_layers(
    environ: Mapping[str, str], overrides: Iterable[str], *, env_prefix: str = ENV_PREFIX,
    set_label: str = "--set",
) -> list[tuple[str, Any, str]]:
    """The environment's ``PREFIX__A__B`` variables (sorted), then the ``a.b=value``
    overrides, as (key path, value, who set it) in the order they apply."""
    layers = []
    for name, text in sorted(environ.items()):
        if name.startswith(env_prefix) and len(name) > len(env_prefix):
            dotted = name[len(env_prefix):].lower().replace("__", ".")
            origin = f"environment {name}"
            layers.append((dotted, _parse_value(text, origin), origin))
    for item in overrides:
        key, sep, text = item.partition("=")
        origin = f"{set_label} {_shown(item)}"
        if not sep or not key.strip():
            raise ConfigError(f"{origin}: expected key.path=value")
        layers.append((key.strip(), _parse_value(text, origin), origin))
    return layers


def apply_overrides(
    data: dict[str, Any], environ: Mapping[str, str] | None, overrides: Iterable[str], *,
    env_prefix: str = ENV_PREFIX, set_label: str = "--set",
) -> dict[tuple[str, ...], str]:
    """Set every override of :func:`override_layers` in ``data``; returns who set which key
    path (for :func:`p2p_core.pydantic_errors.describe` to blame the right one)."""
    origins: dict[tuple[str, ...], str] = {}
    for dotted, value, origin in override_layers(environ or {}, overrides,
                                                 env_prefix=env_prefix, set_label=set_label):
        set_dotted(data, dotted, value, origin)
        keys = tuple(dotted.split("."))
        for replaced in [k for k in origins if k[: len(keys)] == keys]:
            del origins[replaced]  # a later layer set the whole of it
        origins[keys] = origin
    return origins


def build_config(
    data: Mapping[str, Any] | None = None,
    *,
    environ: Mapping[str, str] | None = None,
    overrides: Iterable[str] = (),
    source: str = "config",
    set_label: str = "--set",
) -> P2PConfig:
    """Merge the layers in the documented order and validate the result; each problem is
    blamed on its layer (``source`` for the data, ``set_label`` for the overrides)."""
    # Overrides may name keys inside a default section (--set sequencer.params.x=1), so the
    # layers are merged onto the defaults' own tree; a section given as null stays null.
    defaults = P2PConfig().model_dump(mode="json")
    merged = _deep_merge(defaults, json.loads(json.dumps(dict(data or {}))))
    origins = apply_overrides(merged, environ, overrides, set_label=set_label)
    try:
        return P2PConfig.model_validate(merged)
    except ValidationError as exc:
        raise ConfigError(describe(exc, source, origins=origins)) from None


@dataclass(frozen=True)
class ConfigSources:
    """Who set what in a built config, for problems found only later (a plugin's name or
    params, checked when it loads): ``source`` (the file) unless an override set the key."""

    source: str
    origins: Mapping[tuple[str, ...], str] = field(default_factory=dict)

    def of(self, *keys: str) -> str:
        return blame(keys, self.origins) or self.source


def config_sources(
    source: str, environ: Mapping[str, str] | None = None, overrides: Iterable[str] = (), *,
    set_label: str = "--set",
) -> ConfigSources:
    """The :class:`ConfigSources` of :func:`build_config` called with the same layers."""
    return ConfigSources(source, apply_overrides({}, environ, overrides, set_label=set_label))


def _leaf_origins(data: Mapping[str, Any], label: str,
                  prefix: tuple[str, ...] = ()) -> dict[tuple[str, ...], str]:
    """Every key path a config mapping sets (its leaves) -> ``label``."""
    origins: dict[tuple[str, ...], str] = {}
    for key, value in data.items():
        path = (*prefix, str(key))
        if isinstance(value, dict) and value:
            origins.update(_leaf_origins(value, label, path))
        else:
            origins[path] = label
    return origins


def _set_origin(origins: dict[tuple[str, ...], str], keys: tuple[str, ...], origin: str) -> None:
    for replaced in [k for k in origins if k[: len(keys)] == keys]:
        del origins[replaced]  # a later layer set the whole of it
    origins[keys] = origin


def build_layered_config(
    files: Sequence[tuple[str, Mapping[str, Any]]],
    *,
    environ: Mapping[str, str] | None = None,
    overrides: Sequence[tuple[str, Iterable[str]]] = (),
) -> tuple[P2PConfig, ConfigSources]:
    """:func:`build_config` with several file layers and several groups of overrides, for a
    command that stacks its own on a job's (``p2p batch --config F --set k=v`` under the job
    file's ``config:`` and each item's ``set:``).

    Lowest first: the defaults; ``files`` as (label, mapping), each deep-merged on the one
    before; the environment's ``P2P__`` variables; ``overrides`` as (label, ``key=value``
    items). A problem is blamed on the layer that set its key last (the first file for
    anything no later layer set), here and in the returned :class:`ConfigSources`."""
    merged = P2PConfig().model_dump(mode="json")
    origins: dict[tuple[str, ...], str] = {}
    source = files[0][0] if files else "defaults"
    for n, (label, data) in enumerate(files):
        plain = json.loads(json.dumps(dict(data)))
        merged = _deep_merge(merged, plain)
        if n:  # the first file is the fallback ``source``: no need to name its keys
            for keys, origin in _leaf_origins(plain, label).items():
                _set_origin(origins, keys, origin)
    for n, (set_label, items) in enumerate(overrides or [("--set", ())]):
        env = (environ or {}) if n == 0 else {}  # the variables sit under the first group
        layers = override_layers(env, items, set_label=set_label)
        for dotted, value, origin in layers:
            set_dotted(merged, dotted, value, origin)
            _set_origin(origins, tuple(dotted.split(".")), origin)
    try:
        config = P2PConfig.model_validate(merged)
    except ValidationError as exc:
        raise ConfigError(describe(exc, source, origins=origins)) from None
    return config, ConfigSources(source, origins)


def load_config(
    path: str | Path | None = None,
    *,
    environ: Mapping[str, str] | None = None,
    overrides: Iterable[str] = (),
) -> P2PConfig:
    data = read_yaml(path) if path is not None else {}
    return build_config(
        data, environ=environ, overrides=overrides, source=str(path) if path else "defaults"
    )


def config_json_schema() -> dict[str, Any]:
    schema = P2PConfig.model_json_schema()
    schema["$schema"] = "https://json-schema.org/draft/2020-12/schema"
    schema["title"] = "p2p configuration"
    return schema
