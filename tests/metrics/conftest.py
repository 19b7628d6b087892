"""A small run directory built by hand: real UC3M frames, a real MCAP, real tables."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from shared_data import shared_data_dir

from peoplepose.frame import Frame
from peoplepose.io.importers.uc3m import read_frame, to_frame
from peoplepose.io.messages.definitions import PEOPLE_POSE_LIST, Encoding
from peoplepose.io.messages.people import serialize_pose_list
from peoplepose.io.messages.sensor import image_message
from peoplepose.io.output import AtomicMcapWriter
from peoplepose.metrics.scoring import score_people
from peoplepose.metrics.tables import (
    TableWriter,
    summarize,
    truth_rows,
    write_table,
)
from peoplepose.metrics.truth import frame_truth
from peoplepose.people import PeoplePose, PeoplePoseList

RECORDINGS = {"lab": ["david_arnaud1", "alberto1", "empty_lab"], "juggle": ["juggling1"]}
STEP_NS = 200_000_000
RGB_TOPIC = "/camera/rgb/image_raw"


def _frames(names: list[str]) -> list[Frame]:
    frames = []
    data = shared_data_dir() / "uc3m" / "depth"
    for index, name in enumerate(names):
        frame = to_frame(read_frame(data, name), index=index)
        frame.stamp_ns = 1_000_000_000 + index * STEP_NS
        frames.append(frame)
    return frames


def _mask_person(frame: Frame, person_id: int, shift_m: float) -> PeoplePose:
    """A detection cut from the label mask of one person, its position shifted along x."""
    assert frame.labels is not None and frame.rgb is not None and frame.depth is not None
    ys, xs = np.nonzero(frame.labels == person_id)
    y0, y1, x0, x1 = ys.min(), ys.max() + 1, xs.min(), xs.max() + 1
    user = ((frame.labels[y0:y1, x0:x1] == person_id) * 255).astype(np.uint8)
    points = frame.points()[y0:y1, x0:x1][user > 0]
    position = np.nanmedian(points, axis=0) + np.array([shift_m, 0.0, 0.0])
    return PeoplePose(
        position=(float(position[0]), float(position[1]), float(position[2])),
        confidence=0.9,
        rgb=frame.rgb[y0:y1, x0:x1].copy(),
        depth=frame.depth[y0:y1, x0:x1].copy(),
        user=user,
        offset_x=int(x0),
        offset_y=int(y0),
        attributes={"track_id": f"t{person_id}"},
    )


def detect(method: str, frame: Frame) -> PeoplePoseList:
    """Made-up detectors with known results: mask (good), box (poor), face (sometimes off)."""
    people = PeoplePoseList(method, stamp_ns=frame.stamp_ns, frame_id=frame.frame_id)
    ids = [] if frame.labels is None else [int(i) for i in np.unique(frame.labels) if i]
    if method == "multimask":
        people.poses = [_mask_person(frame, i, 0.05) for i in ids]
    elif method == "hog":
        people.poses = [
            PeoplePose(
                (0.0, 0.0, 3.5),
                confidence=0.4,
                offset_x=260,
                offset_y=120,
                user=np.full((200, 120), 255, np.uint8),
            )
        ]
    elif method == "face":
        people.available = frame.index != 1
        people.poses = [_mask_person(frame, ids[0], 0.8)] if ids and people.available else []
    return people


METHODS = ("multimask", "hog", "face")


def build_run(out_dir: Path, gate_m: float = 0.5) -> Path:
    """Write <stem>.mcap, the per-recording tables and summary.parquet for RECORDINGS."""
    frames_tables = []
    for stem, names in RECORDINGS.items():
        with (
            AtomicMcapWriter(out_dir / f"{stem}.mcap") as mcap,
            TableWriter(out_dir, stem, flush_rows=2) as tables,
        ):
            rgb = mcap.typed_channel(RGB_TOPIC, "sensor_msgs/msg/Image")
            channels = {m: mcap.typed_channel(f"/people/{m}", PEOPLE_POSE_LIST) for m in METHODS}
            for frame in _frames(names):
                assert frame.rgb is not None
                mcap.write(
                    rgb, frame.stamp_ns, image_message(frame.rgb, "rgb8", frame.stamp_ns, "camera")
                )
                truth = frame_truth(frame)
                assert truth is not None
                tables.add_truth(truth_rows(stem, frame.index, frame.stamp_ns, truth))
                for method in METHODS:
                    people = detect(method, frame)
                    data = serialize_pose_list(people, Encoding.CDR)
                    mcap.write(channels[method], frame.stamp_ns, data)
                    scored = score_people(truth, people, gate_m)
                    tables.add_result(
                        stem, frame.index, frame.stamp_ns, people, truth, scored, 12.5
                    )
        frames_tables.append(out_dir / "frames" / f"{stem}.parquet")
    statuses = {"lab": ("ok", None), "broken": ("failed", "broken.mcap: truncated")}
    write_table(summarize(frames_tables, statuses, gate_m), out_dir / "summary.parquet")
    return out_dir


@pytest.fixture(scope="session")
def run_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A finished run directory (no report yet)."""
    return build_run(tmp_path_factory.mktemp("run"))
