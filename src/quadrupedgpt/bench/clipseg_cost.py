"""What one CLIPSeg frame costs: the vision encoder once per frame for all prompts (the segmenter)
against once per (image, prompt) pair (``CLIPSegForImageSegmentation.forward`` on the image repeated
per prompt, as the segmenter ran before), on a random-weight model of the real size (nothing is
downloaded), in one run on the same machine.

    python -m quadrupedgpt.bench.clipseg_cost --names 10 --out benchmarks/clipseg_cost.md
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

NAMES = ["bed", "grass", "blue clothes", "red clothes", "sofa", "table", "chair", "plant", "cabinet",
         "stairs", "ball", "lamp", "rug", "door", "window", "shoe"]


def _per_pair(seg, rgb: np.ndarray, names: list[str]) -> np.ndarray:
    import torch

    from quadrupedgpt.perception.clipseg import probabilities_from_logits

    inputs = seg._processor(text=names, images=[rgb] * len(names), padding=True, return_tensors="pt")
    with torch.no_grad():
        logits = seg._model(**inputs).logits
    return probabilities_from_logits(logits, len(names), rgb.shape[:2])


def measure(n_names: int, repeats: int, threads: int) -> dict:
    import torch

    from quadrupedgpt.perception.clipseg import ClipSegSegmenter, save_random_clipseg

    torch.set_num_threads(threads)
    names = NAMES[:n_names]
    rgb = np.random.default_rng(0).integers(0, 256, (240, 320, 3), dtype=np.uint8)
    with tempfile.TemporaryDirectory() as tmp:
        seg = ClipSegSegmenter(save_random_clipseg(Path(tmp) / "clipseg", "real"))
        seg.load()
        once = seg.probabilities(rgb, names)          # warm-up, and the numbers to compare
        pair = _per_pair(seg, rgb, names)
        times: dict[str, list[float]] = {"once per frame": [], "once per prompt": []}
        for _ in range(repeats):
            for label, fn in (("once per frame", seg.probabilities), ("once per prompt", lambda r, n: _per_pair(seg, r, n))):
                t0 = time.perf_counter()
                fn(rgb, names)
                times[label].append(time.perf_counter() - t0)
    med = {k: statistics.median(v) for k, v in times.items()}
    return {"names": n_names, "repeats": repeats, "threads": threads, "median_s": med,
            "speedup": med["once per prompt"] / med["once per frame"],
            "max_abs_diff": float(np.max(np.abs(once - pair)))}


def markdown(r: dict, command: str) -> str:
    m = r["median_s"]
    return "\n".join([
        "# One CLIPSeg frame: the vision encoder once per frame against once per prompt", "",
        f"Command: `{command}`", "",
        (f"A random-weight CLIPSeg of the real size (ViT-B/16 at 352 x 352, extract layers 3, 6, 9, reduce_dim 64), "
         f"a 240 x 320 frame, {r['names']} prompts, torch on {r['threads']} thread(s), median of {r['repeats']} "
         f"frames each, interleaved in one run on {platform.machine()} ({os.cpu_count()} CPUs, shared)."), "",
        "| vision encoder | s per frame |", "|---|---|",
        f"| once per prompt (before) | {m['once per prompt']:.2f} |",
        f"| once per frame (the segmenter) | {m['once per frame']:.2f} |", "",
        (f"Once per frame is **{r['speedup']:.1f}x** faster; the two give the same probabilities to "
         f"{r['max_abs_diff']:.1e}."), ""])


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--names", type=int, default=10, help=f"prompts per frame (1..{len(NAMES)})")
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--threads", type=int, default=1, help="torch threads (1: the cost on one core)")
    p.add_argument("--out", default=None, help="also write the Markdown here")
    args = p.parse_args(argv)
    if not 1 <= args.names <= len(NAMES) or args.repeats < 1 or args.threads < 1:
        p.error(f"--names must lie in 1..{len(NAMES)}, --repeats and --threads >= 1")
    r = measure(args.names, args.repeats, args.threads)
    command = "python -m quadrupedgpt.bench.clipseg_cost " + " ".join(argv if argv is not None else sys.argv[1:])
    text = markdown(r, command.strip())
    print(text)
    if args.out:
        Path(args.out).write_text(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
