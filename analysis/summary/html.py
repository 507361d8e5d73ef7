"""The offline HTML report: ``reports/index.html`` and ``reports/html/``.

Every executed notebook in ``reports/`` is rendered with nbconvert (its images
are embedded; the MathJax and require.js script tags that point to a CDN are
removed, so that nothing is fetched from the network), and an index page links
them with the summary table, a gallery of every figure (copied to
``reports/html/figures/``; the page's stylesheet is ``reports/html/report.css``), the profile and
parameters each chapter ran with,
the data sources, the software versions, the git revision and the run time of
each notebook stage (from papermill's metadata in the executed notebook).

Examples
--------
>>> import tempfile, pathlib
>>> root = pathlib.Path(tempfile.mkdtemp())
>>> nb = new_demo_notebook()
>>> info = render_notebook(nb, root / "demo.html", name="demo")
>>> (info.title, "cdnjs" in (root / "demo.html").read_text())
('Demo', False)
"""

from __future__ import annotations

import datetime as _dt
import html
import importlib.metadata
import json
import platform
import re
import shutil
import tempfile
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import nbformat
import yaml

from ..atomic import write_text_atomic
from ..paths import PROJECT_ROOT
from .ledger import Ledger, build_ledger
from .ledger_html import CSS as LEDGER_CSS
from .ledger_html import (
    all_values_html,
    differences_html,
    forest_html,
    headline_html,
    not_counted_html,
    save_forest,
)
from .table import Row, counts

#: Script and stylesheet tags that would load something from the network (removed from rendered notebooks).
_REMOTE_TAG = re.compile(
    r"<script[^>]*\ssrc=\"(?:https?:)?//[^\"]*\"[^>]*>\s*</script>|<script[^>]*\ssrc=\"\"[^>]*>\s*</script>"
    r"|<link[^>]*\shref=\"(?:https?:)?//[^\"]*\"[^>]*>",
    re.I,
)


#: Inline scripts that import from a CDN (nbconvert's Mermaid loader): removed, the report stays offline.
_REMOTE_SCRIPT = re.compile(r"<script\b[^>]*>(?:(?!</script>).)*?https?://cdn(?:(?!</script>).)*</script>", re.I | re.S)


@dataclass(frozen=True)
class NotebookInfo:
    """An executed notebook and where its HTML rendering is."""

    name: str
    title: str
    html: str
    stage: str | None
    duration_s: float | None
    start: str | None
    end: str | None
    profile: str | None
    status: str


def new_demo_notebook() -> nbformat.NotebookNode:
    """A tiny executed-looking notebook with a PNG output (for doctests and tests)."""
    import base64

    png = base64.b64encode(_tiny_png()).decode()
    nb = nbformat.v4.new_notebook()
    nb.cells = [
        nbformat.v4.new_markdown_cell("# Demo\nA demo notebook."),
        nbformat.v4.new_code_cell("profile = 'smoke'", metadata={"tags": ["injected-parameters"]}),
        nbformat.v4.new_code_cell(
            "plot()",
            outputs=[nbformat.v4.new_output("display_data", data={"image/png": png, "text/plain": "<Figure>"})],
        ),
    ]
    nb.metadata["papermill"] = {
        "duration": 1.5,
        "start_time": "2026-01-01T00:00:00",
        "end_time": "2026-01-01T00:00:01.5",
        "parameters": {"profile": "smoke"},
        "exception": None,
    }
    return nb


def _tiny_png() -> bytes:
    import struct
    import zlib

    def chunk(kind: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)

    raw = b"".join(b"\x00" + b"\x00\x72\xb2" * 4 for _ in range(4))
    return (
        b"\x89PNG\r\n\x1a\n"
        + chunk(b"IHDR", struct.pack(">IIBBBBB", 4, 4, 8, 2, 0, 0, 0))
        + chunk(b"IDAT", zlib.compress(raw))
        + chunk(b"IEND", b"")
    )


def _title(nb: nbformat.NotebookNode, fallback: str) -> str:
    for c in nb.cells:
        if c.cell_type == "markdown":
            m = re.search(r"^#\s+(.+)$", c.source, flags=re.M)
            if m:
                return m.group(1).strip()
    return fallback


def render_notebook(
    nb: nbformat.NotebookNode | Path, out: Path, *, name: str, stage: str | None = None, hide_code: bool = False
) -> NotebookInfo:
    """Render one executed notebook to a self-contained HTML file.

    Parameters
    ----------
    nb
        The notebook or its path.
    out
        The HTML file written (atomically).
    name
        Short name (the notebook's stem).
    stage
        The DVC stage that ran it.
    hide_code
        Leave the code cells' input out.

    Returns
    -------
    NotebookInfo
    """
    from nbconvert import HTMLExporter

    if not isinstance(nb, nbformat.NotebookNode):
        nb = nbformat.read(nb, as_version=4)
    exporter = HTMLExporter(
        template_name="lab", mathjax_url="", require_js_url="", embed_images=True, exclude_input=hide_code
    )
    body, _ = exporter.from_notebook_node(nb)
    body = _REMOTE_SCRIPT.sub("", _REMOTE_TAG.sub("", body))
    write_text_atomic(out, body)
    pm = nb.metadata.get("papermill", {})
    params = pm.get("parameters") or {}
    errors = any(
        o.get("output_type") == "error" for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", [])
    )
    status = "failed" if (pm.get("exception") or errors) else "ok"
    return NotebookInfo(
        name,
        _title(nb, name),
        out.name,
        stage,
        pm.get("duration"),
        pm.get("start_time"),
        pm.get("end_time"),
        params.get("profile"),
        status,
    )


def notebook_stages(dvc_file: Path = PROJECT_ROOT / "dvc.yaml") -> dict[str, str]:
    """Executed-notebook name -> DVC stage that writes it (from each stage's papermill command)."""
    try:
        spec = yaml.safe_load(dvc_file.read_text())
    except (OSError, yaml.YAMLError):
        return {}
    out = {}
    for name, stage in (spec or {}).get("stages", {}).items():
        cmd = stage.get("cmd", "") if isinstance(stage, dict) else ""
        cmd = " ".join(cmd) if isinstance(cmd, list) else str(cmd)
        m = re.search(r"papermill\s+notebooks/(\S+)\.ipynb", cmd)
        if m:
            out[m.group(1)] = name
    return out


def software_versions(packages: Sequence[str]) -> dict[str, str]:
    """Python, the platform and the installed version of each package (``not installed`` when absent)."""
    out = {"python": platform.python_version(), "platform": platform.platform()}
    for p in packages:
        try:
            out[p] = importlib.metadata.version(p)
        except importlib.metadata.PackageNotFoundError:
            out[p] = "not installed"
    return out


def _e(x: Any) -> str:
    return html.escape(str(x), quote=True)


_CSS = """
body{font-family:system-ui,-apple-system,'Segoe UI',sans-serif;margin:2rem auto;max-width:1200px;padding:0 1rem;color:#222}
h1{font-size:1.6rem}h2{font-size:1.25rem;margin-top:2rem;border-bottom:1px solid #ccc}
table{border-collapse:collapse;font-size:.85rem;width:100%}th,td{border:1px solid #ccc;padding:.25rem .4rem;vertical-align:top}
th{background:#f0f0f0;text-align:left}tr.yes td.agree{background:#d9f2d9}tr.no td.agree{background:#f8d7d7}
tr.missing td.agree{background:#fbe3b5}tr.not-run td.agree,tr.na td.agree{background:#eee}
.gallery{display:flex;flex-wrap:wrap;gap:1rem}.gallery figure{margin:0;width:__W__px}
.gallery img{width:100%;border:1px solid #ddd}figcaption{font-size:.8rem}pre{background:#f7f7f7;padding:.5rem;overflow:auto}
.small{font-size:.8rem;color:#555}
"""


def _chapter_counts_html(rows: Sequence[Row]) -> str:
    chapters: dict[int, list[Row]] = {}
    for r in rows:
        chapters.setdefault(r.ref.chapter, []).append(r)
    head = (
        "<tr><th>chapter</th><th>values</th><th>agree</th><th>differ</th><th>not compared</th><th>missing</th>"
        "<th>not run</th><th>data source</th><th>profile</th></tr>"
    )
    body = []
    for ch, rs in sorted(chapters.items()):
        c = counts(rs)
        src = ", ".join(sorted({r.data_source for r in rs if r.data_source != "-"})) or "-"
        prof = ", ".join(sorted({r.profile for r in rs if r.profile != "-"})) or "-"
        body.append(
            f"<tr><td>{ch}</td><td>{c['n_values']}</td><td>{c['n_agree']}</td><td>{c['n_disagree']}</td>"
            f"<td>{c['n_not_applicable']}</td><td>{c['n_missing']}</td><td>{c['n_not_run']}</td>"
            f"<td>{_e(src)}</td><td>{_e(prof)}</td></tr>"
        )
    return f'<table id="chapter-table"><thead>{head}</thead><tbody>{"".join(body)}</tbody></table>'


def copy_figures(figures_dir: Path, dest: Path) -> list[tuple[str, str]]:
    """Copy every PNG under ``figures_dir`` to ``dest`` (same sub-folders); returns (chapter, relative path)."""
    out = []
    if figures_dir.is_dir():
        for png in sorted(figures_dir.rglob("*.png")):
            rel = png.relative_to(figures_dir)
            if any(part.startswith(".") for part in rel.parts):
                continue
            target = dest / rel
            target.parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(png, target)
            out.append((rel.parts[0] if len(rel.parts) > 1 else "", rel.as_posix()))
    return out


def _provenance(results_dir: Path) -> dict[str, dict]:
    out = {}
    if results_dir.is_dir():
        for p in sorted(results_dir.glob("*/provenance.json")):
            try:
                out[p.parent.name] = json.loads(p.read_text())
            except (OSError, ValueError):
                out[p.parent.name] = {"error": f"unreadable {p.name}"}
    return out


def build_report(
    rows: Sequence[Row],
    *,
    reports_dir: Path,
    figures_dir: Path,
    results_dir: Path,
    profile: str,
    packages: Sequence[str],
    git_revision: str | None,
    ledger: Ledger | None = None,
    reference_rows: Sequence[Row] | None = None,
    reference_label: str = "",
    hide_code: bool = False,
    thumb_width_px: int = 360,
    nondeterministic: Mapping[str, str] | None = None,
    dvc_file: Path = PROJECT_ROOT / "dvc.yaml",
) -> Path:
    """Write ``reports/index.html`` and ``reports/html/`` (rebuilt whole, then swapped in).

    Parameters
    ----------
    rows
        The summary table (:func:`analysis.summary.table.build_rows`).
    reports_dir, figures_dir, results_dir
        Where the executed notebooks, figures and metrics are (and the report goes).
    profile
        The active profile.
    packages
        Packages whose versions are listed.
    git_revision
        The commit the report was built from.
    ledger
        The reproduction ledger of ``rows`` (:func:`analysis.summary.ledger.build_ledger`; default: with
        no known differences).
    reference_rows, reference_label
        A reference run's summary rows, drawn beside this run in the first figure, and its name.
    hide_code
        Render the notebooks without their code.
    thumb_width_px
        Width of a figure in the gallery.
    nondeterministic
        Metrics that differ between runs with the same parameters -> why (listed in the report).

    Returns
    -------
    Path
        The index page.
    """
    ledger = ledger if ledger is not None else build_ledger(rows, [], profile=profile)
    reports_dir.mkdir(parents=True, exist_ok=True)
    stages = notebook_stages(dvc_file)
    tmp = Path(tempfile.mkdtemp(prefix=".html.", dir=reports_dir))
    tmp.chmod(0o755)  # mkdtemp makes it private; the report is for everyone
    try:
        notebooks = [
            render_notebook(p, tmp / f"{p.stem}.html", name=p.stem, stage=stages.get(p.stem), hide_code=hide_code)
            for p in sorted(reports_dir.glob("*.ipynb"))
            if not p.name.startswith(".")
        ]
        figures = copy_figures(figures_dir, tmp / "figures")
        (tmp / "report.css").write_text(_CSS.replace("__W__", str(int(thumb_width_px))) + LEDGER_CSS, encoding="utf-8")
        has_forest = save_forest(ledger, tmp / "forest.png", reference_rows, reference_label)
        final = reports_dir / "html"
        if final.exists():
            shutil.rmtree(final)
        tmp.rename(final)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise

    prov = _provenance(results_dir)
    c = counts(rows)
    labels = [r.data_source for r in rows if r.data_source != "-"] + [p.get("data_source") or "" for p in prov.values()]
    sources = sorted({part.strip() for label in labels for part in re.split(r" \+ |; ", label) if part.strip()})
    nb_rows = "".join(
        f'<tr><td><a href="html/{_e(n.html)}">{_e(n.title)}</a></td><td>{_e(n.name)}.ipynb</td><td>{_e(n.stage or "-")}</td>'
        f"<td>{_e(n.profile or '-')}</td><td>{'-' if n.duration_s is None else f'{n.duration_s:.1f}'}</td>"
        f"<td>{_e(n.start or '-')}</td><td>{_e(n.status)}</td></tr>"
        for n in notebooks
    )
    total = sum(n.duration_s or 0.0 for n in notebooks)
    by_chapter: dict[str, list[str]] = {}
    for chapter, rel in figures:
        by_chapter.setdefault(chapter or "other", []).append(rel)
    gallery = (
        "".join(
            f'<h3>{_e(ch)}</h3><div class="gallery">'
            + "".join(
                f'<figure><a href="html/figures/{_e(rel)}"><img src="html/figures/{_e(rel)}" alt="{_e(rel)}"></a>'
                f"<figcaption>{_e(rel)}</figcaption></figure>"
                for rel in rels
            )
            + "</div>"
            for ch, rels in by_chapter.items()
        )
        or "<p>No figures yet.</p>"
    )
    params_html = (
        "".join(
            f"<details><summary>{_e(ch)}: profile {_e(p.get('profile', '-'))}, data source {_e(p.get('data_source', '-'))}, "
            f"written {_e(p.get('written_utc', '-'))}, git {_e(p.get('git_revision', '-'))}</summary>"
            f"<pre>{_e(json.dumps(p.get('parameters', {}), indent=2, sort_keys=True))}</pre></details>"
            for ch, p in prov.items()
        )
        or "<p>No chapter has written provenance yet.</p>"
    )
    profiles_seen = sorted({p.get("profile") for p in prov.values() if p.get("profile")})
    mixed = (
        f"<p><strong>Warning:</strong> chapters ran on different profiles: {_e(', '.join(profiles_seen))}.</p>"
        if len(profiles_seen) > 1
        else ""
    )
    nd_rows = "".join(
        f"<tr><td><code>{_e(k)}</code></td><td>{_e(v)}</td></tr>" for k, v in (nondeterministic or {}).items()
    )
    determinism = (
        f'<table id="nondeterministic-table"><thead><tr><th>metrics (chapter.key)</th><th>why they differ '
        f"between runs</th></tr></thead><tbody>{nd_rows}</tbody></table>"
        if nd_rows
        else "<p>No metric is listed as nondeterministic.</p>"
    )
    versions = software_versions(packages)
    ver_html = "".join(f"<tr><td>{_e(k)}</td><td>{_e(v)}</td></tr>" for k, v in versions.items())
    built = _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds")
    page = f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>Study report: dissertation vs this run</title>
<meta name="viewport" content="width=device-width, initial-scale=1">
<link rel="stylesheet" href="html/report.css"></head>
<body>
<h1>Powered lower-limb prosthesis control: the reproducible study</h1>
<p class="small">Profile <strong id="profile">{_e(profile)}</strong> &middot; data source: <span id="data-source">{_e("; ".join(sources) or "none yet")}</span>
&middot; git revision <code id="git-revision">{_e(git_revision or "unknown")}</code> &middot; built {_e(built)} UTC</p>
{mixed}
<h2 id="summary">Which findings this run reproduces</h2>
{headline_html(ledger)}
{forest_html("html/forest.png" if has_forest else None)}
<h3 id="differences">Findings not reproduced: cause and evidence</h3>
<p class="small">A known difference is a checked claim (<code>analysis/reference/known_differences.yaml</code>): the
profiles it applies to, the range its value was observed in, its cause and the evidence in this package that shows
it. <code>python -m analysis.summary check</code> fails when a finding differs without one, when a value leaves its
range or agrees again, and when the evidence is missing.</p>
{differences_html(ledger, {n.name: n.html for n in notebooks})}
<h3 id="not-counted">Calibrated inputs and values true by construction (not counted)</h3>
{not_counted_html(ledger)}
<h3 id="all-values">All reported values</h3>
<p>{c["n_values"]} reported values: {c["n_agree"]} agree, {c["n_disagree"]} differ, {c["n_not_applicable"]} not compared,
{c["n_missing"]} missing, {c["n_not_run"]} not run. The dissertation's values, the kind and the rule of each are in
<code>analysis/reference/dissertation_values.yaml</code>; this run's values are read from <code>results/*/metrics.json</code>
(also as <code>reports/summary.md</code>).</p>
{_chapter_counts_html(rows)}
<p></p>
{all_values_html(ledger)}
<h2 id="notebooks">Chapter notebooks and run times</h2>
<table id="notebook-table"><thead><tr><th>notebook</th><th>file</th><th>stage</th><th>profile</th><th>run time (s)</th>
<th>started</th><th>status</th></tr></thead><tbody>{nb_rows}</tbody></table>
<p class="small">Total notebook run time {total:.1f} s (papermill's metadata; script stages such as generate and ingest are not timed here).</p>
<h2 id="gallery">Figure gallery</h2>
{gallery}
<h2 id="parameters">Parameters and profile of each chapter</h2>
{params_html}
<h2 id="determinism">Determinism</h2>
<p>Every stochastic step is seeded from <code>params.yaml</code>: two runs with the same parameters give the same
metrics (<code>dvc metrics diff</code>, or <code>python -m analysis.summary diff --known A/results B/results</code>),
except these, which measure time on this machine:</p>
{determinism}
<h2 id="software">Software</h2>
<table id="software-table"><tbody>{ver_html}</tbody></table>
</body></html>
"""
    return write_text_atomic(reports_dir / "index.html", page)
