"""Image decoding: every encoding, byte order, row padding, compressed forms, bad sizes."""

from __future__ import annotations

import struct
from types import SimpleNamespace

import cv2
import numpy as np
import pytest

from peoplepose.errors import DecodeError
from peoplepose.io.images import decode_image

RNG = np.random.default_rng(0)


def image(array: np.ndarray, encoding: str, *, pad: int = 0, big: bool = False) -> SimpleNamespace:
    """An Image-like message holding ``array`` with ``pad`` bytes after each row."""
    arr = array.astype(array.dtype.newbyteorder(">" if big else "<"))
    rows = arr.reshape(arr.shape[0], -1).view(np.uint8)
    padded = np.zeros((rows.shape[0], rows.shape[1] + pad), np.uint8)
    padded[:, : rows.shape[1]] = rows
    return SimpleNamespace(
        height=array.shape[0],
        width=array.shape[1],
        encoding=encoding,
        is_bigendian=int(big),
        step=padded.shape[1],
        data=padded.reshape(-1),
    )


@pytest.mark.parametrize("pad", [0, 6])
def test_colour_encodings_come_out_rgb(pad: int) -> None:
    rgb = RNG.integers(0, 256, (5, 7, 3), dtype=np.uint8)
    bgr = rgb[:, :, ::-1]
    alpha = np.full((5, 7, 1), 9, np.uint8)
    assert np.array_equal(decode_image(image(rgb, "rgb8", pad=pad), "/t", "f"), rgb)
    assert np.array_equal(decode_image(image(bgr, "bgr8", pad=pad), "/t", "f"), rgb)
    rgba = np.concatenate([rgb, alpha], 2)
    bgra = np.concatenate([bgr, alpha], 2)
    assert np.array_equal(decode_image(image(rgba, "rgba8", pad=pad), "/t", "f"), rgb)
    assert np.array_equal(decode_image(image(bgra, "bgra8", pad=pad), "/t", "f"), rgb)


def test_mono8_colour_is_grey_replicated() -> None:
    grey = RNG.integers(0, 256, (4, 6), dtype=np.uint8)
    out = decode_image(image(grey, "mono8"), "/t", "f")
    assert out.shape == (4, 6, 3) and all(np.array_equal(out[:, :, c], grey) for c in range(3))


@pytest.mark.parametrize(("big", "pad"), [(False, 0), (True, 0), (False, 4), (True, 2)])
def test_16uc1_millimetres_to_metres_with_nan(big: bool, pad: int) -> None:
    mm = RNG.integers(1, 9000, (6, 5)).astype(np.uint16)
    mm[0, 0] = 0
    out = decode_image(image(mm, "16UC1", pad=pad, big=big), "/t", "f")
    assert out.dtype == np.float32 and np.isnan(out[0, 0])
    np.testing.assert_allclose(out.ravel()[1:], mm.ravel()[1:] / 1000.0, rtol=1e-6)


def test_every_millimetre_value_converts_as_float32_arithmetic_does() -> None:
    every = np.arange(1 << 16, dtype=np.uint16).reshape(256, 256)
    out = decode_image(image(every, "16UC1"), "/t", "f")
    expected = every.astype(np.float32) * np.float32(0.001)
    expected[0, 0] = np.nan
    assert out.dtype == np.float32 and out.flags.writeable
    assert np.array_equal(out, expected, equal_nan=True)


@pytest.mark.parametrize("big", [False, True])
def test_32fc1_metres_invalid_to_nan(big: bool) -> None:
    m = RNG.uniform(0.5, 5, (3, 4)).astype(np.float32)
    m[0, 0], m[1, 1], m[2, 2] = 0.0, np.inf, np.nan
    out = decode_image(image(m, "32FC1", big=big, pad=4), "/t", "f")
    assert np.isnan(out[[0, 1, 2], [0, 1, 2]]).all()
    assert out[0, 1] == m[0, 1]


def test_labels_keep_their_ids() -> None:
    ids = RNG.integers(0, 4, (5, 5)).astype(np.uint16)
    out = decode_image(image(ids, "16UC1", big=True), "/t", "f", role="labels")
    assert np.array_equal(out, ids)


def compressed(data: bytes, fmt: str) -> SimpleNamespace:
    return SimpleNamespace(format=fmt, data=np.frombuffer(data, np.uint8))


def test_compressed_png_and_jpeg_colour() -> None:
    rgb = RNG.integers(0, 256, (8, 8, 3), dtype=np.uint8)
    png = cv2.imencode(".png", rgb[:, :, ::-1])[1].tobytes()
    assert np.array_equal(
        decode_image(compressed(png, "rgb8; png compressed bgr8"), "/t", "f"), rgb
    )
    flat = np.full((16, 16, 3), (200, 50, 10), np.uint8)
    jpeg = cv2.imencode(".jpg", flat[:, :, ::-1], [cv2.IMWRITE_JPEG_QUALITY, 100])[1].tobytes()
    out = decode_image(compressed(jpeg, "jpeg"), "/t", "f")
    assert np.abs(out.astype(int) - flat).max() <= 3


def test_compressed_depth_png_with_its_header() -> None:
    mm = RNG.integers(1, 5000, (6, 7)).astype(np.uint16)
    mm[2, 3] = 0
    png = cv2.imencode(".png", mm)[1].tobytes()
    payload = struct.pack("<iff", 0, 0.0, 0.0) + png
    out = decode_image(compressed(payload, "16UC1; compressedDepth png"), "/t", "f")
    assert np.isnan(out[2, 3])
    np.testing.assert_allclose(out[mm > 0], mm[mm > 0] / 1000.0, rtol=1e-6)


def test_compressed_depth_32fc1_inverse_quantised() -> None:
    metres = np.array([[1.0, 2.0], [4.0, 0.0]], np.float32)
    quant_a, quant_b = 100.0, 10.0
    inv = np.where(metres > 0, quant_a / np.where(metres > 0, metres, 1) + quant_b, 0)
    png = cv2.imencode(".png", inv.astype(np.uint16))[1].tobytes()
    payload = struct.pack("<iff", 0, quant_a, quant_b) + png
    out = decode_image(compressed(payload, "32FC1; compressedDepth"), "/t", "f")
    np.testing.assert_allclose(out[metres > 0], metres[metres > 0], rtol=1e-5)
    assert np.isnan(out[1, 1])


def test_size_claims_beyond_the_data_are_refused() -> None:
    msg = image(np.zeros((4, 4), np.uint8), "mono8")
    msg.height = 400
    with pytest.raises(DecodeError, match=r"f \[/cam\]: image data has 16 bytes"):
        decode_image(msg, "/cam", "f")
    msg.height, msg.step = 100_000, 100_000
    with pytest.raises(DecodeError, match="256 MiB"):
        decode_image(msg, "/cam", "f")


def test_short_step_and_unknown_encoding_are_refused() -> None:
    msg = image(np.zeros((4, 4, 3), np.uint8), "rgb8")
    msg.step = 5
    with pytest.raises(DecodeError, match="step 5 is shorter"):
        decode_image(msg, "/cam", "f")
    with pytest.raises(DecodeError, match="unknown image encoding 'yuv422'"):
        decode_image(image(np.zeros((2, 2), np.uint8), "yuv422"), "/cam", "f")
    with pytest.raises(DecodeError, match="neither PNG nor JPEG"):
        decode_image(compressed(b"garbage-bytes", "jpeg"), "/cam", "f")


def test_unpadded_rgb8_and_native_labels_are_views_of_the_message_data() -> None:
    rgb = RNG.integers(0, 256, (5, 7, 3), dtype=np.uint8)
    msg = image(rgb, "rgb8")
    colour = decode_image(msg, "/t", "f")
    assert np.shares_memory(colour, msg.data) and colour.flags.c_contiguous
    labels = RNG.integers(0, 4, (5, 7), dtype=np.uint8)
    mask = image(labels, "mono8")
    out = decode_image(mask, "/t", "f", role="labels")
    assert np.array_equal(out, labels) and np.shares_memory(out, mask.data)
    padded = decode_image(image(rgb, "rgb8", pad=3), "/t", "f")
    assert padded.flags.c_contiguous and np.array_equal(padded, rgb)
