"""Command line of the reviewer's report.

``python -m analysis.summary build [--profile P]``
    writes ``reports/summary.md``, ``reports/index.html`` + ``reports/html/`` and
    ``results/summary/metrics.json`` (the last DVC stage).
``python -m analysis.summary check [--profile P] [--require-all]``
    prints the rows that fail and exits 1 when a value leaves its agreed range
    (and is not a documented known difference), when a chapter that ran no longer
    writes a value, or (``--require-all``) when a chapter has not run.
``python -m analysis.summary table``
    prints the summary table (markdown) without writing anything.
``python -m analysis.summary diff RESULTS_A RESULTS_B [--rel-tol X]``
    lists the metrics that differ between two runs' ``results/`` folders and exits 1
    when any does (two runs with the same parameters should give none).
"""

from __future__ import annotations

import argparse
import sys
import time


def main(argv: list[str] | None = None) -> int:
    from .. import paths
    from ..atomic import write_text_atomic
    from ..params import ParameterError, load_raw, validate_section
    from ..reference import ReferenceValuesError, load_reference_values
    from ..reporting import git_revision, write_metrics
    from .html import build_report
    from .table import build_rows, check_allowed, failures, metrics_of, to_markdown

    parser = argparse.ArgumentParser(prog="python -m analysis.summary", description=__doc__.split("\n\n")[0])
    parser.add_argument("command", choices=("build", "check", "table", "diff"))
    parser.add_argument("results", nargs="*", help="diff: two results/ folders")
    parser.add_argument("--profile", default=None, help="parameter profile (default: params.yaml's)")
    parser.add_argument("--require-all", action="store_true", help="check: a chapter that has not run fails")
    parser.add_argument("--rel-tol", type=float, default=0.0, help="diff: relative tolerance (default: exact)")
    parser.add_argument(
        "--known",
        action="store_true",
        help="diff: leave out the metrics params.yaml lists as nondeterministic (summary.nondeterministic)",
    )
    args = parser.parse_intermixed_args(argv)

    if args.command == "diff":
        from pathlib import Path

        from .compare import diff_results

        if len(args.results) != 2:
            parser.error("diff needs two results folders")
        known = None
        if args.known:
            try:
                known = validate_section(
                    "summary", None, profile=args.profile or load_raw().get("profile", "default")
                ).nondeterministic
            except ParameterError as exc:
                print(f"error: {exc}", file=sys.stderr)
                return 2
        diffs = diff_results(Path(args.results[0]), Path(args.results[1]), rel_tol=args.rel_tol, known=known)
        for chapter, items in diffs.items():
            for key, a, b in items:
                print(f"{chapter}: {key}: {a} != {b}")
        n = sum(len(v) for v in diffs.values())
        print(f"{n} value(s) differ in {len(diffs)} chapter(s)" if n else "no value differs", file=sys.stderr)
        return 1 if n else 0

    try:
        profile = args.profile or load_raw().get("profile", "default")
        p = validate_section("summary", None, profile=profile)
        values = load_reference_values()
        check_allowed(p.allowed_disagreements, values)
        rows = build_rows(values, results_dir=paths.RESULTS_DIR)
    except (ParameterError, ReferenceValuesError, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    allowed = dict(p.allowed_disagreements)
    md = to_markdown(rows, allowed=allowed)

    if args.command == "table":
        print(md, end="")
        return 0

    if args.command == "check":
        bad = failures(rows, allowed=allowed, require_all=args.require_all or p.require_all_chapters)
        for r in bad:
            print(
                f"FAIL {r.ref.id}: {r.agrees}: dissertation {r.ref.display_value()}, this run {r.verdict.run_text} "
                f"({r.verdict.detail})",
                file=sys.stderr,
            )
        ok = len(rows) - len(bad)
        print(f"summary check: {ok}/{len(rows)} values pass, {len(bad)} fail", file=sys.stderr if bad else sys.stdout)
        return 1 if bad else 0

    t0 = time.perf_counter()
    header = (
        f"# Dissertation vs this run\n\nProfile `{profile}`. Written by `python -m analysis.summary build` from "
        "`results/*/metrics.json` and `analysis/reference/dissertation_values.yaml`; the rule of each row is "
        "in its last column.\n\n"
    )
    write_text_atomic(paths.ensure_dir(paths.REPORTS_DIR) / "summary.md", header + md)
    rev = git_revision()
    index = build_report(
        rows,
        reports_dir=paths.REPORTS_DIR,
        figures_dir=paths.FIGURES_DIR,
        results_dir=paths.RESULTS_DIR,
        profile=profile,
        packages=p.software_packages,
        git_revision=rev,
        allowed=allowed,
        hide_code=p.hide_code,
        thumb_width_px=p.thumb_width_px,
        nondeterministic=p.nondeterministic,
    )
    sources = sorted({r.data_source for r in rows if r.data_source != "-"})
    write_metrics(
        "summary",
        metrics_of(rows),
        data_source="; ".join(sources) or "no chapter results yet",
        profile=profile,
        parameters=p.model_dump(),
        root=paths.RESULTS_DIR,
    )
    print(
        f"{len(rows)} reported values -> {paths.relative_to_root(paths.REPORTS_DIR / 'summary.md')}, "
        f"{paths.relative_to_root(index)} in {time.perf_counter() - t0:.1f} s"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
