"""Drawing routes: a turtle that draws path polylines and a builder that cuts them into timed segments."""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from .route_model import Segment, cut_polyline, segment_duration_s, speed_for, wrap_angle

__all__ = ["RouteBuilder", "Turtle", "uniform_rounded"]

_ARC_STEP_RAD = math.radians(6.0)


class Turtle:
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


class RouteBuilder:
    """Accumulates segments: path segments are the turtle points drawn since the previous one."""

    def __init__(self, x: float, y: float, z: float, heading: float, speed: float | Mapping[str, float]):
        self.turtle = Turtle(x, y, z, heading)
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
        return self.time + self.pending_length() / (speed_for(kind, self.speed) * speed_factor)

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
            facing=wrap_angle(facing),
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
            kind, terrain, np.array([self.turtle.pts[-1]]), duration_s=float(duration_s), heading=wrap_angle(h), ref=ref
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
                s_cut = keep * speed_for(seg.kind, self.speed) * seg.speed_factor
                if s_cut < min_path_m:
                    del self.segments[i], self.flexible[i]
                else:
                    seg.path = cut_polyline(seg.path, s_cut)
        self.time = float(sum(segment_duration_s(s, self.speed) for s in self.segments))


def uniform_rounded(rng: np.random.Generator, lohi: tuple[float, float], nd: int = 3) -> float:
    """A uniform draw from ``lohi`` rounded to ``nd`` decimals (the layouts keep mm precision)."""
    return round(float(rng.uniform(*lohi)), nd)
