"""Routes and scenes of the deterministic synthetic motion-capture cohort.

A *route* is what one synthetic trial walks: a list of :class:`Segment` (level
walking, stair ascent/descent, stops, door openings, side steps, runs, backward
walking, treadmill) whose ``path`` polylines give the floor point under the
pelvis, inside a *scene*: a JSON-serialisable, geometrically complete
description of the place (floors, walls, doors, stair flights with nosings,
landings, handrails, chairs, desks, cones, equipment) that the head-camera
renderer films. :func:`route_for_activity` builds the route of an activity for a
target duration from a random generator; the same seed gives the same route.

Conventions
-----------
Metres; x forward/east, y left/north, z up; headings in radians from +x,
counter-clockwise. A segment's ``path`` is the (k, 3) polyline of the ground
point under the pelvis; consecutive segments share their end/start point
exactly. :func:`path_position` parametrises a path by its polyline arc length
(3-D, so on stairs along the pitch line) and rounds its corners, so the heading
is continuous and its rate bounded (<= 4 rad/m at sharp corners, ~1/R on the
sampled arcs of radius R >= 0.4 m the routes are made of). Body heading =
path heading + ``facing``; it is continuous across consecutive moving segments
(side steps and backward runs reverse the path, not the body). Stationary
segments (``stop``, ``door``, ``treadmill``) have a 1-point path, a
``duration_s`` and an absolute body ``heading`` (for a door: facing the door).

Durations: a path-driven segment lasts ``length_m() / (preferred speed x
speed_factor)`` (:func:`segment_duration_s`); the route is filled to the target
at the ``preferred_speed_m_s`` given (one number for every kind, or a mapping
kind -> speed), so a generator that walks stairs or runs at other speeds will
produce another total.

Scene schema (all lists present in every scene, possibly empty)
----------------------------------------------------------------
``type``        corridor | classroom | stairwell | building | gym | lab
``building``    building id (``"A"``, ``"B"``, ``"C"``; ``"D"`` =
                :data:`GENERALISATION_BUILDING`, only when forced), ``style``
                its look (colours, materials, lighting) for the renderer.
``floors``      ``{id, polygon: [[x, y], ...], z, label}`` walkable horizontal
                slabs (corridors, rooms, the treadmill belt); ``ceilings`` the
                same for ceilings.
``walls``       ``{start: [x, y], end: [x, y], z_bottom, height_m, thickness_m,
                label, doors: [door ids]}``: vertical wall centre-lines; the
                doors listed are openings cut in them.
``doors``       ``{id, position: [x, y, z] (centre of the opening at floor
                level), width_m, height_m, wall (index into walls), facing:
                [nx, ny] (unit normal towards the side the route approaches
                from), leaves (1 or 2), state}``.
``stair_flights`` ``{id, start, direction: [dx, dy], heading, n_steps, riser_m,
                tread_m, width_m, nosing_m, first_nosing, top_nosing, z_bottom,
                z_top, storey, lane}``. ``start`` is the foot of the pitch line
                on the lower level, one going in front of the first nosing; the
                nosing (front edge) of step i = 1..n is at ``start + i * (tread *
                direction, riser)``; step n is the upper landing, so a flight
                has n risers and n - 1 treads of its own. Each riser face is set
                back by ``nosing_m`` behind its nosing edge. ``flight_steps``
                gives the explicit solids. An ascent segment's path is exactly
                the n + 1 points start, nosing 1, ..., nosing n (z rises by a
                riser per tread); a descent segment is the same reversed.
``landings``    ``{id, polygon, z, kind: floor|mid, storey}`` stairwell slabs.
``handrails``   ``{points: [[x, y, z], ...], height_m: 0.9, label, ref}``: the
                points follow the walking surface (the nosing line on flights),
                the rail top is ``height_m`` above them.
``chairs``/``desks`` ``{id, position: [x, y, z], footprint: [length, width]
                (along / across ``yaw``), yaw (direction a sitter faces),
                height_m (backrest top / desk top), seat_height_m (chairs),
                role}``.
``cones``       ``{id, position: [x, y, z], height_m, role, label}``.
``equipment``   treadmill ``{type, position, heading, belt_length_m,
                belt_width_m, deck_height_m, handrail_height_m}``, whiteboard.
``layout``      the main dimensions (corridor, classroom lanes, stairwell,
                CHAMP course) as drawn from the rng.
``bounds``      ``[xmin, ymin, zmin, xmax, ymax, zmax]`` of floors and walls.

Examples
--------
>>> import numpy as np
>>> route = route_for_activity("treadmill", 120.0, np.random.default_rng(0))
>>> [s.kind for s in route.segments], route.segments[0].duration_s
(['treadmill'], 120.0)
>>> Route.from_json(route.to_json()) == route
True
>>> corner = np.array([[0.0, 0, 0], [2, 0, 0], [2, 2, 0]])
>>> pos, heading = path_position(corner, np.array([0.0, 2.0, 4.0]))
>>> np.round(pos, 3).tolist(), np.round(heading, 3).tolist()
([[0.0, 0.0, 0.0], [1.927, 0.073, 0.0], [2.0, 2.0, 0.0]], [0.0, 0.785, 1.571])
"""

from __future__ import annotations

import json
import math
from collections import deque
from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np

__all__ = [
    "ACTIVITIES",
    "BUILDINGS",
    "GENERALISATION_BUILDING",
    "SEGMENT_KINDS",
    "TERRAINS",
    "TRAINING_BUILDINGS",
    "Route",
    "Segment",
    "build_route",
    "flight_steps",
    "path_position",
    "route_for_activity",
    "segment_duration_s",
]

SEGMENT_KINDS = (
    "walk",
    "stairs_up",
    "stairs_down",
    "stop",
    "door",
    "side_step",
    "run",
    "walk_backward",
    "treadmill",
    "ramp_up",
    "ramp_down",
)
STATIONARY_KINDS = ("stop", "door", "treadmill")
STAIR_KINDS = ("stairs_up", "stairs_down")
TERRAINS = (
    "flat_corridor",
    "flat_classroom",
    "stair_ascent",
    "stair_descent",
    "landing",
    "door",
    "standing",
    "side_step",
    "run",
    "backward",
    "treadmill",
    "ramp_up",
    "ramp_down",
    "platform",
)
ACTIVITIES = (
    "corridor_walking",
    "classroom_walking",
    "stairs",
    "champ_edgren",
    "champ_illinois",
    "champ_ttest",
    "treadmill",
    "building_route",
)
ROUTE_FORMAT = "synth-route/1"

#: Building reserved for the generalisation test: never drawn by the rng, only when forced with ``building=``.
GENERALISATION_BUILDING = "D"
TRAINING_BUILDINGS = ("A", "B", "C")

#: Per building: ranges (lo, hi) the geometry is drawn from, and the look. Stair ranges stay inside
#: riser 0.15-0.19 m, tread 0.25-0.32 m, 8-12 steps; corridor/stairwell widths inside 2-3 m.
BUILDINGS: dict[str, dict] = {
    "A": {
        "description": "1970s teaching block: concrete stairs with yellow nosings, vinyl corridors",
        "riser_m": (0.165, 0.175),
        "tread_m": (0.28, 0.30),
        "n_steps": (9, 11),
        "flight_width_m": (1.10, 1.25),
        "well_m": (0.15, 0.25),
        "nosing_m": 0.025,
        "corridor_width_m": (2.2, 3.0),
        "ceiling_m": (2.7, 3.0),
        "style": {
            "wall_rgb": [0.90, 0.88, 0.82],
            "floor_material": "vinyl",
            "floor_rgb": [0.55, 0.57, 0.60],
            "stair_material": "concrete",
            "nosing_rgb": [0.95, 0.80, 0.10],
            "handrail_material": "painted_steel",
            "door_rgb": [0.45, 0.30, 0.20],
            "lighting": "fluorescent",
        },
    },
    "B": {
        "description": "brick faculty building: terrazzo stairs, wooden handrails",
        "riser_m": (0.17, 0.18),
        "tread_m": (0.27, 0.29),
        "n_steps": (8, 12),
        "flight_width_m": (1.0, 1.2),
        "well_m": (0.2, 0.3),
        "nosing_m": 0.03,
        "corridor_width_m": (2.0, 2.6),
        "ceiling_m": (2.6, 2.9),
        "style": {
            "wall_rgb": [0.80, 0.74, 0.66],
            "floor_material": "terrazzo",
            "floor_rgb": [0.70, 0.68, 0.64],
            "stair_material": "terrazzo",
            "nosing_rgb": [0.25, 0.25, 0.25],
            "handrail_material": "oak",
            "door_rgb": [0.20, 0.35, 0.55],
            "lighting": "warm_led",
        },
    },
    "C": {
        "description": "new learning centre: timber-clad stairs, glass balustrades, carpet",
        "riser_m": (0.155, 0.17),
        "tread_m": (0.29, 0.32),
        "n_steps": (10, 12),
        "flight_width_m": (1.2, 1.3),
        "well_m": (0.15, 0.3),
        "nosing_m": 0.02,
        "corridor_width_m": (2.4, 3.0),
        "ceiling_m": (2.8, 3.2),
        "style": {
            "wall_rgb": [0.96, 0.96, 0.96],
            "floor_material": "carpet_tiles",
            "floor_rgb": [0.30, 0.34, 0.40],
            "stair_material": "timber",
            "nosing_rgb": [0.15, 0.15, 0.15],
            "handrail_material": "stainless_glass",
            "door_rgb": [0.85, 0.85, 0.80],
            "lighting": "daylight_led",
        },
    },
    "D": {
        "description": "generalisation building: steep narrow stairs, dark rubber floors",
        "riser_m": (0.18, 0.19),
        "tread_m": (0.25, 0.27),
        "n_steps": (8, 10),
        "flight_width_m": (1.0, 1.1),
        "well_m": (0.1, 0.2),
        "nosing_m": 0.035,
        "corridor_width_m": (2.0, 2.4),
        "ceiling_m": (2.5, 2.8),
        "style": {
            "wall_rgb": [0.62, 0.70, 0.66],
            "floor_material": "rubber",
            "floor_rgb": [0.18, 0.18, 0.20],
            "stair_material": "rubber_on_steel",
            "nosing_rgb": [0.90, 0.90, 0.90],
            "handrail_material": "galvanised_steel",
            "door_rgb": [0.60, 0.10, 0.10],
            "lighting": "cold_led",
        },
    },
}

CORNER_RADIUS_M = 0.25  #: fillet radius of sharp polyline corners (turn > 20 deg) in path_position
GENTLE_TURN_RAD = math.radians(20.0)  #: vertices turning less than this are treated as samples of a curve
GENTLE_RADIUS_M = 10.0  #: largest fillet radius at gentle vertices (capped by half the adjacent pieces)
MAX_HEADING_RATE_RAD_PER_M = 1.0 / 0.2  #: bound the routes are tested against
TURN_RADIUS_M = 0.4  #: radius of the 90 deg turns between classroom lanes
HANDRAIL_HEIGHT_M = 0.9
STOP_DURATION_S = (2.0, 8.0)
DOOR_DURATION_S = (2.5, 3.5)
DOOR_STANDOFF_M = 0.5  #: a door is opened standing this far in front of its plane
CHAIR_CLEARANCE_M = 0.35  #: classroom paths keep at least this distance from every chair footprint
FOOT_M = 0.3048
EDGREN_CONE_SPACING_M = 3 * FOOT_M
EDGREN_N_CONES = 5
EDGREN_TEST_S = 10.0
ILLINOIS_LENGTH_M = 10.0
ILLINOIS_WIDTH_M = 5.0
ILLINOIS_CONE_SPACING_M = 3.3
TTEST_FORWARD_M = 30 * FOOT_M  # 10 yd = 9.144 m
TTEST_SIDE_M = 15 * FOOT_M  # 5 yd = 4.572 m
TTEST_TOUCH_OFFSET_M = 0.4  #: the pelvis stops this far short of a cone the hand touches
CHAMP_REST_S = (15.0, 45.0)
_ARC_STEP_RAD = math.radians(6.0)
_EPS = 1e-12


def _wrap(angle: float) -> float:
    """Angle in (-pi, pi]."""
    a = math.remainder(float(angle), 2 * math.pi)
    return math.pi if a == -math.pi else a


# ----------------------------------------------------------------------------------------------------------------
# Segment and Route
# ----------------------------------------------------------------------------------------------------------------


@dataclass(eq=False)
class Segment:
    """One piece of a route.

    ``path`` is the (k, 3) polyline of the floor point under the pelvis (k = 1 for stationary kinds).
    ``heading`` (absolute body heading) and ``ref`` (id of the scene element: flight, landing, door) are
    optional extras beyond the generator's contract.

    >>> seg = Segment("walk", "flat_corridor", np.array([[0.0, 0, 0], [3, 4, 0]]))
    >>> seg.length_m()
    5.0
    """

    kind: str
    terrain: str
    path: np.ndarray
    speed_factor: float = 1.0
    duration_s: float | None = None
    n_steps: int | None = None
    riser_m: float | None = None
    tread_m: float | None = None
    facing: float = 0.0
    heading: float | None = None
    ref: str | None = None

    def __post_init__(self) -> None:
        if self.kind not in SEGMENT_KINDS:
            raise ValueError(f"unknown segment kind {self.kind!r}; expected one of {SEGMENT_KINDS}")
        if self.terrain not in TERRAINS:
            raise ValueError(f"unknown terrain {self.terrain!r}; expected one of {TERRAINS}")
        path = np.array(self.path, dtype=float)
        if path.ndim == 1 and path.size == 3:
            path = path.reshape(1, 3)
        if path.ndim != 2 or path.shape[1] != 3 or len(path) == 0 or not np.isfinite(path).all():
            raise ValueError(f"path must be a finite (k, 3) array, got shape {path.shape}")
        self.path = path
        self.speed_factor = float(self.speed_factor)
        if not self.speed_factor > 0:
            raise ValueError("speed_factor must be positive")
        self.facing = float(self.facing)
        if self.duration_s is not None:
            self.duration_s = float(self.duration_s)
        if self.heading is not None:
            self.heading = float(self.heading)
        if self.kind in STATIONARY_KINDS and not (self.duration_s is not None and self.duration_s > 0):
            raise ValueError(f"a {self.kind} segment needs a positive duration_s")
        if self.kind in STAIR_KINDS:
            if self.n_steps is None or self.riser_m is None or self.tread_m is None:
                raise ValueError("a stairs segment needs n_steps, riser_m and tread_m")
        if self.n_steps is not None:
            self.n_steps = int(self.n_steps)
        if self.riser_m is not None:
            self.riser_m = float(self.riser_m)
        if self.tread_m is not None:
            self.tread_m = float(self.tread_m)

    @property
    def stationary(self) -> bool:
        return self.kind in STATIONARY_KINDS

    def length_m(self) -> float:
        """Polyline length (3-D), the arc-length domain of :func:`path_position`."""
        if len(self.path) < 2:
            return 0.0
        return float(np.linalg.norm(np.diff(self.path, axis=0), axis=1).sum())

    def to_dict(self) -> dict:
        return {
            "kind": self.kind,
            "terrain": self.terrain,
            "path": self.path.tolist(),
            "speed_factor": self.speed_factor,
            "duration_s": self.duration_s,
            "n_steps": self.n_steps,
            "riser_m": self.riser_m,
            "tread_m": self.tread_m,
            "facing": self.facing,
            "heading": self.heading,
            "ref": self.ref,
        }

    @classmethod
    def from_dict(cls, d: Mapping) -> Segment:
        return cls(**{k: d[k] for k in d})

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Segment):
            return NotImplemented
        a, b = self.to_dict(), other.to_dict()
        pa, pb = a.pop("path"), b.pop("path")
        return a == b and np.array_equal(np.asarray(pa), np.asarray(pb))


def _speed_for(kind: str, preferred_speed_m_s: float | Mapping[str, float]) -> float:
    if isinstance(preferred_speed_m_s, Mapping):
        return float(preferred_speed_m_s.get(kind, preferred_speed_m_s.get("walk", 1.3)))
    return float(preferred_speed_m_s)


def segment_duration_s(segment: Segment, preferred_speed_m_s: float | Mapping[str, float] = 1.3) -> float:
    """Fixed duration of a stationary segment, else length / (speed of its kind x speed_factor).

    >>> segment_duration_s(Segment("walk", "flat_corridor", np.array([[0.0, 0, 0], [2.6, 0, 0]])), 1.3)
    2.0
    """
    if segment.duration_s is not None:
        return float(segment.duration_s)
    return segment.length_m() / (_speed_for(segment.kind, preferred_speed_m_s) * segment.speed_factor)


@dataclass
class Route:
    """A named route: the scene and the segments walked through it (see the module docstring)."""

    name: str
    activity: str
    scene: dict
    segments: list[Segment]
    seed: int

    def total_length_m(self) -> float:
        return float(sum(s.length_m() for s in self.segments))

    def fixed_duration_s(self) -> float:
        """Sum of the stationary (stop, door, treadmill) durations."""
        return float(sum(s.duration_s for s in self.segments if s.duration_s is not None))

    def estimated_duration_s(self, preferred_speed_m_s: float | Mapping[str, float] = 1.3) -> float:
        """Sum of :func:`segment_duration_s` (speed factors included)."""
        return float(sum(segment_duration_s(s, preferred_speed_m_s) for s in self.segments))

    def to_json(self) -> str:
        payload = {
            "format": ROUTE_FORMAT,
            "name": self.name,
            "activity": self.activity,
            "seed": int(self.seed),
            "scene": self.scene,
            "segments": [s.to_dict() for s in self.segments],
        }
        return json.dumps(payload, allow_nan=False, separators=(",", ":"))

    @classmethod
    def from_json(cls, text: str) -> Route:
        d = json.loads(text)
        if d.get("format") != ROUTE_FORMAT:
            raise ValueError(f"not a {ROUTE_FORMAT} document (format={d.get('format')!r})")
        return cls(
            name=d["name"],
            activity=d["activity"],
            scene=d["scene"],
            segments=[Segment.from_dict(s) for s in d["segments"]],
            seed=int(d["seed"]),
        )


# ----------------------------------------------------------------------------------------------------------------
# Paths
# ----------------------------------------------------------------------------------------------------------------


def path_position(
    path: np.ndarray,
    s_m: np.ndarray,
    *,
    corner_radius_m: float = CORNER_RADIUS_M,
    default_heading: float = 0.0,
) -> tuple[np.ndarray, np.ndarray]:
    """Positions (n, 3) and headings (n,) at arc lengths ``s_m`` along a polyline (vectorised).

    ``s`` is the polyline's 3-D arc length (clipped to [0, length]); the end points are returned exactly.
    Each interior vertex is replaced by a horizontal circular fillet traversed while ``s`` covers the two
    tangent lengths: sharp corners (turn > 20 deg) get radius ``corner_radius_m``, gentle vertices (the
    samples of an arc) the largest fillet up to 10 m that fits in half of each adjacent piece, so sampled
    arcs are followed smoothly. Heading changes linearly across a fillet: its rate is at most
    1 / corner_radius_m at sharp corners whose pieces are long enough (2 tangent lengths), never more
    than turn / (half the shorter piece). z is interpolated linearly along the polyline. Headings are
    unwrapped (continuous along the path); a path without horizontal extent has ``default_heading``.

    >>> p = np.array([[0.0, 0, 0], [1, 0, 0.5]])
    >>> path_position(p, np.array([-1.0, 0.5 * np.hypot(1, 0.5), 9.0]))[0].round(3).tolist()
    [[0.0, 0.0, 0.0], [0.5, 0.0, 0.25], [1.0, 0.0, 0.5]]
    """
    p = np.asarray(path, dtype=float)
    if p.ndim == 1 and p.size == 3:
        p = p.reshape(1, 3)
    if p.ndim != 2 or p.shape[1] != 3 or len(p) == 0:
        raise ValueError(f"path must be (k, 3), got {p.shape}")
    s = np.asarray(s_m, dtype=float).reshape(-1)
    n = len(s)
    if len(p) > 1:
        step = np.linalg.norm(np.diff(p, axis=0), axis=1)
        p = np.vstack([p[:1], p[1:][step > _EPS]])
    if len(p) == 1:
        return np.repeat(p, n, axis=0), np.full(n, float(default_heading))
    d = np.diff(p, axis=0)
    L = np.linalg.norm(d, axis=1)
    h = np.linalg.norm(d[:, :2], axis=1)
    m = len(d)
    S = np.concatenate([[0.0], np.cumsum(L)])
    flat = h > 1e-9
    if flat.any():
        idx = np.where(flat, np.arange(m), -1)
        idx = np.maximum.accumulate(idx)
        idx[idx < 0] = int(np.argmax(flat))
        raw = np.arctan2(d[idx, 1], d[idx, 0])
    else:
        raw = np.full(m, float(default_heading))
    turn = np.remainder(np.diff(raw) + np.pi, 2 * np.pi) - np.pi
    psi = raw[0] + np.concatenate([[0.0], np.cumsum(turn)])

    sc = np.clip(s, 0.0, S[-1])
    j = np.clip(np.searchsorted(S, sc, side="right") - 1, 0, m - 1)
    f = (sc - S[j]) / L[j]
    pos = p[j] + f[:, None] * d[j]
    head = psi[j].copy()
    if m > 1 and n:
        ath = np.abs(turn)
        rho = np.where(ath <= GENTLE_TURN_RAD, GENTLE_RADIUS_M, float(corner_radius_m))
        half = 0.5 * np.minimum(h[:-1], h[1:])
        t = np.minimum(rho * np.tan(np.minimum(ath, np.pi - 1e-6) / 2), half)
        active = (ath > 1e-9) & (t > 1e-9) & flat[:-1] & flat[1:]
        if active.any():
            iv = np.nonzero(active)[0]  # corner between pieces iv and iv + 1, at vertex iv + 1
            lo = S[iv + 1] - t[iv] * L[iv] / h[iv]
            hi = S[iv + 1] + t[iv] * L[iv + 1] / h[iv + 1]
            k = np.searchsorted(lo, sc, side="right") - 1
            inside = (k >= 0) & (sc <= hi[np.maximum(k, 0)])
            if inside.any():
                kk = k[inside]
                c = iv[kk]
                tau = (sc[inside] - lo[kk]) / (hi[kk] - lo[kk])
                theta = turn[c]
                tt = t[c]
                a = d[c, :2] / h[c][:, None]
                left = np.stack([-a[:, 1], a[:, 0]], axis=1)
                t1 = p[c + 1, :2] - tt[:, None] * a
                r = tt / np.tan(np.abs(theta) / 2)
                centre = t1 + (np.sign(theta) * r)[:, None] * left
                rel = t1 - centre
                phi = theta * tau
                cp, sp = np.cos(phi), np.sin(phi)
                pos[inside, 0] = centre[:, 0] + cp * rel[:, 0] - sp * rel[:, 1]
                pos[inside, 1] = centre[:, 1] + sp * rel[:, 0] + cp * rel[:, 1]
                head[inside] = psi[c] + theta * tau
    return pos, head


def _cut_polyline(path: np.ndarray, s: float) -> np.ndarray:
    """The part of a polyline from its start to arc length ``s``."""
    L = np.linalg.norm(np.diff(path, axis=0), axis=1)
    S = np.concatenate([[0.0], np.cumsum(L)])
    if s >= S[-1]:
        return path.copy()
    j = int(np.searchsorted(S, s, side="right") - 1)
    f = (s - S[j]) / L[j]
    end = path[j] + f * (path[j + 1] - path[j])
    if j >= 1 and s - S[j] < min(0.05, 0.5 * L[j]):
        j -= 1  # no stub piece after a vertex (it would leave no room to round that vertex)
    return np.vstack([path[: j + 1], end[None]])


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


# ----------------------------------------------------------------------------------------------------------------
# Builders: turtle (path drawing), route builder (segments + time), frames, scene
# ----------------------------------------------------------------------------------------------------------------


class _Turtle:
    """Draws a polyline with straights, sampled arcs, lane changes and stairs; keeps the heading."""

    def __init__(self, x: float, y: float, z: float, heading: float):
        self.pts: list[tuple[float, float, float]] = [(float(x), float(y), float(z))]
        self.heading = float(heading)

    @property
    def index(self) -> int:
        return len(self.pts) - 1

    @property
    def xy(self) -> np.ndarray:
        return np.array(self.pts[-1][:2])

    @property
    def z(self) -> float:
        return self.pts[-1][2]

    def _dir(self) -> tuple[float, float]:
        return math.cos(self.heading), math.sin(self.heading)

    def forward(self, dist: float, dz: float = 0.0) -> None:
        if dist < -1e-9:
            raise ValueError(f"cannot go backwards ({dist})")
        if dist <= 1e-12 and abs(dz) <= 1e-12:
            return
        x, y, z = self.pts[-1]
        c, s = self._dir()
        self.pts.append((x + dist * c, y + dist * s, z + dz))

    def advance_to(self, x: float, y: float) -> None:
        """Go straight ahead to (x, y), which must lie on the current heading line."""
        px, py, _ = self.pts[-1]
        c, s = self._dir()
        dx, dy = float(x) - px, float(y) - py
        along, across = dx * c + dy * s, -dx * s + dy * c
        if abs(across) > 1e-6 or along < -1e-6:
            raise AssertionError(f"({x:.3f}, {y:.3f}) is not ahead of ({px:.3f}, {py:.3f}) heading {self.heading:.3f}")
        self.forward(max(along, 0.0))

    def arc(self, radius: float, angle: float) -> None:
        """Circular arc of ``radius`` turning by ``angle`` (positive: left/counter-clockwise)."""
        if abs(angle) < 1e-12:
            return
        n = max(1, math.ceil(abs(angle) / _ARC_STEP_RAD - 1e-9))
        x, y, z = self.pts[-1]
        c, s = self._dir()
        sign = 1.0 if angle > 0 else -1.0
        cx, cy = x - sign * radius * s, y + sign * radius * c
        h0 = self.heading
        for i in range(1, n + 1):
            h = h0 + angle * i / n
            self.pts.append((cx + sign * radius * math.sin(h), cy - sign * radius * math.cos(h), z))
        self.heading = h0 + angle

    def shift(self, offset: float, length: float) -> None:
        """Lane change: move ``offset`` to the left (negative: right) over ``length`` with two opposite arcs."""
        if abs(offset) < 1e-9:
            self.forward(length)
            return
        alpha = 2 * math.atan(abs(offset) / length)
        radius = length / (2 * math.sin(alpha))
        sign = 1.0 if offset > 0 else -1.0
        self.arc(radius, sign * alpha)
        self.arc(radius, -sign * alpha)

    def stairs(self, n: int, riser: float, tread: float, up: bool) -> None:
        for _ in range(n):
            self.forward(tread, riser if up else -riser)

    def set_heading(self, heading: float) -> None:
        self.heading = float(heading)


class _Builder:
    """Accumulates segments: path segments are the turtle points drawn since the previous one."""

    def __init__(self, x: float, y: float, z: float, heading: float, speed: float | Mapping[str, float]):
        self.turtle = _Turtle(x, y, z, heading)
        self.speed = speed
        self.segments: list[Segment] = []
        self.flexible: list[bool] = []
        self.time = 0.0
        self._start = 0

    def _add(self, seg: Segment, flexible: bool) -> Segment:
        self.segments.append(seg)
        self.flexible.append(flexible)
        self.time += segment_duration_s(seg, self.speed)
        return seg

    def pending_length(self) -> float:
        pts = np.asarray(self.turtle.pts[self._start :])
        return float(np.linalg.norm(np.diff(pts, axis=0), axis=1).sum()) if len(pts) > 1 else 0.0

    def elapsed(self, kind: str = "walk", speed_factor: float = 1.0) -> float:
        return self.time + self.pending_length() / (_speed_for(kind, self.speed) * speed_factor)

    def path(
        self, kind: str, terrain: str, *, speed_factor: float = 1.0, facing: float = 0.0, flexible: bool = True, **extra
    ) -> Segment | None:
        i0, i1 = self._start, self.turtle.index
        if i1 == i0:
            return None
        seg = Segment(
            kind,
            terrain,
            np.array(self.turtle.pts[i0 : i1 + 1]),
            speed_factor=speed_factor,
            facing=_wrap(facing),
            **extra,
        )
        self._start = i1
        return self._add(seg, flexible)

    def stay(
        self,
        kind: str,
        terrain: str,
        duration_s: float,
        *,
        heading: float | None = None,
        flexible: bool = False,
        ref: str | None = None,
    ) -> Segment:
        if self._start != self.turtle.index:
            raise AssertionError("flush the pending path before a stationary segment")
        h = self.turtle.heading if heading is None else heading
        seg = Segment(
            kind, terrain, np.array([self.turtle.pts[-1]]), duration_s=float(duration_s), heading=_wrap(h), ref=ref
        )
        return self._add(seg, flexible)

    def straight_to(
        self,
        x: float,
        y: float,
        kind: str,
        terrain: str,
        *,
        body_heading: float,
        speed_factor: float = 1.0,
        flexible: bool = False,
    ) -> Segment | None:
        """A straight segment to (x, y); the path heading may jump, ``facing`` keeps the body heading."""
        px, py = self.turtle.xy
        dist = math.hypot(x - px, y - py)
        if dist < 1e-6:
            return None
        self.turtle.set_heading(math.atan2(y - py, x - px))
        self.turtle.forward(dist)
        return self.path(
            kind, terrain, speed_factor=speed_factor, facing=body_heading - self.turtle.heading, flexible=flexible
        )

    def checkpoint(self) -> tuple:
        t = self.turtle
        return (len(t.pts), t.heading, len(self.segments), self._start, self.time)

    def restore(self, cp: tuple) -> None:
        n_pts, heading, n_seg, start, time = cp
        del self.turtle.pts[n_pts:]
        self.turtle.heading = heading
        del self.segments[n_seg:]
        del self.flexible[n_seg:]
        self._start, self.time = start, time

    def trim(self, target_s: float, *, min_stationary_s: float = 1.0, min_path_m: float = 0.3) -> None:
        """End the route at ``target_s``: drop what starts later, shorten the straddling segment if flexible."""
        t = 0.0
        for i, seg in enumerate(self.segments):  # noqa: B007 (i is used after the loop)
            d = segment_duration_s(seg, self.speed)
            if t + d > target_s + 1e-9:
                break
            t += d
        else:
            return
        keep = target_s - t
        del self.segments[i + 1 :]
        del self.flexible[i + 1 :]
        if self.flexible[i]:
            seg = self.segments[i]
            if seg.duration_s is not None:
                if keep < min_stationary_s:
                    del self.segments[i], self.flexible[i]
                else:
                    seg.duration_s = float(keep)
            else:
                s_cut = keep * _speed_for(seg.kind, self.speed) * seg.speed_factor
                if s_cut < min_path_m:
                    del self.segments[i], self.flexible[i]
                else:
                    seg.path = _cut_polyline(seg.path, s_cut)
        self.time = float(sum(segment_duration_s(s, self.speed) for s in self.segments))


class _Frame:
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
        return _wrap(self.phi + local_heading)

    def poly(self, uv: list[tuple[float, float]]) -> list[list[float]]:
        return [self.xy(u, v).tolist() for u, v in uv]


def _jsonable(obj):
    if isinstance(obj, Mapping):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple, np.ndarray)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, (bool, np.bool_)):
        return bool(obj)
    if isinstance(obj, (int, np.integer)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        v = round(float(obj), 9)
        return 0.0 if v == 0 else v
    return obj


def _rect(x0: float, y0: float, x1: float, y1: float) -> list[list[float]]:
    return [[x0, y0], [x1, y0], [x1, y1], [x0, y1]]


class _Scene:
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
        return _jsonable(self.d)


def _u(rng: np.random.Generator, lohi: tuple[float, float], nd: int = 3) -> float:
    return round(float(rng.uniform(*lohi)), nd)


# ----------------------------------------------------------------------------------------------------------------
# Stairwell (U-shaped, two flights per storey)
# ----------------------------------------------------------------------------------------------------------------


class _Stairwell:
    """U-shaped stairwell in a local frame: flight A_k goes +u on lane v = -c from floor k to the mid landing,
    flight B_k goes -u on lane v = +c from the mid landing to floor k + 1. Floor landings lie at u <= tread
    (corridors attach at u = -D_f), mid landings at u >= run. Landing paths: a straight, a 180 deg turn of
    radius c around the well's end, a short straight (so that flights are entered straight)."""

    E = 0.1  # straight run-off at both ends of a landing path

    def __init__(self, scene: _Scene, frame: _Frame, geom: Mapping, *, n_storeys: int, prefix: str, ceiling_m: float):
        self.frame, self.prefix, self.n_storeys = frame, prefix, n_storeys
        self.n, self.riser, self.tread = int(geom["n_steps"]), float(geom["riser_m"]), float(geom["tread_m"])
        self.fw, self.well, self.nosing = float(geom["flight_width_m"]), float(geom["well_m"]), float(geom["nosing_m"])
        self.c = 0.5 * (self.fw + self.well)
        self.W = 2 * self.fw + self.well
        self.run = self.n * self.tread
        self.h = self.n * self.riser
        self.H = 2 * self.h
        self.D_m = round(max(self.fw, self.tread + self.E + self.c + 0.4) + float(geom["landing_extra_m"]), 3)
        self.D_f = round(max(1.2, self.c + self.E + 0.5), 3)
        self.top_z = n_storeys * self.H + ceiling_m
        self.flights: dict[str, dict] = {}
        self.landing_ids: dict[tuple[str, int], str] = {}
        self._build(scene, ceiling_m)

    @staticmethod
    def draw_geometry(rng: np.random.Generator, params: Mapping) -> dict:
        """Flight and stairwell dimensions drawn from a building's ranges."""
        return {
            "n_steps": int(rng.integers(params["n_steps"][0], params["n_steps"][1] + 1)),
            "riser_m": _u(rng, params["riser_m"]),
            "tread_m": _u(rng, params["tread_m"]),
            "flight_width_m": _u(rng, params["flight_width_m"], 2),
            "well_m": _u(rng, params["well_m"], 2),
            "nosing_m": float(params["nosing_m"]),
            "landing_extra_m": _u(rng, (0.0, 0.2), 2),
        }

    def fid(self, lane: str, k: int) -> str:
        return f"{self.prefix}{k}{lane}"

    def _flight(self, scene: _Scene, lane: str, k: int) -> None:
        f = self.frame
        if lane == "A":
            start_uv, du, z0 = (0.0, -self.c), 1.0, k * self.H
        else:
            start_uv, du, z0 = (self.run + self.tread, self.c), -1.0, k * self.H + self.h
        start = np.array(f.xyz(*start_uv, z0))
        d = f.vec(du, 0.0)
        step = np.array([d[0] * self.tread, d[1] * self.tread, self.riser])
        flight = {
            "id": self.fid(lane, k),
            "start": start.tolist(),
            "direction": d.tolist(),
            "heading": f.heading(0.0 if lane == "A" else math.pi),
            "n_steps": self.n,
            "riser_m": self.riser,
            "tread_m": self.tread,
            "width_m": self.fw,
            "nosing_m": self.nosing,
            "first_nosing": (start + step).tolist(),
            "top_nosing": (start + self.n * step).tolist(),
            "z_bottom": z0,
            "z_top": z0 + self.h,
            "storey": k,
            "lane": lane,
        }
        scene.d["stair_flights"].append(flight)
        self.flights[flight["id"]] = flight
        # handrails on both sides, along the nosing line from the first to the last nosing
        v_c = start_uv[1]
        for side, v in (
            ("wall", v_c + math.copysign(0.5 * self.fw - 0.05, v_c)),
            ("well", v_c - math.copysign(0.5 * self.fw, v_c)),
        ):
            u1 = start_uv[0] + du * self.tread
            un = start_uv[0] + du * self.n * self.tread
            scene.handrail([f.xyz(u1, v, z0 + self.riser), f.xyz(un, v, z0 + self.h)], f"flight_{side}", flight["id"])

    def _build(self, scene: _Scene, ceiling_m: float) -> None:
        f, W, nz, t = self.frame, self.W, self.nosing, self.tread
        for k in range(self.n_storeys):
            self._flight(scene, "A", k)
            self._flight(scene, "B", k)
            lid = f"{self.prefix}mid{k}"
            self.landing_ids[("mid", k)] = lid
            u0, u1 = self.run, self.run + self.D_m
            poly = f.poly([(u0, -W / 2), (u1, -W / 2), (u1, W / 2), (u0 - nz, W / 2), (u0 - nz, 0.0), (u0, 0.0)])
            z = k * self.H + self.h
            scene.d["landings"].append({"id": lid, "polygon": poly, "z": z, "kind": "mid", "storey": k})
            scene.handrail([f.xyz(u0, -self.well / 2, z), f.xyz(u0, self.well / 2, z)], "landing_well", lid)
        for k in range(self.n_storeys + 1):
            lid = f"{self.prefix}floor{k}"
            self.landing_ids[("floor", k)] = lid
            u0 = -self.D_f
            poly = f.poly([(u0, -W / 2), (t + nz, -W / 2), (t + nz, 0.0), (t, 0.0), (t, W / 2), (u0, W / 2)])
            z = k * self.H
            scene.d["landings"].append({"id": lid, "polygon": poly, "z": z, "kind": "floor", "storey": k})
            if 0 < k < self.n_storeys:
                scene.handrail([f.xyz(t, self.well / 2, z), f.xyz(t, -self.well / 2, z)], "landing_well", lid)
            if k == self.n_storeys:  # guard along the stair void at the top floor
                scene.handrail([f.xyz(t, -W / 2 + 0.05, z), f.xyz(t, self.well / 2, z)], "top_guard", lid)
        u_end = self.run + self.D_m
        scene.wall(f.xy(-self.D_f, -W / 2).tolist(), f.xy(u_end, -W / 2).tolist(), 0.0, self.top_z, "stairwell")
        scene.wall(f.xy(u_end, -W / 2).tolist(), f.xy(u_end, W / 2).tolist(), 0.0, self.top_z, "stairwell")
        scene.wall(f.xy(u_end, W / 2).tolist(), f.xy(-self.D_f, W / 2).tolist(), 0.0, self.top_z, "stairwell")
        scene.ceiling(f.poly([(-self.D_f, -W / 2), (u_end, -W / 2), (u_end, W / 2), (-self.D_f, W / 2)]), self.top_z)

    def layout(self) -> dict:
        return {
            "shape": "U",
            "origin": [self.frame.x0, self.frame.y0],
            "heading": self.frame.phi,
            "n_storeys": self.n_storeys,
            "flights_per_storey": 2,
            "storey_height_m": self.H,
            "n_steps": self.n,
            "riser_m": self.riser,
            "tread_m": self.tread,
            "nosing_m": self.nosing,
            "flight_width_m": self.fw,
            "well_m": self.well,
            "width_m": self.W,
            "mid_landing_depth_m": self.D_m,
            "floor_landing_depth_m": round(self.D_f + self.tread, 6),
            "lane_offset_m": self.c,
        }

    # --- walking it ---------------------------------------------------------------------------------------------

    def _walk_flight(self, b: _Builder, lane: str, k: int, up: bool) -> None:
        fl = self.flights[self.fid(lane, k)]
        t = b.turtle
        here = np.array(t.pts[-1])
        expect = np.array(fl["start"] if up else fl["top_nosing"])
        if np.abs(here - expect).max() > 1e-6:
            raise AssertionError(f"turtle at {here}, flight {fl['id']} {'start' if up else 'top'} at {expect}")
        d = np.asarray(fl["direction"]) * (1 if up else -1)
        if abs(math.cos(t.heading) - d[0]) > 1e-6 or abs(math.sin(t.heading) - d[1]) > 1e-6:
            raise AssertionError(f"heading {t.heading} does not enter flight {fl['id']} straight")
        t.stairs(self.n, self.riser, self.tread, up)
        b.path(
            "stairs_up" if up else "stairs_down",
            "stair_ascent" if up else "stair_descent",
            flexible=False,
            n_steps=self.n,
            riser_m=self.riser,
            tread_m=self.tread,
            ref=fl["id"],
        )

    def _landing(self, b: _Builder, kind: str, k: int, up: bool) -> None:
        t = b.turtle
        if up:
            t.forward(self.tread + self.E)
            t.arc(self.c, math.pi)
            t.forward(self.E)
        else:
            t.forward(self.E)
            t.arc(self.c, -math.pi)
            t.forward(self.tread + self.E)
        b.path("walk", "landing", ref=self.landing_ids[(kind, k)])

    def ascend(self, b: _Builder, k_from: int, k_to: int) -> None:
        """From the foot of flight A_{k_from} (heading in) to the top of B_{k_to - 1} (heading -u)."""
        for k in range(k_from, k_to):
            if k > k_from:
                self._landing(b, "floor", k, up=True)
            self._walk_flight(b, "A", k, up=True)
            self._landing(b, "mid", k, up=True)
            self._walk_flight(b, "B", k, up=True)

    def descend(self, b: _Builder, k_from: int, k_to: int) -> None:
        """From the top of B_{k_from - 1} (heading +u) to the foot of A_{k_to} (heading -u)."""
        for k in range(k_from - 1, k_to - 1, -1):
            if k < k_from - 1:
                self._landing(b, "floor", k + 1, up=False)
            self._walk_flight(b, "B", k, up=False)
            self._landing(b, "mid", k, up=False)
            self._walk_flight(b, "A", k, up=False)

    def foot_a(self) -> np.ndarray:
        return self.frame.xy(0.0, -self.c)

    def top_b(self) -> np.ndarray:
        return self.frame.xy(self.tread, self.c)


# ----------------------------------------------------------------------------------------------------------------
# Classroom (rows of desks with chairs; lanes between them)
# ----------------------------------------------------------------------------------------------------------------

_DIRS = ((1, 0), (-1, 0), (0, 1), (0, -1))


class _Classroom:
    """Classroom in a local frame: x from the front wall (teacher, whiteboard) to the back wall (door), y
    across. Desks (pairs, 1.2 x 0.6 m) in 3 columns x 3 rows face the front, two chairs behind each. Walking
    lanes: 4 aisles along x, 4 cross lanes along y (front, two row gaps, back); the path goes along lanes
    and turns at their crossings with radius 0.4 m, so it keeps >= 0.49 m from desks and chairs."""

    R = TURN_RADIUS_M
    DESK = (0.6, 1.2)
    CHAIR = (0.45, 0.45)
    CHAIR_BACK = 0.99  # extreme of a (jittered) chair behind its desk centre
    N_ROWS, N_COLS = 3, 3

    @classmethod
    def draw_dims(cls, rng: np.random.Generator) -> dict:
        """Aisle width, row gap, door side; the lanes and room size follow from them."""
        dd, dw = cls.DESK
        a, g = _u(rng, (1.0, 1.2)), _u(rng, (1.1, 1.3))
        pitch = 0.3 + cls.CHAIR_BACK + g
        desk_x = [2.75 + k * pitch for k in range(cls.N_ROWS)]
        X = [1.9] + [x + cls.CHAIR_BACK + g / 2 for x in desk_x[:-1]] + [desk_x[-1] + cls.CHAIR_BACK + 0.6]
        return {
            "a": a,
            "g": g,
            "desk_x": desk_x,
            "X": X,
            "Y": [a / 2 + j * (a + dw) for j in range(cls.N_COLS + 1)],
            "Lx": round(X[-1] + 1.1, 6),
            "Wy": round(cls.N_COLS * dw + (cls.N_COLS + 1) * a, 6),
            "j_door": int(rng.choice([0, cls.N_COLS])),
        }

    def __init__(
        self,
        scene: _Scene,
        dims: Mapping,
        frame: _Frame,
        rng: np.random.Generator,
        *,
        door_wall: int | None = None,
        door_facing_local: tuple[float, float] = (1.0, 0.0),
    ):
        dd, dw = self.DESK
        self.a, self.g, self.X, self.Y = dims["a"], dims["g"], list(dims["X"]), list(dims["Y"])
        self.Lx, self.Wy, self.j_door = dims["Lx"], dims["Wy"], dims["j_door"]
        desk_x = dims["desk_x"]
        self.frame = f = frame
        Lx, Wy = self.Lx, self.Wy
        scene.floor("classroom", f.poly([(0, 0), (Lx, 0), (Lx, Wy), (0, Wy)]), 0.0, "classroom")
        ceiling = 3.0
        scene.ceiling(f.poly([(0, 0), (Lx, 0), (Lx, Wy), (0, Wy)]), ceiling)
        corners = [f.xy(0, 0).tolist(), f.xy(Lx, 0).tolist(), f.xy(Lx, Wy).tolist(), f.xy(0, Wy).tolist()]
        scene.wall(corners[3], corners[0], 0.0, ceiling, "classroom_front")
        scene.wall(corners[0], corners[1], 0.0, ceiling, "classroom_side")
        scene.wall(corners[2], corners[3], 0.0, ceiling, "classroom_side")
        if door_wall is None:
            door_wall = scene.wall(corners[1], corners[2], 0.0, ceiling, "classroom_back")
        self.door_xy = f.xy(Lx, self.Y[self.j_door])
        self.door = scene.door("classroom_door", door_wall, self.door_xy, 0.0, 0.95, f.vec(*door_facing_local))
        k = 0
        for row, xd in enumerate(desk_x):
            for col in range(self.N_COLS):
                yc = self.a + dw / 2 + col * (self.a + dw)
                scene.d["desks"].append(
                    {
                        "id": f"desk{row}_{col}",
                        "position": f.xyz(xd, yc),
                        "footprint": [dd, dw],
                        "yaw": f.heading(math.pi),
                        "height_m": 0.75,
                        "role": "student",
                    }
                )
                for side in (-1, 1):
                    cx = xd + 0.65 + float(rng.uniform(-0.08, 0.08))
                    cy = yc + side * 0.3 + float(rng.uniform(-0.04, 0.04))
                    yaw = f.heading(math.pi + float(rng.uniform(-0.15, 0.15)))
                    scene.d["chairs"].append(
                        {
                            "id": f"chair{k}",
                            "position": f.xyz(cx, cy),
                            "footprint": list(self.CHAIR),
                            "yaw": yaw,
                            "height_m": 0.85,
                            "seat_height_m": 0.45,
                            "role": "student",
                        }
                    )
                    k += 1
        yt = float(rng.uniform(1.5, Wy - 1.5))
        scene.d["desks"].append(
            {
                "id": "teacher_desk",
                "position": f.xyz(1.0, yt),
                "footprint": [0.7, 1.4],
                "yaw": f.heading(0.0),
                "height_m": 0.75,
                "role": "teacher",
            }
        )
        scene.d["chairs"].append(
            {
                "id": "teacher_chair",
                "position": f.xyz(0.35, yt),
                "footprint": list(self.CHAIR),
                "yaw": f.heading(0.0),
                "height_m": 0.95,
                "seat_height_m": 0.47,
                "role": "teacher",
            }
        )
        scene.d["equipment"].append(
            {
                "type": "whiteboard",
                "position": f.xyz(0.02, Wy / 2, 0.9),
                "width_m": 3.0,
                "height_m": 1.2,
                "facing": f.vec(1.0, 0.0).tolist(),
            }
        )

    def layout(self) -> dict:
        return {
            "origin": [self.frame.x0, self.frame.y0],
            "heading": self.frame.phi,
            "size_m": [self.Lx, self.Wy],
            "n_rows": self.N_ROWS,
            "n_columns": self.N_COLS,
            "aisle_width_m": self.a,
            "row_gap_m": self.g,
            "lanes_x_m": self.X,
            "lanes_y_m": self.Y,
            "door": self.door["id"],
        }

    @property
    def door_node(self) -> tuple[int, int]:
        return (len(self.X) - 1, self.j_door)

    def _valid(self, i: int, j: int) -> bool:
        return 0 <= i < len(self.X) and 0 <= j < len(self.Y)

    def _xy(self, node: tuple[int, int]) -> np.ndarray:
        return self.frame.xy(self.X[node[0]], self.Y[node[1]])

    def _edge(self, a: tuple[int, int], b: tuple[int, int]) -> float:
        return abs(self.X[a[0]] - self.X[b[0]]) + abs(self.Y[a[1]] - self.Y[b[1]])

    def random_nodes(
        self,
        rng: np.random.Generator,
        start: tuple[int, int],
        d_in: tuple[int, int],
        length_m: float,
        min_moves: int = 3,
    ) -> tuple[list[tuple[int, int]], tuple[int, int]]:
        """A random walk over the lane crossings from ``start`` (reached heading ``d_in``), never reversing."""
        node, d = start, d_in
        nodes = [node]
        total = 0.0
        while total < length_m or len(nodes) - 1 < min_moves:
            opts = [e for e in _DIRS if e != (-d[0], -d[1]) and self._valid(node[0] + e[0], node[1] + e[1])]
            e = opts[int(rng.integers(len(opts)))]
            nxt = (node[0] + e[0], node[1] + e[1])
            total += self._edge(node, nxt)
            nodes.append(nxt)
            node, d = nxt, e
        return nodes, d

    def back_to_door(self, node: tuple[int, int], d: tuple[int, int]) -> list[tuple[int, int]]:
        """Shortest non-reversing walk (>= 1 move) from state (node, d) to the door node (excluding node)."""
        start = (node, d)
        prev: dict = {start: None}
        queue = deque([start])
        while queue:
            st = queue.popleft()
            (i, j), dd = st
            for e in _DIRS:
                if e == (-dd[0], -dd[1]) or not self._valid(i + e[0], j + e[1]):
                    continue
                nxt = ((i + e[0], j + e[1]), e)
                if nxt in prev:
                    continue
                prev[nxt] = st
                if nxt[0] == self.door_node:
                    out = []
                    cur = nxt
                    while cur != start:
                        out.append(cur[0])
                        cur = prev[cur]
                    return out[::-1]
                queue.append(nxt)
        raise AssertionError("door node unreachable")  # pragma: no cover

    def render(
        self,
        b: _Builder,
        rng: np.random.Generator,
        nodes: list[tuple[int, int]],
        d_entry: tuple[int, int],
        d_exit: tuple[int, int] | None,
        *,
        stop_p: float = 0.08,
    ) -> float:
        """Draw the walk over ``nodes`` (the turtle is on the entry lane, heading to nodes[0]). Segments are cut
        at mid-edge with new speed factors (0.7-0.9), sometimes with a short stop. With ``d_exit`` the turtle is
        left heading out of the last node (the caller goes on straight); returns the current speed factor."""
        t = b.turtle
        dirs = [(q[0] - p[0], q[1] - p[1]) for p, q in zip(nodes[:-1], nodes[1:], strict=True)]
        d_in_list = [d_entry] + dirs
        d_out_list = dirs + [d_exit]
        sf = _u(rng, (0.7, 0.9))
        for k, node in enumerate(nodes):
            d_in, d_out = d_in_list[k], d_out_list[k]
            P = self._xy(node)
            if d_out is None:
                t.advance_to(*P)
                break
            if d_out != d_in:
                t.advance_to(*(P - self.R * self.frame.vec(*d_in)))
                cross = d_in[0] * d_out[1] - d_in[1] * d_out[0]
                t.arc(self.R, cross * math.pi / 2)
            if k == len(nodes) - 1:
                break
            vout = self.frame.vec(*d_out)
            start_free = P + (self.R if d_out != d_in else 0.0) * vout
            nxt_out = d_out_list[k + 1]
            end_free = self._xy(nodes[k + 1]) - (self.R if (nxt_out is not None and nxt_out != d_out) else 0.0) * vout
            t.advance_to(*(0.5 * (start_free + end_free)))
            if rng.random() < 0.45:
                b.path("walk", "flat_classroom", speed_factor=sf)
                sf = _u(rng, (0.7, 0.9))
                if rng.random() < stop_p:
                    b.stay("stop", "standing", _u(rng, (2.0, 5.0), 2), flexible=True)
        if d_exit is None:
            b.path("walk", "flat_classroom", speed_factor=sf)
        return sf


# ----------------------------------------------------------------------------------------------------------------
# Activities
# ----------------------------------------------------------------------------------------------------------------


def _door_time(rng: np.random.Generator) -> float:
    return _u(rng, DOOR_DURATION_S, 2)


def _corridor_walking(T: float, rng: np.random.Generator, speed, building: str) -> tuple[dict, list[Segment]]:
    p = BUILDINGS[building]
    L = round(float(rng.uniform(30.0, 60.0)), 1)
    W = _u(rng, p["corridor_width_m"], 2)
    ceil = _u(rng, p["ceiling_m"], 2)
    sc = _Scene("corridor", building)
    sc.floor("corridor", _rect(0.0, -W / 2, L, W / 2), 0.0, "corridor")
    sc.ceiling(_rect(0.0, -W / 2, L, W / 2), ceil)
    south = sc.wall([0.0, -W / 2], [L, -W / 2], 0.0, ceil, "corridor_side")
    north = sc.wall([L, W / 2], [0.0, W / 2], 0.0, ceil, "corridor_side")
    sc.wall([0.0, W / 2], [0.0, -W / 2], 0.0, ceil, "corridor_end")
    sc.wall([L, -W / 2], [L, W / 2], 0.0, ceil, "corridor_end")
    sc.side_doors(rng, south, 1.5, L - 2.0, -W / 2, 0.0, 1.0, "S")
    sc.side_doors(rng, north, 1.5, L - 2.0, W / 2, 0.0, -1.0, "N")
    r = W / 4
    x_lo, x_hi = 0.6 + r, L - 0.6 - r
    sc.d["layout"] = {
        "corridor": {
            "origin": [0.0, 0.0],
            "heading": 0.0,
            "length_m": L,
            "width_m": W,
            "ceiling_m": ceil,
            "lanes_y_m": [-W / 4, W / 4],
            "u_turn_radius_m": r,
            "u_turn_x_m": [x_lo, x_hi],
        }
    }
    doors = {
        "S": [d for d in sc.d["doors"] if d["id"].startswith("S")],
        "N": [d for d in sc.d["doors"] if d["id"].startswith("N")],
    }

    b = _Builder(x_lo, -W / 4, 0.0, 0.0, speed)
    t = b.turtle
    stop_mean = float(rng.uniform(12.0, 25.0))
    p_door = float(rng.uniform(0.15, 0.3))
    sf = _u(rng, (0.9, 1.1))
    next_stop = float(rng.exponential(stop_mean))
    east = True
    done = False
    while not done and b.elapsed("walk", sf) < T:
        y = -W / 4 if east else W / 4
        dirn = 1.0 if east else -1.0
        x0 = float(t.xy[0])
        x_end = x_hi if east else x_lo
        pass_len = abs(x_end - x0)
        events: list[tuple[float, str, str | None]] = []
        pos = next_stop
        while pos < pass_len:
            events.append((pos, "stop", None))
            pos += float(rng.exponential(stop_mean))
        next_stop = pos - pass_len
        for door in doors["S" if east else "N"]:
            s = (door["position"][0] - x0) * dirn
            if 0.0 < s < pass_len and rng.random() < p_door:
                events.append((s, "door", door["id"]))
        events.sort(key=lambda e: e[0])
        last = -math.inf
        for s, kind, ref in events:
            if s < 0.8 or s > pass_len - 0.8 or s - last < 1.5:
                continue
            last = s
            t.advance_to(x0 + dirn * s, y)
            b.path("walk", "flat_corridor", speed_factor=sf)
            sf = _u(rng, (0.9, 1.1))
            if kind == "stop":
                b.stay("stop", "standing", _u(rng, STOP_DURATION_S, 2), flexible=True)
            else:
                b.stay("door", "door", _door_time(rng), heading=t.heading - math.pi / 2, ref=ref)
            if b.time >= T:
                done = True
                break
        if not done:
            t.advance_to(x_end, y)
            t.arc(r, math.pi)
            east = not east
    b.path("walk", "flat_corridor", speed_factor=sf)
    b.trim(T, min_stationary_s=STOP_DURATION_S[0])
    return sc.finish(), b.segments


def _classroom_walking(T: float, rng: np.random.Generator, speed, building: str) -> tuple[dict, list[Segment]]:
    sc = _Scene("classroom", building)
    cls = _Classroom(sc, _Classroom.draw_dims(rng), _Frame(), rng)
    sc.d["layout"] = {"classroom": cls.layout()}
    b = _Builder(*cls.door_xy, 0.0, cls.frame.heading(math.pi), speed)
    v = _speed_for("walk", speed)
    nodes, _ = cls.random_nodes(rng, cls.door_node, (-1, 0), length_m=T * v * 0.95 + 10.0)
    cls.render(b, rng, nodes, (-1, 0), None)
    b.trim(T)
    return sc.finish(), b.segments


def _stairs(T: float, rng: np.random.Generator, speed, building: str) -> tuple[dict, list[Segment]]:
    p = BUILDINGS[building]
    ceil = _u(rng, p["ceiling_m"], 2)
    n_storeys = int(rng.integers(3, 6))
    sc = _Scene("stairwell", building)
    sw = _Stairwell(sc, _Frame(), _Stairwell.draw_geometry(rng, p), n_storeys=n_storeys, prefix="S", ceiling_m=ceil)
    W, c, D_f, H = sw.W, sw.c, sw.D_f, sw.H
    Lcs = _u(rng, (9.0, 14.0), 2)
    x_end = -D_f - Lcs
    for k in range(n_storeys + 1):
        z = k * H
        top = k == n_storeys
        hgt = ceil if top else H
        sc.floor(f"corridor{k}", _rect(x_end, -W / 2, -D_f, W / 2), z, "corridor")
        sc.ceiling(_rect(x_end, -W / 2, -D_f, W / 2), z + (ceil if top else H - 0.2))
        s = sc.wall([x_end, -W / 2], [-D_f, -W / 2], z, hgt, "corridor_side")
        n = sc.wall([-D_f, W / 2], [x_end, W / 2], z, hgt, "corridor_side")
        sc.wall([x_end, W / 2], [x_end, -W / 2], z, hgt, "corridor_end")
        sc.side_doors(rng, s, x_end + 0.5, -D_f - 1.5, -W / 2, z, 1.0, f"F{k}S")
        sc.side_doors(rng, n, x_end + 0.5, -D_f - 1.5, W / 2, z, -1.0, f"F{k}N")
    sc.d["layout"] = {
        "stairwell": sw.layout(),
        "corridors": {"length_m": Lcs, "width_m": W, "x_range_m": [x_end, -D_f], "ceiling_m": ceil},
    }

    ell = 3.5  # lane change length
    out_lo, out_hi = ell + 1.2, Lcs - c - 0.8

    b = _Builder(x_end + 1.5, -c, 0.0, 0.0, speed)
    t = b.turtle

    def approach_a0() -> None:
        t.advance_to(-D_f, -c)
        b.path("walk", "flat_corridor", speed_factor=_u(rng, (0.9, 1.1)))
        t.advance_to(0.0, -c)
        b.path("walk", "landing")

    def bottom_loop() -> None:
        # at the foot of A_0 heading -x (after a descent): out into the corridor, U-turn right, back, change lane
        t.advance_to(-D_f, -c)
        b.path("walk", "landing")
        d_out = float(rng.uniform(out_lo, out_hi))
        t.advance_to(-D_f - d_out, -c)
        t.arc(c, -math.pi)
        t.advance_to(-D_f - ell - 0.3, c)
        t.shift(-2 * c, ell)
        approach_a0()

    def cycle(k: int) -> None:
        sw.ascend(b, 0, k)
        z = t.z
        t.advance_to(-D_f, c)
        b.path("walk", "landing")
        d_out = float(rng.uniform(out_lo, out_hi))
        t.advance_to(-D_f - d_out, c)
        t.arc(c, math.pi)
        t.advance_to(-D_f - ell - 0.3, -c)
        t.shift(2 * c, ell)
        t.advance_to(-D_f, c)
        b.path("walk", "flat_corridor", speed_factor=_u(rng, (0.9, 1.1)))
        t.advance_to(sw.tread, c)
        b.path("walk", "landing")
        assert abs(t.z - z) < 1e-9
        sw.descend(b, k, 0)

    def laps() -> None:
        # corridor laps from the foot of A_0 heading -x (after a descent), until the target (then trimmed)
        t.advance_to(-D_f, -c)
        b.path("walk", "landing")
        sf = _u(rng, (0.9, 1.1))
        x_w, x_e = x_end + 0.8 + c, -D_f - 0.3 - c
        while b.elapsed("walk", sf) < T:
            t.advance_to(x_w, -c)
            t.arc(c, -math.pi)
            t.advance_to(x_e, c)
            t.arc(c, -math.pi)
        b.path("walk", "flat_corridor", speed_factor=sf)

    approach_a0()
    first = True
    while b.time < T:
        cp0 = b.checkpoint()
        if not first:
            bottom_loop()
        rem = T - b.time
        chosen = None
        for k in range(n_storeys, 0, -1):
            cp = b.checkpoint()
            cycle(k)
            if b.time - cp[-1] <= rem:  # whole cycles only: the remainder is filled by corridor laps
                chosen = k
                break
            b.restore(cp)
        if chosen is None:
            if not first:
                b.restore(cp0)
                break
            cycle(1)
        first = False
    if b.time < T:
        laps()
    b.trim(T)
    return sc.finish(), b.segments


def _gym(building: str, box: tuple[float, float, float, float], course: dict) -> _Scene:
    x0, y0, x1, y1 = box
    sc = _Scene("gym", building)
    sc.floor("gym", _rect(x0, y0, x1, y1), 0.0, "gym")
    sc.ceiling(_rect(x0, y0, x1, y1), 6.0)
    for a, b in (((x0, y0), (x1, y0)), ((x1, y0), (x1, y1)), ((x1, y1), (x0, y1)), ((x0, y1), (x0, y0))):
        sc.wall(list(a), list(b), 0.0, 6.0, "gym")
    sc.d["layout"] = {"course": course}
    return sc


def _fill_trials(b: _Builder, T: float, rng: np.random.Generator, trial: Callable[[], None]) -> None:
    """Trials separated by rests (15-45 s); the last rest is stretched so that the route ends at T."""
    t0 = b.time
    trial()
    tau = b.time - t0
    while True:
        rem = T - b.time
        if rem <= 1e-9:
            break
        if rem < 5.0 + 0.75 * tau:  # not worth another trial: stretch the last rest instead
            last = b.segments[-1]
            if last.kind == "stop":  # lengthen the trial's final stop into the rest
                last.duration_s += rem
                b.flexible[-1] = True
                b.time += rem
            else:
                b.stay("stop", "standing", rem, heading=_body_heading_end(b), flexible=True)
            break
        rest = min(float(rng.uniform(*CHAMP_REST_S)), max(5.0, rem - tau))
        b.stay("stop", "standing", round(rest, 2), flexible=True, heading=_body_heading_end(b))
        trial()


def _body_heading_end(b: _Builder) -> float:
    seg = b.segments[-1]
    if seg.stationary:
        return seg.heading
    return _wrap(b.turtle.heading + seg.facing)


def _champ_edgren(T: float, rng: np.random.Generator, speed, building: str) -> tuple[dict, list[Segment]]:
    sp = EDGREN_CONE_SPACING_M
    half = (EDGREN_N_CONES - 1) / 2 * sp
    course = {
        "test": "edgren_side_step",
        "n_cones": EDGREN_N_CONES,
        "cone_spacing_m": sp,
        "line_start": [0.0, -half],
        "line_direction": [0.0, 1.0],
        "start": [0.0, 0.0],
        "facing": 0.0,
        "test_duration_s": EDGREN_TEST_S,
        "turn_points_y_m": [-half, half],
    }
    sc = _gym(building, (-6.0, -6.0, 6.0, 6.0), course)
    for k in range(EDGREN_N_CONES):
        sc.cone((0.0, -half + k * sp), "edgren_line", f"E{k + 1}", height=0.15)
    b = _Builder(0.0, 0.0, 0.0, 0.0, speed)
    v = _speed_for("side_step", speed)

    def trial() -> None:
        b.stay("stop", "standing", _u(rng, (2.0, 4.0), 2), heading=0.0)
        left = EDGREN_TEST_S * v
        target = -half  # to the right first
        while left > 1e-9:
            y = float(b.turtle.xy[1])
            step = min(abs(target - y), left)
            if step < 1e-9:
                target = -target
                continue
            b.straight_to(0.0, y + math.copysign(step, target - y), "side_step", "side_step", body_heading=0.0)
            left -= step
            if abs(float(b.turtle.xy[1]) - target) < 1e-9:
                target = -target
        b.stay("stop", "standing", _u(rng, (1.0, 2.0), 2), heading=0.0)
        b.straight_to(0.0, 0.0, "side_step", "side_step", body_heading=0.0)

    _fill_trials(b, T, rng, trial)
    return sc.finish(), b.segments


def _champ_illinois(T: float, rng: np.random.Generator, speed, building: str) -> tuple[dict, list[Segment]]:
    Lc, Wc, sp = ILLINOIS_LENGTH_M, ILLINOIS_WIDTH_M, ILLINOIS_CONE_SPACING_M
    xs = [Lc / 2 + sp * (k - 1.5) for k in range(4)]
    yc = Wc / 2
    posture = str(rng.choice(["prone", "standing"]))
    course = {
        "test": "illinois_agility",
        "length_m": Lc,
        "width_m": Wc,
        "centre_cone_spacing_m": sp,
        "start": [0.0, 0.5],
        "finish": [0.0, Wc - 0.5],
        "facing": 0.0,
        "start_posture": posture,
        "weave_offset_m": 0.6,
        "turn_radius_m": 0.5,
    }
    sc = _gym(building, (-4.0, -3.0, Lc + 4.0, Wc + 3.0), course)
    for xy, role, label in (
        ((0.0, 0.0), "start", "start"),
        ((Lc, 0.0), "turn", "turn1"),
        ((Lc, Wc), "turn", "turn2"),
        ((0.0, Wc), "finish", "finish"),
    ):
        sc.cone(xy, role, label)
    for k, x in enumerate(xs):
        sc.cone((x, yc), "centre", f"C{k + 1}")
    A, r = 0.6, 0.5
    b = _Builder(0.0, 0.5, 0.0, 0.0, speed)
    t = b.turtle

    def trial() -> None:
        b.stay("stop", "standing", _u(rng, (2.0, 4.0), 2), heading=0.0)
        t.set_heading(0.0)
        t.advance_to(Lc - r, 0.5)
        t.arc(r, math.pi)
        t.shift(-(yc - A - 0.5 - 2 * r), 2.0)
        t.advance_to(xs[0], yc - A)
        t.arc(A, -math.pi)
        for k in range(3):
            t.shift(-2 * A if k % 2 == 0 else 2 * A, sp)
        t.arc(A, math.pi)
        for k in range(3):
            t.shift(2 * A if k % 2 == 0 else -2 * A, sp)
        t.arc(A, -math.pi / 2)
        t.advance_to(xs[0] - A, Wc - 0.5 - 2 * r - r)
        t.arc(r, -math.pi / 2)
        t.advance_to(Lc - r, Wc - 0.5 - 2 * r)
        t.arc(r, math.pi)
        t.advance_to(0.0, Wc - 0.5)
        b.path("run", "run", flexible=False)
        b.stay("stop", "standing", _u(rng, (2.0, 4.0), 2))
        # walk back behind the start line to the start, arriving facing the course
        t.forward(0.3)
        t.arc(1.0, math.pi / 2)
        t.advance_to(-1.3, 1.5)
        t.arc(1.0, math.pi / 2)
        t.advance_to(0.0, 0.5)
        b.path("walk", "flat_corridor", speed_factor=_u(rng, (0.8, 1.0)), flexible=False)

    _fill_trials(b, T, rng, trial)
    return sc.finish(), b.segments


def _champ_ttest(T: float, rng: np.random.Generator, speed, building: str) -> tuple[dict, list[Segment]]:
    F, S, o = TTEST_FORWARD_M, TTEST_SIDE_M, TTEST_TOUCH_OFFSET_M
    course = {
        "test": "t_test",
        "forward_m": F,
        "side_m": S,
        "touch_offset_m": o,
        "start": [-o, 0.0],
        "facing": 0.0,
        "sequence": [
            "run forward A-B",
            "shuffle left B-C",
            "shuffle right C-D",
            "shuffle left D-B",
            "run backward B-A",
        ],
    }
    sc = _gym(building, (-4.0, -S - 3.0, F + 4.0, S + 3.0), course)
    for xy, label in (((0.0, 0.0), "A"), ((F, 0.0), "B"), ((F, S), "C"), ((F, -S), "D")):
        sc.cone(xy, "start_finish" if label == "A" else "touch", label)
    b = _Builder(-o, 0.0, 0.0, 0.0, speed)
    xb = F - o

    def trial() -> None:
        b.stay("stop", "standing", _u(rng, (2.0, 4.0), 2), heading=0.0)
        b.straight_to(xb, 0.0, "run", "run", body_heading=0.0)
        b.straight_to(xb, S, "side_step", "side_step", body_heading=0.0)
        b.straight_to(xb, -S, "side_step", "side_step", body_heading=0.0)
        b.straight_to(xb, 0.0, "side_step", "side_step", body_heading=0.0)
        b.straight_to(-o, 0.0, "walk_backward", "backward", body_heading=0.0)
        b.stay("stop", "standing", _u(rng, (2.0, 3.0), 2), heading=0.0)

    _fill_trials(b, T, rng, trial)
    return sc.finish(), b.segments


def _treadmill(T: float, rng: np.random.Generator, speed, building: str) -> tuple[dict, list[Segment]]:
    Lx, Wy = _u(rng, (7.0, 10.0), 2), _u(rng, (5.0, 8.0), 2)
    deck = _u(rng, (0.18, 0.25))
    belt_l, belt_w = _u(rng, (1.5, 1.8), 2), _u(rng, (0.5, 0.6), 2)
    x, y = round(Lx / 2, 6), round(Wy / 2, 6)
    sc = _Scene("lab", building)
    sc.floor("lab", _rect(0.0, 0.0, Lx, Wy), 0.0, "lab")
    sc.floor(
        "treadmill_belt", _rect(x - belt_l / 2, y - belt_w / 2, x + belt_l / 2, y + belt_w / 2), deck, "treadmill_belt"
    )
    sc.ceiling(_rect(0.0, 0.0, Lx, Wy), 3.2)
    for a, c in (((0, 0), (Lx, 0)), ((Lx, 0), (Lx, Wy)), ((Lx, Wy), (0, Wy)), ((0, Wy), (0, 0))):
        sc.wall(list(a), list(c), 0.0, 3.2, "lab")
    sc.d["equipment"].append(
        {
            "type": "treadmill",
            "position": [x, y, 0.0],
            "heading": 0.0,
            "belt_length_m": belt_l,
            "belt_width_m": belt_w,
            "deck_height_m": deck,
            "handrail_height_m": 1.0,
        }
    )
    sc.d["layout"] = {"lab": {"size_m": [Lx, Wy]}, "treadmill": {"position": [x, y, deck], "heading": 0.0}}
    seg = Segment(
        "treadmill", "treadmill", np.array([[x, y, deck]]), speed_factor=1.0, duration_s=float(T), heading=0.0
    )
    return sc.finish(), [seg]


def _building_route(T: float, rng: np.random.Generator, speed, building: str) -> tuple[dict, list[Segment]]:
    p = BUILDINGS[building]
    ceil = _u(rng, p["ceiling_m"], 2)
    sc = _Scene("building", building)
    geom = _Stairwell.draw_geometry(rng, p)
    dims = _Classroom.draw_dims(rng)
    dims["j_door"] = _Classroom.N_COLS  # door at the classroom's west end, towards stairwell A
    c = 0.5 * (geom["flight_width_m"] + geom["well_m"])
    W = 2 * geom["flight_width_m"] + geom["well_m"]
    D_f = round(max(1.2, c + _Stairwell.E + 0.5), 3)  # as in _Stairwell
    x0_cls = _u(rng, (2.0, 4.0), 2)
    Lx, Wy = dims["Lx"], dims["Wy"]
    Lc = round(x0_cls + Wy + 7.0 + float(rng.uniform(0.0, 15.0)), 1)
    swA = _Stairwell(sc, _Frame(-D_f, 0.0, math.pi), geom, n_storeys=1, prefix="A", ceiling_m=ceil)
    swB = _Stairwell(sc, _Frame(Lc + D_f, 0.0, 0.0), geom, n_storeys=1, prefix="B", ceiling_m=ceil)
    assert swA.D_f == D_f
    H = swA.H
    floors_walls: dict[int, dict[str, int]] = {}
    for k in range(2):
        z = k * H
        sc.floor(f"corridor{k}", _rect(0.0, -W / 2, Lc, W / 2), z, "corridor")
        sc.ceiling(_rect(0.0, -W / 2, Lc, W / 2), z + min(ceil, H - 0.2))
        hgt = H if k == 0 else ceil
        floors_walls[k] = {
            "S": sc.wall([0.0, -W / 2], [Lc, -W / 2], z, hgt, "corridor_side"),
            "N": sc.wall([Lc, W / 2], [0.0, W / 2], z, hgt, "corridor_side"),
            "W": sc.wall([0.0, W / 2], [0.0, -W / 2], z, hgt, "stairwell_partition"),
            "E": sc.wall([Lc, -W / 2], [Lc, W / 2], z, hgt, "stairwell_partition"),
        }
    # classroom south of the ground corridor, its back wall (door) on the corridor's south wall
    cls = _Classroom(sc, dims, _Frame(x0_cls + Wy, -W / 2 - Lx, math.pi / 2), rng, door_wall=floors_walls[0]["S"])
    X_d = float(cls.door_xy[0])
    dw = round(W - 0.3, 3)
    doorA = [
        sc.door(f"stairA{k}", floors_walls[k]["W"], (0.0, 0.0), k * H, dw, (1.0, 0.0), leaves=2)["id"] for k in range(2)
    ]
    doorB = [
        sc.door(f"stairB{k}", floors_walls[k]["E"], (Lc, 0.0), k * H, dw, (-1.0, 0.0), leaves=2)["id"] for k in range(2)
    ]
    cls_span = (x0_cls, x0_cls + Wy)
    sc.side_doors(rng, floors_walls[0]["S"], 1.0, Lc - 1.5, -W / 2, 0.0, 1.0, "G_S", exclude=[cls_span])
    sc.side_doors(rng, floors_walls[0]["N"], 1.0, Lc - 1.5, W / 2, 0.0, -1.0, "G_N")
    sc.side_doors(rng, floors_walls[1]["S"], 1.0, Lc - 1.5, -W / 2, H, 1.0, "F1_S")
    sc.side_doors(rng, floors_walls[1]["N"], 1.0, Lc - 1.5, W / 2, H, -1.0, "F1_N")
    sc.d["layout"] = {
        "corridor": {
            "origin": [0.0, 0.0],
            "heading": 0.0,
            "length_m": Lc,
            "width_m": W,
            "ceiling_m": ceil,
            "floors_z_m": [0.0, H],
        },
        "classroom": cls.layout(),
        "stairwells": {"A": swA.layout(), "B": swB.layout()},
        "loop": [
            "classroom",
            "classroom_door",
            "corridor0 west",
            "stairA0",
            "stairs up A",
            "stairA1",
            "corridor1 east",
            "stairB1",
            "stairs down B",
            "stairB0",
            "corridor0 west",
            "classroom_door",
        ],
    }

    r_c = 0.5
    ell = 3.5
    v = _speed_for("walk", speed)
    y_in = -W / 2 + DOOR_STANDOFF_M  # corridor-side standoff of the classroom door
    y_out = -W / 2 - DOOR_STANDOFF_M  # classroom-side standoff

    # the route starts standing in the door-side aisle, one lane in from the door, heading to the back
    j_d = cls.j_door
    start_xy = cls.frame.xy(0.5 * (cls.X[-3] + cls.X[-2]), cls.Y[j_d])
    b = _Builder(*start_xy, 0.0, cls.frame.heading(0.0), speed)
    t = b.turtle

    def corridor_sf() -> float:
        return _u(rng, (0.9, 1.1))

    def weave_and_exit(budget_s: float, first: bool) -> None:
        start, d_in = ((len(cls.X) - 2, j_d), (1, 0)) if first else (cls.door_node, (-1, 0))
        nodes, d = cls.random_nodes(rng, start, d_in, max(0.0, budget_s) * v * 0.8, min_moves=0 if first else 3)
        nodes = nodes + cls.back_to_door(nodes[-1], d)
        sf = cls.render(b, rng, nodes, d_in, (1, 0))
        t.advance_to(X_d, y_out)
        b.path("walk", "flat_classroom", speed_factor=sf)

    def loop(budget_s: float, first: bool) -> None:
        if not first:
            b.stay("door", "door", _door_time(rng), ref=cls.door["id"])
        weave_and_exit(budget_s, first)
        b.stay("door", "door", _door_time(rng), ref=cls.door["id"])
        t.advance_to(X_d, c - r_c)
        t.arc(r_c, math.pi / 2)
        t.advance_to(DOOR_STANDOFF_M, c)
        b.path("walk", "flat_corridor", speed_factor=corridor_sf())
        b.stay("door", "door", _door_time(rng), ref=doorA[0])
        t.advance_to(*swA.foot_a())
        b.path("walk", "landing", ref=swA.landing_ids[("floor", 0)])
        swA.ascend(b, 0, 1)
        t.advance_to(-DOOR_STANDOFF_M, -c)
        b.path("walk", "landing", ref=swA.landing_ids[("floor", 1)])
        b.stay("door", "door", _door_time(rng), ref=doorA[1])
        x_mid = float(rng.uniform(1.5, Lc - ell - 2.0))
        t.advance_to(x_mid, -c)
        t.shift(2 * c, ell)
        t.advance_to(Lc - DOOR_STANDOFF_M, c)
        b.path("walk", "flat_corridor", speed_factor=corridor_sf())
        b.stay("door", "door", _door_time(rng), ref=doorB[1])
        t.advance_to(*swB.top_b())
        b.path("walk", "landing", ref=swB.landing_ids[("floor", 1)])
        swB.descend(b, 1, 0)
        t.advance_to(Lc + DOOR_STANDOFF_M, -c)
        b.path("walk", "landing", ref=swB.landing_ids[("floor", 0)])
        b.stay("door", "door", _door_time(rng), ref=doorB[0])
        t.advance_to(Lc - 0.5, -c)
        t.shift(-2 * c, ell)
        t.advance_to(X_d + r_c, c)
        t.arc(r_c, math.pi / 2)
        t.advance_to(X_d, y_in)
        b.path("walk", "flat_corridor", speed_factor=corridor_sf())

    cp = b.checkpoint()
    loop(0.0, True)  # dry run: the time of a loop without classroom weaving
    F = b.time - cp[-1]
    b.restore(cp)
    n_loops = max(1, round(T / (F + 45.0)))
    first = True
    while b.time < T:
        rem = T - b.time
        if not first and rem < 0.5 * F:
            break
        loops_left = max(1, round(rem / (F + 45.0))) if not first else n_loops
        loop(max(0.0 if first else 10.0, rem / loops_left - F), first)
        first = False
    if b.time < T:  # finish in the classroom
        b.stay("door", "door", _door_time(rng), ref=cls.door["id"])
        nodes, _ = cls.random_nodes(rng, cls.door_node, (-1, 0), length_m=(T - b.time) * v + 10.0)
        cls.render(b, rng, nodes, (-1, 0), None)
    b.trim(T)
    return sc.finish(), b.segments


_ACTIVITY_BUILDERS: dict[str, Callable] = {
    "corridor_walking": _corridor_walking,
    "classroom_walking": _classroom_walking,
    "stairs": _stairs,
    "champ_edgren": _champ_edgren,
    "champ_illinois": _champ_illinois,
    "champ_ttest": _champ_ttest,
    "treadmill": _treadmill,
    "building_route": _building_route,
}


def build_route(
    activity: str,
    duration_s: float,
    seed: int,
    *,
    preferred_speed_m_s: float | Mapping[str, float] = 1.3,
    building: str | None = None,
) -> Route:
    """The route of ``activity`` for ``seed`` (what :func:`route_for_activity` builds after drawing the seed)."""
    if activity not in _ACTIVITY_BUILDERS:
        raise ValueError(f"unknown activity {activity!r}; expected one of {ACTIVITIES}")
    if not duration_s > 0:
        raise ValueError("duration_s must be positive")
    if building is not None and building not in BUILDINGS:
        raise ValueError(f"unknown building {building!r}; expected one of {tuple(BUILDINGS)}")
    rng = np.random.default_rng(seed)
    drawn = str(rng.choice(TRAINING_BUILDINGS))
    bid = building if building is not None else drawn
    scene, segments = _ACTIVITY_BUILDERS[activity](float(duration_s), rng, preferred_speed_m_s, bid)
    return Route(name=f"{activity}_{bid}_{seed}", activity=activity, scene=scene, segments=segments, seed=int(seed))


def route_for_activity(
    activity: str,
    duration_s: float,
    rng: np.random.Generator,
    *,
    preferred_speed_m_s: float | Mapping[str, float] = 1.3,
    building: str | None = None,
) -> Route:
    """Route of ``activity`` filling about ``duration_s`` at the preferred speed.

    One integer seed is drawn from ``rng`` (kept in ``Route.seed``; :func:`build_route` rebuilds the route
    from it); the building is drawn among :data:`TRAINING_BUILDINGS` unless ``building`` forces one (e.g.
    :data:`GENERALISATION_BUILDING`). ``preferred_speed_m_s`` is one speed for all kinds or a mapping kind ->
    speed (missing kinds use ``"walk"``), used to size the route.
    """
    seed = int(rng.integers(0, 2**31 - 1))
    return build_route(activity, duration_s, seed, preferred_speed_m_s=preferred_speed_m_s, building=building)
