"""Chapter 6's steps: frame table, cached features, both arms over seeds, evaluation, statistics.

:func:`build_frame_table` samples every terrain trial's head-camera video at
5 Hz on the kinematics clock, tags each frame with its gait cycle's Chapter 5
label and its manual label, and marks transition frames.
:func:`train_and_evaluate` trains the pretrained and the random-initialisation
arm for each seed on the training subjects' steady-state frames only and
evaluates them on the unseen test subject (manual labels) and on the subject
filmed in the building never seen in training; :class:`ArmResults` holds what
it produced. The chapter's entry point, :func:`analysis.vision.chapter.run`,
chains these steps from the parameters and returns the
:class:`~analysis.vision.chapter.VisionResult` (metrics and figures).

Subject roles (the Chapter 5 contract): the last terrain subject is the one in
the held-out building, the one before it is the unseen test subject, the rest
train (``"auto"``); :func:`resolve_roles` applies the rule and
:func:`check_roles_against_labels` refuses a labels file whose ``split`` disagrees.

Examples
--------
>>> resolve_roles(["T01", "T02", "T03", "T04"])
{'T01': 'train', 'T02': 'train', 'T03': 'test', 'T04': 'new_building'}
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import pandas as pd
import torch
from tqdm.auto import tqdm

from ..atomic import atomic_path
from ..io.interim import read_trial_labels, read_trial_parquet
from ..io.pupil import read_pupil
from .backbones import build_backbone, extract_features, recalibrate_batchnorm, resolve_architecture
from .evaluate import accuracy_summary, lead_kinds, lead_times, majority_filter
from .labels import (
    CLASS_NAMES,
    FRAME,
    MANUAL,
    MODE,
    SUBJECT,
    TIME,
    TRANSITION,
    manual_labels_at,
    sample_trial_frames,
    tag_frames_with_cycles,
    transition_mask,
)
from .train import fine_tune, fit_head, predict_head, predict_images

if TYPE_CHECKING:
    from .params import VisionParams

__all__ = [
    "MANUAL_TRANSITION",
    "MODELS",
    "ROLE",
    "TRIAL",
    "ArmResults",
    "build_frame_table",
    "calibration_rows",
    "check_roles_against_labels",
    "compare_arms",
    "decode_frames",
    "example_rows",
    "feature_cache_key",
    "resolve_roles",
    "train_and_evaluate",
    "training_mask",
]

#: The two arms, as named in the metrics.
MODELS: tuple[str, ...] = ("pretrained", "random_init")
#: Frame-table columns added here.
ROLE = "role"
TRIAL = "trial_key"
MANUAL_TRANSITION = "manual_transition"
ROLES = ("train", "test", "new_building")


def resolve_roles(
    subjects: Sequence[str], test_subject: str = "auto", new_building_subject: str = "auto"
) -> dict[str, str]:
    """Subject -> ``train`` | ``test`` | ``new_building`` (``auto``: the rule in the module docstring)."""
    subs = sorted(dict.fromkeys(str(s) for s in subjects))
    if len(subs) < 3:
        raise ValueError(f"the vision study needs >= 3 terrain subjects (train, test, new building), got {subs}")
    nb = subs[-1] if new_building_subject == "auto" else new_building_subject
    rest = [s for s in subs if s != nb]
    test = rest[-1] if test_subject == "auto" else test_subject
    for name, s in (("new_building_subject", nb), ("test_subject", test)):
        if s not in subs:
            raise ValueError(f"vision.{name} {s!r} is not a terrain subject ({subs})")
    if test == nb:
        raise ValueError(f"the test subject and the new-building subject are both {test!r}")
    return {s: ("new_building" if s == nb else "test" if s == test else "train") for s in subs}


def check_roles_against_labels(roles: dict[str, str], cycle_labels: pd.DataFrame) -> None:
    """Raise when the labels file's ``split`` of a subject differs from its role here.

    A test or new-building subject marked ``train`` in the labels file would
    mean its cycles shaped the clusters the classifier learns.
    """
    splits = cycle_labels.groupby("subject")["split"].agg(lambda s: sorted(set(s)))
    for subject, role in roles.items():
        if subject not in splits.index:
            continue
        found = splits[subject]
        if found != [role]:
            raise ValueError(
                f"gait-cycle labels: subject {subject!r} has split {found} but the vision study gives it role {role!r}; "
                "set vision.test_subject / new_building_subject to match the modes stage"
            )


def _trial_key(subject: str, activity: str, trial: str) -> str:
    return f"{subject}/{activity}/{trial}"


def build_frame_table(
    index: pd.DataFrame,
    cycle_labels: pd.DataFrame,
    *,
    interim_root: str | os.PathLike,
    video_root: str | os.PathLike,
    roles: dict[str, str],
    rate_hz: float,
    transition_window_s: float,
    progress: bool = False,
) -> tuple[pd.DataFrame, dict[str, Path]]:
    """One row per sampled frame of every trial in ``index`` (the interim index of the terrain source).

    Columns: :data:`TRIAL`, :data:`ROLE`, the :mod:`analysis.vision.labels`
    frame columns (``subject`` ... ``kin_index``), the cycle label
    (``cycle``, ``cluster``, ``mode``), :data:`~analysis.vision.labels.TRANSITION`
    (window before a change of the cycle label), ``manual_label`` and
    :data:`MANUAL_TRANSITION` (window before a change of the manual label).

    The manual labels are the ones the ingest stage wrote beside each interim
    trial (the index's ``labels_path``, read with
    :func:`analysis.io.interim.read_trial_labels`); nothing is read from the raw
    data.

    Returns
    -------
    frames : DataFrame
    folders : dict
        Trial key -> its Pupil recording folder (``<video_root>/<subject>/<activity>/<trial>``).
    """
    tables, folders = [], {}
    rows = list(index.itertuples(index=False))
    for row in tqdm(rows, disable=not progress, desc="frames", unit="trial"):
        subject, activity, trial = str(row.subject), str(row.activity), str(row.trial)
        key = _trial_key(subject, activity, trial)
        folder = Path(video_root) / subject / activity / trial
        if not folder.is_dir():
            raise FileNotFoundError(f"{folder}: no head-camera recording for trial {key} (vision.video_root)")
        kin = read_trial_parquet(Path(interim_root) / row.interim_path).kinematics
        frames, video = sample_trial_frames(folder, kin.index.to_numpy(), rate_hz=rate_hz, subject=subject)
        video.close()
        cycles = cycle_labels[
            (cycle_labels["subject"].astype(str) == subject)
            & (cycle_labels["activity"].astype(str) == activity)
            & (cycle_labels["trial"].astype(str) == trial)
        ]
        if cycles.empty:
            raise ValueError(f"gait-cycle labels have no cycle of trial {key}")
        tagged = tag_frames_with_cycles(frames[TIME].to_numpy(), cycles)
        frames = pd.concat([frames, tagged], axis=1)
        frames[TRANSITION] = transition_mask(frames[TIME], frames[MODE], window_s=transition_window_s)
        truth = read_trial_labels(interim_root, row)
        if truth is None:
            raise FileNotFoundError(
                f"{interim_root}: trial {key} of the interim index has no labels_path (needed for the manual labels)"
            )
        frames[MANUAL] = manual_labels_at(truth, frames[TIME], path=Path(interim_root) / str(row.labels_path))
        frames[MANUAL_TRANSITION] = transition_mask(frames[TIME], frames[MANUAL], window_s=transition_window_s)
        frames.insert(0, ROLE, roles[subject])
        frames.insert(0, TRIAL, key)
        tables.append(frames)
        folders[key] = folder
    if not tables:
        raise ValueError("no terrain trial to build frames from")
    return pd.concat(tables, ignore_index=True), folders


def training_mask(frames: pd.DataFrame) -> np.ndarray:
    """Frames the classifier trains on: training subjects, inside a labelled cycle, not in a transition window."""
    return ((frames[ROLE] == "train") & (frames[MODE].astype(str) != "") & ~frames[TRANSITION].astype(bool)).to_numpy()


def decode_frames(frames: pd.DataFrame, folders: dict[str, Path], rate_hz: float) -> np.ndarray:
    """The RGB images of the rows of ``frames`` (same order), ``(N, H, W, 3)`` uint8."""
    frames = frames.reset_index(drop=True)
    out: np.ndarray | None = None
    for key, part in frames.groupby(TRIAL, sort=False):
        with read_pupil(folders[key], target_rate_hz=rate_hz) as video:
            images = np.stack(list(video.frames_at(part[FRAME].tolist())))
        if out is None:
            out = np.empty((len(frames), *images.shape[1:]), np.uint8)
        out[part.index.to_numpy()] = images
    if out is None:
        raise ValueError("no frames to decode")
    return out


def _file_digest(path: Path) -> str:
    h = hashlib.sha1()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def feature_cache_key(
    frames: pd.DataFrame,
    folders: dict[str, Path],
    *,
    weights: str,
    architecture: str,
    image_size: int,
    rate_hz: float,
    calibration: np.ndarray | None = None,
) -> str:
    """Hash of everything frozen features depend on: backbone and weights, image size, rate, videos, frames
    (and the rows whose batch-norm statistics a random backbone was given)."""
    videos = {k: _file_digest(Path(f) / "world.mp4") for k, f in sorted(folders.items())}
    sel = hashlib.sha1(pd.util.hash_pandas_object(frames[[TRIAL, FRAME]], index=False).to_numpy().tobytes()).hexdigest()
    spec = {
        "architecture": architecture,
        "weights": weights,
        "image_size": int(image_size),
        "rate_hz": float(rate_hz),
        "videos": videos,
        "frames": sel,
        "version": 2,
        "calibration": None
        if calibration is None
        else hashlib.sha1(np.asarray(calibration, np.int64).tobytes()).hexdigest(),
    }
    return hashlib.sha256(json.dumps(spec, sort_keys=True).encode()).hexdigest()[:20]


def calibration_rows(train: np.ndarray, n_frames: int) -> np.ndarray:
    """Up to ``n_frames`` training rows, evenly spread (deterministic), for batch-norm recalibration."""
    rows = np.flatnonzero(train)
    if rows.size <= n_frames:
        return rows
    return rows[np.linspace(0, rows.size - 1, n_frames).round().astype(np.int64)]


def _features(
    backbone,
    frames,
    folders,
    *,
    image_size,
    rate_hz,
    batch_size,
    cache_dir,
    progress,
    device,
    calibration: np.ndarray | None = None,
) -> np.ndarray:
    key = feature_cache_key(
        frames,
        folders,
        weights=backbone.weights,
        architecture=backbone.architecture,
        image_size=image_size,
        rate_hz=rate_hz,
        calibration=calibration,
    )
    path = Path(cache_dir) / f"{backbone.architecture}_{image_size}px_{key}.npy" if cache_dir else None
    if path is not None and path.is_file():
        feats = np.load(path, allow_pickle=False)
        if feats.shape == (len(frames), backbone.feature_dim):
            return feats
    if calibration is not None:
        images = decode_frames(frames.iloc[calibration], folders, rate_hz)
        recalibrate_batchnorm(backbone, images, image_size=image_size, batch_size=batch_size, device=device)
    parts = []
    for k, part in frames.groupby(TRIAL, sort=False):
        with read_pupil(folders[k], target_rate_hz=rate_hz) as video:
            parts.append(
                extract_features(
                    backbone,
                    video.frames_at(part[FRAME].tolist()),
                    image_size=image_size,
                    batch_size=batch_size,
                    device=device,
                    progress=progress,
                    total=len(part),
                )
            )
    feats = np.concatenate(parts)
    if path is not None:
        path.parent.mkdir(parents=True, exist_ok=True)
        with atomic_path(path) as tmp:
            with open(tmp, "wb") as fh:
                np.save(fh, feats, allow_pickle=False)
    return feats


@dataclass
class ArmResults:
    """What :func:`train_and_evaluate` produced for both arms over all seeds.

    Attributes
    ----------
    classes
        The classifier's classes (the training frames' modes, dominant modes first).
    architecture
        The backbone (``efficientnet_lite0`` or ``resnet18``).
    weights
        Arm -> its weights in words.
    roles
        Subject -> ``train`` | ``test`` | ``new_building``.
    per_seed
        One row per seed and arm: accuracies; ``lead_time_mean_s`` (mean of the measured leads only,
        :func:`~analysis.vision.evaluate.lead_kinds`; NaN when none), ``lead_time_mean_all_s`` (mean of
        every found lead, clipped and negative ones included), the counts ``n_lead_measured``,
        ``n_lead_clipped``, ``n_lead_negative``, ``missed_transitions``; spurious switches, transitions.
    predictions
        The test and new-building frames with each arm's raw and majority-filtered predictions (first seed).
    lead_tables
        Arm -> the test subject's transitions with their lead times (first seed).
    summaries
        Arm -> ``<role>_overall`` / ``<role>_steady`` accuracy summaries (first seed).
    stats
        Measure -> paired t-test of the arms (:func:`compare_arms`).
    frames
        The frame table (:func:`build_frame_table`).
    n_train_frames
        Frames the heads trained on (:func:`training_mask`).
    label_agreement
        Share of training frames whose cycle label equals their manual label.
    """

    classes: list[str]
    architecture: str
    weights: dict[str, str]
    roles: dict[str, str]
    per_seed: pd.DataFrame
    predictions: pd.DataFrame
    lead_tables: dict[str, pd.DataFrame]
    summaries: dict[str, dict[str, dict]]
    stats: dict[str, dict]
    frames: pd.DataFrame
    n_train_frames: int
    label_agreement: float


def _evaluate(
    frames: pd.DataFrame, pred: np.ndarray, classes: list[str], p: VisionParams
) -> tuple[dict, pd.DataFrame, int]:
    out: dict[str, Any] = {}
    lead_tab, spurious = pd.DataFrame(), 0
    for role in ("test", "new_building"):
        sel = (frames[ROLE] == role).to_numpy()
        actual = frames.loc[sel, MANUAL].to_numpy()
        steady = ~frames.loc[sel, MANUAL_TRANSITION].to_numpy(bool)
        out[f"{role}_overall"] = accuracy_summary(actual, pred[sel], classes)
        out[f"{role}_steady"] = accuracy_summary(actual, pred[sel], classes, mask=steady)
        if role == "test":
            tabs = []
            for _, part in frames[sel].groupby(TRIAL, sort=False):
                rows = part.index.to_numpy()
                filt = majority_filter(pred[rows], p.filter_frames)
                tab, n_sp = lead_times(
                    part[TIME].to_numpy(), part[MANUAL].to_numpy(), filt, max_lead_s=p.max_lead_s, max_lag_s=p.max_lag_s
                )
                tabs.append(tab)
                spurious += n_sp
            lead_tab = pd.concat(tabs, ignore_index=True)
            lead_tab["transition"] = np.arange(len(lead_tab))
    return out, lead_tab, spurious


def _class_order(modes: Sequence[str]) -> list[str]:
    present = set(modes)
    return [c for c in CLASS_NAMES if c in present] + sorted(present - set(CLASS_NAMES))


def train_and_evaluate(
    frames: pd.DataFrame,
    folders: dict[str, Path],
    p: VisionParams,
    *,
    cache_dir: str | os.PathLike | None,
    device: str | torch.device | None = None,
    progress: bool = False,
    on_seed: Callable[[int], None] | None = None,
) -> ArmResults:
    """Train and evaluate both arms for ``p.n_seeds`` seeds (``p``: the validated ``vision`` parameters).

    Per seed ``s = p.seed + i``: the random arm's backbone is initialised with
    ``s``; both heads (and fine-tuning) draw from ``s``. Training uses only
    :func:`training_mask` frames; the test and new-building subjects' frames
    are only predicted. Accuracy uses the raw per-frame predictions, lead times
    the majority-filtered ones.
    """
    torch.set_num_threads(p.num_threads)
    torch.set_flush_denormal(True)
    torch.use_deterministic_algorithms(True, warn_only=True)
    arch = resolve_architecture(p.backbone, p.resnet18_weights)
    train = training_mask(frames)
    if not train.any():
        raise ValueError("no steady-state training frames: check the gait-cycle labels and vision.transition_window_s")
    classes = _class_order(frames.loc[train, MODE].astype(str))
    cls_index = {c: i for i, c in enumerate(classes)}
    y_train = frames.loc[train, MODE].map(cls_index).to_numpy(np.int64)
    eval_rows = frames[ROLE].isin(["test", "new_building"]).to_numpy()
    images = None
    if p.finetune_epochs > 0:
        images = decode_frames(frames[train | eval_rows].reset_index(drop=True), folders, p.sample_rate_hz)
    sub_train = np.flatnonzero(train[train | eval_rows])
    sub_eval = np.flatnonzero(eval_rows[train | eval_rows])
    rows, preds, leads, summaries, weights = [], {}, {}, {}, {}
    pretrained_feats: np.ndarray | None = None
    for i in range(p.n_seeds):
        seed = p.seed + i
        for model in MODELS:
            bb = build_backbone(arch, pretrained=model == "pretrained", seed=seed, resnet18_weights=p.resnet18_weights)
            weights[model] = (
                bb.weights
                if model == "pretrained"
                else (
                    f"random initialisation (seeds {p.seed}..{p.seed + p.n_seeds - 1}; batch-norm statistics "
                    f"from up to {p.bn_calibration_frames} training frames)"
                )
            )
            if model == "pretrained" and pretrained_feats is not None:
                feats = pretrained_feats  # the same frozen ImageNet body for every seed
            else:
                feats = _features(
                    bb,
                    frames,
                    folders,
                    image_size=p.image_size,
                    rate_hz=p.sample_rate_hz,
                    batch_size=p.batch_size,
                    cache_dir=cache_dir if p.cache_features else None,
                    progress=progress,
                    device=device,
                    calibration=None if bb.pretrained else calibration_rows(train, p.bn_calibration_frames),
                )
                if model == "pretrained":
                    pretrained_feats = feats
            head = fit_head(
                feats[train],
                y_train,
                n_classes=len(classes),
                epochs=p.head_epochs,
                learning_rate=p.head_learning_rate,
                batch_size=p.head_batch_size,
                seed=seed,
                weight_decay=p.head_weight_decay,
                balance_classes=p.balance_classes,
                device=device,
            )
            pred_idx = np.full(len(frames), -1, np.int64)
            if images is not None:
                lr = p.finetune_learning_rate if model == "pretrained" else p.scratch_learning_rate
                net = fine_tune(
                    bb,
                    head,
                    images[sub_train],
                    y_train,
                    image_size=p.image_size,
                    epochs=p.finetune_epochs,
                    learning_rate=lr,
                    batch_size=p.finetune_batch_size,
                    seed=seed,
                    weight_decay=p.head_weight_decay,
                    balance_classes=p.balance_classes,
                    device=device,
                    progress=progress,
                )
                pred_idx[eval_rows] = predict_images(
                    net, images[sub_eval], image_size=p.image_size, batch_size=p.batch_size
                )
            else:
                pred_idx[eval_rows] = predict_head(head, feats[eval_rows])
            pred = np.array([classes[k] if k >= 0 else "" for k in pred_idx], dtype=object)
            summ, lead_tab, spurious = _evaluate(frames, pred, classes, p)
            kinds = lead_kinds(lead_tab)
            found = lead_tab.loc[~lead_tab["missed"].to_numpy(bool), "lead_s"]
            measured = lead_tab.loc[kinds == "measured", "lead_s"]
            rows.append(
                {
                    "seed": seed,
                    "model": model,
                    "overall_accuracy": summ["test_overall"]["accuracy"],
                    "steady_state_accuracy": summ["test_steady"]["accuracy"],
                    "new_building_accuracy": summ["new_building_overall"]["accuracy"],
                    "new_building_steady_state_accuracy": summ["new_building_steady"]["accuracy"],
                    "lead_time_mean_s": float(measured.mean()) if len(measured) else float("nan"),
                    "lead_time_mean_all_s": float(found.mean()) if len(found) else float("nan"),
                    "n_lead_measured": int((kinds == "measured").sum()),
                    "n_lead_clipped": int((kinds == "clipped").sum()),
                    "n_lead_negative": int((kinds == "negative").sum()),
                    "missed_transitions": int(lead_tab["missed"].sum()),
                    "spurious_switches": int(spurious),
                    "n_transitions": int(len(lead_tab)),
                }
            )
            if i == 0:
                preds[model], leads[model], summaries[model] = pred, lead_tab, summ
        if on_seed is not None:
            on_seed(seed)
    per_seed = pd.DataFrame(rows)
    pred_table = frames.loc[eval_rows, [TRIAL, ROLE, SUBJECT, FRAME, TIME, MANUAL, MANUAL_TRANSITION, MODE]].copy()
    for model in MODELS:
        pred_table[f"pred_{model}"] = preds[model][eval_rows]
        filt = np.empty(eval_rows.sum(), dtype=object)
        for _, part in pred_table.groupby(TRIAL, sort=False):
            loc = pred_table.index.get_indexer(part.index)
            filt[loc] = majority_filter(part[f"pred_{model}"].to_numpy(), p.filter_frames)
        pred_table[f"filtered_{model}"] = filt
    agree = frames.loc[train, MODE].astype(str).to_numpy() == frames.loc[train, MANUAL].to_numpy()
    return ArmResults(
        classes=classes,
        architecture=arch,
        weights=weights,
        roles=dict(sorted({str(s): str(r) for s, r in frames.groupby(SUBJECT)[ROLE].first().items()}.items())),
        per_seed=per_seed,
        predictions=pred_table.reset_index(drop=True),
        lead_tables=leads,
        summaries=summaries,
        stats=compare_arms(per_seed, alpha=p.alpha),
        frames=frames,
        n_train_frames=int(train.sum()),
        label_agreement=float(agree.mean()),
    )


def example_rows(
    predictions: pd.DataFrame, classes: Sequence[str], n_per_class: int, *, model: str = "pretrained"
) -> pd.DataFrame:
    """Evenly spaced steady-state frames of the test subject per actual class (for the example-frames figure)."""
    test = predictions[(predictions[ROLE] == "test") & ~predictions[MANUAL_TRANSITION].astype(bool)]
    picks = []
    for cls in classes:
        part = test[test[MANUAL] == cls]
        if len(part):
            picks.append(part.iloc[np.linspace(0, len(part) - 1, min(n_per_class, len(part))).round().astype(int)])
    out = pd.concat(picks) if picks else test.iloc[:0]
    return out.assign(predicted=out[f"pred_{model}"])


#: The family of :func:`compare_arms` and its unit of analysis.
COMPARISON_FAMILY = "pretrained_vs_random_init"
COMPARISON_UNIT = "seeds (paired, same frames)"
COMPARED_MEASURES = ("overall_accuracy", "steady_state_accuracy", "new_building_accuracy", "lead_time_mean_s")


def compare_arms(per_seed: pd.DataFrame, *, alpha: float = 0.05) -> dict[str, dict]:
    """Paired t-tests (pretrained - random_init, paired by seed) on accuracy and lead time, via :mod:`analysis.stats`.

    The four tests (:data:`COMPARED_MEASURES`) are one Holm family (:data:`COMPARISON_FAMILY`): each
    keeps its raw ``p`` and gains ``p_holm``, ``significant_holm`` (``p_holm < alpha``), ``family`` and
    ``family_size``; ``unit`` is :data:`COMPARISON_UNIT` (both arms are scored on the same frames of the
    same seeds). ``lead_time_mean_s`` is the per-seed mean of the *measured* leads; when a seed of either
    arm has none the test is skipped. A skipped test is ``{"test", "skipped": reason, "n", "unit"}`` and
    does not count towards the family.
    """
    from ..stats import adjust_family, paired_ttest

    out = {}
    wide = per_seed.pivot(index="seed", columns="model")
    for measure in COMPARED_MEASURES:
        a, b = wide[measure]["pretrained"].to_numpy(float), wide[measure]["random_init"].to_numpy(float)
        ok = np.isfinite(a) & np.isfinite(b)
        base = {"test": "paired t-test", "unit": COMPARISON_UNIT}
        if measure == "lead_time_mean_s" and not ok.all():
            none = [int(s) for s in wide.index[~ok]]
            out[measure] = {**base, "skipped": f"seed(s) {none} have no measured lead in an arm", "n": int(ok.sum())}
            continue
        try:
            out[measure] = {**paired_ttest(a[ok], b[ok], alpha=alpha), "unit": COMPARISON_UNIT}
        except ValueError as err:
            out[measure] = {**base, "skipped": str(err), "n": int(ok.sum())}
    return adjust_family(out, family=COMPARISON_FAMILY, alpha=alpha)
