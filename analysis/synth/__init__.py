"""Deterministic synthetic cohort written in the instruments formats (see analysis.synth.generator).

The public names of the route model, scenes and activities (:mod:`~analysis.synth.routes`), the joint-angle
patterns (:mod:`~analysis.synth.patterns`) and the head camera (:mod:`~analysis.synth.camera`) are
importable from here; each is imported on first use, so ``import analysis.synth`` stays light.

>>> from analysis.synth import GENERALISATION_BUILDING, MODES, route_for_activity
>>> GENERALISATION_BUILDING, MODES[0]
('D', 'walk')
"""

from __future__ import annotations

import importlib
from typing import Any

_ROUTES = (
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
)
_PATTERNS = (
    "MODES",
    "N_HARMONICS",
    "STYLE_SD",
    "Style",
    "events",
    "joint_angles",
    "preferred_speed_m_s",
    "sample_style",
    "speed_range_m_s",
    "step_length_m",
    "stride_frequency_hz",
)
_CAMERA = (
    "KIND_NAMES",
    "STAIR_PRIMITIVE_KINDS",
    "Primitives",
    "building_look",
    "camera_poses",
    "render",
    "scene_primitives",
    "stairs_visible",
    "write_trial_video",
)
_LAZY = {
    **{name: "routes" for name in _ROUTES},
    **{name: "patterns" for name in _PATTERNS},
    **{name: "camera" for name in _CAMERA},
}

__all__ = sorted(_LAZY)


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        return getattr(importlib.import_module(f".{_LAZY[name]}", __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))
