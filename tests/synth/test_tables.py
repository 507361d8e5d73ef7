"""Tests of the synthetic cohort's data tables (analysis/synth/data/*.yaml) and their loaders."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
import yaml

from analysis.io.errors import DataFormatError
from analysis.synth import buildings, gait_curves
from analysis.synth.tables import DATA_DIR, load_table, number, number_range

TABLES = sorted(DATA_DIR.glob("*.yaml"))
_NUMBER = re.compile(r"(?<![\w.])-?\d+\.\d+(?![\w.])")


def _copy_with(tmp_path: Path, source: Path, old: str, new: str) -> Path:
    text = source.read_text(encoding="utf-8")
    assert old in text
    out = tmp_path / source.name
    out.write_text(text.replace(old, new, 1), encoding="utf-8")
    return out


def test_the_tables_ship_with_the_package():
    assert {p.name for p in TABLES} >= {"buildings.yaml", "layouts.yaml", "gait_curves.yaml"}


@pytest.mark.parametrize("path", TABLES, ids=lambda p: p.name)
def test_floats_are_written_so_that_they_load_exactly(path):
    # every decimal in the table is its float's shortest repr, so text -> float -> text is the identity
    text = "\n".join(line.split("#", 1)[0] for line in path.read_text(encoding="utf-8").splitlines())
    tokens = _NUMBER.findall(text)
    assert tokens
    bad = [t for t in tokens if repr(float(t)) != t and repr(float(t)) != t.rstrip("0")]
    assert not bad, bad


def test_buildings_keep_their_types():
    b = buildings.BUILDINGS["A"]
    assert b["n_steps"] == (9, 11) and all(type(v) is int for v in b["n_steps"])
    assert b["riser_m"] == (0.165, 0.175) and all(type(v) is float for v in b["riser_m"])
    assert list(buildings.BUILDINGS) == ["A", "B", "C", "D"]
    assert buildings.TRAINING_BUILDINGS == ("A", "B", "C") and buildings.GENERALISATION_BUILDING == "D"
    assert buildings.EDGREN_CONE_SPACING_M == 3 * 0.3048 and type(buildings.EDGREN_N_CONES) is int


def test_number_keeps_ints_and_refuses_other_types():
    assert type(number(3, "t.yaml", "n")) is int and type(number(3.0, "t.yaml", "x")) is float
    for bad in (True, "1.0", None):
        with pytest.raises(DataFormatError, match="t.yaml: x: expected a number"):
            number(bad, "t.yaml", "x")
    with pytest.raises(DataFormatError, match="expected an integer"):
        number(2.5, "t.yaml", "x", integer=True)
    with pytest.raises(DataFormatError, match=r"expected \[lo, hi\] with lo <= hi"):
        number_range([2, 1], "t.yaml", "x")


@pytest.mark.parametrize(
    ("old", "new", "message"),
    [
        ("riser_m: [0.165, 0.175]", "riser_m: [0.175, 0.165]", r"buildings\.A\.riser_m: expected \[lo, hi\]"),
        ("n_steps: [9, 11]", "n_steps: [9.0, 11]", r"buildings\.A\.n_steps\[0\]: expected an integer"),
        ("nosing_m: 0.025", "nosing: 0.025", r"buildings\.A: expected keys"),
        ("wall_rgb: [0.90, 0.88, 0.82]", "wall_rgb: [0.90, 0.88]", r"buildings\.A\.style\.wall_rgb: expected a list"),
        ("training_buildings: [A, B, C]", "training_buildings: [A, B, D]", "generalisation_building"),
    ],
)
def test_a_malformed_buildings_table_names_file_and_place(tmp_path, old, new, message):
    path = _copy_with(tmp_path, buildings.BUILDINGS_FILE, old, new)
    with pytest.raises(DataFormatError, match=message) as err:
        buildings.load_buildings(path)
    assert str(err.value).startswith("buildings.yaml: ")


def test_a_malformed_layouts_table_is_refused(tmp_path):
    path = _copy_with(tmp_path, buildings.LAYOUTS_FILE, "n_cones: 5", "n_cones: five")
    with pytest.raises(DataFormatError, match=r"champ\.edgren\.n_cones: expected an integer"):
        buildings.load_layouts(path)


@pytest.mark.parametrize(
    ("old", "new", "message"),
    [
        ("  walk: [0.9, 1.3, 1.8]", "  walk: [0.9, 1.4, 1.8]", r"walk: expected speed nodes \[0.9, 1.4, 1.8\]"),
        ("{joint: jRightElbow, plane: Sagittal", "{joint: jRightElbw, plane: Sagittal", r"stand\.angles_deg\[1\]"),
        ("toe_off: 0.6\n", "toe_off: high\n", r"small_planes\.toe_off: expected a number"),
        ("[[0.0, -1.0], [0.15, -7.0]", "[[0.0, -1.0], [1.15, -7.0]", r"small_planes\.hip_frontal: expected key-point"),
    ],
)
def test_a_malformed_curve_table_names_file_and_place(tmp_path, old, new, message):
    path = _copy_with(tmp_path, gait_curves.CURVES_FILE, old, new)
    with pytest.raises(DataFormatError, match=message) as err:
        gait_curves.load_curves(path)
    assert str(err.value).startswith("gait_curves.yaml: ")


def test_curve_tables_load_as_the_builders_use_them():
    curves = gait_curves.load_curves()
    assert list(curves["walk"]) == [0.9, 1.3, 1.8] and list(curves["run"]) == [2.5, 3.5, 5.0, 6.5]
    assert curves["walk"][1.3]["knee"][0] == (0.0, 5) and type(curves["walk"][1.3]["knee"][0][1]) is int
    assert curves["cadence"]["run_speed_m_s"] == (1.8, 2.5, 3.5, 5.0, 7.0, 9.0)
    assert set(curves["nodes"]) == set(gait_curves.MODES)


def test_load_table_refuses_invalid_yaml(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("a: [1, 2\n", encoding="utf-8")
    with pytest.raises(DataFormatError, match="bad.yaml: file: expected valid YAML"):
        load_table(bad)
    listing = tmp_path / "list.yaml"
    listing.write_text(yaml.safe_dump([1, 2]), encoding="utf-8")
    with pytest.raises(DataFormatError, match="list.yaml: top level: expected a mapping"):
        load_table(listing)
