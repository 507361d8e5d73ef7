"""The reviewer's report: the dissertation's values beside this run's, and the offline HTML report.

- :mod:`analysis.reference.metrics`: reading ``results/<chapter>/metrics.json`` by path.
- :mod:`analysis.reference.rules`: the agreement rule of each value.
- :mod:`analysis.summary.table`: the summary table (``reports/summary.md``).
- :mod:`analysis.summary.ledger`: the reproduction ledger (each row's status; what makes ``check`` fail).
- :mod:`analysis.summary.forest`: the report's first figure, every numeric finding against its band.
- :mod:`analysis.summary.html`: ``reports/index.html`` and the rendered notebooks.
- :mod:`analysis.summary.compare`: the values that differ between two runs (determinism).

Command line: ``python -m analysis.summary build | check | table | diff`` (see ``__main__``).
"""

from __future__ import annotations

from .table import build_rows, counts, to_markdown

__all__ = ["build_rows", "counts", "to_markdown"]
