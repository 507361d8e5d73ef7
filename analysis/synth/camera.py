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
   :func:`analysis.synth.scene.flight_steps`), stringers and soffits, handrails, desks, chairs, cones,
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

The ray caster is :mod:`analysis.synth.raycast` and the shading (materials, textures, light)
:mod:`analysis.synth.shading`; this module re-exports their public names.

Conventions as in :mod:`analysis.synth.routes`: metres, x east, y north, z up, yaw CCW from +x; pitch
is positive *down*. Camera frame: right-handed, forward, left, up.
"""

from __future__ import annotations

import math
import os
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from ..io.constants import TIME_INDEX
from .raycast import (
    CEILING,
    CONE,
    DOOR,
    EQUIPMENT,
    FLOOR,
    FURNITURE,
    HANDRAIL,
    KIND_NAMES,
    LANDING,
    NONE,
    RISER,
    STAIR_PRIMITIVE_KINDS,
    STAIR_SIDE,
    TREAD,
    WALL,
    Primitives,
    RayCaster,
    doors_passed,
    scene_primitives,
)
from .shading import building_look, shade

__all__ = [
    "CEILING",
    "CONE",
    "DOOR",
    "EQUIPMENT",
    "FLOOR",
    "FURNITURE",
    "HANDRAIL",
    "KIND_NAMES",
    "LANDING",
    "NONE",
    "RISER",
    "STAIR_PRIMITIVE_KINDS",
    "STAIR_SIDE",
    "TREAD",
    "WALL",
    "Primitives",
    "building_look",
    "camera_poses",
    "doors_passed",
    "render",
    "scene_primitives",
    "stairs_visible",
    "write_trial_video",
]

EYE_HEIGHT_FRACTION = 0.93
STANDING_PITCH_DEG = 15.0
PITCH_LIMITS_DEG = (10.0, 45.0)
MAX_DISTANCE_M = 15.0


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
    caster = RayCaster(prims, width, height, fov_deg, max_distance_m)
    rng = np.random.default_rng([int(seed), 4242])
    times = poses.index.to_numpy(dtype=float)
    gain = np.exp(_ou(rng, times, 4.0, 0.12)) if photometric else np.ones(times.size)
    yy, xx = np.mgrid[0:height, 0:width]
    rad2 = ((xx + 0.5 - width / 2) ** 2 + (yy + 0.5 - height / 2) ** 2) / ((width / 2) ** 2 + (height / 2) ** 2)
    vignette = (1.0 - 0.45 * rad2).astype(np.float32)[..., None]
    prev = None
    for i, (origin, rot, fz, ang) in enumerate(_pose_rows(poses)):
        best, depth, dirs = caster.cast(origin, rot)
        lin = shade(caster, look, origin, best, depth, dirs, fz).reshape(height, width, 3)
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
    caster = RayCaster(prims, width, height, fov_deg, max_distance_m)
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
