"""One colour per method, shared by the report's figures and the Foxglove annotations."""

from __future__ import annotations

PALETTE = {
    "multimask": "#1f77b4",
    "tabletop": "#ff7f0e",
    "face": "#2ca02c",
    "ppm": "#9467bd",
    "hog": "#8c564b",
    "fusion": "#d62728",
}
OTHER_COLOURS = ("#e377c2", "#17becf", "#bcbd22", "#7f7f7f")


def colour(method: str) -> str:
    """The colour of one method, as ``#rrggbb``; unknown methods get a stable other colour."""
    return PALETTE.get(method, OTHER_COLOURS[sum(map(ord, method)) % len(OTHER_COLOURS)])


def colour_rgb(method: str) -> tuple[float, float, float]:
    """The colour of one method as (r, g, b) in 0..1."""
    code = colour(method)
    return int(code[1:3], 16) / 255.0, int(code[3:5], 16) / 255.0, int(code[5:7], 16) / 255.0
