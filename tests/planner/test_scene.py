"""The scene export poses the hand as simulated: every contact lies on the surface of
its hand link's part, mimic joints included (a gripper jaw that stopped on its own)."""
from __future__ import annotations

import numpy as np
import pytest

from planner.plan import plan
from planner.results.scene import hand_parts, scene_json

from .workspace import analysis_of, problem_of


def distance_to_box(point: np.ndarray, pose: np.ndarray, size) -> float:
    local = (point - pose[:3, 3]) @ pose[:3, :3]
    q = np.abs(local) - 0.5 * np.asarray(size)
    return float(np.linalg.norm(np.maximum(q, 0.0)) + min(q.max(), 0.0))


@pytest.mark.parametrize("name, spec", [("mug", "mug.gripper_carry_mug"),
                                         ("spray_bottle", "sdh_spray_with_spray_bottle")])
def test_contacts_lie_on_their_hand_link(name, spec):
    problem = problem_of(name, spec)
    result = plan(analysis_of(name), spec, samples=6, seed=0, problem=problem)
    grasp = result.grasps[0]
    parts = hand_parts(problem, grasp)
    for c in grasp.contacts:
        boxes = [(pose, size) for link, kind, pose, size in parts if link == c.hand_link and kind == "box"]
        if not boxes:
            continue
        gap = min(abs(distance_to_box(c.point, pose, size)) for pose, size in boxes)
        assert gap < 2e-3, (c.hand_link, gap)


def test_scene_json_has_the_objects_regions_and_one_hand_per_grasp():
    problem = problem_of("spray_bottle", "sdh_spray_with_spray_bottle")
    result = plan(analysis_of("spray_bottle"), "sdh_spray_with_spray_bottle", samples=4, seed=0, problem=problem)
    scene = scene_json(problem, result.grasps)
    assert {p["link"] for p in scene["object"]} >= {"base_link", "trigger_link"}
    usages = {r["name"]: r["usage"] for r in scene["regions"]}
    assert usages["BottleSprayConeRegion"] == "Forbidden"
    assert len(scene["hands"]) == len(result.grasps)
    assert all(np.asarray(p["pose"]).shape == (4, 4) for hand in scene["hands"] for p in hand)
