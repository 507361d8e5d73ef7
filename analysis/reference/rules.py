"""Agreement rules: does this run's value agree with the dissertation's?

Each reference value names one rule (``rule.kind`` in
``analysis/reference/dissertation_values.yaml``); :func:`evaluate` applies it to
the chapter's metrics and returns a :class:`Verdict` whose ``agrees`` is

``"yes"`` / ``"no"``
    the rule was applied;
``"n/a"``
    the value is for reference only (``info``), is compared on other profiles only, or the chapter
    skipped it (an entry ``{"skipped": reason}``, e.g. a test with too few repeats on the smoke profile);
``"missing"``
    the chapter ran but its metrics lack the value (a broken hand-over: ``check`` fails);
``"not run"``
    the chapter has no metrics file yet.

Rules (``ref`` = the dissertation's value, ``run`` = this run's):

=================  =====================================================================
``within_abs``     ``|run - ref| <= tolerance``
``within_rel``     ``|run - ref| <= tolerance * |ref|``
``within_sd``      ``|run - ref| <= k * sd`` (the dissertation's SD; ``k`` default 2)
``at_most``        ``run <= ref + tolerance`` (a bound the dissertation states)
``at_least``       ``run >= ref - tolerance``
``equals``         ``run == ref``
``compare``        ``run op other`` for every aligned match of every path in ``other`` (``a|b``: alternatives)
``equivalent``     a TOST result: equivalent (both one-sided p < alpha)
``decreasing``     a mapping n -> value: the value at the largest n is below the one at the smallest
``difference``     ``|(run - other) - ref| <= tolerance``
``close_to_metric``  ``|run - other| <= tolerance``
``argmax_equals``  for every match (a mapping K -> score), the K of the largest score is ``ref``
``recall_within``  a confusion matrix: every class's recall within ``tolerance`` points of ref's
``significant``    a test result (every match): ``mean_diff op 0`` and p below ``alpha`` (the Holm-adjusted
                   ``p_holm`` where the chapter reports one, else the raw ``p``)
``info``           not judged (shown for reference)
=================  =====================================================================

Examples
--------
>>> from analysis.reference import ReferenceValue
>>> from analysis.reference.metrics import ChapterMetrics
>>> ref = ReferenceValue.model_validate({"id": "ch5.chosen_k", "chapter": 5, "kind": "finding", "quantity": "K", "value": 3,
...     "unit": "", "where": {"section": "5.3"}, "quote": "K=3 ...", "metric": {"chapter": "ch5", "path": "chosen_k"},
...     "rule": {"kind": "equals", "why": "integer"}})
>>> v = evaluate(ref, ChapterMetrics("ch5", "run", "synthetic cohort", "smoke", {"chosen_k": 3}))
>>> (v.agrees, v.run_text)
('yes', '3')
>>> evaluate(ref, ChapterMetrics("ch5", "run", "synthetic cohort", "smoke", {"chosen_k": 4})).agrees
'no'
>>> evaluate(ref, ChapterMetrics("ch5", "not run")).agrees
'not run'
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from .metrics import ChapterMetrics, as_number, reduce_numbers, resolve, resolve_first
from .values import ReferenceValue

AGREEMENTS: tuple[str, ...] = ("yes", "no", "n/a", "missing", "not run")


@dataclass(frozen=True)
class Verdict:
    """The outcome of one rule: this run's value (number and text), agreement and a one-line reason."""

    agrees: str
    run_value: float | None
    run_text: str
    detail: str


class _Missing(Exception):
    """The metric is absent or not a number."""


class _Skipped(Exception):
    """The chapter wrote the entry but skipped its computation (``{"skipped": reason}``, e.g. too few repeats)."""


def _check_skipped(path: str, found: Sequence[tuple[tuple[str, ...], Any]]) -> None:
    reasons = sorted({str(v["skipped"]) for _, v in found if isinstance(v, Mapping) and "skipped" in v})
    if reasons:
        raise _Skipped(f"{path}: skipped by the chapter ({'; '.join(reasons)})")


def fmt(x: float | None, unit: str = "") -> str:
    """A number with 4 significant digits and its unit (``"-"`` for None).

    Examples
    --------
    >>> fmt(95.123456, "%"), fmt(0.0512, "s"), fmt(3.0)
    ('95.12%', '0.0512 s', '3')
    """
    if x is None:
        return "-"
    text = f"{x:.4g}"
    if unit == "%":
        return text + "%"
    return f"{text} {unit}" if unit and unit not in ("clusters",) else text


def _percent(values: list[float], enabled: bool) -> list[float]:
    if enabled and values and all(abs(v) <= 1.0 for v in values):
        return [100.0 * v for v in values]
    return values


def _numbers(ref: ReferenceValue, metrics: Mapping[str, Any], paths: Sequence[str]) -> tuple[list, str]:
    """Aligned (bindings, number) matches of the first path that resolves."""
    spec = ref.metric
    path, found = resolve_first(metrics, paths)
    if path is None:
        raise _Missing(f"none of {list(paths)} in results/{spec.chapter}/metrics.json")
    _check_skipped(path, found)
    nums = [(b, as_number(v, spec.field)) for b, v in found]
    bad = [".".join(b) or path for b, n in nums if n is None]
    if bad:
        raise _Missing(f"{path}: not a number at {bad}")
    values = _percent([n for _, n in nums], spec.percent)
    return [(b, v) for (b, _), v in zip(nums, values, strict=True)], path


def _single(ref: ReferenceValue, metrics: Mapping[str, Any], paths: Sequence[str] | None = None) -> tuple[float, str]:
    nums, path = _numbers(ref, metrics, paths or ref.metric.path)
    try:
        return reduce_numbers([v for _, v in nums], ref.metric.reduce), path
    except ValueError as exc:
        raise _Missing(f"{path}: {exc}") from exc


def _raw(ref: ReferenceValue, metrics: Mapping[str, Any]) -> tuple[list, str]:
    path, found = resolve_first(metrics, ref.metric.path)
    if path is None:
        raise _Missing(f"none of {ref.metric.path} in results/{ref.metric.chapter}/metrics.json")
    _check_skipped(path, found)
    return found, path


def _p_values(obj: Mapping[str, Any]) -> list[float]:
    if "p_max" in obj or "p_tost" in obj:
        return [float(obj.get("p_max", obj.get("p_tost")))]
    if "p_lower" in obj and "p_upper" in obj:
        return [float(obj["p_lower"]), float(obj["p_upper"])]
    raise _Missing("a TOST result needs `equivalent`, `p_max`/`p_tost` or `p_lower` and `p_upper`")


def _ordered_numbers(obj: Any, fields: Sequence[str] | None) -> list[tuple[float, float]]:
    """A mapping numeric key -> value (or a list of {n, value}) as sorted (key, number) pairs."""
    if not isinstance(obj, Mapping):
        raise _Missing("expected a mapping from a number (subjects, percent, K) to a value")
    pairs = []
    for k, v in obj.items():
        try:
            key = float(k)
        except ValueError:
            continue  # e.g. a "stats" entry beside the numeric keys
        if v is None:
            continue  # undefined there (e.g. the R-ratio at the smallest K), written as null
        n = as_number(v, fields)
        if n is None:
            raise _Missing(f"entry {k!r} is not a number")
        pairs.append((key, n))
    if len(pairs) < 2:
        raise _Missing("fewer than two numeric entries")
    return sorted(pairs)


def _recalls(obj: Any, classes: Sequence[str]) -> list[float]:
    """Recall (%) of each class from a confusion matrix: a list of rows in ``classes`` order, or a mapping with
    ``counts``/``matrix`` and optionally ``rows_actual`` and ``columns_predicted`` (or ``labels``) naming them."""
    rows_named = cols_named = None
    if isinstance(obj, Mapping):
        rows_named = obj.get("rows_actual", obj.get("labels"))
        cols_named = obj.get("columns_predicted", obj.get("labels"))
        for key in ("counts", "matrix", "values"):
            if key in obj:
                obj = obj[key]
                break
        else:
            raise _Missing("a confusion matrix mapping needs `counts` (or `matrix`)")
    if isinstance(obj, str) or not (isinstance(obj, Sequence) and obj and all(isinstance(r, Sequence) for r in obj)):
        raise _Missing("expected a confusion matrix (list of rows)")
    try:
        m = [[float(x) for x in row] for row in obj]
    except (TypeError, ValueError) as exc:
        raise _Missing(f"confusion matrix entries must be numbers ({exc})") from exc
    rows_named = list(rows_named) if rows_named else list(classes)[: len(m)]
    cols_named = list(cols_named) if cols_named else list(classes)[: len(m[0])]
    out = []
    for c in classes:
        if c not in rows_named or c not in cols_named:
            out.append(math.nan)
            continue
        row = m[rows_named.index(c)]
        out.append(100.0 * row[cols_named.index(c)] / sum(row) if sum(row) else math.nan)
    return out


#: Class order of the confusion matrices the dissertation prints (Table 5.1).
MATRIX_CLASSES: tuple[str, ...] = ("flat", "stair_ascent", "stair_descent")


def _apply(ref: ReferenceValue, metrics: Mapping[str, Any]) -> Verdict:
    rule, unit = ref.rule, ref.unit
    kind = rule.kind
    tol = rule.tolerance or 0.0
    target = ref.value if isinstance(ref.value, (int, float)) else None

    if kind == "info":
        if ref.metric is None:
            return Verdict("n/a", None, "-", rule.why)
        try:
            run, _ = _single(ref, metrics)
        except _Missing:
            return Verdict("n/a", None, "-", rule.why)
        return Verdict("n/a", run, fmt(run, unit), rule.why)

    if kind in ("within_abs", "within_rel", "within_sd", "at_most", "at_least", "equals"):
        run, path = _single(ref, metrics)
        diff = run - target
        if kind == "within_abs":
            ok, detail = abs(diff) <= tol, f"|diff| = {abs(diff):.3g} vs tolerance {tol:g}"
        elif kind == "within_rel":
            ok, detail = (
                abs(diff) <= tol * abs(target),
                f"|diff| = {abs(diff):.3g} vs {tol:g} x |ref| = {tol * abs(target):.3g}",
            )
        elif kind == "within_sd":
            k = rule.k or 2.0
            ok, detail = abs(diff) <= k * ref.sd, f"|diff| = {abs(diff):.3g} vs {k:g} SD = {k * ref.sd:.3g}"
        elif kind == "at_most":
            ok, detail = run <= target + tol, f"{run:.4g} vs upper bound {target + tol:.4g}"
        elif kind == "at_least":
            ok, detail = run >= target - tol, f"{run:.4g} vs lower bound {target - tol:.4g}"
        else:
            ok, detail = math.isclose(run, target, abs_tol=1e-9), f"{run:.4g} == {target:g}"
        return Verdict("yes" if ok else "no", run, fmt(run, unit), detail)

    if kind == "compare":
        left, _ = _numbers(ref, metrics, ref.metric.path)
        left_by = dict(left)
        pairs = []
        for other in rule.other:
            right, _ = _numbers(ref, metrics, other.split("|"))
            pairs += [(b, left_by[b], v) for b, v in right if b in left_by]
        if not pairs:
            raise _Missing(f"no aligned entries between {ref.metric.path} and {rule.other}")
        holds = [(a < b) if rule.op == "<" else (a > b) for _, a, b in pairs]
        failed = [".".join(b) or "value" for (b, _, _), h in zip(pairs, holds, strict=True) if not h]
        text = f"{sum(holds)}/{len(holds)} hold" if len(pairs) > 1 else f"{pairs[0][1]:.4g} {rule.op} {pairs[0][2]:.4g}"
        detail = "holds everywhere" if not failed else f"fails at {failed}"
        # the run's value of a comparison: how many of its conditions hold
        return Verdict("no" if failed else "yes", float(sum(holds)), text, detail)

    if kind == "significant":
        found, path = _raw(ref, metrics)
        alpha = rule.alpha or 0.05
        parts, ps, failed = [], [], []
        for bindings, obj in found:
            name = ".".join(bindings) or "value"
            if not isinstance(obj, Mapping) or "p" not in obj or "mean_diff" not in obj:
                raise _Missing(f"{path}: {name} is not a test result with `p` and `mean_diff`")
            adjusted = "p_holm" in obj
            pv, md = float(obj["p_holm" if adjusted else "p"]), float(obj["mean_diff"])
            ps.append(pv)
            if not (pv < alpha and ((md < 0) if rule.op == "<" else (md > 0))):
                failed.append(name)
            label = "p_holm" if adjusted else "p"
            n = f", n = {obj['n']}" if "n" in obj else ""
            parts.append(f"{name + ': ' if len(found) > 1 else ''}diff {md:+.3g}, {label} = {pv:.2g}{n}")
        detail = f"mean difference {rule.op} 0 and p < {alpha:g}" + (f"; fails at {failed}" if failed else "")
        return Verdict("no" if failed else "yes", max(ps), "; ".join(parts), detail)

    if kind == "difference" or kind == "close_to_metric":
        a, _ = _single(ref, metrics)
        b, _ = _single(ref, metrics, rule.other[0].split("|"))
        diff = a - b
        if kind == "difference":
            ok = abs(diff - target) <= tol
            return Verdict(
                "yes" if ok else "no", diff, fmt(diff, unit), f"difference {diff:.3g} vs {target:g} +/- {tol:g}"
            )
        ok = abs(diff) <= tol
        return Verdict(
            "yes" if ok else "no", diff, f"diff {diff:+.3g}", f"|{a:.4g} - {b:.4g}| = {abs(diff):.3g} vs {tol:g}"
        )

    if kind == "equivalent":
        found, path = _raw(ref, metrics)
        obj = found[0][1]
        if not isinstance(obj, Mapping):
            raise _Missing(f"{path}: expected a TOST result mapping")
        alpha = rule.alpha or 0.05
        if "equivalent" in obj and isinstance(obj["equivalent"], bool):
            ok = obj["equivalent"]
            detail = "TOST: equivalent" if ok else "TOST: not equivalent"
        else:
            ps = _p_values(obj)
            ok = max(ps) < alpha
            detail = f"TOST max p = {max(ps):.3g} vs alpha {alpha:g}"
        p_max = _p_values(obj)[0] if ("p_max" in obj or "p_tost" in obj or "p_lower" in obj) else None
        if p_max is None and "p" in obj:
            p_max = float(obj["p"])
        return Verdict("yes" if ok else "no", p_max, "equivalent" if ok else "not equivalent", detail)

    if kind == "decreasing":
        found, path = _raw(ref, metrics)
        pairs = _ordered_numbers(found[0][1], ref.metric.field)
        (n0, v0), (n1, v1) = pairs[0], pairs[-1]
        ok = v1 < v0
        return Verdict(
            "yes" if ok else "no",
            v1 - v0,
            f"{v0:.3g} (n={n0:g}) -> {v1:.3g} (n={n1:g})",
            "decreases" if ok else "does not decrease",
        )

    if kind == "argmax_equals":
        found, path = _raw(ref, metrics)
        best = {}
        for bindings, obj in found:
            pairs = _ordered_numbers(obj, ref.metric.field)
            best[".".join(bindings) or path] = max(pairs, key=lambda kv: kv[1])[0]
        ok = all(math.isclose(k, target) for k in best.values())
        text = ", ".join(f"{name}: {k:g}" for name, k in best.items())
        return Verdict("yes" if ok else "no", None, text, f"peak K per algorithm vs {target:g}")

    if kind == "recall_within":
        found, path = _raw(ref, metrics)
        run = _recalls(found[0][1], MATRIX_CLASSES)
        want = _recalls(ref.value, MATRIX_CLASSES)
        gaps = [abs(a - b) for a, b in zip(run, want, strict=True)]
        ok = all(g <= tol for g in gaps)  # False where a class is absent (NaN)
        text = "recall " + " / ".join(f"{r:.0f}" for r in run) + " %"
        return Verdict(
            "yes" if ok else "no",
            max(gaps) if not any(math.isnan(g) for g in gaps) else None,
            text,
            "dissertation's recall " + " / ".join(f"{r:.0f}" for r in want) + f" %, tolerance {tol:g}",
        )

    raise ValueError(f"{ref.id}: unknown rule kind {kind!r}")


def evaluate(ref: ReferenceValue, chapter: ChapterMetrics | None) -> Verdict:
    """Apply ``ref``'s rule to its chapter's metrics (``None`` or status "not run": not run yet)."""
    if ref.metric is None:
        return _apply(ref, {})
    if chapter is None or chapter.status == "not run":
        return Verdict("not run", None, "not run", f"results/{ref.metric.chapter}/metrics.json absent")
    if chapter.status != "run":
        return Verdict("missing", None, "unreadable", chapter.error or "unreadable metrics")
    if ref.profiles and chapter.profile not in ref.profiles:
        return Verdict(
            "n/a", None, "-", f"compared on the {'/'.join(ref.profiles)} profile only (this run: {chapter.profile})"
        )
    try:
        return _apply(ref, chapter.metrics)
    except _Skipped as exc:
        return Verdict("n/a", None, "skipped", str(exc))
    except _Missing as exc:
        return Verdict("missing", None, "missing", str(exc))


__all__ = ["AGREEMENTS", "Verdict", "evaluate", "fmt", "resolve"]
