"""The dissertation's reported values, the rules that judge this run against them, and the chapter comparison.

- :mod:`analysis.reference.values`: ``dissertation_values.yaml`` loaded and validated
  (every reported value typed in exactly once, with section, table or figure, quote and rule).
- :mod:`analysis.reference.metrics`: reading a chapter's ``results/<key>/metrics.json`` by path.
- :mod:`analysis.reference.rules`: the agreement rule of each value.
- :mod:`analysis.reference.compare`: :func:`comparison_table`, a chapter's values beside its metrics
  (what the chapter notebooks show).
"""

from __future__ import annotations

from .compare import COLUMNS, comparison_table
from .values import (
    REDUCERS,
    RULE_KINDS,
    VALUES_FILE,
    MetricSpec,
    ReferenceValue,
    ReferenceValuesError,
    Rule,
    Where,
    by_id,
    load_reference_values,
    normalise_text,
)

__all__ = [
    "COLUMNS",
    "REDUCERS",
    "RULE_KINDS",
    "VALUES_FILE",
    "MetricSpec",
    "ReferenceValue",
    "ReferenceValuesError",
    "Rule",
    "Where",
    "by_id",
    "comparison_table",
    "load_reference_values",
    "normalise_text",
]
