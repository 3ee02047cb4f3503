"""Forward kinematics against the coordinates in examples/URDF_NOTES.md."""
from __future__ import annotations

import math

import numpy as np
import pytest

from planner.problem.kinematics import (chain_joints, clip_to_limits, joint_axis, joint_values, kinematic_tree,
                                link_poses, mimic_followers, path_to_root, subtree_links, update_poses)

from .workspace import analysis_of

HALF_PI = math.pi / 2


@pytest.fixture(scope="module")
def sdh():
    return kinematic_tree(analysis_of("spray_bottle").robots["sdh"])


@pytest.fixture(scope="module")
def bottle():
    return kinematic_tree(analysis_of("spray_bottle").robots["spray_bottle"])


@pytest.fixture(scope="module")
def gripper():
    return kinematic_tree(analysis_of("spray_bottle").robots["parallel_gripper"])


SDH_ORIGINS = {   # URDF_NOTES "sdh / Links": frame origins at the zero configuration
    "base_link": (0, 0, 0), "sdh_palm_link": (0, 0, 0.02),
    "sdh_thumb_1_link": (-0.038, 0, 0.09), "sdh_thumb_2_link": (-0.038, 0, 0.11),
    "sdh_thumb_3_link": (-0.038, 0, 0.1965),
    "sdh_finger_11_link": (0.0188, 0.033, 0.09), "sdh_finger_12_link": (0.0188, 0.033, 0.11),
    "sdh_finger_13_link": (0.0188, 0.033, 0.1965),
    "sdh_finger_21_link": (0.0188, -0.033, 0.09), "sdh_finger_22_link": (0.0188, -0.033, 0.11),
    "sdh_finger_23_link": (0.0188, -0.033, 0.1965),
}


def tip(poses, link, length=0.0685):
    """A distal phalanx's fingertip (local z = 0.0685)."""
    return (poses[link] @ np.array([0, 0, length, 1.0]))[:3]


def test_sdh_link_origins_at_zero(sdh):
    poses = link_poses(sdh, {})
    for link, origin in SDH_ORIGINS.items():
        assert poses[link][:3, 3] == pytest.approx(origin, abs=1e-9), link
        assert poses[link][:3, :3] == pytest.approx(np.eye(3), abs=1e-12), link
    assert tip(poses, "sdh_thumb_3_link") == pytest.approx((-0.038, 0, 0.265), abs=1e-9)
    assert tip(poses, "sdh_finger_13_link") == pytest.approx((0.0188, 0.033, 0.265), abs=1e-9)


def test_sdh_dofs_and_mimic(sdh):
    assert len(sdh.dofs) == 7 and "sdh_finger_21_joint" not in sdh.dofs
    assert mimic_followers(sdh, "sdh_knuckle_joint") == ("sdh_finger_21_joint",)
    q = joint_values(sdh, {"sdh_knuckle_joint": 0.4})
    assert q["sdh_finger_21_joint"] == pytest.approx(0.4)
    # a mimic joint follows its master whatever value it is given ...
    assert joint_values(sdh, {"sdh_knuckle_joint": 0.4, "sdh_finger_21_joint": 1.0})["sdh_finger_21_joint"] == 0.4
    # ... unless the caller asks for the value as given (a follower stopped on contact)
    assert joint_values(sdh, {"sdh_finger_21_joint": 1.0}, follow_mimics=False)["sdh_finger_21_joint"] == 1.0


def test_flexing_moves_digits_inward(sdh):
    """Positive flex: the thumb tip toward +x, the finger tips toward -x, all down."""
    zero = link_poses(sdh, {})
    bent = link_poses(sdh, {"sdh_thumb_2_joint": 0.5, "sdh_finger_12_joint": 0.5, "sdh_finger_22_joint": 0.5})
    assert tip(bent, "sdh_thumb_3_link")[0] > tip(zero, "sdh_thumb_3_link")[0] + 0.05
    for f in ("sdh_finger_13_link", "sdh_finger_23_link"):
        assert tip(bent, f)[0] < tip(zero, f)[0] - 0.05
        assert tip(bent, f)[2] < tip(zero, f)[2]


def test_knuckle_turns_the_fingers_in_opposite_senses(sdh):
    """knuckle pi/2: finger 1 flexes toward -y and finger 2 toward +y (mirror images)."""
    flex = {"sdh_finger_12_joint": 0.5, "sdh_finger_22_joint": 0.5}
    straight = link_poses(sdh, {"sdh_knuckle_joint": HALF_PI})
    bent = link_poses(sdh, {"sdh_knuckle_joint": HALF_PI, **flex})
    d1 = tip(bent, "sdh_finger_13_link") - tip(straight, "sdh_finger_13_link")
    d2 = tip(bent, "sdh_finger_23_link") - tip(straight, "sdh_finger_23_link")
    assert d1[1] < -0.05 and abs(d1[0]) < 1e-9
    assert d2[1] > 0.05 and abs(d2[0]) < 1e-9


def test_hook_close_values_put_finger_2_distal_horizontal(sdh):
    """URDF_NOTES (b): at (0, pi/2) finger 2's fingertip is at (-0.0497, -0.033, 0.1965)."""
    poses = link_poses(sdh, {"sdh_finger_22_joint": 0.0, "sdh_finger_23_joint": HALF_PI})
    assert tip(poses, "sdh_finger_23_link") == pytest.approx((-0.0497, -0.033, 0.1965), abs=1e-4)


def test_prismatic_mimic_jaws(gripper):
    """Gap between the jaw inner faces = 0.10 - 2 q (inner faces 0.0075 inside the frames)."""
    for q in (0.0, 0.01, 0.032, 0.045):
        poses = link_poses(gripper, {"left_finger_joint": q})
        left, right = poses["left_finger_link"][1, 3] - 0.0075, poses["right_finger_link"][1, 3] + 0.0075
        assert left - right == pytest.approx(0.10 - 2 * q, abs=1e-12)
        assert poses["left_finger_link"][2, 3] == pytest.approx(0.05)


def test_trigger_at_its_upper_limit(bottle):
    """Front-face centre (trigger_link local (0.005, 0, -0.03)) at 0.35 rad: (0.0394, 0, 0.2626)."""
    poses = link_poses(bottle, {"trigger_joint": 0.35})
    face = (poses["trigger_link"] @ np.array([0.005, 0, -0.03, 1.0]))[:3]
    assert face == pytest.approx((0.0394, 0, 0.2626), abs=1e-4)
    assert link_poses(bottle, {})["nozzle_link"][:3, 3] == pytest.approx((0.065, 0, 0.315))
    origin, axis = joint_axis(bottle, poses, "trigger_joint")
    assert origin == pytest.approx((0.045, 0, 0.2925)) and axis == pytest.approx((0, 1, 0))


def test_clipping_is_explicit(bottle, sdh):
    beyond = {"trigger_joint": 0.5}
    assert clip_to_limits(bottle, beyond) == {"trigger_joint": 0.35}
    assert clip_to_limits(sdh, {"sdh_knuckle_joint": -1.0, "sdh_thumb_2_joint": 0.2}) == {
        "sdh_knuckle_joint": 0.0, "sdh_thumb_2_joint": 0.2}
    # forward kinematics takes the value as it is
    a = link_poses(bottle, beyond)["trigger_link"]
    b = link_poses(bottle, {"trigger_joint": 0.35})["trigger_link"]
    assert not np.allclose(a, b)
    with pytest.raises(KeyError):
        joint_values(bottle, {"no_such_joint": 0.0})


def test_tree_queries(sdh):
    assert chain_joints(sdh, "sdh_thumb_1_link", "sdh_thumb_3_link") == ("sdh_thumb_2_joint", "sdh_thumb_3_joint")
    assert chain_joints(sdh, "sdh_thumb_1_link", "sdh_finger_13_link") is None
    assert path_to_root(sdh, "sdh_finger_13_link") == ("sdh_finger_13_joint", "sdh_finger_12_joint",
                                                       "sdh_knuckle_joint", "sdh_palm_joint")
    assert subtree_links(sdh, "sdh_finger_12_joint") == ("sdh_finger_12_link", "sdh_finger_13_link")


def test_update_poses_matches_full_forward_kinematics(sdh):
    rng = np.random.default_rng(3)
    base = np.eye(4)
    base[:3, 3] = (0.1, -0.2, 0.3)
    start = {d: 0.0 for d in sdh.dofs}
    poses = link_poses(sdh, start, base)
    q = {d: float(rng.uniform(-1, 1)) for d in ("sdh_thumb_2_joint", "sdh_thumb_3_joint")}
    moved = update_poses(sdh, poses, list(q), joint_values(sdh, {**start, **q}))
    full = link_poses(sdh, {**start, **q}, base)
    for link in full:
        assert moved[link] == pytest.approx(full[link], abs=1e-12), link


def test_a_revolute_joint_turns_its_child_about_its_axis(sdh):
    """``Joint.local`` against Rodrigues' rotation built here from the axis alone: the
    child frame is the origin followed by the rotation, and the translation stays."""
    rng = np.random.default_rng(5)
    for joint in (j for j in sdh.joints if j.kind == "revolute"):
        x, y, z = joint.axis
        k = np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])
        for q in rng.uniform(-math.pi, math.pi, 5):
            turn = np.eye(4)
            turn[:3, :3] = np.eye(3) + math.sin(q) * k + (1.0 - math.cos(q)) * (k @ k)
            assert joint.local(q) == pytest.approx(joint.origin @ turn, abs=1e-14), (joint.name, q)
            assert joint.local(q)[3].tolist() == [0.0, 0.0, 0.0, 1.0]


def test_update_poses_follows_each_moving_set(sdh):
    """The joints below a moving set are cached per set: two sets asked in turn each
    move their own links and only those."""
    start = {d: 0.0 for d in sdh.dofs}
    poses = link_poses(sdh, start)
    for names in (("sdh_thumb_2_joint",), ("sdh_finger_12_joint", "sdh_finger_22_joint"),
                  ("sdh_thumb_2_joint",)):
        q = {**start, **{n: 0.7 for n in names}}
        moved = update_poses(sdh, poses, names, joint_values(sdh, q))
        full = link_poses(sdh, q)
        below = {link for n in names for link in subtree_links(sdh, n)}
        for link in full:
            assert np.array_equal(moved[link], full[link]), (names, link)
            assert np.array_equal(moved[link], poses[link]) == (link not in below), (names, link)
