"""The Detector protocol, the registry of the five detectors and their construction."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, fields
from typing import Any, Protocol

from peoplepose.detectors.face import FaceDetector, FaceParams
from peoplepose.detectors.fusion import FusionDetector, FusionParams
from peoplepose.detectors.hog import HogDetector, HogParams
from peoplepose.detectors.multimask import MultimaskDetector, MultimaskParams
from peoplepose.detectors.params import Params, allowed, unit_of
from peoplepose.detectors.ppm import PpmDetector, PpmParams
from peoplepose.detectors.tabletop import TabletopDetector, TabletopParams
from peoplepose.errors import ParameterError
from peoplepose.frame import Frame
from peoplepose.people import PeoplePoseList

STREAMS = frozenset({"rgb", "depth", "labels"})


class Detector(Protocol):
    """A people detector: a pure function of a frame and its parameters."""

    name: str
    requires: frozenset[str]
    params: Any

    def detect(self, frame: Frame) -> PeoplePoseList:
        """The people seen in the frame (``available=False`` when a needed stream is missing)."""
        ...


@dataclass(frozen=True)
class DetectorSpec:
    """A registry entry: the detector class, its parameter dataclass, streams and description."""

    cls: type[Any]
    params: type[Params]
    requires: frozenset[str]
    description: str


REGISTRY: Mapping[str, DetectorSpec] = {
    "face": DetectorSpec(
        FaceDetector,
        FaceParams,
        FaceDetector.requires,
        "Viola-Jones Haar frontal faces, kept when their depth samples are face-sized",
    ),
    "hog": DetectorSpec(
        HogDetector,
        HogParams,
        HogDetector.requires,
        "HOG people windows; the biggest 3-D cluster inside each, human-sized, is the person",
    ),
    "multimask": DetectorSpec(
        MultimaskDetector,
        MultimaskParams,
        MultimaskDetector.requires,
        "user multimask wrapper: each label id is a person at its median 3-D point",
    ),
    "ppm": DetectorSpec(
        PpmDetector,
        PpmParams,
        PpmDetector.requires,
        "polar-perspective map: dense polar floor cells grouped, human-sized groups kept"
        " (the paper's ppm: cut_walls=false, border_width=false, side_on_width_m=0)",
    ),
    "tabletop": DetectorSpec(
        TabletopDetector,
        TabletopParams,
        TabletopDetector.requires,
        "every depth blob standing off the ground plane inside the depth clamp is a person",
    ),
    "fusion": DetectorSpec(
        FusionDetector,
        FusionParams,
        FusionDetector.requires,
        "depth proposals checked by hog and face, weighed by domain, tracked over frames",
    ),
}


def available_detectors() -> list[str]:
    """The registered detector names, sorted."""
    return sorted(REGISTRY)


def spec_of(name: str) -> DetectorSpec:
    """The registry entry of a detector; an unknown name lists the valid ones."""
    if name not in REGISTRY:
        msg = f"unknown detector {name!r}; valid: {', '.join(available_detectors())}"
        raise ParameterError(msg)
    return REGISTRY[name]


def make_params(name: str, **params: Any) -> Params:
    """The parameter dataclass of a detector; an unknown parameter lists the valid ones."""
    spec = spec_of(name)
    valid = spec.params.field_names()
    unknown = sorted(set(params) - set(valid))
    if unknown:
        msg = f"detector {name!r} has no parameter {unknown[0]!r}; valid: {', '.join(valid)}"
        raise ParameterError(msg)
    return spec.params(**params)


def make_detector(name: str, **params: Any) -> Detector:
    """A detector by registry name, with parameters overriding its defaults.

    Raises ParameterError for an unknown name or parameter, or a value of the wrong type or
    out of its range; DetectorError when a model it needs (face's Haar cascade) will not load.
    """
    detector: Detector = spec_of(name).cls(make_params(name, **params))
    return detector


def describe_detectors() -> str:
    """Each detector, the streams it needs and its parameters (unit, default, doc)."""
    lines: list[str] = []
    for name in available_detectors():
        spec = REGISTRY[name]
        lines.append(f"{name}  (needs {', '.join(sorted(spec.requires))})  {spec.description}")
        rows = [
            (
                f.name,
                unit_of(f.name) or "-",
                repr(f.default),
                allowed(f.metadata),
                f.metadata["doc"],
            )
            for f in fields(spec.params)
        ]
        widths = [max(len(row[i]) for row in rows) for i in range(4)]
        for row in rows:
            cells = [cell.ljust(width) for cell, width in zip(row[:4], widths, strict=True)]
            lines.append("    " + "  ".join(cells) + "  " + row[4])
        lines.append("")
    return "\n".join(lines).rstrip() + "\n"
