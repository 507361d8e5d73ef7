"""Agreement rules and metric paths, each with a case that agrees and one that does not."""

from __future__ import annotations

import pytest

from analysis.reference import ReferenceValue
from analysis.reference.metrics import ChapterMetrics, as_number, reduce_numbers, resolve
from analysis.reference.rules import evaluate, fmt


def ref(value=3, *, kind="within_abs", path="x", unit="", profiles=None, metric_extra=None, **rule):
    return ReferenceValue.model_validate(
        {
            "id": "ch5.test",
            "chapter": 5,
            "kind": "info" if kind == "info" else "finding",
            "quantity": "q",
            "value": value,
            "unit": unit,
            "where": {"section": "5.3"},
            "quote": "quoted text",
            "metric": {"chapter": "ch5", "path": path, **(metric_extra or {})},
            "rule": {"kind": kind, "why": "test", **rule},
            "profiles": profiles,
        }
    )


def run(metrics, profile="default"):
    return ChapterMetrics("ch5", "run", "synthetic cohort", profile, metrics)


def agrees(r, metrics, profile="default"):
    return evaluate(r, run(metrics, profile)).agrees


def test_paths_wildcards_alternatives_positions_and_bindings():
    m = {"a": {"cnn": {"MAP1": {"fast": 1, "slow": 2}}, "inst": {"MAP1": {"fast": 3}}}, "l": [10, 20, 30]}
    assert resolve(m, "a.*.MAP1.fast") == [(("cnn",), 1), (("inst",), 3)]
    assert resolve(m, "a.{inst,nope}.*.*") == [(("inst", "MAP1", "fast"), 3)]
    assert resolve(m, "l.#2") == [(("2",), 30)] and resolve(m, "l.1") == [((), 20)]
    assert resolve(m, "a.cnn.#0.#1") == [(("MAP1", "slow"), 2)]
    assert resolve(m, "a.none") == [] and resolve(m, "l.#7") == [] and resolve(m, "a.cnn.MAP1.fast.deeper") == []


def test_numbers_from_metrics():
    assert as_number({"mean": 2.0, "std": 1}) == 2.0 and as_number({"value": 1}) == 1.0
    assert as_number({"d": 4.0, "mean": 1.0}, ["d"]) == 4.0
    assert as_number(True) is None and as_number("3") is None and as_number(float("nan")) is None
    assert reduce_numbers([1, -5, 3], "absmax") == 5 and reduce_numbers([1, 3], "mean") == 2
    with pytest.raises(ValueError, match="no `reduce`"):
        reduce_numbers([1, 2], None)
    assert fmt(None) == "-" and fmt(1.23456, "deg") == "1.235 deg"


@pytest.mark.parametrize(
    ("r", "good", "bad"),
    [
        (ref(3.0, tolerance=0.5), 3.4, 3.6),
        (ref(10.0, kind="within_rel", tolerance=0.1), 10.9, 11.2),
        (ref(0.05, kind="at_most"), 0.05, 0.051),
        (ref(0.85, kind="at_least"), 0.86, 0.84),
        (ref(3, kind="equals"), 3, 4),
    ],
)
def test_numeric_rules(r, good, bad):
    assert agrees(r, {"x": good}) == "yes"
    assert agrees(r, {"x": {"mean": bad, "std": 0.1}}) == "no"


def test_within_sd_uses_the_dissertations_sd():
    r = ReferenceValue.model_validate(
        {
            "id": "ch4.p",
            "chapter": 4,
            "kind": "finding",
            "quantity": "q",
            "value": 0.9,
            "sd": 0.01,
            "unit": "",
            "where": {"section": "4"},
            "quote": "0.9 quoted",
            "metric": {"chapter": "ch4", "path": "x"},
            "rule": {"kind": "within_sd", "why": "t", "k": 2},
        }
    )
    assert evaluate(r, ChapterMetrics("ch4", "run", "s", "default", {"x": 0.919})).agrees == "yes"
    assert evaluate(r, ChapterMetrics("ch4", "run", "s", "default", {"x": 0.921})).agrees == "no"


def test_percent_and_reduce():
    r = ref(95.0, tolerance=2.0, path="acc.*", metric_extra={"percent": True, "reduce": "mean"})
    assert agrees(r, {"acc": {"a": 0.94, "b": 0.96}}) == "yes"
    v = evaluate(r, run({"acc": {"a": 0.90, "b": 0.90}}))
    assert v.agrees == "no" and v.run_value == pytest.approx(90.0)
    # values above 1 are already percentages
    assert agrees(r, {"acc": {"a": 95.5}}) == "yes"


def test_compare_aligns_wildcards_and_needs_every_pair():
    r = ref("cnn > inst", kind="compare", path="rca.cnn.*", op=">", other=["rca.inst.*"])
    assert agrees(r, {"rca": {"cnn": {"M1": 90, "M4": 96}, "inst": {"M1": 80, "M4": 91}}}) == "yes"
    v = evaluate(r, run({"rca": {"cnn": {"M1": 90, "M4": 90}, "inst": {"M1": 80, "M4": 91}}}))
    assert v.agrees == "no" and "M4" in v.detail and v.run_text == "1/2 hold"
    assert agrees(r, {"rca": {"cnn": {"M1": 90}, "inst": {"M9": 80}}}) == "missing"
    alt = ref("a < b", kind="compare", path=["p.a", "a.p"], op="<", other=["p.b|b.p"])
    assert agrees(alt, {"a": {"p": 1}, "b": {"p": 2}}) == "yes"


def test_equivalence_decreasing_difference_and_closeness():
    tost = ref("equivalent", kind="equivalent", path="t")
    assert agrees(tost, {"t": {"p_lower": 0.01, "p_upper": 0.03}}) == "yes"
    assert agrees(tost, {"t": {"p_lower": 0.01, "p_upper": 0.2}}) == "no"
    assert agrees(tost, {"t": {"equivalent": False, "p_max": 0.01}}) == "no"
    assert agrees(tost, {"t": {"mean_diff": 0.1}}) == "missing"
    dec = ref("decreasing", kind="decreasing", path="d")
    assert agrees(dec, {"d": {"10": 5.0, "2": 7.0, "4": {"mean": 6.0}, "stats": {"p": 0.01}}}) == "yes"
    assert agrees(dec, {"d": {"2": 5.0, "10": 5.5}}) == "no"
    assert agrees(dec, {"d": {"2": 5.0}}) == "missing"
    diff = ref(2.0, kind="difference", path="d.10", other="d.40", tolerance=1.0)
    assert agrees(diff, {"d": {"10": 6.0, "40": 4.5}}) == "yes" and agrees(diff, {"d": {"10": 6.0, "40": 5.5}}) == "no"
    close = ref("same", kind="close_to_metric", path="p.50", other="p.100", tolerance=3.0)
    assert (
        agrees(close, {"p": {"50": 6.0, "100": 4.0}}) == "yes" and agrees(close, {"p": {"50": 8.0, "100": 4.0}}) == "no"
    )


def test_argmax_and_confusion_recall():
    am = ref(3, kind="argmax_equals", path="r.*")
    assert agrees(am, {"r": {"hac": {"2": None, "3": 2.0, "4": 1.0}, "km": {"2": 1.0, "3": 1.5}}}) == "yes"
    v = evaluate(am, run({"r": {"hac": {"3": 2.0, "4": 1.0}, "km": {"2": 1.6, "3": 1.5}}}))
    assert v.agrees == "no" and "km: 2" in v.run_text
    cm = ref([[90, 10, 0], [0, 10, 0], [0, 0, 10]], kind="recall_within", path="c", tolerance=5.0)
    named = {
        "rows_actual": ["stair_descent", "flat", "stair_ascent"],
        "columns_predicted": ["flat", "stair_ascent", "stair_descent", "mode_3"],
        "counts": [[0, 0, 10, 0], [88, 12, 0, 0], [0, 10, 0, 0]],
    }
    assert agrees(cm, {"c": named}) == "yes"
    assert agrees(cm, {"c": [[70, 30, 0], [0, 10, 0], [0, 0, 10]]}) == "no"
    assert agrees(cm, {"c": {"rows_actual": ["flat"], "columns_predicted": ["flat"], "counts": [[5]]}}) == "no"
    assert agrees(cm, {"c": "a picture"}) == "missing"


def test_status_not_run_missing_profiles_and_info():
    r = ref(3, kind="equals", path="k")
    assert evaluate(r, None).agrees == "not run"
    assert evaluate(r, ChapterMetrics("ch5", "not run")).agrees == "not run"
    assert evaluate(r, ChapterMetrics("ch5", "unreadable", error="bad json")).agrees == "missing"
    assert agrees(r, {"other": 3}) == "missing"
    assert agrees(r, {"k": "three"}) == "missing"
    full_only = ref(3, kind="equals", path="k", profiles=["full"])
    assert (
        agrees(full_only, {"k": 4}, profile="default") == "n/a" and agrees(full_only, {"k": 4}, profile="full") == "no"
    )
    info = ref(6766, kind="info", path="n")
    v = evaluate(info, run({"n": 1200}))
    assert v.agrees == "n/a" and v.run_text == "1200"
    assert evaluate(info, run({})).run_text == "-"


def test_a_skipped_computation_is_not_applicable_not_missing():
    tost = ref("equivalent", kind="equivalent", path="t.flat")
    v = evaluate(tost, run({"t": {"flat": {"skipped": "fewer than 2 repeats"}}}))
    assert v.agrees == "n/a" and "fewer than 2 repeats" in v.detail
    many = ref(0.5, kind="at_most", path="t.*", metric_extra={"field": ["mean_diff"], "reduce": "absmax"})
    assert agrees(many, {"t": {"flat": {"mean_diff": 0.1}, "champ": {"skipped": "x"}}}) == "n/a"
    assert agrees(many, {"t": {"flat": {"mean_diff": 0.1}, "champ": {"mean_diff": -0.7}}}) == "no"
