"""ResNet-18's state_dict follows torchvision's resnet18 layout, so the official ImageNet file loads."""

from __future__ import annotations

import pytest
import torch

from analysis.vision.resnet import ResNet18, load_resnet18_weights


def torchvision_resnet18_layout() -> dict[str, tuple[int, ...]]:
    """torchvision.models.resnet18().state_dict() names and shapes, written out from its definition."""

    def bn(prefix, c):
        return {
            f"{prefix}.weight": (c,),
            f"{prefix}.bias": (c,),
            f"{prefix}.running_mean": (c,),
            f"{prefix}.running_var": (c,),
            f"{prefix}.num_batches_tracked": (),
        }

    layout = {"conv1.weight": (64, 3, 7, 7), **bn("bn1", 64)}
    cin = 64
    for stage, c in enumerate((64, 128, 256, 512), start=1):
        for block in (0, 1):
            p = f"layer{stage}.{block}"
            layout[f"{p}.conv1.weight"] = (c, cin if block == 0 else c, 3, 3)
            layout.update(bn(f"{p}.bn1", c))
            layout[f"{p}.conv2.weight"] = (c, c, 3, 3)
            layout.update(bn(f"{p}.bn2", c))
            if block == 0 and stage > 1:
                layout[f"{p}.downsample.0.weight"] = (c, cin, 1, 1)
                layout.update(bn(f"{p}.downsample.1", c))
        cin = c
    layout["fc.weight"], layout["fc.bias"] = (1000, 512), (1000,)
    return layout


def test_state_dict_keys_and_shapes_match_torchvision():
    own = {k: tuple(v.shape) for k, v in ResNet18().state_dict().items()}
    expected = torchvision_resnet18_layout()
    assert list(own) == list(expected)  # same names in the same order
    assert own == expected
    assert len(own) == 122


def test_a_torchvision_file_loads_except_the_imagenet_head(tmp_path):
    torch.manual_seed(1)
    source = ResNet18()
    with torch.no_grad():
        source.bn1.running_mean.uniform_()
    path = tmp_path / "resnet18-f37072fd.pth"
    torch.save(source.state_dict(), path)
    target = ResNet18(num_classes=3)
    fc_before = target.fc.weight.clone()
    load_resnet18_weights(target, path)
    for k, v in source.state_dict().items():
        if not k.startswith("fc."):
            assert torch.equal(target.state_dict()[k], v), k
    assert torch.equal(target.fc.weight, fc_before) and target.fc.out_features == 3


def test_wrong_files_are_refused_with_the_file_and_key_named(tmp_path):
    state = ResNet18().state_dict()
    bad = {k.replace("layer1.0.", "layer1.0.block."): v for k, v in state.items()}
    torch.save(bad, tmp_path / "bad.pth")
    with pytest.raises(ValueError, match=r"bad\.pth.*missing keys \['layer1\.0\.bn1"):
        load_resnet18_weights(ResNet18(), tmp_path / "bad.pth")
    state["layer2.0.conv1.weight"] = torch.zeros(128, 64, 5, 5)
    with pytest.raises(ValueError, match="layer2.0.conv1.weight"):
        load_resnet18_weights(ResNet18(), state)
    with pytest.raises(FileNotFoundError, match="resnet18_weights"):
        load_resnet18_weights(ResNet18(), tmp_path / "absent.pth")
