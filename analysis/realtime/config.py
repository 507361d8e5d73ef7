"""From the ``realtime`` params section to the controller's configuration and the stage's data.

Examples
--------
>>> from analysis import params
>>> p = params.validate_section("realtime", None, profile="smoke")
>>> cfg = controller_config(p)
>>> cfg.control_rate_hz, cfg.limits["knee"].upper_deg
(200, 120.0)
>>> controller_config(p, kp_nm_per_rad=50.0).plant.kp_nm_per_rad
50.0
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import TYPE_CHECKING

from .. import paths
from .controller import ControllerConfig, JointLimits, PlantConfig

if TYPE_CHECKING:
    from .params import RealtimeParams


def controller_config(p: RealtimeParams, **plant_overrides: float) -> ControllerConfig:
    """A :class:`ControllerConfig` from validated ``realtime`` parameters (``plant_overrides``: e.g. ``kp_nm_per_rad``)."""
    s = p.safety
    plant = PlantConfig(**{**p.plant.model_dump(), **plant_overrides})
    return ControllerConfig(
        control_rate_hz=p.control_rate_hz,
        max_rate_deg_s=s.max_rate_deg_s,
        input_timeout_s=s.input_timeout_s,
        max_abs_angle_deg=s.max_abs_angle_deg,
        limits={
            "knee": JointLimits(*s.knee_range_deg, s.knee_safe_deg),
            "ankle": JointLimits(*s.ankle_range_deg, s.ankle_safe_deg),
        },
        plant=plant,
        seed=p.seed,
    )


def with_plant(config: ControllerConfig, **plant_overrides: float) -> ControllerConfig:
    """``config`` with some plant fields replaced."""
    return dataclasses.replace(config, plant=dataclasses.replace(config.plant, **plant_overrides))


def model_path(p: RealtimeParams) -> Path:
    """The coordination model file the controller loads (``model_file`` or the Chapter 4 default)."""
    return paths.OUTPUT_ROOT / p.model_file if p.model_file else paths.COORDINATION_MODEL_FILE
