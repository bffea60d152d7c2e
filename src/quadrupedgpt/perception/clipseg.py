"""CLIPSeg (Lüddecke and Ecker, CVPR 2022) through ``transformers``: text-prompted masks for real images.

Weights come from a local folder only (``weights_dir`` or the ``QUADRUPEDGPT_CLIPSEG_DIR`` environment
variable), never from the network: the folder written by ``save_pretrained`` of a
``CLIPSegForImageSegmentation`` and its ``CLIPSegProcessor`` (config.json, model.safetensors,
tokenizer and preprocessor files). Inference: the processor resizes the image to the model's input,
the model gives a logit map per text; p = sigmoid(logit) is resized bilinearly to the image and the
mask is p >= ``threshold``.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from quadrupedgpt.errors import PerceptionError
from quadrupedgpt.perception.frame import RGBDFrame
from quadrupedgpt.perception.segmenter import check_names, check_rgb

ENV_VAR = "QUADRUPEDGPT_CLIPSEG_DIR"
HOW_TO_GET = (
    "CLIPSeg weights are loaded from a local folder only. On a machine with internet run\n"
    "  pip install 'huggingface_hub[cli]' && hf download CIDAS/clipseg-rd64-refined --local-dir clipseg-rd64-refined\n"
    "copy that folder here, then pass weights_dir=<folder> or set " + ENV_VAR + "=<folder>.")


def resolve_weights_dir(weights_dir: str | os.PathLike | None) -> Path:
    """The weights folder from the argument or ``$QUADRUPEDGPT_CLIPSEG_DIR``; a
    :class:`PerceptionError` that says how to get the weights when it is unset or incomplete."""
    raw = weights_dir if weights_dir is not None else os.environ.get(ENV_VAR)
    if not raw:
        raise PerceptionError(f"no CLIPSeg weights folder given (weights_dir or ${ENV_VAR}).\n{HOW_TO_GET}")
    path = Path(raw).expanduser()
    if not (path / "config.json").is_file():
        raise PerceptionError(f"CLIPSeg weights folder {path} has no config.json.\n{HOW_TO_GET}")
    if not any((path / f).is_file() for f in ("model.safetensors", "pytorch_model.bin")) and \
            not list(path.glob("model-*.safetensors")):
        raise PerceptionError(f"CLIPSeg weights folder {path} has no model weights file.\n{HOW_TO_GET}")
    return path


class ClipSegSegmenter:
    """The CLIPSeg backend of :class:`~quadrupedgpt.perception.segmenter.Segmenter`; the model is
    loaded on the first call (or by :meth:`load`), not in the constructor."""

    def __init__(self, weights_dir: str | os.PathLike | None = None, threshold: float = 0.4,
                 device: str = "cpu"):
        if not 0.0 < threshold < 1.0:
            raise PerceptionError(f"threshold must lie in (0, 1), got {threshold}")
        self.weights_dir, self.threshold, self.device = weights_dir, threshold, device
        self._model: Any = None
        self._processor: Any = None

    def check(self) -> None:
        """Cheap set-up check before anything moves: the weights folder is complete and torch and
        transformers are installed (PerceptionError saying how to fix it otherwise)."""
        import importlib.util

        resolve_weights_dir(self.weights_dir)
        missing = [m for m in ("torch", "transformers") if importlib.util.find_spec(m) is None]
        if missing:
            raise PerceptionError(f"the clipseg segmenter needs {' and '.join(missing)}: "
                                  "pip install 'quadrupedgpt[clipseg]' (and a torch build)")

    def load(self) -> None:
        """Load model and processor from the local folder (no network: ``local_files_only``)."""
        if self._model is not None:
            return
        path = resolve_weights_dir(self.weights_dir)
        try:
            import torch  # noqa: F401
            from transformers import CLIPSegForImageSegmentation, CLIPSegProcessor
        except ImportError as exc:
            raise PerceptionError("the clipseg segmenter needs torch and transformers: "
                                  "pip install 'quadrupedgpt[clipseg]' (and a torch build)") from exc
        try:
            self._processor = CLIPSegProcessor.from_pretrained(path, local_files_only=True)
            self._model = CLIPSegForImageSegmentation.from_pretrained(path, local_files_only=True)
        except (OSError, ValueError) as exc:
            raise PerceptionError(f"could not load CLIPSeg from {path}: {exc}\n{HOW_TO_GET}") from exc
        self._model.to(self.device).eval()

    def probabilities(self, rgb: np.ndarray, names: Sequence[str]) -> np.ndarray:
        """(len(names), H, W) float32 probabilities in [0, 1] for an (H, W, 3) uint8 image."""
        import torch
        import torch.nn.functional as F

        self.load()
        names = list(names)
        if not names:
            return np.zeros((0, *rgb.shape[:2]), np.float32)
        inputs = self._processor(text=names, images=[rgb] * len(names), padding=True, return_tensors="pt")
        inputs = {k: v.to(self.device) for k, v in inputs.items()}
        with torch.no_grad():
            logits = self._model(**inputs).logits
        logits = logits.reshape(len(names), 1, *logits.shape[-2:]).float()
        probs = F.interpolate(torch.sigmoid(logits), size=rgb.shape[:2], mode="bilinear", align_corners=False)
        return probs[:, 0].cpu().numpy().astype(np.float32)

    def segment(self, frame: RGBDFrame, names: Sequence[str]) -> dict[str, np.ndarray]:
        """``{name: probability >= threshold}`` for each distinct name."""
        names = check_names(names)
        probs = self.probabilities(check_rgb(frame), names)
        return {n: p >= self.threshold for n, p in zip(names, probs, strict=True)}
