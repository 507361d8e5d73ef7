"""Ray casting of the head-camera renderer: a scene turned into planar primitives, and the per-pixel caster.

:func:`scene_primitives` turns a scene (schema in :mod:`analysis.synth.routes`) into :class:`Primitives`,
planar parallelograms with a kind, an albedo, a texture id and a band (nosings); :class:`RayCaster` casts
a camera's rays against them with per-tile frustum culling. Shading is :mod:`analysis.synth.shading`;
the camera, the renderer and the recording writer are :mod:`analysis.synth.camera`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import pandas as pd

from .scene import flight_steps

__all__ = [
    "KIND_NAMES",
    "STAIR_PRIMITIVE_KINDS",
    "Primitives",
    "RayCaster",
    "doors_passed",
    "scene_primitives",
]

# primitive kinds (per-pixel ids from render(..., return_ids=True)); 0 = nothing hit
NONE, FLOOR, CEILING, WALL, DOOR, TREAD, RISER, LANDING, HANDRAIL, FURNITURE, CONE, EQUIPMENT, STAIR_SIDE = range(13)
KIND_NAMES: tuple[str, ...] = (
    "none",
    "floor",
    "ceiling",
    "wall",
    "door",
    "tread",
    "riser",
    "landing",
    "handrail",
    "furniture",
    "cone",
    "equipment",
    "stair_side",
)
STAIR_PRIMITIVE_KINDS: tuple[int, ...] = (TREAD, RISER)

# texture ids
TX_PLAIN, TX_TILES, TX_TERRAZZO, TX_CARPET, TX_CONCRETE, TX_TIMBER, TX_STUDS, TX_WALL, TX_CEILING = range(9)


# ----------------------------------------------------------------------------------------------------------
# scene -> primitives
# ----------------------------------------------------------------------------------------------------------


@dataclass
class Primitives:
    """Planar parallelograms ``origin + u * e1 + v * e2`` (0 <= u, v <= 1) with their look."""

    origin: np.ndarray  # (P, 3)
    e1: np.ndarray
    e2: np.ndarray
    kind: np.ndarray  # (P,) int
    rgb: np.ndarray  # (P, 3) linear albedo
    texture: np.ndarray  # (P,) int
    band_rgb: np.ndarray  # (P, 3) nosing band colour
    band: np.ndarray  # (P, 2) band on v in [band0, band1] (treads: nosing; risers: shadow under the nosing)

    def __post_init__(self) -> None:
        n = np.cross(self.e1, self.e2)
        self.normal = n / np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-12)
        # dual basis in the plane: (p - origin) . a1 = u, (p - origin) . a2 = v
        g11 = (self.e1 * self.e1).sum(1)
        g12 = (self.e1 * self.e2).sum(1)
        g22 = (self.e2 * self.e2).sum(1)
        det = g11 * g22 - g12 * g12
        self.a1 = (g22 / det)[:, None] * self.e1 - (g12 / det)[:, None] * self.e2
        self.a2 = (g11 / det)[:, None] * self.e2 - (g12 / det)[:, None] * self.e1
        self.center = self.origin + 0.5 * (self.e1 + self.e2)
        self.radius = 0.5 * np.maximum(
            np.linalg.norm(self.e1 + self.e2, axis=1), np.linalg.norm(self.e1 - self.e2, axis=1)
        )
        # texture axes: horizontal surfaces use world x, y; others the horizontal direction in the plane and z
        horiz = np.abs(self.normal[:, 2]) > 0.9
        t = np.where(horiz[:, None], np.array([1.0, 0.0, 0.0]), np.cross([0.0, 0.0, 1.0], self.normal))
        t /= np.maximum(np.linalg.norm(t, axis=1, keepdims=True), 1e-12)
        self.tex_s = np.where(horiz[:, None], t, t)
        self.tex_r = np.where(horiz[:, None], np.array([0.0, 1.0, 0.0]), np.array([0.0, 0.0, 1.0]))
        self.length1 = np.linalg.norm(self.e2, axis=1)  # metric length of v (for bands)
        for name in (
            "origin",
            "e1",
            "e2",
            "normal",
            "a1",
            "a2",
            "center",
            "radius",
            "tex_s",
            "tex_r",
            "rgb",
            "band_rgb",
        ):
            setattr(self, name, np.ascontiguousarray(getattr(self, name), dtype=np.float32))

    def __len__(self) -> int:
        return int(self.kind.size)


class _Builder:
    def __init__(self) -> None:
        self.rows: list[tuple] = []

    def quad(self, origin, e1, e2, kind, rgb, texture=TX_PLAIN, band=(0.0, 0.0), band_rgb=(0.0, 0.0, 0.0)) -> None:
        e1, e2 = np.asarray(e1, float), np.asarray(e2, float)
        if np.linalg.norm(np.cross(e1, e2)) < 1e-8:
            return
        self.rows.append((np.asarray(origin, float), e1, e2, kind, np.asarray(rgb, float), texture, band, band_rgb))

    def vertical(self, p0, p1, z0, z1, kind, rgb, texture=TX_PLAIN) -> None:
        p0, p1 = np.asarray(p0, float)[:2], np.asarray(p1, float)[:2]
        self.quad([p0[0], p0[1], z0], [p1[0] - p0[0], p1[1] - p0[1], 0.0], [0.0, 0.0, z1 - z0], kind, rgb, texture)

    def box(self, center_xy, z0, z1, length, width, yaw, kind, rgb, top=True, sides=True) -> None:
        c, s = math.cos(yaw), math.sin(yaw)
        f, lft = np.array([c, s]) * length / 2, np.array([-s, c]) * width / 2
        cxy = np.asarray(center_xy, float)[:2]
        corners = [cxy - f - lft, cxy + f - lft, cxy + f + lft, cxy - f + lft]
        if top:
            a, b, d = corners[0], corners[1], corners[3]
            self.quad([a[0], a[1], z1], [*(b - a), 0.0], [*(d - a), 0.0], kind, rgb)
        if sides:
            for i in range(4):
                self.vertical(corners[i], corners[(i + 1) % 4], z0, z1, kind, rgb)

    def build(self) -> Primitives:
        if not self.rows:
            self.quad([0, 0, -100.0], [1e-3, 0, 0], [0, 1e-3, 0], NONE, (0, 0, 0))  # a placeholder nobody sees
        cols = list(zip(*self.rows, strict=True))
        return Primitives(
            origin=np.array(cols[0]),
            e1=np.array(cols[1]),
            e2=np.array(cols[2]),
            kind=np.array(cols[3], dtype=np.int16),
            rgb=np.clip(np.array(cols[4]), 0, 1),
            texture=np.array(cols[5], dtype=np.int16),
            band=np.array(cols[6], dtype=np.float32),
            band_rgb=np.array(cols[7], dtype=float),
        )


def _rectangles(polygon: list) -> list[tuple[float, float, float, float]]:
    """Cover a (rectilinear) polygon with axis-aligned rectangles: grid cells inside it, merged along x.

    Exact for the axis-aligned rectilinear polygons the scenes are made of; other polygons come out as a
    staircase approximation on the grid of their vertex coordinates.
    """
    p = np.asarray(polygon, float)
    xs, ys = np.unique(np.round(p[:, 0], 6)), np.unique(np.round(p[:, 1], 6))
    out = []
    q = np.vstack([p, p[:1]])
    for j in range(ys.size - 1):
        yc = 0.5 * (ys[j] + ys[j + 1])
        run = None
        for i in range(xs.size - 1):
            xc = 0.5 * (xs[i] + xs[i + 1])
            inside = False  # even-odd rule
            for (x0, y0), (x1, y1) in zip(q[:-1], q[1:], strict=True):
                if (y0 > yc) != (y1 > yc) and xc < x0 + (yc - y0) * (x1 - x0) / (y1 - y0):
                    inside = not inside
            if inside:
                run = (run[0], xs[i + 1]) if run else (xs[i], xs[i + 1])
            elif run:
                out.append((run[0], ys[j], run[1], ys[j + 1]))
                run = None
        if run:
            out.append((run[0], ys[j], run[1], ys[j + 1]))
    return out


def doors_passed(scene: Mapping, poses: pd.DataFrame | None, radius_m: float = 1.2) -> set[str]:
    """Ids of the doors the camera comes within ``radius_m`` (horizontally, same storey) of: these are open."""
    if poses is None or len(poses) == 0 or not scene["doors"]:
        return set()
    xy = poses[["x_m", "y_m"]].to_numpy(dtype=float)
    fz = poses["floor_z_m"].to_numpy(dtype=float) if "floor_z_m" in poses else poses["z_m"].to_numpy(dtype=float) - 1.6
    out = set()
    for door in scene["doors"]:
        p = np.asarray(door["position"], float)
        near = (np.hypot(xy[:, 0] - p[0], xy[:, 1] - p[1]) < radius_m) & (np.abs(fz - p[2]) < 1.0)
        if near.any():
            out.add(door["id"])
    return out


def scene_primitives(scene: Mapping, look: Mapping, open_doors: set[str] | frozenset = frozenset()) -> Primitives:
    """Turn a scene dict into :class:`Primitives` coloured by ``look`` (from :func:`building_look`).

    Doors in ``open_doors`` (e.g. :func:`doors_passed`) are drawn as open leaves, the others closed.
    """
    b = _Builder()
    for f in scene["floors"]:
        belt = "belt" in str(f.get("label", ""))
        rgb = (0.08, 0.08, 0.09) if belt else look["floor_rgb"]
        for x0, y0, x1, y1 in _rectangles(f["polygon"]):
            b.quad(
                [x0, y0, f["z"]], [x1 - x0, 0, 0], [0, y1 - y0, 0], FLOOR, rgb, TX_PLAIN if belt else look["floor_tex"]
            )
    for f in scene["ceilings"]:
        for x0, y0, x1, y1 in _rectangles(f["polygon"]):
            b.quad([x0, y0, f["z"]], [x1 - x0, 0, 0], [0, y1 - y0, 0], CEILING, look["ceiling_rgb"], TX_CEILING)
    for f in scene["landings"]:
        mid = f.get("kind") == "mid"
        rgb, tex = (look["stair_rgb"], look["stair_tex"]) if mid else (look["floor_rgb"], look["floor_tex"])
        for x0, y0, x1, y1 in _rectangles(f["polygon"]):
            b.quad([x0, y0, f["z"]], [x1 - x0, 0, 0], [0, y1 - y0, 0], LANDING, rgb, tex)

    doors = {d["id"]: d for d in scene["doors"]}
    for w in scene["walls"]:
        p0, p1 = np.asarray(w["start"], float), np.asarray(w["end"], float)
        length = float(np.linalg.norm(p1 - p0))
        if length < 1e-6:
            continue
        d = (p1 - p0) / length
        z0, z1 = float(w["z_bottom"]), float(w["z_bottom"]) + float(w["height_m"])
        cuts, cut_ids = [], {}
        for did in w.get("doors", []):
            door = doors.get(did)
            if door is None:
                continue
            sc = float(np.dot(np.asarray(door["position"][:2], float) - p0, d))
            hw = 0.5 * float(door["width_m"])
            dz = float(door["position"][2])
            cuts.append((max(sc - hw, 0.0), min(sc + hw, length), dz, dz + float(door["height_m"])))
            cut_ids[cuts[-1]] = did
        cuts.sort()
        s = 0.0
        for a, c, dz0, dz1 in cuts:
            if a > s:
                b.vertical(p0 + s * d, p0 + a * d, z0, z1, WALL, look["wall_rgb"], TX_WALL)
            if dz0 > z0:
                b.vertical(p0 + a * d, p0 + c * d, z0, dz0, WALL, look["wall_rgb"], TX_WALL)
            b.vertical(p0 + a * d, p0 + c * d, dz1, z1, WALL, look["wall_rgb"], TX_WALL)
            did = cut_ids[(a, c, dz0, dz1)]
            if did in open_doors:  # leaves swung 90 deg away from the side the route approaches from
                door = doors[did]
                away = -np.asarray(door.get("facing", [0.0, 0.0]), float)
                leaves = max(1, int(door.get("leaves", 1)))
                lw = (c - a) / leaves
                hinges = [p0 + a * d] if leaves == 1 else [p0 + a * d, p0 + c * d]
                for hinge in hinges:
                    b.vertical(hinge, hinge + lw * away, dz0, dz1, DOOR, look["door_rgb"], TX_PLAIN)
            else:
                b.vertical(p0 + a * d, p0 + c * d, dz0, dz1, DOOR, look["door_rgb"], TX_PLAIN)
            s = max(s, c)
        if s < length:
            b.vertical(p0 + s * d, p1, z0, z1, WALL, look["wall_rgb"], TX_WALL)

    for fl in scene["stair_flights"]:
        n, r, t = int(fl["n_steps"]), float(fl["riser_m"]), float(fl["tread_m"])
        nz = float(fl["nosing_m"])
        for st in flight_steps(fl):
            face = np.asarray(st["riser_face"], float)  # bl, br, tr, tl
            b.quad(
                face[0],
                face[1] - face[0],
                face[3] - face[0],
                RISER,
                look["stair_rgb"],
                look["stair_tex"],
                band=(max(0.0, 1.0 - 0.025 / r), 1.0),
                band_rgb=0.45 * look["stair_rgb"],
            )
            if st["tread"] is not None:
                tr = np.asarray(st["tread"], float)  # nosing-left, nosing-right, back-right, back-left
                depth = float(np.linalg.norm(tr[3] - tr[0]))
                b.quad(
                    tr[0],
                    tr[1] - tr[0],
                    tr[3] - tr[0],
                    TREAD,
                    look["stair_rgb"],
                    look["stair_tex"],
                    band=(0.0, min(1.0, (0.035 + nz) / depth)),
                    band_rgb=look["nosing_rgb"],
                )
        # stringers on both sides and the soffit under the flight
        s0 = np.asarray(fl["start"], float)
        dvec = np.asarray(fl["direction"], float)
        dvec = dvec / np.linalg.norm(dvec)
        left = np.array([-dvec[1], dvec[0], 0.0])
        pitch = np.array([dvec[0] * n * t, dvec[1] * n * t, n * r])
        hw = 0.5 * float(fl["width_m"])
        for side in (1.0, -1.0):
            o = s0 + side * hw * left
            b.quad(o + [0, 0, 0.05], pitch, [0, 0, -0.3], STAIR_SIDE, look["wall_rgb"] * 0.9, TX_WALL)
        b.quad(s0 + hw * left - [0, 0, 0.15], pitch, -2 * hw * left, STAIR_SIDE, look["wall_rgb"] * 0.85, TX_CONCRETE)

    for h in scene["handrails"]:
        pts = np.asarray(h["points"], float)
        top = float(h.get("height_m", 0.9))
        for p, q in zip(pts[:-1], pts[1:], strict=True):
            seg = q - p
            hor = np.array([-seg[1], seg[0], 0.0])
            hn = np.linalg.norm(hor)
            if hn < 1e-9:
                continue
            hor = hor / hn * 0.05
            o = p + [0, 0, top]
            b.quad(o, seg, [0, 0, -0.05], HANDRAIL, look["handrail_rgb"])
            b.quad(o - hor / 2, seg, hor, HANDRAIL, look["handrail_rgb"])

    for dk in scene["desks"]:
        L, W = (float(v) for v in dk["footprint"])
        z0, hgt, yaw = float(dk["position"][2]), float(dk["height_m"]), float(dk["yaw"])
        rgb = np.array([0.62, 0.50, 0.36]) if "teacher" in str(dk.get("role", "")) else np.array([0.72, 0.62, 0.46])
        b.box(dk["position"], z0 + hgt - 0.03, z0 + hgt, L, W, yaw, FURNITURE, rgb, top=True, sides=False)
        c, s = math.cos(yaw), math.sin(yaw)
        f, lf = np.array([c, s]) * L / 2, np.array([-s, c]) * W / 2
        cxy = np.asarray(dk["position"][:2], float)
        for sgn in (1, -1):  # end panels
            b.vertical(cxy + sgn * lf - f * 0.95, cxy + sgn * lf + f * 0.95, z0, z0 + hgt - 0.03, FURNITURE, rgb * 0.8)
        b.vertical(cxy + f * 0.9 - lf, cxy + f * 0.9 + lf, z0 + 0.3, z0 + hgt - 0.03, FURNITURE, rgb * 0.7)
    for ch in scene["chairs"]:
        L, W = (float(v) for v in ch["footprint"])
        z0, yaw = float(ch["position"][2]), float(ch["yaw"])
        seat, back = float(ch.get("seat_height_m", 0.45)), float(ch["height_m"])
        rgb = np.array([0.20, 0.28, 0.45])
        c, s = math.cos(yaw), math.sin(yaw)
        f, lf = np.array([c, s]) * L / 2, np.array([-s, c]) * W / 2
        cxy = np.asarray(ch["position"][:2], float)
        b.box(cxy, z0 + seat - 0.04, z0 + seat, L, W, yaw, FURNITURE, rgb, top=True, sides=False)
        b.vertical(cxy - f - lf, cxy - f + lf, z0 + seat + 0.15, z0 + back, FURNITURE, rgb * 0.85)
        b.vertical(cxy - f - lf, cxy + f + lf, z0, z0 + seat - 0.04, FURNITURE, np.array([0.25, 0.25, 0.27]))
        b.vertical(cxy - f + lf, cxy + f - lf, z0, z0 + seat - 0.04, FURNITURE, np.array([0.25, 0.25, 0.27]))
    for cn in scene["cones"]:
        p = np.asarray(cn["position"], float)
        hgt = float(cn.get("height_m", 0.3))
        for ang in (0.0, math.pi / 2):
            e = np.array([math.cos(ang), math.sin(ang), 0.0]) * 0.2
            b.quad(p - e / 2, e, [0, 0, hgt], CONE, (0.95, 0.40, 0.05))
    for eq in scene["equipment"]:
        if eq.get("type") == "treadmill":
            p, yaw = np.asarray(eq["position"], float), float(eq.get("heading", 0.0))
            L, W = float(eq["belt_length_m"]) + 0.3, float(eq["belt_width_m"]) + 0.25
            deck = float(eq["deck_height_m"])
            b.box(p, p[2], p[2] + deck - 0.005, L, W, yaw, EQUIPMENT, (0.30, 0.30, 0.32), top=False)
            c, s = math.cos(yaw), math.sin(yaw)
            f, lf = np.array([c, s]) * L / 2, np.array([-s, c]) * W / 2
            rail = float(eq.get("handrail_height_m", 1.0))
            for sgn in (1, -1):
                a0 = p[:2] + sgn * lf
                b.vertical(a0, a0 + f, p[2] + rail - 0.04, p[2] + rail, EQUIPMENT, (0.55, 0.55, 0.58))
            b.vertical(
                p[:2] + f - lf, p[:2] + f + lf, p[2] + rail - 0.1, p[2] + rail + 0.25, EQUIPMENT, (0.2, 0.2, 0.22)
            )
        elif eq.get("type") == "whiteboard":
            p = np.asarray(eq["position"], float)
            nrm = np.asarray(eq.get("facing", [0.0, 1.0]), float)
            along = np.array([-nrm[1], nrm[0]]) * float(eq.get("width_m", 3.0)) / 2
            hgt = float(eq.get("height_m", 1.2))
            b.vertical(p[:2] - along, p[:2] + along, p[2], p[2] + hgt, EQUIPMENT, (0.95, 0.95, 0.95))
    return b.build()


# ----------------------------------------------------------------------------------------------------------
# ray casting
# ----------------------------------------------------------------------------------------------------------


class RayCaster:
    """Per-trial precomputation: primitives, camera rays and screen tiles; ``cast`` gives per-pixel hits.

    Culling per frame: primitives farther than ``max_distance_m`` are dropped, then per screen tile
    (about 40 x 30 pixels) those whose four corners all lie outside one of the tile's frustum planes (or
    behind the camera); the rays of a tile are tested against the remaining primitives, all at once.
    """

    def __init__(
        self,
        prims: Primitives,
        width: int,
        height: int,
        fov_deg: float,
        max_distance_m: float,
        tile: tuple[int, int] = (40, 30),
    ):
        self.p = prims
        self.w, self.h = int(width), int(height)
        self.max_d = float(max_distance_m)
        f = (self.w / 2) / math.tan(math.radians(fov_deg) / 2)
        self.focal = f

        def ray(px: np.ndarray, py: np.ndarray) -> np.ndarray:  # camera coordinates: forward, left, up
            d = np.stack([np.ones_like(px, dtype=float), -(px - self.w / 2) / f, -(py - self.h / 2) / f], axis=-1)
            return d / np.linalg.norm(d, axis=-1, keepdims=True)

        gx, gy = np.meshgrid(np.arange(self.w) + 0.5, np.arange(self.h) + 0.5)
        self.dirs_cam = ray(gx, gy).reshape(-1, 3)
        self.tiles: list[np.ndarray] = []
        planes = []
        tw, th = tile
        for y0 in range(0, self.h, th):
            for x0 in range(0, self.w, tw):
                x1, y1 = min(x0 + tw, self.w), min(y0 + th, self.h)
                self.tiles.append((gy[y0:y1, x0:x1].astype(int) * self.w + gx[y0:y1, x0:x1].astype(int)).ravel())
                c = ray(np.array([x0, x1, x1, x0], float), np.array([y0, y0, y1, y1], float))
                mid = ray(np.array([(x0 + x1) / 2]), np.array([(y0 + y1) / 2]))[0]
                pl = []
                for k in range(4):
                    nrm = np.cross(c[k], c[(k + 1) % 4])
                    pl.append(nrm if nrm @ mid > 0 else -nrm)
                pl.append([1.0, 0.0, 0.0])
                planes.append(pl)
        self.planes_cam = np.asarray(planes, dtype=float)  # (T, 5, 3) inward normals through the centre
        corners = np.stack(
            [prims.origin, prims.origin + prims.e1, prims.origin + prims.e2, prims.origin + prims.e1 + prims.e2], axis=1
        )
        self.corners = corners.astype(np.float32)  # (P, 4, 3)

    def tile_lists(self, origin: np.ndarray, rot: np.ndarray) -> list[np.ndarray]:
        p = self.p
        o32 = origin.astype(np.float32)
        near = np.flatnonzero((np.linalg.norm(p.center - o32, axis=1) - p.radius < self.max_d) & (p.kind != NONE))
        if near.size == 0:
            return [near for _ in self.tiles]
        rel = self.corners[near] - o32  # (K, 4, 3)
        # einsum, not @: BLAS results depend on its thread count, and frames must not (determinism)
        planes = np.einsum("tpj,ij->tpi", self.planes_cam, rot).astype(np.float32)  # (T, 5, 3) world
        sd = np.einsum("kcj,tpj->tpkc", rel, planes)
        outside = np.any(np.all(sd < 0, axis=3), axis=1)  # (T, K)
        return [near[~outside[i]] for i in range(len(self.tiles))]

    def cast(self, origin: np.ndarray, rot: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(primitive index or -1, depth t, world ray directions) per pixel (flattened)."""
        dirs = np.einsum("nj,ij->ni", self.dirs_cam, rot).astype(np.float32)
        npix = dirs.shape[0]
        best = np.full(npix, -1, dtype=np.int64)
        depth = np.full(npix, np.inf, dtype=np.float32)
        p = self.p
        o32 = origin.astype(np.float32)
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            for pix, idx in zip(self.tiles, self.tile_lists(origin, rot), strict=True):
                k = idx.size
                if k == 0:
                    continue
                w = o32 - p.origin[idx]
                wn = -(w * p.normal[idx]).sum(1)
                wa1 = (w * p.a1[idx]).sum(1) - 0.5
                wa2 = (w * p.a2[idx]).sum(1) - 0.5
                m = np.concatenate([p.normal[idx], p.a1[idx], p.a2[idx]], axis=0).T.copy()  # (3, 3k)
                # coplanar tie-break: higher kinds (landings, treads over floors) win by a relative hair
                bias = (1.0 + 1e-5 * p.kind[idx].astype(np.float32)).astype(np.float32)
                dd = np.einsum("nj,jk->nk", dirs[pix], m)
                dn, d1, d2 = dd[:, :k], dd[:, k : 2 * k], dd[:, 2 * k :]
                t = np.divide(wn, dn)
                u = d1 * t
                u += wa1
                np.abs(u, out=u)
                v = d2 * t
                v += wa2
                np.abs(v, out=v)
                np.maximum(u, v, out=u)
                ok = u <= 0.5
                ok &= t > 1e-3
                t *= bias
                t[~ok] = np.inf
                j = np.argmin(t, axis=1)
                tj = t[np.arange(j.size), j]
                hit = np.isfinite(tj)
                best[pix] = np.where(hit, idx[j], -1)
                depth[pix] = np.where(hit, tj / bias[j], np.inf)
        return best, depth, dirs
