"""The offline HTML report, checked in a real headless browser (Debian's chromium)."""

from __future__ import annotations

import json
import re
import shutil
import subprocess
from pathlib import Path

import nbformat
import pytest

from analysis.reference import load_reference_values
from analysis.reference.differences import KnownDifference
from analysis.summary import __main__ as cli
from analysis.summary.html import _tiny_png, build_report, new_demo_notebook, notebook_stages, render_notebook
from analysis.summary.ledger import build_ledger
from analysis.summary.table import build_rows
from tests.summary.fake_results import chapter_metrics, write_results

CHROMIUM = next((p for p in map(shutil.which, ("chromium", "chromium-browser", "google-chrome")) if p), None)
KNOWN = KnownDifference(
    id="ch4.pcc_champ_ankle",
    profiles=["smoke"],
    observed=(0.85, 0.95),
    cause="a documented cause of the difference, " + "as long as the longest of the shipped causes " * 6,
    evidence=[
        {"figure": "ch6/timeline.png", "shows": "the figure that shows the cause"},
        {"metric": "ch3:diagnostics.transition_detection_by_piece", "shows": "a long metric path " * 5},
        {"metric": "ch4:sensor_tost_by_joint.flat.ankle_and_something_longer", "shows": "another one"},
    ],
)
REMOTE = re.compile(r"<(?:script|img|link|iframe)\b[^>]*\s(?:src|href)=\"(?:https?:)?//", re.I)


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    """A small report: fake metrics of every chapter, two executed notebooks, three figures."""
    root = tmp_path_factory.mktemp("report")
    metrics = chapter_metrics()
    # a disagreeing finding with the longest identifier, shown in the table of findings not reproduced
    metrics["ch3"]["missed_transitions"]["cnn"]["MAP4"]["comfortable"] = 5
    results = write_results(root / "results", metrics)
    reports = root / "reports"
    reports.mkdir()
    nbformat.write(new_demo_notebook(), reports / "05_unsupervised_modes.ipynb")
    nb = new_demo_notebook()
    nb.cells[0].source = "# Second\ntext"
    nbformat.write(nb, reports / "06_vision.ipynb")
    nbformat.write(new_demo_notebook(), reports / ".06_vision.tmp.ipynb")  # a half-run notebook: never shown
    for rel in ("ch5/k_criteria.png", "ch5/dendrogram.png", "ch6/timeline.png"):
        (root / "figures" / rel).parent.mkdir(parents=True, exist_ok=True)
        (root / "figures" / rel).write_bytes(_tiny_png())
    rows = build_rows(results_dir=results)
    index = build_report(
        rows,
        reports_dir=reports,
        figures_dir=root / "figures",
        results_dir=results,
        profile="smoke",
        packages=["numpy", "no-such-package-xyz"],
        git_revision="abc123",
        ledger=build_ledger(rows, [KNOWN], profile="smoke"),
    )
    return index, rows


def test_index_has_every_section_and_one_row_per_value(report):
    index, rows = report
    page = index.read_text()
    assert len(re.findall(r"<tr class=\"[\w-]+\" data-id=", page)) == len(load_reference_values()) == len(rows)
    for anchor in ("summary", "notebooks", "gallery", "parameters", "determinism", "software"):
        assert f'id="{anchor}"' in page
    assert 'id="git-revision">abc123<' in page and 'id="profile">smoke<' in page
    assert "synthetic cohort" in page and "a documented cause of the difference" in page
    assert 'href="html/figures/ch6/timeline.png">figure ch6/timeline.png</a>' in page
    assert 'id="headline"' in page and "findings reproduced on the smoke profile" in page
    assert 'src="html/forest.png"' in page and (index.parent / "html" / "forest.png").is_file()
    assert "not installed" in page and "numpy" in page
    assert 'href="html/05_unsupervised_modes.html"' in page and ".06_vision.tmp" not in page
    assert ">1.5<" in page  # the run time from papermill's metadata
    assert not REMOTE.search(page)
    assert 'href="html/report.css"' in page and (index.parent / "html" / "report.css").is_file()


def test_rendered_notebooks_and_figures_are_local(report):
    index, _ = report
    html_dir = index.parent / "html"
    assert sorted(p.name for p in html_dir.glob("*.html")) == ["05_unsupervised_modes.html", "06_vision.html"]
    assert sorted(p.relative_to(html_dir).as_posix() for p in html_dir.rglob("*.png")) == [
        "figures/ch5/dendrogram.png",
        "figures/ch5/k_criteria.png",
        "figures/ch6/timeline.png",
        "forest.png",
    ]
    for page in html_dir.glob("*.html"):
        text = page.read_text()
        assert not REMOTE.search(text) and "cdnjs" not in text
        assert "data:image/png;base64," in text


def test_rebuilding_replaces_the_html_folder(tmp_path):
    reports = tmp_path / "reports"
    (reports / "html").mkdir(parents=True)
    (reports / "html" / "stale.html").write_text("old")
    build_report(
        [],
        reports_dir=reports,
        figures_dir=tmp_path / "figures",
        results_dir=tmp_path / "results",
        profile="smoke",
        packages=[],
        git_revision=None,
    )
    assert not (reports / "html" / "stale.html").exists() and (reports / "index.html").is_file()
    assert not [p for p in reports.iterdir() if p.name.startswith(".")]


def test_notebook_status_and_stage_names(tmp_path):
    nb = new_demo_notebook()
    nb.cells[2].outputs.append(nbformat.v4.new_output("error", ename="E", evalue="x", traceback=[]))
    info = render_notebook(nb, tmp_path / "x.html", name="x", stage="vision", hide_code=True)
    assert info.status == "failed" and info.stage == "vision" and info.duration_s == 1.5
    assert "plot()" not in (tmp_path / "x.html").read_text()
    stages = notebook_stages()
    assert stages.get("00_methods_statistics") == "methods" and stages.get("01_data") == "data"


def test_build_command_writes_the_report_and_metrics(tmp_path, monkeypatch):
    from analysis import paths

    results = write_results(tmp_path / "results")
    for name, value in {
        "RESULTS_DIR": results,
        "REPORTS_DIR": tmp_path / "reports",
        "FIGURES_DIR": tmp_path / "figures",
    }.items():
        monkeypatch.setattr(paths, name, value)
    assert cli.main(["build", "--profile", "smoke"]) == 0
    summary = (tmp_path / "reports" / "summary.md").read_text()
    assert summary.startswith("# Dissertation vs this run") and "| ch5.chosen_k |" in summary
    m = json.loads((results / "summary" / "metrics.json").read_text())
    assert m["profile"] == "smoke" and m["data_source"] == "synthetic cohort" and m["metrics"]["n_values"] > 50
    assert (tmp_path / "reports" / "index.html").is_file()


def _chromium(tmp_path: Path) -> list[str]:
    """Headless chromium with the network off and its own profile folder under ``tmp_path``."""
    return [
        CHROMIUM,
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--allow-file-access-from-files",
        "--host-resolver-rules=MAP * ~NOTFOUND",
        "--virtual-time-budget=15000",
        f"--user-data-dir={tmp_path / 'profile'}",
    ]


def _browser_check(page: Path, tmp_path: Path) -> dict:
    """Load ``page`` in headless chromium (network off) and report its images and summary rows."""
    tmp_path.mkdir(parents=True, exist_ok=True)
    harness = tmp_path / "harness.html"
    harness.write_text(f"""<!DOCTYPE html><html><body>
<iframe id="f" src="{page.as_uri()}" style="width:1200px;height:900px"></iframe>
<script>
const f = document.getElementById('f');
f.onload = () => {{
  const d = f.contentDocument, imgs = Array.from(d.images);
  const done = () => {{
    if (imgs.some(i => !i.complete)) {{ setTimeout(done, 50); return; }}
    const out = {{title: d.title, n_images: imgs.length,
      broken: imgs.filter(i => !(i.naturalWidth > 0)).map(i => i.getAttribute('src').slice(0, 80)),
      rows: d.querySelectorAll('#summary-table tbody tr').length,
      styled: d.styleSheets.length > 0 && getComputedStyle(d.querySelector('h1')).fontSize === '25.6px',
      remote: Array.from(d.querySelectorAll('script[src],link[href],img[src]')).map(e => e.src || e.href)
                .filter(u => /^https?:/.test(u))}};
    const pre = document.createElement('pre'); pre.id = 'result'; pre.textContent = JSON.stringify(out);
    document.body.appendChild(pre);
  }};
  done();
}};
</script></body></html>""")
    proc = subprocess.run(
        [*_chromium(tmp_path), "--dump-dom", harness.as_uri()], capture_output=True, text=True, timeout=60
    )
    m = re.search(r'<pre id="result">(.*?)</pre>', proc.stdout, flags=re.S)
    assert m, f"the page did not finish loading:\n{proc.stderr[-2000:]}"
    import html

    return json.loads(html.unescape(m.group(1)))


@pytest.mark.skipif(CHROMIUM is None, reason="chromium not installed (apt-get install chromium; .ci/run does it)")
def test_the_report_opens_offline_in_a_real_browser(report, tmp_path):
    index, rows = report
    got = _browser_check(index, tmp_path)
    assert got["title"].startswith("Study report")
    assert got["rows"] == len(load_reference_values())
    assert got["n_images"] == 4 and got["broken"] == [] and got["remote"] == []  # the forest plot and 3 figures
    assert got["styled"], "the local stylesheet html/report.css applies"
    nb_page = _browser_check(index.parent / "html" / "05_unsupervised_modes.html", tmp_path / "nb")
    assert nb_page["n_images"] >= 1 and nb_page["broken"] == [] and nb_page["remote"] == []


@pytest.mark.skipif(CHROMIUM is None, reason="chromium not installed (apt-get install chromium; .ci/run does it)")
def test_the_browser_check_sees_a_missing_image(report, tmp_path):
    index, _ = report
    copy = tmp_path / "copy"
    shutil.copytree(index.parent, copy)
    (copy / "html" / "figures" / "ch6" / "timeline.png").unlink()
    got = _browser_check(copy / "index.html", tmp_path)
    assert got["broken"] == ["html/figures/ch6/timeline.png"]


def _layout_at(page: Path, tmp_path: Path, width_px: int) -> dict:
    """Lay ``page`` out in headless chromium at ``width_px`` and measure what a reader would see."""
    tmp_path.mkdir(parents=True, exist_ok=True)
    harness = tmp_path / "layout.html"
    harness.write_text(f"""<!DOCTYPE html><html><body style="margin:0">
<iframe id="f" src="{page.as_uri()}" style="width:{width_px}px;height:1200px;border:0"></iframe>
<script>
const f = document.getElementById('f');
f.onload = () => {{
  const d = f.contentDocument;
  const done = () => {{
    const imgs = Array.from(d.images);
    if (imgs.some(i => !i.complete)) {{ setTimeout(done, 50); return; }}
    // the line boxes of an element's text: rects grouped by their top edge (one per text node and line)
    const lineBoxes = el => {{
      const r = d.createRange(); r.selectNodeContents(el);
      const by = {{}};
      for (const q of r.getClientRects()) {{
        if (q.width === 0) continue;
        const k = Math.round(q.top);
        by[k] = by[k] ? [Math.min(by[k][0], q.left), Math.max(by[k][1], q.right)] : [q.left, q.right];
      }}
      return Object.values(by).map(([a, b]) => b - a);
    }};
    const lines = el => lineBoxes(el).length;
    const ids = Array.from(d.querySelectorAll('td.id'));
    const cells = Array.from(d.querySelectorAll('#summary-table td, #differences-table td'));
    const forest = d.querySelector('#forest img');
    const out = {{
      page_width: d.documentElement.scrollWidth,
      wrapped_ids: ids.filter(e => e.closest('#summary-table') && lines(e) > 1).map(e => e.textContent),
      broken_ids: ids.filter(e => lines(e) > 2 || lineBoxes(e).some(w => w < 40)).map(e => e.textContent),
      narrow_cells: cells.filter(e => e.getBoundingClientRect().width < 40).length,
      n_ids: ids.length,
      forest_width: forest ? forest.getBoundingClientRect().width : 0,
      forest_top: forest ? forest.getBoundingClientRect().top : -1,
      headline_top: d.querySelector('#headline').getBoundingClientRect().top,
    }};
    const pre = document.createElement('pre'); pre.id = 'result'; pre.textContent = JSON.stringify(out);
    document.body.appendChild(pre);
  }};
  done();
}};
</script></body></html>""")
    base = [*_chromium(tmp_path), "--hide-scrollbars"]
    proc = subprocess.run([*base, "--dump-dom", harness.as_uri()], capture_output=True, text=True, timeout=60)
    m = re.search(r'<pre id="result">(.*?)</pre>', proc.stdout, flags=re.S)
    assert m, f"the page did not finish loading:\n{proc.stderr[-2000:]}"
    import html

    shot = tmp_path / "screenshot.png"
    subprocess.run(
        [*base, f"--window-size={width_px},1400", f"--screenshot={shot}", page.as_uri()],
        capture_output=True,
        timeout=60,
    )
    return {**json.loads(html.unescape(m.group(1))), "screenshot": shot}


@pytest.mark.skipif(CHROMIUM is None, reason="chromium not installed (apt-get install chromium; .ci/run does it)")
def test_the_report_reads_at_a_normal_window_width(report, tmp_path):
    """At 1280 px: no sideways scrolling, no identifier broken over lines, the figure first and wide enough."""
    import matplotlib.image as mpimg

    index, _ = report
    got = _layout_at(index, tmp_path, 1280)
    assert got["page_width"] <= 1280, got
    assert got["n_ids"] > 50 and got["wrapped_ids"] == [], got["wrapped_ids"][:5]
    assert got["broken_ids"] == [], got["broken_ids"][:5]  # in the narrower tables: at most 2 lines, none a fragment
    assert got["narrow_cells"] == 0
    assert got["forest_width"] >= 900 and got["headline_top"] < got["forest_top"] < 1400
    img = mpimg.imread(got["screenshot"])
    assert img.shape[1] == 1280 and img.std() > 0.05  # a real page, not a blank one


@pytest.mark.skipif(CHROMIUM is None, reason="chromium not installed (apt-get install chromium; .ci/run does it)")
def test_the_layout_check_sees_a_page_too_wide_and_broken_identifiers(report, tmp_path):
    index, _ = report
    copy = tmp_path / "copy"
    shutil.copytree(index.parent, copy)
    page = copy / "index.html"
    broken = "<style>td.id{white-space:normal!important;word-break:break-all;max-width:3rem}</style>"
    page.write_text(page.read_text().replace("<body>", f'<body>{broken}<div style="width:2000px">wide</div>', 1))
    got = _layout_at(page, tmp_path / "t", 1280)
    assert got["page_width"] > 1280 and len(got["wrapped_ids"]) > 50 and got["broken_ids"]
