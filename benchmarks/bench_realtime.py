"""Speed of the real-time controller: per-frame compute on one core, and MXTP20 parsing.

Run with ``make bench`` (or ``python benchmarks/bench_realtime.py``). Prints, not a pass/fail test.

* Per-frame compute = what the controller does for each frame, from the ring-buffer update to the
  command: input check, normalise + push, LSTM prediction, de-normalise, safety layer,
  ``set_output_position`` on both actuators. Measured frame by frame (p50, p99, max) on one core
  (``sched_setaffinity`` + one torch thread), for the dissertation's network (2 x 64 LSTM,
  full-body 60 inputs, window 10; Chapter 4's model file when it exists, random weights otherwise).
  Targets: p99 <= 1 ms (the frame period is 16.7 ms, the OSL loop 5 ms).
* The model's own arithmetic cost: its multiply-adds per window, and the time per window of the
  same network evaluated on a batch of 1024 windows (the arithmetic without per-call overhead).
  The gap between that and the per-frame p50 is framework overhead per call.
* MXTP20 parse rate (22-joint datagrams; target >= 100,000 datagrams/s).
"""

from __future__ import annotations

import os
import time

import numpy as np
import torch


def _one_core() -> str:
    try:
        cpu = sorted(os.sched_getaffinity(0))[0]
        os.sched_setaffinity(0, {cpu})
        return f"core {cpu}"
    except (AttributeError, OSError):
        return "affinity not settable"
    finally:
        torch.set_num_threads(1)


def _model():
    from analysis.coordination.model import INPUT_SETS, TARGET_CHANNELS, CoordinationLSTM, MinMaxScaler, ModelArtifact
    from analysis.paths import COORDINATION_MODEL_FILE

    if COORDINATION_MODEL_FILE.is_file():
        from analysis.coordination.model import load_artifact

        return load_artifact(COORDINATION_MODEL_FILE), "Chapter 4 model"
    torch.manual_seed(0)
    ch = INPUT_SETS["full_body"]
    net = CoordinationLSTM(len(ch), 64, 2, len(TARGET_CHANNELS))
    art = ModelArtifact(
        net.state_dict(),
        net.config(),
        ch,
        TARGET_CHANNELS,
        10,
        60.0,
        MinMaxScaler(np.full(len(ch), -90.0), np.full(len(ch), 90.0)),
        MinMaxScaler(np.array([0.0, -20.0]), np.array([70.0, 20.0])),
        "synthetic cohort",
    )
    return art, "random weights, dissertation size"


def lstm_macs(n_inputs: int, hidden: int, layers: int, window: int, n_outputs: int) -> int:
    """Multiply-adds of one window: 4 gates x hidden x (inputs + hidden) per layer and frame, plus the head."""
    per_frame = 4 * hidden * (n_inputs + hidden) + (layers - 1) * 4 * hidden * (2 * hidden)
    return window * per_frame + hidden * n_outputs


def bench_per_frame(n_frames: int = 3000) -> None:
    from analysis.realtime.controller import Controller, ControllerConfig
    from analysis.realtime.sources import Frame

    art, what = _model()
    ctl = Controller.from_artifact(art, config=ControllerConfig())
    ctl.start()
    rng = np.random.default_rng(0)
    t = np.arange(n_frames) / 60.0
    frames = 30 * np.sin(2 * np.pi * t[:, None, None] + rng.uniform(0, 6, (22, 3)))
    times = np.empty(n_frames)
    cpu = np.empty(n_frames)
    for i in range(n_frames):
        f = Frame(i, t[i], t[i], frames[i])
        c0 = time.thread_time()
        t0 = time.perf_counter()
        ctl.tick(t[i], (f,))
        times[i] = time.perf_counter() - t0
        cpu[i] = time.thread_time() - c0
    ctl.shutdown()
    logged = ctl.frame_log()["compute_ms"].to_numpy()[art.window :]
    tick_ms = 1000 * times[art.window :]
    c = art.config
    macs = lstm_macs(c["n_inputs"], c["hidden_size"], c["num_layers"], art.window, c["n_outputs"])
    x = torch.rand(1024, art.window, c["n_inputs"])
    net = ctl.predictor.net
    with torch.inference_mode():
        net(x)
        t0 = time.perf_counter()
        reps = 5
        for _ in range(reps):
            net(x)
        batched_ms = 1000 * (time.perf_counter() - t0) / (reps * len(x))
    p50, p99, mx = np.percentile(logged, 50), np.percentile(logged, 99), logged.max()
    print(f"model: {what}; {c['num_layers']} x {c['hidden_size']} LSTM, {c['n_inputs']} inputs, window {art.window}")
    print(
        f"per-frame compute (buffer update -> command), {len(logged)} frames: p50 {p50:.3f} ms, p99 {p99:.3f} ms, "
        f"max {mx:.3f} ms  [target p99 <= 1 ms: {'met' if p99 <= 1.0 else 'NOT met'}]"
    )
    cpu_ms = 1000 * cpu[art.window :]
    print(
        f"CPU time of the whole tick (excludes time the OS gave the core to others): p50 "
        f"{np.percentile(cpu_ms, 50):.3f} ms, p99 {np.percentile(cpu_ms, 99):.3f} ms"
    )
    print(
        f"whole control tick incl. plant simulation: p50 {np.percentile(tick_ms, 50):.3f} ms, "
        f"p99 {np.percentile(tick_ms, 99):.3f} ms"
    )
    print(
        f"model arithmetic: {macs / 1e6:.2f} M multiply-adds per window; batched (1024 windows) "
        f"{batched_ms * 1000:.1f} us per window = {2 * macs / (batched_ms / 1000) / 1e9:.1f} GFLOP/s; "
        f"per-frame p50 is {p50 / batched_ms:.1f} x the batched arithmetic time"
    )


def bench_parse(n: int = 200_000) -> None:
    from analysis.realtime.mxtp import encode_joint_angles, parse_joint_angles

    data = [encode_joint_angles(np.random.default_rng(i).normal(0, 30, (22, 3)), sample_counter=i) for i in range(64)]
    parse_joint_angles(data[0])
    t0 = time.perf_counter()
    for i in range(n):
        parse_joint_angles(data[i & 63])
    rate = n / (time.perf_counter() - t0)
    print(f"MXTP20 parse: {rate:,.0f} datagrams/s  [target >= 100,000: {'met' if rate >= 100_000 else 'NOT met'}]")


def main() -> None:
    print(
        f"pinned to {_one_core()}, torch threads {torch.get_num_threads()} (timings on a shared machine vary with load)"
    )
    bench_parse()
    bench_per_frame()


if __name__ == "__main__":
    main()
