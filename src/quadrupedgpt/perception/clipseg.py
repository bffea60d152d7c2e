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


def probabilities_from_logits(logits: Any, n: int, shape: tuple[int, int]) -> np.ndarray:
    """(n, H, W) float32 sigmoid of CLIPSeg's logit maps (n, h, w) (or (h, w) for one prompt), resized
    bilinearly to the image's ``shape``."""
    import torch
    import torch.nn.functional as F

    logits = logits.reshape(n, 1, *logits.shape[-2:]).float()
    probs = F.interpolate(torch.sigmoid(logits), size=shape, mode="bilinear", align_corners=False)
    return probs[:, 0].cpu().numpy().astype(np.float32)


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

        self.load()
        names = list(names)
        if not names:
            return np.zeros((0, *rgb.shape[:2]), np.float32)
        model = self._model
        text = self._processor(text=names, padding=True, return_tensors="pt")
        image = self._processor(images=[rgb], return_tensors="pt")
        with torch.no_grad():
            # the frozen CLIP vision encoder once for the frame (CLIPSegForImageSegmentation.forward runs
            # it once per (image, prompt) pair), its extracted layers shared by every prompt's decoder pass
            vision = model.clip.get_image_features(pixel_values=image["pixel_values"].to(self.device),
                                                   output_hidden_states=True)
            n = len(names)
            activations = [vision.hidden_states[i + 1].expand(n, -1, -1) for i in model.extract_layers]
            conditional = model.get_conditional_embeddings(
                batch_size=n, input_ids=text["input_ids"].to(self.device),
                attention_mask=text["attention_mask"].to(self.device))
            logits = model.decoder(activations, conditional).logits
        return probabilities_from_logits(logits, n, rgb.shape[:2])

    def segment(self, frame: RGBDFrame, names: Sequence[str]) -> dict[str, np.ndarray]:
        """``{name: probability >= threshold}`` for each distinct name."""
        names = check_names(names)
        probs = self.probabilities(check_rgb(frame), names)
        return {n: p >= self.threshold for n, p in zip(names, probs, strict=True)}


def _byte_vocab() -> dict[str, int]:
    """GPT-2/CLIP byte-to-unicode characters, each alone and with CLIP's end-of-word marker."""
    bs = list(range(ord("!"), ord("~") + 1)) + list(range(ord("¡"), ord("¬") + 1)) + list(range(ord("®"), 256))
    cs, n = bs[:], 0
    for b in range(256):
        if b not in bs:
            bs.append(b)
            cs.append(256 + n)
            n += 1
    vocab = {"<|startoftext|>": 0, "<|endoftext|>": 1}
    for suffix in ("", "</w>"):
        for c in cs:
            vocab.setdefault(chr(c) + suffix, len(vocab))
    return vocab


def save_random_clipseg(path: str | os.PathLike, size: str = "tiny", seed: int = 0) -> Path:
    """Write a random-weight CLIPSeg and its processor to ``path`` (nothing is downloaded): a byte-level
    tokenizer with no merges and either a ``tiny`` model (16-wide, 32 x 32 input) for tests or one of
    the ``real`` size (CIDAS/clipseg-rd64-refined's shape: ViT-B/16 at 352 x 352, 12 layers, reduce_dim
    64) for cost measurements. Its masks mean nothing; its arithmetic is the real model's."""
    import torch
    from transformers import (
        CLIPSegConfig,
        CLIPSegForImageSegmentation,
        CLIPSegProcessor,
        CLIPTokenizer,
        ViTImageProcessor,
    )

    vocab = _byte_vocab()
    text = {"vocab_size": len(vocab), "bos_token_id": 0, "eos_token_id": 1, "pad_token_id": 1}
    if size == "tiny":
        cfg = CLIPSegConfig(
            text_config={**text, "hidden_size": 16, "intermediate_size": 32, "num_hidden_layers": 2,
                         "num_attention_heads": 2, "max_position_embeddings": 32},
            vision_config={"hidden_size": 16, "intermediate_size": 32, "num_hidden_layers": 2,
                           "num_attention_heads": 2, "image_size": 32, "patch_size": 8},
            projection_dim=16, reduce_dim=8, extract_layers=[0, 1], decoder_num_attention_heads=2,
            decoder_intermediate_size=16)
        side = 32
    elif size == "real":
        cfg = CLIPSegConfig(text_config=text, vision_config={"image_size": 352, "patch_size": 16},
                            extract_layers=[3, 6, 9], reduce_dim=64)
        side = 352
    else:
        raise PerceptionError(f"random CLIPSeg size must be 'tiny' or 'real', got {size!r}")
    torch.manual_seed(seed)
    model = CLIPSegForImageSegmentation(cfg).eval()
    processor = CLIPSegProcessor(image_processor=ViTImageProcessor(size={"height": side, "width": side}),
                                 tokenizer=CLIPTokenizer(vocab=vocab, merges=[]))
    path = Path(path)
    model.save_pretrained(path)
    processor.save_pretrained(path)
    return path
