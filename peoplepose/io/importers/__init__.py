"""Folders of frames in other formats, made into MCAP recordings."""

from peoplepose.io.importers.uc3m import import_uc3m, read_camera_info

__all__ = ["import_uc3m", "read_camera_info"]
