"""Parameter dataclasses: declared ranges and docs per field, checked on construction."""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from typing import Any

from peoplepose.errors import ParameterError

UNITS = {"_m": "m", "_px": "px", "_deg": "deg", "_frac": "fraction", "_s": "s", "_n": "count"}


def param(
    default: Any,
    doc: str,
    lo: float | None = None,
    hi: float | None = None,
    choices: tuple[str, ...] | None = None,
) -> Any:
    """A dataclass field with a one-line doc, an inclusive range [lo, hi] or a set of choices."""
    return field(default=default, metadata={"doc": doc, "lo": lo, "hi": hi, "choices": choices})


def unit_of(name: str) -> str:
    """The unit a parameter name declares by its suffix (``max_depth_m`` -> ``m``), or ``""``."""
    return next((unit for suffix, unit in UNITS.items() if name.endswith(suffix)), "")


def allowed(meta: Any) -> str:
    """The allowed values of a field as text: ``[0.5, 15]``, ``>= 0`` or ``one of 'a', 'b'``."""
    if meta.get("choices"):
        return "one of " + ", ".join(repr(c) for c in meta["choices"])
    lo, hi = meta.get("lo"), meta.get("hi")
    if lo is not None and hi is not None:
        return f"[{lo:g}, {hi:g}]"
    if lo is not None:
        return f">= {lo:g}"
    if hi is not None:
        return f"<= {hi:g}"
    return "any"


def _checked(name: str, value: Any, default: Any, meta: Any) -> Any:
    kind = type(default)
    if kind is float and isinstance(value, int) and not isinstance(value, bool):
        value = float(value)
    if type(value) is not kind:
        msg = f"{name} must be {kind.__name__}, but got {value!r} ({type(value).__name__})"
        raise ParameterError(msg)
    if kind is float and math.isnan(value):
        msg = f"{name} must be a number in {allowed(meta)}, but got NaN"
        raise ParameterError(msg)
    lo, hi, choices = meta.get("lo"), meta.get("hi"), meta.get("choices")
    if choices and value not in choices:
        msg = f"{name} must be {allowed(meta)}, but got {value!r}"
        raise ParameterError(msg)
    if kind in (int, float) and (
        (lo is not None and value < lo) or (hi is not None and value > hi)
    ):
        where = allowed(meta)
        msg = f"{name} must be {'in ' if where.startswith('[') else ''}{where}, but got {value!r}"
        raise ParameterError(msg)
    return value


@dataclass(frozen=True)
class Params:
    """Base of every detector's parameters: types, ranges and min <= max pairs checked."""

    def __post_init__(self) -> None:
        """Coerce ints to floats where a float is declared and check every field."""
        for f in fields(self):
            value = _checked(f.name, getattr(self, f.name), f.default, f.metadata)
            object.__setattr__(self, f.name, value)
        names = {f.name for f in fields(self)}
        for name in sorted(names):
            if name.startswith("min_"):
                other = "max_" + name[4:]
            elif name.endswith("_low"):
                other = name[:-4] + "_high"
            else:
                continue
            if other in names:
                lo, hi = getattr(self, name), getattr(self, other)
                if lo > hi:
                    msg = f"{name} ({lo!r}) must not exceed {other} ({hi!r})"
                    raise ParameterError(msg)

    @classmethod
    def field_names(cls) -> list[str]:
        """The parameter names, in declaration order."""
        return [f.name for f in fields(cls)]
