"""The human-size check of a 3-D box, shared by the depth-based detectors."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt


@dataclass(frozen=True)
class HumanBox:
    """Allowed width, height and thickness (metres) of a person's 3-D box."""

    min_width_m: float
    max_width_m: float
    min_height_m: float
    max_height_m: float
    min_thickness_m: float
    max_thickness_m: float

    def fits(self, width: float, height: float, thickness: float) -> bool:
        """True when the box has human dimensions."""
        return bool(
            self.min_width_m <= width <= self.max_width_m
            and self.min_height_m <= height <= self.max_height_m
            and self.min_thickness_m <= thickness <= self.max_thickness_m
        )


def human_box(params: object) -> HumanBox:
    """The HumanBox of a parameter dataclass that declares its six fields."""
    names = HumanBox.__dataclass_fields__
    return HumanBox(**{name: float(getattr(params, name)) for name in names})


def dims_text(dims: npt.ArrayLike) -> dict[str, str]:
    """Attributes width_m / thickness_m of a (width, height, thickness) triple."""
    d = np.asarray(dims, np.float64)
    return {"width_m": f"{d[0]:.2f}", "thickness_m": f"{d[2]:.2f}"}
