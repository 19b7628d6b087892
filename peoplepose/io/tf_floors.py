"""A recording's tf: its transform messages read, and the floor it gives each frame.

The static transforms are read once, from the whole recording, when the first frame asks;
the dynamic ones come with each frame's pairing (``sync``). A frame whose camera frame the
tree does not chain to a base frame gets no floor from tf (one log line per camera frame
says so), and its detectors fit one.
"""

from __future__ import annotations

import logging
from pathlib import Path

from peoplepose.errors import DecodeError
from peoplepose.frame import FloorPlane
from peoplepose.io.decoding import unpack
from peoplepose.io.formats.source import Source
from peoplepose.io.messages.definitions import Encoding
from peoplepose.io.messages.tf import Transform, parse_tf
from peoplepose.io.stored import Payload
from peoplepose.io.sync import Candidate
from peoplepose.io.transforms import BASE_FRAMES, TransformTree

log = logging.getLogger(__name__)


class TfFloors:
    """The transforms of one recording (``topics``: role "tf" / "tf_static" -> topic)."""

    def __init__(self, source: Source, topics: dict[str, str]) -> None:
        self.path: Path = source.path
        self._source = source
        self.topics = topics
        self._tree: TransformTree | None = None
        self._static_floors: dict[str, FloorPlane | None] = {}
        self._told: set[tuple[str, str]] = set()

    def transforms(self, topic: str, data: Payload) -> list[Transform]:
        """The transforms of one TFMessage payload of ``topic`` (zstd undone); a DecodeError
        naming the file and topic when it is malformed."""
        encoding = Encoding(self._source.channels[topic].message_encoding)
        try:
            return parse_tf(data, encoding)
        except ValueError as err:
            raise DecodeError(self.path, f"malformed TFMessage: {err}", topic) from err

    def tree(self) -> TransformTree:
        """The static transforms of the whole recording, read on first use."""
        if self._tree is None:
            topic = self.topics.get("tf_static")
            static: list[Transform] = []
            if topic is not None:
                for raw in self._source.read([topic], None, None):
                    static += self.transforms(topic, unpack(raw.data, self.path, topic))
            self._tree = TransformTree(static)
        return self._tree

    def floor(
        self, camera_frame: str, stamp_ns: int, dynamic: list[Candidate]
    ) -> FloorPlane | None:
        """The floor tf gives ``camera_frame`` at ``stamp_ns`` (with the dynamic transform
        messages ``dynamic``); None, told once per camera frame, where it gives none."""
        if "tf" not in self.topics:
            if camera_frame not in self._static_floors:
                self._static_floors[camera_frame] = self._floor(camera_frame, stamp_ns, [])
            return self._static_floors[camera_frame]
        moving = [t for c in dynamic for t in c.transforms or ()]
        return self._floor(camera_frame, stamp_ns, moving)

    def _floor(
        self, camera_frame: str, stamp_ns: int, moving: list[Transform]
    ) -> FloorPlane | None:
        found = self.tree().floor(camera_frame, stamp_ns, moving)
        if found is None:
            self._tell(
                camera_frame,
                "none",
                "%s: tf has no chain from %r to a base frame (%s) at %d ns; the floor is fitted",
                ", ".join(BASE_FRAMES),
                stamp_ns,
            )
        elif found.offset_m <= 0:
            self._tell(
                camera_frame,
                "below",
                "%s: tf puts camera frame %r %.3f m below the floor of %r; the floor is fitted",
                found.offset_m,
                found.base_frame,
            )
            return None
        else:
            self._tell(
                camera_frame,
                found.base_frame,
                "%s: camera frame %r: the floor is the z = 0 plane of tf frame %r",
                found.base_frame,
            )
        return found

    def _tell(self, camera_frame: str, what: str, text: str, *args: object) -> None:
        """Log ``text`` once per camera frame and kind of outcome (a warning unless it is a
        floor found)."""
        if (camera_frame, what) in self._told:
            return
        self._told.add((camera_frame, what))
        level = logging.INFO if what not in ("none", "below") else logging.WARNING
        log.log(level, text, self.path, camera_frame, *args)
