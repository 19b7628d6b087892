"""Each detector on the synthetic scene (exact truth) and on real UC3M frames."""

from __future__ import annotations

import numpy as np
import pytest
from detector_scenes import box_scene, mask_centre, person_truth, real

from peoplepose.detectors import make_detector
from peoplepose.detectors.face.roi import face_bands
from peoplepose.frame import Frame
from peoplepose.people import PeoplePose


def check_pose(pose: PeoplePose, frame: Frame) -> None:
    """Crops share one size, sit inside the image, and the mask is not empty."""
    assert pose.user is not None and pose.user.dtype == np.uint8 and pose.mask_pixels > 0
    assert pose.depth is not None and pose.depth.shape == pose.user.shape
    assert pose.rgb is None or pose.rgb.shape[:2] == pose.user.shape
    x, y, w, h = pose.bbox
    assert x >= 0 and y >= 0 and x + w <= frame.camera.width and y + h <= frame.camera.height
    assert 0.0 <= pose.confidence <= 1.0
    assert all(isinstance(v, str) for v in pose.attributes.values())


@pytest.mark.parametrize("name", ["multimask", "ppm", "tabletop"])
def test_depth_detectors_find_the_synthetic_person(name: str, scene: Frame) -> None:
    result = make_detector(name).detect(scene)
    assert result.available and len(result) == 1
    pose = result.poses[0]
    check_pose(pose, scene)
    assert np.linalg.norm(np.subtract(pose.position, person_truth())) < 0.15


@pytest.mark.parametrize("name", ["ppm", "tabletop"])
def test_height_attribute_is_the_top_of_the_person(name: str, scene: Frame) -> None:
    pose = make_detector(name).detect(scene).poses[0]
    assert float(pose.attributes["height_m"]) == pytest.approx(1.7, abs=0.05)


@pytest.mark.parametrize("name", ["multimask", "ppm", "tabletop"])
def test_depth_detectors_see_nobody_in_an_empty_synthetic_room(name: str) -> None:
    frame = box_scene(person=False)
    result = make_detector(name).detect(frame)
    assert result.available and len(result) == 0


def test_multimask_reports_user_ids_at_their_median_point() -> None:
    frame = real("depth", "david_arnaud1")
    result = make_detector("multimask").detect(frame)
    assert sorted(p.attributes["user_id"] for p in result.poses) == ["1", "2"]
    for pose in result.poses:
        truth = mask_centre(frame, int(pose.attributes["user_id"]))
        np.testing.assert_allclose(pose.position, truth, atol=1e-4)
        check_pose(pose, frame)


def test_ppm_xz_projection_is_an_option(scene: Frame) -> None:
    result = make_detector("ppm", projection="xz", fallback_camera_height_m=1.0).detect(scene)
    assert len(result) == 1


@pytest.mark.parametrize("name", ["ppm", "tabletop"])
def test_real_person_in_alberto1_is_found_within_30_cm(name: str) -> None:
    frame = real("depth", "alberto1")
    result = make_detector(name).detect(frame)
    truth = mask_centre(frame)
    errors = [np.linalg.norm(np.subtract(p.position, truth)) for p in result.poses]
    assert min(errors) < 0.3
    check_pose(result.poses[int(np.argmin(errors))], frame)


# empty_lab holds the lab's robot (its top 1.27 m above the floor): human-sized by the
# paper's 1.2-2.1 m box, so a top of 1.4 m separates it from the people of these frames.
@pytest.mark.parametrize(
    ("name", "params"),
    [("ppm", {"min_height_m": 1.4}), ("tabletop", {"human_size": True, "min_height_m": 1.4})],
)
def test_nobody_in_the_real_empty_lab(name: str, params: dict[str, object]) -> None:
    result = make_detector(name, **params).detect(real("depth", "empty_lab"))
    assert result.available and len(result) == 0


def test_tabletop_default_takes_every_blob_in_range_as_a_person() -> None:
    result = make_detector("tabletop").detect(real("depth", "empty_lab"))
    assert len(result) >= 1
    assert {p.confidence for p in result.poses} <= {0.5, 1.0}


def test_face_reports_the_body_below_the_face_in_alberto1() -> None:
    frame = real("depth", "alberto1")
    result = make_detector("face").detect(frame)
    truth = mask_centre(frame)
    errors = [np.linalg.norm(np.subtract(p.position, truth)) for p in result.poses]
    assert errors and min(errors) < 0.3
    pose = result.poses[int(np.argmin(errors))]
    check_pose(pose, frame)
    assert frame.labels is not None
    assert pose.user is not None
    x, y, w, h = pose.bbox
    body = np.asarray(pose.user) > 0
    on_person = frame.labels[y : y + h, x : x + w][body] > 0
    assert on_person.mean() > 0.7 and body.sum() > 0.5 * np.count_nonzero(frame.labels)
    face_y = float(pose.attributes["face_position"].split(",")[1])
    assert face_y < pose.position[1] - 0.4  # the face sits above the body's median


def test_face_position_option_reports_the_head_in_alberto1() -> None:
    frame = real("depth", "alberto1")
    result = make_detector("face", position="face").detect(frame)
    assert frame.labels is not None and len(result) >= 1
    on_person = []
    for pose in result.poses:
        x, y, w, h = (int(v) for v in pose.attributes["face_box"].split(","))
        on_person.append(frame.labels[y + h // 2, x + w // 2] > 0)
        check_pose(pose, frame)
    assert any(on_person)
    face = result.poses[int(np.argmax(on_person))]
    assert face.position[1] < mask_centre(frame)[1] - 0.4  # the head, above the body centre


def test_hog_finds_the_person_in_alberto1() -> None:
    frame = real("depth", "alberto1")
    result = make_detector("hog").detect(frame)
    errors = [np.linalg.norm(np.subtract(p.position, mask_centre(frame))) for p in result.poses]
    assert errors and min(errors) < 0.5
    check_pose(result.poses[int(np.argmin(errors))], frame)


def test_face_and_hog_see_nobody_in_a_blank_image(scene: Frame) -> None:
    for name in ("face", "hog"):
        assert len(make_detector(name).detect(scene)) == 0


def test_detection_is_deterministic() -> None:
    first = make_detector("tabletop").detect(real("height", "height01")).positions()
    again = make_detector("tabletop").detect(real("height", "height01")).positions()
    np.testing.assert_array_equal(first, again)


def test_face_depth_roi_scans_less_than_the_image_and_keeps_the_face() -> None:
    frame = real("depth", "alberto1")
    bands = face_bands(frame, [(24.0, 36.0), (34.0, 60.0)])
    assert bands
    for band in bands:
        x0, y0, x1, y1 = band.roi
        assert (x1 - x0) * (y1 - y0) < 0.8 * 640 * 480
        assert x0 <= 345 + 23 <= x1 and y0 <= 52 + 23 <= y1  # the face centre of alberto1
    roi = make_detector("face").detect(frame).positions()
    plain = make_detector("face", depth_roi=False).detect(frame).positions()
    assert len(plain) >= 1
    for position in plain:  # every face of the full scan is found again (same body point)
        assert np.linalg.norm(roi - position, axis=1).min() < 0.05


def test_ppm_bins_no_ceiling_points_so_a_person_under_a_ceiling_is_found() -> None:
    frame = box_scene(ceiling_m=2.3)  # the ceiling just above the person is in view
    found = make_detector("ppm").detect(frame)
    assert len(found) == 1
    assert float(found.poses[0].attributes["height_m"]) == pytest.approx(1.7, abs=0.05)
    unbanded = make_detector("ppm", min_point_height_m=-5.0, max_point_height_m=50.0)
    assert len(unbanded.detect(box_scene(ceiling_m=2.3))) == 0  # the ceiling made it 2.3 m tall


def test_tabletop_drops_blobs_off_the_floor() -> None:
    hanging = box_scene(lift_m=0.8)  # a coat-like box 0.8 m above the floor
    assert len(make_detector("tabletop").detect(hanging)) == 0
    assert len(make_detector("tabletop", on_floor=False).detect(box_scene(lift_m=0.8))) == 1
    ceiling = make_detector("tabletop").detect(box_scene(ceiling_m=2.3))
    assert len(ceiling) == 1 and float(ceiling.poses[0].attributes["lowest_m"]) < 0.3
    everything = make_detector("tabletop", on_floor=False).detect(box_scene(ceiling_m=2.3))
    assert len(everything) == 2  # the ceiling too


def test_tabletop_keeps_a_near_person_whose_feet_are_below_the_image() -> None:
    frame = box_scene(front_z=1.2)  # the image's bottom row sees the box 0.45 m up
    result = make_detector("tabletop").detect(frame)
    assert len(result) == 1
    pose = result.poses[0]
    assert float(pose.attributes["lowest_m"]) > 0.3
    assert pose.bbox[1] + pose.bbox[3] == frame.camera.height
    assert np.linalg.norm(np.subtract(pose.position, [0.3, 0.0, 1.2])) < 0.15
