"""Which plugin runs a stage: the config's choice, or a command-line override of it.

The one rule, everywhere (flows, every CLI command, the instructions): the defaults are
:class:`p2p_core.config.P2PConfig`'s and nowhere else; a stage the config sets to ``null``
is skipped, and a command that cannot do without it says so in one line
(:func:`required`). An override (``p2p stability --solver highs``) replaces the plugin's
name; the config's params go with it where the other plugin has the same keys, and the
ones it has not are dropped with a note (:attr:`Resolved.note`) the command prints.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from p2p_core import registry
from p2p_core.config import P2PConfig, PluginChoice
from p2p_core.errors import ConfigError
from p2p_core.stage_table import CONFIGURED


@dataclass(frozen=True)
class Resolved:
    """The plugin a stage runs (None: the stage is null, skipped) and, when an override
    dropped some of the config's params, a one-line note that says which."""

    stage: str
    choice: PluginChoice | None
    note: str | None = None


def _check_stage(stage: str) -> None:
    if stage not in CONFIGURED:
        raise ConfigError(f"unknown stage {stage!r}; stages are {', '.join(CONFIGURED)}")


def _params_keys(config: P2PConfig, stage: str, name: str) -> set[str]:
    cls = registry.load_class(stage, name, allow=config.plugins.allow, deny=config.plugins.deny)
    return set(registry.params_model(cls).model_fields)


def resolve(config: P2PConfig, stage: str, override: str | None = None, *,
            flag: str | None = None) -> Resolved:
    """The plugin of ``stage``: ``override`` (a command-line name, ``flag`` its option)
    when given, else the config's choice."""
    _check_stage(stage)
    configured: PluginChoice | None = getattr(config, stage)
    if override is None or (configured is not None and configured.name == override):
        return Resolved(stage, configured)
    if configured is None or not configured.params:
        return Resolved(stage, PluginChoice(name=override))
    keys = _params_keys(config, stage, override)
    kept = {k: v for k, v in configured.params.items() if k in keys}
    dropped = sorted(set(configured.params) - keys)
    note = None
    if dropped:
        note = (f"{flag or stage} {override}: the config's {stage} params for "
                f"{configured.name} ({', '.join(dropped)}) do not apply to {override}; "
                + (f"kept {', '.join(sorted(kept))}" if kept else "it runs with its defaults"))
    return Resolved(stage, PluginChoice(name=override, params=kept), note)


def required(resolved: Resolved, flag: str | None = None,
             needed_by: str = "this command") -> PluginChoice:
    """The resolved choice of a stage that ``needed_by`` cannot skip; a null one is a
    :class:`ConfigError` in one line that says how to name one (``flag``: the option)."""
    if resolved.choice is not None:
        return resolved.choice
    stage = resolved.stage
    how = f"give {flag} NAME or " if flag else ""
    raise ConfigError(f"{needed_by} needs a {stage} plugin, but the config sets {stage} to "
                      f"null; {how}set {stage}.name")


def overridden(config: P2PConfig, overrides: Mapping[str, tuple[str, str | None]]
               ) -> tuple[P2PConfig, tuple[str, ...]]:
    """``config`` with each stage in ``overrides`` (stage -> (flag, name or None))
    resolved into it, and the notes of the resolutions (see :func:`resolve`)."""
    update: dict[str, Any] = {}
    notes = []
    for stage, (flag, name) in overrides.items():
        resolved = resolve(config, stage, name, flag=flag)
        update[stage] = resolved.choice
        if resolved.note:
            notes.append(resolved.note)
    return config.model_copy(update=update), tuple(notes)


def with_params(config: P2PConfig, stage: str, params: Mapping[str, Any]) -> P2PConfig:
    """``config`` with ``params`` set in a configured stage's params (a command's own
    options, ``p2p sequence --time-budget``); a null stage stays null."""
    _check_stage(stage)
    choice: PluginChoice | None = getattr(config, stage)
    if choice is None or not params:
        return config
    merged = PluginChoice(name=choice.name, params={**choice.params, **params})
    return config.model_copy(update={stage: merged})
