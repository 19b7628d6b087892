"""The human-size limits of a 3-D box, declared once for the depth-based detectors' parameters."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from peoplepose.detectors.params import Params, param

MAX_BODY_M = 5.0  # upper end of every limit's range: no body box is larger


def body_limit(default: float, doc: str) -> Any:
    """A body-box limit redeclared by a detector whose paper sets it otherwise (0..5 m)."""
    return param(default, doc, 0.0, MAX_BODY_M)


@dataclass(frozen=True)
class BodyBoxParams(Params):
    """Allowed width, height and thickness (metres) of a person's 3-D box, from the human body;
    a detector's parameters inherit them and redeclare with ``body_limit`` those it sets
    otherwise."""

    min_width_m: float = body_limit(0.2, "narrowest person box (side-on: a chest's depth)")
    max_width_m: float = body_limit(1.5, "widest person box (arms out)")
    min_height_m: float = body_limit(1.0, "lowest top of a person box above the floor (a child)")
    max_height_m: float = body_limit(
        2.2, "highest top of a person box above the floor (tallest: 2.1 m)"
    )
    min_thickness_m: float = body_limit(
        0.0, "thinnest person box (front to back; depth sees the front)"
    )
    max_thickness_m: float = body_limit(1.0, "thickest person box (front to back: a stride)")

    def human_sized(self, width: float, height: float, thickness: float) -> bool:
        """True when a box of these dimensions (metres) is within the limits."""
        return bool(
            self.min_width_m <= width <= self.max_width_m
            and self.min_height_m <= height <= self.max_height_m
            and self.min_thickness_m <= thickness <= self.max_thickness_m
        )


def dims_text(dims: npt.ArrayLike) -> dict[str, str]:
    """Attributes width_m / thickness_m of a (width, height, thickness) triple."""
    d = np.asarray(dims, np.float64)
    return {"width_m": f"{d[0]:.2f}", "thickness_m": f"{d[2]:.2f}"}
