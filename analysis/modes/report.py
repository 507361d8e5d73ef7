"""The sentences of the Chapter 5 notebook that state results, built from ``result.metrics()``.

No result of a run is typed into the notebook's prose: each paragraph that states one is one of these
functions applied to the metrics (``display(Markdown(f(metrics)))``). Every function returns Markdown and
reads only the metrics mapping (``results/ch5/metrics.json``'s ``metrics``), never the dissertation's values.

Examples
--------
>>> k_choice_sentence({"best_k": {"r_ratio": {"hac": 3, "kmedoids": 3}, "silhouette": {"hac": 3, "kmedoids": 4}},
...                    "chosen_k": 3})
'The R-ratio favours K = 3 (HAC) and K = 3 (k-medoids), the silhouette K = 3 (HAC) and K = 4 (k-medoids); the labels handed over are those of K = 3.'
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from . import labels as L

__all__ = [
    "anova_sentence",
    "error_sentence",
    "extra_cluster_sentence",
    "k_choice_sentence",
    "knn_sentence",
    "mocap_sentence",
    "results_summary",
    "spread_sentence",
]

#: Readable names of the cycle features and their units.
FEATURE_NAMES: dict[str, tuple[str, str]] = {
    "peak_flexion_deg": ("peak flexion", "deg"),
    "peak_timing_pct": ("timing of the peak", "% of the cycle"),
    "rom_deg": ("range of motion", "deg"),
    "stance_flexion_deg": ("stance flexion", "deg"),
}
CLASS_NAMES: dict[str, str] = {"flat": "flat ground", "stair_ascent": "stair ascent", "stair_descent": "stair descent"}
SPLIT_NAMES: dict[str, str] = {
    L.SPLIT_TEST: "the unseen test subject",
    L.SPLIT_NEW_BUILDING: "the new-building subject",
}


def _finite(x: Any) -> bool:
    return isinstance(x, int | float) and not isinstance(x, bool) and math.isfinite(x)


def _pct(x: Any) -> str:
    return f"{100 * x:.0f} %" if _finite(x) else "n/a"


def _num(x: float) -> str:
    return f"{x:.2f}" if abs(x) < 1 else f"{x:.1f}"


def _cls(c: str) -> str:
    return CLASS_NAMES.get(c, f"'{c}'")


def _counts(d: Mapping[str, int]) -> str:
    return ", ".join(f"{n} in '{k}'" for k, n in sorted(d.items(), key=lambda kv: (-kv[1], kv[0])))


def k_choice_sentence(m: Mapping[str, Any]) -> str:
    """Which K each criterion favours and the K handed over."""
    b = m["best_k"]
    return (
        f"The R-ratio favours K = {b['r_ratio']['hac']} (HAC) and K = {b['r_ratio']['kmedoids']} (k-medoids), "
        f"the silhouette K = {b['silhouette']['hac']} (HAC) and K = {b['silhouette']['kmedoids']} (k-medoids); "
        f"the labels handed over are those of K = {m['chosen_k']}."
    )


def _accuracy(acc: Mapping[str, Any]) -> str:
    per = [f"{_cls(c)} {_pct(v)}" for c, v in acc["per_class"].items() if _finite(v)]
    return f"{_pct(acc['overall'])} of {acc['n']} cycles ({', '.join(per)})"


def results_summary(m: Mapping[str, Any]) -> str:
    """The chapter's main results as a Markdown list (cycles, K, external validation, KNN, public mocap).

    Examples
    --------
    >>> acc = {"overall": 0.9, "n": 10, "per_class": {"flat": 1.0, "stair_ascent": 0.5, "stair_descent": None}}
    >>> m = {"n_cycles": 30, "n_cycles_train": 10, "subject_roles": {"A": "train", "B": "test"},
    ...      "best_k": {"r_ratio": {"hac": 3, "kmedoids": 3}, "silhouette": {"hac": 3, "kmedoids": 3}},
    ...      "chosen_k": 3, "external_accuracy": acc, "knn_test_accuracy": acc, "real_mocap_ari": None}
    >>> print(results_summary(m))  # doctest: +NORMALIZE_WHITESPACE
    * 30 cycles, 10 of them from the 1 training subject(s) (the only ones clustered).
    * The R-ratio favours K = 3 (HAC) and K = 3 (k-medoids), the silhouette K = 3 (HAC) and K = 3 (k-medoids); the labels handed over are those of K = 3.
    * External validation: the cluster's name equals the manual label for 90 % of 10 cycles (flat ground 100 %, stair ascent 50 %).
    * KNN on the unseen test subject: 90 % of 10 cycles (flat ground 100 %, stair ascent 50 %).
    """
    n_train_subjects = sum(r == L.SPLIT_TRAIN for r in m["subject_roles"].values())
    lines = [
        f"{m['n_cycles']} cycles, {m['n_cycles_train']} of them from the {n_train_subjects} training subject(s) "
        "(the only ones clustered).",
        k_choice_sentence(m),
        f"External validation: the cluster's name equals the manual label for {_accuracy(m['external_accuracy'])}.",
    ]
    for key, split in (("knn_test_accuracy", L.SPLIT_TEST), ("knn_new_building_accuracy", L.SPLIT_NEW_BUILDING)):
        if m.get(key):
            lines.append(f"KNN on {SPLIT_NAMES[split]}: {_accuracy(m[key])}.")
    if m.get("real_mocap_ari"):
        ari = m["real_mocap_ari"]
        lines.append(f"Public mocap: adjusted Rand index {ari['hac']:.2f} (HAC), {ari['kmedoids']:.2f} (k-medoids).")
    return "\n".join(f"* {s}" for s in lines)


def anova_sentence(m: Mapping[str, Any], k: int) -> str:
    """The per-subject test at ``k`` (and what the per-cycle one is): which features differ between clusters.

    Examples
    --------
    >>> r = {"use": "inferential", "subjects": ["A", "B", "C"], "significant_holm": True, "p_holm": 0.01,
    ...      "F": 20.0, "dof_between": 2, "dof_within": 4, "family_size": 1}
    >>> print(anova_sentence({"anova_per_subject": {"3": {"rom_deg": r}}}, 3))
    **K = 3, over subjects** (3 training subjects with cycles in every cluster: A, B, C): the per-cluster means differ for range of motion (F(2, 4) = 20.0, Holm-adjusted p = 0.01); Holm's adjustment runs over the tests of the 1 feature(s).
    >>> anova_sentence({"anova_per_subject": {"3": {"rom_deg": {"skipped": "too few", "subjects": []}}}}, 3)
    '**K = 3, over subjects**: not tested (too few). Only the per-cycle ANOVA above describes the clusters; it is no test of them.'
    """
    res = m["anova_per_subject"].get(str(k))
    if not res:
        return f"**K = {k}**: outside the scanned K values."
    first = next(iter(res.values()))
    if "skipped" in first:
        return (
            f"**K = {k}, over subjects**: not tested ({first['skipped']}). Only the per-cycle ANOVA above "
            "describes the clusters; it is no test of them."
        )
    subjects = first["subjects"]
    differ, same = [], []
    for f, r in res.items():
        name = FEATURE_NAMES.get(f, (f, ""))[0]
        if "skipped" in r:
            same.append(f"{name} (not tested: {r['skipped']})")
            continue
        txt = f"{name} (F({r['dof_between']}, {r['dof_within']}) = {r['F']:.1f}, Holm-adjusted p = {r['p_holm']:.2g})"
        (differ if r["significant_holm"] else same).append(txt)
    out = (
        f"**K = {k}, over subjects** ({len(subjects)} training subjects with cycles in every cluster: "
        f"{', '.join(subjects)}): the per-cluster means differ for {', '.join(differ) or 'no feature'}"
    )
    if same:
        out += f"; not for {', '.join(same)}"
    return out + f"; Holm's adjustment runs over the tests of the {first['family_size']} feature(s)."


def error_sentence(m: Mapping[str, Any], where: str = "external") -> str:
    """Where the cycles of ``where`` (``external``, ``test``, ``new_building``) disagree with their manual labels.

    Per manual class with disagreements: how many cycles fall in another cluster, which, how many of them sit
    at a change of terrain against how many of all the class's cycles do, and the fine terrains involved.

    Examples
    --------
    >>> ea = {"external": {"by_position": {"stair_ascent": {"n": 10, "n_wrong": 2, "n_boundary": 3,
    ...                                                     "n_wrong_boundary": 2}},
    ...                    "by_terrain": {"stair_ascent": {"manual_label": "stair_ascent", "n": 10, "n_wrong": 2,
    ...                                                    "predicted": {"stair_ascent": 8, "flat": 2}}}}}
    >>> print(error_sentence({"error_analysis": ea}))
    * stair ascent: 2 of 10 cycles (20 %) fall in another cluster (2 in 'flat'); 2 of these 2 sit at a change of terrain, where 3 of all 10 do.
    """
    ea = m["error_analysis"].get(where)
    if ea is None:
        return f"No cycles of '{where}'."
    lines = []
    for c, pos in ea["by_position"].items():
        if pos["n_wrong"] == 0:
            continue
        terr = {t: r for t, r in ea["by_terrain"].items() if r["manual_label"] == c}
        wrong_to: dict[str, int] = {}
        for r in terr.values():
            for p, n in r["predicted"].items():
                if p != c:
                    wrong_to[p] = wrong_to.get(p, 0) + n
        s = (
            f"{_cls(c)}: {pos['n_wrong']} of {pos['n']} cycles ({_pct(pos['n_wrong'] / pos['n'])}) fall in another "
            f"cluster ({_counts(wrong_to)}); {pos['n_wrong_boundary']} of these {pos['n_wrong']} sit at a change of "
            f"terrain, where {pos['n_boundary']} of all {pos['n']} do"
        )
        if len(terr) > 1:
            s += "; by terrain: " + ", ".join(f"{t} {r['n_wrong']} of {r['n']}" for t, r in terr.items())
        lines.append(s + ".")
    if not lines:
        return "Every cycle carries the name of its manual label."
    return "\n".join(f"* {s}" for s in lines)


def knn_sentence(m: Mapping[str, Any], split: str = L.SPLIT_TEST) -> str:
    """The KNN's accuracy on ``split``'s subject and where it disagrees (:func:`error_sentence`)."""
    acc = m.get("knn_test_accuracy" if split == L.SPLIT_TEST else "knn_new_building_accuracy")
    if not acc:
        return f"No cycles of {SPLIT_NAMES.get(split, split)}."
    return f"KNN on {SPLIT_NAMES.get(split, split)}: {_accuracy(acc)}.\n\n" + error_sentence(m, split)


def spread_sentence(m: Mapping[str, Any]) -> str:
    """Between- against within-subject standard deviation of each cycle feature in the whole cohort.

    Examples
    --------
    >>> fs = {"rom_deg": {"between_subject_sd": 1.0, "within_subject_sd": 4.0, "ratio": 0.25, "n_subjects": 5}}
    >>> spread_sentence({"feature_spread": fs})
    'Across the 5 subjects of the cohort, within each manual class: range of motion: between-subject SD 1.0 deg, within-subject SD 4.0 deg (ratio 0.25).'
    """
    fs = m["feature_spread"]
    parts = []
    for f, r in fs.items():
        name, unit = FEATURE_NAMES.get(f, (f, ""))
        if not (_finite(r["between_subject_sd"]) and _finite(r["within_subject_sd"])):
            parts.append(f"{name}: undefined (too few subjects or cycles)")
            continue
        parts.append(
            f"{name}: between-subject SD {_num(r['between_subject_sd'])} {unit}, within-subject SD "
            f"{_num(r['within_subject_sd'])} {unit} (ratio {r['ratio']:.2f})"
        )
    n = next(iter(fs.values()))["n_subjects"] if fs else 0
    return f"Across the {n} subjects of the cohort, within each manual class: " + "; ".join(parts) + "."


def extra_cluster_sentence(m: Mapping[str, Any], k: int = 4) -> str:
    """The ground-truth terrains of the clusters at ``k`` that carry no dominant mode's name.

    Examples
    --------
    >>> tbc = {"4": {"flat": {"flat_corridor": 20, "flat_classroom": 3}, "mode_3": {"landing": 2, "flat_corridor": 1}}}
    >>> extra_cluster_sentence({"terrain_by_cluster": tbc})
    "At K = 4, 'mode_3' holds 3 training cycles (2 landing, 1 flat_corridor). The flat_classroom cycles: 3 in 'flat'."
    """
    tbc = m.get("terrain_by_cluster", {}).get(str(k))
    if tbc is None:
        return f"K = {k} has no terrain table (outside the scan, or not among the pattern K values)."
    parts = []
    for name, terr in tbc.items():
        if name in L.MODE_NAMES:
            continue
        n = sum(terr.values())
        detail = ", ".join(f"{c} {t}" for t, c in sorted(terr.items(), key=lambda kv: (-kv[1], kv[0])))
        parts.append(f"'{name}' holds {n} training cycles ({detail})")
    out = f"At K = {k}, " + ("; ".join(parts) if parts else "every cluster carries a dominant mode's name") + "."
    classroom = {name: terr["flat_classroom"] for name, terr in tbc.items() if terr.get("flat_classroom")}
    if classroom:
        out += f" The flat_classroom cycles: {_counts(classroom)}."
    return out


def mocap_sentence(m: Mapping[str, Any]) -> str:
    """The public-mocap clustering: ARI and the classes that share their most common cluster.

    Examples
    --------
    >>> mc = {"n_cycles": 6, "k": 2, "ari": {"hac": 0.1}, "contingency": {"hac": {"walk": {"0": 2, "1": 0},
    ...       "side_step": {"0": 1, "1": 0}, "run": {"0": 0, "1": 3}}}}
    >>> mocap_sentence({"real_mocap": mc})
    '6 cycles, K = 2. HAC: adjusted Rand index 0.10; side_step and walk have their most common cluster (0) in common.'
    """
    mc = m.get("real_mocap")
    if not mc:
        return "No public mocap in this run."
    out = [f"{mc['n_cycles']} cycles, K = {mc['k']}."]
    for alg, table in mc["contingency"].items():
        top: dict[str, list[str]] = {}
        for cls, counts in table.items():
            if sum(counts.values()):
                c = max(counts, key=lambda x: (counts[x], -int(x)))
                top.setdefault(c, []).append(cls)
        shared = [
            f"{' and '.join(sorted(v))} have their most common cluster ({c}) in common"
            for c, v in top.items()
            if len(v) > 1
        ]
        name = {"hac": "HAC", "kmedoids": "k-medoids"}.get(alg, alg)
        out.append(
            f"{name}: adjusted Rand index {mc['ari'][alg]:.2f}; "
            + ("; ".join(shared) or "each class has its own most common cluster")
            + "."
        )
    return " ".join(out)
