"""The ledger's part of ``reports/index.html``: headline, the at-a-glance figure, known differences, the tables.

Examples
--------
>>> import tempfile, pathlib
>>> from analysis.summary.table import build_rows
>>> from analysis.summary.ledger import build_ledger
>>> led = build_ledger(build_rows(results_dir=pathlib.Path(tempfile.mkdtemp())), [], profile="smoke")
>>> 'id="headline"' in headline_html(led)
True
"""

from __future__ import annotations

import html
from collections.abc import Sequence
from pathlib import Path

from .ledger import Ledger, LedgerRow
from .table import COLUMNS

#: CSS class of each ledger status (colours in the report's stylesheet).
STATUS_CLASS: dict[str, str] = {
    "reproduced": "ok",
    "stale": "stale",
    "known difference": "known",
    "hypothesised difference": "hypo",
    "unexplained": "bad",
    "out of range": "bad",
    "not compared": "na",
    "missing": "bad",
    "not run": "na",
    "calibrated input": "cal",
    "by construction": "cal",
    "info": "na",
}

CSS = """
#headline{font-size:1.15rem;margin:.6rem 0}.ledger-note{font-size:.9rem;color:#333}
#forest img{width:100%;max-width:1180px;border:1px solid #ddd}
.ledger td{font-size:.8rem}.ledger{table-layout:fixed;width:100%}
.ledger td.id,#summary-table td.id{font-family:monospace;font-size:.72rem}#summary-table td.id{white-space:nowrap}
.ledger td,.ledger code{overflow-wrap:anywhere}.ledger ul{margin:0;padding-left:1rem}
#differences-table th:nth-child(1){width:17%}#differences-table th:nth-child(2){width:9%}
#differences-table th:nth-child(3),#differences-table th:nth-child(4),#differences-table th:nth-child(5){width:8%}
#differences-table th:nth-child(6){width:25%}#differences-table th:nth-child(7){width:25%}
#not-counted-table th:nth-child(1){width:22%}#not-counted-table th:nth-child(2){width:10%}
#not-counted-table th:nth-child(3),#not-counted-table th:nth-child(4){width:10%}
td.st{white-space:nowrap}td.st.ok{background:#d9f2d9}td.st.known{background:#fde7c4}td.st.hypo{background:#ecdcf5}
td.st.bad{background:#f8d7d7}td.st.stale{background:#d6e6f7}td.st.cal{background:#e8eef5}td.st.na{background:#eee}
#summary-table td{font-size:.75rem}#summary-table td.rule{color:#444;max-width:22rem}
"""


def _e(x: object) -> str:
    return html.escape(str(x), quote=True)


def headline_html(ledger: Ledger) -> str:
    """The report's first lines: F of N findings reproduced, then what is not and what is not counted."""
    return (
        f'<p id="headline"><strong>{_e(ledger.headline())}</strong></p>'
        f'<p class="ledger-note" id="sub-headline">{_e(ledger.sub_headline())}</p>'
    )


def forest_html(figure_rel: str | None) -> str:
    """The at-a-glance figure (``figure_rel`` relative to ``reports/``), or a note that there is none yet."""
    if figure_rel is None:
        return '<div id="forest"><p>No numeric finding has a value yet.</p></div>'
    return (
        f'<div id="forest"><a href="{_e(figure_rel)}"><img src="{_e(figure_rel)}" alt="Every numeric finding: this run '
        'against the dissertation and the rule\'s tolerance band"></a><p class="small">Each line is one finding: '
        "this run's value minus the dissertation's, in units of the tolerance of the finding's rule "
        "(grey: agreement). Colour: the ledger's status. The values are printed at the right.</p></div>"
    )


def _evidence_html(lr: LedgerRow, notebook_pages: dict[str, str]) -> str:
    if lr.difference is None:
        return "-"
    items = []
    for e in lr.difference.evidence:
        if e.figure is not None:
            what = f'<a href="html/figures/{_e(e.figure)}">figure {_e(e.figure)}</a>'
        elif e.notebook is not None:
            nb = Path(e.notebook.split("#")[0]).stem
            page = notebook_pages.get(nb)
            anchor = e.notebook.split("#")[1] if "#" in e.notebook else ""
            what = (
                f'<a href="html/{_e(page)}{"#" + _e(anchor) if anchor else ""}">notebook {_e(nb)}</a>'
                if page
                else f"notebook {_e(e.notebook)}"
            )
        elif e.metric is not None:
            what = f"metric <code>{_id(e.metric)}</code>"
        elif e.issue is not None:
            what = f"<em>issue {e.issue}: not built yet</em>"
        else:
            what = f"<em>not built yet: {_e(e.todo)}</em>"
        items.append(f"<li>{what}: {_e(e.shows)}</li>")
    return "<ul>" + "".join(items) + "</ul>"


def _id(ident: str) -> str:
    """An identifier that may break only after its dots and underscores (never letter by letter)."""
    return _e(ident).replace(".", ".<wbr>").replace("_", "_<wbr>")


def _st(status: str) -> str:
    return f'<td class="st {STATUS_CLASS.get(status, "na")}">{_e(status)}</td>'


def differences_html(ledger: Ledger, notebook_pages: dict[str, str]) -> str:
    """The findings not reproduced: value, observed range, cause and evidence (links into the report)."""
    rows = ledger.by_status("unexplained", "out of range", "known difference", "hypothesised difference")
    if not rows:
        return "<p>Every finding judged on this profile is reproduced.</p>"
    body = []
    for lr in rows:
        d = lr.difference
        rng = "-" if d is None or d.observed is None else f"{d.observed[0]:g} to {d.observed[1]:g}"
        body.append(
            f'<tr data-id="{_e(lr.row.ref.id)}"><td class="id">{_id(lr.row.ref.id)}</td>{_st(lr.status)}'
            f"<td>{_e(lr.row.ref.display_value())}</td><td>{_e(lr.row.verdict.run_text)}</td>"
            f"<td>{_e(rng)}{' (' + _e('/'.join(d.profiles)) + ')' if d else ''}</td>"
            f"<td>{_e(d.cause) if d else 'no known difference for this profile'}</td>"
            f"<td>{_evidence_html(lr, notebook_pages)}</td></tr>"
        )
    return (
        '<table id="differences-table" class="ledger"><thead><tr><th>finding</th><th>status</th><th>dissertation</th>'
        "<th>this run</th><th>observed range (profiles)</th><th>cause</th><th>evidence</th></tr></thead><tbody>"
        + "".join(body)
        + "</tbody></table>"
    )


def not_counted_html(ledger: Ledger) -> str:
    """Calibrated inputs and values true by construction, with the basis of each."""
    rows = ledger.by_status("calibrated input", "by construction")
    body = "".join(
        f'<tr data-id="{_e(lr.row.ref.id)}"><td class="id">{_id(lr.row.ref.id)}</td>{_st(lr.status)}'
        f"<td>{_e(lr.row.ref.display_value())}</td><td>{_e(lr.row.verdict.run_text)}</td>"
        f"<td>{_e(lr.row.ref.basis)}</td></tr>"
        for lr in rows
    )
    return (
        '<table id="not-counted-table" class="ledger"><thead><tr><th>value</th><th>kind</th><th>dissertation</th>'
        f"<th>this run</th><th>why it is not counted</th></tr></thead><tbody>{body}</tbody></table>"
    )


#: Columns of the full table in the report (the markdown has them all).
HTML_COLUMNS: tuple[str, ...] = ("id", "kind", "quantity", "where", "dissertation", "this run", "status", "rule")


def all_values_html(ledger: Ledger) -> str:
    """Every reference value: kind, quantity, where, dissertation, this run, status and rule."""
    idx = {c: i for i, c in enumerate(COLUMNS)}
    body = []
    for lr in ledger.rows:
        cells = lr.row.cells()
        row_cls = {"yes": "yes", "no": "no", "n/a": "na", "missing": "missing", "not run": "not-run"}[lr.row.agrees]
        body.append(
            f'<tr class="{row_cls}" data-id="{_e(lr.row.ref.id)}"><td class="id">{_e(cells[idx["id"]])}</td>'
            f"<td>{_e(lr.row.ref.kind)}</td><td>{_e(cells[idx['quantity']])}</td><td>{_e(cells[idx['where']])}</td>"
            f"<td>{_e(cells[idx['dissertation']])}</td><td>{_e(cells[idx['this run']])}</td>{_st(lr.status)}"
            f'<td class="rule">{_e(cells[idx["rule"]])}</td></tr>'
        )
    head = "".join(f"<th>{_e(c)}</th>" for c in HTML_COLUMNS)
    return f'<table id="summary-table"><thead><tr>{head}</tr></thead><tbody>\n' + "\n".join(body) + "\n</tbody></table>"


def save_forest(ledger: Ledger, dest: Path, reference_rows: Sequence | None = None, reference_label: str = "") -> bool:
    """Draw the at-a-glance figure into ``dest`` (PNG); False when there is nothing to draw."""
    import matplotlib.pyplot as plt

    from .forest import forest_figure, reference_values

    ref = reference_values(reference_rows) if reference_rows else None
    fig = forest_figure(ledger, ref, reference_label=reference_label)
    if fig is None:
        return False
    dest.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(dest, dpi=110, metadata={"Software": None})
    plt.close(fig)
    return True
