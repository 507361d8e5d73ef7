"""The fixed layout of the synthetic localisation course (Chapter 3): dimensions, scene and regions.

The course itself (an 8 m x 5 m clockwise loop with a stair ascent, a platform, two descents and a ramp)
is described in :mod:`analysis.synth.course`; this module holds its dimensions (:data:`COURSE`), builds
its scene (:func:`course_scene`, schema of :mod:`analysis.synth.routes` plus ``regions``) and labels
floor points with their region (:func:`region_of`).
"""

from __future__ import annotations

import json
import math

import numpy as np

__all__ = ["COURSE", "REGIONS", "course_scene", "region_of", "region_transitions"]

REGIONS: tuple[str, ...] = ("W", "R", "SA", "P", "SD")

#: Layout numbers (metres).
COURSE: dict[str, float] = {
    "length_m": 8.0,
    "width_m": 5.0,
    "path_half_width_m": 0.6,
    "riser_m": 0.175,
    "tread_m": 0.28,
    "n_steps": 4,
    "stairs_up_x_m": 1.0,  # foot of the ascent on the north side
    "stairs_down_x_m": 5.88,  # top of the descent on the north side
    "ramp_start_x_m": 6.8,  # bottom of the ramp on the south side (walked westward)
    "ramp_end_x_m": 4.0,
    "single_step_x_m": 2.0,  # top edge of the single step on the south side
    "nosing_m": 0.025,
    "handrail_height_m": 0.9,
}


def _levels() -> dict[str, float]:
    r, n = COURSE["riser_m"], int(COURSE["n_steps"])
    return {"floor": 0.0, "platform": n * r, "walkway": r}


def _loop_pieces() -> list[dict]:
    """The loop from the SW corner, clockwise, as pieces (kind, terrain, region, path)."""
    c = COURSE
    L, Wd, r, t, n = c["length_m"], c["width_m"], c["riser_m"], c["tread_m"], int(c["n_steps"])
    zp, zw = _levels()["platform"], _levels()["walkway"]
    x_su = c["stairs_up_x_m"]
    x_top = x_su + n * t
    x_sd = c["stairs_down_x_m"]
    x_sd_foot = x_sd + n * t
    up = [[x_su + i * t, Wd, i * r] for i in range(n + 1)]
    down = [[x_sd + i * t, Wd, zp - i * r] for i in range(n + 1)]
    x_step = c["single_step_x_m"]
    return [
        {
            "kind": "walk",
            "terrain": "flat_corridor",
            "region": "W",
            "path": [[0.0, 0.0, 0.0], [0.0, Wd, 0.0], [x_su, Wd, 0.0]],
        },
        {"kind": "stairs_up", "terrain": "stair_ascent", "region": "SA", "path": up, "ref": "flight_up"},
        {
            "kind": "walk",
            "terrain": "platform",
            "region": "P",
            "path": [[x_top, Wd, zp], [x_sd, Wd, zp]],
            "ref": "platform",
        },
        {"kind": "stairs_down", "terrain": "stair_descent", "region": "SD", "path": down, "ref": "flight_down"},
        {
            "kind": "walk",
            "terrain": "flat_corridor",
            "region": "W",
            "path": [[x_sd_foot, Wd, 0.0], [L, Wd, 0.0], [L, 0.0, 0.0], [c["ramp_start_x_m"], 0.0, 0.0]],
        },
        {
            "kind": "ramp_up",
            "terrain": "ramp_up",
            "region": "R",
            "path": [[c["ramp_start_x_m"], 0.0, 0.0], [c["ramp_end_x_m"], 0.0, zw]],
            "ref": "ramp",
        },
        {
            "kind": "walk",
            "terrain": "flat_corridor",
            "region": "W",
            "path": [[c["ramp_end_x_m"], 0.0, zw], [x_step, 0.0, zw]],
            "ref": "walkway",
        },
        {
            "kind": "stairs_down",
            "terrain": "stair_descent",
            "region": "SD",
            "path": [[x_step, 0.0, zw], [x_step - t, 0.0, 0.0]],
            "ref": "single_step",
        },
        {"kind": "walk", "terrain": "flat_corridor", "region": "W", "path": [[x_step - t, 0.0, 0.0], [0.0, 0.0, 0.0]]},
    ]


def _rect(x0: float, y0: float, x1: float, y1: float) -> list[list[float]]:
    return [[x0, y0], [x1, y0], [x1, y1], [x0, y1]]


def course_scene(seed: int = 0) -> dict:
    """The course as a JSON-serialisable scene (schema of :mod:`analysis.synth.routes` plus ``regions``).

    The layout is fixed (the dissertation's course); ``seed`` is recorded only. ``regions`` lists
    ``{label, polygon, z_min, z_max, ref}`` in priority order (the first that contains a point wins);
    ``loop`` gives the clockwise centre line as pieces.
    """
    c = COURSE
    L, Wd, r, t, n, hw = (
        c["length_m"],
        c["width_m"],
        c["riser_m"],
        c["tread_m"],
        int(c["n_steps"]),
        c["path_half_width_m"],
    )
    lv = _levels()
    zp, zw = lv["platform"], lv["walkway"]
    x_su, x_sd, x_step = c["stairs_up_x_m"], c["stairs_down_x_m"], c["single_step_x_m"]
    x_top, x_sd_foot = x_su + n * t, x_sd + n * t
    x_r0, x_r1 = c["ramp_start_x_m"], c["ramp_end_x_m"]
    north = (Wd - hw, Wd + hw)
    south = (-hw, hw)
    m = 0.05  # height tolerance of the regions
    regions = [
        {
            "label": "SA",
            "ref": "flight_up",
            "polygon": _rect(x_su, north[0], x_top, north[1]),
            "z_min": -m,
            "z_max": zp + m,
        },
        {
            "label": "SD",
            "ref": "flight_down",
            "polygon": _rect(x_sd, north[0], x_sd_foot, north[1]),
            "z_min": -m,
            "z_max": zp + m,
        },
        {
            "label": "SD",
            "ref": "single_step",
            "polygon": _rect(x_step - t, south[0], x_step, south[1]),
            "z_min": -m,
            "z_max": zw + m,
        },
        {"label": "R", "ref": "ramp", "polygon": _rect(x_r1, south[0], x_r0, south[1]), "z_min": -m, "z_max": zw + m},
        {
            "label": "P",
            "ref": "platform",
            "polygon": _rect(x_top, north[0], x_sd, north[1]),
            "z_min": zp - m,
            "z_max": zp + m,
        },
        {
            "label": "W",
            "ref": "walkway",
            "polygon": _rect(x_step, south[0], x_r1, south[1]),
            "z_min": zw - m,
            "z_max": zw + m,
        },
        {
            "label": "W",
            "ref": "floor",
            "polygon": _rect(-hw - 0.5, -hw - 0.5, L + hw + 0.5, Wd + hw + 0.5),
            "z_min": -m,
            "z_max": m,
        },
    ]

    def flight(fid: str, start, direction, z_bottom: float, steps: int) -> dict:
        return {
            "id": fid,
            "start": list(start),
            "direction": list(direction),
            "heading": math.atan2(direction[1], direction[0]),
            "n_steps": steps,
            "riser_m": r,
            "tread_m": t,
            "width_m": 2 * hw,
            "nosing_m": c["nosing_m"],
            "first_nosing": [start[0] + t * direction[0], start[1] + t * direction[1], z_bottom + r],
            "top_nosing": [
                start[0] + steps * t * direction[0],
                start[1] + steps * t * direction[1],
                z_bottom + steps * r,
            ],
            "z_bottom": z_bottom,
            "z_top": z_bottom + steps * r,
            "storey": 0,
            "lane": "course",
        }

    hh = c["handrail_height_m"]
    handrails = []
    for side in (north[0], north[1]):
        pts = [[x_su, side, 0.0], [x_top, side, zp], [x_sd, side, zp], [x_sd_foot, side, 0.0]]
        handrails.append({"points": pts, "height_m": hh, "label": "platform handrail", "ref": "platform"})
    scene = {
        "type": "lab",
        "building": "course",
        "style": {"floor_material": "vinyl", "lighting": "fluorescent"},
        "units": "m",
        "axes": "x forward/east, y left/north, z up; headings in rad from +x, counter-clockwise",
        "seed": int(seed),
        "floors": [
            {
                "id": "floor",
                "polygon": _rect(-hw - 1.0, -hw - 1.0, L + hw + 1.0, Wd + hw + 1.0),
                "z": 0.0,
                "label": "lab floor",
            },
            {"id": "platform", "polygon": _rect(x_top, north[0], x_sd, north[1]), "z": zp, "label": "platform"},
            {"id": "walkway", "polygon": _rect(x_step, south[0], x_r1, south[1]), "z": zw, "label": "raised walkway"},
        ],
        "ceilings": [],
        "walls": [],
        "doors": [],
        "stair_flights": [
            flight("flight_up", [x_su, Wd], [1.0, 0.0], 0.0, n),
            # the descent flight rises westward: its foot is at the east end
            flight("flight_down", [x_sd_foot, Wd], [-1.0, 0.0], 0.0, n),
            flight("single_step", [x_step - t, 0.0], [1.0, 0.0], 0.0, 1),
        ],
        "landings": [],
        "ramps": [
            {
                "id": "ramp",
                "start": [x_r0, 0.0, 0.0],
                "end": [x_r1, 0.0, zw],
                "width_m": 2 * hw,
                "slope": zw / abs(x_r0 - x_r1),
            }
        ],
        "handrails": handrails,
        "chairs": [],
        "desks": [],
        "cones": [],
        "equipment": [],
        "regions": regions,
        "loop": _loop_pieces(),
        "layout": {**{k: float(v) for k, v in COURSE.items()}, **{f"z_{k}_m": v for k, v in lv.items()}},
        "bounds": [-hw - 1.0, -hw - 1.0, 0.0, L + hw + 1.0, Wd + hw + 1.0, zp + hh],
    }
    return json.loads(json.dumps(scene))


def _point_in_polygon(x: np.ndarray, y: np.ndarray, poly: np.ndarray) -> np.ndarray:
    """Even-odd rule, vectorised over points."""
    inside = np.zeros(x.shape, dtype=bool)
    xj, yj = poly[-1]
    for xi, yi in poly:
        cond = (yi > y) != (yj > y)
        with np.errstate(divide="ignore", invalid="ignore"):
            xc = (xj - xi) * (y - yi) / (yj - yi) + xi
        inside ^= cond & (x < xc)
        xj, yj = xi, yi
    return inside


def region_of(x, y, z, scene: dict) -> np.ndarray:
    """Region label (W, R, SA, P, SD; "" outside every region) of floor points, first matching region wins."""
    x, y, z = (np.atleast_1d(np.asarray(a, dtype=float)) for a in (x, y, z))
    out = np.full(x.shape, "", dtype="<U2")
    todo = np.ones(x.shape, dtype=bool)
    for reg in scene["regions"]:
        hit = todo & (z >= reg["z_min"]) & (z <= reg["z_max"])
        if hit.any():
            hit &= _point_in_polygon(x, y, np.asarray(reg["polygon"], dtype=float))
        out[hit] = reg["label"]
        todo &= ~hit
    return out


def region_transitions(labels) -> list[tuple[str, str]]:
    """Successive distinct labels as (from, to) pairs, in order."""
    lab = np.asarray(labels)
    if lab.size == 0:
        return []
    change = np.flatnonzero(lab[1:] != lab[:-1])
    return [(str(lab[i]), str(lab[i + 1])) for i in change]
