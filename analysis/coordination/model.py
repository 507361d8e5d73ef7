"""The Coordinated Movement network, its normalisation scalers and the saved model artefact.

This module is the contract between training (Chapter 4, :mod:`analysis.coordination`)
and the real-time controller (Chapter 7, :mod:`analysis.realtime`): a trained model is
saved as one file holding the weights, the network's configuration, the ordered input
and target channels, the window length, the training scalers and the data source, and
:func:`load_artifact` rebuilds exactly the network that was trained.

Inputs are min-max normalised to 0..1. During training each trial is normalised with its
own minimum and maximum (section 4.2.6); a new subject's extremes are unknown a priori,
so predictions are de-normalised, and live inputs normalised, with the *average* of the
training trials' per-trial minima and maxima (:meth:`MinMaxScaler.from_trials`).

Examples
--------
>>> import numpy as np, torch
>>> net = CoordinationLSTM(n_inputs=18, hidden_size=8, num_layers=2, n_outputs=2)
>>> net(torch.zeros(4, 10, 18)).shape
torch.Size([4, 2])
>>> s = MinMaxScaler.from_trials([np.array([[0.0, 10.0], [2.0, 30.0]]), np.array([[2.0, 20.0], [4.0, 40.0]])])
>>> s.minimum.tolist(), s.maximum.tolist()
([1.0, 15.0], [3.0, 35.0])
>>> s.inverse_transform(s.transform(np.array([[2.0, 25.0]]))).tolist()
[[2.0, 25.0]]
"""

from __future__ import annotations

import io
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import torch
from torch import nn

from ..atomic import atomic_path
from ..io.constants import JOINTS, PLANES

Channel = tuple[str, str]

#: The predicted channels, in the network's output order: right knee and right ankle, sagittal.
TARGET_CHANNELS: tuple[Channel, ...] = (("jRightKnee", "Sagittal"), ("jRightAnkle", "Sagittal"))

#: Joints of the lower-limb input set (section 4.2.7): right hip and ball of foot, the whole left leg.
LOWER_LIMB_JOINTS: tuple[str, ...] = (
    "jRightHip",
    "jRightBallFoot",
    "jLeftHip",
    "jLeftKnee",
    "jLeftAnkle",
    "jLeftBallFoot",
)


def _channels(joints: Iterable[str]) -> tuple[Channel, ...]:
    return tuple((j, p) for j in joints for p in PLANES)


#: Input sets: name -> ordered (joint, plane) channels. ``full_body`` is the 20 joints other than the
#: right knee and ankle (60 features); ``lower_limb`` 6 joints (18 features); ``full_body_no_knee``
#: the same as full body (the right knee is a target, so never an input); ``full_body_with_knee`` adds
#: the measured right knee (all 3 planes) for the ipsilateral-knee ablation, where only the ankle is
#: the target.
INPUT_SETS: dict[str, tuple[Channel, ...]] = {
    "full_body": _channels(j for j in JOINTS if j not in ("jRightKnee", "jRightAnkle")),
    "lower_limb": _channels(LOWER_LIMB_JOINTS),
    "full_body_with_knee": _channels(j for j in JOINTS if j != "jRightAnkle"),
}


@dataclass(frozen=True)
class MinMaxScaler:
    """Per-channel min-max scaling to 0..1 (``minimum``/``maximum`` are 1-D arrays of equal length)."""

    minimum: np.ndarray
    maximum: np.ndarray

    def __post_init__(self) -> None:
        lo = np.asarray(self.minimum, dtype=np.float64)
        hi = np.asarray(self.maximum, dtype=np.float64)
        if lo.shape != hi.shape or lo.ndim != 1:
            raise ValueError(f"minimum and maximum must be 1-D arrays of one length, got {lo.shape} and {hi.shape}")
        object.__setattr__(self, "minimum", lo)
        object.__setattr__(self, "maximum", hi)

    @property
    def span(self) -> np.ndarray:
        """``maximum - minimum``, with constant channels given a span of 1 (no division by zero)."""
        s = self.maximum - self.minimum
        return np.where(s > 1e-9, s, 1.0)

    @classmethod
    def fit(cls, x: np.ndarray) -> MinMaxScaler:
        """Scaler of one trial (``x``: frames x channels; NaN ignored)."""
        x = np.asarray(x, dtype=np.float64)
        return cls(np.nanmin(x, axis=0), np.nanmax(x, axis=0))

    @classmethod
    def from_trials(cls, trials: Sequence[np.ndarray]) -> MinMaxScaler:
        """The average of the per-trial minima and maxima of ``trials`` (the training trials only)."""
        if not trials:
            raise ValueError("no trials to fit a scaler on")
        fitted = [cls.fit(t) for t in trials]
        return cls(np.mean([f.minimum for f in fitted], axis=0), np.mean([f.maximum for f in fitted], axis=0))

    def transform(self, x: np.ndarray) -> np.ndarray:
        return (np.asarray(x, dtype=np.float64) - self.minimum) / self.span

    def inverse_transform(self, x: np.ndarray) -> np.ndarray:
        return np.asarray(x, dtype=np.float64) * self.span + self.minimum

    def to_dict(self) -> dict[str, list[float]]:
        return {"minimum": self.minimum.tolist(), "maximum": self.maximum.tolist()}

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> MinMaxScaler:
        return cls(np.asarray(d["minimum"], dtype=np.float64), np.asarray(d["maximum"], dtype=np.float64))


class CoordinationLSTM(nn.Module):
    """Stacked LSTM with a linear head: a window (batch, L, n_inputs) -> the targets at its last frame.

    Parameters
    ----------
    n_inputs
        Number of input channels (60 full body, 18 lower limb).
    hidden_size, num_layers
        LSTM size (dissertation optimum: 64 units, 2 layers).
    n_outputs
        Number of predicted channels (2: right knee and ankle, sagittal).
    """

    def __init__(self, n_inputs: int, hidden_size: int = 64, num_layers: int = 2, n_outputs: int = 2) -> None:
        super().__init__()
        self.n_inputs = n_inputs
        self.hidden_size = hidden_size
        self.num_layers = num_layers
        self.n_outputs = n_outputs
        self.lstm = nn.LSTM(n_inputs, hidden_size, num_layers=num_layers, batch_first=True)
        self.head = nn.Linear(hidden_size, n_outputs)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        out, _ = self.lstm(x)
        return self.head(out[:, -1, :])

    def config(self) -> dict[str, int]:
        return {
            "n_inputs": self.n_inputs,
            "hidden_size": self.hidden_size,
            "num_layers": self.num_layers,
            "n_outputs": self.n_outputs,
        }


@dataclass
class ModelArtifact:
    """Everything needed to run a trained coordination model on new frames.

    Attributes
    ----------
    state_dict
        Network weights (CPU tensors).
    config
        :meth:`CoordinationLSTM.config` of the trained network.
    input_channels, target_channels
        Ordered (joint, plane) channels of the input features and of the outputs.
    window
        Sequence length L (frames).
    sampling_rate_hz
        Frame rate of the training data.
    input_scaler, target_scaler
        Training-set scalers (:meth:`MinMaxScaler.from_trials`).
    data_source
        Which data trained it (one of :data:`analysis.io.constants.DATA_SOURCES`).
    meta
        Free-form provenance: training parameters, subjects, seed, validation RMSE, ...
    """

    state_dict: dict[str, torch.Tensor]
    config: dict[str, int]
    input_channels: tuple[Channel, ...]
    target_channels: tuple[Channel, ...]
    window: int
    sampling_rate_hz: float
    input_scaler: MinMaxScaler
    target_scaler: MinMaxScaler
    data_source: str
    meta: dict[str, Any] = field(default_factory=dict)

    def build_model(self) -> CoordinationLSTM:
        """The trained network, on the CPU, in inference mode (``eval()``, no gradients)."""
        net = CoordinationLSTM(**self.config)
        net.load_state_dict(self.state_dict)
        net.eval()
        for p in net.parameters():
            p.requires_grad_(False)
        return net

    def save(self, path: str | Path) -> Path:
        """Write the artefact atomically (torch's zip format, weights only plus plain Python data)."""
        payload = {
            "format": "coordination-model/1",
            "state_dict": {k: v.detach().cpu() for k, v in self.state_dict.items()},
            "config": dict(self.config),
            "input_channels": [list(c) for c in self.input_channels],
            "target_channels": [list(c) for c in self.target_channels],
            "window": int(self.window),
            "sampling_rate_hz": float(self.sampling_rate_hz),
            "input_scaler": self.input_scaler.to_dict(),
            "target_scaler": self.target_scaler.to_dict(),
            "data_source": self.data_source,
            "meta": self.meta,
        }
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        buf = io.BytesIO()
        torch.save(payload, buf)
        with atomic_path(path) as tmp:
            tmp.write_bytes(buf.getvalue())
        return path


def load_artifact(path: str | Path) -> ModelArtifact:
    """Read a model saved by :meth:`ModelArtifact.save` (``weights_only`` loading: no code runs)."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no coordination model here (train it with the Chapter 4 stage)")
    payload = torch.load(path, map_location="cpu", weights_only=True)
    if not isinstance(payload, dict) or payload.get("format") != "coordination-model/1":
        raise ValueError(f"{path}: not a coordination model file (expected format 'coordination-model/1')")
    return ModelArtifact(
        state_dict=payload["state_dict"],
        config={k: int(v) for k, v in payload["config"].items()},
        input_channels=tuple((j, p) for j, p in payload["input_channels"]),
        target_channels=tuple((j, p) for j, p in payload["target_channels"]),
        window=int(payload["window"]),
        sampling_rate_hz=float(payload["sampling_rate_hz"]),
        input_scaler=MinMaxScaler.from_dict(payload["input_scaler"]),
        target_scaler=MinMaxScaler.from_dict(payload["target_scaler"]),
        data_source=str(payload["data_source"]),
        meta=dict(payload["meta"]),
    )
