"""Per-frame LSTM prediction with a ring buffer and no per-frame allocation of large objects.

:class:`FramePredictor` keeps the last ``L`` frames of the model's input channels, already
normalised with the artefact's *training* scalers, in a buffer of ``2 L`` rows: every frame is
written twice (rows ``i`` and ``i + L``), so the newest window is always the contiguous slice
``buf[i + 1 : i + 1 + L]``. A prediction runs the trained LSTM on that slice and de-normalises
the outputs in place. For one window at a time, torch's per-call overhead is several times the
arithmetic, so the per-frame path uses :class:`WindowLSTM`, the same network (the artefact's
weights, float32) evaluated with numpy into pre-allocated buffers; it equals the torch network to
float32 rounding (tested), and batches (:meth:`FramePredictor.predict_windows`) use torch itself.

Examples
--------
>>> import numpy as np, torch
>>> from analysis.coordination.model import CoordinationLSTM, INPUT_SETS, TARGET_CHANNELS
>>> art = tiny_artifact(seed=0)
>>> p = FramePredictor(art)
>>> frame = np.zeros((22, 3))
>>> [p.push(frame) for _ in range(art.window - 1)] and p.ready
False
>>> p.push(frame); p.ready
True
>>> out = p.predict()
>>> out.shape, bool(np.allclose(out, p.predict_windows(np.zeros((1, art.window, 22, 3)))[0], atol=1e-4))
((2,), True)
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import torch
from scipy.special import expit

from ..coordination.model import INPUT_SETS, TARGET_CHANNELS, CoordinationLSTM, MinMaxScaler, ModelArtifact
from ..io.constants import JOINTS, PLANES

Channel = tuple[str, str]


def channel_indices(channels: Sequence[Channel]) -> np.ndarray:
    """Flat indices of (joint, plane) channels in a ``JOINTS x PLANES`` frame (row-major).

    Examples
    --------
    >>> channel_indices([("jL5S1", "Frontal"), ("jRightKnee", "Sagittal")]).tolist()
    [0, 47]
    """
    try:
        return np.asarray([JOINTS.index(j) * len(PLANES) + PLANES.index(p) for j, p in channels], dtype=np.intp)
    except ValueError as exc:
        raise ValueError(
            f"unknown channel in {list(channels)}: joints from analysis.io.JOINTS, planes {PLANES}"
        ) from exc


class WindowLSTM:
    """A trained :class:`~analysis.coordination.model.CoordinationLSTM` evaluated on one window with numpy.

    Same equations as ``torch.nn.LSTM`` (gates in torch's order input, forget, cell, output; zero
    initial state; biases ``b_ih + b_hh``) followed by the linear head on the last step. Every
    intermediate array is allocated once; a call allocates nothing but numpy's scalar bookkeeping.

    Examples
    --------
    >>> import numpy as np, torch
    >>> from analysis.coordination.model import CoordinationLSTM
    >>> _ = torch.manual_seed(0)
    >>> net = CoordinationLSTM(6, hidden_size=8, num_layers=2).eval()
    >>> x = np.random.default_rng(0).random((5, 6), dtype=np.float32)
    >>> with torch.inference_mode():
    ...     ref = net(torch.from_numpy(x)[None]).numpy()[0]
    >>> bool(np.allclose(WindowLSTM(net)(x), ref, atol=1e-6))
    True
    """

    def __init__(self, net: CoordinationLSTM) -> None:
        sd = {k: v.detach().cpu().numpy().astype(np.float32) for k, v in net.state_dict().items()}
        self.hidden_size = h = int(net.hidden_size)
        self.layers = [
            (
                np.ascontiguousarray(sd[f"lstm.weight_ih_l{k}"].T),
                np.ascontiguousarray(sd[f"lstm.weight_hh_l{k}"].T),
                sd[f"lstm.bias_ih_l{k}"] + sd[f"lstm.bias_hh_l{k}"],
            )
            for k in range(int(net.num_layers))
        ]
        self.head_w = np.ascontiguousarray(sd["head.weight"].T)
        self.head_b = sd["head.bias"]
        self._gates = np.empty(4 * h, np.float32)
        self._gi, self._gf, self._gg, self._go = (self._gates[k * h : (k + 1) * h] for k in range(4))
        self._h = np.empty(h, np.float32)
        self._c = np.empty(h, np.float32)
        self._tmp = np.empty(h, np.float32)
        self._out = np.empty(len(self.head_b), np.float32)
        self._window = -1

    def __call__(self, x: np.ndarray) -> np.ndarray:
        """Outputs (``n_outputs``, float32, reused by the next call) for one window ``x`` (L x n_inputs, float32)."""
        n = x.shape[0]
        if n != self._window:
            self._window = n
            self._proj = np.empty((n, 4 * self.hidden_size), np.float32)
            self._seq = np.empty((n, self.hidden_size), np.float32)
        g, h, c, tmp = self._gates, self._h, self._c, self._tmp
        inp = x
        for w_ih, w_hh, b in self.layers:
            np.dot(inp, w_ih, out=self._proj)  # the input projection of every step at once
            self._proj += b
            h.fill(0.0)
            c.fill(0.0)
            for t in range(n):
                np.dot(h, w_hh, out=g)
                g += self._proj[t]
                expit(self._gi, out=self._gi)
                expit(self._gf, out=self._gf)
                np.tanh(self._gg, out=self._gg)
                expit(self._go, out=self._go)
                c *= self._gf
                np.multiply(self._gi, self._gg, out=tmp)
                c += tmp
                np.tanh(c, out=tmp)
                np.multiply(self._go, tmp, out=h)
                self._seq[t] = h
            inp = self._seq
        np.dot(h, self.head_w, out=self._out)
        self._out += self.head_b
        return self._out


class FramePredictor:
    """Ring buffer, normalisation, LSTM and de-normalisation for one frame at a time.

    Parameters
    ----------
    artifact
        A trained :class:`analysis.coordination.model.ModelArtifact`.
    """

    def __init__(self, artifact: ModelArtifact) -> None:
        self.artifact = artifact
        self.net = artifact.build_model()
        self.window = int(artifact.window)
        self.input_index = channel_indices(artifact.input_channels)
        self.target_index = channel_indices(artifact.target_channels)
        n_in = len(self.input_index)
        self._lo = artifact.input_scaler.minimum.astype(np.float64)
        self._inv_span = (1.0 / artifact.input_scaler.span).astype(np.float32)
        self._out_lo = artifact.target_scaler.minimum.astype(np.float64)
        self._out_span = artifact.target_scaler.span.astype(np.float64)
        self._buf = np.zeros((2 * self.window, n_in), dtype=np.float32)
        self._lstm = WindowLSTM(self.net)
        self._row = np.empty(n_in, dtype=np.float32)
        self._row64 = np.empty(n_in, dtype=np.float64)
        self._out = np.empty(len(self.target_index), dtype=np.float64)
        self._pos = -1
        self.n_frames = 0

    @property
    def ready(self) -> bool:
        """Whether ``L`` frames have been pushed since the last :meth:`reset`."""
        return self.n_frames >= self.window

    def reset(self) -> None:
        """Forget the buffered frames."""
        self._pos = -1
        self.n_frames = 0

    def inputs_of(self, frame_deg: np.ndarray) -> np.ndarray:
        """The model's input channels of a ``22 x 3`` frame (a view when possible)."""
        return np.asarray(frame_deg).reshape(-1)[self.input_index]

    def push(self, frame_deg: np.ndarray) -> None:
        """Normalise a frame's input channels and append them to the ring buffer."""
        flat = np.asarray(frame_deg, dtype=np.float64).reshape(-1)
        np.take(flat, self.input_index, out=self._row64)
        np.subtract(self._row64, self._lo, out=self._row, casting="same_kind")
        self._row *= self._inv_span
        self._pos = (self._pos + 1) % self.window
        self._buf[self._pos] = self._row
        self._buf[self._pos + self.window] = self._row
        self.n_frames += 1

    def predict(self) -> np.ndarray:
        """De-normalised prediction (degrees, ``target_channels`` order) from the newest window.

        The returned array is reused by the next call: copy it to keep it.
        """
        if not self.ready:
            raise RuntimeError(f"need {self.window} frames before predicting, have {self.n_frames}")
        start = self._pos + 1
        y = self._lstm(self._buf[start : start + self.window])
        np.multiply(y, self._out_span, out=self._out)
        self._out += self._out_lo
        return self._out

    def predict_windows(self, windows_deg: np.ndarray, batch_size: int = 4096) -> np.ndarray:
        """Offline reference: predictions for a batch of raw windows (n x L x 22 x 3 degrees) -> n x targets."""
        w = np.asarray(windows_deg, dtype=np.float64)
        x = w.reshape(w.shape[0], w.shape[1], -1)[:, :, self.input_index]
        x = ((x - self.artifact.input_scaler.minimum) / self.artifact.input_scaler.span).astype(np.float32)
        outs = []
        with torch.inference_mode():
            for i in range(0, len(x), batch_size):
                outs.append(self.net(torch.from_numpy(x[i : i + batch_size])).numpy().astype(np.float64))
        y = np.concatenate(outs) if outs else np.empty((0, len(self.target_index)))
        return y * self._out_span + self._out_lo


def offline_predictions(artifact: ModelArtifact, frames_deg: np.ndarray, batch_size: int = 4096) -> np.ndarray:
    """Batch predictions for every frame of a trial (frames x 22 x 3); the first ``L - 1`` rows are NaN.

    Frame ``t``'s prediction uses frames ``t - L + 1 .. t``, exactly what the live predictor
    computes when frame ``t`` arrives.
    """
    pred = FramePredictor(artifact)
    frames = np.asarray(frames_deg, dtype=np.float64)
    n, L = len(frames), pred.window
    out = np.full((n, len(pred.target_index)), np.nan)
    if n < L:
        return out
    flat = frames.reshape(n, -1)[:, pred.input_index]
    x = ((flat - artifact.input_scaler.minimum) / artifact.input_scaler.span).astype(np.float32)
    win = np.lib.stride_tricks.sliding_window_view(x, L, axis=0).transpose(0, 2, 1)
    res = []
    with torch.inference_mode():
        for i in range(0, len(win), batch_size):
            res.append(pred.net(torch.from_numpy(np.ascontiguousarray(win[i : i + batch_size]))).numpy())
    y = np.concatenate(res).astype(np.float64)
    out[L - 1 :] = y * pred._out_span + pred._out_lo
    return out


def tiny_artifact(
    *,
    seed: int = 0,
    window: int = 10,
    hidden_size: int = 8,
    num_layers: int = 1,
    input_set: str = "lower_limb",
    input_range_deg: tuple[float, float] = (-60.0, 60.0),
    target_range_deg: tuple[tuple[float, float], ...] = ((0.0, 70.0), (-20.0, 20.0)),
) -> ModelArtifact:
    """A small untrained (seeded, random-weight) artefact, for tests, doctests and benchmarks.

    Examples
    --------
    >>> a = tiny_artifact(seed=1)
    >>> a.window, a.config["n_inputs"], a.data_source
    (10, 18, 'synthetic cohort')
    """
    torch.manual_seed(seed)
    channels = INPUT_SETS[input_set]
    net = CoordinationLSTM(
        n_inputs=len(channels), hidden_size=hidden_size, num_layers=num_layers, n_outputs=len(TARGET_CHANNELS)
    )
    n = len(channels)
    return ModelArtifact(
        state_dict={k: v.detach().clone() for k, v in net.state_dict().items()},
        config=net.config(),
        input_channels=channels,
        target_channels=TARGET_CHANNELS,
        window=window,
        sampling_rate_hz=60.0,
        input_scaler=MinMaxScaler(np.full(n, input_range_deg[0]), np.full(n, input_range_deg[1])),
        target_scaler=MinMaxScaler(
            np.array([r[0] for r in target_range_deg]), np.array([r[1] for r in target_range_deg])
        ),
        data_source="synthetic cohort",
        meta={"note": "random weights (tests)"},
    )
