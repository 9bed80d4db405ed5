"""The skill sets every stage reads alike (p2p_core.robotics.skill_sets)."""

from __future__ import annotations

from typing import get_args

from p2p_core.artifacts.taskplan import SkillName
from p2p_core.robotics import skills
from p2p_core.robotics.skill_sets import (
    DWELL_SKILLS,
    FROM_ABOVE_SKILLS,
    PERCEPTION_SKILLS,
    SUPPORT_SKILLS,
)


def test_every_set_names_task_plan_skills_once() -> None:
    names = set(get_args(SkillName))
    for group in (PERCEPTION_SKILLS, DWELL_SKILLS, SUPPORT_SKILLS, FROM_ABOVE_SKILLS):
        assert set(group) <= names
        assert len(set(group)) == len(group)


def test_a_dwell_is_a_perception_check_or_a_wait_and_no_skill_both_dwells_and_supports() -> None:
    assert set(DWELL_SKILLS) == {*PERCEPTION_SKILLS, "wait"}
    assert not set(DWELL_SKILLS) & set(SUPPORT_SKILLS)
    assert "support_top" in FROM_ABOVE_SKILLS and "support_bottom" not in FROM_ABOVE_SKILLS


def test_the_perception_checks_are_still_importable_beside_the_skill_patterns() -> None:
    assert skills.PERCEPTION_SKILLS is PERCEPTION_SKILLS
