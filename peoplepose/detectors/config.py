"""Detector parameters from a TOML file: ``[detectors.<name>]`` tables of ``key = value``."""

from __future__ import annotations

import tomllib
from pathlib import Path
from typing import Any

from peoplepose.detectors.base import available_detectors, make_params
from peoplepose.errors import ParameterError


def load_config(path: Path) -> dict[str, dict[str, Any]]:
    """Per-detector parameters of a TOML file, each checked by the detector's dataclass.

    Tables other than ``[detectors]`` belong to other parts and are left alone. An unknown
    detector or key, a wrong type or an out-of-range value raises ParameterError naming the
    file, the detector and the key.
    """
    path = Path(path)
    try:
        with path.open("rb") as stream:
            document = tomllib.load(stream)
    except tomllib.TOMLDecodeError as err:
        msg = f"{path}: not valid TOML: {err}"
        raise ParameterError(msg) from err
    section = document.get("detectors", {})
    if not isinstance(section, dict):
        msg = f"{path}: [detectors] must be a table of [detectors.<name>] tables"
        raise ParameterError(msg)
    config: dict[str, dict[str, Any]] = {}
    for name, values in section.items():
        if name not in available_detectors():
            msg = f"{path}: unknown detector {name!r}; valid: {', '.join(available_detectors())}"
            raise ParameterError(msg)
        if not isinstance(values, dict):
            msg = f"{path}: detectors.{name} must be a table of key = value"
            raise ParameterError(msg)
        for key, value in values.items():
            try:
                make_params(name, **{key: value})
            except ParameterError as err:
                msg = f"{path}: [detectors.{name}] {key}: {err}"
                raise ParameterError(msg) from err
        try:
            make_params(name, **values)
        except ParameterError as err:
            msg = f"{path}: [detectors.{name}]: {err}"
            raise ParameterError(msg) from err
        config[name] = dict(values)
    return config
