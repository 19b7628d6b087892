"""Synthetic RGB-D recordings with exact ground truth: scene presets, renderer, MCAP writer."""

from peoplepose.synth.recording import write_recording
from peoplepose.synth.render import SynthFrame, render_frames, synth_frame
from peoplepose.synth.scenes import SCENES, ScenePreset

__all__ = ["SCENES", "ScenePreset", "SynthFrame", "render_frames", "synth_frame", "write_recording"]
