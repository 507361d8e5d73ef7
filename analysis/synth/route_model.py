"""The route model of the synthetic cohort: :class:`Segment`, :class:`Route` and their ``*.route.json`` form.

A route is what one synthetic trial walks: a list of segments (level walking, stair ascent/descent, stops,
door openings, side steps, runs, backward walking, treadmill) whose ``path`` polylines give the floor point
under the pelvis, inside a scene (:mod:`analysis.synth.scene`). Conventions, durations and the scene schema
are documented in :mod:`analysis.synth.routes`. :func:`path_position` parametrises a path by its 3-D
polyline arc length and rounds its corners.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

__all__ = [
    "CORNER_RADIUS_M",
    "MAX_HEADING_RATE_RAD_PER_M",
    "ROUTE_FORMAT",
    "SEGMENT_KINDS",
    "STAIR_KINDS",
    "STATIONARY_KINDS",
    "TERRAINS",
    "Route",
    "Segment",
    "cut_polyline",
    "path_position",
    "segment_duration_s",
    "speed_for",
    "wrap_angle",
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
ROUTE_FORMAT = "synth-route/1"

CORNER_RADIUS_M = 0.25  #: fillet radius of sharp polyline corners (turn > 20 deg) in path_position
GENTLE_TURN_RAD = math.radians(20.0)  #: vertices turning less than this are treated as samples of a curve
GENTLE_RADIUS_M = 10.0  #: largest fillet radius at gentle vertices (capped by half the adjacent pieces)
MAX_HEADING_RATE_RAD_PER_M = 1.0 / 0.2  #: bound the routes are tested against
_EPS = 1e-12


def wrap_angle(angle: float) -> float:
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


def speed_for(kind: str, preferred_speed_m_s: float | Mapping[str, float]) -> float:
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
    return segment.length_m() / (speed_for(segment.kind, preferred_speed_m_s) * segment.speed_factor)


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


def cut_polyline(path: np.ndarray, s: float) -> np.ndarray:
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
