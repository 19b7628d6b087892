"""Triangle meshes for the synthetic scenes: primitives, rigid transforms, and a tagged soup.

Every mesh carries one normal per triangle corner (smooth on round parts, flat on boxes), so
the renderer can interpolate shading normals from the hit's barycentric coordinates.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import numpy as np
import numpy.typing as npt
import open3d as o3d

F64 = npt.NDArray[np.float64]


@dataclass(frozen=True)
class Mesh:
    """Vertices (V, 3), triangles (T, 3) and per-corner normals (T, 3, 3)."""

    vertices: F64
    triangles: npt.NDArray[np.int64]
    normals: F64

    def transformed(self, rotation: F64, translation: F64) -> Mesh:
        """The mesh moved rigidly: ``x -> rotation @ x + translation``."""
        return Mesh(
            self.vertices @ rotation.T + translation, self.triangles, self.normals @ rotation.T
        )


@cache
def _unit_sphere(resolution: int) -> tuple[F64, npt.NDArray[np.int64]]:
    sphere = o3d.geometry.TriangleMesh.create_sphere(radius=1.0, resolution=resolution)
    return np.asarray(sphere.vertices, np.float64), np.asarray(sphere.triangles, np.int64)


def _unit(vectors: F64) -> F64:
    unit: F64 = vectors / np.maximum(np.linalg.norm(vectors, axis=-1, keepdims=True), 1e-12)
    return unit


def ellipsoid(radii: tuple[float, float, float], resolution: int = 10) -> Mesh:
    """An ellipsoid centred at the origin with semi-axes ``radii`` along x, y, z."""
    unit, tris = _unit_sphere(resolution)
    r = np.asarray(radii, np.float64)
    normals = _unit(unit / r)
    return Mesh(unit * r, tris, normals[tris])


def capsule(radius: float, length: float, resolution: int = 10, depth: float = 0.0) -> Mesh:
    """A capsule along z from 0 down to ``-length`` (end caps included); its top at the origin.

    ``depth`` > 0 makes the cross-section elliptic (semi-axis ``depth`` along y).
    """
    unit, tris = _unit_sphere(resolution)
    half = max(length - 2.0 * radius, 0.0) / 2.0
    ry = depth if depth > 0 else radius
    r = np.array([radius, ry, radius])
    vertices = unit * r
    vertices[:, 2] += np.where(unit[:, 2] >= 0, half, -half) - half - radius
    return Mesh(vertices, tris, _unit(unit / r)[tris])


def box(size: tuple[float, float, float], centre: tuple[float, float, float]) -> Mesh:
    """An axis-aligned box of edge lengths ``size`` centred at ``centre``, with flat normals."""
    cube = o3d.geometry.TriangleMesh.create_box(1.0, 1.0, 1.0)
    vertices = (np.asarray(cube.vertices, np.float64) - 0.5) * np.asarray(size) + centre
    tris = np.asarray(cube.triangles, np.int64)
    corners = vertices[tris]
    face = _unit(np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0]))
    return Mesh(vertices, tris, np.repeat(face[:, None, :], 3, axis=1))


def cylinder(radius: float, height: float, centre: tuple[float, float, float]) -> Mesh:
    """An upright cylinder (axis z) with smooth sides, centred at ``centre``."""
    mesh = o3d.geometry.TriangleMesh.create_cylinder(radius=radius, height=height, resolution=16)
    mesh.compute_vertex_normals()
    tris = np.asarray(mesh.triangles, np.int64)
    normals = np.asarray(mesh.vertex_normals, np.float64)[tris]
    vertices = np.asarray(mesh.vertices, np.float64) + centre
    return Mesh(vertices, tris, normals)


def rotation_z(angle: float) -> F64:
    """Rotation by ``angle`` radians about the z axis."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rotation_x(angle: float) -> F64:
    """Rotation by ``angle`` radians about the x axis."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rotation_y(angle: float) -> F64:
    """Rotation by ``angle`` radians about the y axis."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


@dataclass(frozen=True)
class Surface:
    """What a mesh is made of: a person label (0 = not a person), a material and a colour.

    ``part`` indexes a local frame (a head's) that the material's texture is drawn in; -1 none.
    """

    label: int
    material: int
    colour: tuple[float, float, float]
    part: int = -1


@dataclass(frozen=True)
class Soup:
    """Many meshes merged into one, with per-triangle label, material, colour and part."""

    vertices: F64
    triangles: npt.NDArray[np.int64]
    normals: F64
    label: npt.NDArray[np.uint8]
    material: npt.NDArray[np.uint8]
    colour: npt.NDArray[np.float32]
    part: npt.NDArray[np.int32]

    @classmethod
    def of(cls, pieces: list[tuple[Mesh, Surface]]) -> Soup:
        """Merge tagged meshes (the triangle order follows the list)."""
        counts = np.array([len(m.triangles) for m, _ in pieces], np.int64)
        offsets = np.cumsum([0] + [len(m.vertices) for m, _ in pieces[:-1]])
        surfaces = [s for _, s in pieces]
        return cls(
            np.concatenate([m.vertices for m, _ in pieces]),
            np.concatenate([m.triangles + o for (m, _), o in zip(pieces, offsets, strict=True)]),
            np.concatenate([m.normals for m, _ in pieces]),
            np.repeat(np.array([s.label for s in surfaces], np.uint8), counts),
            np.repeat(np.array([s.material for s in surfaces], np.uint8), counts),
            np.repeat(np.array([s.colour for s in surfaces], np.float32), counts, axis=0),
            np.repeat(np.array([s.part for s in surfaces], np.int32), counts),
        )

    def __add__(self, other: Soup) -> Soup:
        return Soup(
            np.concatenate([self.vertices, other.vertices]),
            np.concatenate([self.triangles, other.triangles + len(self.vertices)]),
            np.concatenate([self.normals, other.normals]),
            np.concatenate([self.label, other.label]),
            np.concatenate([self.material, other.material]),
            np.concatenate([self.colour, other.colour]),
            np.concatenate([self.part, other.part]),
        )

    def transformed(self, rotation: F64, translation: F64) -> Soup:
        """The soup moved rigidly (vertices and normals)."""
        return Soup(
            self.vertices @ rotation.T + translation,
            self.triangles,
            self.normals @ rotation.T,
            self.label,
            self.material,
            self.colour,
            self.part,
        )
