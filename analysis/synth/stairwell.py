"""The U-shaped stairwell builder (two flights per storey, mid and floor landings, handrails)."""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from .route_builder import RouteBuilder, uniform_rounded
from .scene import Frame, SceneBuilder

__all__ = ["Stairwell"]


class Stairwell:
    """U-shaped stairwell in a local frame: flight A_k goes +u on lane v = -c from floor k to the mid landing,
    flight B_k goes -u on lane v = +c from the mid landing to floor k + 1. Floor landings lie at u <= tread
    (corridors attach at u = -D_f), mid landings at u >= run. Landing paths: a straight, a 180 deg turn of
    radius c around the well's end, a short straight (so that flights are entered straight)."""

    E = 0.1  # straight run-off at both ends of a landing path

    def __init__(
        self, scene: SceneBuilder, frame: Frame, geom: Mapping, *, n_storeys: int, prefix: str, ceiling_m: float
    ):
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
            "riser_m": uniform_rounded(rng, params["riser_m"]),
            "tread_m": uniform_rounded(rng, params["tread_m"]),
            "flight_width_m": uniform_rounded(rng, params["flight_width_m"], 2),
            "well_m": uniform_rounded(rng, params["well_m"], 2),
            "nosing_m": float(params["nosing_m"]),
            "landing_extra_m": uniform_rounded(rng, (0.0, 0.2), 2),
        }

    def fid(self, lane: str, k: int) -> str:
        return f"{self.prefix}{k}{lane}"

    def _flight(self, scene: SceneBuilder, lane: str, k: int) -> None:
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

    def _build(self, scene: SceneBuilder, ceiling_m: float) -> None:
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

    def _walk_flight(self, b: RouteBuilder, lane: str, k: int, up: bool) -> None:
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

    def _landing(self, b: RouteBuilder, kind: str, k: int, up: bool) -> None:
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

    def ascend(self, b: RouteBuilder, k_from: int, k_to: int) -> None:
        """From the foot of flight A_{k_from} (heading in) to the top of B_{k_to - 1} (heading -u)."""
        for k in range(k_from, k_to):
            if k > k_from:
                self._landing(b, "floor", k, up=True)
            self._walk_flight(b, "A", k, up=True)
            self._landing(b, "mid", k, up=True)
            self._walk_flight(b, "B", k, up=True)

    def descend(self, b: RouteBuilder, k_from: int, k_to: int) -> None:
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
