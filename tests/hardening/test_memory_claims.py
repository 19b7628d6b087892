"""Claims of gigabytes are refused before allocation: checked under a 2 GiB address-space limit."""

from __future__ import annotations

import struct
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
import zstandard
from mcap.writer import CompressionType
from mcaptools import rewritten

from peoplepose.io.discovery import IMAGE
from peoplepose.io.messages.definitions import Encoding, serialize, typestore
from peoplepose.synth import write_recording

REGRESSIONS = Path(__file__).resolve().parents[1] / "regressions" / "data"
LIMIT = 2 * 2**30
DEPTH = "/camera/depth/image_raw"


def rewrite(src: Path, out: Path, depth_payload: bytes) -> Path:
    """``src`` copied uncompressed with every depth message replaced by ``depth_payload``."""
    return rewritten(
        src,
        out,
        chunk_size=1 << 20,
        compression=CompressionType.NONE,
        payload=lambda topic, data: depth_payload if topic == DEPTH else data,
    )


def huge_image(height: int, step: int) -> bytes:
    """A 16UC1 Image that claims ``height`` x ``step`` bytes and carries 64."""
    t = typestore(Encoding.CDR).types
    header = t["std_msgs/msg/Header"](
        stamp=t["builtin_interfaces/msg/Time"](sec=1, nanosec=0), frame_id="cam"
    )
    msg = t[IMAGE](
        header=header,
        height=height,
        width=step // 2,
        encoding="16UC1",
        is_bigendian=0,
        step=step,
        data=np.zeros(64, np.uint8),
    )
    return serialize(msg, IMAGE, Encoding.CDR)


@pytest.fixture(scope="module")
def tiny(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A one-frame 32x24 synthetic recording."""
    return write_recording(
        tmp_path_factory.mktemp("mem") / "tiny.mcap", frames=1, width=32, height=24
    )


def hostile_files(tiny: Path, folder: Path) -> dict[str, Path]:
    """Recordings whose chunk, payload or image claims gigabytes."""
    image = huge_image(60_000, 120_000)
    zstd_payload = b"\x28\xb5\x2f\xfd" + bytes([0b11100000]) + struct.pack("<Q", 2**40) + bytes(8)
    cdr = bytearray(huge_image(24, 64))
    cdr[-68:-64] = struct.pack("<I", 0x7FFFFFF0)  # the data array's length claims 2 GiB
    unknown = zstandard.ZstdCompressor(write_content_size=False).compress(bytes(2**20))
    return {
        "chunk": REGRESSIONS / "zstd_frame_claims_1tib.mcap",
        "chunk_size": REGRESSIONS / "chunk_size_2e63.mcap",
        "image": rewrite(tiny, folder / "image.mcap", image),
        "zstd_payload": rewrite(tiny, folder / "zstd.mcap", zstd_payload),
        "cdr_array": rewrite(tiny, folder / "cdr.mcap", bytes(cdr)),
        "zstd_unknown_size": rewrite(tiny, folder / "unknown.mcap", unknown),
    }


CHILD = textwrap.dedent("""
    import resource, sys
    resource.setrlimit(resource.RLIMIT_AS, ({limit}, {limit}))
    from peoplepose.errors import PeopleposeError
    from peoplepose.io.recording import open_recording
    for path in sys.argv[1:]:
        try:
            with open_recording(path) as rec:
                list(rec.frames())
            print("READ", path)
        except PeopleposeError as err:
            print("REFUSED", err)
""")


def test_claims_of_gigabytes_are_refused_under_a_memory_limit(tiny: Path, tmp_path: Path) -> None:
    """Each hostile file ends in the package's error in a process that cannot map 2 GiB."""
    files = hostile_files(tiny, tmp_path)
    proc = subprocess.run(
        [sys.executable, "-c", CHILD.format(limit=LIMIT), *map(str, files.values())],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    lines = proc.stdout.splitlines()
    assert len(lines) == len(files)
    for (name, path), line in zip(files.items(), lines, strict=True):
        assert line.startswith("REFUSED") and str(path) in line, (name, line)
    assert "over the 512 MiB limit" in lines[0] and "over the 512 MiB limit" in lines[1]
    assert "over the 256 MiB limit" in lines[2]
    assert "claims 1099511627776 bytes" in lines[3]
