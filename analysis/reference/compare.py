"""A chapter's comparison with the dissertation, as a table, from the chapter's own metrics.

The one helper the chapter notebooks use to show "the dissertation said X, this
run gives Y": every reference value of the chapter (``analysis/reference/
dissertation_values.yaml``, read through :func:`analysis.reference.load_reference_values`)
is evaluated with its agreement rule (:mod:`analysis.reference.rules`) against the
metrics the chapter has just computed. No dissertation value is typed anywhere else.

Examples
--------
>>> table = comparison_table("ch5", {"r_ratio": {"hac": {"2": 1.0, "3": 2.0, "4": 1.5}}}, profile="default")
>>> row = table.set_index("id").loc["ch5.r_ratio_peak_k"]
>>> (row["dissertation"], row["this run"], row["agrees"])
('3 clusters', 'hac: 3', 'yes')
>>> list(table.columns)
['id', 'kind', 'quantity', 'where', 'dissertation', 'this run', 'agrees', 'rule']
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import pandas as pd

from .metrics import ChapterMetrics
from .rules import evaluate
from .values import ReferenceValue, load_reference_values

__all__ = ["COLUMNS", "comparison_table"]

#: The table's columns.
COLUMNS: tuple[str, ...] = ("id", "kind", "quantity", "where", "dissertation", "this run", "agrees", "rule")


def comparison_table(
    results_key: str,
    metrics: Mapping[str, Any],
    *,
    profile: str | None = None,
    data_source: str | None = None,
    values: Sequence[ReferenceValue] | None = None,
) -> pd.DataFrame:
    """The dissertation's values of one chapter beside this run's, with the rule and its verdict.

    Parameters
    ----------
    results_key
        The chapter's results key (``ch3`` .. ``ch7``; :data:`analysis.chapters.CHAPTERS`).
    metrics
        The chapter's metrics, as its ``Result.metrics()`` returns them (the ``metrics``
        mapping of ``results/<key>/metrics.json``).
    profile, data_source
        The run's profile and data source: values compared on some profiles only are
        ``n/a`` on the others (as in the summary table).
    values
        Reference values (default: all of :func:`load_reference_values`).

    Returns
    -------
    pandas.DataFrame
        One row per reference value whose metric lives in ``results_key``, in the values
        file's order, with the columns of :data:`COLUMNS`; ``kind`` says whether the value is a
        finding (counted as reproduced or not), a calibrated input or true by construction (never
        counted) or for information; ``agrees`` is one of ``yes``, ``no``, ``n/a``, ``missing``.
    """
    values = list(values) if values is not None else load_reference_values()
    run = ChapterMetrics(results_key, "run", data_source, profile, dict(metrics))
    rows = []
    for v in values:
        if v.metric is None or v.metric.chapter != results_key:
            continue
        verdict = evaluate(v, run)
        rows.append(
            {
                "id": v.id,
                "kind": v.kind,
                "quantity": v.quantity,
                "where": v.where.label(),
                "dissertation": v.display_value(),
                "this run": verdict.run_text,
                "agrees": verdict.agrees,
                "rule": f"{v.rule.kind}: {v.rule.why}" + (f" [{verdict.detail}]" if verdict.detail else ""),
            }
        )
    return pd.DataFrame(rows, columns=list(COLUMNS))
