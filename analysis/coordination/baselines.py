"""Baselines of the dissertation's earlier comparison: multivariate linear regression and a fully connected network.

Both see exactly the LSTM's inputs (the same windows, normalisation and targets) with
the window flattened to one vector. The linear model is the least-squares solution
(with a tiny ridge term for conditioning); the fully connected network is trained with
the LSTM's procedure (:func:`~analysis.coordination.training.fit_network`).

Examples
--------
>>> import torch
>>> FlatMLP(n_inputs=3, window=4, hidden=(8,), n_outputs=2)(torch.zeros(5, 4, 3)).shape
torch.Size([5, 2])
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import pandas as pd
import torch
from torch import nn

from .model import TARGET_CHANNELS, Channel, ModelArtifact
from .training import _rate_hz, fit_network, prepare_windows


class FlatMLP(nn.Module):
    """Fully connected network on the flattened window: (batch, L, C) -> (batch, n_outputs)."""

    def __init__(self, n_inputs: int, window: int, hidden: Sequence[int] = (64, 64), n_outputs: int = 2) -> None:
        super().__init__()
        layers: list[nn.Module] = [nn.Flatten()]
        width = n_inputs * window
        for h in hidden:
            layers += [nn.Linear(width, h), nn.ReLU()]
            width = h
        layers.append(nn.Linear(width, n_outputs))
        self.net = nn.Sequential(*layers)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.net(x)


def _artifact(
    net: nn.Module, fitted, window: int, train_trials, data_source: str, kind: str, extra: dict[str, Any]
) -> ModelArtifact:
    return ModelArtifact(
        state_dict={k: v.detach().cpu() for k, v in net.state_dict().items()},
        config={},
        input_channels=fitted.input_channels if fitted else extra.pop("input_channels"),
        target_channels=fitted.target_channels if fitted else extra.pop("target_channels"),
        window=window,
        sampling_rate_hz=_rate_hz(train_trials[0]),
        input_scaler=fitted.input_scaler if fitted else extra.pop("input_scaler"),
        target_scaler=fitted.target_scaler if fitted else extra.pop("target_scaler"),
        data_source=data_source,
        meta={"kind": kind, **(fitted.info if fitted else {}), **extra},
    )


def fit_linear(
    train_trials: Sequence[pd.DataFrame],
    *,
    input_channels: Sequence[Channel],
    target_channels: Sequence[Channel] = TARGET_CHANNELS,
    window: int = 10,
    train_stride: int = 1,
    ridge: float = 1e-6,
    data_source: str = "synthetic cohort",
) -> tuple[ModelArtifact, nn.Module]:
    """Multivariate linear regression on flattened windows (normal equations, ridge ``ridge`` x trace scale).

    Returns the artefact (channels, scalers, window; ``build_model`` does not apply) and the network to predict with.
    """
    train, _, in_scaler, out_scaler = prepare_windows(
        train_trials,
        [],
        input_channels=input_channels,
        target_channels=target_channels,
        window=window,
        train_stride=train_stride,
    )
    d = train.n_inputs * window
    xtx = torch.zeros((d + 1, d + 1), dtype=torch.float64)
    xty = torch.zeros((d + 1, train.y.shape[1]), dtype=torch.float64)
    for lo in range(0, len(train), 20_000):
        xb, yb = train.batch(torch.arange(lo, min(lo + 20_000, len(train))))
        a = torch.cat([xb.reshape(len(xb), -1).double(), torch.ones((len(xb), 1), dtype=torch.float64)], dim=1)
        xtx += a.T @ a
        xty += a.T @ yb.double()
    reg = ridge * float(torch.diagonal(xtx).mean()) * torch.eye(d + 1, dtype=torch.float64)
    w = torch.linalg.solve(xtx + reg, xty)
    lin = nn.Linear(d, train.y.shape[1])
    with torch.no_grad():
        lin.weight.copy_(w[:d].T.float())
        lin.bias.copy_(w[d].float())
    net = nn.Sequential(nn.Flatten(), lin).eval()
    art = _artifact(
        net,
        None,
        window,
        train_trials,
        data_source,
        "linear",
        {
            "input_channels": tuple(tuple(c) for c in input_channels),
            "target_channels": tuple(tuple(c) for c in target_channels),
            "input_scaler": in_scaler,
            "target_scaler": out_scaler,
            "n_train_windows": len(train),
        },
    )
    return art, net


def fit_mlp(
    train_trials: Sequence[pd.DataFrame],
    val_trials: Sequence[pd.DataFrame],
    *,
    input_channels: Sequence[Channel],
    target_channels: Sequence[Channel] = TARGET_CHANNELS,
    window: int = 10,
    hidden: Sequence[int] = (64, 64),
    data_source: str = "synthetic cohort",
    **training: Any,
) -> tuple[ModelArtifact, nn.Module]:
    """The fully connected baseline, trained like the LSTM (``training``: :func:`fit_network` keywords)."""
    training = {k: v for k, v in training.items() if k not in ("hidden_size", "num_layers")}
    net, fitted = fit_network(
        lambda n_in, n_out: FlatMLP(n_in, window, hidden, n_out),
        train_trials,
        val_trials,
        input_channels=input_channels,
        target_channels=target_channels,
        window=window,
        **training,
    )
    return _artifact(net, fitted, window, train_trials, data_source, "mlp", {"hidden": list(hidden)}), net
