"""The run's one workcell, as the config names it: the ``workcell:`` section.

``workcell: {cell: gp4_dual}`` (a shipped cell's name, or the path of a cell YAML; null: the
default cell shipped with p2p) is read once per run and handed to the allocator, the motion
planner and the robot backend (:mod:`p2p_core.robotics.run_workcell`).

Configs written before the section existed set the cell in the ``milp`` allocator's params
and the ``pybullet`` robot's params (``cell``). Those keys still work: they are read in place
of the section, with a deprecation warning. Two of them naming different cells (or one
naming another cell than the section) is refused when the config is built, naming the keys,
instead of failing at motion planning, where the task plan and the collision world disagree.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from pydantic import BaseModel, ConfigDict, Field

from p2p_core.robotics.cell_files import cell_reference_path

# The built-in plugins whose params named the cell before the section: stage -> plugin name.
LEGACY_CELL_PARAMS = {"allocator": "milp", "robot": "pybullet"}


class WorkcellSettings(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")

    cell: str | None = Field(
        default=None, min_length=1,
        description="the workcell of the run: a cell YAML path, or the name of a cell "
        "shipped with p2p (gp4_dual); null: the default, gp4_dual")


def legacy_cell(stage: str, choice: Any) -> str | None:
    """The cell a stage's params name the old way (``params.cell`` of ``milp`` or
    ``pybullet``), else None."""
    if choice is None or choice.name != LEGACY_CELL_PARAMS.get(stage):
        return None
    value = choice.params.get("cell")
    return value if isinstance(value, str) else None


def workcell_conflict(stage: str, choice: Any, earlier: Mapping[str, Any]) -> str | None:
    """Why ``stage``'s legacy cell disagrees with the section or another stage's legacy
    cell among the ``earlier`` validated fields of the config; None when all agree."""
    mine = legacy_cell(stage, choice)
    if mine is None:
        return None
    section = earlier.get("workcell")
    others = [(f"{s}.params.cell", legacy_cell(s, earlier.get(s)))
              for s in LEGACY_CELL_PARAMS if s != stage]
    if isinstance(section, WorkcellSettings):
        others.insert(0, ("workcell.cell", section.cell))
    for key, other in others:
        if other is not None and cell_reference_path(other) != cell_reference_path(mine):
            return (f"{stage}.params.cell ({mine}) and {key} ({other}) name different "
                    "workcells; a run has one: set it once, in workcell.cell")
    return None
