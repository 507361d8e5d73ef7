"""Shading of the head-camera renderer: the building look (materials, colours, light) and per-pixel shading.

:func:`building_look` draws a trial's colours, textures and light from the scene's building style
(``analysis/synth/data/buildings.yaml``) and the material tables below; :func:`shade` turns the
ray caster's hits into linear RGB (procedural textures, nosing bands, skirting, Lambert light, fog).
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from .raycast import (
    TX_CARPET,
    TX_CEILING,
    TX_CONCRETE,
    TX_PLAIN,
    TX_STUDS,
    TX_TERRAZZO,
    TX_TILES,
    TX_TIMBER,
    TX_WALL,
    WALL,
    RayCaster,
)

__all__ = ["building_look", "shade"]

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
        elif tid == TX_WALL:  # paint; the skirting is added in shade from the height above the wall base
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


def shade(
    caster: RayCaster,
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
