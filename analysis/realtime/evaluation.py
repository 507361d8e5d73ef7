"""Chapter 7's experiments: replay a trial through the controller and score it.

* :func:`simulate_replay` - in-process replay as fast as possible (deterministic simulated clock).
* :func:`actuated_at_frames` - the 200 Hz actuator trace sampled at the frame times.
* :func:`rmse_deg`, :func:`lag_s` - RMS error and the cross-correlation lag (actuated behind actual > 0).
* :func:`latency_summary` - per-frame compute p50 / p99 / max and deadline misses.
* :func:`covariate_shift_gap`, :func:`with_covariate_shift` - real-time minus HD error of one model.
* :func:`realtime_like_noise` - the noise augmentation of HD training trials (the dissertation's remedy).
* :func:`corrupting` - fault injection for the UDP replay sender.

Examples
--------
>>> import numpy as np
>>> t = np.arange(600) / 60.0
>>> actual = 30 * np.sin(2 * np.pi * t)
>>> late = 30 * np.sin(2 * np.pi * (t - 0.05))
>>> round(lag_s(actual, late, 60.0), 3), round(rmse_deg(actual, actual + 1.0), 6)
(0.05, 1.0)
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
import pandas as pd

from ..coordination.model import ModelArtifact
from .controller import Controller, ControllerConfig, run
from .mxtp import MXTP20_ID
from .sources import FrameSource, ReplaySource, SimClock


def rmse_deg(a: np.ndarray, b: np.ndarray) -> float:
    """RMS difference over the frames where both are finite."""
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    ok = np.isfinite(a) & np.isfinite(b)
    return float(np.sqrt(np.mean((a[ok] - b[ok]) ** 2))) if ok.any() else float("nan")


def lag_s(actual: np.ndarray, delayed: np.ndarray, rate_hz: float, max_lag_s: float = 0.5) -> float:
    """Lag of ``delayed`` behind ``actual`` at the peak of their cross-correlation (parabolic sub-frame peak).

    Both are mean-removed over the frames where both are finite; positive = ``delayed`` is late.
    """
    a, b = np.asarray(actual, dtype=np.float64), np.asarray(delayed, dtype=np.float64)
    ok = np.isfinite(a) & np.isfinite(b)
    a, b = np.where(ok, a - a[ok].mean(), 0.0), np.where(ok, b - b[ok].mean(), 0.0)
    m = int(round(max_lag_s * rate_hz))
    lags = np.arange(-m, m + 1)
    n = len(a)
    cc = np.array([np.dot(a[max(0, -k) : n - max(0, k)], b[max(0, k) : n - max(0, -k)]) for k in lags])
    i = int(np.argmax(cc))
    frac = 0.0
    if 0 < i < len(cc) - 1:
        y0, y1, y2 = cc[i - 1], cc[i], cc[i + 1]
        den = y0 - 2 * y1 + y2
        frac = 0.5 * (y0 - y2) / den if den != 0 else 0.0
    return float((lags[i] + frac) / rate_hz)


def simulate_replay(
    artifact: ModelArtifact,
    frames_deg: np.ndarray,
    *,
    rate_hz: float,
    config: ControllerConfig,
    latency_s: float = 0.0,
    frames_mask: np.ndarray | None = None,
    progress: bool = False,
) -> Controller:
    """Replay ``frames_deg`` through a fresh controller on a simulated clock; returns the finished controller.

    ``frames_mask`` (bool per frame): frames left out (a dropout) where False.
    """
    clock = SimClock()
    ctl = Controller.from_artifact(artifact, config=config)
    src = ReplaySource(frames_deg, rate_hz, clock=clock, latency_s=latency_s)
    if frames_mask is not None:
        src = _MaskedReplay(src, np.asarray(frames_mask, dtype=bool))
    return run(ctl, src, clock=clock, progress=progress)


class _MaskedReplay(FrameSource):
    """A replay source that withholds the frames where ``mask`` is False."""

    def __init__(self, inner: ReplaySource, mask: np.ndarray) -> None:
        self.inner, self.mask = inner, mask
        self.withheld = 0

    def __getattr__(self, name):
        return getattr(self.inner, name)

    def open(self) -> None:
        self.inner.open()

    def close(self) -> None:
        self.inner.close()

    def poll(self):
        frames = self.inner.poll()
        keep = [f for f in frames if self.mask[f.sample]]
        self.withheld += len(frames) - len(keep)
        return keep

    def stats(self):
        return {**self.inner.stats(), "withheld": self.withheld}


def actuated_at_frames(
    controller: Controller, times_s: np.ndarray, joint: str = "knee", column: str = "act"
) -> np.ndarray:
    """The tick log's ``<column>_<joint>_deg`` linearly interpolated at ``times_s`` (controller clock)."""
    ticks = controller.tick_log()
    return np.interp(
        times_s, ticks["time_s"].to_numpy(), ticks[f"{column}_{joint}_deg"].to_numpy(), left=np.nan, right=np.nan
    )


def predictions_by_sample(controller: Controller, n_frames: int, joint: str = "knee") -> np.ndarray:
    """The logged prediction of each frame (NaN where a frame has none)."""
    log = controller.frame_log()
    out = np.full(n_frames, np.nan)
    s = log["sample"].to_numpy()
    ok = (s >= 0) & (s < n_frames)
    out[s[ok]] = log[f"pred_{joint}_deg"].to_numpy()[ok]
    return out


def score_replay(
    controller: Controller,
    actual_deg: np.ndarray,
    rate_hz: float,
    *,
    joint: str = "knee",
    skip_s: float = 1.0,
    max_lag_s: float = 0.5,
) -> dict[str, float]:
    """RMSE of the predicted and actuated joint against ``actual_deg`` (per frame) and the actuated lag.

    The first ``skip_s`` (the window filling and the actuator leaving its start posture) is left out.
    """
    n = len(actual_deg)
    t = np.arange(n) / rate_hz
    pred = predictions_by_sample(controller, n, joint)
    act = actuated_at_frames(controller, t, joint)
    keep = t >= skip_s
    return {
        "rmse_predicted_deg": rmse_deg(actual_deg[keep], pred[keep]),
        "rmse_actuated_deg": rmse_deg(actual_deg[keep], act[keep]),
        "lag_s": lag_s(actual_deg[keep], act[keep], rate_hz, max_lag_s),
        "lag_predicted_s": lag_s(actual_deg[keep], pred[keep], rate_hz, max_lag_s),
    }


#: Metric key of :func:`covariate_shift_gap` per score (``rmse_predicted_deg``, ``rmse_actuated_deg``).
GAP_KEYS: dict[str, str] = {
    "rmse_predicted_deg": "covariate_shift_gap_deg",
    "rmse_actuated_deg": "covariate_shift_gap_actuated_deg",
}


def covariate_shift_gap(scores: Mapping[str, Mapping[str, float]], key: str = "rmse_predicted_deg") -> float:
    """How much larger the error of one model is on the real-time input than on the HD input (degrees).

    ``scores`` maps the input variant (``realtime``, ``hd``) to its scores; the gap is
    ``scores["realtime"][key] - scores["hd"][key]`` (positive: real-time input is worse). The real-time
    variant is the HD data plus live-output artefacts, so its sign is expected; its size is the finding.

    Examples
    --------
    >>> covariate_shift_gap({"realtime": {"rmse_predicted_deg": 17.5}, "hd": {"rmse_predicted_deg": 5.5}})
    12.0
    """
    return float(scores["realtime"][key]) - float(scores["hd"][key])


def with_covariate_shift(scores: Mapping[str, Mapping[str, float]]) -> dict:
    """``scores`` (input variant -> scores) plus :data:`GAP_KEYS` when it holds both ``realtime`` and ``hd``.

    Examples
    --------
    >>> s = {"realtime": {"rmse_predicted_deg": 9.0, "rmse_actuated_deg": 8.0},
    ...      "hd": {"rmse_predicted_deg": 6.0, "rmse_actuated_deg": 7.5}}
    >>> r = with_covariate_shift(s)
    >>> r["covariate_shift_gap_deg"], r["covariate_shift_gap_actuated_deg"], sorted(with_covariate_shift({"hd": {}}))
    (3.0, 0.5, ['hd'])
    """
    out = dict(scores)
    if "realtime" in scores and "hd" in scores:
        for key, name in GAP_KEYS.items():
            out[name] = covariate_shift_gap(scores, key)
    return out


def latency_summary(compute_ms: np.ndarray, frame_period_ms: float) -> dict[str, float]:
    """p50, p99 and max of per-frame compute times (ms) and the misses of the frame deadline.

    Examples
    --------
    >>> latency_summary(np.array([0.1, 0.2, 20.0]), 1000 / 60)["deadline_misses"]
    1
    """
    x = np.asarray(compute_ms, dtype=np.float64)
    x = x[np.isfinite(x)]
    return {
        "p50": float(np.percentile(x, 50)),
        "p99": float(np.percentile(x, 99)),
        "max": float(x.max()),
        "n": int(x.size),
        "deadline_misses": int((x > frame_period_ms).sum()),
    }


def realtime_like_noise(
    trials: Sequence[pd.DataFrame],
    *,
    noise_std_deg: float,
    drift_deg_per_sqrt_min: float,
    latency_frames: int,
    seed: int,
    rate_hz: float = 60.0,
    clean_joints: Sequence[str] = ("jRightKnee", "jRightAnkle"),
) -> list[pd.DataFrame]:
    """Copies of HD trials with live-output-like corruption of the input joints: white noise, slow drift of
    the frontal and transverse planes (a random walk) and a fixed latency. ``clean_joints`` (the
    predicted joints: the training targets) are left exactly as they are.

    Examples
    --------
    >>> from analysis.io.constants import kinematics_columns
    >>> df = pd.DataFrame(np.zeros((100, 3)), columns=kinematics_columns(["jLeftKnee"]))
    >>> out = realtime_like_noise([df], noise_std_deg=1.0, drift_deg_per_sqrt_min=0.0, latency_frames=0, seed=0)
    >>> round(float(out[0].to_numpy().std()), 1), df.to_numpy().any()
    (1.0, False)
    """
    rng = np.random.default_rng(seed)
    out = []
    for df in trials:
        x = df.to_numpy(dtype=np.float64).copy()
        clean = np.asarray([j in clean_joints for j, _ in df.columns])
        orig = x[:, clean].copy()
        x += rng.normal(0.0, noise_std_deg, x.shape)
        if drift_deg_per_sqrt_min > 0:
            planes = np.asarray([p for _, p in df.columns])
            drifting = planes != "Sagittal"
            step = drift_deg_per_sqrt_min * np.sqrt(1.0 / (rate_hz * 60.0))
            walk = np.cumsum(rng.normal(0.0, step, (len(x), int(drifting.sum()))), axis=0)
            x[:, drifting] += walk
        if latency_frames > 0:
            x[latency_frames:] = x[:-latency_frames].copy()
            x[:latency_frames] = x[latency_frames]
        x[:, clean] = orig
        out.append(pd.DataFrame(x, index=df.index, columns=df.columns))
    return out


def corrupting(
    *,
    duplicate_every: int = 0,
    swap_every: int = 0,
    truncate_every: int = 0,
    wrong_id_every: int = 0,
    wrong_count_every: int = 0,
    offset: int = 7,
):
    """A ``corrupt`` hook for :class:`~analysis.realtime.sources.ReplaySender`: every ``k``-th frame (0 = never)
    is sent twice (duplicate), after the next one (out of order), truncated, with a wrong id, or with a
    wrong item count, each followed by the intact datagram where that keeps the frame.

    Examples
    --------
    >>> hook = corrupting(duplicate_every=2, offset=0)
    >>> len(hook(0, b"x")), len(hook(1, b"x"))
    (2, 1)
    """
    held: list[bytes] = []

    def hook(i: int, data: bytes) -> list[bytes]:
        out: list[bytes] = []
        k = i + offset
        if truncate_every and k % truncate_every == 0:
            out.append(data[: len(data) // 2])
        if wrong_id_every and k % wrong_id_every == 0:
            out.append(b"MXTP99" + data[len(MXTP20_ID) :])
        if wrong_count_every and k % wrong_count_every == 0:
            out.append(data[:11] + bytes([data[11] - 1]) + data[12:])
        if swap_every and k % swap_every == 0 and not held:
            held.append(data)  # send after the next frame: it arrives out of order
            return out
        out.append(data)
        if held:
            out.append(held.pop())
        if duplicate_every and k % duplicate_every == 0:
            out.append(data)
        return out

    return hook
