"""gddl.plan.physics (how many planned grasps the plan job replays in MuJoCo) and
gddl.plan.workers (how many processes a plan runs on)."""
from __future__ import annotations

import pytest

from server.settings import MAX_PHYSICS, MAX_WORKERS, parse_options


@pytest.mark.parametrize("value, expected, warned", [
    (3, 3, False), ("2", 2, False), (0, 0, False), (-1, 0, True), (10**9, MAX_PHYSICS, True),
    ("all", 0, True), (1.5, 0, True)])
def test_plan_physics_is_validated(value, expected, warned):
    settings, warnings = parse_options({"plan": {"physics": value}})
    assert settings.physics == expected
    assert bool(warnings) == warned and all("gddl.plan.physics" in w for w in warnings)


def test_plan_physics_defaults_to_none_and_keeps_the_previous_value():
    assert parse_options({})[0].physics == 0
    previous = parse_options({"plan": {"physics": 4}})[0]
    assert parse_options({"plan": {"samples": 10}}, previous)[0].physics == 4


@pytest.mark.parametrize("value, expected, warned", [
    (2, 2, False), ("4", 4, False), (0, 1, True), (10**6, MAX_WORKERS, True), ("many", 1, True)])
def test_plan_workers_is_validated_and_defaults_to_one(value, expected, warned):
    assert parse_options({})[0].workers == 1
    settings, warnings = parse_options({"plan": {"workers": value}})
    assert settings.workers == expected
    assert bool(warnings) == warned and all("gddl.plan.workers" in w for w in warnings)
