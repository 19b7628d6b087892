"""Hypothesis strategies for random people lists, and a fixed sample, shared by the serialiser
tests."""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from peoplepose.methods import METHOD_ORDER
from peoplepose.people import PeoplePose, PeoplePoseList

ANY_FLOAT = st.floats(allow_nan=True, allow_infinity=True)
INT16 = st.integers(-32768, 32767)
SHORT_TEXT = st.text(max_size=8)
INT32_SECONDS = st.integers(0, (2**31 - 1) * 1_000_000_000)
"""Stamps whose seconds fit the int32 of builtin_interfaces/Time."""


@st.composite
def crops(draw: st.DrawFn) -> dict[str, npt.NDArray[Any] | None]:
    """Rgb, depth and user crops of one random size, each present or absent, and each
    contiguous or a strided view (as a crop cut from a frame is)."""
    height, width = draw(st.tuples(st.integers(1, 4), st.integers(1, 4)))
    found: dict[str, npt.NDArray[Any] | None] = {}
    for name, dtype, extra in (
        ("rgb", np.uint8, (3,)),
        ("depth", np.float32, ()),
        ("user", np.uint8, ()),
    ):
        step = draw(st.sampled_from([1, 2]))
        array = hnp.arrays(dtype, (height, width * step, *extra)).map(lambda a, s=step: a[:, ::s])
        found[name] = draw(st.none() | array)
    return found


@st.composite
def people(
    draw: st.DrawFn,
    stamps: st.SearchStrategy[int] = INT32_SECONDS,
    offsets: st.SearchStrategy[int] = INT16,
    methods: st.SearchStrategy[str] = SHORT_TEXT,
) -> PeoplePoseList:
    """A random PeoplePoseList with 0-4 poses."""
    poses = [
        PeoplePose(
            position=draw(st.tuples(ANY_FLOAT, ANY_FLOAT, ANY_FLOAT)),
            confidence=draw(st.floats(0.0, 1.0)),
            std_dev=draw(st.floats(width=32)),
            orientation=draw(st.tuples(ANY_FLOAT, ANY_FLOAT, ANY_FLOAT, ANY_FLOAT)),
            offset_x=draw(offsets),
            offset_y=draw(offsets),
            attributes=draw(st.dictionaries(st.text(max_size=6), st.text(max_size=6), max_size=3)),
            person_name=draw(st.text(max_size=8)),
            **draw(crops()),
        )
        for _ in range(draw(st.integers(0, 4)))
    ]
    return PeoplePoseList(
        method=draw(methods),
        poses=poses,
        stamp_ns=draw(stamps),
        frame_id=draw(st.text(max_size=8)),
    )


# Stamps whose seconds fit the int32 of builtin_interfaces/Time, and any up to 2**62 (most not).
WRITER_PEOPLE = people(
    INT32_SECONDS | st.integers(0, 2**62),
    INT16 | st.integers(-(10**6), 10**6),
    st.sampled_from(METHOD_ORDER) | st.text(max_size=8),
)
"""People lists for the writers, with stamps and offsets also out of their fields' range."""


def sample_people() -> PeoplePoseList:
    """Two people with crops (one offset out of int16 range) and one behind the camera."""
    user = np.array([[0, 1, 1], [0, 1, 0]], np.uint8)
    depth = np.array([[np.nan, 1.5, 2.0], [0.0, -1.0, np.inf]], np.float32)
    rgb = np.arange(18, dtype=np.uint8).reshape(2, 3, 3)
    return PeoplePoseList(
        method="multimask",
        poses=[
            PeoplePose(
                position=(0.25, -0.5, 2.0),
                confidence=0.75,
                std_dev=0.125,
                orientation=(0.0, 0.0, 0.5, 0.5),
                rgb=rgb,
                depth=depth,
                user=user,
                offset_x=40_000,
                offset_y=-7,
                attributes={"activity": "walking", "gesture": "wave"},
                person_name="ana",
            ),
            PeoplePose(position=(1.0, 0.0, 3.0), user=user, offset_x=10, offset_y=20),
            PeoplePose(position=(0.0, 0.0, -1.0), person_name="behind"),
        ],
        stamp_ns=1_700_000_000_123_456_789,
        frame_id="camera_rgb_optical_frame",
    )
