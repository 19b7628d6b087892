"""Foxglove ImageAnnotations for a PeoplePoseList: a box, a circle and a confidence text
per person, in the pixel frame of the colour image.

``annotation_shapes`` computes what to draw; ``annotations_bytes`` serialises it
(``io.messages.annotations``).
"""

from __future__ import annotations

from peoplepose.frame import CameraModel
from peoplepose.io.messages.annotations import (
    LINE_LOOP,
    Box,
    Circle,
    Rgba,
    Shapes,
    Text,
    no_annotations,
    serialize_annotations,
)
from peoplepose.io.messages.definitions import Encoding
from peoplepose.methods import colour_rgb
from peoplepose.people import PeoplePoseList

CLEAR: Rgba = (0.0, 0.0, 0.0, 0.0)
SHADE: Rgba = (0.0, 0.0, 0.0, 0.6)
WHITE: Rgba = (1.0, 1.0, 1.0, 1.0)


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


def annotations_bytes(people: PeoplePoseList, camera: CameraModel, encoding: Encoding) -> bytes:
    """The serialised ImageAnnotations of one frame's people, stamped with their list's stamp
    (the frame's image stamp) also when there is nobody to draw."""
    if not people.poses:  # most frames of most detectors: four empty lists
        return no_annotations(people.stamp_ns, encoding)
    return serialize_annotations(annotation_shapes(people, camera), encoding)
