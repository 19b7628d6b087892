"""foxglove_msgs/ImageAnnotations: the shapes one frame's annotations draw, and their codec.

``serialize_annotations`` writes the layout of ``@foxglove/schemas`` 2.1.0 (the
``ImageAnnotations*.msg`` files of ``definitions``) with ``cdr.Writer``; the tests prove its
bytes equal to the typestore's serialisation.
"""

from __future__ import annotations

from typing import NamedTuple

from peoplepose.io.messages.cdr import Writer
from peoplepose.io.messages.definitions import Encoding

LINE_LOOP = 2

Point = tuple[float, float]
Rgba = tuple[float, float, float, float]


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
    """What one frame's annotations draw, all stamped ``sec, nanosec`` (the image's stamp)."""

    sec: int
    nanosec: int
    circles: list[Circle]
    boxes: list[Box]
    texts: list[Text]


def serialize_annotations(shapes: Shapes, encoding: Encoding) -> bytes:
    """A foxglove_msgs/ImageAnnotations of ``shapes``, serialised in ``encoding``: the message
    and every annotation stamped ``shapes.sec, shapes.nanosec``, all metadata empty."""
    stamp = shapes.sec, shapes.nanosec
    writer = Writer(encoding)
    writer.time(*stamp)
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
        writer.uint32(0)  # metadata
    writer.uint32(len(shapes.boxes))
    for box in shapes.boxes:
        writer.time(*stamp)
        writer.uint8(box.kind)
        writer.uint32(len(box.points))
        corners = [value for point in box.points for value in point]
        writer.fields(f"{len(corners) + 4}d", 8, *corners, *box.outline_color)
        writer.uint32(0)  # no per-point outline_colors
        writer.fields("5d", 8, *box.fill_color, box.thickness)
        writer.uint32(0)  # metadata
    writer.uint32(len(shapes.texts))
    for text in shapes.texts:
        writer.time(*stamp)
        writer.fields("2d", 8, *text.position)
        writer.string(text.text)
        writer.fields("9d", 8, text.font_size, *text.text_color, *text.background_color)
        writer.uint32(0)  # metadata
    writer.uint32(0)  # metadata
    return writer.finish()


def no_annotations(stamp_ns: int, encoding: Encoding) -> bytes:
    """A foxglove_msgs/ImageAnnotations with nothing to draw, stamped ``stamp_ns``."""
    writer = Writer(encoding)
    writer.time(*divmod(stamp_ns, 1_000_000_000))
    writer.fields("4I", 4, 0, 0, 0, 0)  # circles, points, texts, metadata
    return writer.finish()
