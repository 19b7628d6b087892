"""What a run is asked to do: detectors, their parameters, scoring gate and stream choice."""

from __future__ import annotations

import hashlib
import json
import math
from collections.abc import Mapping
from dataclasses import asdict, dataclass, field
from functools import cache
from pathlib import Path
from typing import Any, TypedDict

from peoplepose.assignment import DEFAULT_GATE_M
from peoplepose.errors import ParameterError


class StreamTopics(TypedDict):
    """Stream overrides, as keyword arguments of ``open_recording``."""

    rgb_topic: str | None
    depth_topic: str | None
    info_topic: str | None
    labels_topic: str | None


@dataclass(frozen=True)
class RunSettings:
    """Settings of one run, shared by every recording and slice (picklable for workers).

    ``detectors`` None means every registered detector whose streams the recording has.
    ``params`` maps a detector name to its parameter overrides (from ``--config``).
    ``scene`` writes the ``/people/<method>/scene`` channels (3-D people; ``--no-scene``).
    """

    detectors: tuple[str, ...] | None = None
    params: Mapping[str, Mapping[str, Any]] = field(default_factory=dict)
    gate_m: float = DEFAULT_GATE_M
    rgb_topic: str | None = None
    depth_topic: str | None = None
    info_topic: str | None = None
    labels_topic: str | None = None
    scene: bool = True

    def __post_init__(self) -> None:
        if math.isnan(self.gate_m) or self.gate_m <= 0:
            msg = f"gate_m must be > 0 metres (or inf), got {self.gate_m}"
            raise ParameterError(msg)

    def topics(self) -> StreamTopics:
        """The stream overrides as keyword arguments of ``open_recording``."""
        return StreamTopics(
            rgb_topic=self.rgb_topic,
            depth_topic=self.depth_topic,
            info_topic=self.info_topic,
            labels_topic=self.labels_topic,
        )

    def fingerprint(self) -> str:
        """A stable hash of everything that changes the outputs (for resuming runs): these
        settings and the code of peoplepose itself (its defaults and detectors)."""
        data = asdict(self)
        data["params"] = {k: dict(v) for k, v in sorted(self.params.items())}
        data["code"] = source_digest(Path(__file__).resolve().parents[1])
        text = json.dumps(data, sort_keys=True, default=str)
        return hashlib.sha256(text.encode()).hexdigest()[:16]


@cache
def source_digest(package: Path) -> str:
    """A hash of the names and contents of every ``.py`` file under ``package``: outputs of
    another version of the code (new defaults, a mended detector) are not taken as done."""
    digest = hashlib.sha256()
    for path in sorted(package.rglob("*.py")):
        digest.update(path.relative_to(package).as_posix().encode())
        digest.update(b"\0")
        digest.update(path.read_bytes())
        digest.update(b"\0")
    return digest.hexdigest()[:16]
