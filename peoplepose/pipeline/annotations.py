"""Foxglove ImageAnnotations for a PeoplePoseList: a box, a circle and a confidence text
per person, in the pixel frame of the colour image."""

from __future__ import annotations

from typing import Any

from peoplepose.frame import CameraModel
from peoplepose.io.msgs import IMAGE_ANNOTATIONS, Encoding, typestore
from peoplepose.palette import colour_rgb
from peoplepose.people import PeoplePoseList

LINE_LOOP = 2


def annotations_msg(people: PeoplePoseList, camera: CameraModel, encoding: Encoding) -> Any:
    """A ``foxglove_msgs/msg/ImageAnnotations`` message object for one frame's people."""
    types = typestore(encoding).types
    time = types["builtin_interfaces/msg/Time"](
        sec=people.stamp_ns // 1_000_000_000, nanosec=people.stamp_ns % 1_000_000_000
    )
    point = types["foxglove_msgs/msg/Point2"]
    colour = types["foxglove_msgs/msg/Color"]
    r, g, b = colour_rgb(people.method)
    line = colour(r=r, g=g, b=b, a=1.0)
    clear = colour(r=0.0, g=0.0, b=0.0, a=0.0)
    shade = colour(r=0.0, g=0.0, b=0.0, a=0.6)
    white = colour(r=1.0, g=1.0, b=1.0, a=1.0)
    circles, boxes, texts = [], [], []
    for person in people.poses:
        x, y, w, h = person.bbox
        if w and h:
            corners = [(x, y), (x + w, y), (x + w, y + h), (x, y + h)]
            boxes.append(
                types["foxglove_msgs/msg/PointsAnnotation"](
                    timestamp=time,
                    type=LINE_LOOP,
                    points=[point(x=float(px), y=float(py)) for px, py in corners],
                    outline_color=line,
                    outline_colors=[],
                    fill_color=clear,
                    thickness=2.0,
                )
            )
        if person.position[2] > 0:
            u, v = camera.project(person.position)[0]
            circles.append(
                types["foxglove_msgs/msg/CircleAnnotation"](
                    timestamp=time,
                    position=point(x=float(u), y=float(v)),
                    diameter=12.0,
                    thickness=3.0,
                    fill_color=line,
                    outline_color=white,
                )
            )
            label_x, label_y = (float(x), float(max(y - 18, 0))) if w else (float(u), float(v))
            texts.append(
                types["foxglove_msgs/msg/TextAnnotation"](
                    timestamp=time,
                    position=point(x=label_x, y=label_y),
                    text=f"{people.method} {person.confidence:.2f}",
                    font_size=14.0,
                    text_color=white,
                    background_color=shade,
                )
            )
    return types[IMAGE_ANNOTATIONS](circles=circles, points=boxes, texts=texts)
