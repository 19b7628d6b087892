"""Synthetic RGB-D recordings with exact ground truth: scene presets and families drawn per
seed, renderer, MCAP writer."""

from peoplepose.synth.families import FAMILIES, Family
from peoplepose.synth.recording import write_recording
from peoplepose.synth.render import SynthFrame, render_frames, synth_frame
from peoplepose.synth.scenes import SCENES, ScenePreset

__all__ = [
    "FAMILIES",
    "SCENES",
    "Family",
    "ScenePreset",
    "SynthFrame",
    "render_frames",
    "synth_frame",
    "write_recording",
]
