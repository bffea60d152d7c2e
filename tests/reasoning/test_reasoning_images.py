"""Image inputs for the LMM: arrays, PIL images, encoded bytes and files become resized JPEG data URLs."""

from __future__ import annotations

import base64
import io

import numpy as np
import pytest
from PIL import Image

from quadrupedgpt.errors import ReasonerError
from quadrupedgpt.reasoning.images import encode_image


def _decode(url: str) -> Image.Image:
    assert url.startswith("data:image/jpeg;base64,")
    return Image.open(io.BytesIO(base64.b64decode(url.split(",", 1)[1])))


def test_all_input_kinds_give_the_same_picture(tmp_path):
    arr = np.zeros((100, 200, 3), np.uint8)
    arr[:, 100:] = (0, 0, 255)
    buf = io.BytesIO()
    Image.fromarray(arr).save(buf, format="PNG")
    (tmp_path / "view.png").write_bytes(buf.getvalue())
    inputs = [arr, Image.fromarray(arr), buf.getvalue(), tmp_path / "view.png", str(tmp_path / "view.png"),
              arr.astype(np.float32) / 255.0]
    digests = set()
    for image in inputs:
        url, digest = encode_image(image, max_side=64)
        pic = _decode(url)
        assert pic.size == (64, 32) and pic.getpixel((60, 16))[2] > 200 and pic.getpixel((4, 16))[2] < 60
        digests.add(digest)
    assert len(digests) == 1  # the cache key depends on the picture, not on how it was passed


@pytest.mark.parametrize("bad, msg", [(b"not an image", "cannot decode"), (np.zeros((4, 4, 2), np.uint8), "HxW"),
                                      ("no/such/file.png", "does not exist"), (3.5, "unsupported"),
                                      (np.zeros((4, 4, 3), np.int64), "uint8 or float")])
def test_bad_images(bad, msg):
    with pytest.raises(ReasonerError, match=msg):
        encode_image(bad)
