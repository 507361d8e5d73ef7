"""Throughput of Chapter 6: decoding and resizing frames, forward passes, training steps, and their settings.

Run with ``make bench`` (or ``python benchmarks/bench_vision.py [--quick]``). Prints frames per
second, not a pass/fail test:

* **decode**: a 160x120 head-camera recording (written to a temporary Pupil folder) decoded and
  resized once per frame (:func:`analysis.vision.frames.cached_frames`), the step the frame cache
  keeps out of every later run; and reading the cached array back.
* **forward**: EfficientNet-Lite0 and ResNet-18 in evaluation mode (prediction, frozen features).
* **train step**: forward, backward and AdamW step of the whole network (the end-to-end arms).

Each at the profiles' image sizes, with the memory layout (channels-last or not) and the CPU thread
count varied, so the parameters' choices (``channels_last``, ``num_threads``, ``image_size``) rest
on these numbers; on CUDA when available. Last, the expected training time of every profile
(:func:`profile_times`, also alone with ``--profiles``): run it on a GPU machine for that machine's
numbers.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd
import torch
from torch import nn

from analysis.io.pupil import write_pupil_recording
from analysis.vision.backbones import build_backbone
from analysis.vision.endtoend import TerrainNet, to_network_input
from analysis.vision.frames import TRIAL, cached_frames


def _rate(n: int, fn, repeats: int = 3) -> float:
    fn()  # warm-up
    best = np.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return n / best


def bench_decode(n_frames: int, size: int) -> None:
    rng = np.random.default_rng(0)
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp) / "rec"
        frames = [rng.integers(0, 255, (120, 160, 3), dtype=np.uint8) for _ in range(n_frames)]
        write_pupil_recording(
            folder,
            frames,
            100.0 + np.arange(n_frames) / 5.0,
            start_time_system_s=1.7e9,
            start_time_synced_s=100.0,
            fps_hint=5,
        )
        table = pd.DataFrame({TRIAL: "rec", "frame": np.arange(n_frames)})
        kw = dict(image_size=size, rate_hz=5.0)
        print(
            f"decode+resize {size:4d} px: {_rate(n_frames, lambda: cached_frames(table, {'rec': folder}, **kw)):9.1f} frames/s"
        )
        cache = Path(tmp) / "cache"
        cached_frames(table, {"rec": folder}, cache_dir=cache, **kw)
        rate = _rate(n_frames, lambda: np.asarray(cached_frames(table, {"rec": folder}, cache_dir=cache, **kw)).sum())
        print(f"cached read   {size:4d} px: {rate:9.1f} frames/s (content key + memory-mapped array)")


def bench_network(arch: str, size: int, *, channels_last: bool, threads: int, batch: int, device: str) -> None:
    torch.set_num_threads(threads)
    bb = build_backbone(arch, pretrained=False, seed=0)
    model = TerrainNet(bb, 3).to(device)
    if channels_last:
        model = model.to(memory_format=torch.channels_last)
    images = np.random.default_rng(0).integers(0, 255, (batch, size, size, 3), dtype=np.uint8)
    x = to_network_input(images, channels_last=channels_last).to(device)
    y = torch.zeros(batch, dtype=torch.long, device=device)
    opt = torch.optim.AdamW(model.parameters(), lr=1e-3)
    loss_fn = nn.CrossEntropyLoss()

    def step():
        model.train()
        opt.zero_grad()
        loss_fn(model(x), y).backward()
        opt.step()

    @torch.no_grad()
    def forward():
        model.eval()
        model(x)

    layout = "channels-last" if channels_last else "contiguous"
    print(
        f"{arch:18s} {size:4d} px {layout:13s} {threads} thr: forward {_rate(batch, forward):7.1f} frames/s, "
        f"train step {_rate(batch, step):7.1f} frames/s (batch {batch})"
    )


def _train_rates(arch: str, size: int, *, threads: int, device: str, batch: int) -> tuple[float, float]:
    torch.set_num_threads(threads)
    model = (
        TerrainNet(build_backbone(arch, pretrained=False, seed=0), 3).to(device).to(memory_format=torch.channels_last)
    )
    images = np.random.default_rng(0).integers(0, 255, (batch, size, size, 3), dtype=np.uint8)
    x, y = to_network_input(images).to(device), torch.zeros(batch, dtype=torch.long, device=device)
    opt = torch.optim.AdamW(model.parameters(), lr=1e-3)

    def step():
        model.train()
        opt.zero_grad()
        nn.functional.cross_entropy(model(x), y).backward()
        opt.step()

    @torch.no_grad()
    def forward():
        model.eval()
        model(x)

    return _rate(batch, step, repeats=2), _rate(batch, forward, repeats=2)


def profile_times(threads: int, device: str) -> pd.DataFrame:
    """Upper bound of each profile's end-to-end training time: every run to ``max_epochs``, from measured rates.

    Per profile: ``n_seeds`` x 2 arms x ``max_epochs`` x (``frames_per_epoch`` training frames at the measured
    train-step rate + ``validation_frames`` at the forward rate), at the profile's ``image_size`` and
    ``train_batch_size``. Training stops earlier once the curve has converged, so stages usually take less;
    decoding, the frozen arm, prediction and the notebook's figures come on top.
    """
    from analysis import params
    from analysis.vision.backbones import resolve_architecture

    rows = []
    for profile in params.PROFILES:
        p = params.validate_section("vision", None, profile=profile)
        arch = resolve_architecture(p.backbone, p.resnet18_weights)
        train_fps, fwd_fps = _train_rates(arch, p.image_size, threads=threads, device=device, batch=p.train_batch_size)
        per_epoch = p.frames_per_epoch / train_fps + p.validation_frames / fwd_fps
        rows.append(
            {
                "profile": profile,
                "architecture": arch,
                "image_size": p.image_size,
                "n_seeds": p.n_seeds,
                "max_epochs": p.max_epochs,
                "frames_per_epoch": p.frames_per_epoch,
                "train_frames_per_s": round(train_fps, 1),
                "forward_frames_per_s": round(fwd_fps, 1),
                "max_training_min": round(p.n_seeds * 2 * p.max_epochs * per_epoch / 60, 1),
            }
        )
    return pd.DataFrame(rows)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer frames, sizes and settings")
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--profiles", action="store_true", help="only the expected training time per profile")
    args = parser.parse_args()
    torch.set_flush_denormal(True)
    device = "cuda" if torch.cuda.is_available() else "cpu"
    print(f"device {device}, up to {args.threads} CPU threads")
    if args.profiles:
        print(profile_times(args.threads, device).to_string(index=False))
        return
    sizes = (64,) if args.quick else (64, 96, 128, 224)
    bench_decode(100 if args.quick else 400, 64)
    for arch in ("efficientnet_lite0",) if args.quick else ("efficientnet_lite0", "resnet18"):
        for size in sizes:
            layouts = (True,) if args.quick else (True, False)
            for cl in layouts:
                bench_network(arch, size, channels_last=cl, threads=args.threads, batch=32, device=device)
        if not args.quick and device == "cpu" and args.threads > 1:
            bench_network(arch, 64, channels_last=True, threads=1, batch=32, device=device)
    if not args.quick:
        print("expected end-to-end training time per profile (upper bound: every run to max_epochs):")
        print(profile_times(args.threads, device).to_string(index=False))


if __name__ == "__main__":
    main()
