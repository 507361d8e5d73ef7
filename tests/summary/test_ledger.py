"""The reproduction ledger: statuses, the headline, and every fault that makes `summary check` fail."""

from __future__ import annotations

import copy

import pytest

from analysis import paths
from analysis.reference import ReferenceValuesError, by_id, load_reference_values
from analysis.reference.differences import KnownDifference, load_known_differences
from analysis.summary import __main__ as cli
from analysis.summary.ledger import build_ledger, problems
from analysis.summary.table import build_rows
from tests.summary.fake_results import chapter_metrics, write_results

#: The fake CHAMP ankle PCC (0.9) differs from the dissertation's 0.8318 by more than 0.05.
CHAMP_ANKLE = "ch4.pcc_champ_ankle"


def _diff(**kw) -> KnownDifference:
    base = {
        "id": CHAMP_ANKLE,
        "profiles": ["default"],
        "observed": [0.88, 0.92],
        "cause": "synthetic CHAMP cycles repeat more exactly than a person's",
        "evidence": [{"metric": "ch4:pcc.champ.ankle", "shows": "the correlation on the same held-out subjects"}],
    }
    return KnownDifference.model_validate({**base, **kw})


@pytest.fixture
def rows(tmp_path):
    return build_rows(results_dir=write_results(tmp_path / "results"))


def _status(rows, diffs, profile="default", ident=CHAMP_ANKLE):
    led = build_ledger(rows, diffs, profile=profile)
    return next(lr.status for lr in led.rows if lr.row.ref.id == ident), led


def _messages(led, diffs, tmp_path, **kw):
    return problems(
        led, diffs, results_dir=tmp_path / "results", figures_dir=tmp_path / "figures", project_dir=tmp_path, **kw
    )


def test_a_finding_that_differs_without_an_entry_fails(rows, tmp_path):
    status, led = _status(rows, [])
    assert status == "unexplained"
    assert any(m.startswith(CHAMP_ANKLE) and "without a known difference" in m for m in _messages(led, [], tmp_path))


def test_a_known_difference_inside_its_range_passes(rows, tmp_path):
    status, led = _status(rows, [_diff()])
    assert status == "known difference"
    assert _messages(led, [_diff()], tmp_path) == []


def test_a_value_that_leaves_its_observed_range_fails(rows, tmp_path):
    d = _diff(observed=[0.95, 0.97])
    status, led = _status(rows, [d])
    assert status == "out of range"
    assert any("left the known difference's observed range [0.95, 0.97]" in m for m in _messages(led, [d], tmp_path))


def test_a_known_difference_that_now_agrees_is_stale(tmp_path):
    m = chapter_metrics()
    m["ch4"]["pcc"]["champ"]["ankle"] = {"mean": 0.84, "std": 0.01}
    rows = build_rows(results_dir=write_results(tmp_path / "results", m))
    status, led = _status(rows, [_diff()])
    assert status == "stale"
    assert any("stale" in msg for msg in _messages(led, [_diff()], tmp_path))


def test_a_known_difference_for_another_profile_does_not_excuse_this_one(rows, tmp_path):
    d = _diff(profiles=["full"])
    status, led = _status(rows, [d])
    assert status == "unexplained"
    assert any("wrong profile" in m for m in _messages(led, [d], tmp_path))


def test_results_from_another_profile_fail(tmp_path):
    rows = build_rows(results_dir=write_results(tmp_path / "results", profile="smoke"))
    led = build_ledger(rows, [_diff()], profile="default")
    assert any("written on the smoke profile, checked as default" in m for m in _messages(led, [_diff()], tmp_path))


def test_evidence_that_does_not_resolve_fails(rows, tmp_path):
    d = _diff(
        evidence=[
            {"metric": "ch4:no_such.metric", "shows": "something that is not there"},
            {"figure": "ch4/no_such_figure.png", "shows": "a figure nobody drew"},
        ]
    )
    _, led = _status(rows, [d])
    msgs = _messages(led, [d], tmp_path)
    assert any("evidence metric ch4:no_such.metric" in m for m in msgs)
    assert any("evidence figure figures/ch4/no_such_figure.png" in m for m in msgs)


def test_a_cause_not_yet_demonstrated_is_a_hypothesis_not_an_explanation(rows, tmp_path):
    d = _diff(evidence=[{"issue": 20, "shows": "a cohort with the structure of real people"}])
    status, led = _status(rows, [d])
    assert status == "hypothesised difference"
    todo = _diff(evidence=[{"todo": "a CNN with a shorter window", "shows": "whether the misses go away"}])
    assert _status(rows, [todo])[0] == "hypothesised difference" and "not built yet" in todo.evidence[0].label()
    assert _messages(led, [d], tmp_path) == []  # an entry, so no failure; but not counted as explained
    c = led.counts()
    assert c["hypothesised_difference"] == 1 and c["known_difference"] == 0


def test_headline_counts_findings_only(rows):
    led = build_ledger(rows, [], profile="default")
    c = led.counts()
    values = load_reference_values()
    assert c["n_findings"] == sum(v.kind == "finding" for v in values)
    assert c["calibrated_input"] == sum(v.kind == "calibration" for v in values)
    assert c["by_construction"] == sum(v.kind == "by_construction" for v in values)
    assert led.headline().startswith(
        f"{c['n_reproduced']} of {c['n_findings_judged']} findings reproduced on the default"
    )
    # a calibrated input that agrees is not counted as reproduced, and one that differs is not a failure
    by = {lr.row.ref.id: lr for lr in led.rows}
    assert by["ch4.rom_flat_knee_deg"].status == "calibrated input"


def test_known_differences_refuse_unknown_ids_non_findings_and_duplicates(tmp_path):
    values = load_reference_values()
    f = tmp_path / "k.yaml"
    entry = "- {id: %s, profiles: [default], cause: a cause long enough to read, evidence: [{issue: 18, shows: an epoch sweep of the model}]}\n"
    for ident, msg in (
        ("ch4.nope", "not a reference value"),
        ("ch4.rom_flat_knee_deg", "calibration value, not a finding"),
    ):
        f.write_text("differences:\n  " + entry % ident)
        with pytest.raises(ReferenceValuesError, match=msg):
            load_known_differences(f, values=values)
    f.write_text("differences:\n  " + entry % CHAMP_ANKLE + "  " + entry % CHAMP_ANKLE)
    with pytest.raises(ReferenceValuesError, match="listed twice"):
        load_known_differences(f, values=values)


def test_the_shipped_known_differences_are_well_formed():
    values = by_id(load_reference_values())
    for d in load_known_differences(values=list(values.values())):
        assert values[d.id].kind == "finding"
        assert d.evidence and all(e.shows for e in d.evidence)


def test_check_command_fails_on_each_injected_fault(tmp_path, monkeypatch, capsys):
    from analysis.reference import differences as known

    results = write_results(tmp_path / "results")
    monkeypatch.setattr(paths, "RESULTS_DIR", results)
    monkeypatch.setattr(paths, "FIGURES_DIR", tmp_path / "figures")
    monkeypatch.setattr(paths, "PROJECT_ROOT", tmp_path)
    f = tmp_path / "known.yaml"
    monkeypatch.setattr(known, "DIFFERENCES_FILE", f)

    def write(observed, profiles="[default]"):
        f.write_text(
            "differences:\n"
            f"  - {{id: {CHAMP_ANKLE}, profiles: {profiles}, observed: {observed}, cause: synthetic cycles repeat more "
            "exactly, evidence: [{metric: 'ch4:pcc.champ.ankle', shows: the correlation itself}]}\n"
        )

    write("[0.88, 0.92]")
    assert cli.main(["check", "--profile", "default"]) == 0
    write("[0.95, 0.97]")
    assert cli.main(["check", "--profile", "default"]) == 1
    write("[0.88, 0.92]", profiles="[full]")
    assert cli.main(["check", "--profile", "default"]) == 1
    m = copy.deepcopy(chapter_metrics())
    m["ch4"]["pcc"]["champ"]["ankle"] = {"mean": 0.84, "std": 0.01}
    write("[0.88, 0.92]")
    write_results(results, m)
    assert cli.main(["check", "--profile", "default"]) == 1
    err = capsys.readouterr().err
    assert "observed range" in err and "wrong profile" in err and "stale" in err


def test_the_forest_plot_places_each_finding_against_its_band(rows):
    from analysis.summary.forest import deviation, forest_figure, forest_rows

    led = build_ledger(rows, [], profile="default")
    fr = {r["id"]: r for r in forest_rows(led, reference={"ch7.lag_s": 0.2})}
    assert all(r["status"] in ("reproduced", "unexplained") for r in fr.values())
    # the agreeing findings sit inside their band, the disagreeing one outside
    for r in fr.values():
        inside = (
            abs(r["x"]) <= 1 if r["band"] == "two-sided" else (r["x"] <= 0 if r["band"] == "upper" else r["x"] >= 0)
        )
        assert inside == (r["status"] == "reproduced"), r
    assert fr["ch7.lag_s"]["reference_x"] == deviation(by_id(load_reference_values())["ch7.lag_s"], 0.2)[0] > 0
    assert "ch5.r_ratio_peak_k" not in fr and "ch4.rom_flat_knee_deg" not in fr  # not findings / not numeric
    import matplotlib.pyplot as plt

    fig = forest_figure(led, {"ch7.lag_s": 0.2}, reference_label="full profile")
    try:
        assert len(fig.axes[0].get_yticklabels()) == len(fr)
    finally:
        plt.close(fig)


def test_a_stairs_knee_error_of_90_deg_fails_on_every_profile(tmp_path):
    """The issue's example: with the shipped known differences, a 90 deg stairs knee RMSE never passes."""
    diffs = load_known_differences(values=load_reference_values())
    m = chapter_metrics()
    m["ch4"]["rmse_deg"]["stairs"]["knee"] = {"mean": 90.0, "std": 1.0}
    for profile, status in (("default", "out of range"), ("full", "unexplained")):
        rows = build_rows(results_dir=write_results(tmp_path / profile, m, profile=profile))
        got, led = _status(rows, diffs, profile=profile, ident="ch4.rmse_stairs_knee_deg")
        assert got == status
        assert any(msg.startswith("ch4.rmse_stairs_knee_deg") for msg in _messages(led, diffs, tmp_path / profile))
