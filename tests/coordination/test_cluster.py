"""map_tasks in process and on Ray; the repeats and the smoke search on a Ray head node started on 127.0.0.1.

The head node is this module's own (``ray start --head --block`` on free ports, in its own temporary folder, where
``ray start`` also writes the cluster's address: in the default ``/tmp/ray`` every later plain ``ray.init()`` on the
machine would join this cluster). Teardown stops exactly the processes of that head (its ``ray start`` process,
then any process still naming its temporary folder), never other Ray instances on the machine (``ray stop`` would
stop them all).
"""

from __future__ import annotations

import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
import types
from pathlib import Path

import pandas as pd
import pytest

from analysis.coordination import cluster, search
from analysis.coordination.cluster import map_tasks
from analysis.coordination.experiments import run_repeats
from analysis.params import stage_parameters
from analysis.paths import PROJECT_ROOT
from tests.coordination.test_experiments import TRAIN, tiny_cohort

#: Trainings are deterministic on the CPU with a fixed thread count (the profiles' ``num_threads: 1``).
TINY = {**TRAIN, "hidden_size": 8, "num_threads": 1}
START_TIMEOUT_S = 60.0


def _ray_cli() -> str | None:
    return shutil.which("ray", path=str(Path(sys.executable).parent)) or shutil.which("ray")


def _free_ports(n: int) -> list[int]:
    socks = [socket.socket() for _ in range(n)]
    try:
        for s in socks:
            s.bind(("127.0.0.1", 0))
        return [s.getsockname()[1] for s in socks]
    finally:
        for s in socks:
            s.close()


def _processes_naming(text: str) -> list[int]:
    import psutil

    out = []
    for p in psutil.process_iter(["pid", "cmdline"]):
        try:
            if any(text in a for a in p.info["cmdline"] or ()):
                out.append(p.info["pid"])
        except (psutil.NoSuchProcess, psutil.AccessDenied):
            continue
    return [pid for pid in out if pid != os.getpid()]


def _stop_head(proc: subprocess.Popen, tmp: str) -> None:
    """SIGTERM to our ``ray start --block`` (it drains and stops the processes it started); then SIGKILL
    any process left that names our temporary folder (only this head's processes do)."""
    if proc.poll() is None:
        proc.send_signal(signal.SIGTERM)
        try:
            proc.wait(timeout=40)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait(timeout=10)
    deadline = time.monotonic() + 10
    while (left := _processes_naming(tmp)) and time.monotonic() < deadline:
        for pid in left:
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        time.sleep(0.5)
    shutil.rmtree(tmp, ignore_errors=True)


@pytest.fixture(scope="module")
def ray_head():
    """A one-node Ray cluster on 127.0.0.1 (2 CPUs): its ``address`` (for RAY_ADDRESS) and its ``gcs`` address."""
    cli = _ray_cli()
    if cli is None:
        pytest.skip("the ray CLI is not installed (it comes with the locked ray[tune] of requirements.in)")
    import ray

    assert not ray.is_initialized(), "a test left ray.init open"
    tmp = tempfile.mkdtemp(prefix="rayh", dir="/tmp")  # short: Ray's socket paths must stay under 107 characters
    port, dash, agent, agent_grpc, metrics, env_agent = _free_ports(6)
    cmd = [
        cli,
        "start",
        "--head",
        "--block",
        "--node-ip-address=127.0.0.1",
        f"--port={port}",
        "--num-cpus=2",
        "--include-dashboard=false",
        "--disable-usage-stats",
        f"--temp-dir={tmp}",
        f"--dashboard-port={dash}",
        f"--dashboard-agent-listen-port={agent}",
        f"--dashboard-agent-grpc-port={agent_grpc}",
        f"--metrics-export-port={metrics}",
        f"--runtime-env-agent-port={env_agent}",
    ]
    env = {k: v for k, v in os.environ.items() if k != "RAY_ADDRESS"}
    log_path = Path(tmp) / "head.log"
    with open(log_path, "w") as log:
        proc = subprocess.Popen(
            cmd, stdout=log, stderr=subprocess.STDOUT, cwd=PROJECT_ROOT, env=env, start_new_session=True
        )
    try:
        deadline = time.monotonic() + START_TIMEOUT_S
        while "Ray runtime started" not in log_path.read_text(errors="replace"):
            if proc.poll() is not None or time.monotonic() > deadline:
                pytest.fail(f"ray start did not come up in {START_TIMEOUT_S:.0f} s:\n{log_path.read_text()[-3000:]}")
            time.sleep(0.5)
        address = f"127.0.0.1:{port}"
        ray.init(address=address, include_dashboard=False, log_to_driver=False, configure_logging=False)
        try:
            gcs = ray.get_runtime_context().gcs_address
        finally:
            ray.shutdown()
        yield types.SimpleNamespace(address=address, port=port, gcs=gcs)
    finally:
        if ray.is_initialized():
            ray.shutdown()
        _stop_head(proc, tmp)


@pytest.fixture(scope="module")
def cohort():
    return tiny_cohort()


def _no_ray_left():
    import ray

    assert not ray.is_initialized()


def test_map_tasks_in_process_keeps_order_and_names_the_failing_item(monkeypatch):
    monkeypatch.delenv("RAY_ADDRESS", raising=False)
    assert map_tasks(pow, [3, 1, 2], shared=2) == [9, 1, 4] and map_tasks(abs, []) == []
    with pytest.raises(ValueError, match=r"parse 'x' failed: invalid literal"):
        map_tasks(int, ["1", "x", "3"], desc="parse")
    with pytest.raises(cluster.TaskError, match=r"task 'k' failed: .*KeyError"):
        map_tasks({}.__getitem__, ["k"])
    assert not cluster.in_ray_worker() and cluster.connected_cluster() is None


def test_repeats_on_two_local_processes_equal_the_sequential_run(cohort, monkeypatch):
    monkeypatch.delenv("RAY_ADDRESS", raising=False)
    seen: dict[int, list[int]] = {1: [], 2: []}
    kw = dict(repeats=2, training=TINY, keep_predictions=True, seed=3)
    seq, kept1 = run_repeats(cohort, **kw, on_model=lambda r, a, s: seen[1].append(r))
    par, kept2 = run_repeats(cohort, **kw, n_jobs=2, on_model=lambda r, a, s: seen[2].append(r))
    pd.testing.assert_frame_equal(seq, par, check_exact=True)
    assert seen == {1: [0, 1], 2: [0, 1]} and kept1[1]["split"] == kept2[1]["split"]
    pd.testing.assert_frame_equal(kept1[1]["predictions"][0], kept2[1]["predictions"][0], check_exact=True)
    _no_ray_left()


def test_map_tasks_on_the_cluster(ray_head, monkeypatch):
    import ray

    monkeypatch.setenv("RAY_ADDRESS", ray_head.address)
    assert map_tasks(pow, [3, 1, 2], shared=2) == [9, 1, 4]  # connects for the call, disconnects after
    _no_ray_left()
    with cluster.ray_session():  # one connection for several calls
        assert cluster.connected_cluster() == ray_head.gcs
        assert map_tasks(cluster.connected_cluster, range(3)) == [ray_head.gcs] * 3  # ran there, not in process
        with pytest.raises(ValueError, match=r"parse 'x' failed: invalid literal"):
            map_tasks(int, ["1", "x", "3"], desc="parse")
        assert ray.is_initialized()  # the calls used the session and left it open
    _no_ray_left()


def test_repeats_on_the_cluster_equal_the_local_run(ray_head, cohort, monkeypatch):
    monkeypatch.delenv("RAY_ADDRESS", raising=False)
    local, _ = run_repeats(cohort, repeats=2, training=TINY, seed=5)
    monkeypatch.setenv("RAY_ADDRESS", ray_head.address)
    artefacts = []
    remote, _ = run_repeats(cohort, repeats=2, training=TINY, seed=5, on_model=lambda r, a, s: artefacts.append(r))
    pd.testing.assert_frame_equal(local, remote, check_exact=True)
    assert artefacts == [0, 1]
    _no_ray_left()


def test_the_smoke_search_runs_its_trials_on_the_cluster(ray_head, cohort, monkeypatch):
    P = stage_parameters("coordination", profile="smoke")["coordination"]
    monkeypatch.setenv("RAY_ADDRESS", ray_head.address)
    res = search.run_search(cohort, search=P["search"], training=P["training"], seed=1)
    grid = P["search"]["space"][P["search"]["grid_parameter"]]
    assert len(res) == P["search"]["num_samples"] * len(grid)
    assert list(res.columns[-len(search.RESULT_COLUMNS) :]) == list(search.RESULT_COLUMNS)
    assert (res["cluster"] == ray_head.gcs).all(), res["cluster"].tolist()
    assert res["val_rmse_deg"].notna().all()
    assert "cluster" not in search.best_setting(res, P["training"], P["search"]["fixed"])
    _no_ray_left()
