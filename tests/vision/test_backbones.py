"""Backbones: EfficientNet-Lite0 ImageNet weights from the installed wheel, seeded random initialisation."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from analysis.vision.backbones import (
    build_backbone,
    efficientnet_lite0_weights_path,
    extract_features,
    preprocess,
    resolve_architecture,
)


def test_wheel_weights_load_into_efficientnet_lite0():
    path = efficientnet_lite0_weights_path()
    assert path.is_file() and path.stat().st_size > 10_000_000  # ~18 MB of ImageNet weights, not a stub
    state = torch.load(path, map_location="cpu", weights_only=True)
    bb = build_backbone("efficientnet_lite0", pretrained=True, seed=0)
    own = bb.module.net.state_dict()
    # every weight of the file is loaded (strict) except the ImageNet classifier, dropped from the feature network
    assert set(own) == set(state) - {"_fc.weight", "_fc.bias"}
    for key in ("_conv_stem.weight", "_blocks.15.._project_conv.weight".replace("..", "."), "_conv_head.weight"):
        assert torch.equal(own[key], state[key]), key
    assert "ImageNet" in bb.weights and path.name in bb.weights and bb.pretrained


def test_random_initialisation_is_seeded_and_differs_from_imagenet():
    a = build_backbone("efficientnet_lite0", pretrained=False, seed=3).module.net.state_dict()
    b = build_backbone("efficientnet_lite0", pretrained=False, seed=3).module.net.state_dict()
    c = build_backbone("efficientnet_lite0", pretrained=False, seed=4).module.net.state_dict()
    pre = build_backbone("efficientnet_lite0", pretrained=True, seed=3).module.net.state_dict()
    key = "_conv_stem.weight"
    assert torch.equal(a[key], b[key]) and not torch.equal(a[key], c[key]) and not torch.equal(a[key], pre[key])


def test_pretrained_resnet_requires_a_file_and_auto_picks_the_offline_network():
    with pytest.raises(ValueError, match="resnet18_weights"):
        build_backbone("resnet18", pretrained=True, seed=0)
    assert resolve_architecture("auto", None) == "efficientnet_lite0"
    assert resolve_architecture("auto", "w.pth") == "resnet18"
    with pytest.raises(ValueError):
        resolve_architecture("vgg16", None)


def test_features_are_deterministic_and_batch_independent():
    bb = build_backbone("efficientnet_lite0", pretrained=True, seed=0)
    rng = np.random.default_rng(0)
    frames = rng.integers(0, 255, (3, 24, 32, 3), dtype=np.uint8)
    f1 = extract_features(bb, frames, image_size=32, batch_size=3)
    f2 = extract_features(bb, iter(list(frames)), image_size=32, batch_size=2, total=3)
    assert f1.shape == (3, 1280) and f1.dtype == np.float32
    np.testing.assert_allclose(f1, f2, rtol=1e-4, atol=1e-5)


def test_preprocess_normalises_with_imagenet_statistics():
    x = preprocess(np.full((1, 30, 40, 3), 255, np.uint8), 16)
    np.testing.assert_allclose(
        x[0, :, 0, 0].numpy(), [(1 - 0.485) / 0.229, (1 - 0.456) / 0.224, (1 - 0.406) / 0.225], rtol=1e-5
    )
    with pytest.raises(ValueError, match="RGB"):
        preprocess(np.zeros((2, 8, 8), np.uint8), 8)
