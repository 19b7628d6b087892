"""Ray-cast a scene layout into RGB, Kinect-like depth and exact person labels, frame by frame."""

from __future__ import annotations

import math
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, replace
from typing import Any, NamedTuple
from zlib import crc32

import cv2
import numpy as np
import numpy.typing as npt
import open3d as o3d

from peoplepose.errors import ParameterError
from peoplepose.frame import KINECT_FX, CameraModel, Frame
from peoplepose.people import PeoplePose, PeoplePoseList
from peoplepose.synth.bodies import HeadFrame, PersonSpec, PosedBody, pose_body
from peoplepose.synth.families import scene_source
from peoplepose.synth.kinect import kinect_depth
from peoplepose.synth.layout import Layout
from peoplepose.synth.materials import DEPTH_DROPOUT, Material, albedo
from peoplepose.synth.meshes import F64, Soup
from peoplepose.synth.truth import tags, visible_positions

START_NS = 1_700_000_000_000_000_000
LIGHT_WORLD = np.array([0.5, 3.0, 2.6])
VISIBILITY_RAYS = 4_000
RGB_NOISE = 2.0


class FrameTruth(NamedTuple):
    """The people seen in one frame: who, where, what share of each is in view, their tags."""

    specs: list[PersonSpec]
    positions: F64
    visible: list[float]
    tags: tuple[Mapping[str, str], ...] = ()


@dataclass(frozen=True)
class SynthFrame:
    """One rendered frame and its exact truth (positions in the camera optical frame, metres)."""

    index: int
    stamp_ns: int
    camera: CameraModel
    rgb: npt.NDArray[np.uint8]
    depth_mm: npt.NDArray[np.uint16]
    labels: npt.NDArray[np.uint8]
    ids: npt.NDArray[np.int64]
    positions: F64
    heights_m: F64
    visible_fraction: F64
    activities: tuple[str, ...]
    tags: tuple[Mapping[str, str], ...] = ()

    def ground_truth(self, frame_id: str = "camera") -> PeoplePoseList:
        """The people seen in this frame as a ``ground_truth`` PeoplePoseList."""
        poses = [
            PeoplePose(
                position=(float(p[0]), float(p[1]), float(p[2])),
                attributes={
                    "person_id": str(int(pid)),
                    "height_m": f"{h:.3f}",
                    "visible_fraction": f"{v:.3f}",
                    "activity": act,
                }
                | dict(extra),
            )
            for pid, p, h, v, act, extra in zip(
                self.ids,
                self.positions,
                self.heights_m,
                self.visible_fraction,
                self.activities,
                self.tags or ({},) * len(self.ids),
                strict=True,
            )
        ]
        return PeoplePoseList("ground_truth", poses, stamp_ns=self.stamp_ns, frame_id=frame_id)

    def to_frame(self, frame_id: str = "camera") -> Frame:
        """As a peoplepose Frame (depth float32 metres, NaN = no reading) with its ground truth."""
        depth = self.depth_mm.astype(np.float32) / np.float32(1000.0)
        depth[self.depth_mm == 0] = np.nan
        return Frame(
            rgb=self.rgb,
            depth=depth,
            camera=self.camera,
            labels=self.labels,
            stamp_ns=self.stamp_ns,
            frame_id=frame_id,
            index=self.index,
            ground_truth=self.ground_truth(frame_id),
        )


def _cast(soup: Soup, rays: npt.NDArray[np.float32]) -> dict[str, npt.NDArray[Any]]:
    scene = o3d.t.geometry.RaycastingScene()
    scene.add_triangles(
        o3d.core.Tensor.from_numpy(soup.vertices.astype(np.float32)),
        o3d.core.Tensor.from_numpy(soup.triangles.astype(np.uint32)),
    )
    hits = scene.cast_rays(o3d.core.Tensor.from_numpy(np.ascontiguousarray(rays)))
    return {key: hits[key].numpy() for key in ("t_hit", "primitive_ids", "primitive_uvs")}


@dataclass(frozen=True)
class Surfaces:
    """What a set of pixels (flattened) sees: depth, colour, view angle and material."""

    z: npt.NDArray[np.float32]
    rgb: npt.NDArray[np.float32]
    facing_cos: npt.NDArray[np.float32]
    material: npt.NDArray[np.uint8]
    label: npt.NDArray[np.uint8]


class Renderer:
    """Renders one layout's frames.

    The static room is cast and shaded once; each frame casts only the people and lays
    them over it where they are nearer.
    """

    def __init__(
        self, layout: Layout, camera: CameraModel, seed: int, scene: str, fps: float
    ) -> None:
        self.layout = layout
        self.camera = camera
        self.seed = seed
        self.scene_key = crc32(scene.encode())
        self.fps = fps
        self.rotation, self.translation = layout.camera.world_to_camera()
        ray_x, ray_y = camera.rays
        directions = np.stack([ray_x, ray_y, np.ones_like(ray_x)], -1).reshape(-1, 3)
        self.directions = directions.astype(np.float32)
        self.rays = np.concatenate([np.zeros_like(self.directions), self.directions], -1)
        self.unit_dirs = self.directions / np.linalg.norm(self.directions, axis=-1, keepdims=True)
        self.light = (self.rotation @ LIGHT_WORLD + self.translation).astype(np.float32)
        grain = np.random.default_rng([seed, self.scene_key]).random(len(directions), np.float32)
        self.grain = (0.93 + 0.14 * grain)[:, None]
        static = layout.static.transformed(self.rotation, self.translation)
        everything = np.arange(len(directions))
        self.background = self._surfaces(static, _cast(static, self.rays), everything, [])

    def _surfaces(
        self,
        soup: Soup,
        hits: dict[str, npt.NDArray[Any]],
        pixels: npt.NDArray[np.int64],
        heads: list[HeadFrame],
    ) -> Surfaces:
        """Shade the hits of the flattened ``pixels`` (which must all be hits of ``soup``)."""
        z = hits["t_hit"].reshape(-1)[pixels].astype(np.float32)
        hit = np.isfinite(z)
        prim = np.where(hit, hits["primitive_ids"].reshape(-1)[pixels], 0).astype(np.int64)
        uv = hits["primitive_uvs"].reshape(-1, 2)[pixels].astype(np.float32)
        corners = soup.normals[prim].astype(np.float32)
        normals = (
            (1.0 - uv[:, :1] - uv[:, 1:]) * corners[:, 0]
            + uv[:, :1] * corners[:, 1]
            + uv[:, 1:] * corners[:, 2]
        )
        normals /= np.maximum(np.linalg.norm(normals, axis=-1, keepdims=True), 1e-9)
        dirs = self.unit_dirs[pixels]
        cos_view = np.sum(normals * dirs, axis=-1)
        normals *= np.where(cos_view > 0, -1.0, 1.0).astype(np.float32)[:, None]
        points = self.directions[pixels] * np.where(hit, z, 0.0)[:, None]
        world = (points - self.translation) @ self.rotation
        material = soup.material[prim]
        part = soup.part[prim]
        face = material == Material.FACE
        if heads and face.any():
            which = part[face]
            centres = np.array([h.centre for h in heads])[which]
            rotations = np.array([h.rotation for h in heads])[which]
            radii = np.array([h.radii for h in heads])[which]
            local = np.einsum("nji,nj->ni", rotations, world[face] - centres) / radii
            hair = np.array([h.hair for h in heads], np.float32)[which]
        else:
            local, hair = np.zeros((0, 3)), np.zeros((0, 3), np.float32)
        base = albedo(material, soup.colour[prim], world, local, hair) * self.grain[pixels]
        to_light = self.light - points
        to_light /= np.maximum(np.linalg.norm(to_light, axis=-1, keepdims=True), 1e-9)
        lambert = np.clip(np.sum(normals * to_light, axis=-1), 0.0, None)
        head_on = np.abs(cos_view)
        shade = (0.3 + 0.55 * lambert + 0.3 * head_on)[:, None]
        rgb = np.where(hit[:, None], 255.0 * np.clip(base * shade, 0.0, 1.0), 0.0)
        return Surfaces(
            np.where(hit, z, np.inf).astype(np.float32),
            rgb.astype(np.float32),
            head_on.astype(np.float32),
            material,
            np.where(hit, soup.label[prim], 0).astype(np.uint8),
        )

    def _visible_area(self, body: Soup) -> float:
        """Pixels the body would cover alone in an unbounded image (by sampled rays)."""
        v = body.vertices[body.vertices[:, 2] > 0.05]
        if len(v) == 0:
            return 0.0
        cam = self.camera
        uv = cam.project(v)
        (u0, v0), (u1, v1) = uv.min(axis=0) - 1, uv.max(axis=0) + 1
        step = max(1.0, math.sqrt((u1 - u0) * (v1 - v0) / VISIBILITY_RAYS))
        us = (np.arange(u0, u1, step) - cam.cx) / cam.fx
        vs = (np.arange(v0, v1, step) - cam.cy) / cam.fy
        grid = np.stack(np.meshgrid(us, vs), -1).reshape(-1, 2)
        rays = np.zeros((len(grid), 6), np.float32)
        rays[:, 3:5] = grid
        rays[:, 5] = 1.0
        hits = _cast(body, rays)["t_hit"]
        return float(np.isfinite(hits).sum()) * step * step

    def render(self, index: int) -> SynthFrame:
        """Frame ``index`` (deterministic from the seed, the scene and the index)."""
        rng = np.random.default_rng([self.seed, self.scene_key, index])
        bodies = [pose_body(spec, index / self.fps, k) for k, spec in enumerate(self.layout.people)]
        people = [Soup.of(b.pieces).transformed(self.rotation, self.translation) for b in bodies]
        bg = self.background
        z, rgb, facing = bg.z.copy(), bg.rgb.copy(), bg.facing_cos.copy()
        material, labels = bg.material.copy(), bg.label.copy()
        if people:
            crowd = sum(people[1:], people[0])
            hits = _cast(crowd, self.rays)
            t_hit: npt.NDArray[np.float32] = hits["t_hit"].reshape(-1)
            near = np.flatnonzero(t_hit < bg.z)
            front = self._surfaces(crowd, hits, near, [b.head for b in bodies])
            z[near], rgb[near], facing[near] = front.z, front.rgb, front.facing_cos
            material[near], labels[near] = front.material, front.label
        shape = self.camera.height, self.camera.width
        depth_mm = kinect_depth(
            z.reshape(shape),
            facing.reshape(shape),
            DEPTH_DROPOUT[material].reshape(shape),
            self.camera.fx,
            rng,
        )
        blurred = cv2.GaussianBlur(rgb.reshape(*shape, 3), (3, 3), 0.6)
        image = blurred + RGB_NOISE * rng.standard_normal(blurred.shape, np.float32)
        rgb8 = np.clip(image, 0, 255).astype(np.uint8)
        seen = labels.reshape(shape)
        if self.layout.visible_truth:
            truth = self._visible_truth(depth_mm, seen, z, bodies, people)
        else:
            truth = self._truth(seen, bodies, people)
        return SynthFrame(
            index=index,
            stamp_ns=START_NS + round(index * 1e9 / self.fps),
            camera=self.camera,
            rgb=rgb8,
            depth_mm=depth_mm,
            labels=seen,
            ids=np.array([s.pid for s in truth.specs], np.int64),
            positions=truth.positions,
            heights_m=np.array([s.height for s in truth.specs], np.float64),
            visible_fraction=np.array(truth.visible, np.float64),
            activities=tuple(str(s.activity) for s in truth.specs),
            tags=truth.tags,
        )

    def _visible_truth(
        self,
        depth_mm: npt.NDArray[np.uint16],
        labels: npt.NDArray[np.uint8],
        z: npt.NDArray[np.float32],
        bodies: list[PosedBody],
        person_soups: list[Soup],
    ) -> FrameTruth:
        """The families' truth: people at their visible pixels, with tags (``synth.truth``);
        ``labels`` loses the pixels of people with too few depth readings."""
        shape = labels.shape
        exact = (self.directions * np.where(np.isfinite(z), z, np.nan)[:, None]).reshape(*shape, 3)
        pids = [s.pid for s in self.layout.people]
        kept, positions = visible_positions(labels, exact, depth_mm > 0, pids)
        counts = np.bincount(labels.reshape(-1), minlength=256)
        depth_counts = np.bincount(labels[depth_mm > 0], minlength=256)
        order = [pids.index(pid) for pid in kept]
        specs = [self.layout.people[k] for k in order]
        visible = [
            min(1.0, counts[s.pid] / max(self._visible_area(person_soups[k]), 1.0))
            for s, k in zip(specs, order, strict=True)
        ]
        found = tuple(
            tags(s, bodies[k].centre[:2], v, depth_counts[s.pid] / max(counts[s.pid], 1))
            for s, k, v in zip(specs, order, visible, strict=True)
        )
        return FrameTruth(specs, positions, visible, found)

    def _truth(
        self, labels: npt.NDArray[np.uint8], bodies: list[PosedBody], person_soups: list[Soup]
    ) -> FrameTruth:
        """The presets' truth: people at their body centres."""
        counts = np.bincount(labels.reshape(-1), minlength=len(bodies) + 1)
        keep = [k for k in range(len(bodies)) if counts[self.layout.people[k].pid] > 0]
        specs = [self.layout.people[k] for k in keep]
        centres = np.array([self.rotation @ bodies[k].centre + self.translation for k in keep])
        visible = [
            min(1.0, counts[specs[i].pid] / max(self._visible_area(person_soups[k]), 1.0))
            for i, k in enumerate(keep)
        ]
        return FrameTruth(specs, centres.reshape(-1, 3), visible)


def check_parameters(
    scene: str, frames: int, seed: int, fps: float, width: int, height: int
) -> None:
    """ParameterError naming the parameter and what is allowed, for any value out of range."""
    scene_source(scene)
    if not isinstance(frames, int) or frames < 1:
        raise ParameterError(f"frames must be an integer >= 1, but got {frames!r}")
    if not isinstance(seed, int) or seed < 0:
        raise ParameterError(f"seed must be an integer >= 0, but got {seed!r}")
    if not math.isfinite(fps) or fps <= 0:
        raise ParameterError(f"fps must be a finite number > 0, but got {fps!r}")
    for name, value in (("width", width), ("height", height)):
        if not isinstance(value, int) or not 16 <= value <= 4096:
            raise ParameterError(f"{name} must be an integer in 16..4096, but got {value!r}")


def _renderer(scene: str, seed: int, fps: float, width: int, height: int) -> Renderer:
    layout = scene_source(scene).layout(seed)
    camera = CameraModel.kinect_default(width, height)
    if layout.focal_px != KINECT_FX:
        scale = layout.focal_px / KINECT_FX
        camera = replace(camera, fx=camera.fx * scale, fy=camera.fy * scale)
    return Renderer(layout, camera, seed, scene, fps)


def render_frames(
    scene: str, frames: int, seed: int, fps: float = 30.0, width: int = 640, height: int = 480
) -> Iterator[SynthFrame]:
    """The frames of a synthetic recording (a preset or a family), in memory."""
    check_parameters(scene, frames, seed, fps, width, height)
    renderer = _renderer(scene, seed, fps, width, height)
    for index in range(frames):
        yield renderer.render(index)


def synth_frame(
    scene: str = "lab", seed: int = 0, index: int = 0, width: int = 640, height: int = 480
) -> Frame:
    """Frame ``index`` of a synthetic recording as a peoplepose Frame with ground truth."""
    check_parameters(scene, 1, seed, 30.0, width, height)
    if not isinstance(index, int) or index < 0:
        raise ParameterError(f"index must be an integer >= 0, but got {index!r}")
    return _renderer(scene, seed, 30.0, width, height).render(index).to_frame()
