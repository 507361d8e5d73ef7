"""Training throughput and peak memory of the coordination LSTM (``make bench``).

Compares :func:`analysis.coordination.training.fit_coordination_model` (windows gathered on demand from
one copy of the frames) with a plain PyTorch loop over pre-built window tensors (the windows materialised,
L copies of every frame) for the same windows, batch size, network and epochs. Each variant runs in its own
process so that its peak resident memory (``ru_maxrss``) is its own. Uses the default profile's training
parameters on the ingested HD cohort (all subjects but the unseen U001), or a synthetic stand-in when the
data are absent. A third variant, ``plain_retain``, is the plain loop with the allocator setting that
:func:`~analysis.coordination.training.fit_network` makes (:mod:`analysis.allocator`), so that the report
separates the two sources of difference. Each variant's rate is the median over alternating rounds, each in
a fresh process. Prints one line per variant and the ratios; the target is ours >= plain and peak < 8 GiB.

Time to convergence: the default model trained as the profile trains it (early stopping on the convergence rule,
:mod:`analysis.coordination.convergence`), in its own process: the wall seconds until its validation RMSE first
came within 2 % of its best (the plateau), the wall seconds until the rule stopped it, the epochs and optimiser
steps, and its peak memory. ``--sweep LR:BATCH,...`` trains experiment 1's first split (validation subject) once
per learning rate and batch size and prints the same times for each: the learning curves behind the profile's
choice of learning rate and batch size.

Usage: ``python benchmarks/bench_coordination.py [--epochs N] [--rounds R] [--profile default]
[--sweep 0.003:512,0.001:2048]``
"""

from __future__ import annotations

import argparse
import json
import resource
import statistics
import subprocess
import sys
import time


def _cohort_frames():
    import numpy as np
    import pandas as pd

    from analysis import paths
    from analysis.io.constants import JOINTS, kinematics_columns

    try:
        from analysis.coordination.experiments import load_cohort

        c = load_cohort(paths.INTERIM_DIR, "synthetic_coordination_hd", exclude_subjects=["U001"])
        return c.frames, "synthetic cohort (ingested HD)"
    except (FileNotFoundError, ValueError):
        rng = np.random.default_rng(0)
        t = np.arange(60 * 180) / 60
        frames = [
            pd.DataFrame(
                20 * np.sin(2 * np.pi * t[:, None] + rng.uniform(0, 6, len(JOINTS) * 3)),
                index=t,
                columns=kinematics_columns(JOINTS),
            )
            for _ in range(14)
        ]
        return frames, "synthetic stand-in (no ingested data)"


def run_variant(which: str, profile: str, epochs: int) -> dict:
    import torch
    from torch import nn

    from analysis import params
    from analysis.allocator import allocator_setting, retain_freed_memory
    from analysis.coordination.model import INPUT_SETS, CoordinationLSTM
    from analysis.coordination.training import fit_coordination_model, prepare_windows

    tr = params.stage_parameters("coordination", profile=profile)["coordination"]["training"]
    frames, source = _cohort_frames()
    channels = INPUT_SETS["full_body"]
    kw = dict(window=tr["window"], train_stride=tr["train_stride"])
    if tr["num_threads"]:
        torch.set_num_threads(int(tr["num_threads"]))
    if which == "ours":
        f0 = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
        art = fit_coordination_model(
            frames,
            [],
            input_channels=channels,
            hidden_size=tr["hidden_size"],
            num_layers=tr["num_layers"],
            learning_rate=tr["learning_rate"],
            batch_size=tr["batch_size"],
            epochs=epochs,
            eval_every=epochs,
            noise_std=tr["noise_std"],
            seed=0,
            device=tr["device"],
            num_threads=tr["num_threads"],
            **kw,
        )
        n = art.meta["n_train_windows"]
        seconds = art.meta["train_seconds"]
        faults = resource.getrusage(resource.RUSAGE_SELF).ru_minflt - f0
    else:
        from analysis.coordination.model import TARGET_CHANNELS

        if which == "plain_retain":  # the plain loop with the allocator setting fit_coordination_model makes
            retain_freed_memory()

        train, _, _, _ = prepare_windows(
            frames, [], input_channels=channels, target_channels=TARGET_CHANNELS, device="cpu", **kw
        )
        x, y = train.batch(torch.arange(len(train)))  # materialised: (n, L, C) and (n, 2)
        x, y = x.clone(), y.clone()
        del train
        dev = torch.device(tr["device"] or ("cuda" if torch.cuda.is_available() else "cpu"))
        x, y = x.to(dev), y.to(dev)
        n = len(x)
        torch.manual_seed(0)
        net = CoordinationLSTM(len(channels), tr["hidden_size"], tr["num_layers"], 2).to(dev)
        opt = torch.optim.Adam(net.parameters(), lr=tr["learning_rate"])
        loss_fn = nn.MSELoss()
        bs = tr["batch_size"]
        f0 = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
        t0 = time.perf_counter()
        for _ in range(epochs):
            order = torch.randperm(n, device=dev)
            for lo in range(0, n, bs):
                idx = order[lo : lo + bs]
                xb = x[idx]
                xb = xb + tr["noise_std"] * torch.randn_like(xb)
                opt.zero_grad(set_to_none=True)
                loss = loss_fn(net(xb), y[idx])
                loss.backward()
                opt.step()
        seconds = time.perf_counter() - t0
        faults = resource.getrusage(resource.RUSAGE_SELF).ru_minflt - f0
    peak_mib = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    return {
        "variant": which,
        "windows": n,
        "epochs": epochs,
        "batch_size": tr["batch_size"],
        "seconds": seconds,
        "windows_per_s": n * epochs / seconds,
        "peak_rss_mib": peak_mib,
        "data": source,
        "threads": torch.get_num_threads(),
        "minor_faults": faults,
        "allocator": allocator_setting(),
    }


VARIANTS = ("ours", "plain", "plain_retain")


def _plateau(history: list[dict], best: float) -> dict:
    """Wall seconds and steps of the first evaluation within 2 % of ``best``, and of the last one."""
    first = next(h for h in history if h["val_rmse_deg"] <= 1.02 * best)
    return {
        "plateau_s": first["wall_s"],
        "plateau_step": first["step"],
        "stop_s": history[-1]["wall_s"],
        "stop_step": history[-1]["step"],
    }


def run_convergence(profile: str, setting: str | None) -> dict:
    """Train to convergence: the default model (``setting`` None) or experiment 1's first split at ``LR:BATCH``."""
    from analysis import params, paths
    from analysis.coordination.chapter import training_kwargs
    from analysis.coordination.experiments import fit_default_model, load_cohort
    from analysis.coordination.model import INPUT_SETS
    from analysis.coordination.splits import subject_split
    from analysis.coordination.training import fit_coordination_model

    P = params.stage_parameters("coordination", profile=profile)["coordination"]
    cohort = load_cohort(paths.INTERIM_DIR, P["source"], exclude_subjects=P["unseen_subjects"])
    tr = training_kwargs(P["training"])
    if setting is None:
        art = fit_default_model(
            cohort,
            training={**tr, "epochs": P["default_model_epochs"]},
            val_fraction=P["default_model_val_fraction"],
            seed=P["seed"],
        )
        what = "default model"
    else:
        lr, bs = setting.split(":")
        tr.update(learning_rate=float(lr), batch_size=int(bs))
        split = subject_split(cohort.index, repeat=0, validation="subject", val_fraction=P["val_fraction"])
        art = fit_coordination_model(
            cohort.parts(split.train),
            cohort.parts(split.val),
            input_channels=INPUT_SETS["full_body"],
            seed=P["seed"],
            **tr,
        )
        what = f"experiment 1 split 0, lr {float(lr):g}, batch {int(bs)}"
    m = art.meta
    return {
        "what": what,
        "best_val_rmse_deg": m["best_val_rmse_deg"],
        "epochs_run": m["epochs_run"],
        "stopped": m["stopped"],
        "windows_per_s": m["windows_per_s"],
        "train_s": m["train_seconds"],
        "peak_rss_mib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
        **_plateau(m["history"], m["best_val_rmse_deg"]),
    }


def _convergence_line(r: dict) -> str:
    return (
        f"{r['what']}: best validation RMSE {r['best_val_rmse_deg']:.2f} deg; plateau (within 2 % of the best) after "
        f"{r['plateau_s']:.0f} s / {r['plateau_step']} steps; stopped ({r['stopped']}) after {r['stop_s']:.0f} s / "
        f"{r['stop_step']} steps, {r['epochs_run']} epochs; {r['windows_per_s']:.0f} windows/s; "
        f"peak RSS {r['peak_rss_mib']:.0f} MiB"
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--profile", default="default")
    ap.add_argument("--epochs", type=int, default=2)
    ap.add_argument("--rounds", type=int, default=3, help="alternating rounds; the median of each variant is compared")
    ap.add_argument("--variant", choices=VARIANTS, help=argparse.SUPPRESS)
    ap.add_argument("--convergence", nargs="?", const="default", help=argparse.SUPPRESS)
    ap.add_argument("--sweep", default="", help="LR:BATCH settings to time to convergence (comma-separated)")
    ap.add_argument("--no-convergence", action="store_true", help="skip the time-to-convergence run")
    args = ap.parse_args()
    if args.variant:
        print(json.dumps(run_variant(args.variant, args.profile, args.epochs)))
        return
    if args.convergence:
        setting = None if args.convergence == "default" else args.convergence
        print(json.dumps(run_convergence(args.profile, setting)))
        return
    runs: dict[str, list[dict]] = {v: [] for v in VARIANTS}
    for _ in range(args.rounds):  # alternate the variants, each in a fresh process (shared-machine noise)
        for v in VARIANTS:
            out = subprocess.run(
                [sys.executable, __file__, "--variant", v, "--profile", args.profile, "--epochs", str(args.epochs)],
                capture_output=True,
                text=True,
                check=True,
            )
            runs[v].append(json.loads(out.stdout.strip().splitlines()[-1]))
    median = {v: statistics.median(r["windows_per_s"] for r in rs) for v, rs in runs.items()}
    for v, rs in runs.items():
        r = rs[0]
        rates = ", ".join(f"{x['windows_per_s']:.0f}" for x in rs)
        faults = ", ".join(f"{x['minor_faults'] / 1000:.0f}k" for x in rs)
        print(
            f"{v:12s}: median {median[v]:7.0f} windows/s (rounds: {rates}; minor page faults: {faults}{' incl. building the windows' if v == 'ours' else ''})  "
            f"peak RSS {max(x['peak_rss_mib'] for x in rs):.0f} MiB  [{r['allocator']}]"
        )
    r = runs["ours"][0]
    print(
        f"  {r['windows']} windows x {r['epochs']} epochs, batch {r['batch_size']}, {r['threads']} thread(s); "
        f"data: {r['data']}"
    )
    print(f"throughput ours / plain = {median['ours'] / median['plain']:.2f} (target >= 1)")
    print(
        f"throughput ours / plain with the same allocator setting = "
        f"{median['ours'] / median['plain_retain']:.2f} (the window gather alone)"
    )
    peak = max(x["peak_rss_mib"] for x in runs["ours"]) / 1024
    print(f"peak memory ours {peak:.2f} GiB (target < 8 GiB)")
    settings = ([] if args.no_convergence else ["default"]) + [x for x in args.sweep.split(",") if x]
    for setting in settings:
        try:
            out = subprocess.run(
                [sys.executable, __file__, "--convergence", setting, "--profile", args.profile],
                capture_output=True,
                text=True,
                check=True,
            )
        except subprocess.CalledProcessError as exc:
            print(f"time to convergence ({setting}): not run ({exc.stderr.strip().splitlines()[-1]})")
            continue
        print("time to convergence, " + _convergence_line(json.loads(out.stdout.strip().splitlines()[-1])))


if __name__ == "__main__":
    main()
