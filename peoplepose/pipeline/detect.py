"""Run detectors over the frames of one recording (or one time slice of it).

A slice writes a *part* in one pass over its time range: an MCAP with the range's input
messages, unchanged, and the ``/people/<method>`` lists with their image annotations, in
one log-time order; and the detections, frames and truth table rows. ``assemble`` puts the
parts of a recording one after another, so one worker or many give the same outputs.
"""

from __future__ import annotations

import logging
import time
import traceback
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pyarrow as pa
from mcap.writer import CompressionType

from peoplepose.detectors import REGISTRY, Detector, make_detector
from peoplepose.detectors.poses import unavailable
from peoplepose.errors import ParameterError, StreamError
from peoplepose.frame import Frame
from peoplepose.io.messages.definitions import PEOPLE_POSE_LIST
from peoplepose.io.messages.people import serialize_pose_list
from peoplepose.io.output import AtomicMcapWriter
from peoplepose.io.recording import Recording, open_recording
from peoplepose.metrics.scoring import score_people
from peoplepose.metrics.tables import TableWriter, truth_rows
from peoplepose.metrics.truth import frame_truth
from peoplepose.people import PeoplePoseList
from peoplepose.pipeline.naming import people_topic
from peoplepose.pipeline.ordered import OrderedWriter
from peoplepose.pipeline.overlay import output_profile, overlay_for
from peoplepose.pipeline.scene import scene_bytes, scene_channel
from peoplepose.pipeline.settings import RunSettings

log = logging.getLogger(__name__)
PART_COMPRESSION = CompressionType.LZ4
Progress = Callable[[int], None]


@dataclass
class SlicePart:
    """What one slice produced: its part files and how it went.

    ``frames_table`` is the frame rows in memory, for the run's summary, and is not kept in
    the manifest.
    """

    recording: str
    start_ns: int | None
    end_ns: int | None
    frames: int = 0
    mcap: Path | None = None
    tables: dict[str, Path] = field(default_factory=dict)
    methods: tuple[str, ...] = ()
    frame_errors: int = 0
    frames_table: pa.Table | None = field(default=None, repr=False, compare=False)

    def to_record(self) -> dict[str, Any]:
        """The part as JSON-ready data for the run manifest."""
        return {
            "recording": self.recording,
            "start_ns": self.start_ns,
            "end_ns": self.end_ns,
            "frames": self.frames,
            "mcap": None if self.mcap is None else str(self.mcap),
            "tables": {k: str(v) for k, v in self.tables.items()},
            "methods": list(self.methods),
            "frame_errors": self.frame_errors,
        }

    @classmethod
    def from_record(cls, data: dict[str, Any]) -> SlicePart:
        """A part back from its manifest record."""
        mcap = data.get("mcap")
        return cls(
            recording=data["recording"],
            start_ns=data["start_ns"],
            end_ns=data["end_ns"],
            frames=int(data["frames"]),
            mcap=None if mcap is None else Path(mcap),
            tables={k: Path(v) for k, v in data["tables"].items()},
            methods=tuple(data["methods"]),
            frame_errors=int(data["frame_errors"]),
        )

    def complete(self) -> bool:
        """Whether every file of the part is still there."""
        files = [self.mcap, *self.tables.values()]
        return all(f is not None and f.exists() for f in files)


def streams_of(recording: Recording) -> frozenset[str]:
    """The frame streams a recording provides."""
    return frozenset(role for role in ("rgb", "depth", "labels") if role in recording.roles)


def choose_detectors(settings: RunSettings, recording: Recording) -> list[Detector]:
    """The detectors of the run: the asked ones, or every one whose streams are present."""
    have = streams_of(recording)
    if settings.detectors is None:
        names = [name for name, spec in REGISTRY.items() if spec.requires <= have]
    else:
        names = list(settings.detectors)
        for name in names:
            missing = REGISTRY[name].requires - have if name in REGISTRY else frozenset()
            if missing:
                log.warning(
                    "%s: detector %s needs %s, which the recording lacks",
                    recording.path,
                    name,
                    ", ".join(sorted(missing)),
                )
    unknown = set(settings.params) - set(REGISTRY)
    if unknown:
        msg = f"configuration names unknown detectors {sorted(unknown)}; known: {sorted(REGISTRY)}"
        raise ParameterError(msg)
    return [make_detector(name, **dict(settings.params.get(name, {}))) for name in names]


def run_detector(detector: Detector, frame: Frame) -> tuple[PeoplePoseList, float, str | None]:
    """One detector on one frame: its people, its time in ms, and the error if it raised."""
    started = time.perf_counter()
    try:
        people = detector.detect(frame)
    except Exception as err:
        elapsed = (time.perf_counter() - started) * 1000.0
        where = traceback.extract_tb(err.__traceback__)[-1]
        error = f"{type(err).__name__}: {err} ({Path(where.filename).name}:{where.lineno})"
        log.warning("frame %d: detector %s failed: %s", frame.index, detector.name, error)
        return unavailable(detector.name, frame), elapsed, error
    return people, (time.perf_counter() - started) * 1000.0, None


def _frame_log_time(frame: Frame) -> int:
    return frame.stamp_ns if frame.log_time_ns is None else frame.log_time_ns


def detect_slice(
    path: Path,
    stem: str,
    settings: RunSettings,
    part_dir: Path,
    start_ns: int | None = None,
    end_ns: int | None = None,
    progress: Progress | None = None,
) -> SlicePart:
    """Detect people in the frames of ``path`` whose log time is in [start_ns, end_ns).

    People lists, annotations and scenes are logged at their depth message's log time and
    stamped with the frame's stamp.
    """
    tag = "all" if start_ns is None and end_ns is None else f"{start_ns}-{end_ns}"
    part = SlicePart(recording=stem, start_ns=start_ns, end_ns=end_ns)
    with open_recording(path, **settings.topics()) as recording:
        if "depth" not in recording.roles:
            raise StreamError(path, "no depth stream")
        detectors = choose_detectors(settings, recording)
        encoding = recording.encoding
        part.methods = tuple(d.name for d in detectors)
        part.mcap = part_dir / f"{stem}.{tag}.mcap"
        tables = TableWriter(part_dir, f"{stem}.{tag}")
        overlay = overlay_for(recording)
        profile = output_profile(recording)
        with AtomicMcapWriter(part.mcap, encoding, PART_COMPRESSION, profile) as writer, tables:
            ordered = OrderedWriter(writer)
            copy = recording.copies_chunks
            ordered.declare_inputs(recording.stored_channels(), keep_ids=copy)
            channels = {
                d.name: (
                    writer.typed_channel(people_topic(d.name), PEOPLE_POSE_LIST),
                    overlay.channel(writer, f"{people_topic(d.name)}/annotations"),
                )
                for d in detectors
            }
            scenes = {
                d.name: scene_channel(writer, f"{people_topic(d.name)}/scene")
                for d in detectors
                if settings.scene
            }
            if start_ns is None:  # the first slice carries the input's file records
                writer.copy_file_records(recording.file_records())
            stored = ordered.copying(recording.stored(start_ns, end_ns), start_ns, end_ns)
            for frame in recording.frames(start_ns, end_ns, stored):
                log_time = _frame_log_time(frame)
                truth = frame_truth(frame)
                if truth is not None:
                    tables.add_truth(truth_rows(stem, frame.index, frame.stamp_ns, truth))
                for detector in detectors:
                    people, runtime_ms, error = run_detector(detector, frame)
                    people_channel, notes_channel = channels[detector.name]
                    ordered.add(
                        people_channel,
                        log_time,
                        serialize_pose_list(people, encoding),
                    )
                    ordered.add(
                        notes_channel,
                        log_time,
                        overlay.encode(people, frame),
                    )
                    if detector.name in scenes:
                        ordered.add(scenes[detector.name], log_time, scene_bytes(people, encoding))
                    tables.add_result(
                        stem,
                        frame.index,
                        frame.stamp_ns,
                        people,
                        truth,
                        score_people(truth, people, settings.gate_m),
                        runtime_ms,
                        error,
                    )
                    part.frame_errors += error is not None
                ordered.flush_through(log_time)
                part.frames += 1
                if progress is not None:
                    progress(1)
            ordered.flush_through(None)
        part.tables = tables.paths
        part.frames_table = tables.frames_table()
    return part


def detect_recording(
    path: Path,
    stem: str,
    settings: RunSettings,
    part_dir: Path,
    slices: Sequence[tuple[int | None, int | None]] = ((None, None),),
    progress: Progress | None = None,
) -> list[SlicePart]:
    """Every slice of one recording, one after another."""
    return [
        detect_slice(path, stem, settings, part_dir, start, end, progress) for start, end in slices
    ]
