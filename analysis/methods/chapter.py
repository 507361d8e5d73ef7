"""The methods notebook as one unit: ``run(params) -> MethodsResult``.

It checks every published worked example (:data:`analysis.methods.WORKED_EXAMPLES`),
computes the sign-convention examples and runs the seeded TOST simulation; the
result holds the tables the notebook shows, its figure and the metrics written to
``results/methods/metrics.json``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
import pandas as pd

from .. import chapters, stats
from . import WORKED_EXAMPLES, check_example, example_studies, simulate_tost_paired

if TYPE_CHECKING:
    from .params import MethodsParams

__all__ = ["DATA_SOURCE", "MethodsResult", "run"]

#: What the methods chapter's numbers come from.
DATA_SOURCE = "published worked examples and a seeded simulation"


@dataclass
class MethodsResult(chapters.ChapterResult):
    """The methods chapter's results.

    Attributes
    ----------
    params
        The validated ``methods`` section.
    checks
        One entry per worked example (:func:`analysis.methods.check_example`).
    movie
        The paired t-test of the movies example (signed ``d_z`` and ``d_av``).
    operating_characteristic
        The TOST simulation: one row per true difference.
    studies
        Example simulated studies (TOST and t-test) at a few true differences.
    """

    chapter = chapters.chapter("methods")

    params: MethodsParams
    checks: list[dict[str, Any]]
    movie: dict[str, Any]
    operating_characteristic: pd.DataFrame
    studies: list[dict[str, Any]]
    _figures: dict[str, Any] = field(default_factory=dict, repr=False)

    @property
    def n_reproduced(self) -> int:
        """How many worked examples were reproduced to the printed precision."""
        return int(sum(c["reproduced"] for c in self.checks))

    def worked_table(self) -> pd.DataFrame:
        """Every published value beside the computed one."""
        rows = [
            {
                "example": c["key"],
                "test": c["test"],
                "quantity": q,
                "published": v["published"],
                "computed": v["computed"],
                "decimals": v["decimals"],
                "match": v["match"],
            }
            for c in self.checks
            for q, v in c["values"].items()
        ]
        return pd.DataFrame(rows)

    def sources_table(self) -> pd.DataFrame:
        """The source of every worked example."""
        return pd.DataFrame([{"example": c["key"], "source": c["source"]} for c in self.checks])

    def _row_at(self, true_diff: float) -> pd.Series:
        oc = self.operating_characteristic
        return oc.loc[np.isclose(oc["true_diff"], true_diff)].iloc[0]

    @property
    def at_bound(self) -> pd.Series:
        """The simulation at a true difference equal to the upper bound (the type I error)."""
        return self._row_at(self.params.tost_high_deg)

    @property
    def at_zero(self) -> pd.Series:
        """The simulation with no true difference (the power)."""
        return self._row_at(0.0)

    def metrics(self) -> dict[str, Any]:
        p, at_bound, at_zero = self.params, self.at_bound, self.at_zero
        return {
            "worked_examples": {
                c["key"]: {"reproduced": c["reproduced"], **{q: v["computed"] for q, v in c["values"].items()}}
                for c in self.checks
            },
            "n_worked_examples": len(self.checks),
            "n_worked_examples_reproduced": self.n_reproduced,
            "movies_d_z": self.movie["d_z"],
            "movies_d_av": self.movie["d_av"],
            "tost_simulation": {
                "n_subjects": p.n_subjects,
                "sd_diff_deg": p.sd_diff_deg,
                "n_simulations": p.n_simulations,
                "rate_equivalent_at_bound": float(at_bound.p_equivalent),
                "rate_equivalent_at_zero": float(at_zero.p_equivalent),
                "type1_error_within_alpha": bool(at_bound.p_equivalent <= p.alpha + 2 * at_bound.mc_se_equivalent),
            },
        }

    def figures(self) -> dict[str, Any]:
        if "tost_illustration" not in self._figures:
            from .plots import plot_tost_illustration

            self._figures["tost_illustration"] = plot_tost_illustration(
                self.studies, self.operating_characteristic, self.params
            )
        return dict(self._figures)


def run(params: MethodsParams, *, progress: bool | None = None) -> MethodsResult:
    """Check the worked examples and run the seeded TOST simulation.

    Parameters
    ----------
    params
        The validated ``methods`` section of ``params.yaml``.
    progress
        Unused (the chapter takes seconds); accepted for the common chapter signature.
    """
    p = params
    checks = [check_example(e) for e in WORKED_EXAMPLES]
    grid = np.arange(0.0, 1.5 * p.tost_high_deg + 1e-9, p.true_diff_step_deg)
    if not np.any(np.isclose(grid, p.tost_high_deg)):
        grid = np.sort(np.append(grid, p.tost_high_deg))
    oc = simulate_tost_paired(
        n_subjects=p.n_subjects,
        sd_diff=p.sd_diff_deg,
        true_diffs=grid,
        n_simulations=p.n_simulations,
        low=p.tost_low_deg,
        high=p.tost_high_deg,
        alpha=p.alpha,
        seed=p.seed,
    )
    studies = example_studies(
        [0.0, 1.5, 2.5, 4.0],
        n_subjects=p.n_subjects,
        sd_diff=p.sd_diff_deg,
        low=p.tost_low_deg,
        high=p.tost_high_deg,
        alpha=p.alpha,
        seed=p.seed + 1,
    )
    from . import MOVIE1, MOVIE2

    movie = stats.paired_ttest(MOVIE1, MOVIE2)
    return MethodsResult(params=p, checks=checks, movie=movie, operating_characteristic=oc, studies=studies)
