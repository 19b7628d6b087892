"""ppm's polar cells: the rays of a floor are kept while it stays, and give the same cells."""

from __future__ import annotations

import dataclasses

import numpy as np
from detector_scenes import box_scene

from peoplepose.detectors import geometry as geo
from peoplepose.detectors.polar import PolarCells
from peoplepose.detectors.walls import PolarGrid

GRID = PolarGrid(200, 200, 0.0, 15.0, 60.0, 1)


def test_the_rays_of_a_floor_are_kept_and_bin_each_frame_as_fresh_ones_do() -> None:
    first, second = box_scene(), box_scene(front_z=2.0)
    plane = geo.ground_plane(first)
    assert plane is not None
    polar = PolarCells(GRID)
    rays = polar.rays(first, plane, 2)
    kept = polar.rays(second, dataclasses.replace(plane, inliers=1), 2)  # the floor carried on
    assert kept is rays and not rays.angle.flags.writeable
    for frame in (first, second):
        z = geo.depth_of(frame)[::2, ::2]
        fresh = PolarCells(GRID)
        for got, want in zip(
            polar.cells(z, kept, plane.offset),
            fresh.cells(z, fresh.rays(frame, plane, 2), plane.offset),
            strict=True,
        ):
            assert np.array_equal(got, want)
    tilted = dataclasses.replace(plane, normal=(0.0, -0.99, -float(np.sqrt(1 - 0.99**2))))
    assert polar.rays(second, tilted, 2) is not rays  # another floor direction: new rays
    assert polar.rays(second, plane, 1) is not rays  # another pixel step too
