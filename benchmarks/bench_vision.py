"""Throughput of Chapter 6: frame decoding, frozen-feature extraction, head training and fine-tuning.

Run with ``make bench`` (or ``python benchmarks/bench_vision.py [--quick]``). Prints frames per
second for each backbone (EfficientNet-Lite0 and ResNet-18) at the profiles' image sizes, on CUDA
when available, else on the CPU with the study's thread count; not a pass/fail test. Frames are
random 160x120 images (the default head-camera size), so no data is needed.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import torch

from analysis.vision.backbones import build_backbone, extract_features
from analysis.vision.train import fine_tune, fit_head


def _timed(fn) -> float:
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer frames and sizes")
    parser.add_argument("--threads", type=int, default=2)
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    torch.set_flush_denormal(True)
    device = "cuda" if torch.cuda.is_available() else "cpu"
    rng = np.random.default_rng(0)
    n = 64 if args.quick else 256
    frames = rng.integers(0, 255, (n, 120, 160, 3), dtype=np.uint8)
    sizes = (64, 96) if args.quick else (64, 96, 224)
    print(f"device {device}, {args.threads} CPU threads, {n} frames of 160x120")
    for arch in ("efficientnet_lite0", "resnet18"):
        bb = build_backbone(arch, pretrained=arch == "efficientnet_lite0", seed=0)
        for size in sizes:
            extract_features(bb, frames[:8], image_size=size, batch_size=8, device=device)  # warm-up
            dt = _timed(lambda: extract_features(bb, frames, image_size=size, batch_size=64, device=device))  # noqa: B023
            print(f"features  {arch:18s} {size:4d} px: {n / dt:8.1f} frames/s")
    feats = rng.normal(size=(5000, 1280)).astype(np.float32)
    labels = rng.integers(0, 3, 5000)
    dt = _timed(
        lambda: fit_head(
            feats, labels, n_classes=3, epochs=40, learning_rate=1e-3, batch_size=256, seed=0, device=device
        )
    )
    print(f"head      40 epochs on 5000 x 1280 features: {dt:6.2f} s = {40 * 5000 / dt:,.0f} frames/s")
    bb = build_backbone("efficientnet_lite0", pretrained=True, seed=0)
    head = fit_head(
        extract_features(bb, frames, image_size=96, device=device),
        rng.integers(0, 3, n),
        n_classes=3,
        epochs=1,
        learning_rate=1e-3,
        batch_size=64,
        seed=0,
        device=device,
    )
    m = 64 if args.quick else 128
    dt = _timed(
        lambda: fine_tune(
            bb,
            head,
            frames[:m],
            rng.integers(0, 3, m),
            image_size=96,
            epochs=1,
            learning_rate=1e-4,
            batch_size=32,
            seed=0,
            device=device,
        )
    )
    print(f"fine-tune efficientnet_lite0 96 px, 1 epoch: {m / dt:8.1f} frames/s")


if __name__ == "__main__":
    main()
