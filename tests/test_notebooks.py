"""Smoke runs of the whole pipeline: every stage's own dvc.yaml command, on the smoke profile, in a temporary folder.

The commands are taken from dvc.yaml (so the test exercises exactly what `dvc repro`
runs), in dvc.yaml's order, with these changes: notebook parameters are resolved
for the smoke profile (``python -m analysis.params <section> --profile smoke``),
python-module stages get ``--profile smoke``, and everything is written under a
temporary output root (``STUDY_OUTPUT_ROOT``) so the pipeline's own outputs are
never touched. ``../shared`` is linked beside the temporary root so that source
roots in params.yaml resolve as they do in the project.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import nbformat
import pytest

from analysis.paths import PROJECT_ROOT, SHARED_DATA_DIR
from tests.pipeline_spec import PARAMS_CALL, load_dvc

STAGES = load_dvc()[1]
SMOKE_TIMEOUT_S = 1200


@pytest.fixture(scope="module")
def smoke_root(tmp_path_factory):
    base = tmp_path_factory.mktemp("smoke")
    root = base / "work"
    root.mkdir()
    (root / "notebooks").symlink_to(PROJECT_ROOT / "notebooks", target_is_directory=True)
    if SHARED_DATA_DIR.parent.is_dir():
        (base / "shared").symlink_to(SHARED_DATA_DIR.parent, target_is_directory=True)
    return root


def _smoke_command(cmd: str) -> str:
    if "papermill" in cmd:
        return PARAMS_CALL.sub(lambda m: f"$(python -m analysis.params {m.group(1)} --profile smoke)", cmd)
    return re.sub(r"(python -m analysis\.[\w.]+(?: [\w@-]+)*)", r"\1 --profile smoke", cmd, count=1)


@pytest.mark.notebook
@pytest.mark.parametrize("stage", STAGES.values(), ids=lambda s: s.name)
def test_stage_runs_on_the_smoke_profile(stage, smoke_root):
    if any(d.startswith("../shared") for d in stage.deps) and not SHARED_DATA_DIR.is_dir():
        pytest.skip(f"stage {stage.name} reads ../shared, which is absent here")
    env = dict(
        os.environ,
        STUDY_OUTPUT_ROOT=str(smoke_root),
        MPLBACKEND="Agg",
        PATH=f"{Path(sys.executable).parent}{os.pathsep}{os.environ.get('PATH', '')}",
    )
    proc = subprocess.run(
        ["bash", "-c", f"set -o pipefail; {_smoke_command(stage.cmd)}"],
        cwd=smoke_root,
        env=env,
        capture_output=True,
        text=True,
        timeout=SMOKE_TIMEOUT_S,
    )
    assert proc.returncode == 0, f"stage {stage.name} failed:\n{proc.stdout[-3000:]}\n{proc.stderr[-6000:]}"

    for out in stage.all_outputs:
        p = smoke_root / out
        assert p.exists(), f"stage {stage.name} did not write {out}"
        if p.is_dir():
            assert any(p.rglob("*")), f"{out} is empty"
            if out.startswith("figures/"):
                assert any(p.rglob("*.png")), f"{out} has no figure"
    assert not list((smoke_root / "reports").glob(".*")) if (smoke_root / "reports").exists() else True

    for m in stage.metrics:
        metrics = json.loads((smoke_root / m).read_text())
        assert metrics["profile"] == "smoke" and metrics["data_source"] and metrics["metrics"]

    executed_outs = [o for o in stage.outs if o.endswith(".ipynb")]
    if executed_outs:
        executed = nbformat.read(smoke_root / executed_outs[0], as_version=4)
        injected = [c for c in executed.cells if "injected-parameters" in c.metadata.get("tags", [])]
        assert len(injected) == 1 and 'profile = "smoke"' in injected[0].source, (
            "the executed notebook records its parameters"
        )
        errors = [o for c in executed.cells if c.cell_type == "code" for o in c.outputs if o.output_type == "error"]
        assert not errors
