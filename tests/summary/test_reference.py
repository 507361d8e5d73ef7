"""The dissertation's values: complete, traceable to the text, each used once by the summary table."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
import yaml

from analysis.paths import PROJECT_ROOT
from analysis.reference import (
    VALUES_FILE,
    ReferenceValuesError,
    by_id,
    load_reference_values,
    normalise_text,
)
from analysis.summary.table import build_rows, to_markdown

DISSERTATION = PROJECT_ROOT.parent / "shared" / "reference" / "dissertation.txt"
VALUES = load_reference_values()


def test_ids_are_unique_and_every_results_chapter_is_covered():
    ids = [v.id for v in VALUES]
    assert len(ids) == len(set(ids))
    assert {v.chapter for v in VALUES} == {3, 4, 5, 6, 7}
    assert all(v.id.startswith(f"ch{v.chapter}.") for v in VALUES)
    assert {v.metric.chapter for v in VALUES if v.metric} == {"ch3", "ch4", "ch5", "ch6", "ch7"}


@pytest.mark.parametrize(
    ("ident", "value"),
    [
        ("ch3.cnn_rca_percent", 96),
        ("ch3.cnn_max_temporal_error_fast_s", 0.11),
        ("ch3.localization_rmse_map8_fast_m", 0.11),
        ("ch4.pcc_champ_ankle", 0.8318),
        ("ch4.rmse_flat_ankle_deg", 4.99),
        ("ch4.percent_rom_champ_ankle", 14.8),
        ("ch5.chosen_k", 3),
        ("ch5.external_accuracy_percent", 95),
        ("ch5.knn_test_accuracy_percent", 94),
        ("ch6.overall_accuracy_pretrained_percent", 96.6),
        ("ch6.steady_state_accuracy_pretrained_percent", 99.5),
        ("ch6.overall_accuracy_random_init_percent", 95.7),
        ("ch6.steady_state_accuracy_random_init_percent", 99.14),
        ("ch6.lead_time_pretrained_s", 1.8),
        ("ch6.lead_time_random_init_s", 1.08),
        ("ch7.rmse_predicted_realtime_deg", 17.62),
        ("ch7.rmse_actuated_realtime_deg", 10.38),
        ("ch7.lag_s", 0.05),
        ("ch4.benchtop_predicted_knee_rmse_deg", 5.62),
        ("ch4.benchtop_actuated_knee_rmse_deg", 7.38),
    ],
)
def test_the_headline_values_the_issue_lists_are_there(ident, value):
    assert by_id(VALUES)[ident].value == value


def test_tables_are_complete():
    kinds = {"pcc": 6, "rmse": 6, "rom": 6, "percent_rom": 6, "table62": 14}
    for prefix, n in kinds.items():
        got = [v for v in VALUES if re.match(rf"ch[46]\.{prefix}_(flat|stairs|champ|[a-g])_", v.id)]
        assert len(got) == n, prefix
    assert all(v.sd is not None for v in VALUES if re.match(r"ch4\.pcc_(flat|stairs|champ)_", v.id))
    assert by_id(VALUES)["ch5.confusion_matrix"].value == [[256, 0, 2], [0, 18, 0], [1, 0, 33]]


@pytest.mark.skipif(not DISSERTATION.is_file(), reason=f"dissertation text not found at {DISSERTATION}")
def test_every_quote_is_verbatim_in_the_dissertation_and_holds_its_number():
    text = normalise_text(DISSERTATION.read_text(encoding="utf-8"))
    for v in VALUES:
        assert normalise_text(v.quote) in text, f"{v.id}: quote not found in the dissertation"
        if v.derived is not None:
            assert normalise_text(v.also_quote) in text, f"{v.id}: also_quote not found in the dissertation"
            for term in v.derived.replace("-", " ").replace("+", " ").split():
                assert term in v.quote + v.also_quote, f"{v.id}: {term} (of {v.derived}) not in its quotes"
        elif isinstance(v.value, (int, float)) and v.value != 0:
            forms = {str(v.value), f"{v.value:g}", f"{v.value:.2f}", str(round(v.value * 1000))}
            assert any(f in v.quote for f in forms), f"{v.id}: {v.value} not in its quote"


def test_every_value_is_used_once_by_the_table_with_its_reported_value():
    rows = build_rows(results_dir=Path("/nonexistent-results"))
    assert [r.ref.id for r in rows] == [v.id for v in VALUES]
    md = to_markdown(rows)
    table_lines = [line for line in md.splitlines() if line.startswith("| ch")]
    assert len(table_lines) == len(VALUES)
    for v, line in zip(VALUES, table_lines, strict=True):
        assert line.startswith(f"| {v.id} |") and v.display_value().replace("|", "\\|") in line


def test_the_values_are_typed_only_in_the_yaml():
    """No dissertation number is repeated in the summary's code (the table reads the yaml)."""
    code = "\n".join(p.read_text() for p in (PROJECT_ROOT / "analysis" / "summary").glob("*.py"))
    distinctive = {str(v.value) for v in VALUES if isinstance(v.value, float) and len(str(v.value)) >= 4}
    distinctive -= {"0.05"}  # also the conventional alpha of the TOST rule
    assert distinctive and not [x for x in distinctive if re.search(rf"(?<![\d.]){re.escape(x)}(?![\d])", code)]


def _write(tmp_path, entries) -> Path:
    p = tmp_path / "values.yaml"
    p.write_text(yaml.safe_dump({"values": entries}))
    return p


def _entry(**over):
    e = {
        "id": "ch5.k",
        "chapter": 5,
        "kind": "finding",
        "quantity": "K",
        "value": 3,
        "unit": "",
        "where": {"section": "5.3"},
        "quote": "K=3 chosen",
        "metric": {"chapter": "ch5", "path": "chosen_k"},
        "rule": {"kind": "equals", "why": "int"},
    }
    e.update(over)
    return e


def test_loader_names_file_entry_and_problem(tmp_path):
    assert load_reference_values(_write(tmp_path, [_entry()]))[0].metric.path == ["chosen_k"]
    with pytest.raises(
        ReferenceValuesError, match=r"values\.yaml: values\[0\] \(ch5\.k\): rule: .*unknown rule kind 'close'"
    ):
        load_reference_values(_write(tmp_path, [_entry(rule={"kind": "close", "why": "x"})]))
    with pytest.raises(ReferenceValuesError, match=r"values\[1\] \(ch5\.k\).*needs `metric`"):
        load_reference_values(_write(tmp_path, [_entry(id="ch5.a"), _entry(metric=None)]))
    with pytest.raises(ReferenceValuesError, match="duplicate ids"):
        load_reference_values(_write(tmp_path, [_entry(), _entry()]))
    with pytest.raises(ReferenceValuesError, match="needs \\['tolerance'\\]"):
        load_reference_values(_write(tmp_path, [_entry(rule={"kind": "within_abs", "why": "x"})]))
    with pytest.raises(ReferenceValuesError, match="cannot read"):
        load_reference_values(tmp_path / "absent.yaml")


def test_the_packaged_file_is_the_default():
    assert VALUES_FILE.is_file() and VALUES_FILE.parent.name == "reference"


def test_comparison_table_lists_only_the_chapters_values_and_judges_them():
    from analysis.reference import comparison_table, load_reference_values

    values = load_reference_values()
    ch5 = [v.id for v in values if v.metric is not None and v.metric.chapter == "ch5"]
    agree = comparison_table("ch5", {"knn_test_accuracy": {"overall": 0.93}}, profile="default")
    assert list(agree["id"]) == ch5
    assert agree.set_index("id").loc["ch5.knn_test_accuracy_percent", "agrees"] == "yes"
    differ = comparison_table("ch5", {"knn_test_accuracy": {"overall": 0.80}}, profile="default")
    assert differ.set_index("id").loc["ch5.knn_test_accuracy_percent", "agrees"] == "no"
    # values the metrics lack are reported as missing, never silently dropped
    assert (differ["agrees"] == "missing").sum() >= len(ch5) - 5


def test_reference_values_name_results_keys_of_the_chapter_table():
    import pytest
    from pydantic import ValidationError

    from analysis.reference import MetricSpec

    MetricSpec(chapter="ch4", path="x")
    with pytest.raises(ValidationError, match="chapter table"):
        MetricSpec(chapter="ch9", path="x")
