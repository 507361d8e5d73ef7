"""Head-mounted world-camera (Pupil Labs Core) video of a synthetic walk.

Three steps turn a generated trial into the video its world camera would have filmed:

1. :func:`camera_poses` -- per video frame, the camera pose from the 60 Hz ground truth: eye height
   (0.93 x stature above the floor point under the pelvis, so it follows the stairs), vertical bob at
   twice and lateral sway at the stride frequency (from the gait phase), yaw from the body heading and a
   gaze pitch that puts the optical axis on the floor about ``look_ahead_s`` x speed ahead (clamped to
   10-45 deg down; ~15 deg when standing), plus seeded gaze jitter.
2. :func:`render` -- vectorised numpy ray casting against the scene turned once per trial into planar
   parallelogram primitives (:func:`scene_primitives`): floors, ceilings and landings (axis-aligned
   rectangles), walls split around door openings, door panels, stair treads and risers (from
   :func:`analysis.synth.routes.flight_steps`), stringers and soffits, handrails, desks, chairs, cones,
   treadmill and whiteboard. Shading: material albedo from the building style (stairs from the same
   palette family as the floors, so colour does not give the terrain away), procedural textures from the
   hit point (tiles, terrazzo speckle, timber planks, carpet tiles, studs, ceiling panels, skirting),
   nosing bands, Lambert shading with a per-building light, distance fog, then per frame a slowly varying
   exposure gain, motion blur from the angular speed, vignetting, gamma and sensor noise.
3. :func:`write_trial_video` -- writes a Pupil Core recording with
   :func:`analysis.io.pupil.write_pupil_recording` on the kinematics clock; the camera starts
   ``start_offset_s`` before the suit.

The lead of stairs in the video is geometric: :func:`stairs_visible` counts pixels whose ray hits a
tread or riser, with the same ray caster, so stairs are seen because they are in front of the camera.

Conventions as in :mod:`analysis.synth.routes`: metres, x east, y north, z up, yaw CCW from +x; pitch
is positive *down*. Camera frame: right-handed, forward, left, up.
"""

from __future__ import annotations

import math
import os
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from ..io.constants import TIME_INDEX
from .routes import flight_steps

__all__ = [
    "KIND_NAMES",
    "STAIR_PRIMITIVE_KINDS",
    "Primitives",
    "camera_poses",
    "render",
    "scene_primitives",
    "stairs_visible",
    "write_trial_video",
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

EYE_HEIGHT_FRACTION = 0.93
STANDING_PITCH_DEG = 15.0
PITCH_LIMITS_DEG = (10.0, 45.0)
MAX_DISTANCE_M = 15.0

# texture ids
TX_PLAIN, TX_TILES, TX_TERRAZZO, TX_CARPET, TX_CONCRETE, TX_TIMBER, TX_STUDS, TX_WALL, TX_CEILING = range(9)
_MATERIAL_TEXTURE = {
    "vinyl": TX_TILES,
    "terrazzo": TX_TERRAZZO,
    "carpet_tiles": TX_CARPET,
    "concrete": TX_CONCRETE,
    "timber": TX_TIMBER,
    "rubber": TX_STUDS,
    "rubber_on_steel": TX_STUDS,
}
#: stair material -> multiplicative tint of the building's floor colour (same palette family as the floors)
_STAIR_TINT = {
    "concrete": (1.04, 1.02, 0.98),
    "terrazzo": (1.03, 1.02, 1.00),
    "timber": (1.18, 1.02, 0.82),
    "rubber_on_steel": (1.10, 1.10, 1.12),
}
_HANDRAIL_RGB = {
    "painted_steel": (0.35, 0.38, 0.42),
    "oak": (0.55, 0.38, 0.22),
    "stainless_glass": (0.70, 0.72, 0.74),
    "galvanised_steel": (0.60, 0.62, 0.62),
}
#: lighting -> (rgb tint, level, ambient fraction, light elevation deg)
_LIGHTING = {
    "fluorescent": ((1.00, 1.00, 0.97), 1.00, 0.45, 65.0),
    "warm_led": ((1.05, 0.97, 0.86), 0.95, 0.50, 60.0),
    "daylight_led": ((0.98, 1.00, 1.04), 1.10, 0.55, 70.0),
    "cold_led": ((0.92, 0.98, 1.06), 0.85, 0.40, 55.0),
}
_DEFAULT_STYLE = {
    "wall_rgb": [0.85, 0.85, 0.82],
    "floor_material": "vinyl",
    "floor_rgb": [0.55, 0.55, 0.55],
    "stair_material": "concrete",
    "nosing_rgb": [0.2, 0.2, 0.2],
    "handrail_material": "painted_steel",
    "door_rgb": [0.45, 0.30, 0.20],
    "lighting": "fluorescent",
}


# ----------------------------------------------------------------------------------------------------------
# camera poses
# ----------------------------------------------------------------------------------------------------------


def _ou(rng: np.random.Generator, t: np.ndarray, tau_s: float, sd: float) -> np.ndarray:
    """Ornstein-Uhlenbeck samples at (possibly irregular) times ``t`` with stationary sd ``sd``."""
    out = np.empty(t.size)
    if t.size == 0:
        return out
    eps = rng.standard_normal(t.size)
    out[0] = sd * eps[0]
    dt = np.diff(t, prepend=t[0])
    a = np.exp(-np.maximum(dt, 0.0) / tau_s)
    for i in range(1, t.size):
        out[i] = a[i] * out[i - 1] + sd * math.sqrt(1.0 - a[i] * a[i]) * eps[i]
    return out


def _smooth(t: np.ndarray, x: np.ndarray, sigma_s: float) -> np.ndarray:
    """Gaussian smoothing of x(t) for roughly regular t."""
    if t.size < 3:
        return x.copy()
    dt = float(np.median(np.diff(t)))
    s = sigma_s / max(dt, 1e-9)
    half = int(math.ceil(3 * s))
    if half < 1:
        return x.copy()
    k = np.exp(-0.5 * (np.arange(-half, half + 1) / s) ** 2)
    k /= k.sum()
    xp = np.pad(x, half, mode="edge")
    return np.convolve(xp, k, mode="valid")


def camera_poses(
    truth: pd.DataFrame,
    height_m: float,
    frame_times_s: np.ndarray,
    *,
    look_ahead_s: float = 1.5,
    seed: int = 0,
) -> pd.DataFrame:
    """Camera pose per video frame from the 60 Hz ground truth of a generated trial.

    Returns a DataFrame indexed by ``time_s`` (the frame times) with ``x_m, y_m, z_m`` (camera centre),
    ``yaw_rad`` (CCW from +x), ``pitch_rad`` (down positive), ``roll_rad``, ``floor_z_m``, ``speed_m_s``,
    ``look_distance_m`` (horizontal distance to the gazed floor point the pitch was aimed at) and
    ``angular_speed_rad_s``. Frame times outside the truth are clamped to its ends.
    """
    ft = np.asarray(frame_times_s, dtype=float)
    tt = truth.index.to_numpy(dtype=float)
    rng = np.random.default_rng([int(seed), 7321])

    def at(col: str, times: np.ndarray) -> np.ndarray:
        return np.interp(times, tt, truth[col].to_numpy(dtype=float))

    x, y, zf = at("x_m", ft), at("y_m", ft), at("z_m", ft)
    heading = at("heading_rad", ft)
    speed = np.abs(at("speed_m_s", ft))
    phase = truth["right_gait_phase"].to_numpy(dtype=float)
    walking = np.isfinite(phase)
    ph = np.nan_to_num(phase) * 2 * np.pi
    c = np.interp(ft, tt, np.where(walking, np.cos(ph), 0.0))
    s = np.interp(ft, tt, np.where(walking, np.sin(ph), 0.0))
    walk_w = np.clip(np.hypot(c, s), 0.0, 1.0) * np.clip(at("locomotion_weight", ft), 0.0, 1.0)
    phi = np.arctan2(s, c)  # stride phase angle at the frame

    eye = EYE_HEIGHT_FRACTION * float(height_m)
    amp_bob = walk_w * (0.010 + 0.008 * np.clip(speed / 1.4, 0.0, 1.5))  # 2-4 cm peak to peak
    bob = -amp_bob * np.cos(2.0 * phi)  # lowest at double support (heel strikes), twice per stride
    sway = walk_w * 0.015 * np.sin(phi)  # lateral, once per stride
    left = np.stack([-np.sin(heading), np.cos(heading)], axis=1)
    cx, cy = x + sway * left[:, 0], y + sway * left[:, 1]
    cz = zf + eye + bob

    # gaze: where the walker will be look_ahead_s from now (ahead along the path, floor height there)
    tf = np.clip(ft + look_ahead_s, tt[0], tt[-1])
    fx, fy, fz = at("x_m", tf), at("y_m", tf), at("z_m", tf)
    dist = np.hypot(fx - x, fy - y)
    dist = np.maximum(dist, look_ahead_s * speed * 0.5)
    drop = np.maximum(cz - fz, 0.3)
    walk_pitch = np.degrees(np.arctan2(drop, np.maximum(dist, 1e-3)))
    moving = np.clip((speed - 0.15) / 0.35, 0.0, 1.0)
    pitch_deg = moving * walk_pitch + (1.0 - moving) * STANDING_PITCH_DEG
    pitch_deg = np.clip(_smooth(ft, pitch_deg, 0.25), *PITCH_LIMITS_DEG)
    pitch = np.radians(pitch_deg) + _ou(rng, ft, 0.4, math.radians(1.5))
    yaw = heading + _ou(rng, ft, 0.6, math.radians(2.5))
    roll = walk_w * math.radians(1.0) * np.sin(phi) + _ou(rng, ft, 0.8, math.radians(0.7))

    if ft.size > 1:
        dt = np.maximum(np.gradient(ft), 1e-6)
        ang = np.sqrt(np.gradient(yaw) ** 2 + np.gradient(pitch) ** 2 + np.gradient(roll) ** 2) / dt
    else:
        ang = np.zeros(ft.size)
    return pd.DataFrame(
        {
            "x_m": cx,
            "y_m": cy,
            "z_m": cz,
            "yaw_rad": yaw,
            "pitch_rad": pitch,
            "roll_rad": roll,
            "floor_z_m": zf,
            "speed_m_s": speed,
            "look_distance_m": drop / np.tan(np.radians(pitch_deg)),
            "angular_speed_rad_s": ang,
        },
        index=pd.Index(ft, name=TIME_INDEX),
    )


def _rotation(yaw: float, pitch: float, roll: float) -> np.ndarray:
    """Columns: forward, left, up of the camera in world coordinates."""
    cy, sy, cp, sp = math.cos(yaw), math.sin(yaw), math.cos(pitch), math.sin(pitch)
    fwd = np.array([cy * cp, sy * cp, -sp])
    left0 = np.array([-sy, cy, 0.0])
    up0 = np.cross(fwd, left0)
    cr, sr = math.cos(roll), math.sin(roll)
    left = cr * left0 + sr * up0
    up = -sr * left0 + cr * up0
    return np.stack([fwd, left, up], axis=1)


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


def building_look(scene: Mapping, building_style: Mapping | None = None, seed: int = 0) -> dict:
    """Colours, textures and light of a trial: the scene's building style (or ``building_style``), jittered."""
    style = dict(_DEFAULT_STYLE)
    style.update(scene.get("style") or {})
    if building_style:
        style.update(building_style)
    rng = np.random.default_rng([int(seed), 1931])
    jit = lambda rgb, a=0.04: np.clip(np.asarray(rgb, float) * (1 + rng.uniform(-a, a, 3)), 0, 1)  # noqa: E731
    floor = jit(style["floor_rgb"])
    stair = np.clip(floor * np.asarray(_STAIR_TINT.get(style["stair_material"], (1.0, 1.0, 1.0))), 0, 1)
    tint, level, ambient, elev = _LIGHTING.get(style["lighting"], _LIGHTING["fluorescent"])
    az = rng.uniform(0, 2 * np.pi)
    el = math.radians(elev + rng.uniform(-10, 10))
    return {
        "floor_rgb": floor,
        "floor_tex": _MATERIAL_TEXTURE.get(style["floor_material"], TX_PLAIN),
        "stair_rgb": jit(stair),
        "stair_tex": _MATERIAL_TEXTURE.get(style["stair_material"], TX_CONCRETE),
        "wall_rgb": jit(style["wall_rgb"], 0.03),
        "door_rgb": jit(style["door_rgb"]),
        "nosing_rgb": jit(style["nosing_rgb"]),
        "ceiling_rgb": jit([0.86, 0.86, 0.84], 0.03),
        "handrail_rgb": jit(_HANDRAIL_RGB.get(style["handrail_material"], (0.5, 0.5, 0.5))),
        "tint": np.asarray(tint) * rng.uniform(0.97, 1.03, 3),
        "level": 0.85 * level * rng.uniform(0.85, 1.15),
        "ambient": ambient,
        "light_dir": np.array([math.cos(el) * math.cos(az), math.cos(el) * math.sin(az), math.sin(el)]),
        "fog_m": rng.uniform(14.0, 22.0),
    }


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


class _Caster:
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


# ----------------------------------------------------------------------------------------------------------
# shading
# ----------------------------------------------------------------------------------------------------------


def _hash(ix: np.ndarray, iy: np.ndarray, salt: int = 0) -> np.ndarray:
    """Deterministic integer hash of lattice cells -> [0, 1)."""
    h = ix.astype(np.int64) * 374761393 + iy.astype(np.int64) * 668265263 + salt * 1442695041
    h = (h ^ (h >> 13)) * 1274126177
    h = h ^ (h >> 16)
    return (h & 0xFFFF).astype(np.float32) / 65536.0


def _texture(tex: np.ndarray, s: np.ndarray, r: np.ndarray) -> np.ndarray:
    """Brightness factor per pixel from texture id and texture coordinates (metres)."""
    out = np.ones(s.shape, dtype=np.float32)
    fine = _hash(np.floor(s * 80), np.floor(r * 80), 3) - 0.5
    for tid in np.unique(tex):
        m = tex == tid
        if not m.any():
            continue
        ss, rr, fn = s[m], r[m], fine[m]
        if tid == TX_TILES:
            cell = _hash(np.floor(ss / 0.6), np.floor(rr / 0.6), 1) - 0.5
            fs, fr = np.mod(ss, 0.6), np.mod(rr, 0.6)
            grout = (np.minimum(fs, fr) < 0.01).astype(np.float32)
            val = 1 + 0.08 * cell + 0.05 * fn - 0.25 * grout
        elif tid == TX_TERRAZZO:
            chip = _hash(np.floor(ss * 40), np.floor(rr * 40), 5)
            val = 1 + 0.25 * (chip - 0.5) * (chip > 0.7) + 0.06 * fn
        elif tid == TX_CARPET:
            cell = _hash(np.floor(ss / 0.5), np.floor(rr / 0.5), 2) - 0.5
            flip = _hash(np.floor(ss / 0.5), np.floor(rr / 0.5), 9) > 0.5
            stripe = np.sin(np.where(flip, ss, rr) * 2 * np.pi / 0.02)
            val = 1 + 0.10 * cell + 0.05 * stripe + 0.12 * fn
        elif tid == TX_CONCRETE:
            mott = _hash(np.floor(ss * 8), np.floor(rr * 8), 4) - 0.5
            val = 1 + 0.08 * mott + 0.10 * fn
        elif tid == TX_TIMBER:
            plank = np.floor(rr / 0.12)
            off = _hash(plank, plank * 0 + 1, 6)
            grain = np.sin((ss * 0.5 + off * 7) * 2 * np.pi * 4 + 2 * np.sin(ss * 3 + rr * 5))
            seam = (np.mod(rr, 0.12) < 0.004).astype(np.float32)
            val = 1 + 0.15 * (off - 0.5) + 0.06 * grain - 0.3 * seam + 0.03 * fn
        elif tid == TX_STUDS:
            ds = np.mod(ss, 0.05) - 0.025
            dr = np.mod(rr, 0.05) - 0.025
            stud = (ds * ds + dr * dr) < 0.009**2
            val = 1 + 0.12 * stud + 0.04 * fn
        elif tid == TX_WALL:  # paint; the skirting is added in _shade from the height above the wall base
            val = 1 + 0.03 * fn + 0.02 * (_hash(np.floor(ss * 4), np.floor(rr * 4), 8) - 0.5)
        elif tid == TX_CEILING:
            fs, fr = np.mod(ss, 0.6), np.mod(rr, 0.6)
            grid = (np.minimum(fs, fr) < 0.015).astype(np.float32)
            light = (np.mod(ss, 2.4) < 0.6) & (np.mod(rr, 2.4) < 1.2)
            val = 1 - 0.2 * grid + 0.6 * light + 0.02 * fn
        else:
            val = 1 + 0.04 * fn
        out[m] = val
    return out


def _shade(
    caster: _Caster,
    look: Mapping,
    origin: np.ndarray,
    best: np.ndarray,
    depth: np.ndarray,
    dirs: np.ndarray,
    floor_z: float,
) -> np.ndarray:
    """Linear RGB (H*W, 3) float32 of the hits."""
    p = caster.p
    hit = best >= 0
    rgb = np.empty((best.size, 3), dtype=np.float32)
    rgb[:] = 0.04 * look["level"]
    if not hit.any():
        return rgb
    bi = best[hit]
    t = depth[hit]
    pt = origin.astype(np.float32) + t[:, None] * dirs[hit]
    s = (pt * p.tex_s[bi]).sum(1)
    r = (pt * p.tex_r[bi]).sum(1)
    alb = p.rgb[bi] * _texture(p.texture[bi], s, r)[:, None]
    # bands: nosings on treads, shadow under the nosing on risers
    v = ((pt - p.origin[bi]) * p.a2[bi]).sum(1)
    bnd = p.band[bi]
    inb = (v >= bnd[:, 0]) & (v <= bnd[:, 1]) & (bnd[:, 1] > bnd[:, 0])
    alb[inb] = p.band_rgb[bi][inb]
    # skirting: the bottom 10 cm of walls above the floor level they stand on
    kind = p.kind[bi]
    wall = (kind == WALL) & (np.mod(pt[:, 2] - p.origin[bi][:, 2], 50.0) < 0.10)
    alb[wall] *= 0.55
    nrm = p.normal[bi]
    lam = np.abs(np.einsum("nj,j->n", nrm, look["light_dir"].astype(np.float32)))
    amb = look["ambient"]
    light = look["level"] * (amb + (1 - amb) * lam)
    fog = np.exp(-t / look["fog_m"]).astype(np.float32)
    col = alb * (light * fog)[:, None] * look["tint"].astype(np.float32)
    col += (1 - fog)[:, None] * 0.10 * look["level"]
    rgb[hit] = col
    return rgb


# ----------------------------------------------------------------------------------------------------------
# rendering
# ----------------------------------------------------------------------------------------------------------


def _pose_rows(poses: pd.DataFrame) -> Iterator[tuple[np.ndarray, np.ndarray, float, float]]:
    cols = [poses[c].to_numpy(dtype=float) for c in ("x_m", "y_m", "z_m", "yaw_rad", "pitch_rad", "roll_rad")]
    fz = poses["floor_z_m"].to_numpy(dtype=float) if "floor_z_m" in poses else cols[2] - 1.6
    ang = poses["angular_speed_rad_s"].to_numpy(dtype=float) if "angular_speed_rad_s" in poses else np.zeros(len(poses))
    for i in range(len(poses)):
        origin = np.array([cols[0][i], cols[1][i], cols[2][i]])
        yield origin, _rotation(cols[3][i], cols[4][i], cols[5][i]), float(fz[i]), float(ang[i])


def render(
    scene: Mapping,
    poses: pd.DataFrame,
    *,
    width: int = 160,
    height: int = 120,
    fov_deg: float = 90.0,
    seed: int = 0,
    building_style: Mapping | None = None,
    return_ids: bool = False,
    photometric: bool = True,
    max_distance_m: float = MAX_DISTANCE_M,
) -> Iterator[Any]:
    """Yield one ``(height, width, 3)`` uint8 RGB frame per row of ``poses`` (from :func:`camera_poses`).

    ``fov_deg`` is the horizontal field of view of a pinhole camera (the Pupil Core world camera is about
    100 x 80 deg; lens distortion is not modelled). ``building_style`` overrides keys of
    ``scene["style"]``. With ``return_ids`` yield ``(frame, kinds)`` where ``kinds`` is the
    ``(height, width)`` int array of primitive kinds (:data:`KIND_NAMES`; 0 = nothing hit).
    ``photometric=False`` skips exposure changes, noise, blur and vignetting. The same seed gives the
    same frames.
    """
    look = building_look(scene, building_style, seed)
    prims = scene_primitives(scene, look, doors_passed(scene, poses))
    caster = _Caster(prims, width, height, fov_deg, max_distance_m)
    rng = np.random.default_rng([int(seed), 4242])
    times = poses.index.to_numpy(dtype=float)
    gain = np.exp(_ou(rng, times, 4.0, 0.12)) if photometric else np.ones(times.size)
    yy, xx = np.mgrid[0:height, 0:width]
    rad2 = ((xx + 0.5 - width / 2) ** 2 + (yy + 0.5 - height / 2) ** 2) / ((width / 2) ** 2 + (height / 2) ** 2)
    vignette = (1.0 - 0.45 * rad2).astype(np.float32)[..., None]
    prev = None
    for i, (origin, rot, fz, ang) in enumerate(_pose_rows(poses)):
        best, depth, dirs = caster.cast(origin, rot)
        lin = _shade(caster, look, origin, best, depth, dirs, fz).reshape(height, width, 3)
        if photometric:
            lin = lin * (gain[i] * vignette)
            alpha = float(np.clip(ang * 0.12, 0.0, 0.6))
            if prev is not None and alpha > 0:
                lin = (1 - alpha) * lin + alpha * prev
            prev = lin
        img = np.power(np.clip(lin, 0.0, 1.0), 1 / 2.2)
        if photometric:
            img = img + rng.normal(0.0, 0.012, img.shape).astype(np.float32)
        frame = np.clip(img * 255.0 + 0.5, 0, 255).astype(np.uint8)
        if return_ids:
            kinds = np.where(best >= 0, prims.kind[np.maximum(best, 0)], NONE).reshape(height, width)
            yield frame, kinds
        else:
            yield frame


def stairs_visible(
    scene: Mapping,
    poses: pd.DataFrame,
    *,
    width: int = 80,
    height: int = 60,
    fov_deg: float = 90.0,
    threshold: float = 0.05,
    max_distance_m: float = MAX_DISTANCE_M,
    return_fraction: bool = False,
) -> np.ndarray:
    """Per pose: does more than ``threshold`` of the image show stair treads or risers?

    Uses the same ray caster as :func:`render` (at a lower default resolution). With ``return_fraction``
    return the fraction of stair pixels instead of the boolean.
    """
    prims = scene_primitives(scene, building_look(scene, None, 0), doors_passed(scene, poses))
    caster = _Caster(prims, width, height, fov_deg, max_distance_m)
    stair = np.isin(prims.kind, STAIR_PRIMITIVE_KINDS)
    frac = np.empty(len(poses))
    for i, (origin, rot, _, _) in enumerate(_pose_rows(poses)):
        best, _, _ = caster.cast(origin, rot)
        frac[i] = float(np.mean((best >= 0) & stair[np.maximum(best, 0)]))
    return frac if return_fraction else frac > threshold


def write_trial_video(
    gen_or_route_and_truth: Any,
    folder: str | os.PathLike,
    *,
    fps: float = 30.0,
    width: int = 160,
    height: int = 120,
    fov_deg: float = 90.0,
    start_offset_s: float | None = None,
    seed: int = 0,
    height_m: float | None = None,
    start_time_system_s: float = 1_700_000_000.0,
    start_time_synced_s: float = 1000.0,
    codec: str | None = None,
) -> tuple[Path, float]:
    """Render a trial's world-camera video and write it as a Pupil Labs Core recording in ``folder``.

    ``gen_or_route_and_truth`` is a :class:`~analysis.synth.generator.GeneratedTrial` or a
    ``(route, truth[, height_m])`` tuple. The camera starts ``start_offset_s`` before the kinematics
    (default drawn from the seed in 0.5-1.5 s): frame k is at kinematics time ``k / fps - start_offset_s``
    (poses before the first kinematic sample hold the first pose) and at Pupil time
    ``start_time_synced_s + k / fps``, so ``read_pupil(folder).timestamps - start_offset_s`` are the
    kinematics times. Frames run until the end of the kinematics.

    Returns ``(folder, start_offset_s)``; the writer's files carry no offset, the caller records it.
    """
    from ..io.pupil import write_pupil_recording

    if hasattr(gen_or_route_and_truth, "route") and hasattr(gen_or_route_and_truth, "truth"):
        route, truth = gen_or_route_and_truth.route, gen_or_route_and_truth.truth
        if height_m is None:
            height_m = float(gen_or_route_and_truth.hd.metadata["height_m"])
    else:
        route, truth, *rest = gen_or_route_and_truth
        if height_m is None:
            height_m = float(rest[0]) if rest else 1.75
    rng = np.random.default_rng([int(seed), 99])
    if start_offset_s is None:
        start_offset_s = float(rng.uniform(0.5, 1.5))
    t_kin_end = float(truth.index[-1])
    n = int(math.floor((t_kin_end + start_offset_s) * fps)) + 1
    video_t = np.arange(n) / fps
    kin_t = video_t - start_offset_s
    poses = camera_poses(truth, height_m, kin_t, seed=seed)
    frames = render(route.scene, poses, width=width, height=height, fov_deg=fov_deg, seed=seed)
    folder = Path(folder)
    write_pupil_recording(
        folder,
        frames,
        start_time_synced_s + video_t,
        start_time_system_s=start_time_system_s,
        start_time_synced_s=start_time_synced_s,
        fps_hint=fps,
        codec=codec,
    )
    return folder, float(start_offset_s)
