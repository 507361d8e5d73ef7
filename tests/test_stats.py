"""Tests of analysis.stats: published worked examples, agreement between libraries, sign conventions.

Published examples (each test names its source):
- Student (1908) / Cushny & Peebles (1905) sleep data, paired t-test as printed by R.
- Lakens (2013) Front. Psychol. 4:863, movie ratings: t(9) = 4.74, d_z = 1.50, d_av = 1.13.
- NCSS documentation, "Two-Sample T-Test for Equivalence", yield example (pooled and Welch).
- Lakens (2017) SPPS 8:355, paired TOST example as printed by TOSTER::TOSTpaired.raw.
- McDonald (2014) Handbook of Biological Statistics, one-way anova (mussel): F(4,34) = 7.12, P = 2.8e-4.
- NIST/SEMATECH e-Handbook 7.4.7.1 headache data, Tukey HSD as printed by SAS PROC GLM.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pingouin as pg
import pytest
import scipy.stats as sps
from statsmodels.stats.anova import AnovaRM

from analysis import methods, stats


# ---------------------------------------------------------------- published worked examples
def test_paired_ttest_reproduces_student_sleep_data():
    """Student (1908); R: t = -4.0621, df = 9, p-value = 0.002833, 95 % CI -2.4598858 -0.7001142, mean diff -1.58."""
    r = stats.paired_ttest(methods.SLEEP_DRUG1, methods.SLEEP_DRUG2)
    assert round(r["t"], 4) == -4.0621
    assert r["dof"] == 9
    assert round(r["p"], 6) == 0.002833
    assert round(r["mean_diff"], 2) == -1.58
    assert np.allclose(r["ci95"], (-2.4598858, -0.7001142), atol=5e-8)


def test_effect_sizes_reproduce_lakens_2013_movie_example():
    """Lakens (2013), Table 1 example: t(9) = 4.74, d_z = 1.50, d_av = 1.13."""
    r = stats.paired_ttest(methods.MOVIE1, methods.MOVIE2)
    assert round(r["t"], 2) == 4.74
    assert round(r["d_z"], 2) == 1.50
    assert round(r["d_av"], 2) == 1.13


def test_tost_ind_reproduces_ncss_yield_example():
    """NCSS 'Two-Sample T-Test for Equivalence', yield data, bounds +/-110, alpha 0.025."""
    pooled = stats.tost_ind(methods.YIELD_A, methods.YIELD_B, -110, 110, alpha=0.025, equal_var=True)
    assert pooled["dof"] == 27
    assert round(pooled["mean_diff"], 7) == -8.1153846
    assert round(pooled["p_lower"], 5) == 0.02821
    assert round(pooled["p_upper"], 5) == 0.01436
    assert pooled["p"] == pooled["p_lower"]
    assert np.allclose(pooled["ci90"], (-112.99323, 96.76246), atol=5e-6)
    assert pooled["ci_level"] == pytest.approx(0.95)
    assert not pooled["equivalent"]
    welch = stats.tost_ind(methods.YIELD_A, methods.YIELD_B, -110, 110, alpha=0.025)
    assert round(welch["dof"], 3) == 19.169
    assert round(welch["p_lower"], 5) == 0.03628
    assert round(welch["p_upper"], 5) == 0.02002
    assert np.allclose(welch["ci90"], (-120.27336, 104.04259), atol=5e-6)


def test_tost_paired_reproduces_lakens_2017_example():
    """Lakens (2017) paired example via TOSTER::TOSTpaired.raw(n=65, m1=5.83, m2=5.75, sd1=1.17, sd2=1.30,
    r12=0.745, bounds +/-0.34): t1 = 3.803437, p1 = 0.0001606103, t2 = -2.354508, p2 = 0.01081349,
    90 % CI [-0.1043032, 0.2643032]."""
    a, b = methods.paired_with_moments(65, 5.83, 5.75, 1.17, 1.30, 0.745)
    assert np.std(a, ddof=1) == pytest.approx(1.17) and np.corrcoef(a, b)[0, 1] == pytest.approx(0.745)
    r = stats.tost_paired(a, b, -0.34, 0.34)
    assert r["t_lower"] == pytest.approx(3.803437, abs=5e-7)
    assert r["p_lower"] == pytest.approx(0.0001606103, abs=5e-11)
    assert r["t_upper"] == pytest.approx(-2.354508, abs=5e-7)
    assert r["p_upper"] == pytest.approx(0.01081349, abs=5e-9)
    assert r["dof"] == 64
    assert np.allclose(r["ci90"], (-0.1043032, 0.2643032), atol=5e-8)
    assert r["equivalent"] and r["p"] == r["p_upper"]


def test_anova_reproduces_mcdonald_mussel_example():
    """McDonald (2014), one-way anova: F(4, 34) = 7.12, P = 2.8 x 10^-4."""
    r = stats.anova_oneway(methods.long_format(methods.MUSSEL), "y", "group")
    assert (r["dof_between"], r["dof_within"]) == (4, 34)
    assert round(r["F"], 2) == 7.12
    assert round(r["p"], 5) == 0.00028


def test_tukey_reproduces_nist_headache_example():
    """NIST e-Handbook 7.4.7.1 headache data; SAS: 2-1 = 4.6 [0.9508830568, 8.249116943],
    2-3 = 4.34 [0.6908830568, 7.989116943], 3-1 = 0.26 [-3.389116943, 3.909116943] (printed to 3 decimals
    in SciPy's documentation: p = 0.014, 0.020, 0.980)."""
    t = stats.tukey_hsd(methods.long_format(methods.HEADACHE), "y", "group").set_index(["A", "B"])
    assert list(t.index) == [("1", "2"), ("1", "3"), ("2", "3")]
    r12, r13, r23 = t.loc[("1", "2")], t.loc[("1", "3")], t.loc[("2", "3")]
    assert (
        r12["diff"] == pytest.approx(-4.6)
        and r23["diff"] == pytest.approx(4.34)
        and r13["diff"] == pytest.approx(-0.26)
    )
    assert (round(-r12["ci_high"], 3), round(-r12["ci_low"], 3)) == (0.951, 8.249)
    assert (round(r23["ci_low"], 3), round(r23["ci_high"], 3)) == (0.691, 7.989)
    assert (round(-r13["ci_high"], 3), round(-r13["ci_low"], 3)) == (-3.389, 3.909)
    assert [round(p, 3) for p in t["p_adj"]] == [0.014, 0.980, 0.020]


def test_every_worked_example_in_the_methods_module_is_reproduced():
    checks = [methods.check_example(e) for e in methods.WORKED_EXAMPLES]
    failed = {c["key"]: {k: v for k, v in c["values"].items() if not v["match"]} for c in checks if not c["reproduced"]}
    assert not failed
    assert len(checks) >= 3


def test_check_example_detects_a_wrong_published_value():
    ex = methods.WORKED_EXAMPLES[0]
    wrong = methods.WorkedExample(ex.key, ex.test, ex.source, ex.compute, {"t": (-4.0631, 4)})
    assert not methods.check_example(wrong)["reproduced"]


# ---------------------------------------------------------------- libraries agree
@pytest.fixture
def paired_data():
    rng = np.random.default_rng(7)
    a = rng.normal(10, 2, 14)
    return a, a - rng.normal(1.5, 1.0, 14)


def test_paired_ttest_agrees_with_scipy_and_pingouin(paired_data):
    a, b = paired_data
    r = stats.paired_ttest(a, b)
    sp = sps.ttest_rel(a, b)
    assert r["t"] == pytest.approx(sp.statistic) and r["p"] == pytest.approx(sp.pvalue)
    ci = sp.confidence_interval(0.95)
    assert r["ci95"] == pytest.approx((ci.low, ci.high))
    # d_av as in Lakens (2013): mean difference / mean of the two SDs
    sd1, sd2 = np.std(a, ddof=1), np.std(b, ddof=1)
    assert r["d_av"] == pytest.approx(np.mean(a - b) / ((sd1 + sd2) / 2))
    # pingouin's paired Cohen's d divides by the root-mean-square SD instead: close to, but not, d_av
    pg_d = pg.compute_effsize(a, b, paired=True, eftype="cohen")
    assert abs(pg_d) == pytest.approx(abs(np.mean(a - b)) / np.sqrt((sd1**2 + sd2**2) / 2))
    assert abs(pg_d) == pytest.approx(abs(r["d_av"]), rel=0.05)


def test_tost_agrees_with_pingouin_for_symmetric_bounds(paired_data):
    a, b = paired_data
    r = stats.tost_paired(a, b, -1.0, 1.0)
    assert r["p"] == pytest.approx(float(pg.tost(a, b, bound=1.0, paired=True)["pval"].iloc[0]))
    ri = stats.tost_ind(a, b, -1.0, 1.0, equal_var=False)
    assert ri["p"] == pytest.approx(float(pg.tost(a, b, bound=1.0, paired=False, correction=True)["pval"].iloc[0]))


def test_tost_ci_matches_the_one_sided_tests(paired_data):
    """Equivalence at alpha <=> the (1 - 2 alpha) CI lies inside the bounds."""
    a, b = paired_data
    for low, high in [(-1.0, 1.0), (-0.2, 2.0), (-3.0, 0.7), (0.1, 3.0)]:
        r = stats.tost_paired(a, b, low, high)
        inside = low < r["ci90"][0] and r["ci90"][1] < high
        assert r["equivalent"] == inside
        d = a - b
        t_low = sps.ttest_1samp(d, low, alternative="greater")
        t_high = sps.ttest_1samp(d, high, alternative="less")
        assert r["p_lower"] == pytest.approx(t_low.pvalue) and r["p_upper"] == pytest.approx(t_high.pvalue)


def test_tukey_agrees_with_scipy_and_pingouin():
    df = methods.long_format(methods.HEADACHE)
    ours = stats.tukey_hsd(df, "y", "group")
    pgt = pg.pairwise_tukey(data=df, dv="y", between="group")
    assert np.allclose(ours["diff"], pgt["diff"]) and np.allclose(ours["p_adj"], pgt["p_tukey"], atol=1e-6)
    sp = sps.tukey_hsd(*[np.array(v) for v in methods.HEADACHE.values()])
    ci = sp.confidence_interval(0.95)
    for k, (i, j) in enumerate([(0, 1), (0, 2), (1, 2)]):
        assert ours["diff"][k] == pytest.approx(sp.statistic[i, j])
        assert ours["p_adj"][k] == pytest.approx(sp.pvalue[i, j], abs=1e-4)
        assert ours["ci_low"][k] == pytest.approx(ci.low[i, j], abs=1e-3)


def test_anova_agrees_with_scipy():
    df = methods.long_format(methods.MUSSEL)
    r = stats.anova_oneway(df, "y", "group")
    sp = sps.f_oneway(*[np.array(v) for v in methods.MUSSEL.values()])
    assert r["F"] == pytest.approx(sp.statistic) and r["p"] == pytest.approx(sp.pvalue)
    assert 0 < r["eta2"] < 1


@pytest.fixture
def rm_data():
    rng = np.random.default_rng(3)
    subj = np.repeat([f"s{i:02d}" for i in range(8)], 3)
    cond = np.tile(["flat", "stairs", "champ"], 8)
    effect = {"flat": 0.0, "stairs": 1.0, "champ": 2.5}
    y = np.array([effect[c] for c in cond]) + np.repeat(rng.normal(0, 2, 8), 3) + rng.normal(0, 0.8, 24)
    return pd.DataFrame({"subject": subj, "activity": cond, "rmse": y})


def test_rm_anova_agrees_with_statsmodels(rm_data):
    r = stats.rm_anova(rm_data, "rmse", "activity", "subject")
    sm = AnovaRM(rm_data, depvar="rmse", subject="subject", within=["activity"]).fit().anova_table.iloc[0]
    assert r["F"] == pytest.approx(sm["F Value"]) and r["p"] == pytest.approx(sm["Pr > F"])
    assert (r["dof_between"], r["dof_within"]) == (int(sm["Num DF"]), int(sm["Den DF"]))


def test_pairwise_paired_agrees_with_pingouin(rm_data):
    ours = stats.pairwise_paired(rm_data, "rmse", "activity", "subject", padjust="holm")
    theirs = pg.pairwise_tests(data=rm_data, dv="rmse", within="activity", subject="subject", padjust="holm")
    merged = ours.merge(theirs, on=["A", "B"])
    assert len(merged) == 3
    assert np.allclose(merged["t"], merged["T"]) and np.allclose(merged["p_adj"], merged["p_corr"])


def test_pairwise_paired_refuses_repeated_values_per_level(rm_data):
    with pytest.raises(ValueError, match="aggregate first"):
        stats.pairwise_paired(pd.concat([rm_data, rm_data.iloc[:1]]), "rmse", "activity", "subject")


# ---------------------------------------------------------------- sign conventions
def test_signs_follow_a_minus_b(paired_data):
    a, b = paired_data  # a is larger on average
    r, rev = stats.paired_ttest(a, b), stats.paired_ttest(b, a)
    assert r["mean_diff"] > 0 and r["t"] > 0 and r["d_z"] > 0 and r["d_av"] > 0
    assert rev["mean_diff"] == pytest.approx(-r["mean_diff"]) and rev["d_z"] == pytest.approx(-r["d_z"])
    assert rev["ci95"] == pytest.approx((-r["ci95"][1], -r["ci95"][0]))
    assert r["d_z"] != pytest.approx(r["d_av"])  # different denominators


def test_tost_bounds_apply_to_a_minus_b():
    b = np.linspace(0, 1, 12)
    a = b + 2.0 + np.sin(np.arange(12)) * 0.05  # a - b ~ +2
    assert stats.tost_paired(a, b, -1.0, 3.0)["equivalent"]
    assert not stats.tost_paired(b, a, -1.0, 3.0)["equivalent"]  # b - a ~ -2 is outside [-1, 3]
    assert stats.tost_paired(b, a, -3.0, 1.0)["equivalent"]


def test_tukey_diff_is_a_minus_b():
    df = pd.DataFrame({"g": ["lo"] * 4 + ["hi"] * 4, "y": [1, 2, 1, 2, 11, 12, 11, 12]})
    row = stats.tukey_hsd(df, "y", "g").iloc[0]
    assert (row["A"], row["B"]) == ("hi", "lo") and row["diff"] == pytest.approx(10.0)
    assert row["ci_low"] < 10 < row["ci_high"]


def test_numpy_scalars_and_asymmetric_bounds_are_accepted(paired_data):
    a, b = paired_data
    r = stats.tost_paired(a, b, np.float64(-0.5), np.float32(2.0))
    assert (r["low"], r["high"]) == (-0.5, 2.0)
    assert isinstance(r["p_lower"], float) and isinstance(r["equivalent"], bool)


# ---------------------------------------------------------------- bad input
@pytest.mark.parametrize(
    "call, match",
    [
        (lambda: stats.paired_ttest([1, 2, 3], [1, 2]), "same length"),
        (lambda: stats.paired_ttest([1, np.nan, 3], [1, 2, 3]), "NaN"),
        (lambda: stats.paired_ttest([1, 2, 3], [0, 1, 2]), "identical"),
        (lambda: stats.tost_paired([1, 2, 3], [1, 2, 4], 1.0, -1.0), "low < high"),
        (lambda: stats.tost_ind([1, 2, 3], [1, 2, 4], -1, 1, alpha=0.6), "alpha"),
        (lambda: stats.anova_oneway(pd.DataFrame({"y": [1.0]}), "y", "group"), "group"),
    ],
)
def test_bad_input_is_refused_with_a_clear_message(call, match):
    with pytest.raises((ValueError, KeyError), match=match):
        call()


# ---------------------------------------------------------------- tables
def test_results_table_and_markdown():
    res = {
        "sleep": stats.paired_ttest(methods.SLEEP_DRUG1, methods.SLEEP_DRUG2),
        "tost": stats.tost_ind(methods.YIELD_A, methods.YIELD_B, -110, 110, alpha=0.025),
        "anova": stats.anova_oneway(methods.long_format(methods.MUSSEL), "y", "group"),
    }
    t = stats.results_table(res)
    assert list(t["name"]) == ["sleep", "tost", "anova"]
    assert list(t["decision"]) == ["significant", "not shown equivalent", "significant"]
    assert t.loc[1, "ci_level"] == pytest.approx(0.95) and t.loc[0, "ci_level"] == pytest.approx(0.95)
    assert t.loc[2, "dof"] == "4, 34"
    md = stats.to_markdown(t)
    lines = md.splitlines()
    assert len(lines) == 2 + 3 and lines[0].startswith("| name | test |")
    assert "-4.062" in lines[2]


# ---------------------------------------------------------------- simulation
def test_simulation_is_seeded_and_uses_the_same_tests():
    kw = dict(
        n_subjects=10, sd_diff=2.0, true_diffs=np.array([0.0, 3.0]), n_simulations=400, low=-3, high=3, alpha=0.05
    )
    a = methods.simulate_tost_paired(seed=5, **kw)
    b = methods.simulate_tost_paired(seed=5, **kw)
    c = methods.simulate_tost_paired(seed=6, **kw)
    pd.testing.assert_frame_equal(a, b)
    assert not a.equals(c)
    # at the bound the equivalence rate is the type I error: about alpha
    assert a.loc[1, "p_equivalent"] < 0.05 + 3 * a.loc[1, "mc_se_equivalent"] + 0.01
    assert a.loc[0, "p_equivalent"] > 0.9
    # the vectorised path gives the same decision as stats.tost_paired on one simulated study
    rng = np.random.default_rng(11)
    d = rng.normal(1.0, 2.0, 10)
    r = stats.tost_paired(d, np.zeros(10), -3, 3)
    from statsmodels.stats.weightstats import DescrStatsW

    p_low = DescrStatsW(d[:, None]).ttest_mean(-3, alternative="larger")[1][0]
    assert p_low == pytest.approx(r["p_lower"])


# ---------------------------------------------------------------- two-way repeated-measures ANOVA (Chapter 3)
@pytest.fixture
def rm2_data():
    rng = np.random.default_rng(11)
    rows = []
    for s in range(6):
        offset = rng.normal(0, 1.0)
        for m, m_eff in (("MAP1", 1.0), ("MAP4", 0.2), ("MAP8", 0.0)):
            for sp, sp_eff in (("fast", 0.3), ("comfortable", 0.0)):
                rows.append(
                    {"subject": f"s{s}", "map": m, "speed": sp, "rmse": offset + m_eff + sp_eff + rng.normal(0, 0.2)}
                )
    return pd.DataFrame(rows)


def test_rm_anova_twoway_agrees_with_statsmodels(rm2_data):
    r = stats.rm_anova_twoway(rm2_data, "rmse", ["map", "speed"], "subject")
    sm = AnovaRM(rm2_data, depvar="rmse", subject="subject", within=["map", "speed"]).fit().anova_table
    for ours, theirs in (("map", "map"), ("speed", "speed"), ("map * speed", "map:speed")):
        assert r[ours]["F"] == pytest.approx(sm.loc[theirs, "F Value"])
        assert r[ours]["p"] == pytest.approx(sm.loc[theirs, "Pr > F"])
        assert (r[ours]["dof_between"], r[ours]["dof_within"]) == (
            int(sm.loc[theirs, "Num DF"]),
            int(sm.loc[theirs, "Den DF"]),
        )
        assert 0 <= r[ours]["eta2"] <= 1
    assert r["map"]["p"] < 0.05 and r["n_subjects"] == 6


def test_rm_anova_twoway_refuses_repeated_or_missing_cells(rm2_data):
    with pytest.raises(ValueError, match="aggregate first"):
        stats.rm_anova_twoway(pd.concat([rm2_data, rm2_data.iloc[:1]]), "rmse", ["map", "speed"], "subject")
    with pytest.raises(ValueError, match="every cell"):
        stats.rm_anova_twoway(rm2_data.iloc[1:], "rmse", ["map", "speed"], "subject")


def test_holm_matches_r_p_adjust():
    # R: p.adjust(c(0.01, 0.02, 0.03, 0.04, 0.05), "holm") -> 0.05 0.08 0.09 0.09 0.09
    from analysis.stats import holm_adjust

    got = holm_adjust([0.01, 0.02, 0.03, 0.04, 0.05])
    assert np.allclose(got, [0.05, 0.08, 0.09, 0.09, 0.09])
    assert np.allclose(holm_adjust([0.04, 0.01]), [0.04, 0.02])  # order kept
    with pytest.raises(ValueError, match="p-values"):
        holm_adjust([0.1, float("nan")])


def test_adjust_family_keeps_raw_p_and_takes_the_verdict_from_the_adjusted_one():
    from analysis.stats import adjust_family

    fam = adjust_family(
        {"a": {"p": 0.02}, "b": {"p": 0.03}, "tost": {"p": 0.01, "equivalent": True}, "s": {"skipped": "n=1"}},
        family="toy",
        alpha=0.05,
    )
    assert fam["a"]["p"] == 0.02 and np.isclose(fam["a"]["p_holm"], 0.04) and fam["a"]["significant_holm"]
    assert np.isclose(fam["b"]["p_holm"], 0.04) and fam["b"]["family_size"] == 3
    assert fam["tost"]["equivalent_holm"] and "significant_holm" not in fam["tost"]
    assert fam["s"] == {"skipped": "n=1"}


def test_subject_means_average_repeats_per_subject_before_a_test():
    from analysis.stats import paired_ttest, subject_means

    d = pd.DataFrame(
        {
            "subject": ["A", "A", "B", "B", "C", "C"] * 2,
            "cond": ["x"] * 6 + ["y"] * 6,
            "v": [1.0, 1.2, 2.0, 2.2, 3.0, 3.1, 1.5, 1.6, 2.4, 2.7, 3.6, 3.8],
        }
    )
    m = subject_means(d, "v", ["cond"], "subject")
    assert len(m) == 6 and set(m["n_repeats"]) == {2}
    wide = m.pivot(index="subject", columns="cond", values="v")
    assert paired_ttest(wide["y"], wide["x"])["dof"] == 2  # three subjects, not six repeats


def test_results_table_takes_the_verdict_from_the_holm_adjusted_p():
    from analysis.stats import adjust_family, results_table

    fam = adjust_family({"a": {"p": 0.03, "test": "t"}, "b": {"p": 0.04, "test": "t"}}, family="f")
    t = results_table(fam).set_index("name")
    assert list(t["decision"]) == ["not significant", "not significant"]  # raw p < 0.05, adjusted 0.06 / 0.06
    assert results_table({"a": {"p": 0.03, "test": "t"}}).loc[0, "decision"] == "significant"
