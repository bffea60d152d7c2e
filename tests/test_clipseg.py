"""The CLIPSeg backend's loading and inference on a tiny random-weight model built here (nothing is
downloaded): a small CLIPSegConfig, a byte-level tokenizer with no merges, a 32 x 32 image processor."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

torch = pytest.importorskip("torch")
transformers = pytest.importorskip("transformers")

from quadrupedgpt.errors import PerceptionError
from quadrupedgpt.perception.clipseg import ENV_VAR, ClipSegSegmenter, resolve_weights_dir
from quadrupedgpt.perception.frame import CameraIntrinsics, RGBDFrame
from quadrupedgpt.perception.segmenter import make_segmenter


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


@pytest.fixture(scope="module")
def tiny_dir(tmp_path_factory) -> Path:
    from transformers import (
        CLIPSegConfig,
        CLIPSegForImageSegmentation,
        CLIPSegProcessor,
        CLIPTokenizer,
        ViTImageProcessor,
    )
    vocab = _byte_vocab()
    cfg = CLIPSegConfig(
        text_config={"vocab_size": len(vocab), "hidden_size": 16, "intermediate_size": 32, "num_hidden_layers": 2,
                     "num_attention_heads": 2, "max_position_embeddings": 32, "bos_token_id": 0,
                     "eos_token_id": 1, "pad_token_id": 1},
        vision_config={"hidden_size": 16, "intermediate_size": 32, "num_hidden_layers": 2, "num_attention_heads": 2,
                       "image_size": 32, "patch_size": 8},
        projection_dim=16, reduce_dim=8, extract_layers=[0, 1], decoder_num_attention_heads=2,
        decoder_intermediate_size=16)
    torch.manual_seed(0)
    model = CLIPSegForImageSegmentation(cfg).eval()
    processor = CLIPSegProcessor(image_processor=ViTImageProcessor(size={"height": 32, "width": 32}),
                                 tokenizer=CLIPTokenizer(vocab=vocab, merges=[]))
    path = tmp_path_factory.mktemp("tiny_clipseg")
    model.save_pretrained(path)
    processor.save_pretrained(path)
    return path


def _frame(h: int = 36, w: int = 50) -> RGBDFrame:
    rgb = np.random.default_rng(1).integers(0, 256, (h, w, 3), dtype=np.uint8)
    return RGBDFrame(rgb, np.ones((h, w), np.float32), CameraIntrinsics.from_fov(w, h, 58.0), np.eye(4))


def test_missing_weights_say_how_to_get_them(tmp_path, monkeypatch) -> None:
    monkeypatch.delenv(ENV_VAR, raising=False)
    with pytest.raises(PerceptionError, match="hf download CIDAS/clipseg-rd64-refined"):
        ClipSegSegmenter().segment(_frame(), ["bed"])
    with pytest.raises(PerceptionError, match="no config.json"):
        resolve_weights_dir(tmp_path / "nowhere")
    (tmp_path / "config.json").write_text("{}")
    with pytest.raises(PerceptionError, match="no model weights"):
        resolve_weights_dir(tmp_path)


def test_tiny_model_loads_from_env_and_matches_a_direct_forward_pass(tiny_dir, monkeypatch) -> None:
    from transformers import CLIPSegForImageSegmentation, CLIPSegProcessor
    monkeypatch.setenv(ENV_VAR, str(tiny_dir))
    seg = make_segmenter("clipseg", threshold=0.5)
    frame = _frame()
    names = ["blue clothes", "bed", "grass"]
    probs = seg.probabilities(frame.rgb, names)
    assert probs.shape == (3, 36, 50) and probs.min() >= 0.0 and probs.max() <= 1.0
    # the same numbers by hand: processor, model, sigmoid, bilinear resize to the image
    proc = CLIPSegProcessor.from_pretrained(tiny_dir, local_files_only=True)
    model = CLIPSegForImageSegmentation.from_pretrained(tiny_dir, local_files_only=True).eval()
    inputs = proc(text=names, images=[frame.rgb] * 3, padding=True, return_tensors="pt")
    with torch.no_grad():
        logits = model(**inputs).logits
    ref = torch.nn.functional.interpolate(torch.sigmoid(logits)[:, None], size=(36, 50), mode="bilinear",
                                          align_corners=False)[:, 0].numpy()
    np.testing.assert_allclose(probs, ref, atol=1e-6)
    masks = seg.segment(frame, names + ["bed"])
    assert list(masks) == names
    for n, p in zip(names, probs, strict=True):
        np.testing.assert_array_equal(masks[n], p >= 0.5)
    one = seg.probabilities(frame.rgb, ["bed"])   # a single prompt keeps its own axis
    np.testing.assert_allclose(one[0], probs[1], atol=1e-5)


def test_bad_images_and_thresholds_are_rejected(tiny_dir) -> None:
    seg = ClipSegSegmenter(tiny_dir)
    bad = RGBDFrame(np.zeros((4, 4), np.uint8), np.ones((4, 4)), CameraIntrinsics.from_fov(4, 4, 58.0), np.eye(4))
    with pytest.raises(PerceptionError, match="rgb must be"):
        seg.segment(bad, ["bed"])
    with pytest.raises(PerceptionError, match="threshold"):
        ClipSegSegmenter(tiny_dir, threshold=1.5)
