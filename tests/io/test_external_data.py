"""The immutable inputs in ``data/external``: every file matches its manifest, licences and credits are beside them.

``data/external/public_mocap/MANIFEST.csv`` lists the size and sha256 of every file of the shipped public mocap,
where it came from (repository, commit, path there) and its licence. These tests always run: the data ships with the
project, so a missing or changed file fails.
"""

from __future__ import annotations

import csv
import hashlib
import re
import subprocess
from pathlib import Path

import pytest
import yaml

from analysis import paths

PUBLIC_MOCAP = paths.EXTERNAL_DIR / "public_mocap"  # the shipped copy, whatever STUDY_PUBLIC_MOCAP says
MANIFEST = PUBLIC_MOCAP / "MANIFEST.csv"
COLUMNS = ["path", "bytes", "sha256", "origin", "source_repository", "source_commit", "source_path", "licence"]
COLLECTIONS = ("bandai-namco-1", "cmu-asfamc", "cmu-bvh-iclone", "cmu-bvh-imusim")


def _manifest() -> list[dict[str, str]]:
    assert MANIFEST.is_file(), f"{MANIFEST} is missing"
    with MANIFEST.open(newline="") as f:
        reader = csv.DictReader(f)
        assert reader.fieldnames == COLUMNS, f"{MANIFEST}: columns {reader.fieldnames}, expected {COLUMNS}"
        return list(reader)


def _files() -> dict[str, Path]:
    return {p.relative_to(PUBLIC_MOCAP).as_posix(): p for p in sorted(PUBLIC_MOCAP.rglob("*")) if p.is_file()}


def test_the_public_mocap_lives_inside_the_project_and_not_under_the_output_root():
    assert paths.EXTERNAL_DIR == paths.PROJECT_ROOT / "data" / "external"
    assert PUBLIC_MOCAP.is_dir(), f"{PUBLIC_MOCAP} is missing: the public mocap ships with the project"
    assert {p.name for p in PUBLIC_MOCAP.iterdir() if p.is_dir()} == set(COLLECTIONS)


def test_every_file_matches_the_manifest_and_none_is_unlisted():
    rows = _manifest()
    listed = [r["path"] for r in rows]
    assert len(listed) == len(set(listed)), "a path is listed twice"
    on_disk = _files()
    on_disk.pop("MANIFEST.csv")
    assert sorted(on_disk) == sorted(listed), (
        f"unlisted: {sorted(set(on_disk) - set(listed))}; listed but absent: {sorted(set(listed) - set(on_disk))}"
    )
    for r in rows:
        data = on_disk[r["path"]].read_bytes()
        assert len(data) == int(r["bytes"]), f"{r['path']}: {len(data)} bytes, manifest says {r['bytes']}"
        assert hashlib.sha256(data).hexdigest() == r["sha256"], f"{r['path']}: sha256 differs from the manifest"
    assert sum(r["origin"] == "upstream" for r in rows) == 239


def test_every_upstream_file_names_its_source_commit_and_licence():
    rows = _manifest()
    assert {r["origin"] for r in rows} == {"upstream", "this project"}
    for r in rows:
        if r["origin"] != "upstream":
            assert not r["source_repository"] and not r["source_commit"], r["path"]
            continue
        assert re.fullmatch(r"[\w.-]+/[\w.-]+", r["source_repository"]), r
        assert re.fullmatch(r"[0-9a-f]{40}", r["source_commit"]), r
        assert r["source_path"] and r["licence"], r
    licences = {r["path"].split("/")[0]: r["licence"] for r in rows if r["origin"] == "upstream"}
    assert licences["bandai-namco-1"] == "CC BY-NC 4.0"
    assert all(licences[c].startswith("CMU") for c in COLLECTIONS if c.startswith("cmu"))
    # the CMU take 16_15 in both formats comes from IMUSim's test data
    by_path = {r["path"]: r for r in rows}
    assert by_path["cmu-bvh-imusim/16_15.bvh"]["source_repository"] == "martinling/imusim"
    assert by_path["cmu-asfamc/16/16_15.amc"]["source_path"] == "imusim/tests/io/16_15.amc"


def test_each_collection_has_its_licence_and_the_readme_credits_every_source():
    for c in COLLECTIONS:
        assert (PUBLIC_MOCAP / c / "LICENSE").is_file(), f"{c}/LICENSE is missing"
    assert "Attribution-NonCommercial 4.0 International" in (PUBLIC_MOCAP / "bandai-namco-1" / "LICENSE").read_text()
    readme = (PUBLIC_MOCAP / "README.md").read_text()
    for needed in (
        *COLLECTIONS,
        "CC BY-NC 4.0",
        "arXiv:2306.08861",
        "The data used in this project was obtained from mocap.cs.cmu.edu",
        "NSF\n> EIA-0196217",
        "STUDY_PUBLIC_MOCAP",
    ):
        assert needed in readme, f"README.md does not mention {needed!r}"
    for r in _manifest():
        if r["origin"] == "upstream":
            assert r["source_repository"] in readme and r["source_commit"][:7] in readme, r["source_repository"]


def _git(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(["git", *args], cwd=paths.PROJECT_ROOT, capture_output=True, text=True)


@pytest.mark.skipif(not (paths.PROJECT_ROOT / ".git").exists(), reason="not a git checkout (an unpacked archive)")
def test_git_keeps_the_bytes_and_never_ignores_the_folder():
    crlf = PUBLIC_MOCAP / "cmu-asfamc" / "02" / "02.asf"
    assert b"\r\n" in crlf.read_bytes(), "the CMU ASF file lost its CRLF line endings"
    rel = crlf.relative_to(paths.PROJECT_ROOT).as_posix()
    assert f"{rel}: text: unset" in _git("check-attr", "text", "--", rel).stdout
    # with the attributes, git hashes the file's exact bytes (no end-of-line conversion on add or checkout)
    assert _git("hash-object", rel).stdout == _git("hash-object", "--no-filters", rel).stdout
    sample = [p.relative_to(paths.PROJECT_ROOT).as_posix() for p in _files().values()]
    ignored = _git("check-ignore", "--no-index", *sample)
    assert ignored.returncode == 1 and not ignored.stdout, f"git ignores {ignored.stdout.split()[:5]}"


def test_data_external_is_never_a_dvc_output_and_the_ingest_source_reads_it():
    dvc = yaml.safe_load((paths.PROJECT_ROOT / "dvc.yaml").read_text())
    outs = []
    for stage in dvc["stages"].values():
        body = stage.get("do", stage)
        for o in body.get("outs", []) + body.get("metrics", []) + body.get("plots", []):
            outs.append(next(iter(o)) if isinstance(o, dict) else o)
    assert not [o for o in outs if str(o).startswith(("data/external", "${item.root}"))], outs
    params = yaml.safe_load(paths.PARAMS_FILE.read_text())
    assert params["ingest"]["sources"]["public_mocap"]["root"] == "data/external/public_mocap"
