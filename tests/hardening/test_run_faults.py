"""Disk full and read-only output: clear error, nothing half-written, inputs untouched, rerun."""

from __future__ import annotations

import subprocess
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest
from run_helpers import cheap_run, snapshot

from peoplepose.errors import OutputError
from peoplepose.synth import write_recording


def _mount(target: Path, options: str) -> bool:
    proc = subprocess.run(
        ["mount", "-t", "tmpfs", "-o", options, "tmpfs", str(target)],
        capture_output=True,
        check=False,
    )
    return proc.returncode == 0


@pytest.fixture
def small_fs(tmp_path: Path) -> Iterator[Path]:
    """A 1 MiB tmpfs; skipped where this process may not mount."""
    target = tmp_path / "small"
    target.mkdir()
    if not _mount(target, "size=1m"):
        pytest.skip("cannot mount a tmpfs here (needs root and mount rights)")
    try:
        yield target
    finally:
        subprocess.run(["umount", "-l", str(target)], check=False)


def _remount(target: Path, options: str) -> None:
    subprocess.run(["mount", "-o", f"remount,{options}", str(target)], check=True)


@pytest.fixture(scope="module")
def recording(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A 160x120, 24-frame synthetic recording (about 1.4 MB, more than the small disk)."""
    return write_recording(
        tmp_path_factory.mktemp("in") / "lab.mcap", frames=24, width=160, height=120
    )


def _left_over(out: Path) -> list[str]:
    return [p.name for p in out.rglob("*") if p.name.endswith(".tmp")]


def test_disk_full_then_rerun(
    recording: Path, small_fs: Path, nothing_lost: Callable[[Path, Path], None]
) -> None:
    """ENOSPC on the output: the error says so; no partial MCAP; more room, rerun completes."""
    before = snapshot(recording.parent)
    out = small_fs / "out"
    try:
        result = cheap_run([recording], out)
        errors = " ".join(result.failures.values())
    except OutputError as err:
        errors = str(err)
    assert "No space left on device" in errors or "no space" in errors.lower(), errors
    assert not (out / "lab.mcap").exists()
    assert _left_over(out) == []
    assert snapshot(recording.parent) == before
    _remount(small_fs, "size=64m")
    result = cheap_run([recording], out)
    assert result.failures == {}
    nothing_lost(recording, out / "lab.mcap")
    assert _left_over(out) == []
    assert snapshot(recording.parent) == before


def test_read_only_output_then_rerun(
    recording: Path, small_fs: Path, nothing_lost: Callable[[Path, Path], None]
) -> None:
    """A read-only output folder: OutputError naming it; writable again, rerun completes."""
    _remount(small_fs, "size=64m")
    out = small_fs / "out"
    out.mkdir()
    _remount(small_fs, "ro")
    before = snapshot(recording.parent)
    with pytest.raises(OutputError, match=str(out)):
        cheap_run([recording], out)
    _remount(small_fs, "rw")
    assert list(out.iterdir()) == []
    result = cheap_run([recording], out)
    assert result.failures == {}
    nothing_lost(recording, out / "lab.mcap")
    assert snapshot(recording.parent) == before


def test_manifest_on_a_full_disk_is_a_clear_error_with_no_temporary_file(small_fs: Path) -> None:
    """The run manifest cannot be saved: OutputError naming it, no ``.tmp`` left behind."""
    from peoplepose.jobs.manifest import Manifest

    filler = small_fs / "filler"
    with filler.open("wb") as handle, pytest.raises(OSError, match="No space"):
        handle.write(b"\0" * (2 << 20))
    manifest = Manifest(small_fs / "manifest.json", "settings")
    manifest.recordings["rec"] = {"status": "ok", "detail": "x" * 200_000}
    with pytest.raises(OutputError, match="manifest"):
        manifest.save()
    assert _left_over(small_fs) == []
    filler.unlink()
    manifest.save()
    assert Manifest.load(small_fs, "settings").recordings["rec"]["status"] == "ok"
