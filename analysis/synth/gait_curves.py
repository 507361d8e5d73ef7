"""The gait curves of the synthetic joint-angle patterns: published key points -> grid waveforms -> Fourier templates.

The key points, upper-body parameters, speed nodes, style SDs and cadence constants are read from
``analysis/synth/data/gait_curves.yaml`` (every table with its sources); this module turns them into one
``(512, 22, 3)`` grid pattern per mode and speed node and reduces it to :data:`N_HARMONICS` harmonics
(:func:`_template`). The public library is :mod:`analysis.synth.patterns`; the names with a leading
underscore here are shared with it only.

Examples
--------
>>> tpl = _template("walk")
>>> tpl.nodes.tolist(), tpl.coef.shape
([0.9, 1.3, 1.8], (3, 13, 66))
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, fields
from pathlib import Path

import numpy as np
from scipy.interpolate import PchipInterpolator

from ..io.constants import JOINTS, PLANES
from ..io.errors import DataFormatError
from .tables import DATA_DIR, load_table, mapping, number, numbers

__all__ = ["CURVES_FILE", "MODES", "N_HARMONICS", "STYLE_SD", "load_curves"]

#: The activities the library can generate.
MODES: tuple[str, ...] = (
    "walk",
    "stair_ascent",
    "stair_descent",
    "run",
    "walk_backward",
    "side_step",
    "ramp_up",
    "ramp_down",
    "stand",
    "door",
)

#: Harmonics kept in every waveform's Fourier series.
N_HARMONICS: int = 12

_G = 512  # grid on which key-point curves are built before the Fourier fit
_PH = np.arange(_G) / _G
_K = N_HARMONICS
_NJ, _NP = len(JOINTS), len(PLANES)
_NC = _NJ * _NP
_FR, _TR, _SG = (PLANES.index(p) for p in ("Frontal", "Transverse", "Sagittal"))
_J = {name: i for i, name in enumerate(JOINTS)}

_SPINE = ("jL5S1", "jL4L3", "jL1T12", "jT9T8")
_SPINE_SHARE = (0.35, 0.25, 0.20, 0.20)
_NECK = ("jT1C7", "jC1Head")
_NECK_SHARE = (0.6, 0.4)
_MIDLINE = (*_SPINE, *_NECK)
_LIMB = ("T4Shoulder", "Shoulder", "Elbow", "Wrist", "Hip", "Knee", "Ankle", "BallFoot")
_RIGHT = tuple(f"jRight{s}" for s in _LIMB)
_LEFT = tuple(f"jLeft{s}" for s in _LIMB)
_ARMS = ("T4Shoulder", "Shoulder", "Elbow", "Wrist")

#: Modes whose left side is the right side half a cycle later (and whose trunk is mirror-symmetric).
_SYMMETRIC = frozenset({"walk", "stair_ascent", "stair_descent", "run", "walk_backward", "ramp_up", "ramp_down"})
_CYCLIC = frozenset(MODES) - {"stand", "door"}

#: The curve tables (``data/gait_curves.yaml``).
CURVES_FILE: Path = DATA_DIR / "gait_curves.yaml"


# ---------------------------------------------------------------------------
# curve helpers (grid level)
# ---------------------------------------------------------------------------
def _keys(points) -> np.ndarray:
    """Periodic monotone cubic (PCHIP) through ``(phase, value)`` key points, on the grid."""
    pts = sorted((float(p) % 1.0, float(v)) for p, v in points)
    x = np.array([p for p, _ in pts])
    y = np.array([v for _, v in pts])
    if np.any(np.diff(x) <= 0):
        raise ValueError(f"duplicate key-point phases in {points}")
    return PchipInterpolator(np.concatenate([x - 1, x, x + 1]), np.tile(y, 3))(_PH)


def _cos(mean: float, *terms: tuple[float, float, int]) -> np.ndarray:
    """``mean + sum(amp * cos(2 pi k (phase - peak)))`` on the grid; ``terms`` = ``(amp, peak, k)``."""
    out = np.full(_G, float(mean))
    for amp, peak, k in terms:
        out += amp * np.cos(2 * np.pi * k * (_PH - peak))
    return out


def _at(grid: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Periodic linear interpolation of grid values at phases ``q``."""
    return np.interp(np.mod(q, 1.0), np.append(_PH, 1.0), np.append(grid, grid[:1]))


def _warp(grid: np.ndarray, src: tuple[float, ...], dst: tuple[float, ...]) -> np.ndarray:
    """Re-time a curve so that its events at phases ``src`` happen at ``dst`` (piecewise-linear time map)."""
    q = np.interp(_PH, (0.0, *dst, 1.0), (0.0, *src, 1.0))
    return _at(grid, q)


def _shift(grid: np.ndarray, delta: float) -> np.ndarray:
    """``f(phase - delta)``: the curve delayed by ``delta`` cycles."""
    return _at(grid, _PH - delta)


class _Pose:
    """A pattern on the grid: ``(G, 22, 3)`` degrees, set joint by joint."""

    def __init__(self, base: np.ndarray | None = None):
        self.a = np.zeros((_G, _NJ, _NP)) if base is None else np.array(base, dtype=float)

    def set(self, joint: str, plane: int, values) -> None:
        self.a[:, _J[joint], plane] = values

    def get(self, joint: str, plane: int) -> np.ndarray:
        return self.a[:, _J[joint], plane]

    def spine(self, plane: int, total: np.ndarray) -> None:
        for j, w in zip(_SPINE, _SPINE_SHARE, strict=True):
            self.set(j, plane, w * total)

    def neck(self, plane: int, total: np.ndarray) -> None:
        for j, w in zip(_NECK, _NECK_SHARE, strict=True):
            self.set(j, plane, w * total)

    def mirror_left_from_right(self) -> None:
        """Left limb = right limb half a cycle later."""
        for r, left in zip(_RIGHT, _LEFT, strict=True):
            self.a[:, _J[left], :] = np.roll(self.a[:, _J[r], :], -_G // 2, axis=0)


# ---------------------------------------------------------------------------
# standing posture (Xsens N-pose neutral = all zero; quiet standing deviates a little)
# ---------------------------------------------------------------------------


def _stand_pose() -> _Pose:
    pose = _Pose()
    for (j, pl), v in _STAND.items():
        pose.set(j, pl, v)
        pose.set(j.replace("Right", "Left"), pl, v)
    pose.spine(_SG, np.full(_G, _STAND_TRUNK_LEAN))
    pose.neck(_SG, np.full(_G, -0.5 * _STAND_TRUNK_LEAN))
    return pose


# ---------------------------------------------------------------------------
# walking-template curves for the small planes (right leg, natural walking, toe-off 0.60).
# Shapes after Kadaba et al. 1990 (hip/knee frontal and transverse), Perry & Burnfield 2010
# (subtalar motion, metatarsophalangeal extension) and Leardini et al. 2007 (foot); amplitudes
# reduced to what inertial suits report (cross-talk-free).
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class _Upper:
    """Upper-body and trunk parameters of a gait (degrees; phases in cycles of the right leg).

    ``lean`` total trunk flexion relative to the pelvis; ``sag2`` amplitude of its
    twice-per-stride oscillation (flexion peaks ``sag2_phase`` after each contact,
    Thorstensson et al. 1984); ``bend`` amplitude of lateral bending toward the
    stance side (peak ``bend_phase``); ``rot`` amplitude of trunk-pelvis counter-rotation
    (most rotated to the right at right contact, Murray et al. 1964; Crosbie et al. 1997);
    ``sh_*`` shoulder flexion mean / amplitude / phase of peak (arm forward at
    contralateral contact, Murray et al. 1967); ``el_*`` elbow flexion, in phase with it.
    """

    lean: float
    sag2: float
    bend: float
    rot: float
    sh_mean: float
    sh_amp: float
    el_mean: float
    el_amp: float
    sh_phase: float = 0.52
    bend_phase: float = 0.12
    sag2_phase: float = 0.08
    rot_phase: float = 0.0


def _upper_body(pose: _Pose, u: _Upper) -> None:
    """Trunk, neck, head, clavicle, shoulder, elbow and wrist of the right side (the left follows by mirroring)."""
    pose.spine(_SG, _cos(u.lean, (u.sag2, u.sag2_phase, 2)))
    pose.spine(_FR, _cos(0.0, (u.bend, u.bend_phase, 1)))
    pose.spine(_TR, _cos(0.0, (-u.rot, u.rot_phase, 1)))
    # head stabilisation: the neck takes back part of the thorax motion (Cromwell et al. 2001)
    pose.neck(_SG, _cos(-0.5 * u.lean, (-0.5 * u.sag2, u.sag2_phase + 0.02, 2)))
    pose.neck(_FR, _cos(0.0, (-0.3 * u.bend, u.bend_phase + 0.02, 1)))
    pose.neck(_TR, _cos(0.0, (0.43 * u.rot, u.rot_phase + 0.02, 1)))
    a, p = u.sh_amp, u.sh_phase
    pose.set("jRightShoulder", _SG, _cos(u.sh_mean, (a, p, 1), (0.08 * a, p + 0.1, 2)))
    pose.set("jRightShoulder", _FR, _cos(6.0 + 0.1 * a, (0.15 * a, p + 0.5, 1)))
    pose.set("jRightShoulder", _TR, _cos(4.0, (0.12 * a, p + 0.05, 1)))
    pose.set("jRightElbow", _SG, _cos(u.el_mean, (u.el_amp, p + 0.02, 1), (0.1 * u.el_amp, p + 0.1, 2)))
    pose.set("jRightElbow", _TR, _cos(2.0, (0.1 * u.el_amp, p, 1)))
    pose.set("jRightWrist", _SG, _cos(-2.0, (0.25 * a, p + 0.1, 1)))
    pose.set("jRightWrist", _FR, _cos(-3.0, (0.08 * a, p + 0.1, 1)))
    pose.set("jRightWrist", _TR, _cos(5.0, (0.05 * a, p, 1)))
    pose.set("jRightT4Shoulder", _SG, _cos(0.0, (0.12 * a, p, 1)))
    pose.set("jRightT4Shoulder", _FR, _cos(1.0, (0.06 * a, p + 0.25, 2)))
    pose.set("jRightT4Shoulder", _TR, _cos(0.0, (0.05 * a, p + 0.5, 1)))


def _small_planes(
    pose: _Pose,
    to: float,
    *,
    hip_fr: float = 1.0,
    hip_tr: float = 1.0,
    knee_sm: float = 1.0,
    ankle_fr: float = 1.0,
    ball: float = 1.0,
) -> None:
    """Frontal/transverse hip, knee, ankle and toe extension from the walking templates, re-timed to toe-off ``to``."""
    src, dst = (_WALK_TO,), (to,)
    pose.set("jRightHip", _FR, hip_fr * _warp(_keys(_HIP_FR), src, dst))
    pose.set("jRightHip", _TR, hip_tr * _warp(_keys(_HIP_TR), src, dst))
    pose.set("jRightKnee", _FR, knee_sm * _warp(_keys(_KNEE_FR), src, dst))
    pose.set("jRightKnee", _TR, knee_sm * _warp(_keys(_KNEE_TR), src, dst))
    pose.set("jRightAnkle", _FR, ankle_fr * _warp(_keys(_ANKLE_FR), src, dst))
    pose.set("jRightAnkle", _TR, ankle_fr * _warp(_keys(_ANKLE_TR), src, dst))
    pose.set("jRightBallFoot", _SG, ball * _warp(_keys(_BALL_SG), src, dst))


def _gait(knee, hip, ankle, to: float, upper: _Upper, **small) -> _Pose:
    """A symmetric gait from right-leg sagittal key points, toe-off and upper-body parameters."""
    pose = _Pose()
    pose.set("jRightKnee", _SG, _keys(knee))
    pose.set("jRightHip", _SG, _keys(hip))
    pose.set("jRightAnkle", _SG, _keys(ankle))
    _small_planes(pose, to, **small)
    _upper_body(pose, upper)
    pose.mirror_left_from_right()
    return pose


def _scaled(grid: np.ndarray, gain: float, about: str = "mean") -> np.ndarray:
    ref = grid.mean() if about == "mean" else grid.min()
    return ref + gain * (grid - ref)


# ---------------------------------------------------------------------------
# the tables (data/gait_curves.yaml), read and checked
# ---------------------------------------------------------------------------
_GAIT_PARTS = ("knee", "hip", "ankle")


def _points(value, path: Path, where: str) -> tuple[tuple, ...]:
    """Key points ``[[phase, angle], ...]`` as a tuple of pairs, phases in [0, 1]."""
    if not isinstance(value, list) or len(value) < 2:
        raise DataFormatError(path.name, where, "a list of at least 2 [phase, angle] key points", repr(value))
    out = tuple(numbers(p, path, f"{where}[{i}]", 2) for i, p in enumerate(value))
    if not all(0.0 <= p <= 1.0 for p, _ in out):
        raise DataFormatError(path.name, where, "key-point phases in [0, 1]", repr(value))
    return out


def _channel(entry: dict, path: Path, where: str) -> tuple[str, int]:
    joint, plane = entry["joint"], entry["plane"]
    if joint not in JOINTS and joint != "trunk":
        raise DataFormatError(
            path.name, f"{where}.joint", "a joint of analysis.io.constants.JOINTS or trunk", repr(joint)
        )
    if plane not in PLANES:
        raise DataFormatError(path.name, f"{where}.plane", f"one of {list(PLANES)}", repr(plane))
    return joint, PLANES.index(plane)


def _gait_entry(raw, path: Path, where: str, extra: tuple[str, ...] = ()) -> dict:
    d = mapping(raw, path, where, ("toe_off", *_GAIT_PARTS, "upper", *extra))
    out: dict = {"to": number(d["toe_off"], path, f"{where}.toe_off")}
    for key in extra:
        out[key] = number(d[key], path, f"{where}.{key}")
    for part in _GAIT_PARTS:
        out[part] = _points(d[part], path, f"{where}.{part}")
    names = tuple(f.name for f in fields(_Upper))
    upper = mapping(d["upper"], path, f"{where}.upper", names[:8])
    unknown = sorted(set(upper) - set(names))
    if unknown:
        raise DataFormatError(path.name, f"{where}.upper", f"keys of {names}", f"unknown {unknown}")
    out["upper"] = _Upper(**{k: number(v, path, f"{where}.upper.{k}") for k, v in upper.items()})
    return out


def _by_speed(raw, path: Path, where: str, nodes: tuple, extra: tuple[str, ...] = ()) -> dict:
    if not isinstance(raw, list):
        raise DataFormatError(path.name, where, "a list of speed nodes", type(raw).__name__)
    out = {}
    for i, entry in enumerate(raw):
        e = mapping(entry, path, f"{where}[{i}]", ("speed_m_s",))
        v = number(e.pop("speed_m_s"), path, f"{where}[{i}].speed_m_s")
        out[v] = _gait_entry(e, path, f"{where}[{i}]", extra)
    if tuple(out) != nodes:
        raise DataFormatError(path.name, where, f"speed nodes {list(nodes)} (nodes.{where})", repr(list(out)))
    return out


def load_curves(path: Path = CURVES_FILE) -> dict:
    """The curve tables of ``path``, checked, in the shapes the pattern builders use."""
    top = mapping(
        load_table(path),
        path,
        "top level",
        ("nodes", "stand", "small_planes", "walk", "run", "stair_ascent", "stair_descent", "ramp_up", "ramp_down")
        + ("side_step", "door", "style_sd", "cadence"),
    )
    raw_nodes = mapping(top["nodes"], path, "nodes", MODES)
    if set(raw_nodes) != set(MODES):
        raise DataFormatError(path.name, "nodes", f"one entry per mode of {list(MODES)}", repr(list(raw_nodes)))
    nodes = {m: numbers(v, path, f"nodes.{m}") for m, v in raw_nodes.items()}
    stand = mapping(top["stand"], path, "stand", ("trunk_lean_deg", "angles_deg"))
    stand_angles = {}
    for i, e in enumerate(stand["angles_deg"]):
        e = mapping(e, path, f"stand.angles_deg[{i}]", ("joint", "plane", "deg"))
        stand_angles[_channel(e, path, f"stand.angles_deg[{i}]")] = number(e["deg"], path, f"stand.angles_deg[{i}]")
    small = mapping(top["small_planes"], path, "small_planes", ("toe_off", *_SMALL_KEYS))
    door = {}
    for i, e in enumerate(top["door"]):
        e = mapping(e, path, f"door[{i}]", ("joint", "plane", "points"))
        door[_channel(e, path, f"door[{i}]")] = _points(e["points"], path, f"door[{i}].points")
    side = mapping(top["side_step"], path, "side_step", ("lead", "trail"))
    side_keys = ("hip_frontal", *_GAIT_PARTS)
    return {
        "nodes": nodes,
        "stand_trunk_lean_deg": number(stand["trunk_lean_deg"], path, "stand.trunk_lean_deg"),
        "stand": stand_angles,
        "small_toe_off": number(small["toe_off"], path, "small_planes.toe_off"),
        "small": {k: _points(small[k], path, f"small_planes.{k}") for k in _SMALL_KEYS},
        "walk": _by_speed(top["walk"], path, "walk", nodes["walk"]),
        "run": _by_speed(top["run"], path, "run", nodes["run"], ("small_planes_gain",)),
        **{m: _gait_entry(top[m], path, m) for m in ("stair_ascent", "stair_descent", "ramp_up", "ramp_down")},
        "side_step": {
            role: {
                ("hip_fr" if k == "hip_frontal" else k): _points(d[k], path, f"side_step.{role}.{k}") for k in side_keys
            }
            for role, d in ((r, mapping(side[r], path, f"side_step.{r}", side_keys)) for r in ("lead", "trail"))
        },
        "door": door,
        "style_sd": {
            k: number(v, path, f"style_sd.{k}") for k, v in mapping(top["style_sd"], path, "style_sd").items()
        },
        "cadence": _cadence(top["cadence"], path),
    }


def _cadence(raw, path: Path) -> dict:
    scalars = ("walk_step_c", "walk_step_exponent", "side_step_m", "door_action_s", "stair_tread_m")
    tables = ("step_factor", "froude", "stair_speed_m_s")
    d = mapping(raw, path, "cadence", (*scalars, *tables, "run_speed_m_s", "run_stride_hz"))
    out: dict = {k: number(d[k], path, f"cadence.{k}") for k in scalars}
    for k in tables:
        out[k] = {m: number(v, path, f"cadence.{k}.{m}") for m, v in mapping(d[k], path, f"cadence.{k}").items()}
    out["run_speed_m_s"] = numbers(d["run_speed_m_s"], path, "cadence.run_speed_m_s")
    out["run_stride_hz"] = numbers(d["run_stride_hz"], path, "cadence.run_stride_hz", len(out["run_speed_m_s"]))
    return out


_SMALL_KEYS = (
    "hip_frontal",
    "hip_transverse",
    "knee_frontal",
    "knee_transverse",
    "ankle_frontal",
    "ankle_transverse",
    "ball_sagittal",
)
_CURVES = load_curves()
_NODES: dict[str, tuple[float, ...]] = _CURVES["nodes"]
_STAND: dict[tuple[str, int], float] = _CURVES["stand"]
_STAND_TRUNK_LEAN: float = _CURVES["stand_trunk_lean_deg"]
_WALK_TO: float = _CURVES["small_toe_off"]
_HIP_FR, _HIP_TR, _KNEE_FR, _KNEE_TR, _ANKLE_FR, _ANKLE_TR, _BALL_SG = (_CURVES["small"][k] for k in _SMALL_KEYS)
_WALK: dict[float, dict] = _CURVES["walk"]
_RUN: dict[float, dict] = _CURVES["run"]
_STAIR_UP, _STAIR_DOWN = _CURVES["stair_ascent"], _CURVES["stair_descent"]
_RAMP_UP, _RAMP_DOWN = _CURVES["ramp_up"], _CURVES["ramp_down"]
_SIDE_LEAD, _SIDE_TRAIL = _CURVES["side_step"]["lead"], _CURVES["side_step"]["trail"]
_DOOR_KEYS: dict[tuple[str, int], tuple] = _CURVES["door"]  # without the flat ends (see _z)

#: Inter-subject standard deviations used by :func:`analysis.synth.patterns.sample_style` (gains: relative;
#: offsets: degrees; timing: cycles); sources in ``data/gait_curves.yaml``.
STYLE_SD: dict[str, float] = _CURVES["style_sd"]


# ---------------------------------------------------------------------------
# level walking: Winter 2009 (normal cadence ensemble), Perry & Burnfield 2010, Kadaba et al. 1990;
# slow / fast after Lelas et al. 2003 (knee loading and swing peaks, hip and ankle ranges grow with speed)
# ---------------------------------------------------------------------------


def _walk(v: float) -> _Pose:
    d = _WALK[v]
    return _gait(d["knee"], d["hip"], d["ankle"], d["to"], d["upper"])


# ---------------------------------------------------------------------------
# running: Novacheck 1998 (jog / run / sprint sagittal curves), Schache et al. 1999 and 2002 (pelvis,
# hip frontal/transverse, lumbar), Dorn et al. 2012 (speed effects). Knee stance peak 40-45 deg,
# swing peak ~90 (jog) to ~130 deg (sprint); stance 42 % (jog) to 30 % (sprint). The arms swing with the
# contralateral thigh (Hinrichs 1987): right shoulder flexion peaks with left hip flexion, ~0.33-0.38.
# ---------------------------------------------------------------------------


def _run(v: float) -> _Pose:
    d = _RUN[v]
    s = d["small_planes_gain"]
    return _gait(
        d["knee"], d["hip"], d["ankle"], d["to"], d["upper"], hip_fr=s, hip_tr=s, knee_sm=1.2, ankle_fr=1.5, ball=1.2
    )


# ---------------------------------------------------------------------------
# stairs (7 in / 11 in, ~30 deg): Riener et al. 2002; McFadyen & Winter 1988; Protopapadaki et al. 2007.
# Ascent: knee ~60-65 at contact, swing peak ~95; hip ~60 at contact. Descent: knee ~10 at contact
# rising to ~90; ankle plantarflexed ~23 at (toe) contact. Speed effects small (+-4 % amplitude).
# ---------------------------------------------------------------------------


def _stairs(d: dict, gain: float) -> _Pose:
    pose = _gait(d["knee"], d["hip"], d["ankle"], d["to"], d["upper"], hip_fr=0.8, hip_tr=0.8, ball=0.5)
    for side in ("Right", "Left"):
        for j, about in (("Hip", "mean"), ("Knee", "min"), ("Ankle", "mean")):
            name = f"j{side}{j}"
            pose.set(name, _SG, _scaled(pose.get(name, _SG), gain, about))
    return pose


# ---------------------------------------------------------------------------
# ramps (~10 deg): McIntosh et al. 2006; Lay et al. 2006. Uphill: more hip flexion at contact (~45),
# knee flexed at contact (~18) without a loading peak, more stance dorsiflexion. Downhill: larger
# knee loading flexion (~28), knee stays flexed in stance, less hip flexion (~22), smaller push-off.
# ---------------------------------------------------------------------------


def _ramp(d: dict, gain: float) -> _Pose:
    pose = _gait(d["knee"], d["hip"], d["ankle"], d["to"], d["upper"])
    for side in ("Right", "Left"):
        for j, about in (("Hip", "mean"), ("Knee", "min"), ("Ankle", "mean")):
            name = f"j{side}{j}"
            pose.set(name, _SG, _scaled(pose.get(name, _SG), gain, about))
    return pose


# ---------------------------------------------------------------------------
# backward walking: the forward pattern played in reverse (Winter, Pluck & Yang 1989; Grasso et al. 1998),
# contact at the forward toe-off; smaller hip/knee ranges (Vilensky et al. 1987; Grasso 1998).
# ---------------------------------------------------------------------------
_BACK_TO_FORWARD = 1.3 / 0.75  # backward speed -> forward walking of the same effort


def _backward(vb: float) -> _Pose:
    vf = {0.5: 0.9, 0.75: 1.3, 1.0: 1.8}[vb]
    fwd = _walk(vf)
    c = _WALK[vf]["to"]
    pose = _Pose()
    for j in range(_NJ):
        for pl in range(_NP):
            pose.a[:, j, pl] = _at(fwd.a[:, j, pl], c - _PH)
    for side in ("Right", "Left"):
        for j, g, about in (("Hip", 0.75, "mean"), ("Knee", 0.85, "min"), ("Ankle", 0.9, "mean")):
            name = f"j{side}{j}"
            pose.set(name, _SG, _scaled(pose.get(name, _SG), g, about))
    return pose


# ---------------------------------------------------------------------------
# side-stepping (lateral stepping without crossing): hip abduction dominates (leading leg ~22 deg in
# swing, trailing leg ~14 deg when the feet are apart). Shapes after lateral-stepping reports
# (e.g. Houck et al. 2006 on side-step cutting; Bandai-style lateral walking) - lower confidence.
# Both legs: contact at own phase 0, lift-off at own phase 0.6; the trailing leg's contact is
# half a cycle after the leading leg's.
# ---------------------------------------------------------------------------


def _side_step(v: float) -> _Pose:
    """Leading leg = right (direction +1); mirrored for direction -1 by :func:`_mirror`."""
    g = {0.4: 0.8, 0.6: 1.0, 0.9: 1.2}[v]
    pose = _Pose()
    for side, d, lag in (("Right", _SIDE_LEAD, 0.0), ("Left", _SIDE_TRAIL, 0.5)):
        j = f"j{side}"
        pose.set(f"{j}Hip", _FR, _shift(g * _keys(d["hip_fr"]), lag))
        pose.set(f"{j}Hip", _SG, _shift(_scaled(_keys(d["hip"]), g), lag))
        pose.set(f"{j}Knee", _SG, _shift(_scaled(_keys(d["knee"]), 0.5 + 0.5 * g, "min"), lag))
        pose.set(f"{j}Ankle", _SG, _shift(_scaled(_keys(d["ankle"]), g), lag))
        pose.set(f"{j}Hip", _TR, _shift(_cos(-2.0, (3.0, 0.85, 1)), lag))
        pose.set(f"{j}Knee", _FR, _shift(_cos(0.0, (1.5, 0.3, 1)), lag))
        pose.set(f"{j}Knee", _TR, _shift(_cos(0.0, (3.0, 0.78, 1)), lag))
        ev = 1.0 if side == "Right" else -1.0  # the leading foot lands on its lateral border
        pose.set(f"{j}Ankle", _FR, _shift(_cos(0.0, (-4.0 * ev, 0.05, 1), (2.0, 0.6, 2)), lag))
        pose.set(f"{j}Ankle", _TR, _shift(_cos(0.0, (2.0, 0.7, 1)), lag))
        pose.set(f"{j}BallFoot", _SG, _shift(_cos(4.0, (5.0, 0.62, 1)), lag))
        # arms: little swing, a small abduction rhythm with the leading hip (balance)
        pose.set(f"{j}Shoulder", _SG, _shift(_cos(-2.0, (4.0, 0.5, 1)), lag))
        pose.set(f"{j}Shoulder", _FR, _cos(8.0, (4.0 * g, 0.87, 1)))
        pose.set(f"{j}Shoulder", _TR, _cos(4.0, (1.0, 0.5, 1)))
        pose.set(f"{j}Elbow", _SG, _shift(_cos(18.0, (3.0, 0.52, 1)), lag))
        pose.set(f"{j}Elbow", _TR, np.full(_G, 2.0))
        pose.set(f"{j}Wrist", _SG, _shift(_cos(-2.0, (1.5, 0.6, 1)), lag))
        pose.set(f"{j}Wrist", _FR, np.full(_G, -3.0))
        pose.set(f"{j}Wrist", _TR, np.full(_G, 5.0))
        pose.set(f"{j}T4Shoulder", _FR, _cos(1.0, (1.0 * g, 0.87, 1)))
    # trunk leans away from the abducting leading leg in its swing (counterbalance), small rotation
    pose.spine(_SG, _cos(3.0, (1.0, 0.1, 2)))
    pose.spine(_FR, _cos(0.0, (3.0 * g, 0.35, 1), (1.0, 0.1, 2)))
    pose.spine(_TR, _cos(0.0, (2.0, 0.8, 1)))
    pose.neck(_SG, _cos(-1.5, (-0.5, 0.12, 2)))
    pose.neck(_FR, _cos(0.0, (-1.2 * g, 0.37, 1)))
    pose.neck(_TR, _cos(0.0, (-1.0, 0.82, 1)))
    return pose


# ---------------------------------------------------------------------------
# door opening (pull door, right hand; direction -1 = left hand): reach (0.04-0.25), pull (0.25-0.46),
# hold (0.46-0.62), step through (0.62-0.92), back to standing; lower limbs near standing.
# Reaching/pulling kinematics after reach-to-grasp and door-opening studies (e.g. Rosen et al. 2005 on
# upper-limb ROM in daily activities); values are deviations from the standing posture.
# ---------------------------------------------------------------------------
def _z(*pts) -> tuple:
    """Key points of a deviation from standing that is zero (flat) at both ends of the action."""
    return ((0.0, 0.0), (0.04, 0.0), *pts, (0.96, 0.0))


_DOOR: dict[tuple[str, int], tuple] = {key: _z(*pts) for key, pts in _DOOR_KEYS.items()}


def _door() -> _Pose:
    pose = _stand_pose()
    for (joint, plane), pts in _DOOR.items():
        dev = _keys(pts)
        if joint == "trunk":
            for j, w in zip(_SPINE, _SPINE_SHARE, strict=True):
                pose.set(j, plane, pose.get(j, plane) + w * dev)
            for j, w in zip(_NECK, _NECK_SHARE, strict=True):  # the head keeps looking at the handle / doorway
                pose.set(j, plane, pose.get(j, plane) - 0.4 * w * dev)
        else:
            pose.set(joint, plane, pose.get(joint, plane) + dev)
    return pose


# ---------------------------------------------------------------------------
# templates: grid -> Fourier coefficients per speed node
# ---------------------------------------------------------------------------
@dataclass(frozen=True)
class _Template:
    nodes: np.ndarray  # (n_nodes,) speeds
    coef: np.ndarray  # (n_nodes, K+1, 66) complex: f = Re sum_k C_k exp(2 pi i k phase)
    toe_off: np.ndarray  # (n_nodes,)


def _node_pose(mode: str, v: float) -> tuple[_Pose, float]:
    """Grid pattern (right side leading, direction +1) and right toe-off phase at speed node ``v``."""
    nodes = _NODES[mode]
    if mode == "walk":
        return _walk(v), _WALK[v]["to"]
    if mode == "run":
        return _run(v), _RUN[v]["to"]
    if mode in ("stair_ascent", "stair_descent", "ramp_up", "ramp_down"):
        d = {"stair_ascent": _STAIR_UP, "stair_descent": _STAIR_DOWN, "ramp_up": _RAMP_UP, "ramp_down": _RAMP_DOWN}[
            mode
        ]
        gain = {0: 0.96, 1: 1.0, 2: 1.04}[nodes.index(v)]
        pose = _stairs(d, gain) if mode.startswith("stair") else _ramp(d, gain)
        return pose, d["to"]
    if mode == "walk_backward":
        vf = {0.5: 0.9, 0.75: 1.3, 1.0: 1.8}[v]
        return _backward(v), _WALK[vf]["to"]
    if mode == "side_step":
        return _side_step(v), 0.60
    if mode == "stand":
        return _stand_pose(), float("nan")
    return _door(), 0.62


def _fourier(grid: np.ndarray) -> np.ndarray:
    """``(G, ...)`` samples -> ``(K+1, ...)`` complex coefficients with ``f = Re sum C_k e^{2 pi i k p}``."""
    c = np.fft.rfft(grid, axis=0)[: _K + 1] / _G
    c[1:] *= 2.0
    return c


def _enforce_symmetry(coef: np.ndarray) -> None:
    """Midline frontal/transverse: odd harmonics only; sagittal: even only (in place, ``(K+1, 22, 3)``)."""
    k = np.arange(_K + 1)
    for j in _MIDLINE:
        coef[k % 2 == 0, _J[j], _FR] = 0
        coef[k % 2 == 0, _J[j], _TR] = 0
        coef[k % 2 == 1, _J[j], _SG] = 0


@functools.cache
def _template(mode: str) -> _Template:
    nodes = _NODES[mode]
    coefs, tos = [], []
    for v in nodes:
        pose, to = _node_pose(mode, v)
        c = _fourier(pose.a)
        if mode in _SYMMETRIC:
            _enforce_symmetry(c)
        if mode == "stand":
            c[1:] = 0
        coefs.append(c.reshape(_K + 1, _NC))
        tos.append(to)
    return _Template(np.array(nodes, dtype=float), np.stack(coefs), np.array(tos))
