"""The Chapter 6 sentences and the test table are built from the metrics; verdicts from the Holm p-value."""

from __future__ import annotations

import pandas as pd
import pytest

from analysis.vision import report, study


def per_seed(lead_random=(0.5, 0.7)) -> pd.DataFrame:
    rows = []
    for i, seed in enumerate((1, 2, 3)):
        for model, acc, lead in (("pretrained", 0.9 + 0.01 * i, 1.0 + 0.1 * i), ("random_init", 0.6 + 0.02 * i, None)):
            rows.append(
                {
                    "seed": seed,
                    "model": model,
                    "overall_accuracy": acc,
                    "steady_state_accuracy": acc + 0.05 + 0.003 * i * i,
                    "new_building_accuracy": acc - 0.1 + 0.01 * (i == 1),
                    "lead_time_mean_s": lead if lead is not None else (list(lead_random) + [0.4])[i],
                }
            )
    return pd.DataFrame(rows)


def test_the_arm_comparison_is_one_holm_family_over_seeds():
    from analysis import stats

    out = study.compare_arms(per_seed())
    assert list(out) == list(study.COMPARED_MEASURES)
    raw = [out[m]["p"] for m in study.COMPARED_MEASURES]
    assert [out[m]["p_holm"] for m in study.COMPARED_MEASURES] == pytest.approx(stats.holm_adjust(raw))
    for r in out.values():
        assert r["family"] == study.COMPARISON_FAMILY and r["family_size"] == 4
        assert r["unit"] == "seeds (paired, same frames)" and r["significant_holm"] == (r["p_holm"] < 0.05)


def test_a_seed_without_a_measured_lead_skips_the_lead_test():
    out = study.compare_arms(per_seed(lead_random=(float("nan"), 0.7)))
    assert "skipped" in out["lead_time_mean_s"] and "[1]" in out["lead_time_mean_s"]["skipped"]
    assert out["lead_time_mean_s"]["unit"] == study.COMPARISON_UNIT and "p_holm" not in out["lead_time_mean_s"]
    assert out["overall_accuracy"]["family_size"] == 3  # the skipped test leaves the family
    table = report.comparison_table(out)
    assert "have no measured lead" in table.loc["lead_time_mean_s", "note"]
    assert report.statistics_lines({"statistics": out})[-1].startswith("mean measured lead time: no test (seed(s) [1]")


def test_the_table_verdict_comes_from_the_adjusted_p_value():
    r = {"test": "paired t-test", "n": 3, "unit": "seeds", "mean_diff": 0.1, "ci95": (0.0, 0.2), "t": 3.0}
    r.update(dof=2, d_z=1.7, family_size=4, family="f")
    table = report.comparison_table({"overall_accuracy": {**r, "p": 0.03, "p_holm": 0.12}})
    assert table.loc["overall_accuracy", "verdict"] == "not significant (Holm)"
    assert table.loc["overall_accuracy", "p"] == 0.03
    lines = report.statistics_lines({"statistics": {"overall_accuracy": {**r, "p": 0.03, "p_holm": 0.12}}})
    assert lines == [
        "Pretrained minus random initialisation (unit: seeds; n = 3): 0 of 4 tests differ after Holm correction "
        "(family f).",
        "overall accuracy: +10.00 percentage points (p = 0.03, Holm p = 0.12: not significant).",
    ]


def test_lead_lines_count_the_kinds_and_the_window_limited_clips():
    lead = {
        "mean": 1.5,
        "sd_over_seeds": 0.2,
        "mean_all": 2.5,
        "n_measured": 4,
        "n_clipped": 3,
        "n_negative": 2,
        "n_missed": 1,
        "n_seeds": 2,
        "window_s": {"max_lead_s": 6.0, "max_lag_s": 3.0},
        "per_transition": [
            {"kind": "clipped", "lead_limit_s": 6.0},
            {"kind": "clipped", "lead_limit_s": 1.4},
            {"kind": "measured", "lead_limit_s": 6.0},
        ],
    }
    (line,) = report.lead_time_lines({"lead_time_s": {"random_init": lead}})
    assert line.startswith(
        "random initialisation (from scratch): 4 of 10 transitions over 2 seeds have a measured lead, mean 1.50 s"
    )
    assert "3 clipped at the window's limit, 2 detected after the transition, 1 missed" in line
    assert "is 2.50 s" in line and "Of the first seed's 2 clipped leads, 1 are limited by the previous change" in line
    none = {**lead, "mean": float("nan"), "n_measured": 0}
    assert "have a measured lead;" in report.lead_time_lines({"lead_time_s": {"pretrained": none}})[0]
    m = {
        "overall_accuracy": {"pretrained": 0.9},
        "steady_state_accuracy": {"pretrained": 0.95},
        "new_building_accuracy": {"pretrained": 0.8},
    }
    assert report.accuracy_lines(m) == [
        "transfer learning (fine-tuned): overall accuracy 90.0 %, steady state 95.0 %; in the new building 80.0 % overall "
        "(-10.0 points against the test subject) (means over seeds)."
    ]
