"""How a run's image annotations go with a recording's images: foxglove_msgs/ImageAnnotations
in the recording's ROS encoding over ROS images, foxglove.ImageAnnotations in protobuf or JSON
(the images' own encoding) over Foxglove SDK images; and the profile of the output MCAP."""

from __future__ import annotations

from dataclasses import dataclass

from peoplepose.frame import Frame
from peoplepose.io.messages.definitions import IMAGE_ANNOTATIONS
from peoplepose.io.messages.foxglove import is_foxglove
from peoplepose.io.messages.foxglove_annotations import schema, serialize_image_annotations
from peoplepose.io.output import PROFILE, AtomicMcapWriter
from peoplepose.io.recording import Recording
from peoplepose.people import PeoplePoseList
from peoplepose.pipeline.annotations import annotation_shapes, annotations_bytes


@dataclass(frozen=True)
class Overlay:
    """The annotation channels of one run: ROS ones (``foxglove_encoding`` None) or Foxglove
    ones in ``foxglove_encoding`` (``protobuf`` or ``json``)."""

    recording: Recording
    foxglove_encoding: str | None

    def channel(self, writer: AtomicMcapWriter, topic: str) -> int:
        """The id of an annotation channel on ``topic``, registered with its schema."""
        if self.foxglove_encoding is None:
            return writer.typed_channel(topic, IMAGE_ANNOTATIONS)
        sid = writer.schema(*schema(self.foxglove_encoding))
        return writer.channel(topic, self.foxglove_encoding, sid)

    def encode(self, people: PeoplePoseList, frame: Frame) -> bytes:
        """One frame's annotations of ``people``, stamped with the frame's image stamp."""
        if self.foxglove_encoding is None:
            return annotations_bytes(people, frame.camera, self.recording.encoding)
        shapes = annotation_shapes(people, frame.camera)
        return serialize_image_annotations(shapes, frame.stamp_ns, self.foxglove_encoding)


def overlay_for(recording: Recording) -> Overlay:
    """The annotations that go over the recording's colour images (its depth without them)."""
    channels = {c.topic: c for c in recording.stored_channels()}
    image = recording.roles.get("rgb") or recording.roles.get("depth")
    channel = None if image is None else channels[image.topic]
    if channel is not None and is_foxglove(channel):
        return Overlay(recording, channel.message_encoding)
    return Overlay(recording, None)


def output_profile(recording: Recording) -> str:
    """The MCAP profile of a run's output: the recording's ROS profile when every channel it
    stores is in that encoding, else none ("": e.g. Foxglove SDK protobuf or JSON channels)."""
    encoding = recording.encoding.value
    same = all(c.message_encoding == encoding for c in recording.stored_channels())
    return PROFILE[recording.encoding] if same else ""
