"""The ledger as markdown (``reports/summary.md``): headline, known differences with cause and evidence, then the rest.

Examples
--------
>>> import tempfile, pathlib
>>> from analysis.summary.table import build_rows
>>> from analysis.summary.ledger import build_ledger
>>> led = build_ledger(build_rows(results_dir=pathlib.Path(tempfile.mkdtemp())), [], profile="smoke")
>>> "## Calibrated inputs" in ledger_markdown(led)
True
"""

from __future__ import annotations

from .ledger import Ledger, LedgerRow


def _cell(text: object) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def evidence_text(lr: LedgerRow) -> str:
    """The evidence of a row's known difference, one ``label: what it shows`` per item."""
    if lr.difference is None:
        return "-"
    return "; ".join(f"{e.label()}: {e.shows}" for e in lr.difference.evidence)


def _table(rows: list[LedgerRow], cols: list[str], cells) -> list[str]:
    if not rows:
        return ["None.", ""]
    lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    lines += ["| " + " | ".join(_cell(c) for c in cells(lr)) + " |" for lr in rows]
    return [*lines, ""]


def ledger_markdown(ledger: Ledger) -> str:
    """Sections: reproduced, not reproduced (with causes), calibrated inputs, by construction."""
    out = ["## Reproduced findings", ""]
    out += _table(
        ledger.by_status("reproduced", "stale"),
        ["id", "quantity", "dissertation", "this run", "rule"],
        lambda lr: [
            lr.row.ref.id,
            lr.row.ref.quantity,
            lr.row.ref.display_value(),
            lr.row.verdict.run_text,
            lr.row.verdict.detail,
        ],
    )
    out += ["## Findings not reproduced", ""]
    out += _table(
        ledger.by_status("known difference", "hypothesised difference", "unexplained", "out of range"),
        ["id", "status", "dissertation", "this run", "observed range", "cause", "evidence"],
        lambda lr: [
            lr.row.ref.id,
            lr.status,
            lr.row.ref.display_value(),
            lr.row.verdict.run_text,
            "-"
            if lr.difference is None or lr.difference.observed is None
            else f"{lr.difference.observed[0]:g} to {lr.difference.observed[1]:g} ({'/'.join(lr.difference.profiles)})",
            lr.difference.cause if lr.difference else "no known difference for this profile",
            evidence_text(lr),
        ],
    )
    out += ["## Calibrated inputs (properties of the data the cohort was built to match; not counted)", ""]
    out += _table(
        ledger.by_status("calibrated input"),
        ["id", "dissertation", "this run", "within the rule?", "basis"],
        lambda lr: [
            lr.row.ref.id,
            lr.row.ref.display_value(),
            lr.row.verdict.run_text,
            lr.row.agrees,
            lr.row.ref.basis,
        ],
    )
    out += ["## True by construction (shown, not counted)", ""]
    out += _table(
        ledger.by_status("by construction"),
        ["id", "dissertation", "this run", "basis"],
        lambda lr: [lr.row.ref.id, lr.row.ref.display_value(), lr.row.verdict.run_text, lr.row.ref.basis],
    )
    return "\n".join(out)
