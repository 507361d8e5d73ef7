"""Region lookup: points inside, on and just off polygon edges, priorities, height ranges, bad scenes."""

from __future__ import annotations

import json

import numpy as np
import pytest

from analysis.io.errors import DataFormatError
from analysis.localization.regions import OUTSIDE, RegionMap, points_in_polygon
from analysis.synth.course import course_scene

SQUARE = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]


def test_points_on_edges_and_vertices_are_inside_and_just_off_are_not():
    x = np.array([0.5, 0.0, 1.0, 0.5, 0.0, 1.0, 1.0 + 1e-6, -1e-6, 0.5, 0.5])
    y = np.array([0.5, 0.5, 0.5, 1.0, 0.0, 1.0, 0.5, 0.5, 1.0 + 1e-6, -1e-6])
    assert points_in_polygon(x, y, SQUARE).tolist() == [True] * 6 + [False] * 4
    # a tolerance widens the edge
    assert points_in_polygon([1.0 + 1e-6], [0.5], SQUARE, edge_tol_m=1e-5).tolist() == [True]


def test_concave_polygon_uses_the_even_odd_rule():
    u_shape = [[0, 0], [3, 0], [3, 2], [2, 2], [2, 1], [1, 1], [1, 2], [0, 2]]
    assert points_in_polygon([0.5, 1.5, 1.5, 2.5, 1.5], [1.5, 1.5, 0.5, 1.5, 1.0], u_shape).tolist() == [
        True,
        False,
        True,
        True,
        True,
    ]


def test_course_lookup_on_the_floor_plan():
    rm = RegionMap.from_scene(course_scene())
    # floor before the stairs, stair ascent, platform, stair descent, floor, ramp, walkway (W), single step
    x = [0.5, 1.5, 4.0, 6.5, 7.5, 5.0, 3.0, 1.85, 20.0]
    y = [5.0, 5.0, 5.0, 5.0, 5.0, 0.0, 0.0, 0.0, 0.0]
    assert rm.lookup(x, y).tolist() == ["W", "SA", "P", "SD", "W", "R", "W", "SD", OUTSIDE]


def test_shared_edge_goes_to_the_first_region():
    rm = RegionMap.from_scene(course_scene())
    # x = 2.12 is the top edge of the ascent (SA, listed first) and the start of the platform (P)
    assert rm.lookup([2.12, 1.0], [5.0, 5.0]).tolist() == ["SA", "SA"]
    # the path's outer edge y = 5.6 belongs to the stairs; beyond it the floor polygon (W) takes over
    assert rm.lookup([1.5, 1.5], [5.6, 5.6 + 1e-3]).tolist() == ["SA", "W"]


def test_height_ranges_separate_stairs_platform_and_floor():
    rm = RegionMap.from_scene(course_scene())
    x, y = [4.0, 4.0, 4.0, 1.5, 1.5, 1.5], [5.0] * 6
    z = [0.70, 0.0, 0.40, 0.35, 0.76, -0.2]
    # platform at its height; on the floor plan of the platform at z = 0 only the floor polygon matches;
    # half-way up nothing matches; the stairs cover their whole rise but nothing above or below it
    assert rm.lookup(x, y, z).tolist() == ["P", "W", OUTSIDE, "SA", OUTSIDE, OUTSIDE]
    # range ends are inclusive
    assert rm.lookup([4.0, 4.0], [5.0, 5.0], [0.65, 0.75]).tolist() == ["P", "P"]
    # a device 0.4 m above the floor it stands on: offset, and a tolerance for its swing
    assert rm.lookup([4.0], [5.0], [1.1], z_offset_m=0.4).tolist() == ["P"]
    assert rm.lookup([4.0], [5.0], [1.2], z_offset_m=0.4).tolist() == [OUTSIDE]
    assert rm.lookup([4.0], [5.0], [1.2], z_offset_m=0.4, z_tol_m=0.06).tolist() == ["P"]


def test_non_finite_points_are_outside_and_shapes_are_checked():
    rm = RegionMap.from_scene(course_scene())
    assert rm.lookup([np.nan, 0.5], [5.0, 5.0]).tolist() == [OUTSIDE, "W"]
    assert rm.lookup([0.5], [5.0], [np.nan]).tolist() == [OUTSIDE]
    with pytest.raises(ValueError, match="same shape"):
        rm.lookup([0.5, 1.0], [5.0])


@pytest.mark.parametrize(
    ("regions", "where"),
    [
        (None, "key 'regions'"),
        ([{"label": "W", "polygon": SQUARE, "z_min": 0}], "regions[0]"),
        ([{"label": "W", "polygon": [[0, 0], [1, 1]], "z_min": 0, "z_max": 1}], "regions[0].polygon"),
        ([{"label": "W", "polygon": SQUARE, "z_min": 1.0, "z_max": 0.0}], "regions[0].z_min/z_max"),
        ([{"label": "", "polygon": SQUARE, "z_min": 0.0, "z_max": 0.0}], "regions[0].label"),
    ],
)
def test_bad_scene_files_name_the_file_and_place(tmp_path, regions, where):
    path = tmp_path / "bad_scene.json"
    path.write_text(json.dumps({"scene": {} if regions is None else {"regions": regions}}))
    with pytest.raises(DataFormatError) as err:
        RegionMap.from_file(path)
    assert err.value.where == where and "bad_scene.json" in str(err.value)


def test_invalid_json_is_reported_with_its_line(tmp_path):
    path = tmp_path / "scene.json"
    path.write_text('{"scene":\n {"regions": [}')
    with pytest.raises(DataFormatError, match="line 2"):
        RegionMap.from_file(path)
