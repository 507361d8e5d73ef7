"""The buildings and layout tables of the synthetic routes, read from ``data/buildings.yaml`` and
``data/layouts.yaml`` (see those files for the sources of every number).

Examples
--------
>>> GENERALISATION_BUILDING, TRAINING_BUILDINGS, BUILDINGS["A"]["n_steps"]
('D', ('A', 'B', 'C'), (9, 11))
>>> round(EDGREN_CONE_SPACING_M, 4), HANDRAIL_HEIGHT_M
(0.9144, 0.9)
"""

from __future__ import annotations

from pathlib import Path

from ..io.errors import DataFormatError
from .tables import DATA_DIR, load_table, mapping, number, number_range, numbers

__all__ = [
    "BUILDINGS",
    "BUILDINGS_FILE",
    "GENERALISATION_BUILDING",
    "LAYOUTS_FILE",
    "TRAINING_BUILDINGS",
    "load_buildings",
    "load_layouts",
]

BUILDINGS_FILE: Path = DATA_DIR / "buildings.yaml"
LAYOUTS_FILE: Path = DATA_DIR / "layouts.yaml"

_RANGES = ("riser_m", "tread_m", "flight_width_m", "well_m", "corridor_width_m", "ceiling_m")
_STYLE_KEYS = (
    "wall_rgb",
    "floor_material",
    "floor_rgb",
    "stair_material",
    "nosing_rgb",
    "handrail_material",
    "door_rgb",
    "lighting",
)


def load_buildings(path: Path = BUILDINGS_FILE) -> tuple[dict[str, dict], str, tuple[str, ...]]:
    """``(buildings, generalisation building, training buildings)`` from a buildings table.

    Each building maps ``description`` (str), the ranges ``riser_m``, ``tread_m``, ``flight_width_m``,
    ``well_m``, ``corridor_width_m``, ``ceiling_m`` (``(lo, hi)`` floats), ``n_steps`` (``(lo, hi)``
    ints), ``nosing_m`` (float) and ``style`` (RGB lists and material / lighting names).
    """
    top = load_table(path)
    top = mapping(top, path, "top level", ("generalisation_building", "training_buildings", "buildings"))
    table = mapping(top["buildings"], path, "buildings")
    out: dict[str, dict] = {}
    for bid, raw in table.items():
        where = f"buildings.{bid}"
        b = mapping(raw, path, where, ("description", *_RANGES, "n_steps", "nosing_m", "style"))
        if not isinstance(b["description"], str):
            raise DataFormatError(path.name, f"{where}.description", "a string", repr(b["description"]))
        entry: dict = {"description": b["description"]}
        for key in _RANGES[:2]:
            entry[key] = number_range(b[key], path, f"{where}.{key}")
        entry["n_steps"] = number_range(b["n_steps"], path, f"{where}.n_steps", integer=True)
        for key in _RANGES[2:4]:
            entry[key] = number_range(b[key], path, f"{where}.{key}")
        entry["nosing_m"] = number(b["nosing_m"], path, f"{where}.nosing_m")
        for key in _RANGES[4:]:
            entry[key] = number_range(b[key], path, f"{where}.{key}")
        style = mapping(b["style"], path, f"{where}.style", _STYLE_KEYS)
        entry["style"] = {key: _style_value(style, key, path, where) for key in _STYLE_KEYS}
        out[str(bid)] = entry
    gen = top["generalisation_building"]
    training = top["training_buildings"]
    if not isinstance(training, list) or not training or any(t not in out for t in training):
        raise DataFormatError(path.name, "training_buildings", f"a list of ids of {sorted(out)}", repr(training))
    if gen not in out or gen in training:
        raise DataFormatError(path.name, "generalisation_building", "an id of buildings not in training", repr(gen))
    return out, str(gen), tuple(str(t) for t in training)


def _style_value(style: dict, key: str, path: Path, where: str):
    value = style[key]
    if key.endswith("_rgb"):
        rgb = numbers(value, path, f"{where}.style.{key}", 3)
        if not all(0.0 <= v <= 1.0 for v in rgb):
            raise DataFormatError(path.name, f"{where}.style.{key}", "RGB values in [0, 1]", repr(value))
        return list(rgb)
    if not isinstance(value, str):
        raise DataFormatError(path.name, f"{where}.style.{key}", "a name", repr(value))
    return value


def load_layouts(path: Path = LAYOUTS_FILE) -> dict:
    """The layout table (CHAMP courses, classroom furniture, walker timings), checked, as a nested dict."""
    top = mapping(load_table(path), path, "top level", ("foot_m", "champ", "classroom", "walker"))
    champ = mapping(top["champ"], path, "champ", ("edgren", "illinois", "ttest", "rest_s"))
    ed = mapping(champ["edgren"], path, "champ.edgren", ("cone_spacing_ft", "n_cones", "test_s"))
    il = mapping(champ["illinois"], path, "champ.illinois", ("length_m", "width_m", "cone_spacing_m"))
    tt = mapping(champ["ttest"], path, "champ.ttest", ("forward_ft", "side_ft", "touch_offset_m"))
    cl = mapping(
        top["classroom"],
        path,
        "classroom",
        ("desk_m", "chair_m", "chair_back_m", "n_rows", "n_columns", "turn_radius_m", "chair_clearance_m"),
    )
    wk = mapping(
        top["walker"], path, "walker", ("stop_duration_s", "door_duration_s", "door_standoff_m", "handrail_height_m")
    )
    return {
        "foot_m": number(top["foot_m"], path, "foot_m"),
        "champ": {
            "edgren": {
                "cone_spacing_ft": number(ed["cone_spacing_ft"], path, "champ.edgren.cone_spacing_ft", integer=True),
                "n_cones": number(ed["n_cones"], path, "champ.edgren.n_cones", integer=True),
                "test_s": number(ed["test_s"], path, "champ.edgren.test_s"),
            },
            "illinois": {
                k: number(il[k], path, f"champ.illinois.{k}") for k in ("length_m", "width_m", "cone_spacing_m")
            },
            "ttest": {
                "forward_ft": number(tt["forward_ft"], path, "champ.ttest.forward_ft", integer=True),
                "side_ft": number(tt["side_ft"], path, "champ.ttest.side_ft", integer=True),
                "touch_offset_m": number(tt["touch_offset_m"], path, "champ.ttest.touch_offset_m"),
            },
            "rest_s": number_range(champ["rest_s"], path, "champ.rest_s"),
        },
        "classroom": {
            "desk_m": numbers(cl["desk_m"], path, "classroom.desk_m", 2),
            "chair_m": numbers(cl["chair_m"], path, "classroom.chair_m", 2),
            "chair_back_m": number(cl["chair_back_m"], path, "classroom.chair_back_m"),
            "n_rows": number(cl["n_rows"], path, "classroom.n_rows", integer=True),
            "n_columns": number(cl["n_columns"], path, "classroom.n_columns", integer=True),
            "turn_radius_m": number(cl["turn_radius_m"], path, "classroom.turn_radius_m"),
            "chair_clearance_m": number(cl["chair_clearance_m"], path, "classroom.chair_clearance_m"),
        },
        "walker": {
            "stop_duration_s": number_range(wk["stop_duration_s"], path, "walker.stop_duration_s"),
            "door_duration_s": number_range(wk["door_duration_s"], path, "walker.door_duration_s"),
            "door_standoff_m": number(wk["door_standoff_m"], path, "walker.door_standoff_m"),
            "handrail_height_m": number(wk["handrail_height_m"], path, "walker.handrail_height_m"),
        },
    }


#: Per building: ranges (lo, hi) the geometry is drawn from, and the look (``data/buildings.yaml``).
BUILDINGS, GENERALISATION_BUILDING, TRAINING_BUILDINGS = load_buildings()

_L = load_layouts()
FOOT_M: float = _L["foot_m"]
EDGREN_CONE_SPACING_M: float = _L["champ"]["edgren"]["cone_spacing_ft"] * FOOT_M
EDGREN_N_CONES: int = _L["champ"]["edgren"]["n_cones"]
EDGREN_TEST_S: float = _L["champ"]["edgren"]["test_s"]
ILLINOIS_LENGTH_M: float = _L["champ"]["illinois"]["length_m"]
ILLINOIS_WIDTH_M: float = _L["champ"]["illinois"]["width_m"]
ILLINOIS_CONE_SPACING_M: float = _L["champ"]["illinois"]["cone_spacing_m"]
TTEST_FORWARD_M: float = _L["champ"]["ttest"]["forward_ft"] * FOOT_M  # 10 yd = 9.144 m
TTEST_SIDE_M: float = _L["champ"]["ttest"]["side_ft"] * FOOT_M  # 5 yd = 4.572 m
TTEST_TOUCH_OFFSET_M: float = _L["champ"]["ttest"]["touch_offset_m"]
CHAMP_REST_S: tuple[float, float] = _L["champ"]["rest_s"]
CLASSROOM: dict = _L["classroom"]
TURN_RADIUS_M: float = CLASSROOM["turn_radius_m"]
CHAIR_CLEARANCE_M: float = CLASSROOM["chair_clearance_m"]
STOP_DURATION_S: tuple[float, float] = _L["walker"]["stop_duration_s"]
DOOR_DURATION_S: tuple[float, float] = _L["walker"]["door_duration_s"]
DOOR_STANDOFF_M: float = _L["walker"]["door_standoff_m"]
HANDRAIL_HEIGHT_M: float = _L["walker"]["handrail_height_m"]
del _L
