"""Images for the LMM: any RGB input -> a resized JPEG as a base64 ``data:`` URL, plus its hash."""

from __future__ import annotations

import base64
import hashlib
import io
from pathlib import Path

import numpy as np
from PIL import Image

from quadrupedgpt.errors import ReasonerError
from quadrupedgpt.reasoning.base import ImageInput


def to_pil(image: ImageInput) -> Image.Image:
    """An RGB PIL image from an HxWx3 (or HxW) uint8 array, a PIL image, encoded bytes or a path."""
    if isinstance(image, Image.Image):
        return image.convert("RGB")
    if isinstance(image, np.ndarray):
        arr = image
        if arr.dtype != np.uint8:
            if not np.issubdtype(arr.dtype, np.floating):
                raise ReasonerError(f"image arrays must be uint8 or float in [0, 1], got {arr.dtype}")
            arr = (np.clip(np.nan_to_num(arr), 0.0, 1.0) * 255).round().astype(np.uint8)
        if arr.ndim == 3 and arr.shape[2] == 4:
            arr = arr[:, :, :3]
        if not (arr.ndim == 2 or (arr.ndim == 3 and arr.shape[2] == 3)) or min(arr.shape[:2]) < 1:
            raise ReasonerError(f"an image array must be HxW or HxWx3, got shape {arr.shape}")
        return Image.fromarray(np.ascontiguousarray(arr)).convert("RGB")
    if isinstance(image, (str, Path)):
        path = Path(image)
        if not path.is_file():
            raise ReasonerError(f"image file {path} does not exist")
        image = path.read_bytes()
    if isinstance(image, (bytes, bytearray)):
        try:
            return Image.open(io.BytesIO(image)).convert("RGB")
        except (OSError, ValueError, Image.DecompressionBombError) as exc:
            raise ReasonerError(f"cannot decode the image bytes: {exc}") from None
    raise ReasonerError(f"unsupported image type {type(image).__name__}")


def encode_image(image: ImageInput, max_side: int = 512, quality: int = 85) -> tuple[str, str]:
    """(data URL of a JPEG no larger than ``max_side`` on its long side, sha256 of the JPEG)."""
    pil = to_pil(image)
    scale = max_side / max(pil.size)
    if scale < 1.0:
        pil = pil.resize((max(1, round(pil.width * scale)), max(1, round(pil.height * scale))),
                         Image.Resampling.LANCZOS)
    buf = io.BytesIO()
    pil.save(buf, format="JPEG", quality=quality)
    data = buf.getvalue()
    return "data:image/jpeg;base64," + base64.b64encode(data).decode("ascii"), hashlib.sha256(data).hexdigest()


def check_image_file(path: str | Path, what: str = "the image") -> None:
    """ConfigError unless ``path`` is a readable image file (checked before any search starts)."""
    from quadrupedgpt.errors import ConfigError

    try:
        with Image.open(Path(path)) as img:
            img.verify()
    except FileNotFoundError:
        raise ConfigError(f"{what} {str(path)!r} does not exist") from None
    except (OSError, ValueError, Image.DecompressionBombError) as exc:
        raise ConfigError(f"{what} {str(path)!r} is not a readable image: {str(exc)[:120]}") from None
