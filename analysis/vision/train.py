"""The linear head on frozen features: the ``frozen_features`` arm of Chapter 6, and the shared class weights.

The first step of section 6.2.4's transfer protocol: the ImageNet backbone is
frozen and only the head (one linear layer from the pooled features to the
mode classes) is trained, on features computed once and cached
(:func:`analysis.vision.study.train_and_evaluate`). The end-to-end arms (every
layer trained, pretrained or from scratch) are in :mod:`analysis.vision.endtoend`.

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

from collections.abc import Callable

import numpy as np
import torch
from torch import nn

__all__ = ["LinearHead", "class_weights", "fit_head", "predict_head"]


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
    on_epoch: Callable[[int, LinearHead], None] | None = None,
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
    on_epoch
        Called after every epoch with the epoch (from 1) and the head (in evaluation mode; training resumes
        after the call): the validation curve.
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
    for epoch in range(1, epochs + 1):
        head.train()
        for idx in torch.randperm(x.shape[0], generator=gen).split(batch_size):
            idx = idx.to(dev)
            opt.zero_grad()
            loss_fn(head(x[idx]), y[idx]).backward()
            opt.step()
        if on_epoch is not None:
            on_epoch(epoch, head.eval())
    return head.eval()


@torch.no_grad()
def predict_head(head: LinearHead, features: np.ndarray) -> np.ndarray:
    """Class index per row of ``features``."""
    dev = next(head.parameters()).device
    x = torch.as_tensor(np.asarray(features, np.float32)).to(dev)
    return head.eval()(x).argmax(dim=1).cpu().numpy()
