"""Scenes: the JSON-serialisable geometry of a place that the head-camera renderer films.

:class:`SceneBuilder` accumulates floors, walls, doors, stair flights, landings, handrails, furniture,
cones and equipment (schema in :mod:`analysis.synth.routes`); :class:`Frame` places a builder's local
(u, v) layout in the world; :func:`flight_steps` gives the explicit solids of a stair flight.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from .buildings import BUILDINGS, HANDRAIL_HEIGHT_M
from .route_model import wrap_angle

__all__ = ["Frame", "SceneBuilder", "flight_steps", "jsonable", "rect"]


def flight_steps(flight: Mapping) -> list[dict]:
    """Explicit solids of a stair flight (a ``scene["stair_flights"]`` entry), one dict per riser i = 1..n.

    ``nosing``: the two end points [left, right] of the nosing edge of step i (at z of step i);
    ``riser_face``: the riser's 4 corners (bottom-left, bottom-right, top-right, top-left), set back by
    ``nosing_m``; ``tread``: the 4 corners of step i's top surface (from its nosing edge to the next riser
    face), ``None`` for i = n, which is the upper landing. Left is to the left of the ascent direction.

    >>> f = {"start": [0, 0, 0], "direction": [1, 0], "n_steps": 2, "riser_m": 0.17, "tread_m": 0.28,
    ...      "width_m": 1.0, "nosing_m": 0.02}
    >>> steps = flight_steps(f)
    >>> [s["z"] for s in steps], steps[0]["nosing"][0], steps[1]["tread"] is None
    ([0.17, 0.34], [0.28, 0.5, 0.17], True)
    """
    s0 = np.asarray(flight["start"], dtype=float)
    d = np.asarray(flight["direction"], dtype=float)
    d = d / np.linalg.norm(d)
    left = np.array([-d[1], d[0]])
    n, r, t = int(flight["n_steps"]), float(flight["riser_m"]), float(flight["tread_m"])
    hw, nz = 0.5 * float(flight["width_m"]), float(flight["nosing_m"])

    def pt(u: float, side: float, z: float) -> list[float]:
        xy = s0[:2] + u * d + side * hw * left
        return [round(float(xy[0]), 9), round(float(xy[1]), 9), round(float(z), 9)]

    out = []
    for i in range(1, n + 1):
        z_top = s0[2] + i * r
        z_bot = z_top - r
        u_nose, u_face = i * t, i * t + nz
        step = {
            "index": i,
            "z": round(float(z_top), 9),
            "nosing": [pt(u_nose, 1, z_top), pt(u_nose, -1, z_top)],
            "riser_face": [pt(u_face, 1, z_bot), pt(u_face, -1, z_bot), pt(u_face, -1, z_top), pt(u_face, 1, z_top)],
            "tread": None,
        }
        if i < n:
            u_back = (i + 1) * t + nz
            step["tread"] = [pt(u_nose, 1, z_top), pt(u_nose, -1, z_top), pt(u_back, -1, z_top), pt(u_back, 1, z_top)]
        out.append(step)
    return out


class Frame:
    """Local (u, v) frame: origin, u axis at heading ``phi``, v to its left; z offset."""

    def __init__(self, x0: float = 0.0, y0: float = 0.0, phi: float = 0.0, z0: float = 0.0):
        self.x0, self.y0, self.phi, self.z0 = float(x0), float(y0), float(phi), float(z0)
        self.c, self.s = round(math.cos(phi), 15), round(math.sin(phi), 15)

    def xy(self, u: float, v: float) -> np.ndarray:
        return np.array([self.x0 + self.c * u - self.s * v, self.y0 + self.s * u + self.c * v])

    def xyz(self, u: float, v: float, z: float = 0.0) -> list[float]:
        x, y = self.xy(u, v)
        return [float(x), float(y), self.z0 + float(z)]

    def vec(self, du: float, dv: float) -> np.ndarray:
        return np.array([self.c * du - self.s * dv, self.s * du + self.c * dv])

    def heading(self, local_heading: float) -> float:
        return wrap_angle(self.phi + local_heading)

    def poly(self, uv: list[tuple[float, float]]) -> list[list[float]]:
        return [self.xy(u, v).tolist() for u, v in uv]


def jsonable(obj):
    if isinstance(obj, Mapping):
        return {str(k): jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple, np.ndarray)):
        return [jsonable(v) for v in obj]
    if isinstance(obj, (bool, np.bool_)):
        return bool(obj)
    if isinstance(obj, (int, np.integer)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        v = round(float(obj), 9)
        return 0.0 if v == 0 else v
    return obj


def rect(x0: float, y0: float, x1: float, y1: float) -> list[list[float]]:
    return [[x0, y0], [x1, y0], [x1, y1], [x0, y1]]


class SceneBuilder:
    def __init__(self, type_: str, building: str):
        self.d: dict = {
            "type": type_,
            "building": building,
            "style": dict(BUILDINGS[building]["style"]),
            "units": "m",
            "axes": "x forward/east, y left/north, z up; headings in rad from +x, counter-clockwise",
            "floors": [],
            "ceilings": [],
            "walls": [],
            "doors": [],
            "stair_flights": [],
            "landings": [],
            "handrails": [],
            "chairs": [],
            "desks": [],
            "cones": [],
            "equipment": [],
            "layout": {},
        }

    def floor(self, fid: str, polygon, z: float, label: str) -> None:
        self.d["floors"].append({"id": fid, "polygon": polygon, "z": z, "label": label})

    def ceiling(self, polygon, z: float) -> None:
        self.d["ceilings"].append({"polygon": polygon, "z": z})

    def wall(self, a, b, z: float, height: float, label: str = "", thickness: float = 0.15) -> int:
        self.d["walls"].append(
            {
                "start": list(a),
                "end": list(b),
                "z_bottom": z,
                "height_m": height,
                "thickness_m": thickness,
                "label": label,
                "doors": [],
            }
        )
        return len(self.d["walls"]) - 1

    def door(
        self, did: str, wall: int, centre_xy, z: float, width: float, facing_xy, *, height: float = 2.1, leaves: int = 1
    ) -> dict:
        door = {
            "id": did,
            "position": [float(centre_xy[0]), float(centre_xy[1]), z],
            "width_m": width,
            "height_m": height,
            "wall": wall,
            "facing": [float(facing_xy[0]), float(facing_xy[1])],
            "leaves": leaves,
            "state": "closed",
        }
        self.d["doors"].append(door)
        self.d["walls"][wall]["doors"].append(did)
        return door

    def handrail(self, points, label: str, ref: str | None = None) -> None:
        self.d["handrails"].append({"points": points, "height_m": HANDRAIL_HEIGHT_M, "label": label, "ref": ref})

    def cone(self, xy, role: str, label: str, height: float = 0.3) -> None:
        n = len(self.d["cones"])
        self.d["cones"].append(
            {
                "id": f"cone{n}",
                "position": [float(xy[0]), float(xy[1]), 0.0],
                "height_m": height,
                "role": role,
                "label": label,
            }
        )

    def side_doors(
        self,
        rng: np.random.Generator,
        wall: int,
        x_from: float,
        x_to: float,
        y_wall: float,
        z: float,
        facing_y: float,
        prefix: str,
        exclude: list[tuple[float, float]] = (),
    ) -> None:
        """Doors along a wall parallel to x (rooms off a corridor), 4-9 m apart, avoiding ``exclude`` ranges."""
        x = x_from + rng.uniform(0.5, 3.0)
        k = 0
        while x < x_to:
            width = round(float(rng.uniform(0.9, 1.0)), 3)
            if all(not (lo - width < x < hi + width) for lo, hi in exclude):
                self.door(f"{prefix}{k}", wall, (x, y_wall), z, width, (0.0, facing_y))
                k += 1
            x += rng.uniform(4.0, 9.0)

    def finish(self) -> dict:
        xs, ys, zs = [], [], []
        for f in self.d["floors"] + self.d["landings"]:
            for x, y in f["polygon"]:
                xs.append(x)
                ys.append(y)
            zs.append(f["z"])
        for w in self.d["walls"]:
            xs += [w["start"][0], w["end"][0]]
            ys += [w["start"][1], w["end"][1]]
            zs += [w["z_bottom"], w["z_bottom"] + w["height_m"]]
        self.d["bounds"] = [min(xs), min(ys), min(zs), max(xs), max(ys), max(zs)] if xs else []
        return jsonable(self.d)
