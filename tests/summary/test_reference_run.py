"""Recording a reference run: the chapter results copied, the provenance and the machine written."""

from __future__ import annotations

import json

import pytest

from analysis.summary import reference_run


def _results(tmp_path):
    src = tmp_path / "results" / "ch4"
    (src / "val_curves").mkdir(parents=True)
    (src / "metrics.json").write_text(
        json.dumps({"profile": "paper", "data_source": "synthetic cohort", "metrics": {"timings_s": {"total_s": 9.0}}})
    )
    (src / "provenance.json").write_text(json.dumps({"git_revision": "abc123"}))
    (src / "val_curves" / "exp1__r0.csv").write_text("step,val_rmse_deg\n1,5.0\n")
    return tmp_path / "results"


def test_record_copies_results_and_writes_the_provenance(tmp_path):
    src = _results(tmp_path)
    out = tmp_path / "ref"
    path = reference_run.record(out, ["ch4"], results_dir=src, stage_seconds={"coordination": 3600.0}, note="n")
    run = json.loads(path.read_text())
    assert run["profile"] == "paper" and run["stage_seconds"] == {"coordination": 3600.0}
    assert run["git_revision"] == "abc123"  # from the chapters' provenance unless given
    assert (
        json.loads(reference_run.record(out, ["ch4"], results_dir=src, git_revision="def456").read_text())[
            "git_revision"
        ]
        == "def456"
    )
    assert run["chapters"]["ch4"] == {
        "profile": "paper",
        "data_source": "synthetic cohort",
        "git_revision": "abc123",
        "timings_s": {"total_s": 9.0},
    }
    assert run["machine"]["logical_cpus"] >= 1
    assert (out / "results" / "ch4" / "val_curves" / "exp1__r0.csv").is_file()
    assert json.loads((out / "results" / "ch4" / "metrics.json").read_text())["profile"] == "paper"
    # a second record replaces the first (no stale curve files)
    (src / "ch4" / "val_curves" / "exp1__r0.csv").unlink()
    reference_run.record(out, ["ch4"], results_dir=src)
    assert not (out / "results" / "ch4" / "val_curves" / "exp1__r0.csv").exists()


def test_record_refuses_a_chapter_that_has_not_run_and_writes_nothing(tmp_path):
    src = _results(tmp_path)
    with pytest.raises(FileNotFoundError, match="ch7"):
        reference_run.record(tmp_path / "ref", ["ch4", "ch7"], results_dir=src)
    assert not (tmp_path / "ref").exists()
    assert reference_run.main(["--out", str(tmp_path / "ref"), "--chapters", "ch9", "--results", str(src)]) == 1
    with pytest.raises(SystemExit):
        reference_run.main(["--out", str(tmp_path / "ref"), "--chapters", "ch4", "--stage-seconds", "x"])
