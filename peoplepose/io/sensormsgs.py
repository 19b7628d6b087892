"""Old path of ``peoplepose.io.messages.sensor``, kept while synth/ still imports it from here."""

from peoplepose.io.messages.sensor import (
    CAMERA_INFO,
    IMAGE,
    camera_info_message,
    image_message,
    pinhole_info,
)

__all__ = ["CAMERA_INFO", "IMAGE", "camera_info_message", "image_message", "pinhole_info"]
