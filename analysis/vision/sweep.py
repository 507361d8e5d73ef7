"""The learning-rate sweep of the two end-to-end arms, scored on the validation subject only.

Each end-to-end arm of Chapter 6 gets its own learning rate (a network trained
from scratch wants a larger one than a pretrained network being fine-tuned);
everything else is shared. :func:`learning_rate_sweep` trains each arm once
(first seed) for every rate of a small grid, exactly as the chapter does
(:func:`~analysis.vision.arms.train_arm`), and records the best validation
balanced accuracy of each; :func:`choose_rates` picks per arm the rate with
the highest one (the smaller rate on a tie). The test and new-building
subjects' frames are never looked at: the sweep is part of training.

Run it from the command line on the parameters' cohort (after the modes stage,
whose cycle labels it needs)::

    python -m analysis.vision.sweep --out docs/reference-runs/vision-lr-sweep

It writes ``sweep.csv`` (one row per arm and rate), ``curves.csv`` (every
run's validation curve) and ``sweep.json`` (the grid, the parameters it ran
with, the chosen rates); ``params.yaml``'s ``pretrained_learning_rate`` and
``scratch_learning_rate`` cite that file. With ``--sizes`` it then trains
both arms, at the chosen rates, at each image size (:func:`resolution_study`,
``resolution.csv``): the evidence behind the CPU profiles' ``image_size``;
with ``--epoch-frames`` at several numbers of training frames per epoch
(``epoch_frames.csv``): the evidence behind ``frames_per_epoch``. ``--no-sweep``
runs only the studies, at ``params.yaml``'s learning rates.

Examples
--------
>>> t = pd.DataFrame({"arm": ["pretrained"] * 2 + ["random_init"] * 2, "learning_rate": [1e-4, 1e-3, 1e-3, 1e-2],
...                   "best_val_balanced_accuracy": [0.9, 0.9, 0.7, 0.8]})
>>> choose_rates(t)
{'pretrained': 0.0001, 'random_init': 0.01}
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import pandas as pd
import torch

from ..atomic import write_json_atomic, write_text_atomic
from .arms import END_TO_END, ArmData, train_arm

if TYPE_CHECKING:
    from .params import VisionParams

__all__ = [
    "DEFAULT_EPOCH_FRAMES",
    "DEFAULT_GRID",
    "DEFAULT_SIZES",
    "choose_rates",
    "learning_rate_sweep",
    "main",
    "resolution_study",
    "setting_study",
]

#: The grid of the committed sweep (AdamW rates, half-decade steps).
DEFAULT_GRID: dict[str, tuple[float, ...]] = {
    "pretrained": (1e-4, 3e-4, 1e-3, 3e-3),
    "random_init": (1e-3, 3e-3, 1e-2),
}
#: Image sizes of the resolution study (``--sizes``).
DEFAULT_SIZES: tuple[int, ...] = (48, 64, 96)
#: Training frames per epoch of the sample-size study (``--epoch-frames``).
DEFAULT_EPOCH_FRAMES: tuple[int, ...] = (256, 512, 1024)


def learning_rate_sweep(
    data: ArmData,
    p: VisionParams,
    arch: str,
    grid: Mapping[str, Sequence[float]] = DEFAULT_GRID,
    *,
    progress: bool = False,
    device: str | torch.device | None = None,
) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Train each end-to-end arm for each rate of ``grid`` (seed ``p.seed``); returns the table and the curves.

    The table has one row per arm and rate: ``best_val_balanced_accuracy``, ``best_epoch``,
    ``epochs_trained``, ``converged``. The curves are the runs' validation curves (``arm``,
    ``learning_rate`` and the :class:`~analysis.vision.arms.ArmFit` curve columns).
    """
    data = dataclasses.replace(data, eval_rows=data.eval_rows[:0])  # never predict a held-out subject
    rows, curves = [], []
    for arm, rates in grid.items():
        if arm not in END_TO_END:
            raise ValueError(f"the sweep covers the end-to-end arms {END_TO_END}, not {arm!r}")
        for lr in rates:
            fit = train_arm(
                arm, data, p, seed=p.seed, arch=arch, learning_rate=float(lr), progress=progress, device=device
            )
            best = max(c["val_balanced_accuracy"] for c in fit.curve)
            rows.append(
                {
                    "arm": arm,
                    "learning_rate": float(lr),
                    "best_val_balanced_accuracy": float(best),
                    "best_epoch": int(fit.best_epoch),
                    "epochs_trained": len(fit.curve),
                    "converged": fit.converged,
                }
            )
            curves.extend({"arm": arm, "learning_rate": float(lr), **c} for c in fit.curve)
    return pd.DataFrame(rows), pd.DataFrame(curves)


def setting_study(
    frames: pd.DataFrame,
    folders: dict[str, Path],
    p: VisionParams,
    arch: str,
    setting: str,
    values: Sequence[int | float],
    *,
    cache_dir: str | os.PathLike | None = None,
    progress: bool = False,
) -> pd.DataFrame:
    """Both end-to-end arms with one training setting of ``p`` set to each of ``values`` (seed ``p.seed``).

    One row per value and arm: the value (column ``setting``), ``best_val_balanced_accuracy``, ``best_epoch``,
    ``epochs_trained``, ``converged`` and ``train_s`` (wall seconds of the training, on this machine). The
    validation subject only, as in :func:`learning_rate_sweep`: what a setting buys against what it costs.
    """
    from .study import arm_data

    if setting not in type(p).model_fields:
        raise ValueError(f"vision has no setting {setting!r}")
    rows = []
    for value in values:
        ps = p.model_copy(update={setting: value})
        data, _ = arm_data(frames, folders, ps, cache_dir=cache_dir, progress=progress)
        data = dataclasses.replace(data, eval_rows=data.eval_rows[:0])
        for arm in END_TO_END:
            t0 = time.perf_counter()
            fit = train_arm(arm, data, ps, seed=ps.seed, arch=arch, progress=progress)
            rows.append(
                {
                    setting: value,
                    "arm": arm,
                    "best_val_balanced_accuracy": max(c["val_balanced_accuracy"] for c in fit.curve),
                    "best_epoch": int(fit.best_epoch),
                    "epochs_trained": len(fit.curve),
                    "converged": fit.converged,
                    "train_s": round(time.perf_counter() - t0, 1),
                }
            )
    return pd.DataFrame(rows)


def resolution_study(
    frames: pd.DataFrame,
    folders: dict[str, Path],
    p: VisionParams,
    arch: str,
    sizes: Sequence[int] = DEFAULT_SIZES,
    **kw,
) -> pd.DataFrame:
    """:func:`setting_study` of ``image_size``: what a larger input buys against what it costs."""
    return setting_study(frames, folders, p, arch, "image_size", [int(s) for s in sizes], **kw)


def choose_rates(table: pd.DataFrame) -> dict[str, float]:
    """Per arm the rate with the highest ``best_val_balanced_accuracy`` (ties: the smaller rate)."""
    out = {}
    for arm, g in table.groupby("arm", sort=False):
        g = g.sort_values(["best_val_balanced_accuracy", "learning_rate"], ascending=[False, True])
        out[str(arm)] = float(g["learning_rate"].iloc[0])
    return out


def main(argv: Sequence[str] | None = None) -> int:
    """Command line: run the sweep on the parameters' cohort and write it to ``--out``."""
    from .. import params as project_params
    from .. import paths
    from .backbones import resolve_architecture
    from .chapter import load_frame_table
    from .study import arm_data

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, required=True, help="folder for sweep.csv, curves.csv, sweep.json")
    parser.add_argument("--profile", default=None, help="parameter profile (default: params.yaml's)")
    parser.add_argument("--progress", action="store_true")
    parser.add_argument(
        "--sizes",
        type=int,
        nargs="*",
        default=None,
        help=f"also run the resolution study at these sizes {DEFAULT_SIZES}",
    )
    parser.add_argument(
        "--epoch-frames",
        type=int,
        nargs="*",
        default=None,
        help=f"also run the sample-size study at these frames per epoch {DEFAULT_EPOCH_FRAMES}",
    )
    parser.add_argument(
        "--no-sweep", action="store_true", help="skip the rate sweep: the studies use params.yaml's learning rates"
    )
    args = parser.parse_args(argv)
    profile = args.profile or project_params.load_raw().get("profile", "default")
    P = project_params.validate_section("vision", None, profile=profile)
    torch.set_num_threads(P.num_threads)
    torch.set_flush_denormal(True)
    torch.use_deterministic_algorithms(True, warn_only=True)
    frames, folders, data_source = load_frame_table(P, progress=args.progress)
    arch = resolve_architecture(P.backbone, P.resnet18_weights)
    cache = paths.PROCESSED_DIR / "vision_frames"
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    chosen = {"pretrained": P.pretrained_learning_rate, "random_init": P.scratch_learning_rate}
    if not args.no_sweep:
        data, classes = arm_data(frames, folders, P, cache_dir=cache, progress=args.progress)
        table, curves = learning_rate_sweep(data, P, arch, progress=args.progress)
        chosen = choose_rates(table)
        write_text_atomic(out / "sweep.csv", table.to_csv(index=False, float_format="%.6g", lineterminator="\n"))
        write_text_atomic(out / "curves.csv", curves.to_csv(index=False, float_format="%.6g", lineterminator="\n"))
        write_json_atomic(
            out / "sweep.json",
            {
                "profile": profile,
                "data_source": data_source,
                "classes": classes,
                "grid": {k: list(v) for k, v in DEFAULT_GRID.items()},
                "chosen": chosen,
                "scored_on": "validation subject's steady-state frames (best validation balanced accuracy)",
                "parameters": P.model_dump(mode="json"),
            },
        )
        print(table.to_string(index=False))
        print("chosen:", json.dumps(chosen))
    chosen_p = P.model_copy(
        update={"pretrained_learning_rate": chosen["pretrained"], "scratch_learning_rate": chosen["random_init"]}
    )
    studies = (
        ("resolution.csv", "image_size", args.sizes, DEFAULT_SIZES),
        ("epoch_frames.csv", "frames_per_epoch", args.epoch_frames, DEFAULT_EPOCH_FRAMES),
    )
    for name, setting, given, default in studies:
        if given is None:
            continue
        res = setting_study(
            frames, folders, chosen_p, arch, setting, given or default, cache_dir=cache, progress=args.progress
        )
        write_text_atomic(out / name, res.to_csv(index=False, float_format="%.6g", lineterminator="\n"))
        print(res.to_string(index=False))
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
