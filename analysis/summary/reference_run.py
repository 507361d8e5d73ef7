"""A reference run: a finished run's chapter results and provenance, copied into the repository.

``python -m analysis.summary.reference_run --out docs/reference-runs/paper --chapters ch4 --stage-seconds 3600``
copies ``results/<chapter>/`` (``metrics.json``, ``provenance.json`` and, where the chapter wrote them, its
validation curves) of the run in this workspace into ``<out>/results/<chapter>/``, and writes ``<out>/run.json``:
the profile, the git revision the run used, the machine (CPU model, cores, memory, operating system, Python and
torch), the stage wall times given on the command line (measured by the caller around ``dvc repro``) and each
chapter's own timings from its metrics. The report (``summary.reference_results``) and the Chapter 4 notebook
(``coordination.reference_run``) read the copy; it is a record of one run, labelled as such wherever it is shown.

Examples
--------
>>> m = machine()
>>> sorted(m)
['cpu', 'logical_cpus', 'memory_gib', 'os', 'python', 'torch']
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import shutil
import sys
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from .. import paths
from ..atomic import write_json_atomic

#: What is copied from ``results/<chapter>/`` (files, and folders copied whole).
COPIED: tuple[str, ...] = ("metrics.json", "provenance.json", "val_curves")


def machine() -> dict[str, Any]:
    """This machine in words: CPU model, logical CPUs, memory (GiB), OS, Python and torch versions."""
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    mem = None
    try:
        kb = next(int(x.split()[1]) for x in Path("/proc/meminfo").read_text().splitlines() if x.startswith("MemTotal"))
        mem = round(kb / 1024**2, 1)
    except (OSError, StopIteration, ValueError):
        pass
    try:
        import torch

        torch_version = torch.__version__
    except ImportError:  # pragma: no cover - torch is a dependency
        torch_version = None
    return {
        "cpu": cpu,
        "logical_cpus": len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count(),
        "memory_gib": mem,
        "os": f"{platform.system()} {platform.release()}",
        "python": platform.python_version(),
        "torch": torch_version,
    }


def record(
    out: str | Path,
    chapters: Sequence[str],
    *,
    results_dir: str | Path | None = None,
    stage_seconds: Mapping[str, float] | None = None,
    note: str = "",
    git_revision: str | None = None,
) -> Path:
    """Copy the chapters' results into ``out/results/`` and write ``out/run.json``; returns its path.

    ``git_revision``: the revision the run used (``git describe --always --dirty`` in its checkout); default:
    the one its chapters' provenance recorded.

    Raises ``FileNotFoundError`` naming the chapter whose ``metrics.json`` is missing (nothing is copied then).
    """
    src = Path(results_dir) if results_dir is not None else paths.RESULTS_DIR
    out = Path(out)
    missing = [c for c in chapters if not (src / c / "metrics.json").is_file()]
    if missing:
        raise FileNotFoundError(f"{src}: no metrics.json for {missing}: run those chapters first")
    chapter_info: dict[str, Any] = {}
    profiles = set()
    for c in chapters:
        dest = out / "results" / c
        if dest.exists():
            shutil.rmtree(dest)
        dest.mkdir(parents=True)
        for name in COPIED:
            f = src / c / name
            if f.is_dir():
                shutil.copytree(f, dest / name)
            elif f.is_file():
                shutil.copy2(f, dest / name)
        data = json.loads((src / c / "metrics.json").read_text(encoding="utf-8"))
        prov = (
            json.loads((src / c / "provenance.json").read_text(encoding="utf-8"))
            if (src / c / "provenance.json").is_file()
            else {}
        )
        profiles.add(data.get("profile"))
        chapter_info[c] = {
            "profile": data.get("profile"),
            "data_source": data.get("data_source"),
            "git_revision": prov.get("git_revision"),
            "timings_s": data.get("metrics", {}).get("timings_s"),
        }
    revisions = {v["git_revision"] for v in chapter_info.values() if v["git_revision"]}
    run = {
        "what": "a reference run: this run's chapter results, copied; not recomputed by the pipeline",
        "git_revision": git_revision or (sorted(revisions)[0] if len(revisions) == 1 else None),
        "profile": sorted(p for p in profiles if p) if len(profiles) > 1 else next(iter(profiles)),
        "chapters": chapter_info,
        "machine": machine(),
        "stage_seconds": dict(stage_seconds or {}),
        "note": note,
    }
    return write_json_atomic(out / "run.json", run)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m analysis.summary.reference_run", description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", required=True, help="folder of the reference run (e.g. docs/reference-runs/paper)")
    ap.add_argument("--chapters", nargs="+", required=True, help="results keys, e.g. ch4")
    ap.add_argument("--results", default=None, help="the run's results/ folder (default: this workspace's)")
    ap.add_argument("--stage-seconds", nargs="*", default=[], help="STAGE=SECONDS measured around dvc repro")
    ap.add_argument("--note", default="")
    ap.add_argument("--git-revision", default=None, help="the revision the run used (default: its provenance's)")
    args = ap.parse_args(argv)
    try:
        stages = {k: float(v) for k, v in (x.split("=", 1) for x in args.stage_seconds)}
    except ValueError:
        ap.error("--stage-seconds takes STAGE=SECONDS")
    try:
        path = record(
            args.out,
            args.chapters,
            results_dir=args.results,
            stage_seconds=stages,
            note=args.note,
            git_revision=args.git_revision,
        )
    except FileNotFoundError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    print(path)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
