"""Crashing inputs the fuzz suite found, replayed: each now raises a RecordingError naming it."""

from __future__ import annotations

from pathlib import Path

import pytest

from peoplepose.errors import RecordingError
from peoplepose.io.recording import open_recording

DATA = Path(__file__).resolve().parent / "data"
# file -> what the error must say; before the fix each raised the foreign error in the comment
CASES = {
    "chunk_size_2e63.mcap": "over the 512 MiB limit",  # OverflowError in zstandard
    "zstd_frame_claims_1tib.mcap": "claims 1099511627776 bytes",  # MemoryError
    "zstd_chunk_zeroed.mcap": "ZstdError",  # zstandard.ZstdError
    "ros1_lz4_chunk_zeroed.bag": "LZ4F_decompress failed",  # RuntimeError from lz4
    "ros1_bz2_chunk_zeroed.bag": "Invalid data stream",  # OSError from bz2
    "ros2_mcap_chunk_length_lie": "past the end of the file",  # read 12 messages from a lie
    "ros1_message_of_another_topic.bag": "index has one of another topic",  # KeyError
    "ros2_mcap_summary_record_short": "corrupt MCAP summary",  # mcap's EndOfFile
}


@pytest.mark.parametrize("name", sorted(CASES))
def test_regression_input_fails_cleanly(name: str) -> None:
    """The stored input raises the package's own error with the file's name and the reason."""
    path = DATA / name
    with pytest.raises(RecordingError, match=CASES[name]) as caught, open_recording(path) as rec:
        list(rec.frames())
        list(rec.messages())
    assert str(path) in str(caught.value)
