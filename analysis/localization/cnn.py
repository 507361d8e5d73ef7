"""Time-history region classifier: a small 1D CNN over the last ``window`` position estimates.

Each timestep's input is the ``(window, 3)`` history of the estimate's
``(X, Y, Z)`` ending at that timestep (earlier samples repeated at the start of
a trial), standardised with the training windows' per-axis mean and SD. The
network is ``n`` blocks of Conv1d (``same`` padding) + ReLU, then a dense
hidden layer with dropout and a linear layer over the region classes. Training:
Adam with cross-entropy, mini-batches, fixed epochs, everything seeded
(``torch.manual_seed``, deterministic algorithms, a seeded batch order).

The target is the true region at the window's last timestep, or ``horizon_s``
later for the anticipatory classifier (:func:`region_targets`).

Examples
--------
>>> xyz = np.column_stack([np.arange(6.0), np.zeros(6), np.zeros(6)])
>>> make_windows(xyz, 3)[1].tolist()
[[0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [1.0, 0.0, 0.0]]
"""

from __future__ import annotations

from collections.abc import Sequence
from contextlib import contextmanager

import numpy as np

__all__ = ["RegionCNN", "TimeHistoryClassifier", "make_windows", "region_targets"]


def make_windows(xyz: np.ndarray, window: int) -> np.ndarray:
    """``(n, window, 3)`` histories ending at every timestep (the first sample repeated before the start).

    Parameters
    ----------
    xyz
        ``(n, d)`` samples in time order.
    window
        Timesteps per history.

    Returns
    -------
    numpy.ndarray
        ``float32`` array ``(n, window, d)``; row ``i`` holds samples ``i - window + 1 .. i``.
    """
    xyz = np.asarray(xyz, dtype=np.float32)
    if xyz.ndim != 2 or window < 1:
        raise ValueError(f"xyz must be (n, d) and window >= 1, got {xyz.shape} and {window}")
    padded = np.concatenate([np.repeat(xyz[:1], window - 1, axis=0), xyz], axis=0)
    idx = np.arange(xyz.shape[0])[:, None] + np.arange(window)[None, :]
    return padded[idx]


def region_targets(times_s, truth_times_s, truth_labels, horizon_s: float = 0.0) -> np.ndarray:
    """The true label at ``times_s + horizon_s``: the last truth sample at or before it (the last one past the end).

    Examples
    --------
    >>> region_targets([0.0, 0.5], [0.0, 0.4, 0.8], ["W", "SA", "P"], horizon_s=0.4).tolist()
    ['SA', 'P']
    """
    tt = np.asarray(truth_times_s, dtype=float)
    lab = np.asarray(truth_labels)
    k = np.searchsorted(tt, np.asarray(times_s, dtype=float) + horizon_s + 1e-9, side="right") - 1
    return lab[np.clip(k, 0, tt.size - 1)]


def _torch():
    import torch

    return torch


@contextmanager
def _threads(n: int | None):
    """Run with ``n`` torch CPU threads, then restore the process's setting (``None``: unchanged)."""
    torch = _torch()
    previous = torch.get_num_threads()
    if n:
        torch.set_num_threads(int(n))
    try:
        yield
    finally:
        torch.set_num_threads(previous)


class RegionCNN:
    """Factory of the network (kept free of a torch import at module import time)."""

    @staticmethod
    def build(
        n_inputs: int,
        window: int,
        n_classes: int,
        channels: Sequence[int],
        kernel_size: int,
        hidden_size: int,
        dropout: float,
    ):
        """The ``torch.nn.Sequential`` network; input ``(batch, n_inputs, window)``, output class logits."""
        nn = _torch().nn
        layers: list = []
        c_in = n_inputs
        for c in channels:
            layers += [nn.Conv1d(c_in, c, kernel_size, padding="same"), nn.ReLU()]
            c_in = c
        layers += [
            nn.Flatten(),
            nn.Linear(c_in * window, hidden_size),
            nn.ReLU(),
            nn.Dropout(dropout),
            nn.Linear(hidden_size, n_classes),
        ]
        return nn.Sequential(*layers)


class TimeHistoryClassifier:
    """1D CNN region classifier (tpcp style: ``__init__`` stores parameters, :meth:`fit` returns self).

    Parameters
    ----------
    classes
        Region labels, in output order.
    window
        Timesteps of history (20 at 60 Hz ~ 320 ms).
    channels, kernel_size, hidden_size, dropout
        Architecture.
    epochs, batch_size, learning_rate, weight_decay
        Training.
    seed
        Seed of initialisation, dropout and batch order.
    device
        ``"cpu"``, ``"cuda"`` or ``None`` (CUDA when available).
    n_threads
        CPU threads of torch while fitting and predicting (``None``: torch's setting); restored afterwards.
        One thread is much faster for these tiny batches on a busy 2-core machine.

    Attributes
    ----------
    network_
        The trained network.
    mean_, scale_
        Training-window standardisation per input axis.
    loss_history_
        Mean training loss per epoch.
    """

    def __init__(
        self,
        classes: Sequence[str],
        *,
        window: int = 20,
        channels: Sequence[int] = (32, 32),
        kernel_size: int = 5,
        hidden_size: int = 64,
        dropout: float = 0.1,
        epochs: int = 20,
        batch_size: int = 256,
        learning_rate: float = 1e-3,
        weight_decay: float = 0.0,
        seed: int = 0,
        device: str | None = None,
        n_threads: int | None = None,
    ):
        self.classes = classes
        self.window = window
        self.channels = channels
        self.kernel_size = kernel_size
        self.hidden_size = hidden_size
        self.dropout = dropout
        self.epochs = epochs
        self.batch_size = batch_size
        self.learning_rate = learning_rate
        self.weight_decay = weight_decay
        self.seed = seed
        self.device = device
        self.n_threads = n_threads

    def _device(self):
        torch = _torch()
        return torch.device(self.device or ("cuda" if torch.cuda.is_available() else "cpu"))

    def _encode(self, labels) -> np.ndarray:
        lookup = {c: i for i, c in enumerate(self.classes)}
        lab = np.asarray(labels).astype(str)
        unknown = sorted(set(np.unique(lab)) - set(lookup))
        if unknown:
            raise ValueError(f"labels {unknown} are not among the classes {tuple(self.classes)}")
        return np.vectorize(lookup.__getitem__, otypes=[np.int64])(lab) if lab.size else np.zeros(0, np.int64)

    def fit(self, windows: np.ndarray, labels) -> TimeHistoryClassifier:
        """Train on ``(n, window, 3)`` windows and their region labels."""
        torch = _torch()
        windows = np.asarray(windows, dtype=np.float32)
        if windows.ndim != 3 or windows.shape[1] != self.window:
            raise ValueError(f"windows must be (n, {self.window}, d), got {windows.shape}")
        y = self._encode(labels)
        if y.size != windows.shape[0] or y.size == 0:
            raise ValueError(f"need one label per window (got {y.size} labels, {windows.shape[0]} windows)")
        with _threads(self.n_threads):
            return self._fit(torch, windows, y)

    def _fit(self, torch, windows: np.ndarray, y: np.ndarray) -> TimeHistoryClassifier:
        torch.manual_seed(self.seed)
        torch.use_deterministic_algorithms(True, warn_only=True)
        dev = self._device()
        flat = windows.reshape(-1, windows.shape[2])
        self.mean_ = flat.mean(axis=0)
        self.scale_ = np.maximum(flat.std(axis=0), 1e-6)
        x = torch.from_numpy(((windows - self.mean_) / self.scale_).transpose(0, 2, 1).copy()).to(dev)
        yt = torch.from_numpy(y).to(dev)
        net = RegionCNN.build(
            windows.shape[2],
            self.window,
            len(self.classes),
            self.channels,
            self.kernel_size,
            self.hidden_size,
            self.dropout,
        ).to(dev)
        opt = torch.optim.Adam(net.parameters(), lr=self.learning_rate, weight_decay=self.weight_decay)
        loss_fn = torch.nn.CrossEntropyLoss()
        rng = np.random.default_rng(self.seed)
        history = []
        net.train()
        for _ in range(self.epochs):
            order = torch.from_numpy(rng.permutation(y.size)).to(dev)
            total = 0.0
            for start in range(0, y.size, self.batch_size):
                b = order[start : start + self.batch_size]
                opt.zero_grad()
                loss = loss_fn(net(x[b]), yt[b])
                loss.backward()
                opt.step()
                total += float(loss.detach()) * b.numel()
            history.append(total / y.size)
        net.eval()
        self.network_ = net
        self.loss_history_ = history
        return self

    def predict_proba(self, windows: np.ndarray) -> np.ndarray:
        """Class probabilities ``(n, n_classes)``."""
        torch = _torch()
        if not hasattr(self, "network_"):
            raise RuntimeError("call fit() first")
        windows = np.asarray(windows, dtype=np.float32)
        dev = self._device()
        x = torch.from_numpy(((windows - self.mean_) / self.scale_).transpose(0, 2, 1).copy())
        out = []
        with torch.no_grad(), _threads(self.n_threads):
            for start in range(0, x.shape[0], 8192):
                out.append(torch.softmax(self.network_(x[start : start + 8192].to(dev)), dim=1).cpu().numpy())
        return np.concatenate(out) if out else np.zeros((0, len(self.classes)), dtype=np.float32)

    def predict(self, windows: np.ndarray) -> np.ndarray:
        """Region labels of the windows."""
        return np.asarray(self.classes)[np.argmax(self.predict_proba(windows), axis=1)]
