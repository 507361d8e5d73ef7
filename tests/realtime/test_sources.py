"""Frame sources share one abstract base (open/poll/close/stats, a context manager); an offline source round-trips."""

from __future__ import annotations

import inspect

import numpy as np
import pytest

import analysis.realtime.evaluation  # noqa: F401  (defines a source subclass)
from analysis.realtime.sources import FrameSource, ReplaySender, ReplaySource, SimClock, UdpSource

INTERFACE = ("open", "poll", "close", "stats")


def _subclasses(cls):
    out = []
    for sub in cls.__subclasses__():
        out += [sub, *_subclasses(sub)]
    return out


def test_every_source_implements_the_base():
    subs = _subclasses(FrameSource)
    names = {s.__name__ for s in subs}
    assert {"ReplaySource", "UdpSource", "_MaskedReplay"} <= names
    for sub in subs:
        assert not inspect.isabstract(sub), sub
        for name in INTERFACE:
            assert getattr(sub, name) is not getattr(FrameSource, name), (sub, name)


def test_an_incomplete_source_cannot_be_built():
    class NoPoll(FrameSource):
        def open(self):
            pass

        def close(self):
            pass

        def stats(self):
            return {}

    with pytest.raises(TypeError, match="poll"):
        NoPoll()


def test_replay_round_trips_frames_in_order_as_a_context_manager():
    rng = np.random.default_rng(3)
    frames = rng.normal(0, 30, size=(25, 22, 3))
    clock = SimClock()
    got = []
    with ReplaySource(frames, rate_hz=50.0, clock=clock, latency_s=0.01) as src:
        assert isinstance(src, FrameSource)
        while not src.finished:
            clock.now_s += 0.013
            got += src.poll()
    assert [f.sample for f in got] == list(range(25))
    np.testing.assert_array_equal(np.stack([f.angles_deg for f in got]), frames)
    np.testing.assert_allclose([f.source_time_s for f in got], np.arange(25) / 50.0)
    assert all(f.arrival_s <= clock.now_s for f in got)
    assert src.stats()["received"] == 25


def test_udp_source_round_trips_the_sender_over_loopback():
    frames = np.random.default_rng(4).normal(0, 20, size=(10, 22, 3)).astype(np.float32).astype(np.float64)
    with UdpSource("127.0.0.1", 0, rate_hz=60.0) as src:
        ReplaySender(frames, src.address, rate_hz=None).run()
        got = []
        for _ in range(200):
            got += src.poll()
            if len(got) == len(frames):
                break
    assert src.sock is None  # closed by the context manager
    assert [f.sample for f in got] == list(range(10))
    np.testing.assert_allclose(np.stack([f.angles_deg for f in got]), frames, atol=1e-4)
