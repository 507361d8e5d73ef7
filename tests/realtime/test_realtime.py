"""Tests of the real-time controller: datagrams, safety, actuator, shutdown and an end-to-end loopback run."""

from __future__ import annotations

import os
import signal
import struct
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from opensourceleg.actuators.base import ActuatorBase
from opensourceleg.logging.exceptions import ControlModeException

from analysis.io.constants import JOINTS, kinematics_columns
from analysis.paths import PROJECT_ROOT
from analysis.realtime import mxtp
from analysis.realtime.actuator import SimulatedJointActuator
from analysis.realtime.controller import Controller, ControllerConfig, run
from analysis.realtime.evaluation import (
    corrupting,
    lag_s,
    realtime_like_noise,
    score_replay,
    simulate_replay,
)
from analysis.realtime.predictor import FramePredictor, offline_predictions, tiny_artifact
from analysis.realtime.safety import FAULT_BAD_INPUT, FAULT_STALE_INPUT, SafetyLayer
from analysis.realtime.sources import ReplaySender, ReplaySource, SimClock, UdpSource


def _walk(n: int, seed: int = 0) -> np.ndarray:
    """Gait-like frames: every channel a phase-shifted sinusoid plus noise (n x 22 x 3)."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) / 60.0
    phase = rng.uniform(0, 2 * np.pi, (22, 3))
    amp = rng.uniform(5, 40, (22, 3))
    return amp * np.sin(2 * np.pi * 1.0 * t[:, None, None] + phase) + rng.normal(0, 0.5, (n, 22, 3))


# -- datagrams ----------------------------------------------------------------------------------------
def test_mxtp20_real_layout_field_by_field():
    angles = _walk(1)[0]
    d = mxtp.encode_joint_angles(angles, sample_counter=0x01020304, time_code_ms=5000, character_id=2)
    assert len(d) == 24 + 22 * 20
    assert d[:6] == b"MXTP20"
    assert struct.unpack(">I", d[6:10])[0] == 0x01020304
    assert d[10] == 0x80 and d[11] == 22  # last-datagram flag, item count
    assert struct.unpack(">I", d[12:16])[0] == 5000 and d[16] == 2 and d[17] == 23
    assert struct.unpack(">H", d[22:24])[0] == 440
    knee = JOINTS.index("jRightKnee")
    parent, child, x, y, z = struct.unpack(">iifff", d[24 + 20 * knee : 24 + 20 * (knee + 1)])
    assert (parent >> 8, child >> 8) == (mxtp.SEGMENTS["RightUpperLeg"], mxtp.SEGMENTS["RightLowerLeg"])
    np.testing.assert_allclose([x, y, z], angles[knee], rtol=1e-6)
    p = mxtp.parse_joint_angles(d)
    assert p.sample_counter == 0x01020304 and p.time_code_ms == 5000 and p.character_id == 2
    np.testing.assert_allclose(p.angles_deg, angles.astype(np.float32))
    assert len(set(zip(mxtp.PARENT_IDS.tolist(), mxtp.CHILD_IDS.tolist(), strict=True))) == 22  # ids identify joints


def test_mxtp20_items_in_any_order_and_subsets():
    angles = _walk(1)[0]
    d = mxtp.encode_joint_angles(angles, sample_counter=1)
    items = [d[24 + 20 * k : 44 + 20 * k] for k in range(22)]
    shuffled = d[:24] + b"".join(items[::-1])
    np.testing.assert_allclose(mxtp.parse_joint_angles(shuffled).angles_deg, angles.astype(np.float32))
    sub = d[:11] + bytes([3]) + d[12:22] + struct.pack(">H", 60) + b"".join(items[:3])
    p = mxtp.parse_joint_angles(sub)
    assert np.isfinite(p.angles_deg[:3]).all() and np.isnan(p.angles_deg[3:]).all()


@pytest.mark.parametrize(
    "mutate, field",
    [
        (lambda d: d[:10], "header"),
        (lambda d: d[:-7], "payload"),
        (lambda d: d + b"\0" * 20, "payload"),
        (lambda d: b"MXTP01" + d[6:], "id string"),
        (lambda d: d[:11] + bytes([21]) + d[12:], "payload size"),
        (lambda d: d[:11] + bytes([0]) + d[12:], "number of items"),
        (lambda d: d[:24] + struct.pack(">i", 99999) + d[28:], "item 0"),
    ],
)
def test_mxtp20_rejects_bad_datagrams_naming_the_field(mutate, field):
    d = mxtp.encode_joint_angles(np.zeros((22, 3)), sample_counter=3)
    with pytest.raises(mxtp.DatagramError, match=field):
        mxtp.parse_joint_angles(mutate(d), name="from test")


def test_udp_source_counts_and_drops_malformed_duplicate_and_out_of_order():
    src = UdpSource()
    good = [mxtp.encode_joint_angles(np.full((22, 3), float(i)), sample_counter=i) for i in range(6)]
    seq = [good[0], good[1], good[1], good[3], good[2], good[4][:50], b"MXTP99" + good[4][6:], good[5]]
    frames = [src.accept(d, 0.0) for d in seq]
    kept = [f.sample for f in frames if f is not None]
    assert kept == [0, 1, 3, 5]
    assert src.counts == {"received": 4, "malformed": 2, "duplicate": 1, "out_of_order": 1, "missed": 2}
    assert len(src.errors) == 4 and any("id string" in e for e in src.errors)


def test_corrupting_hook_produces_each_fault():
    src = UdpSource()
    hook = corrupting(
        duplicate_every=5, swap_every=7, truncate_every=11, wrong_id_every=13, wrong_count_every=17, offset=0
    )
    for i in range(60):
        for d in hook(i, mxtp.encode_joint_angles(np.zeros((22, 3)), sample_counter=i)):
            src.accept(d, 0.0)
    c = src.counts
    assert c["duplicate"] > 0 and c["out_of_order"] > 0 and c["malformed"] >= 3 + 3 + 3


# -- safety --------------------------------------------------------------------------------------------
def _safety(**kw):
    args = dict(
        lower_deg=np.array([0.0, -30.0]),
        upper_deg=np.array([100.0, 30.0]),
        max_rate_deg_s=400.0,
        input_timeout_s=0.1,
        control_period_s=0.005,
        initial_deg=np.array([10.0, 0.0]),
        recovery_frames=2,
    )
    args.update(kw)
    return SafetyLayer(**args)


def test_clamping_and_rate_limiting():
    s = _safety()
    cmds = [s.command(np.array([500.0, -500.0]), now_s=0.001 * k, last_good_input_s=0.0).copy() for k in range(100)]
    steps = np.abs(np.diff(np.array(cmds), axis=0))
    assert steps.max() <= 400.0 * 0.005 + 1e-9  # 2 deg per 5 ms tick
    np.testing.assert_allclose(cmds[-1], [100.0, -30.0])  # range of motion
    assert s.fault == 0


def test_watchdog_stale_input_holds_and_recovers():
    s = _safety()
    for k in range(10):
        s.check_input(np.zeros(3))
        s.command(np.array([20.0, 5.0]), now_s=0.005 * k, last_good_input_s=0.005 * k)
    outs, faults = [], []
    for k in range(10, 60):  # no input for 0.25 s while predictions would change
        outs.append(s.command(np.array([90.0, 25.0]), now_s=0.005 * k, last_good_input_s=0.045).copy())
        faults.append(s.fault)
    assert s.fault & FAULT_STALE_INPUT and s.fault_counts_["stale_input"] == 1
    first = faults.index(FAULT_STALE_INPUT)
    assert 0.005 * (10 + first) - 0.045 > 0.1 > 0.005 * (9 + first) - 0.045  # raised right after the timeout
    assert np.allclose(outs[first:], outs[first - 1])  # then held
    for k in range(60, 63):  # good frames resume
        s.check_input(np.zeros(3))
        s.command(np.array([90.0, 25.0]), now_s=0.005 * k, last_good_input_s=0.005 * k)
    assert s.fault == 0


def test_watchdog_nan_and_implausible_input_fault_then_recover():
    s = _safety(safe_posture_deg=np.array([5.0, 0.0]))
    assert s.check_input(np.array([1.0, 2.0]))
    assert not s.check_input(np.array([np.nan, 2.0])) and s.fault & FAULT_BAD_INPUT
    assert not s.check_input(np.array([1.0, 999.0]))
    for k in range(50):
        out = s.command(np.array([80.0, 20.0]), now_s=0.005 * k, last_good_input_s=0.005 * k)
    np.testing.assert_allclose(out, [5.0, 0.0])  # went to the safe posture
    s.check_input(np.zeros(2))
    assert s.fault & FAULT_BAD_INPUT  # one good frame is not enough (recovery_frames=2)
    s.check_input(np.zeros(2))
    assert s.fault == 0 and s.fault_counts_["bad_input"] == 1


def test_controller_holds_through_nan_burst_and_dropout():
    art = tiny_artifact(seed=1)
    frames = _walk(300)
    frames[100:104] = np.nan
    mask = np.ones(300, bool)
    mask[200:240] = False
    cfg = ControllerConfig()
    ctl = simulate_replay(art, frames, rate_hz=60.0, config=cfg, frames_mask=mask)
    log = ctl.frame_log()
    assert not log.loc[log["sample"].between(100, 103), "good"].any()
    assert ctl.safety.fault_counts_["bad_input"] == 1
    assert ctl.safety.fault_counts_["stale_input"] == 2  # the dropout, and the end of the input
    assert log["fault"].iloc[-1] == 0  # recovered
    assert np.isfinite(log[["cmd_knee_deg", "cmd_ankle_deg"]].to_numpy()).all()
    assert 200 not in set(log["sample"])


# -- actuator and predictor ----------------------------------------------------------------------------
def test_simulated_actuator_is_an_opensourceleg_actuator_with_mode_restrictions():
    act = SimulatedJointActuator(encoder_noise_rad=0.0)
    assert isinstance(act, ActuatorBase)
    act.start()
    with pytest.raises(ControlModeException):
        act.set_output_position(0.3)  # IDLE: refused, as on the OSL
    from opensourceleg.actuators.base import CONTROL_MODES

    act.set_control_mode(CONTROL_MODES.POSITION)
    act.set_output_position(0.3)
    xs = []
    for _ in range(200):
        act.update()
        xs.append(act.output_position)
    assert abs(xs[-1] - 0.3) < 1e-3 and max(xs) < 0.3 * 1.05  # critically damped: no big overshoot
    assert abs(act.motor_position - 0.3 * act.gear_ratio) < 0.05
    act.stop()
    assert act.mode == CONTROL_MODES.IDLE and not act.is_open


def test_stiffer_gains_respond_faster():
    art = tiny_artifact(seed=2)
    frames = _walk(400)
    lags = []
    for kp in (30.0, 600.0):
        from analysis.realtime.config import with_plant

        ctl = simulate_replay(art, frames, rate_hz=60.0, config=with_plant(ControllerConfig(), kp_nm_per_rad=kp))
        pred = ctl.frame_log().set_index("sample")["pred_knee_deg"].reindex(range(400)).to_numpy()
        lags.append(score_replay(ctl, pred, 60.0)["lag_s"])
    assert lags[1] < lags[0]


def test_streaming_predictions_equal_offline_batch():
    art = tiny_artifact(seed=3)
    frames = _walk(50)
    p = FramePredictor(art)
    live = []
    for f in frames:
        p.push(f)
        live.append(p.predict().copy() if p.ready else np.full(2, np.nan))
    np.testing.assert_allclose(np.array(live), offline_predictions(art, frames), atol=1e-4)


def test_lag_and_noise_augmentation():
    t = np.arange(1200) / 60.0
    x = 30 * np.sin(2 * np.pi * 0.9 * t) + 10 * np.sin(2 * np.pi * 1.8 * t)
    assert lag_s(x, np.roll(x, 3), 60.0) == pytest.approx(0.05, abs=2e-3)  # sub-frame peak: within 1/8 frame
    assert lag_s(x, np.roll(x, -2), 60.0) == pytest.approx(-2 / 60, abs=2e-3)
    assert abs(lag_s(x, np.roll(x, 3), 60.0) - lag_s(x, np.roll(x, 2), 60.0) - 1 / 60) < 2e-3
    df = pd.DataFrame(
        np.zeros((500, 6)),
        index=pd.Index(t[:500], name="time_s"),
        columns=kinematics_columns(["jLeftKnee", "jRightKnee"]),
    )
    (noisy,) = realtime_like_noise([df], noise_std_deg=2.0, drift_deg_per_sqrt_min=5.0, latency_frames=2, seed=1)
    assert (noisy["jRightKnee"].to_numpy() == 0).all()  # targets untouched
    assert noisy["jLeftKnee"].to_numpy().std() > 1.0
    (again,) = realtime_like_noise([df], noise_std_deg=2.0, drift_deg_per_sqrt_min=5.0, latency_frames=2, seed=1)
    assert again.equals(noisy)


# -- end to end and shutdown ---------------------------------------------------------------------------
def test_end_to_end_loopback_udp_commands_match_offline_predictions():
    art = tiny_artifact(seed=4)
    frames = _walk(120)
    cfg = ControllerConfig(max_rate_deg_s=1e6)  # no rate limiting: command = clamped prediction
    ctl = Controller.from_artifact(art, config=cfg)
    src = UdpSource("127.0.0.1", 0)
    src.open()
    sender = ReplaySender(frames, src.address, rate_hz=240.0)
    src.open = lambda: None
    thread = sender.start()
    run(ctl, src, idle_exit_s=0.3, duration_s=10.0)
    thread.join(5)
    log = ctl.frame_log().set_index("sample")
    assert len(log) == 120 and src.counts["malformed"] == 0
    offline = offline_predictions(art, frames.astype(np.float32).astype(np.float64))
    pred = log[["pred_knee_deg", "pred_ankle_deg"]].to_numpy()
    ok = np.isfinite(offline).all(axis=1)
    assert ok.sum() == 120 - art.window + 1
    np.testing.assert_allclose(pred[ok], offline[ok], atol=1e-3)
    # the command issued in the tick of the newest frame is that frame's clamped prediction
    last_of_tick = ~log["command_s"].duplicated(keep="last").to_numpy() & ok
    lim = np.array([[-5.0, -30.0], [120.0, 30.0]])
    np.testing.assert_allclose(
        log[["cmd_knee_deg", "cmd_ankle_deg"]].to_numpy()[last_of_tick],
        np.clip(offline[last_of_tick], lim[0], lim[1]),
        atol=1e-3,
    )
    assert (log["input_age_s"] >= 0).all() and all(a.mode.name == "IDLE" for a in ctl.actuators)


def test_stop_event_shuts_down_cleanly():
    art = tiny_artifact(seed=5)
    ctl = Controller.from_artifact(art, config=ControllerConfig())
    src = UdpSource("127.0.0.1", 0)
    threading.Timer(0.2, ctl.stop_event.set).start()
    t0 = time.perf_counter()
    run(ctl, src, duration_s=5.0)
    assert time.perf_counter() - t0 < 2.0
    assert all(a.mode.name == "IDLE" and not a.is_open for a in ctl.actuators) and src.sock is None
    assert ctl.safety.fault_counts_["stale_input"] == 1  # no input at all: held


def test_replay_source_real_time_pace():
    clock = SimClock()
    src = ReplaySource(_walk(10), 60.0, clock=clock, latency_s=1 / 60)
    src.open()
    assert src.poll() == []
    clock.now_s = 1.5 / 60
    assert [f.sample for f in src.poll()] == [0]


def test_cli_run_against_the_replay_sender_and_sigterm(tmp_path):
    model = tiny_artifact(seed=6).save(tmp_path / "m.pt")
    trial = tmp_path / "t.parquet"
    from analysis.io.interim import write_trial_parquet
    from analysis.io.trial import Trial

    kin = pd.DataFrame(
        _walk(90).reshape(90, -1), index=pd.Index(np.arange(90) / 60.0, name="time_s"), columns=kinematics_columns()
    )
    write_trial_parquet(Trial("X", "walk", "1", 60.0, kin, data_source="user data"), trial)
    env = dict(os.environ, PYTHONPATH=str(PROJECT_ROOT))
    port_file, log = tmp_path / "port", tmp_path / "log.parquet"
    ctl = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "analysis.realtime",
            "run",
            "--udp",
            "127.0.0.1:0",
            "--model",
            str(model),
            "--log",
            str(log),
            "--port-file",
            str(port_file),
            "--profile",
            "smoke",
        ],
        cwd=PROJECT_ROOT,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        for _ in range(300):
            if port_file.exists() and port_file.read_text():
                break
            time.sleep(0.05)
        port = int(port_file.read_text())
        from analysis.realtime.__main__ import main

        assert main(["send", str(trial), "--to", f"127.0.0.1:{port}", "--fast"]) == 0  # the sender subcommand
        time.sleep(0.5)
        ctl.send_signal(signal.SIGTERM)
        out, err = ctl.communicate(timeout=30)
    finally:
        if ctl.poll() is None:
            ctl.kill()
    assert ctl.returncode == 0, err
    assert '"stopped_by_signal": true' in out and '"knee": "IDLE"' in out
    frame_log = pd.read_parquet(log)
    assert len(frame_log) + 0 >= 80 and frame_log["sample"].is_monotonic_increasing


def test_cli_in_process_replay(tmp_path):
    model = tiny_artifact(seed=7).save(tmp_path / "m.pt")
    trial = tmp_path / "t.parquet"
    from analysis.io.interim import write_trial_parquet
    from analysis.io.trial import Trial

    kin = pd.DataFrame(
        _walk(60).reshape(60, -1), index=pd.Index(np.arange(60) / 60.0, name="time_s"), columns=kinematics_columns()
    )
    write_trial_parquet(Trial("X", "walk", "1", 60.0, kin, data_source="user data"), trial)
    from analysis.realtime.__main__ import main

    assert (
        main(
            [
                "run",
                "--replay",
                str(trial),
                "--fast",
                "--model",
                str(model),
                "--log",
                str(tmp_path / "l.parquet"),
                "--profile",
                "smoke",
            ]
        )
        == 0
    )
    assert len(pd.read_parquet(tmp_path / "l.parquet")) == 60
    assert Path(tmp_path / "l.parquet").stat().st_size > 0


# -- data: formats for replay, and the subject split -------------------------------------------------
def _trial(subject: str, activity: str, n: int, seed: int):
    from analysis.io.trial import Trial

    kin = pd.DataFrame(
        _walk(n, seed).reshape(n, -1), index=pd.Index(np.arange(n) / 60.0, name="time_s"), columns=kinematics_columns()
    )
    return Trial(subject, activity, "1", 60.0, kin, data_source="synthetic cohort")


def test_replay_reads_mvnx_and_interim_parquet_alike(tmp_path):
    from analysis.io.interim import write_trial_parquet
    from analysis.io.mvnx import write_mvnx
    from analysis.realtime.sources import load_frames

    tr = _trial("S1", "walk", 30, 0)
    a = load_frames(write_mvnx(tr, tmp_path / "t.mvnx"))
    b = load_frames(write_trial_parquet(tr, tmp_path / "t.parquet"))
    assert a[0].shape == b[0].shape == (30, 22, 3) and a[2] == b[2] == 60.0
    np.testing.assert_allclose(a[0], b[0], atol=1e-3)
    with pytest.raises(ValueError, match="t.txt"):
        load_frames(tmp_path / "t.txt")


def test_training_split_never_contains_the_test_subject(tmp_path, monkeypatch):
    from analysis import params, paths
    from analysis.io.interim import interim_trial_path, write_trial_parquet
    from analysis.realtime import experiments as ex

    rows = []
    for source in ("hd", "rt"):
        for k, (subject, activity) in enumerate(
            [
                ("C001", "corridor_walking"),
                ("C002", "corridor_walking"),
                ("C003", "stairs"),
                ("C004", "corridor_walking"),
                ("U001", "treadmill"),
                ("U001", "corridor_walking"),
            ]
        ):
            path = interim_trial_path(tmp_path, source, subject, activity, "1")
            path.parent.mkdir(parents=True, exist_ok=True)
            write_trial_parquet(_trial(subject, activity, 120, k), path)
            rows.append(
                {
                    "source": source,
                    "subject": subject,
                    "activity": activity,
                    "trial": "1",
                    "status": "ok",
                    "interim_path": path.relative_to(tmp_path).as_posix(),
                }
            )
    index = pd.DataFrame(rows)
    for source, part in index.groupby("source"):
        part.to_csv(tmp_path / source / "index.csv", index=False)
    monkeypatch.setattr(paths, "INTERIM_DIR", tmp_path)
    values = params.stage_parameters("realtime", profile="smoke")["realtime"]
    values.update(hd_source="hd", realtime_source="rt", replay_s=1.0)
    values["training"].update(max_train_trials=None, n_val_trials=1)
    p = params.validate_section("realtime", values, profile="smoke")
    train, val, idx = ex.training_trials(p)
    assert "U001" not in set(idx["subject"])  # the unseen subject's other trial too
    assert set(idx["activity"]) == {"corridor_walking"} and len(train) == 2 and len(val) == 1
    assert list(idx["role"]) == ["train", "train", "val"]
    live = ex.load_live_input(p)
    assert live.realtime.shape == (60, 22, 3) and len(live.actual_knee_deg) == 60


def test_the_osl_library_log_never_lands_in_the_working_directory(tmp_path, monkeypatch):
    from analysis.realtime import actuator

    monkeypatch.chdir(tmp_path)
    path = actuator.route_osl_logs(tmp_path / "logs", "probe")
    from opensourceleg.logging.logger import LOGGER

    LOGGER.debug("probe message")
    assert path == tmp_path / "logs" / "probe.log" and path.is_file()
    assert not list(tmp_path.glob("logger_*.log"))
    actuator.route_osl_logs(actuator.Path(actuator.tempfile.gettempdir()) / "prosthesis-study-osl")


def test_per_frame_numpy_lstm_equals_the_torch_network():
    import torch

    from analysis.coordination.model import CoordinationLSTM
    from analysis.realtime.predictor import WindowLSTM

    torch.manual_seed(1)
    net = CoordinationLSTM(60, hidden_size=64, num_layers=2, n_outputs=2).eval()
    fast = WindowLSTM(net)
    x = np.random.default_rng(2).normal(0.5, 0.3, size=(20, 10, 60)).astype(np.float32)
    with torch.inference_mode():
        ref = net(torch.from_numpy(x)).numpy()
    got = np.stack([fast(w).copy() for w in x])
    np.testing.assert_allclose(got, ref, atol=2e-6)
    assert not np.allclose(got[0], got[1])  # different windows, different outputs
