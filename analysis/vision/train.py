"""Training the terrain classifier: a linear head on frozen features, then optional fine-tuning.

Transfer protocol of section 6.2.4: the backbone is frozen and only the head
(one linear layer from the pooled features to the mode classes) is trained, on
features computed once and cached (:mod:`analysis.vision.features`); then,
optionally, the whole network is unfrozen and trained further at a low
learning rate (:func:`fine_tune`). The random-initialisation baseline goes
through the same steps from a randomly initialised backbone.

Training is seeded (``torch.manual_seed``; minibatch order from a seeded
``torch.Generator``) and, on the CPU, deterministic.

Examples
--------
>>> rng = np.random.default_rng(0)
>>> x = np.r_[rng.normal(0, 1, (40, 8)), rng.normal(3, 1, (40, 8))].astype(np.float32)
>>> y = np.r_[np.zeros(40, int), np.ones(40, int)]
>>> head = fit_head(x, y, n_classes=2, epochs=30, learning_rate=0.05, batch_size=16, seed=0)
>>> float((predict_head(head, x) == y).mean())
1.0
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import torch
from torch import nn
from tqdm.auto import tqdm

from .backbones import Backbone, preprocess

__all__ = ["LinearHead", "TerrainClassifier", "class_weights", "fine_tune", "fit_head", "predict_head"]


def _device(device: str | torch.device | None) -> torch.device:
    return torch.device(device or ("cuda" if torch.cuda.is_available() else "cpu"))


class LinearHead(nn.Module):
    """Feature standardisation (training statistics, fixed) followed by one linear layer."""

    def __init__(self, mean: torch.Tensor, std: torch.Tensor, n_classes: int):
        super().__init__()
        self.register_buffer("mean", mean.clone().float())
        self.register_buffer("std", std.clone().float())
        self.fc = nn.Linear(mean.numel(), n_classes)

    def forward(self, features: torch.Tensor) -> torch.Tensor:
        return self.fc((features - self.mean) / self.std)


def class_weights(labels: np.ndarray, n_classes: int) -> torch.Tensor:
    """Inverse-frequency weights (mean 1 over the frames), so the 80 % flat ground does not dominate.

    Examples
    --------
    >>> [round(w, 3) for w in class_weights(np.array([0, 0, 0, 1]), 2).tolist()]
    [0.667, 2.0]
    """
    counts = np.bincount(labels, minlength=n_classes).astype(np.float64)
    w = np.where(counts > 0, counts.sum() / (n_classes * np.maximum(counts, 1)), 0.0)
    return torch.tensor(w, dtype=torch.float32)


def fit_head(
    features: np.ndarray,
    labels: np.ndarray,
    *,
    n_classes: int,
    epochs: int,
    learning_rate: float,
    batch_size: int,
    seed: int,
    weight_decay: float = 0.0,
    balance_classes: bool = True,
    device: str | torch.device | None = None,
) -> LinearHead:
    """Train a :class:`LinearHead` with Adam and cross-entropy on frozen features.

    Parameters
    ----------
    features
        ``(N, D)`` training features.
    labels
        ``(N,)`` class indices in ``0..n_classes-1``.
    n_classes, epochs, learning_rate, batch_size, weight_decay
        Head size and optimiser settings.
    seed
        Seeds the head's initialisation and the minibatch order.
    balance_classes
        Weight the loss by inverse class frequency (:func:`class_weights`).
    """
    dev = _device(device)
    x = torch.as_tensor(np.asarray(features, np.float32))
    y = torch.as_tensor(np.asarray(labels, np.int64))
    if x.ndim != 2 or y.shape != (x.shape[0],) or x.shape[0] == 0:
        raise ValueError(
            f"features (N, D) and labels (N,) with N > 0 are required, got {tuple(x.shape)} and {tuple(y.shape)}"
        )
    if int(y.min()) < 0 or int(y.max()) >= n_classes:
        raise ValueError(f"labels must lie in 0..{n_classes - 1}")
    torch.manual_seed(seed)
    std = x.std(dim=0)
    head = LinearHead(x.mean(dim=0), torch.where(std > 1e-6, std, torch.ones_like(std)), n_classes).to(dev)
    weight = class_weights(y.numpy(), n_classes).to(dev) if balance_classes else None
    loss_fn = nn.CrossEntropyLoss(weight=weight)
    opt = torch.optim.Adam(head.parameters(), lr=learning_rate, weight_decay=weight_decay)
    gen = torch.Generator().manual_seed(seed)
    x, y = x.to(dev), y.to(dev)
    head.train()
    for _ in range(epochs):
        for idx in torch.randperm(x.shape[0], generator=gen).split(batch_size):
            idx = idx.to(dev)
            opt.zero_grad()
            loss_fn(head(x[idx]), y[idx]).backward()
            opt.step()
    return head.eval()


@torch.no_grad()
def predict_head(head: LinearHead, features: np.ndarray) -> np.ndarray:
    """Class index per row of ``features``."""
    dev = next(head.parameters()).device
    x = torch.as_tensor(np.asarray(features, np.float32)).to(dev)
    return head.eval()(x).argmax(dim=1).cpu().numpy()


class TerrainClassifier(nn.Module):
    """Backbone features -> :class:`LinearHead`: the whole network that fine-tuning trains."""

    def __init__(self, backbone: Backbone, head: LinearHead):
        super().__init__()
        self.backbone = backbone.module
        self.head = head

    def forward(self, images: torch.Tensor) -> torch.Tensor:
        return self.head(self.backbone(images))


def fine_tune(
    backbone: Backbone,
    head: LinearHead,
    frames: np.ndarray,
    labels: np.ndarray,
    *,
    image_size: int,
    epochs: int,
    learning_rate: float,
    batch_size: int,
    seed: int,
    weight_decay: float = 0.0,
    balance_classes: bool = True,
    device: str | torch.device | None = None,
    progress: bool = False,
) -> TerrainClassifier:
    """Unfreeze the backbone and train backbone and head together (SGD with momentum 0.9, low learning rate).

    Parameters
    ----------
    frames
        ``(N, H, W, 3)`` uint8 training frames (resized and normalised per batch).
    labels
        ``(N,)`` class indices.
    epochs, learning_rate, batch_size, weight_decay, seed, balance_classes
        As in :func:`fit_head`.
    """
    dev = _device(device)
    model = TerrainClassifier(backbone, head).to(dev)
    y = torch.as_tensor(np.asarray(labels, np.int64))
    n_classes = head.fc.out_features
    weight = class_weights(y.numpy(), n_classes).to(dev) if balance_classes else None
    loss_fn = nn.CrossEntropyLoss(weight=weight)
    opt = torch.optim.SGD(model.parameters(), lr=learning_rate, momentum=0.9, weight_decay=weight_decay)
    torch.manual_seed(seed)
    gen = torch.Generator().manual_seed(seed)
    model.train()
    steps = epochs * ((len(frames) + batch_size - 1) // batch_size)
    with tqdm(total=steps, disable=not progress, desc="fine-tune", unit="batch") as bar:
        for _ in range(epochs):
            for idx in torch.randperm(len(frames), generator=gen).split(batch_size):
                if idx.numel() < 2:  # batch norm needs two samples
                    continue
                ii = idx.numpy()
                opt.zero_grad()
                loss_fn(model(preprocess(frames[ii], image_size).to(dev)), y[idx].to(dev)).backward()
                opt.step()
                bar.update(1)
    return model.eval()


@torch.no_grad()
def predict_images(
    model: TerrainClassifier, frames: np.ndarray, *, image_size: int, batch_size: int = 64
) -> np.ndarray:
    """Class index per frame of an ``(N, H, W, 3)`` uint8 array."""
    dev = next(model.parameters()).device
    out: Sequence[np.ndarray] = [
        model.eval()(preprocess(frames[i : i + batch_size], image_size).to(dev)).argmax(dim=1).cpu().numpy()
        for i in range(0, len(frames), batch_size)
    ]
    return np.concatenate(out) if out else np.zeros(0, np.int64)
