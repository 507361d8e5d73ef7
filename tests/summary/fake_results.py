"""Fake chapter metrics in the layouts the chapter issues specify (not a test module).

The numbers are invented for the tests: close to the dissertation's for most
values, and chosen to disagree where a test needs a "no".
"""

from __future__ import annotations

import json
from pathlib import Path

MAPS, SPEEDS = ("MAP1", "MAP4", "MAP8"), ("fast", "comfortable")


def _ms(mean, std=0.1):
    return {"mean": mean, "std": std}


def chapter_metrics() -> dict[str, dict]:
    loc = {
        m: {s: _ms({"MAP1": 0.25, "MAP4": 0.12, "MAP8": 0.10}[m] * (1.1 if s == "fast" else 1.0)) for s in SPEEDS}
        for m in MAPS
    }
    rca = {
        c: {m: {s: (95.0 if c == "cnn" else 88.0) - (6.0 if m == "MAP1" else 0.0) for s in SPEEDS} for m in MAPS}
        for c in ("instantaneous", "cnn")
    }
    te = {c: {m: {s: (0.05 if c == "cnn" else 0.2) for s in SPEEDS} for m in MAPS} for c in ("instantaneous", "cnn")}
    ch3 = {
        "localization_rmse_m": loc,
        "rca_percent": rca,
        "temporal_error_s": te,
        "max_temporal_error_s": {c: {m: {s: 2 * v for s, v in d.items()} for m, d in te[c].items()} for c in te},
        "missed_transitions": {c: {m: {s: 0 for s in SPEEDS} for m in MAPS} for c in te},
    }

    acts = ("flat", "stairs", "champ")
    rmse = {
        "flat": {"ankle": 4.5, "knee": 4.0},
        "stairs": {"ankle": 4.8, "knee": 4.6},
        "champ": {"ankle": 6.5, "knee": 6.2},
    }
    rom = {
        "flat": {"ankle": 45.0, "knee": 70.0},
        "stairs": {"ankle": 70.0, "knee": 95.0},
        "champ": {"ankle": 50.0, "knee": 75.0},
    }
    ch4 = {
        "rmse_deg": {a: {j: _ms(v) for j, v in d.items()} for a, d in rmse.items()},
        "pcc": {a: {j: _ms(0.9 if j == "ankle" else 0.95, 0.01) for j in ("ankle", "knee")} for a in acts},
        "rom_deg": {a: {j: _ms(v) for j, v in d.items()} for a, d in rom.items()},
        "percent_rom_error": {a: {j: _ms(100 * rmse[a][j] / rom[a][j]) for j in ("ankle", "knee")} for a in acts},
        "sensor_tost": {a: {"mean_diff": 0.2, "p_lower": 0.001, "p_upper": 0.002, "ci90": [-0.1, 0.5]} for a in acts},
        "sensor_tost_by_joint": {
            a: {
                j: {"mean_diff": 0.2, "p_lower": 0.001, "p_upper": 0.002, "ci90": [-0.1, 0.5]}
                for j in ("ankle", "knee")
            }
            for a in acts
        },
        "champ_vs_flat": {
            "rmse_deg": {j: {"mean_diff": 2.0, "p": 0.004, "p_holm": 0.008, "n": 10} for j in ("ankle", "knee")}
        },
        "data_subjects_trend": {"mean_diff": -1.1, "p": 0.0004, "n": 10},
        "data_subjects": {"2": _ms(6.0), "4": _ms(5.2), "6": _ms(4.9), "stats": {"p": 0.001}},
        "data_percent": {"25": _ms(5.3), "50": _ms(5.0), "100": _ms(4.9)},
        "ablation_no_knee": {
            a: {"delta_rmse_deg": {"flat": 0.1, "stairs": 0.3, "champ": 0.9}[a], "p": 0.01} for a in acts
        },
    }
    ch5 = {
        "n_cycles": 1500,
        "chosen_k": 3,
        "r_ratio": {"hac": {"2": None, "3": 2.0, "4": 1.2}, "kmedoids": {"2": None, "3": 1.9, "4": 1.3}},
        "silhouette": {"hac": {"2": 0.40, "3": 0.45, "4": 0.30}, "kmedoids": {"2": 0.41, "3": 0.44, "4": 0.3}},
        "external_accuracy": {
            "overall": 0.95,
            "per_class": {"flat": 0.96, "stair_ascent": 0.99, "stair_descent": 0.93},
        },
        "confusion_matrix": {
            "labels": ["flat", "stair_ascent", "stair_descent"],
            "matrix": [[240, 2, 6], [0, 20, 0], [1, 0, 31]],
        },
        "knn_test_accuracy": {"overall": 0.93},
    }
    ch6 = {
        "overall_accuracy": {"pretrained": 0.955, "random_init": 0.94},
        "steady_state_accuracy": {"pretrained": 0.985, "random_init": 0.98},
        "lead_time_s": {
            "pretrained": {"mean": 1.6, "per_transition": [1.2, 2.0, 1.6]},
            "random_init": {"mean": 1.2, "per_transition": [1.0, 1.5, 1.1]},
        },
    }
    ch7 = {
        "input": {
            "realtime": {"rmse_predicted_deg": 8.0, "rmse_actuated_deg": 7.0, "lag_s": 0.04},
            "hd": {"rmse_predicted_deg": 5.0, "rmse_actuated_deg": 6.5, "lag_s": 0.04},
        },
        "lag_s": {"realtime": 0.04, "hd": 0.04, "noise_trained": 0.04},
        "covariate_shift_gap_deg": 11.0,
    }
    return {"ch3": ch3, "ch4": ch4, "ch5": ch5, "ch6": ch6, "ch7": ch7}


def write_results(
    results_dir: Path,
    chapters: dict[str, dict] | None = None,
    *,
    profile: str = "default",
    data_source: str = "synthetic cohort",
) -> Path:
    """Write ``<results_dir>/<chapter>/metrics.json`` (and a provenance.json) for each chapter."""
    for name, metrics in (chapter_metrics() if chapters is None else chapters).items():
        d = results_dir / name
        d.mkdir(parents=True, exist_ok=True)
        (d / "metrics.json").write_text(
            json.dumps({"data_source": data_source, "profile": profile, "metrics": metrics})
        )
        (d / "provenance.json").write_text(
            json.dumps(
                {
                    "chapter": name,
                    "data_source": data_source,
                    "profile": profile,
                    "parameters": {"seed": 1},
                    "written_utc": "2026-01-01T00:00:00",
                }
            )
        )
    return results_dir
