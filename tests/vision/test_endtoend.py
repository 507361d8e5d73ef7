"""The end-to-end arms: every layer trained, the random arm never touches a weight file, the stopping rule, caches."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
import torch

from analysis import params
from analysis.vision import arms, backbones
from analysis.vision.arms import ArmData, train_arm
from analysis.vision.endtoend import curve_converged, to_network_input, train_end_to_end
from analysis.vision.frames import TRIAL, cached_frames, frame_cache_key

SIZE = 32


def _params(**over):
    base = {
        "image_size": SIZE,
        "max_epochs": 2,
        "min_epochs": 1,
        "frames_per_epoch": 24,
        "train_batch_size": 8,
        "weight_decay": 0.0,  # with decay every weight would move even without a gradient
        "pretrained_learning_rate": 1e-3,
        "scratch_learning_rate": 1e-3,
        "num_threads": 1,
        "batch_size": 16,
    }
    return params.validate_section("vision", {**base, **over}, profile="smoke")


@pytest.fixture(scope="module")
def tiny_data() -> ArmData:
    """Three colours, 12 frames each: 24 train, 6 validation, 6 evaluation rows."""
    rng = np.random.default_rng(1)
    colours = np.array([[120, 120, 120], [200, 40, 40], [40, 40, 200]], float)
    labels = np.repeat(np.arange(3), 12)
    images = np.clip(colours[labels][:, None, None, :] + rng.normal(0, 20, (36, SIZE, SIZE, 3)), 0, 255).astype(
        np.uint8
    )
    rows = np.arange(36)
    train, val, ev = rows % 6 < 4, rows % 6 == 4, rows % 6 == 5
    return ArmData(
        images=images,
        train_rows=rows[train],
        train_labels=labels[train],
        val_rows=rows[val],
        val_labels=labels[val],
        eval_rows=rows[ev],
        n_classes=3,
    )


def _recording_backbones(monkeypatch):
    """Patch ``arms.build_backbone`` to keep each built backbone and a copy of its initial weights."""
    built = []
    real = arms.build_backbone

    def spy(*a, **kw):
        bb = real(*a, **kw)
        built.append((bb, {k: v.detach().clone() for k, v in bb.module.named_parameters()}))
        return bb

    monkeypatch.setattr(arms, "build_backbone", spy)
    return built


@pytest.mark.parametrize("arm", ["pretrained", "random_init"])
def test_both_end_to_end_arms_update_every_layer(arm, tiny_data, monkeypatch):
    built = _recording_backbones(monkeypatch)
    fit = train_arm(arm, tiny_data, _params(), seed=3, arch="efficientnet_lite0")
    ((bb, initial),) = built
    unchanged = [k for k, v in bb.module.named_parameters() if torch.equal(v.detach(), initial[k])]
    assert not unchanged, f"{arm}: parameters never updated: {unchanged[:5]}"
    assert len(initial) > 100  # every conv, batch-norm and the stem: the whole body, not a head
    assert fit.eval_pred.shape == (len(tiny_data.eval_rows),) and len(fit.curve) >= 1
    assert bb.pretrained is (arm == "pretrained")


def _forbid_weight_files(monkeypatch):
    def refuse(*a, **kw):
        raise AssertionError("a weight file was opened")

    monkeypatch.setattr(backbones.torch, "load", refuse)
    monkeypatch.setattr(backbones, "efficientnet_lite0_weights_path", refuse)
    monkeypatch.setattr(backbones, "load_resnet18_weights", refuse)


def test_the_random_arm_never_loads_pretrained_weights(tiny_data, monkeypatch):
    _forbid_weight_files(monkeypatch)
    built = _recording_backbones(monkeypatch)
    fit = train_arm("random_init", tiny_data, _params(), seed=3, arch="efficientnet_lite0")
    assert "random initialisation (seed 3)" in fit.weights and "ImageNet" not in fit.weights
    ((bb, _),) = built
    assert not bb.pretrained
    # the guard is real: the pretrained arm, which must read the wheel's file, is stopped by it
    with pytest.raises(AssertionError, match="weight file was opened"):
        train_arm("pretrained", tiny_data, _params(), seed=3, arch="efficientnet_lite0")


def test_paired_arms_see_the_same_frames_in_the_same_order(tiny_data, monkeypatch):
    seen = {}
    real = arms.train_end_to_end

    def spy(backbone, *a, **kw):
        batches = []

        def record(images, **k):
            batches.append(np.asarray(images).copy())
            return to_network_input(images, **k)

        monkeypatch.setattr("analysis.vision.endtoend.to_network_input", record)
        out = real(backbone, *a, **kw)
        seen[backbone.pretrained] = batches
        return out

    monkeypatch.setattr(arms, "train_end_to_end", spy)
    for arm in ("pretrained", "random_init"):
        train_arm(arm, tiny_data, _params(augment=False), seed=5, arch="efficientnet_lite0")
    assert len(seen[True]) == len(seen[False]) > 0
    for a, b in zip(seen[True], seen[False], strict=True):
        np.testing.assert_array_equal(a, b)


def test_training_stops_on_the_convergence_rule_and_keeps_the_best_epoch(tiny_data):
    bb = backbones.build_backbone("efficientnet_lite0", pretrained=True, seed=0)
    torch.set_num_threads(1)
    fit = train_end_to_end(
        bb,
        tiny_data.take(tiny_data.train_rows),
        tiny_data.train_labels,
        tiny_data.take(tiny_data.val_rows),
        tiny_data.val_labels,
        n_classes=3,
        learning_rate=1e-3,
        seed=0,
        max_epochs=12,
        min_epochs=5,
        batch_size=8,
    )
    scores = [c["val_balanced_accuracy"] for c in fit.curve]
    assert 5 <= len(fit.curve) <= 12 and fit.best_epoch == 1 + int(np.argmax(scores))
    if len(fit.curve) < 12:  # it stopped early: then, and only then, the rule held
        assert curve_converged(fit.curve) and not curve_converged(fit.curve[:-1])
    with pytest.raises(ValueError, match="validation frames"):
        train_end_to_end(
            bb,
            tiny_data.take(tiny_data.train_rows),
            tiny_data.train_labels,
            tiny_data.images[:0],
            [],
            n_classes=3,
            learning_rate=1e-3,
            seed=0,
            max_epochs=1,
        )


def test_convergence_rule_needs_a_tail_and_counts_absolute_gains():
    flat = [{"epoch": e, "val_balanced_accuracy": 0.9} for e in range(1, 16)]
    assert curve_converged(flat) is True
    assert curve_converged(flat[:4]) is None  # a tail of fewer than three evaluations
    rising = [{"epoch": e, "val_balanced_accuracy": 0.5 + 0.02 * e} for e in range(1, 16)]
    assert curve_converged(rising) is False
    perfect = [{"epoch": e, "val_balanced_accuracy": 1.0} for e in range(1, 16)]
    assert curve_converged(perfect) is True


def test_frame_cache_is_keyed_by_content_and_never_served_stale(mini_cohort, tmp_path):
    from analysis.vision.study import build_frame_table, resolve_roles

    frames, folders = build_frame_table(
        mini_cohort["index"],
        mini_cohort["cycles"],
        interim_root=mini_cohort["interim_root"],
        video_root=mini_cohort["video_root"],
        roles=resolve_roles(mini_cohort["index"]["subject"]),
        rate_hz=5.0,
        transition_window_s=2.0,
    )
    part = frames.head(30)
    first = cached_frames(part, folders, image_size=SIZE, rate_hz=5.0, cache_dir=tmp_path)
    direct = cached_frames(part, folders, image_size=SIZE, rate_hz=5.0)
    np.testing.assert_array_equal(first, direct)
    (cached,) = tmp_path.glob("*.npy")
    assert cached.name == f"{SIZE}px_{frame_cache_key(part, folders, image_size=SIZE, rate_hz=5.0)}.npy"
    # another selection, another size: other keys, other files
    other = frame_cache_key(frames.head(31), folders, image_size=SIZE, rate_hz=5.0)
    assert other != frame_cache_key(part, folders, image_size=SIZE, rate_hz=5.0)
    assert frame_cache_key(part, folders, image_size=48, rate_hz=5.0) != other
    shuffled = pd.concat([part.iloc[1:], part.iloc[:1]])
    assert frame_cache_key(shuffled, folders, image_size=SIZE, rate_hz=5.0) != other
    # a changed recording changes the key (the cache is never served for other video bytes)
    import shutil

    key = part[TRIAL].iloc[0]
    changed = dict(folders)
    changed[key] = tmp_path / "changed"
    shutil.copytree(folders[key], changed[key])
    with open(changed[key] / "world.mp4", "ab") as fh:
        fh.write(b"\0")
    assert frame_cache_key(part, changed, image_size=SIZE, rate_hz=5.0) != frame_cache_key(
        part, folders, image_size=SIZE, rate_hz=5.0
    )


def test_the_sweep_scores_the_validation_subject_only_and_picks_the_best_rate(tiny_data, monkeypatch):
    from analysis.vision import sweep

    seen = []
    real = arms.predict_frames

    def spy(model, images, **kw):
        seen.append(len(images))
        return real(model, images, **kw)

    monkeypatch.setattr(arms, "predict_frames", spy)
    table, curves = sweep.learning_rate_sweep(tiny_data, _params(), "efficientnet_lite0", {"random_init": (1e-3, 1e-2)})
    assert list(table["learning_rate"]) == [1e-3, 1e-2] and set(curves["arm"]) == {"random_init"}
    assert seen == [0, 0]  # the held-out rows are never predicted
    best = table.loc[table["best_val_balanced_accuracy"].idxmax(), "learning_rate"]
    tied = table["best_val_balanced_accuracy"].nunique() == 1
    assert sweep.choose_rates(table)["random_init"] == (1e-3 if tied else best)
    with pytest.raises(ValueError, match="end-to-end arms"):
        sweep.learning_rate_sweep(tiny_data, _params(), "efficientnet_lite0", {"frozen_features": (1e-3,)})
