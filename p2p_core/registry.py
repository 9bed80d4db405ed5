"""Plugin discovery through entry points: the one place that names every group.

Built-in plugins register through exactly the same groups as an outside package would, in
its own ``pyproject.toml``::

    [project.entry-points."p2p.stability"]
    my-solver = "my_package.solver:MySolver"

A plugin class has a ``Params`` pydantic model (its own config) and is built as
``PluginClass(params)``. When it loads, the class is checked against its stage's Protocol
(the stage table's, :mod:`p2p_core.stage_table`): one that lacks a method of it fails then,
with a :class:`PluginNotFoundError` naming the plugin, its group and the missing methods,
not later in the middle of a run. Optional attribute ``API_VERSION`` (default 1): a plugin
built for another API version fails to load the same way (a
:class:`PluginNotFoundError` that names both versions); it is never used.
"""

from __future__ import annotations

import difflib
import inspect
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from importlib.metadata import EntryPoint, entry_points
from typing import Any, Generic, Protocol

from pydantic import BaseModel, ConfigDict, ValidationError

from p2p_core.errors import ConfigError, PluginNotFoundError
from p2p_core.pydantic_errors import describe
from p2p_core.stage_table import STAGES

API_VERSION = 1

# stage -> entry-point group, from the stage table (p2p_core/stage_table.py)
GROUPS: dict[str, str] = {spec.name: spec.group for spec in STAGES}


class NoParams(BaseModel):
    """Params of a plugin that has no settings."""

    model_config = ConfigDict(frozen=True, extra="forbid")


@dataclass(frozen=True)
class PluginInfo:
    name: str
    group: str
    target: str
    distribution: str
    version: str


def _group_name(stage_or_group: str) -> str:
    if stage_or_group in GROUPS:
        return GROUPS[stage_or_group]
    if stage_or_group in GROUPS.values():
        return stage_or_group
    raise ConfigError(
        f"unknown plugin stage {stage_or_group!r}; stages are {', '.join(GROUPS)}"
    )


def _entry_points(group: str) -> list[EntryPoint]:
    seen: dict[str, EntryPoint] = {}
    for ep in entry_points(group=group):
        seen.setdefault(ep.name, ep)
    return sorted(seen.values(), key=lambda ep: ep.name)


def _allowed(name: str, allow: Iterable[str] | None, deny: Iterable[str]) -> bool:
    allow_list = list(allow) if allow is not None else None
    return name not in set(deny) and (allow_list is None or name in allow_list)


def installed(
    stage_or_group: str | None = None,
    *,
    allow: Iterable[str] | None = None,
    deny: Iterable[str] = (),
) -> list[PluginInfo]:
    """Every installed plugin (of one stage, or all), filtered by allow/deny lists."""
    groups = [_group_name(stage_or_group)] if stage_or_group else list(GROUPS.values())
    deny = tuple(deny)
    found = []
    for group in groups:
        for ep in _entry_points(group):
            if not _allowed(ep.name, allow, deny):
                continue
            dist = ep.dist
            found.append(
                PluginInfo(
                    name=ep.name,
                    group=group,
                    target=ep.value,
                    distribution=dist.metadata["Name"] if dist else "?",
                    version=dist.version if dist else "?",
                )
            )
    return found


def installed_entry(
    stage_or_group: str,
    name: str,
    *,
    allow: Iterable[str] | None = None,
    deny: Iterable[str] = (),
) -> EntryPoint:
    """The entry point of plugin ``name``, not yet imported; unknown names list what is
    installed (and the closest name)."""
    group = _group_name(stage_or_group)
    deny = tuple(deny)
    candidates = {ep.name: ep for ep in _entry_points(group) if _allowed(ep.name, allow, deny)}
    if name not in candidates:
        names = sorted(candidates)
        close = difflib.get_close_matches(name, names, n=1)
        hint = f"; did you mean {close[0]!r}?" if close else ""
        blocked = " (it is excluded by the allow/deny lists)" if name in {
            ep.name for ep in _entry_points(group)
        } else ""
        raise PluginNotFoundError(
            f"no {group} plugin named {name!r}{blocked}; installed: "
            f"{', '.join(names) or '(none)'}{hint}"
        )
    return candidates[name]


def load_class(
    stage_or_group: str,
    name: str,
    *,
    allow: Iterable[str] | None = None,
    deny: Iterable[str] = (),
) -> type[Any]:
    """The plugin class registered as ``name``; unknown names list what is installed."""
    group = _group_name(stage_or_group)
    entry = installed_entry(stage_or_group, name, allow=allow, deny=deny)
    try:
        cls = entry.load()
    except (ImportError, AttributeError) as exc:
        raise PluginNotFoundError(
            f"{group} plugin {name!r} is installed but cannot be imported: {exc}"
        ) from None
    version = getattr(cls, "API_VERSION", API_VERSION)
    if version != API_VERSION:
        raise PluginNotFoundError(
            f"{group} plugin {name!r} was built for plugin API {version}, this p2p has "
            f"{API_VERSION}"
        )
    check_protocol(cls, group, name)
    return cls  # type: ignore[no-any-return]


def protocol_methods(protocol: type) -> tuple[str, ...]:
    """The public methods a class must have to satisfy ``protocol`` (its own and those of
    the Protocols it extends)."""
    names: dict[str, None] = {}
    for base in protocol.__mro__:
        if base in (object, Protocol, Generic) or not getattr(base, "_is_protocol", False):
            continue
        names.update((n, None) for n, v in vars(base).items()
                     if inspect.isfunction(v) and not n.startswith("_"))
    return tuple(names)


def check_protocol(cls: type[Any], group: str, name: str) -> None:
    """Refuse a plugin class without every method of its stage's Protocol."""
    stage = next((s for s in STAGES if s.group == group), None)
    if stage is None:
        return
    missing = [m for m in protocol_methods(stage.protocol) if not callable(getattr(cls, m, None))]
    if missing:
        raise PluginNotFoundError(
            f"{group} plugin {name!r} ({getattr(cls, '__qualname__', cls)}) is not a "
            f"{stage.protocol.__name__}: it has no {', '.join(missing)} method"
            f"{'s' if len(missing) > 1 else ''}")


def params_model(cls: type[Any]) -> type[BaseModel]:
    model = getattr(cls, "Params", NoParams)
    if not (isinstance(model, type) and issubclass(model, BaseModel)):
        raise PluginNotFoundError(f"plugin {cls.__name__}.Params is not a pydantic model")
    return model


def validate_params(
    cls: type[Any], params: dict[str, Any], *, where: str, source: str | None = None,
    origins: Mapping[tuple[str, ...], str] | None = None,
) -> BaseModel:
    """The plugin's own params model, built from config; errors name the key path, and the
    file (``source``) or override (``origins``, by key path) that set it."""
    try:
        return params_model(cls).model_validate(params)
    except ValidationError as exc:
        raise ConfigError(describe(exc, source, prefix=(*where.split("."), "params"),
                                   origins=origins)) from None


def accepted(cls: type[Any], offered: Mapping[str, Any]) -> dict[str, Any]:
    """The keyword arguments of ``offered`` that ``cls``'s constructor takes by name."""
    try:
        parameters = inspect.signature(cls).parameters
    except (TypeError, ValueError):  # a constructor Python cannot describe takes none
        return {}
    named = {p.name for p in parameters.values()
             if p.kind in (p.KEYWORD_ONLY, p.POSITIONAL_OR_KEYWORD)}
    return {key: value for key, value in offered.items() if key in named}


def create(
    stage_or_group: str,
    name: str,
    params: dict[str, Any] | None = None,
    *,
    allow: Iterable[str] | None = None,
    deny: Iterable[str] = (),
    inject: Mapping[str, Callable[[], Any]] | None = None,
) -> Any:
    """Load, validate params, and instantiate a plugin. ``inject``: other stages' plugins
    (stage -> a call that builds it), each built and handed to a constructor that takes
    that stage's name as a keyword (``PhysicalRanker(params, stability=checker)``)."""
    cls = load_class(stage_or_group, name, allow=allow, deny=deny)
    validated = validate_params(cls, params or {}, where=stage_or_group)
    given = {key: build() for key, build in accepted(cls, inject or {}).items()}
    return cls(validated, **given)
