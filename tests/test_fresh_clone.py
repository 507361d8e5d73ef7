"""A fresh clone anywhere runs the study, with no sibling ``shared/``, and writes the same bytes.

The smoke copies (``tests/smoke_project.py``) are fresh copies of this working tree
in temporary folders with nothing beside them. Two copies at different paths (other
folder names, other depths) run the whole smoke pipeline; their ``dvc.lock`` files
must record the same hash for every output, except the files declared in
:data:`NONDETERMINISTIC_OUTPUTS` (run provenance, wall-clock measurements) and the
metrics files of chapters with metrics that measure time on the machine
(``params.yaml`` ``summary.nondeterministic``, each with its reason; every other
metric in them must be identical). No output may contain the folder the copy ran in.
"""

from __future__ import annotations

import fnmatch
import json
import re
from pathlib import Path

import nbformat
import pytest
import yaml

from analysis.paths import PROJECT_ROOT
from analysis.summary.compare import diff_results
from tests.pipeline_spec import load_dvc
from tests.smoke_project import SmokeProject, project_files, smoke_project_at

#: Output folders whose files must never carry the folder the pipeline ran in.
SCANNED_OUTPUTS = ("data/interim", "data/processed", "results", "figures")


@pytest.fixture(scope="session")
def smoke_project(tmp_path_factory) -> SmokeProject:
    return smoke_project_at(tmp_path_factory, "smoke/project")


@pytest.fixture(scope="session")
def second_smoke_project(tmp_path_factory) -> SmokeProject:
    """A second copy: another folder name, two levels deeper."""
    return smoke_project_at(tmp_path_factory, "elsewhere/nested/deeper/study-clone")


#: Output files that differ between two runs with the same parameters (file globs, ``*`` spans folders) -> why.
#: Run provenance is documented in docs/reviewer_guide.md ("Determinism": run times, timestamps and the git
#: revision live in provenance.json and the report); the other entries hold wall-clock measurements. Each chapter's
#: metrics.json is added from params.yaml ``summary.nondeterministic`` (see :func:`nondeterministic_outputs`).
NONDETERMINISTIC_OUTPUTS = {
    "results/*/provenance.json": "run provenance: start and end times, run time, the git revision of the clone",
    "reports/*.ipynb": "executed notebooks: papermill records each cell's start and end time and the run's duration",
    "reports/index.html": "the offline report: run times of every stage and the git revision of the clone",
    "reports/html/*.html": "the report's rendered notebooks: papermill's cell timings",
    "reports/html/figures/ch7/*": "the report's copies of the ch7 figures below",
    "figures/ch7/latency.*": "plots the measured per-frame and UDP latencies (ch7.latency_ms, ch7.udp_latency_ms)",
    "figures/ch7/fault_injection.*": "plots the fault-injection run, whose stale-input faults follow wall-clock "
    "timeouts (ch7.faults.stale_input)",
    "data/processed/models/coordination_default.pt": "the model's meta records the training's wall-clock "
    "setup_seconds, train_seconds and windows_per_s (the weights are identical)",
}


def nondeterministic_outputs() -> dict[str, str]:
    """Output glob -> why it differs between two runs with the same parameters.

    Besides :data:`NONDETERMINISTIC_OUTPUTS`, a chapter's ``metrics.json`` may differ where
    ``params.yaml`` lists some of its metrics in ``summary.nondeterministic`` (the one
    list of the metrics that measure time on the machine); every other metric of it
    must still be identical (checked with :func:`analysis.summary.compare.diff_results`).
    """
    known = yaml.safe_load((PROJECT_ROOT / "params.yaml").read_text())["summary"]["nondeterministic"]
    out = dict(NONDETERMINISTIC_OUTPUTS)
    for key, reason in known.items():
        glob = f"results/{key.split('.', 1)[0]}/metrics.json"
        out[glob] = f"{out[glob]}; {key}: {reason}" if glob in out else f"{key}: {reason}"
    return out


def lock_hashes(root: Path) -> dict[tuple[str, str], str]:
    """(stage, output path) -> the hash dvc.lock records for it."""
    lock = yaml.safe_load((root / "dvc.lock").read_text())
    hashes = {}
    for stage, entry in lock["stages"].items():
        for out in entry.get("outs", []):
            hashes[stage, out["path"]] = out.get("md5") or out.get("hash") or json.dumps(out, sort_keys=True)
    return hashes


def test_no_stage_or_source_reads_outside_the_project():
    spec = (PROJECT_ROOT / "dvc.yaml").read_text()
    params = (PROJECT_ROOT / "params.yaml").read_text()
    assert "../shared" not in params, "params.yaml points at ../shared: a fresh clone has no such folder"
    outside = {
        (s.name, d) for s in load_dvc()[1].values() for d in s.deps if d.startswith(("..", "/")) or "shared/" in d
    }
    assert not outside, f"dvc.yaml stages depend on files outside the project: {sorted(outside)}"
    assert "../shared" not in spec


def test_the_copy_is_a_fresh_clone_without_shared(smoke_project):
    root = smoke_project.root
    assert not (root.parent / "shared").exists() and not (root / "shared").exists()
    assert (root / ".git").is_dir() and (root / "data" / "external").is_dir()
    assert set(project_files(root)) >= set(project_files(PROJECT_ROOT)) - {"params.yaml"}
    assert "profile: smoke" in (root / "params.yaml").read_text().splitlines()


def test_the_copy_runs_its_own_analysis_package(smoke_project, tmp_path):
    root = smoke_project.root
    here = smoke_project.run(["python", "-c", "import analysis; print(analysis.__file__)"]).stdout.strip()
    assert Path(here).is_relative_to(root), f"the copy imports analysis from {here}"

    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_code_cell("import analysis.paths as p\nprint(p.__file__)\nprint(p.PROJECT_ROOT)")]
    nbformat.write(nb, tmp_path / "which.ipynb")
    kernel = load_dvc()[0]["kernel"]
    smoke_project.run(
        ["papermill", str(tmp_path / "which.ipynb"), str(tmp_path / "out.ipynb"), "-k", kernel]
        + ["--cwd", str(root / "notebooks"), "--no-progress-bar"]
    )
    printed = "".join(o.get("text", "") for o in nbformat.read(tmp_path / "out.ipynb", as_version=4).cells[0].outputs)
    module_file, project_root = printed.split()
    assert Path(module_file).is_relative_to(root) and Path(project_root) == root, (
        f"the papermill kernel imports analysis from {module_file}"
    )


def _files_containing(root: Path, needle: bytes) -> list[str]:
    hits = []
    for folder in SCANNED_OUTPUTS:
        for p in sorted((root / folder).rglob("*")):
            if p.is_file() and needle in p.read_bytes():
                hits.append(p.relative_to(root).as_posix())
    return hits


@pytest.mark.notebook
def test_no_output_contains_the_folder_it_ran_in(smoke_project):
    smoke_project.repro()
    root = smoke_project.root
    for needle in {str(root), str(root.resolve()), str(PROJECT_ROOT)}:
        hits = _files_containing(root, needle.encode())
        assert not hits, f"outputs contain the absolute path {needle}: {hits}"


def differing_files(root_a: Path, root_b: Path, out: str) -> list[str]:
    """The files of output ``out`` (a file or a folder) whose bytes differ between the two project copies."""
    pa, pb = root_a / out, root_b / out
    if not (pa.is_dir() or pb.is_dir()):
        return [] if pa.is_file() and pb.is_file() and pa.read_bytes() == pb.read_bytes() else [out]
    files = {p.relative_to(root).as_posix() for root, d in ((root_a, pa), (root_b, pb)) for p in d.rglob("*")}
    return sorted(
        f
        for f in files
        if not ((root_a / f).is_dir() and (root_b / f).is_dir())
        and not (
            (root_a / f).is_file() and (root_b / f).is_file() and (root_a / f).read_bytes() == (root_b / f).read_bytes()
        )
    )


@pytest.mark.notebook
def test_two_folders_give_the_same_outputs(smoke_project, second_smoke_project):
    smoke_project.repro()
    second_smoke_project.repro()
    root_a, root_b = smoke_project.root, second_smoke_project.root
    a, b = lock_hashes(root_a), lock_hashes(root_b)
    assert a.keys() == b.keys(), f"the two runs have different outputs: {sorted(a.keys() ^ b.keys())}"
    allowed = nondeterministic_outputs()
    files = {
        (stage, f) for stage, out in a if a[stage, out] != b[stage, out] for f in differing_files(root_a, root_b, out)
    }
    unexplained = sorted(f"{stage}: {f}" for stage, f in files if not any(fnmatch.fnmatch(f, g) for g in allowed))
    assert not unexplained, (
        "output files differ between two folders and are not declared nondeterministic (NONDETERMINISTIC_OUTPUTS "
        "in tests/test_fresh_clone.py, or params.yaml summary.nondeterministic for metrics):\n" + "\n".join(unexplained)
    )
    written = {p.relative_to(root_a).as_posix() for _, out in a for p in [root_a / out, *(root_a / out).rglob("*")]}
    unused = [g for g in allowed if not fnmatch.filter(written, g)]
    assert not unused, f"declared nondeterministic, but the pipeline writes no such file: {unused}"
    known = yaml.safe_load((PROJECT_ROOT / "params.yaml").read_text())["summary"]["nondeterministic"]
    metrics = diff_results(root_a / "results", root_b / "results", known=known)
    assert not metrics, f"metrics differ beyond params.yaml summary.nondeterministic: {metrics}"


def test_quality_gates_run_before_the_tests_with_the_locked_versions():
    ci = (PROJECT_ROOT / ".ci" / "run").read_text().splitlines()
    assert "make check" in ci and "make test" in ci and ci.index("make check") < ci.index("make test")
    workflow = (PROJECT_ROOT / ".github" / "workflows" / "test.yml").read_text()
    assert workflow.index("run: make check") < workflow.index("run: make test")
    makefile = (PROJECT_ROOT / "Makefile").read_text()
    check = makefile.split("\ncheck:", 1)[1].split("\n\n", 1)[0]
    assert "ruff check ." in check and "ruff format --check ." in check and "nbstripout --keep-id --verify" in check

    locked = dict(re.findall(r"^([A-Za-z0-9_.\-]+)==(\S+)", (PROJECT_ROOT / "environment.lock").read_text(), re.M))
    hooks = yaml.safe_load((PROJECT_ROOT / ".pre-commit-config.yaml").read_text())["repos"]
    revs = {h["id"]: repo["rev"].lstrip("v") for repo in hooks for h in repo["hooks"]}
    assert revs == {"ruff-check": locked["ruff"], "ruff-format": locked["ruff"], "nbstripout": locked["nbstripout"]}
    nbstripout = next(h for repo in hooks for h in repo["hooks"] if h["id"] == "nbstripout")
    assert "--keep-id" in nbstripout["args"]


def _dvc_status(project: SmokeProject) -> set[str]:
    out = project.run(["dvc", "status", "--json"]).stdout.strip()
    return set(json.loads(out or "{}"))


@pytest.mark.notebook
def test_a_docstring_edit_in_one_schema_reruns_only_that_stage(smoke_project):
    """For real, with ``dvc status`` in the copy: after the whole smoke pipeline, editing one section's schema
    module marks exactly the stage(s) that read that section as changed (``ingest`` is one stage per source,
    ``synth`` is read by ``generate``)."""
    from analysis.params import REGISTRY

    smoke_project.repro()
    assert _dvc_status(smoke_project) == set(), "the smoke pipeline is not up to date right after dvc repro"
    stages = load_dvc()[1]
    for section, target in REGISTRY.items():
        module = target.split(":")[0]
        path = smoke_project.root / (module.replace(".", "/") + ".py")
        original = path.read_bytes()
        try:
            text = original.decode()
            head, sep, rest = text.partition('"""')
            body, sep2, tail = rest.partition('"""')
            path.write_text(f"{head}{sep}{body}\n(docstring edited by a test){sep2}{tail}")
            changed = _dvc_status(smoke_project)
        finally:
            path.write_bytes(original)
        expected = {name for name, st in stages.items() if section in st.params}
        assert expected, f"no stage reads section {section!r}"
        assert changed == expected, f"editing {module} marks {sorted(changed)} as changed, not {sorted(expected)}"
    assert _dvc_status(smoke_project) == set()
