"""The head-and-shoulders profile on point sets: a person's front, a cupboard strip, a pole."""

from __future__ import annotations

import numpy as np

from peoplepose.detectors.profile import HeadAndShoulders

RNG = np.random.default_rng(5)


def front(widths: list[tuple[float, float, float]], ahead_m: float = 3.0) -> np.ndarray:
    """Points (right, up, forward) of a surface facing the camera ``ahead_m`` away: each
    (low, high, width) a slab of that width between two heights, centred across the view."""
    parts = []
    for low, high, width in widths:
        n = int(4000 * (high - low) * width) + 20
        parts.append(
            np.stack(
                [
                    RNG.uniform(-width / 2, width / 2, n),
                    RNG.uniform(low, high, n),
                    ahead_m + RNG.normal(0, 0.02, n),
                ],
                1,
            )
        )
    return np.vstack(parts)


PERSON = [(0.0, 1.42, 0.42), (1.42, 1.5, 0.12), (1.5, 1.72, 0.16)]  # body, neck, head


def test_a_person_has_the_profile_and_its_widths() -> None:
    widths = HeadAndShoulders().widths(front(PERSON))
    assert widths is not None
    head, shoulders = widths
    assert 0.13 < head < 0.17 and 0.38 < shoulders < 0.43
    assert HeadAndShoulders().fits(front(PERSON))


def test_a_tall_man_with_his_arms_at_his_sides_has_it() -> None:
    # 1.94 m: 0.6 m across the upper arms (the wall family's tall people, cut from the wall)
    tall = [(0.0, 1.6, 0.6), (1.6, 1.7, 0.13), (1.7, 1.94, 0.17)]
    widths = HeadAndShoulders().widths(front(tall))
    assert widths is not None and widths[1] > 0.55
    assert HeadAndShoulders().fits(front(tall))


def test_a_person_off_the_optical_axis_keeps_it() -> None:
    # widths are across the line of sight: the same body 2 m to the right, turned to face
    # the camera, still has a narrow head over wide shoulders
    points = front(PERSON)
    angle = np.arctan2(2.0, 3.0)
    c, s = np.cos(angle), np.sin(angle)
    xz = points[:, [0, 2]] @ np.array([[c, -s], [s, c]])
    moved = np.stack([xz[:, 0], points[:, 1], xz[:, 1]], 1)
    assert np.degrees(np.arctan2(moved[:, 0].mean(), moved[:, 2].mean())) > 30.0
    assert HeadAndShoulders().fits(moved)


def test_strips_poles_and_broad_tops_have_not() -> None:
    profile = HeadAndShoulders()
    assert not profile.fits(front([(0.0, 1.8, 0.4)]))  # a cupboard strip: as wide at its top
    assert not profile.fits(front([(0.0, 1.8, 0.15)]))  # a pole: no shoulders
    assert not profile.fits(front([(0.0, 1.5, 0.8), (1.5, 1.7, 0.15)]))  # too broad below
    assert profile.widths(front([(0.0, 1.8, 0.4)])[:8]) is None  # too few points to say


def test_one_shoulder_hidden_the_other_side_still_makes_a_person() -> None:
    # the left half of the shoulders hidden behind someone nearer: only 0.21 m of them seen
    # to the head's right, narrower than any pair of shoulders
    half = [(0.0, 1.42, 0.21), (1.42, 1.5, 0.12), (1.5, 1.72, 0.16)]
    points = front(half)
    points[points[:, 1] < 1.42, 0] += 0.105  # the body's seen half, right of the head
    profile = HeadAndShoulders()
    assert not profile.fits(points)
    assert profile.fits_one_side(points, right_hidden=False)
    assert not profile.fits_one_side(points, right_hidden=True)  # nothing left of the head


def test_a_pole_or_a_strip_with_a_side_hidden_is_still_no_person() -> None:
    profile = HeadAndShoulders()
    for side in (False, True):
        assert not profile.fits_one_side(front([(0.0, 1.8, 0.15)]), side)  # a pole
        assert not profile.fits_one_side(front([(0.0, 1.8, 0.4)]), side)  # as wide at its top
