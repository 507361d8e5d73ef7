"""Rolling windows over kinematics trials, without copying the data L times.

A training sample is a window of ``L`` consecutive frames of the input channels
ending at frame ``t`` and, as its target, the predicted channels at that same
frame ``t`` (causal: the window never contains a frame after its target).

:func:`sliding_windows` returns a read-only strided *view* of a frames x
channels array; :class:`WindowedTrials` concatenates several (normalised) trials
into one frames x channels tensor and keeps only the *start* index of every
valid window, so a batch is gathered on demand with one fancy index
(``x[start + arange(L)]``) and memory stays at one copy of the frames.

Examples
--------
>>> import numpy as np
>>> x = np.arange(12.0).reshape(6, 2)
>>> w = sliding_windows(x, 3)
>>> w.shape, np.shares_memory(w, x)
((4, 3, 2), True)
>>> w[0, :, 0].tolist(), window_targets(x, 3)[0].tolist()   # window 0 ends at frame 2, its target
([0.0, 2.0, 4.0], [4.0, 5.0])
>>> wt = WindowedTrials([x, x + 100], [x[:, :1], x[:, :1] + 100], window=3)
>>> len(wt), wt.trial_of_window.tolist()
(8, [0, 0, 0, 0, 1, 1, 1, 1])
>>> xb, yb = wt.batch(np.array([4]))
>>> xb[0, :, 0].tolist(), yb[0].tolist()
([100.0, 102.0, 104.0], [104.0])
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pandas as pd
import torch

from .model import Channel


def trial_array(kinematics: pd.DataFrame, channels: Sequence[Channel], *, name: str = "trial") -> np.ndarray:
    """The ``channels`` of a kinematics DataFrame as a float64 frames x channels array.

    Parameters
    ----------
    kinematics
        Index ``time_s``, columns (joint, plane), degrees.
    channels
        Ordered (joint, plane) pairs.
    name
        Names the trial in the error raised when a channel is missing.

    Returns
    -------
    numpy.ndarray
        Shape (frames, len(channels)).

    Examples
    --------
    >>> from analysis.io.constants import kinematics_columns
    >>> kin = pd.DataFrame(np.ones((3, 3)), columns=kinematics_columns(["jRightKnee"]))
    >>> trial_array(kin, [("jRightKnee", "Sagittal")]).shape
    (3, 1)
    >>> trial_array(kin, [("jLeftKnee", "Sagittal")], name="C001/stairs/1")
    Traceback (most recent call last):
    ...
    KeyError: "C001/stairs/1: missing channel(s) [('jLeftKnee', 'Sagittal')]; the trial has 3 channels"
    """
    cols = [tuple(c) for c in channels]
    have = set(map(tuple, kinematics.columns))
    missing = [c for c in cols if c not in have]
    if missing:
        raise KeyError(f"{name}: missing channel(s) {missing[:5]}; the trial has {len(have)} channels")
    return kinematics.loc[:, cols].to_numpy(dtype=np.float64)


def sliding_windows(x: np.ndarray, window: int) -> np.ndarray:
    """Strided read-only view (n - L + 1, L, channels) of the windows of ``x`` (frames x channels)."""
    if window < 1:
        raise ValueError(f"window must be >= 1, got {window}")
    x = np.asarray(x)
    if x.shape[0] < window:
        return np.empty((0, window, *x.shape[1:]), dtype=x.dtype)
    return np.lib.stride_tricks.sliding_window_view(x, window, axis=0).swapaxes(1, 2)


def window_targets(y: np.ndarray, window: int) -> np.ndarray:
    """Targets aligned with :func:`sliding_windows`: the frame at which each window ends."""
    return np.asarray(y)[window - 1 :]


def valid_window_starts(x: np.ndarray, y: np.ndarray, window: int) -> np.ndarray:
    """Starts of the windows whose L input frames and whose target frame are all finite."""
    n = x.shape[0]
    if n < window:
        return np.zeros(0, dtype=np.int64)
    bad = ~np.isfinite(x).all(axis=1)
    csum = np.concatenate([[0], np.cumsum(bad)])
    bad_in_window = csum[window:] - csum[:-window]
    target_ok = np.isfinite(y[window - 1 :]).all(axis=1)
    return np.flatnonzero((bad_in_window == 0) & target_ok).astype(np.int64)


class WindowedTrials:
    """Several trials as one tensor of frames plus the start index of each valid window.

    Parameters
    ----------
    inputs, targets
        Per trial, frames x channels arrays (already normalised); equal frame counts per trial.
    window
        Sequence length L.
    stride
        Keep every ``stride``-th valid window of each trial (1: all).
    device
        Torch device the frame tensors live on.
    """

    def __init__(
        self,
        inputs: Sequence[np.ndarray],
        targets: Sequence[np.ndarray],
        *,
        window: int,
        stride: int = 1,
        device: str | torch.device = "cpu",
    ) -> None:
        if len(inputs) != len(targets):
            raise ValueError(f"{len(inputs)} input trials but {len(targets)} target trials")
        if stride < 1:
            raise ValueError(f"stride must be >= 1, got {stride}")
        self.window = int(window)
        starts, owners, offset = [], [], 0
        for i, (x, y) in enumerate(zip(inputs, targets, strict=True)):
            if x.shape[0] != y.shape[0]:
                raise ValueError(f"trial {i}: {x.shape[0]} input frames but {y.shape[0]} target frames")
            s = valid_window_starts(x, y, self.window)[::stride]
            starts.append(s + offset)
            owners.append(np.full(len(s), i, dtype=np.int64))
            offset += x.shape[0]
        n_in = inputs[0].shape[1] if len(inputs) else 0
        n_out = targets[0].shape[1] if len(targets) else 0
        x_all = np.concatenate(inputs, axis=0) if len(inputs) else np.zeros((0, n_in))
        y_all = np.concatenate(targets, axis=0) if len(targets) else np.zeros((0, n_out))
        # NaN frames are never inside a kept window; zero them so that no NaN reaches a gathered batch.
        # C-contiguous (frames from DataFrames are often column-major): the strided window view below needs it.
        self.x = torch.as_tensor(np.nan_to_num(x_all), dtype=torch.float32, device=device).contiguous()
        self.y = torch.as_tensor(np.nan_to_num(y_all), dtype=torch.float32, device=device)
        self.starts = torch.as_tensor(np.concatenate(starts) if starts else np.zeros(0, np.int64), device=device)
        self.trial_of_window = np.concatenate(owners) if owners else np.zeros(0, np.int64)
        # All windows as one strided view of the frames (no copy): window i is frames i .. i+L-1.
        n_frames, n_ch = self.x.shape
        self._windows = self.x.as_strided((max(n_frames - self.window + 1, 0), self.window, n_ch), (n_ch, n_ch, 1))

    def __len__(self) -> int:
        return int(self.starts.shape[0])

    @property
    def n_inputs(self) -> int:
        return int(self.x.shape[1])

    def batch(self, index: np.ndarray | torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """Windows number ``index`` (of the kept windows): inputs (B, L, C) and targets (B, n_out)."""
        idx = torch.as_tensor(index, device=self.starts.device)
        s = self.starts[idx]
        # one gather of B contiguous (L, C) blocks out of the strided view: as fast as indexing pre-built windows
        return self._windows.index_select(0, s), self.y.index_select(0, s + self.window - 1)
