"""Command line of the real-time controller.

``python -m analysis.realtime run [--udp HOST:PORT | --replay FILE [--fast]] [--model FILE] [--log OUT.parquet]``
    Run the controller: live ``MXTP20`` input over UDP (default ``127.0.0.1:9763``, MVN's default
    port; port 0 lets the OS pick one and ``--port-file`` records it) or an in-process replay of a
    recorded trial (any :mod:`analysis.io` format) at real-time pace or ``--fast``. Output: the
    simulated OSL knee and ankle; every frame logged to parquet. SIGINT / SIGTERM stop it cleanly
    (actuators stopped, log written).

``python -m analysis.realtime send FILE [--to HOST:PORT] [--fast]``
    The replay sender: emit a recorded trial as ``MXTP20`` datagrams.

Parameters come from params.yaml's ``realtime`` section (``--profile``).
"""

from __future__ import annotations

import argparse
import json
import signal
import sys
import time
from pathlib import Path

import numpy as np
import torch

from .. import params as _params


def _address(text: str) -> tuple[str, int]:
    host, _, port = text.rpartition(":")
    if not host or not port.isdigit():
        raise argparse.ArgumentTypeError(f"expected HOST:PORT, got {text!r}")
    return host, int(port)


def _parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="python -m analysis.realtime", description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run", help="run the controller")
    src = r.add_mutually_exclusive_group()
    src.add_argument(
        "--udp", type=_address, default=("127.0.0.1", 9763), help="listen on HOST:PORT (default 127.0.0.1:9763)"
    )
    src.add_argument("--replay", type=Path, help="replay a recorded trial in-process instead of listening")
    r.add_argument("--fast", action="store_true", help="replay as fast as possible (simulated clock)")
    r.add_argument("--model", type=Path, help="coordination model file (default: params / Chapter 4's model)")
    r.add_argument("--log", type=Path, help="write the frame log to this parquet file")
    r.add_argument("--duration-s", type=float, help="stop after this long")
    r.add_argument("--idle-exit-s", type=float, help="stop when no datagram arrived for this long (UDP)")
    r.add_argument("--port-file", type=Path, help="write the bound UDP port here once listening")
    r.add_argument("--profile", default=None, help="params profile (default: params.yaml's)")
    s = sub.add_parser("send", help="replay sender: a trial as MXTP20 datagrams")
    s.add_argument("trial", type=Path)
    s.add_argument("--to", type=_address, default=("127.0.0.1", 9763))
    s.add_argument("--fast", action="store_true", help="send as fast as possible")
    s.add_argument("--limit-s", type=float, help="send only the first seconds")
    return ap


def _load_params(profile: str | None):
    prof = profile or _params.load_raw().get("profile", "default")
    return _params.validate_section("realtime", None, profile=prof), prof


def _cmd_run(args) -> int:
    from ..coordination.model import load_artifact
    from .config import controller_config, model_path
    from .controller import Controller, run
    from .safety import fault_names
    from .sources import ReplaySource, SimClock, UdpSource, load_frames

    p, _ = _load_params(args.profile)
    torch.set_num_threads(p.torch_threads)
    if args.log:  # the OSL library's own log file goes beside the frame log
        from .actuator import route_osl_logs

        route_osl_logs(args.log.parent, f"{args.log.stem}.osl")
    artifact = load_artifact(args.model or model_path(p))
    cfg = controller_config(p)
    controller = Controller.from_artifact(artifact, config=cfg)
    if args.replay is not None:
        frames, _, rate, _ = load_frames(args.replay)
        clock = SimClock() if args.fast else time.perf_counter
        source = ReplaySource(frames, rate, clock=clock)
    else:
        clock = time.perf_counter
        source = UdpSource(args.udp[0], args.udp[1], rate_hz=artifact.sampling_rate_hz, clock=clock)
        source.open()
        host, port = source.address
        if args.port_file:
            args.port_file.write_text(str(port))
        print(f"listening for MXTP20 on {host}:{port}", flush=True)
        source.open = lambda: None  # already bound

    def _stop(signum, _frame):
        controller.stop_event.set()

    old = {sig: signal.signal(sig, _stop) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        run(controller, source, clock=clock, duration_s=args.duration_s, idle_exit_s=args.idle_exit_s)
    finally:
        for sig, handler in old.items():
            signal.signal(sig, handler)
    log = controller.frame_log()
    if args.log:
        controller.write_log(
            args.log, meta={"model": str(args.model or model_path(p)), "data_source": artifact.data_source}
        )
    summary = {
        "frames": len(log),
        "predicted": int(np.isfinite(log.filter(like="pred_").to_numpy()).all(axis=1).sum()),
        "source": controller.source_stats,
        "faults": controller.safety.fault_counts_,
        "final_fault": fault_names(controller.safety.fault),
        "stopped_by_signal": controller.stop_event.is_set(),
        "actuators": {a.tag: a.mode.name for a in controller.actuators},
    }
    print(json.dumps(summary), flush=True)
    return 0


def _cmd_send(args) -> int:
    from .sources import ReplaySender, load_frames

    frames, _, rate, _ = load_frames(args.trial)
    if args.limit_s is not None:
        frames = frames[: int(args.limit_s * rate)]
    sender = ReplaySender(frames, args.to, rate_hz=None if args.fast else rate)
    signal.signal(signal.SIGTERM, lambda *_: sender.stop_event.set())
    try:
        sender.run()
    except KeyboardInterrupt:
        pass
    print(json.dumps({"sent": sender.n_sent, "to": f"{args.to[0]}:{args.to[1]}"}), flush=True)
    return 0


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    return _cmd_run(args) if args.command == "run" else _cmd_send(args)


if __name__ == "__main__":
    sys.exit(main())
