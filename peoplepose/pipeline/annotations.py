"""Foxglove ImageAnnotations for a PeoplePoseList: a box, a circle and a confidence text
per person, in the pixel frame of the colour image.

``annotation_shapes`` computes what to draw; ``annotations_msg`` makes it a rosbags message
object, and ``annotations_bytes`` serialises it directly (``io.fastwrite.Writer``).
"""

from __future__ import annotations

from typing import Any, NamedTuple

from peoplepose.frame import CameraModel
from peoplepose.io.fastwrite import Writer
from peoplepose.io.msgs import IMAGE_ANNOTATIONS, Encoding, typestore
from peoplepose.methods import colour_rgb
from peoplepose.people import PeoplePoseList

LINE_LOOP = 2

Point = tuple[float, float]
Rgba = tuple[float, float, float, float]

CLEAR: Rgba = (0.0, 0.0, 0.0, 0.0)
SHADE: Rgba = (0.0, 0.0, 0.0, 0.6)
WHITE: Rgba = (1.0, 1.0, 1.0, 1.0)


class Circle(NamedTuple):
    """A foxglove_msgs/CircleAnnotation without its timestamp."""

    position: Point
    diameter: float
    thickness: float
    fill_color: Rgba
    outline_color: Rgba


class Box(NamedTuple):
    """A closed line (foxglove_msgs/PointsAnnotation of type ``kind``, no per-point colours)."""

    kind: int
    points: tuple[Point, ...]
    outline_color: Rgba
    fill_color: Rgba
    thickness: float


class Text(NamedTuple):
    """A foxglove_msgs/TextAnnotation without its timestamp."""

    position: Point
    text: str
    font_size: float
    text_color: Rgba
    background_color: Rgba


class Shapes(NamedTuple):
    """What one frame's annotations draw, all stamped ``sec, nanosec``."""

    sec: int
    nanosec: int
    circles: list[Circle]
    boxes: list[Box]
    texts: list[Text]


def _box(bbox: tuple[int, int, int, int], colour: Rgba) -> Box:
    """The outline of an (x, y, w, h) box."""
    x, y, w, h = bbox
    left, top, right, bottom = float(x), float(y), float(x + w), float(y + h)
    corners = ((left, top), (right, top), (right, bottom), (left, bottom))
    return Box(LINE_LOOP, corners, colour, CLEAR, 2.0)


def annotation_shapes(people: PeoplePoseList, camera: CameraModel) -> Shapes:
    """The circles, boxes and texts for one frame's people: a box around each person's crops,
    and a circle with a confidence label at each position in front of the camera (all
    projected in one call)."""
    line: Rgba = (*colour_rgb(people.method), 1.0)
    bboxes = [person.bbox for person in people.poses]
    boxes = [_box(bbox, line) for bbox in bboxes if bbox[2] and bbox[3]]
    front = [(p, bbox) for p, bbox in zip(people.poses, bboxes, strict=True) if p.position[2] > 0]
    pixels = camera.project([person.position for person, _ in front]).tolist() if front else []
    circles, texts = [], []
    for (person, (x, y, w, _)), (u, v) in zip(front, pixels, strict=True):
        circles.append(Circle((u, v), 12.0, 3.0, line, WHITE))
        label = (float(x), float(max(y - 18, 0))) if w else (u, v)
        text = f"{people.method} {person.confidence:.2f}"
        texts.append(Text(label, text, 14.0, WHITE, SHADE))
    sec, nanosec = divmod(people.stamp_ns, 1_000_000_000)
    return Shapes(sec, nanosec, circles, boxes, texts)


def annotations_msg(people: PeoplePoseList, camera: CameraModel, encoding: Encoding) -> Any:
    """A ``foxglove_msgs/msg/ImageAnnotations`` message object for one frame's people."""
    types = typestore(encoding).types
    shapes = annotation_shapes(people, camera)
    time = types["builtin_interfaces/msg/Time"](sec=shapes.sec, nanosec=shapes.nanosec)
    point_type = types["foxglove_msgs/msg/Point2"]
    colour_type = types["foxglove_msgs/msg/Color"]

    def point(xy: Point) -> Any:
        return point_type(x=xy[0], y=xy[1])

    def colour(rgba: Rgba) -> Any:
        return colour_type(r=rgba[0], g=rgba[1], b=rgba[2], a=rgba[3])

    circles = [
        types["foxglove_msgs/msg/CircleAnnotation"](
            timestamp=time,
            position=point(c.position),
            diameter=c.diameter,
            thickness=c.thickness,
            fill_color=colour(c.fill_color),
            outline_color=colour(c.outline_color),
        )
        for c in shapes.circles
    ]
    boxes = [
        types["foxglove_msgs/msg/PointsAnnotation"](
            timestamp=time,
            type=b.kind,
            points=[point(p) for p in b.points],
            outline_color=colour(b.outline_color),
            outline_colors=[],
            fill_color=colour(b.fill_color),
            thickness=b.thickness,
        )
        for b in shapes.boxes
    ]
    texts = [
        types["foxglove_msgs/msg/TextAnnotation"](
            timestamp=time,
            position=point(t.position),
            text=t.text,
            font_size=t.font_size,
            text_color=colour(t.text_color),
            background_color=colour(t.background_color),
        )
        for t in shapes.texts
    ]
    return types[IMAGE_ANNOTATIONS](circles=circles, points=boxes, texts=texts)


def annotations_bytes(people: PeoplePoseList, camera: CameraModel, encoding: Encoding) -> bytes:
    """``serialize(annotations_msg(people, camera, encoding), IMAGE_ANNOTATIONS, encoding)``."""
    if not people.poses:  # most frames of most detectors: three empty lists
        return _NO_ANNOTATIONS[encoding]
    shapes = annotation_shapes(people, camera)
    stamp = shapes.sec, shapes.nanosec
    writer = Writer(encoding)
    writer.uint32(len(shapes.circles))
    for circle in shapes.circles:
        writer.time(*stamp)
        writer.fields(
            "12d",
            8,
            *circle.position,
            circle.diameter,
            circle.thickness,
            *circle.fill_color,
            *circle.outline_color,
        )
    writer.uint32(len(shapes.boxes))
    for box in shapes.boxes:
        writer.time(*stamp)
        writer.uint8(box.kind)
        writer.uint32(len(box.points))
        corners = [value for point in box.points for value in point]
        writer.fields(f"{len(corners) + 4}d", 8, *corners, *box.outline_color)
        writer.uint32(0)  # no per-point outline_colors
        writer.fields("5d", 8, *box.fill_color, box.thickness)
    writer.uint32(len(shapes.texts))
    for text in shapes.texts:
        writer.time(*stamp)
        writer.fields("2d", 8, *text.position)
        writer.string(text.text)
        writer.fields("9d", 8, text.font_size, *text.text_color, *text.background_color)
    return writer.finish()


def _no_annotations(encoding: Encoding) -> bytes:
    writer = Writer(encoding)
    for _ in ("circles", "points", "texts"):
        writer.uint32(0)
    return writer.finish()


_NO_ANNOTATIONS = {encoding: _no_annotations(encoding) for encoding in Encoding}
