"""Surface materials: per-pixel albedo textures and the depth sensor's response to each."""

from __future__ import annotations

from enum import IntEnum

import numpy as np
import numpy.typing as npt

F32 = npt.NDArray[np.float32]

SKIN_TONES = ((0.93, 0.76, 0.64), (0.85, 0.64, 0.50), (0.72, 0.52, 0.38), (0.48, 0.33, 0.24))
HAIR_COLOURS = ((0.10, 0.07, 0.05), (0.25, 0.16, 0.09), (0.45, 0.32, 0.18), (0.55, 0.52, 0.48))
SHIRTS = (
    (0.75, 0.15, 0.15),
    (0.15, 0.35, 0.7),
    (0.2, 0.55, 0.25),
    (0.85, 0.7, 0.2),
    (0.3, 0.3, 0.32),
    (0.6, 0.3, 0.6),
    (0.9, 0.9, 0.88),
    (0.1, 0.1, 0.12),
    (0.9, 0.45, 0.2),
)
TROUSERS = ((0.15, 0.2, 0.35), (0.1, 0.1, 0.1), (0.35, 0.3, 0.25), (0.25, 0.3, 0.45))


class Material(IntEnum):
    """How a surface is textured and how the depth sensor sees it."""

    PLAIN = 0
    TILES = 1
    WOOD = 2
    FABRIC = 3
    STRIPES = 4
    FACE = 5
    FOLIAGE = 6
    SCREEN = 7
    WALL = 8


# probability that the depth sensor returns nothing on the surface (dark, glossy, fuzzy)
DEPTH_DROPOUT = np.zeros(len(Material), np.float32)
DEPTH_DROPOUT[Material.SCREEN] = 1.0
DEPTH_DROPOUT[Material.FOLIAGE] = 0.12


def hash_noise(cells: npt.NDArray[np.float64]) -> F32:
    """A deterministic pseudo-random value in [0, 1) per integer cell (N, 3)."""
    dot = cells @ np.array([12.9898, 78.233, 37.719])
    frac: F32 = np.modf(np.abs(np.sin(dot)) * 43758.5453)[0].astype(np.float32)
    return frac


def _face(local: npt.NDArray[np.float64], skin: F32, hair: F32) -> F32:
    """A head's albedo from points in its unit-sphere frame (x lateral, y forward, z up)."""
    x, y, z = local[:, 0], local[:, 1], local[:, 2]
    azimuth = np.degrees(np.arctan2(x, y))
    elevation = np.degrees(np.arcsin(np.clip(z, -1.0, 1.0)))
    out = skin.copy()
    is_hair = (elevation > 28.0) | ((np.abs(azimuth) > 75.0) & (elevation > -25.0))
    is_hair |= (np.abs(azimuth) > 110.0) & (elevation > -45.0)
    eye = ((np.abs(np.abs(azimuth) - 20.0) / 10.0) ** 2 + ((elevation - 8.0) / 5.0) ** 2) < 1.0
    brow = (np.abs(np.abs(azimuth) - 20.0) < 13.0) & (np.abs(elevation - 17.0) < 2.5)
    mouth = (np.abs(azimuth) < 15.0) & (np.abs(elevation + 26.0) < 3.5)
    nose_shadow = (np.abs(azimuth) < 6.0) & (elevation < 0.0) & (elevation > -14.0)
    out[eye] = skin[eye] * 0.25
    out[brow] = hair[brow] * 0.8 + 0.05
    out[mouth] = skin[mouth] * np.array([0.55, 0.32, 0.32], np.float32)
    out[nose_shadow] = skin[nose_shadow] * 0.85
    out[is_hair] = hair[is_hair]
    return out


def albedo(
    material: npt.NDArray[np.uint8],
    colour: F32,
    world: npt.NDArray[np.float64],
    head_local: npt.NDArray[np.float64],
    hair: F32,
) -> F32:
    """Per-pixel albedo (N, 3) in 0..1 from material ids, base colours and world points (N, 3).

    ``head_local`` holds the FACE pixels' points in their head's unit frame, ``hair`` their
    hair colour (both in the order the FACE pixels appear).
    """
    out = colour.copy()
    tiles = material == Material.TILES
    if tiles.any():
        cell = np.floor(world[tiles] / 0.45)
        tone = 0.85 + 0.3 * hash_noise(cell)
        frac = world[tiles] / 0.45 - cell
        grout = (np.minimum(frac[:, 0], frac[:, 1]) < 0.03) | (
            np.maximum(frac[:, 0], frac[:, 1]) > 0.97
        )
        out[tiles] *= np.where(grout, 0.6, tone)[:, None]
    wood = material == Material.WOOD
    if wood.any():
        w = world[wood]
        rings = 0.9 + 0.1 * np.sin((w[:, 0] + w[:, 1]) * 70.0 + 3.0 * np.sin(w[:, 2] * 6.0))
        out[wood] *= rings[:, None].astype(np.float32)
    stripes = material == Material.STRIPES
    if stripes.any():
        band = np.floor(world[stripes, 2] / 0.06) % 2
        out[stripes] *= np.where(band > 0, 0.55, 1.0)[:, None].astype(np.float32)
    wall = material == Material.WALL
    if wall.any():
        out[wall] *= (0.96 + 0.06 * hash_noise(np.floor(world[wall] * 7.0)))[:, None]
    foliage = material == Material.FOLIAGE
    if foliage.any():
        leaf = hash_noise(np.floor(world[foliage] * 40.0))
        out[foliage] *= (0.45 + 0.9 * leaf)[:, None]
    fabric = material == Material.FABRIC
    if fabric.any():
        out[fabric] *= (0.9 + 0.1 * hash_noise(np.floor(world[fabric] * 7.0)))[:, None]
    face = material == Material.FACE
    if face.any():
        out[face] = _face(head_local, colour[face], hair)
    return np.clip(out, 0.0, 1.0)
