"""The tf tree: chains to a base frame, interpolation at a stamp, the floor it gives."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from peoplepose.io.messages.tf import Transform
from peoplepose.io.transforms import (
    EXTRAPOLATION_NS,
    TransformTree,
    at_stamp,
    quaternion,
    rotation_matrix,
)

LEVEL = (0.0, 0.0, 0.0, 1.0)
OPTICAL = (-0.5, 0.5, -0.5, 0.5)  # camera_link (x forward, z up) -> optical (z forward, y down)


def test_quaternion_and_rotation_matrix_are_inverse() -> None:
    for seed in range(50):
        r = Rotation.random(random_state=seed).as_matrix()
        np.testing.assert_allclose(rotation_matrix(quaternion(r)), r, atol=1e-12)


def test_a_level_camera_sees_the_floor_below_it() -> None:
    tree = TransformTree(
        [
            Transform("base_footprint", "camera_link", 0, (0.2, 0.0, 1.1), LEVEL),
            Transform("camera_link", "optical", 0, (0.0, 0.0, 0.0), OPTICAL),
        ]
    )
    floor = tree.floor("/optical", 0)  # a ROS 1 name with its slash
    assert floor is not None and floor.base_frame == "base_footprint"
    np.testing.assert_allclose(floor.normal, (0.0, -1.0, 0.0), atol=1e-12)  # up is -y
    assert floor.offset_m == pytest.approx(1.1)


def test_a_base_frame_below_a_common_parent_is_reached_and_preferred_to_odom() -> None:
    tree = TransformTree(
        [
            Transform("odom", "base_link", 0, (3.0, 1.0, 0.5), LEVEL),  # odom's floor, 0.5 below
            Transform("base_link", "base_footprint", 0, (0.0, 0.0, -0.1), LEVEL),  # a bump
            Transform("base_link", "optical", 0, (0.0, 0.0, 1.0), OPTICAL),
        ]
    )
    floor = tree.floor("optical", 0)
    assert floor is not None and floor.base_frame == "base_footprint"
    assert floor.offset_m == pytest.approx(1.1)  # 1.0 above base_link, 0.1 to the footprint


def test_odom_then_map_then_base_link_when_there_is_no_footprint() -> None:
    chain = [Transform("base_link", "optical", 0, (0.0, 0.0, 0.7), OPTICAL)]
    floor = TransformTree(chain).floor("optical", 0)
    assert floor is not None and floor.base_frame == "base_link"  # its z = 0 taken as the floor
    odom = Transform("map", "odom", 0, (0.0, 0.0, 0.2), LEVEL)
    floor = TransformTree([*chain, Transform("odom", "base_link", 0, (0.0, 0.0, 0.0), LEVEL), odom])
    found = floor.floor("optical", 0)
    assert found is not None and found.base_frame == "odom" and found.offset_m == pytest.approx(0.7)


def test_a_loop_or_an_unknown_frame_gives_no_floor() -> None:
    loop = TransformTree(
        [
            Transform("a", "b", 0, (0.0, 0.0, 1.0), LEVEL),
            Transform("b", "a", 0, (0.0, 0.0, 1.0), LEVEL),
            Transform("a", "optical", 0, (0.0, 0.0, 1.0), OPTICAL),
        ]
    )
    assert loop.floor("optical", 0) is None
    assert loop.floor("elsewhere", 0) is None


def test_a_dynamic_transform_is_slerped_between_samples_and_held_near_them() -> None:
    quarter = (0.0, 0.0, math.sin(math.pi / 4), math.cos(math.pi / 4))  # 90 deg about z
    samples = [
        Transform("odom", "base_footprint", 100, (0.0, 0.0, 0.0), LEVEL),
        Transform("odom", "base_footprint", 300, (2.0, 0.0, 0.0), quarter),
    ]
    stamps = [t.stamp_ns for t in samples]
    pose = at_stamp(samples, stamps, 150)
    assert pose is not None
    rotation, translation = pose
    np.testing.assert_allclose(translation, (0.5, 0.0, 0.0))
    expected = Rotation.from_euler("z", 22.5, degrees=True).as_matrix()
    np.testing.assert_allclose(rotation, expected, atol=1e-12)
    held = at_stamp(samples, stamps, 300 + EXTRAPOLATION_NS)
    assert held is not None and held[1][0] == pytest.approx(2.0)
    assert at_stamp(samples, stamps, 301 + EXTRAPOLATION_NS) is None
    assert at_stamp(samples, stamps, 99 - EXTRAPOLATION_NS) is None


def test_dynamic_transforms_override_static_ones_near_their_samples() -> None:
    tree = TransformTree([Transform("base_footprint", "optical", 0, (0.0, 0.0, 1.0), OPTICAL)])
    moving = [
        Transform("base_footprint", "optical", 10, (0.0, 0.0, 2.0), OPTICAL),
        Transform("base_footprint", "optical", 20, (0.0, 0.0, 3.0), OPTICAL),
    ]
    floor = tree.floor("optical", 15, moving)
    assert floor is not None and floor.offset_m == pytest.approx(2.5)
    far = tree.floor("optical", 20 + 2 * EXTRAPOLATION_NS, moving)
    assert far is not None and far.offset_m == pytest.approx(1.0)  # the static one again
