"""The CLIPSeg backend's loading and inference on a tiny random-weight model built here (nothing is
downloaded): a small CLIPSegConfig, a byte-level tokenizer with no merges, a 32 x 32 image processor."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

torch = pytest.importorskip("torch")
transformers = pytest.importorskip("transformers")

from quadrupedgpt.errors import PerceptionError
from quadrupedgpt.perception.clipseg import (
    ENV_VAR,
    ClipSegSegmenter,
    resolve_weights_dir,
    save_random_clipseg,
)
from quadrupedgpt.perception.frame import CameraIntrinsics, RGBDFrame
from quadrupedgpt.perception.segmenter import make_segmenter


@pytest.fixture(scope="module")
def tiny_dir(tmp_path_factory) -> Path:
    return save_random_clipseg(tmp_path_factory.mktemp("tiny_clipseg"), "tiny")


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


def test_the_vision_encoder_runs_once_per_frame_for_every_prompt(tiny_dir) -> None:
    seg = ClipSegSegmenter(tiny_dir)
    seg.load()
    calls = []
    hook = seg._model.clip.vision_model.register_forward_hook(
        lambda module, args, out: calls.append(out.last_hidden_state.shape[0]))
    try:
        seg.probabilities(_frame().rgb, ["blue clothes", "bed", "grass", "a very long name for a sofa"])
    finally:
        hook.remove()
    assert calls == [1]          # one pass over one image, not one per (image, prompt) pair
