"""The summary table on chapter metrics in the issues' layouts, the check's exit codes, determinism."""

from __future__ import annotations

import copy
import json

import pytest

from analysis import paths
from analysis.params import ParameterError, validate_section
from analysis.summary import __main__ as cli
from analysis.summary.table import build_rows, counts, metrics_of, to_markdown
from tests.summary.fake_results import chapter_metrics, write_results


@pytest.fixture
def results(tmp_path):
    return write_results(tmp_path / "results")


def test_every_value_resolves_on_metrics_in_the_issues_layouts(results):
    rows = build_rows(results_dir=results)
    assert not [(r.ref.id, r.verdict.detail) for r in rows if r.agrees in ("missing", "not run")]
    c = counts(rows)
    assert c["n_values"] == len(rows) and c["n_agree"] > 50
    by = {r.ref.id: r for r in rows}
    # the fake PCC of the CHAMP ankle (0.9) is 0.068 from the dissertation's 0.8318: outside 0.05
    assert by["ch4.pcc_champ_ankle"].agrees == "no"
    assert by["ch4.more_subjects_gain_deg"].agrees == "n/a"  # full profile only
    assert by["ch5.external_accuracy_percent"].verdict.run_text == "95%"
    assert all(r.data_source == "synthetic cohort" and r.profile == "default" for r in rows if r.ref.metric)


def test_chapters_that_have_not_run_show_as_not_run(tmp_path):
    m = chapter_metrics()
    results = write_results(tmp_path / "r", {"ch5": m["ch5"]})
    rows = build_rows(results_dir=results)
    status = {r.ref.metric.chapter: set() for r in rows if r.ref.metric}
    for r in rows:
        if r.ref.metric:
            status[r.ref.metric.chapter].add(r.agrees)
    assert status["ch3"] == status["ch6"] == {"not run"} and "not run" not in status["ch5"]


def test_markdown_shows_each_values_kind_and_status(results):
    rows = build_rows(results_dir=results)
    md = to_markdown(rows, statuses={"ch4.pcc_champ_ankle": "unexplained"})
    line = next(x for x in md.splitlines() if x.startswith("| ch4.pcc_champ_ankle |"))
    assert "| finding |" in line and "| unexplained |" in line
    assert "| calibration |" in next(x for x in md.splitlines() if x.startswith("| ch4.rom_flat_knee_deg |"))


def test_summary_metrics_are_deterministic_and_follow_the_inputs(results):
    a = metrics_of(build_rows(results_dir=results))
    assert a == metrics_of(build_rows(results_dir=results))
    json.dumps(a)
    assert (
        a["this_run"]["ch5.knn_test_accuracy_percent"] == 93
        and a["agreement"]["ch5.knn_test_accuracy_percent"] == "yes"
    )
    m = copy.deepcopy(chapter_metrics())
    m["ch5"]["knn_test_accuracy"]["overall"] = 0.8
    b = metrics_of(build_rows(results_dir=write_results(results.parent / "other", m)))
    assert b["agreement"]["ch5.knn_test_accuracy_percent"] == "no" and b["n_disagree"] == a["n_disagree"] + 1


def test_check_command_exit_codes(results, monkeypatch, capsys, tmp_path):
    from analysis.reference import differences as known

    empty = tmp_path / "none.yaml"
    empty.write_text("differences: []\n")
    monkeypatch.setattr(known, "DIFFERENCES_FILE", empty)
    monkeypatch.setattr(paths, "RESULTS_DIR", results)
    assert cli.main(["check", "--profile", "default"]) == 1
    err = capsys.readouterr().err
    assert "FAIL ch4.pcc_champ_ankle:" in err and "differs without a known difference" in err
    m = chapter_metrics()
    m["ch4"]["pcc"]["champ"]["ankle"] = {"mean": 0.84, "std": 0.01}
    write_results(results, m)
    assert cli.main(["check", "--profile", "default"]) == 0
    assert "findings reproduced on the default profile" in capsys.readouterr().out
    write_results(results, {"ch3": {}})  # a chapter that stopped writing its values
    assert cli.main(["check", "--profile", "default"]) == 1
    assert "missing" in capsys.readouterr().err


def test_summary_params_have_no_list_of_excuses_any_more():
    with pytest.raises(ParameterError, match="allowed_disagreements"):
        validate_section("summary", {"allowed_disagreements": {"ch5.chosen_k": "K=4 here"}}, profile="smoke")
    with pytest.raises(ParameterError, match="reason"):
        validate_section("summary", {"nondeterministic": {"ch5.timings_s": " "}}, profile="smoke")


def test_diff_command_finds_every_changed_value(tmp_path, capsys):
    a = write_results(tmp_path / "a")
    b = write_results(tmp_path / "b")
    assert cli.main(["diff", str(a), str(b)]) == 0
    m = chapter_metrics()
    m["ch6"]["lead_time_s"]["pretrained"]["per_transition"][1] = 2.5
    m["ch7"]["lag_s"]["hd"] = 0.04 * (1 + 1e-9)
    write_results(b, m)
    assert cli.main(["diff", str(a), str(b)]) == 1
    out = capsys.readouterr().out
    assert "ch6: metrics.lead_time_s.pretrained.per_transition: [1.2, 2.0, 1.6] != [1.2, 2.5, 1.6]" in out
    assert "ch7: metrics.lag_s.hd" in out
    assert cli.main(["diff", str(a), str(b), "--rel-tol", "1e-6"]) == 1  # the lead time still differs
    (b / "ch3" / "metrics.json").unlink()
    assert cli.main(["diff", str(a), str(b)]) == 1 and "ch3: <file>" in capsys.readouterr().out


def test_diff_known_leaves_out_the_listed_nondeterministic_metrics(tmp_path, capsys):
    a = write_results(tmp_path / "a")
    m = chapter_metrics()
    m["ch5"]["timings_s"] = {"total": 3.0}
    m["ch7"]["latency_ms"] = {"p50": 0.2}
    write_results(tmp_path / "b", m)
    from analysis.summary.compare import diff_results

    known = validate_section("summary", None, profile="default").nondeterministic
    assert "ch5.timings_s" in known and all(reason.strip() for reason in known.values())
    assert {c: [k for k, _, _ in d] for c, d in diff_results(a, tmp_path / "b").items()} == {
        "ch5": ["metrics.timings_s.total"],
        "ch7": ["metrics.latency_ms.p50"],
    }
    assert diff_results(a, tmp_path / "b", known=known) == {}
    assert cli.main(["diff", "--known", str(a), str(tmp_path / "b")]) == 0
    m["ch5"]["chosen_k"] = 4
    write_results(tmp_path / "b", m)
    assert cli.main(["diff", "--known", str(a), str(tmp_path / "b")]) == 1
    assert "ch5: metrics.chosen_k: 3 != 4" in capsys.readouterr().out
