"""Estimate the fusion detector's source reliabilities from the tables of a labelled run."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import pyarrow.parquet as pq

from peoplepose.atomicfile import atomic_path
from peoplepose.detectors.fusion.params import SOURCE_NAMES, FusionParams
from peoplepose.errors import RecordingError

ALL = "ALL"


def fit_reliabilities(run_dir: str | Path) -> dict[str, float]:
    """``rel_<source>`` = the source's precision over every recording of the run (ALL rows).

    Sources the run did not score keep their defaults (they are left out of the result).
    Raises FileNotFoundError when ``run_dir`` has no summary table, RecordingError when it has
    no scored rows.
    """
    path = Path(run_dir) / "summary.parquet"
    if not path.exists():
        raise FileNotFoundError(2, "no summary table (run `peoplepose run` first)", str(path))
    table = pq.read_table(path, columns=["recording", "method", "precision", "tp", "fp"])
    fitted: dict[str, float] = {}
    rows = table.to_pylist()
    if not any(r["tp"] is not None for r in rows):
        raise RecordingError(path, "no scored rows: the run had no labels or ground truth")
    for row in rows:
        method, precision = row["method"], row["precision"]
        if row["recording"] != ALL or method not in SOURCE_NAMES or precision is None:
            continue
        if math.isfinite(precision):
            fitted[f"rel_{method}"] = round(float(precision), 3)
    params: dict[str, Any] = dict(fitted)
    FusionParams(**params)  # the fitted values must be valid parameters
    return fitted


def write_params(fitted: dict[str, float], out: str | Path) -> Path:
    """Write ``[detectors.fusion]`` parameters as TOML that ``--config`` reads, atomically;
    raises OutputError naming ``out`` when it cannot be written."""
    target = Path(out)
    lines = ["# fitted by `peoplepose fit-fusion` from a labelled run", "[detectors.fusion]"]
    lines += [f"{key} = {value!r}" for key, value in sorted(fitted.items())]
    with atomic_path(target) as tmp:
        tmp.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return target


def fit_fusion(run_dir: str | Path, out: str | Path = "params.toml") -> Path:
    """Fit the reliabilities of ``run_dir`` and write them to ``out``; raises
    FileNotFoundError without a summary table, RecordingError when it has no scored rows,
    OutputError when ``out`` cannot be written."""
    return write_params(fit_reliabilities(run_dir), out)
