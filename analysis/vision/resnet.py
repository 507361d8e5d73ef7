"""ResNet-18 in plain torch, with the ``state_dict`` layout of torchvision's ``resnet18``.

torchvision is not a dependency of the study, but the official ImageNet weights
(``resnet18-f37072fd.pth``, from ``torchvision.models.ResNet18_Weights.IMAGENET1K_V1``)
are a torchvision ``state_dict``. :class:`ResNet18` names every parameter and
buffer exactly as torchvision does (``conv1``, ``bn1``, ``layer1.0.conv1`` ...
``layer4.1.downsample.1``, ``fc``), so such a file loads with
:func:`load_resnet18_weights` when the user supplies it (``vision.resnet18_weights``
in ``params.yaml``). Nothing is downloaded.

The architecture is He et al. (2016), "Deep residual learning for image
recognition" (CVPR), 18-layer variant: a 7x7/2 stem convolution, 3x3/2 max
pooling, four stages of two basic blocks (64, 128, 256, 512 channels; stages 2-4
start with stride 2 and a 1x1 projection shortcut), global average pooling and
a fully connected layer; batch normalisation after every convolution.

Examples
--------
>>> import torch
>>> net = ResNet18(num_classes=3)
>>> net(torch.zeros(2, 3, 64, 64)).shape
torch.Size([2, 3])
>>> net.features(torch.zeros(2, 3, 64, 64)).shape
torch.Size([2, 512])
>>> sum(p.numel() for p in ResNet18().parameters())  # torchvision's resnet18: 11,689,512
11689512
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path

import torch
from torch import nn

__all__ = ["FEATURE_DIM", "BasicBlock", "ResNet18", "load_resnet18_weights"]

#: Width of the pooled feature vector (the input of ``fc``).
FEATURE_DIM = 512


class BasicBlock(nn.Module):
    """Two 3x3 convolutions with a residual connection (torchvision's ``BasicBlock`` names)."""

    expansion = 1

    def __init__(self, in_channels: int, channels: int, stride: int = 1):
        super().__init__()
        self.conv1 = nn.Conv2d(in_channels, channels, 3, stride=stride, padding=1, bias=False)
        self.bn1 = nn.BatchNorm2d(channels)
        self.relu = nn.ReLU(inplace=True)
        self.conv2 = nn.Conv2d(channels, channels, 3, stride=1, padding=1, bias=False)
        self.bn2 = nn.BatchNorm2d(channels)
        self.downsample: nn.Module | None = None
        if stride != 1 or in_channels != channels:
            self.downsample = nn.Sequential(
                nn.Conv2d(in_channels, channels, 1, stride=stride, bias=False), nn.BatchNorm2d(channels)
            )

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        identity = x if self.downsample is None else self.downsample(x)
        out = self.relu(self.bn1(self.conv1(x)))
        out = self.bn2(self.conv2(out))
        return self.relu(out + identity)


class ResNet18(nn.Module):
    """ResNet-18 whose ``state_dict`` keys and shapes equal torchvision's ``resnet18``.

    Parameters
    ----------
    num_classes
        Outputs of ``fc`` (1000 for the ImageNet weights; the study replaces the
        head with one of as many outputs as mode labels).

    Notes
    -----
    Initialisation follows torchvision (Kaiming-normal convolutions in
    ``fan_out`` mode, unit batch-norm weights, zero biases; ``fc`` keeps torch's
    default), so the random-initialisation baseline is the same network a
    torchvision user would train from scratch.
    """

    def __init__(self, num_classes: int = 1000):
        super().__init__()
        self.conv1 = nn.Conv2d(3, 64, 7, stride=2, padding=3, bias=False)
        self.bn1 = nn.BatchNorm2d(64)
        self.relu = nn.ReLU(inplace=True)
        self.maxpool = nn.MaxPool2d(3, stride=2, padding=1)
        self.layer1 = self._stage(64, 64, 1)
        self.layer2 = self._stage(64, 128, 2)
        self.layer3 = self._stage(128, 256, 2)
        self.layer4 = self._stage(256, 512, 2)
        self.avgpool = nn.AdaptiveAvgPool2d((1, 1))
        self.fc = nn.Linear(FEATURE_DIM, num_classes)
        for m in self.modules():
            if isinstance(m, nn.Conv2d):
                nn.init.kaiming_normal_(m.weight, mode="fan_out", nonlinearity="relu")
            elif isinstance(m, nn.BatchNorm2d):
                nn.init.ones_(m.weight)
                nn.init.zeros_(m.bias)

    @staticmethod
    def _stage(in_channels: int, channels: int, stride: int) -> nn.Sequential:
        return nn.Sequential(BasicBlock(in_channels, channels, stride), BasicBlock(channels, channels, 1))

    def features(self, x: torch.Tensor) -> torch.Tensor:
        """Pooled 512-d features (everything but ``fc``)."""
        x = self.maxpool(self.relu(self.bn1(self.conv1(x))))
        x = self.layer4(self.layer3(self.layer2(self.layer1(x))))
        return torch.flatten(self.avgpool(x), 1)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.fc(self.features(x))


def load_resnet18_weights(model: ResNet18, source: str | os.PathLike | Mapping[str, torch.Tensor]) -> ResNet18:
    """Load a torchvision ``resnet18`` ``state_dict`` (file or mapping) into ``model``, except ``fc``.

    The ImageNet head (1000 classes) is not loaded when ``model.fc`` has another
    size; every other tensor must be present with torchvision's name and shape.

    Parameters
    ----------
    model
        The network to fill (its ``fc`` is kept when the sizes differ).
    source
        Path of a ``.pth`` file holding a ``state_dict`` (loaded with
        ``weights_only=True``), or the mapping itself.

    Returns
    -------
    ResNet18
        ``model``, for chaining.

    Raises
    ------
    ValueError
        A key is missing or unexpected, or a shape differs; the message names
        the file and the first offending keys.

    Examples
    --------
    >>> a, b = ResNet18(), ResNet18(num_classes=3)
    >>> _ = load_resnet18_weights(b, a.state_dict())
    >>> bool((a.layer4[1].conv2.weight == b.layer4[1].conv2.weight).all())
    True
    """
    where = os.fspath(source) if isinstance(source, str | os.PathLike) else "<state_dict>"
    if isinstance(source, str | os.PathLike):
        path = Path(source)
        if not path.is_file():
            raise FileNotFoundError(f"{path}: ResNet-18 weight file not found (vision.resnet18_weights)")
        state = torch.load(path, map_location="cpu", weights_only=True)
    else:
        state = dict(source)
    if isinstance(state, Mapping) and "state_dict" in state and isinstance(state["state_dict"], Mapping):
        state = state["state_dict"]
    own = model.state_dict()
    state = {k.removeprefix("module."): v for k, v in state.items()}
    skip_fc = tuple(state.get("fc.weight", torch.empty(0)).shape) != tuple(own["fc.weight"].shape)
    wanted = {k for k in own if not (skip_fc and k.startswith("fc."))}
    given = {k for k in state if not (skip_fc and k.startswith("fc."))}
    missing, unexpected = sorted(wanted - given), sorted(given - wanted)
    if missing or unexpected:
        raise ValueError(
            f"{where}: not a torchvision resnet18 state_dict: missing keys {missing[:5]}, unexpected keys {unexpected[:5]}"
        )
    bad = [k for k in wanted if tuple(state[k].shape) != tuple(own[k].shape)]
    if bad:
        k = sorted(bad)[0]
        raise ValueError(f"{where}: key {k!r}: expected shape {tuple(own[k].shape)}, found {tuple(state[k].shape)}")
    model.load_state_dict({k: state[k] for k in wanted}, strict=False)
    return model
