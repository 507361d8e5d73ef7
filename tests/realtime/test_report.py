"""Chapter 7's covariate-shift gaps in the metrics, the stiffness figure and the notebook's result sentences."""

from __future__ import annotations

import copy
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest

from analysis.realtime import report as R
from analysis.realtime.chapter import SCORE_KEYS, RealtimeResult
from analysis.realtime.evaluation import covariate_shift_gap, with_covariate_shift


def _scores(pred, act, lag=0.05, lag_pred=0.02):
    return {"rmse_predicted_deg": pred, "rmse_actuated_deg": act, "lag_s": lag, "lag_predicted_s": lag_pred}


def _result(default_kp=150.0):
    noise = pd.DataFrame(
        {
            ("clean", "realtime"): _scores(20.0, 15.0),
            ("clean", "hd"): _scores(6.0, 8.0),
            ("noise_trained", "realtime"): _scores(9.0, 9.5),
            ("noise_trained", "hd"): _scores(7.0, 8.5),
        }
    ).T
    noise.index.names = ["model", "input"]
    sweep = pd.DataFrame(
        [
            {
                "kp_nm_per_rad": kp,
                "rmse_actuated_deg": 10.0 + i,
                "lag_s": 0.1 - 0.02 * i,
                "tracking_rmse_deg": 1.0,
                "tracking_lag_s": 0.08 - 0.02 * i,
            }
            for i, kp in enumerate((50.0, 150.0, 600.0))
        ]
    )
    lat = {"p50": 0.2, "p99": 1.0, "max": 2.0, "n": 10, "deadline_misses": 0}
    return RealtimeResult(
        live=SimpleNamespace(realtime=np.zeros((100, 3))),
        train_index=pd.DataFrame(),
        models={},
        default_model=SimpleNamespace(window=10, config={"hidden_size": 8}, input_channels=["a", "b"]),
        default_file=None,
        from_chapter4=False,
        runs={"realtime": (_scores(17.5, 10.5, 0.04, 0.01), None), "hd": (_scores(5.5, 7.0), None)},
        sweep=sweep,
        noise_table=noise,
        compute=lat,
        udp_compute=lat,
        e2e=lat,
        udp={},
        fault_injection={"faults": {"bad_input": 1}, "source": {"malformed": 2}, "actuators_stopped": True},
        default_kp_nm_per_rad=default_kp,
    )


def test_covariate_shift_gap_is_realtime_minus_hd():
    s = {"realtime": _scores(9.0, 4.0), "hd": _scores(10.0, 3.0)}
    assert covariate_shift_gap(s) == pytest.approx(-1.0)  # a negative gap is reported as it is
    assert covariate_shift_gap(s, "rmse_actuated_deg") == pytest.approx(1.0)
    assert set(with_covariate_shift({"hd": s["hd"]})) == {"hd"}
    with pytest.raises(KeyError):
        covariate_shift_gap({"hd": s["hd"]})


def test_metrics_hold_the_gaps_of_every_model_and_keep_the_existing_keys():
    m = _result().metrics()
    assert m["covariate_shift_gap_deg"] == pytest.approx(12.0)
    assert m["covariate_shift_gap_actuated_deg"] == pytest.approx(3.5)
    assert m["clean_twin"]["covariate_shift_gap_deg"] == pytest.approx(14.0)
    assert m["clean_twin"]["covariate_shift_gap_actuated_deg"] == pytest.approx(7.0)
    assert m["noise_trained"]["covariate_shift_gap_deg"] == pytest.approx(2.0)
    assert m["noise_trained"]["covariate_shift_gap_actuated_deg"] == pytest.approx(1.0)
    # the paths the reference file reads are unchanged
    for v in ("realtime", "hd"):
        assert set(m["input"][v]) == set(SCORE_KEYS)
        assert set(m["clean_twin"][v]) == set(m["noise_trained"][v]) == set(SCORE_KEYS)
    assert m["input"]["realtime"]["lag_s"] == pytest.approx(0.04)
    assert [r["kp_nm_per_rad"] for r in m["gain_sweep"]] == [50.0, 150.0, 600.0]


def test_the_stiffness_figure_marks_the_default_stiffness():
    import matplotlib.pyplot as plt

    fig = _result(default_kp=150.0).stiffness_figure()
    for ax in fig.axes[:2]:
        marks = [ln for ln in ax.get_lines() if ln.get_label() == "default kp"]
        assert len(marks) == 1 and list(marks[0].get_xdata()) == [150.0, 150.0]
    plt.close(fig)
    fig = _result(default_kp=None).stiffness_figure()
    assert not [ln for ax in fig.axes for ln in ax.get_lines() if ln.get_label() == "default kp"]
    plt.close(fig)


def test_findings_are_built_from_the_metrics():
    m = _result().metrics()
    text = R.findings(m, default_kp=150.0)
    assert "17.5 deg on the real-time input against 5.5 deg on the HD input, a gap of +12.0 deg" in text
    assert "Covariate shift (clean twin)" in text and "a gap of +14.0 deg" in text
    assert (
        "At the default kp (150 N m/rad) the leg lags the command by 60 ms and lags the subject's knee by 80 ms" in text
    )
    assert (
        "the leg lags the subject's knee by 40 ms, the prediction lags it by 10 ms (actuated minus predicted lag: +30 ms)"
        in text
    )
    assert "from 20.0 deg (clean twin) to 9.0 deg (-11.0 deg)" in text
    assert "the actuated RMSE is not always larger" in text and "the actuators were stopped" in text
    other = copy.deepcopy(m)
    other["covariate_shift_gap_deg"] = -0.25
    assert "a gap of -0.2 deg" in R.covariate_shift_sentence(other)
    assert "not among the swept values" in R.gain_sweep_sentence(m, default_kp=99.0)
    ahead = copy.deepcopy(m)
    ahead["gain_sweep"][1]["lag_s"] = -0.155
    assert "and leads the subject's knee by 155 ms" in R.gain_sweep_sentence(ahead, default_kp=150.0)
    assert "(negative: ahead)" in R.gain_sweep_sentence(ahead) and "ahead" not in R.gain_sweep_sentence(m)
    del other["clean_twin"]["covariate_shift_gap_deg"]
    assert "Covariate shift (clean twin)" not in R.findings(other)
