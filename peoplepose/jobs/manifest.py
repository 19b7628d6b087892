"""The run manifest (DIR/manifest.json): what is done, with which input and settings."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from peoplepose.atomicfile import atomic_path

MANIFEST = "manifest.json"
VERSION = 1


@dataclass
class Manifest:
    """Done units and recordings, keyed by output stem; saved atomically after each change."""

    path: Path
    settings: str
    recordings: dict[str, dict[str, Any]] = field(default_factory=dict)

    @classmethod
    def load(cls, out_dir: Path, settings: str) -> Manifest:
        """The manifest of ``out_dir``; entries made with other settings are dropped."""
        path = out_dir / MANIFEST
        try:
            data = json.loads(path.read_text())
        except (OSError, ValueError):
            return cls(path, settings)
        if data.get("version") != VERSION or data.get("settings") != settings:
            return cls(path, settings)
        return cls(path, settings, dict(data.get("recordings", {})))

    def entry(self, stem: str, fingerprint: str, source: Path) -> dict[str, Any]:
        """The entry of a recording, reset when its input changed."""
        entry = self.recordings.get(stem)
        if entry is None or entry.get("fingerprint") != fingerprint:
            entry = {
                "fingerprint": fingerprint,
                "source": str(source),
                "units": {},
                "status": "pending",
            }
            self.recordings[stem] = entry
        return entry

    def save(self) -> None:
        """Write the manifest under a temporary name and rename it into place."""
        data = {"version": VERSION, "settings": self.settings, "recordings": self.recordings}
        with atomic_path(self.path) as tmp:
            tmp.write_text(json.dumps(data, sort_keys=True, separators=(",", ":")))
