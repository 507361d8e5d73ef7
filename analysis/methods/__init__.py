"""Published worked examples and a seeded simulation that check :mod:`analysis.stats`.

The methods stage (``notebooks/00_methods_statistics.ipynb``) runs every test
of :mod:`analysis.stats` on data whose results were printed in a publication
or a reference manual, and compares to the printed precision. It also
simulates how often the dissertation's TOST (+/-3 deg bounds, paired, 10
subjects) declares equivalence as a function of the true difference, so a
reader can see what a "not equivalent" or "equivalent" finding can mean.

Each :class:`WorkedExample` holds the data, the source, and the published
values with the number of decimals they were printed with.

Examples
--------
>>> ex = {e.key: e for e in WORKED_EXAMPLES}
>>> ex["sleep_paired_t"].compute()["t"]  # doctest: +ELLIPSIS
-4.062...
>>> all(check_example(e)["reproduced"] for e in WORKED_EXAMPLES)
True
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd

from .. import stats

# --------------------------------------------------------------------------
# Data of the worked examples (exactly as printed in their sources)
# --------------------------------------------------------------------------

#: Extra hours of sleep of 10 patients with two soporific drugs (Cushny & Peebles 1905,
#: analysed by Student 1908); R's ``datasets::sleep``.
SLEEP_DRUG1 = (0.7, -1.6, -0.2, -1.2, -0.1, 3.4, 3.7, 0.8, 0.0, 2.0)
SLEEP_DRUG2 = (1.9, 0.8, 1.1, 0.1, -0.1, 4.4, 5.5, 1.6, 4.6, 3.4)

#: Ratings of two movies by the same 10 people (Lakens 2013, Table 1).
MOVIE1 = (9, 7, 8, 9, 8, 9, 9, 10, 9, 9)
MOVIE2 = (9, 6, 7, 8, 7, 9, 8, 8, 8, 7)

#: Yields of two processes (NCSS documentation, "Two-Sample T-Test for Equivalence").
YIELD_A = (452, 874, 554, 447, 356, 754, 558, 574, 664, 682, 547, 435, 245)
YIELD_B = (546, 547, 774, 465, 459, 665, 467, 365, 589, 534, 456, 651, 654, 665, 546, 537)

#: Time to relief of three headache medicines, 5 patients each (NIST/SEMATECH
#: e-Handbook of Statistical Methods, section 7.4.7.1).
HEADACHE = {
    "1": (24.5, 23.5, 26.4, 27.1, 29.9),
    "2": (28.4, 34.2, 29.5, 32.2, 30.1),
    "3": (26.1, 28.3, 24.3, 26.2, 27.8),
}

#: Length/width ratio of the anterior adductor muscle scar of the mussel
#: *Mytilus trossulus* at five locations (McDonald 2014, Handbook of Biological
#: Statistics, one-way anova example; data of McDonald et al. 1991).
MUSSEL = {
    "Tillamook": (0.0571, 0.0813, 0.0831, 0.0976, 0.0817, 0.0859, 0.0735, 0.0659, 0.0923, 0.0836),
    "Newport": (0.0873, 0.0662, 0.0672, 0.0819, 0.0749, 0.0649, 0.0835, 0.0725),
    "Petersburg": (0.0974, 0.1352, 0.0817, 0.1016, 0.0968, 0.1064, 0.105),
    "Magadan": (0.1033, 0.0915, 0.0781, 0.0685, 0.0677, 0.0697, 0.0764, 0.0689),
    "Tvarminne": (0.0703, 0.1026, 0.0956, 0.0973, 0.1039, 0.1045),
}


def long_format(groups: dict[str, tuple[float, ...]], dv: str = "y", between: str = "group") -> pd.DataFrame:
    """``{group: values}`` -> a long DataFrame with columns ``between`` and ``dv``."""
    return pd.DataFrame([{between: g, dv: float(v)} for g, vals in groups.items() for v in vals])


def paired_with_moments(
    n: int, m1: float, m2: float, sd1: float, sd2: float, r12: float
) -> tuple[np.ndarray, np.ndarray]:
    """Two paired samples whose means, SDs and correlation equal the given values exactly.

    Used for examples published as summary statistics: every paired t and
    TOST statistic depends on the data only through these moments.
    """
    rng = np.random.default_rng(0)
    z = rng.standard_normal((n, 2))
    z -= z.mean(axis=0)
    # whiten exactly, then impose the target covariance
    chol_sample = np.linalg.cholesky(np.cov(z, rowvar=False))
    z = z @ np.linalg.inv(chol_sample).T
    cov = np.array([[sd1**2, r12 * sd1 * sd2], [r12 * sd1 * sd2, sd2**2]])
    x = z @ np.linalg.cholesky(cov).T
    return x[:, 0] + m1, x[:, 1] + m2


@dataclass(frozen=True)
class WorkedExample:
    """A published example: how to compute it and the values its source printed.

    Attributes
    ----------
    key
        Short identifier used in ``metrics.json``.
    test
        Which function of :mod:`analysis.stats` it checks.
    source
        Citation of the publication or manual that printed the values.
    compute
        Runs the test on the example's data and returns the result dict.
    published
        ``{result key: (value, decimals printed)}``.
    """

    key: str
    test: str
    source: str
    compute: Callable[[], dict[str, Any]]
    published: dict[str, tuple[float, int]] = field(default_factory=dict)


def _tukey_row(a: str, b: str) -> Callable[[], dict[str, Any]]:
    def run() -> dict[str, Any]:
        table = stats.tukey_hsd(long_format(HEADACHE), "y", "group")
        row = table[(table["A"] == a) & (table["B"] == b)].iloc[0]
        return {k: float(row[k]) for k in ("diff", "ci_low", "ci_high", "p_adj")}

    return run


def _flip(row: dict[str, float]) -> dict[str, float]:
    """Tukey row for B - A from the row for A - B."""
    return {"diff": -row["diff"], "ci_low": -row["ci_high"], "ci_high": -row["ci_low"], "p_adj": row["p_adj"]}


def _paired_summary_tost() -> dict[str, Any]:
    a, b = paired_with_moments(65, 5.83, 5.75, 1.17, 1.30, 0.745)
    return stats.tost_paired(a, b, -0.34, 0.34, alpha=0.05)


WORKED_EXAMPLES: tuple[WorkedExample, ...] = (
    WorkedExample(
        key="sleep_paired_t",
        test="paired_ttest",
        source="Student (1908) Biometrika 6:1-25, data of Cushny & Peebles (1905); "
        "printed by R's t.test(extra ~ group, data = sleep, paired = TRUE)",
        compute=lambda: stats.paired_ttest(SLEEP_DRUG1, SLEEP_DRUG2),
        published={
            "t": (-4.0621, 4),
            "p": (0.002833, 6),
            "mean_diff": (-1.58, 2),
            "ci95_low": (-2.4598858, 7),
            "ci95_high": (-0.7001142, 7),
        },
    ),
    WorkedExample(
        key="movies_effect_sizes",
        test="paired_ttest (d_z, d_av)",
        source="Lakens (2013) Front. Psychol. 4:863, worked example of Table 1 (movie ratings)",
        compute=lambda: stats.paired_ttest(MOVIE1, MOVIE2),
        published={"t": (4.74, 2), "d_z": (1.50, 2), "d_av": (1.13, 2)},
    ),
    WorkedExample(
        key="yield_tost_ind_pooled",
        test="tost_ind (equal_var=True)",
        source="NCSS Statistical Software documentation, 'Two-Sample T-Test for Equivalence' "
        "(yield example, bounds +/-110, alpha 0.025); values as tested in TOSTER's test suite",
        compute=lambda: stats.tost_ind(YIELD_A, YIELD_B, -110, 110, alpha=0.025, equal_var=True),
        published={
            "mean_diff": (-8.1153846, 7),
            "dof": (27.0, 0),
            "p_lower": (0.02821, 5),
            "p_upper": (0.01436, 5),
            "ci90_low": (-112.99323, 5),
            "ci90_high": (96.76246, 5),
        },
    ),
    WorkedExample(
        key="yield_tost_ind_welch",
        test="tost_ind (Welch)",
        source="NCSS Statistical Software documentation, 'Two-Sample T-Test for Equivalence' "
        "(yield example, unequal variances)",
        compute=lambda: stats.tost_ind(YIELD_A, YIELD_B, -110, 110, alpha=0.025, equal_var=False),
        published={
            "dof": (19.169, 3),
            "p_lower": (0.03628, 5),
            "p_upper": (0.02002, 5),
            "ci90_low": (-120.27336, 5),
            "ci90_high": (104.04259, 5),
        },
    ),
    WorkedExample(
        key="lakens2017_tost_paired",
        test="tost_paired",
        source="Lakens (2017) Soc. Psychol. Personal. Sci. 8:355-362, paired example "
        "(n = 65, M = 5.83 vs 5.75, SD = 1.17 vs 1.30, r = 0.745, bounds +/-0.34) as printed by "
        "TOSTER::TOSTpaired.raw; data constructed with exactly these moments",
        compute=_paired_summary_tost,
        published={
            "t_lower": (3.803437, 6),
            "p_lower": (0.0001606103, 10),
            "t_upper": (-2.354508, 6),
            "p_upper": (0.01081349, 8),
            "dof": (64.0, 0),
            "ci90_low": (-0.1043032, 7),
            "ci90_high": (0.2643032, 7),
        },
    ),
    WorkedExample(
        key="mussel_anova",
        test="anova_oneway",
        source="McDonald (2014) Handbook of Biological Statistics, 3rd ed., one-way anova "
        "(mussel Mytilus trossulus, 5 locations): F(4, 34) = 7.12, P = 2.8e-4",
        compute=lambda: stats.anova_oneway(long_format(MUSSEL), "y", "group"),
        published={"F": (7.12, 2), "dof_between": (4.0, 0), "dof_within": (34.0, 0), "p": (0.00028, 5)},
    ),
    WorkedExample(
        key="headache_tukey_2_vs_1",
        test="tukey_hsd",
        source="NIST/SEMATECH e-Handbook of Statistical Methods, 7.4.7.1 Tukey's method "
        "(headache data); SAS PROC GLM output: 2 - 1 = 4.6, 95% CI [0.951, 8.249]",
        compute=lambda: _flip(_tukey_row("1", "2")()),
        published={"diff": (4.6, 1), "ci_low": (0.951, 3), "ci_high": (8.249, 3), "p_adj": (0.014, 3)},
    ),
    WorkedExample(
        key="headache_tukey_2_vs_3",
        test="tukey_hsd",
        source="NIST/SEMATECH e-Handbook of Statistical Methods, 7.4.7.1 (headache data); "
        "SAS: 2 - 3 = 4.34, 95% CI [0.691, 7.989]",
        compute=_tukey_row("2", "3"),
        published={"diff": (4.34, 2), "ci_low": (0.691, 3), "ci_high": (7.989, 3), "p_adj": (0.020, 3)},
    ),
    WorkedExample(
        key="headache_tukey_1_vs_3",
        test="tukey_hsd",
        source="NIST/SEMATECH e-Handbook of Statistical Methods, 7.4.7.1 (headache data); "
        "SAS: 1 - 3 = -0.26, 95% CI [-3.909, 3.389]",
        compute=_tukey_row("1", "3"),
        published={"diff": (-0.26, 2), "ci_low": (-3.909, 3), "ci_high": (3.389, 3), "p_adj": (0.980, 3)},
    ),
)


def _flatten(result: dict[str, Any]) -> dict[str, float]:
    flat: dict[str, float] = {}
    for k, v in result.items():
        if isinstance(v, tuple) and len(v) == 2 and k.startswith("ci"):
            flat[f"{k}_low"], flat[f"{k}_high"] = float(v[0]), float(v[1])
        elif isinstance(v, (int, float, np.floating, np.integer)) and not isinstance(v, bool):
            flat[k] = float(v)
    return flat


def check_example(example: WorkedExample) -> dict[str, Any]:
    """Compute an example and compare each published value at its printed precision.

    A value is reproduced when the computed value, rounded to the printed
    number of decimals, equals the printed value (with a tolerance of one
    unit in the last printed place for values that were themselves rounded
    from a differently-rounded intermediate, e.g. SAS's CI limits).
    """
    computed = _flatten(example.compute())
    rows = {}
    for key, (value, decimals) in example.published.items():
        got = computed[key]
        tol = 10.0 ** (-decimals) * 0.5 + 1e-12
        rows[key] = {
            "published": value,
            "computed": got,
            "decimals": decimals,
            "abs_error": abs(got - value),
            "match": bool(abs(got - value) <= tol or round(got, decimals) == round(value, decimals)),
        }
    return {
        "key": example.key,
        "test": example.test,
        "source": example.source,
        "values": rows,
        "reproduced": all(r["match"] for r in rows.values()),
    }


# --------------------------------------------------------------------------
# Seeded simulation of TOST's operating characteristic
# --------------------------------------------------------------------------


def simulate_tost_paired(
    *,
    n_subjects: int,
    sd_diff: float,
    true_diffs: np.ndarray,
    n_simulations: int,
    low: float,
    high: float,
    alpha: float,
    seed: int,
) -> pd.DataFrame:
    """Rates at which TOST declares equivalence and the paired t-test a difference.

    For each true mean difference, ``n_simulations`` studies of
    ``n_subjects`` paired differences ~ Normal(true, sd_diff) are drawn and
    tested with statsmodels' one-sample t-tests (vectorised over studies; the
    same tests :func:`analysis.stats.tost_paired` calls).

    Returns
    -------
    pandas.DataFrame
        ``true_diff``, ``p_equivalent`` (TOST rejects both nulls),
        ``p_significant`` (two-sided paired t-test p < alpha),
        ``mc_se_equivalent`` (Monte-Carlo standard error), ``n_simulations``.
    """
    from statsmodels.stats.weightstats import DescrStatsW

    rng = np.random.default_rng(seed)
    rows = []
    for mu in np.asarray(true_diffs, dtype=float):
        d = rng.normal(mu, sd_diff, size=(n_subjects, n_simulations))
        ds = DescrStatsW(d)
        _, p_low, _ = ds.ttest_mean(low, alternative="larger")
        _, p_high, _ = ds.ttest_mean(high, alternative="smaller")
        _, p_two, _ = ds.ttest_mean(0.0, alternative="two-sided")
        eq = np.maximum(p_low, p_high) < alpha
        p_eq = float(eq.mean())
        rows.append(
            {
                "true_diff": float(mu),
                "p_equivalent": p_eq,
                "p_significant": float((p_two < alpha).mean()),
                "mc_se_equivalent": float(np.sqrt(p_eq * (1 - p_eq) / n_simulations)),
                "n_simulations": int(n_simulations),
            }
        )
    return pd.DataFrame(rows)


def example_studies(
    true_diffs: list[float], *, n_subjects: int, sd_diff: float, low: float, high: float, alpha: float, seed: int
) -> list[dict[str, Any]]:
    """One simulated study per true difference, each tested with :func:`analysis.stats.tost_paired`.

    The studies simulate per-subject RMSE of two conditions (baseline around
    8 deg, as a plausible knee-prediction error) whose paired difference has
    mean ``true_diff`` and SD ``sd_diff``.
    """
    rng = np.random.default_rng(seed)
    out = []
    for mu in true_diffs:
        base = rng.normal(8.0, 1.5, n_subjects)
        other = base - rng.normal(mu, sd_diff, n_subjects)
        tost = stats.tost_paired(base, other, low, high, alpha=alpha)
        ttest = stats.paired_ttest(base, other, alpha=alpha)
        out.append({"true_diff": float(mu), "tost": tost, "ttest": ttest})
    return out
