"""The detector names in the paper's order, and one colour per method.

The order is the report's and the summary's (Ramey et al. 2017, Table 2, then fusion); the
colours are shared by the report's figures and the Foxglove image annotations.
"""

from __future__ import annotations

METHOD_COLOURS = {
    "multimask": "#1f77b4",
    "tabletop": "#ff7f0e",
    "face": "#2ca02c",
    "ppm": "#9467bd",
    "hog": "#8c564b",
    "fusion": "#d62728",
}
METHOD_ORDER = tuple(METHOD_COLOURS)
"""Every detector name this package defines, in the report's order."""
OTHER_COLOURS = ("#e377c2", "#17becf", "#bcbd22", "#7f7f7f")


def colour(method: str) -> str:
    """The colour of one method, as ``#rrggbb``; unknown methods get a stable other colour."""
    return METHOD_COLOURS.get(method, OTHER_COLOURS[sum(map(ord, method)) % len(OTHER_COLOURS)])


def colour_rgb(method: str) -> tuple[float, float, float]:
    """The colour of one method as (r, g, b) in 0..1."""
    code = colour(method)
    return int(code[1:3], 16) / 255.0, int(code[3:5], 16) / 255.0, int(code[5:7], 16) / 255.0
