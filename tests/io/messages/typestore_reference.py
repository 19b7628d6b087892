"""The typestore's own message objects for a PeoplePoseList and its image annotations: the
reference the package's codecs (io.messages.people, io.messages.annotations) are tested
against, serialised by rosbags."""

from __future__ import annotations

import struct
from collections.abc import Callable
from typing import Any

import numpy as np
import numpy.typing as npt
from rosbags.typesys.store import Typestore

from peoplepose.frame import CameraModel
from peoplepose.io.messages.annotations import Point, Rgba
from peoplepose.io.messages.definitions import (
    IMAGE_ANNOTATIONS,
    PEOPLE_POSE,
    PEOPLE_POSE_LIST,
    Encoding,
    make_header,
    typestore,
)
from peoplepose.io.messages.image import crop_pixels
from peoplepose.io.messages.people import clip_int16
from peoplepose.people import PeoplePoseList
from peoplepose.pipeline.annotations import annotation_shapes


def outcome(write: Callable[[], bytes]) -> bytes | str:
    """The bytes written, or the struct error's name where a value does not fit its field."""
    try:
        return write()
    except struct.error as err:
        return type(err).__name__


def _image(store: Typestore, array: npt.NDArray[Any] | None, header: Any) -> Any:
    image_type = store.types["sensor_msgs/msg/Image"]
    if array is None:
        empty = np.zeros(0, np.uint8)
        return image_type(
            header=header, height=0, width=0, encoding="", is_bigendian=0, step=0, data=empty
        )
    encoding, step, array = crop_pixels(array)
    height, width = array.shape[:2]
    return image_type(
        header=header,
        height=height,
        width=width,
        encoding=encoding,
        is_bigendian=0,
        step=step,
        data=array.reshape(-1).view(np.uint8),
    )


def pose_list_to_msg(people: PeoplePoseList, encoding: Encoding) -> Any:
    """A PeoplePoseList as a rosbags message object of the given wire format."""
    store = typestore(encoding)
    header = make_header(store, people.stamp_ns, people.frame_id)
    pose_type = store.types["geometry_msgs/msg/Pose"]
    point_type = store.types["geometry_msgs/msg/Point"]
    quat_type = store.types["geometry_msgs/msg/Quaternion"]
    person_type = store.types[PEOPLE_POSE]
    poses = []
    for person in people.poses:
        qx, qy, qz, qw = person.orientation
        poses.append(
            person_type(
                header=header,
                pose=pose_type(
                    position=point_type(*person.position),
                    orientation=quat_type(x=qx, y=qy, z=qz, w=qw),
                ),
                confidence=float(person.confidence),
                std_dev=float(person.std_dev),
                rgb=_image(store, person.rgb, header),
                depth=_image(store, person.depth, header),
                user=_image(store, person.user, header),
                images_offsetx=clip_int16(person.offset_x),
                images_offsety=clip_int16(person.offset_y),
                attributes_names=list(person.attributes.keys()),
                attributes_values=list(person.attributes.values()),
                person_name=person.person_name,
            )
        )
    return store.types[PEOPLE_POSE_LIST](header=header, method=people.method, poses=poses)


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
            metadata=[],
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
            metadata=[],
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
            metadata=[],
        )
        for t in shapes.texts
    ]
    return types[IMAGE_ANNOTATIONS](
        timestamp=time, circles=circles, points=boxes, texts=texts, metadata=[]
    )
