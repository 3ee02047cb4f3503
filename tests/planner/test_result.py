"""planner.results.result: the gddl-plan/1 JSON form round-trips and carries the pose views."""
from __future__ import annotations

import json
import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from planner.results.result import (SCHEMA, Contact, CriterionResult, GraspResult, PlanResult, from_json,
                            read_json, to_json, write_json)


def _pose(rpy, xyz) -> np.ndarray:
    pose = np.eye(4)
    pose[:3, :3] = Rotation.from_euler("xyz", rpy).as_matrix()
    pose[:3, 3] = xyz
    return pose


def _plan() -> PlanResult:
    contacts = (Contact(point=np.array([0.0, 0.018, 0.2475]), normal=np.array([0.0, -2.0, 0.0]),
                        hand_link="sdh_thumb_2_link", object_link="base_link",
                        regions=("BottleBodyRegion", "BottleHandleRegion")),
                Contact(point=[0.05, 0.0, 0.27], normal=[-1.0, 0.0, 0.0], hand_link="sdh_finger_23_link",
                        object_link="trigger_link", regions=("BottleTriggerRegion",)))
    criteria = (CriterionResult("spray_task.carry", "ForceClosure", 1.0, None, True, None),
                CriterionResult("spray_task.carry", "EpsilonQuality", 0.0123, 0.01, True, None),
                CriterionResult("spray_task.spray", "TaskWrenchSpace", None, 0.1, False,
                                "grasp wrench space is flat"),
                CriterionResult("spray_task.spray", "VolumeQuality", math.inf, None, True, None))
    best = GraspResult(rank=1, score=2.5, passed=True, wrist_pose=_pose((-math.pi / 2, 0, -math.pi / 2),
                                                                        (-0.1365, -0.0096, 0.2475)),
                       joints={"sdh_thumb_2_joint": 0.0, "sdh_thumb_3_joint": 1.2},
                       choice="rear_approach_strategy: small_cylindrical_power_grasp + hook_finger_2",
                       contacts=contacts, criteria=criteria)
    worst = GraspResult(rank=2, score=-math.inf, passed=False, wrist_pose=np.eye(4), joints={},
                        choice="rear_approach_strategy: small_cylindrical_power_grasp + hook_finger_2")
    return PlanResult(specification="sdh_spray_with_spray_bottle", hand="sdh", object="spray_bottle",
                      samples=64, seed=7, candidates=41, grasps=(best, worst),
                      timings={"kinematics": 0.5, "collision": 1.25, "hull": 0.75, "total": 2.5})


def test_round_trip_through_a_file(tmp_path):
    plan = _plan()
    path = tmp_path / "plan.json"
    write_json(path, plan)
    assert [p.name for p in tmp_path.iterdir()] == ["plan.json"]        # no temporary left over
    back = read_json(path)
    assert to_json(back) == to_json(plan)
    assert back.grasps[1].score == -math.inf
    assert back.grasps[0].criteria[3].value == math.inf
    np.testing.assert_allclose(back.grasps[0].wrist_pose, plan.grasps[0].wrist_pose)
    assert back.grasps[0].contacts[0].regions == ("BottleBodyRegion", "BottleHandleRegion")


def test_document_is_strict_json_with_the_schema(tmp_path):
    path = tmp_path / "plan.json"
    write_json(path, _plan())
    data = json.loads(path.read_text(), parse_constant=lambda c: pytest.fail(f"non-JSON constant {c}"))
    assert data["schema"] == SCHEMA == "gddl-plan/1"
    assert data["grasps"][1]["score"] == "-Infinity"
    assert data["grasps"][0]["criteria"][2] == {"task": "spray_task.spray", "criterion": "TaskWrenchSpace",
                                                "value": None, "threshold": 0.1, "passed": False,
                                                "reason": "grasp wrench space is flat"}


def test_wrist_pose_views_agree_with_the_matrix():
    pose = to_json(_plan())["grasps"][0]["wrist_pose"]
    np.testing.assert_allclose(pose["position"], [-0.1365, -0.0096, 0.2475])
    np.testing.assert_allclose(pose["rpy"], [-math.pi / 2, 0.0, -math.pi / 2], atol=1e-12)
    q = np.array(pose["quaternion_xyzw"])
    assert q[3] >= 0 and np.linalg.norm(q) == pytest.approx(1.0)
    np.testing.assert_allclose(Rotation.from_quat(q).as_matrix(), np.array(pose["matrix"])[:3, :3], atol=1e-12)


def test_contact_normal_is_normalised_and_arrays_are_read_only():
    c = _plan().grasps[0].contacts[0]
    np.testing.assert_allclose(c.normal, [0.0, -1.0, 0.0])
    with pytest.raises(ValueError):
        c.point[0] = 1.0


@pytest.mark.parametrize("bad", [dict(point=[0, 0], normal=[1, 0, 0]), dict(point=[0, 0, 0], normal=[0, 0, 0])])
def test_malformed_contact_is_refused(bad):
    with pytest.raises(ValueError):
        Contact(hand_link="a", object_link="b", **bad)


def test_non_rigid_wrist_pose_is_refused():
    with pytest.raises(ValueError):
        GraspResult(rank=1, score=0.0, passed=False, wrist_pose=np.diag([2.0, 1, 1, 1]), joints={}, choice="t: s")


def test_other_schema_is_refused():
    data = to_json(_plan())
    data["schema"] = "gddl-plan/0"
    with pytest.raises(ValueError, match="gddl-plan/1"):
        from_json(data)
    with pytest.raises(ValueError, match="malformed"):
        from_json({"schema": SCHEMA})
