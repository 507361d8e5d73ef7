"""The parameter schema of the ``methods`` section of ``params.yaml``.

Read by the methods-and-statistics stage (``notebooks/00_methods_statistics.ipynb``).
Only this stage imports this module (``analysis.params.REGISTRY`` names it and
imports it when the section is validated), so editing it reruns only this stage.
"""

from __future__ import annotations

from pydantic import Field, model_validator

from ..params_base import Section

__all__ = ["MethodsParams"]


class MethodsParams(Section):
    """Parameters of the methods-and-statistics stage (``notebooks/00_methods_statistics.ipynb``).

    Attributes
    ----------
    alpha
        Significance level of every test; TOST reports the ``1 - 2 alpha`` CI.
    tost_low_deg, tost_high_deg
        Equivalence bounds in degrees: the dissertation used +/-3 deg, the
        best-case minimum detectable change of sagittal ankle kinematics.
    n_subjects
        Subjects per simulated study (the dissertation had 10).
    sd_diff_deg
        SD across subjects of the paired difference in RMSE (degrees) used in
        the simulation of TOST's operating characteristic.
    n_simulations
        Simulated studies per true difference.
    true_diff_step_deg
        Grid step of the true mean differences simulated (from 0 to 1.5 x the
        upper bound).
    seed
        Seed of the simulation (numpy ``default_rng``).
    """

    alpha: float = Field(gt=0, lt=0.5)
    tost_low_deg: float
    tost_high_deg: float
    n_subjects: int = Field(ge=3, le=10_000)
    sd_diff_deg: float = Field(gt=0)
    n_simulations: int = Field(ge=10, le=1_000_000)
    true_diff_step_deg: float = Field(gt=0)
    seed: int = Field(ge=0)

    @model_validator(mode="after")
    def _bounds_ordered(self) -> MethodsParams:
        if not self.tost_low_deg < 0 < self.tost_high_deg:
            raise ValueError("tost_low_deg < 0 < tost_high_deg is required")
        return self
