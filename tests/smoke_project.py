"""A fresh copy of the project, with no sibling ``shared/``, where the smoke pipeline runs (not a test module).

:class:`SmokeProject` copies the working tree's files (``git ls-files -co
--exclude-standard``: tracked plus untracked-not-ignored, so uncommitted work is
included) into a temporary folder (``<basetemp>/smoke/project`` for the notebook
tests), commits them to a new git repository there (DVC needs one), switches its
``params.yaml`` to the smoke profile and runs ``dvc repro <stage>`` in it on
request, lazily: ``pytest -k modes`` builds only what the ``modes`` stage needs,
and a session that selects every stage runs the whole pipeline once (DVC skips
what is already up to date).

The commands run with the test's venv first on ``PATH`` and the copy on
``PYTHONPATH``, so the copy's ``analysis`` wins over the editable install (in the
papermill kernels too; ``tests/test_fresh_clone.py`` checks both).
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

from analysis.paths import PROJECT_ROOT
from tests.pipeline_spec import Stage, load_dvc

#: The venv running the tests (not resolved: the venv's python is a symlink to the base interpreter).
VENV_BIN = Path(sys.executable).parent
#: Limit of one ``dvc repro`` call (the whole smoke pipeline takes minutes on the 2-core reference machine).
REPRO_TIMEOUT_S = 2400
#: Environment variables of the calling shell that would point the copy back at this checkout.
_DROPPED_ENV = ("STUDY_OUTPUT_ROOT", "STUDY_PUBLIC_MOCAP", "PYTHONPATH", "VIRTUAL_ENV", "JUPYTER_PATH")


def project_files(root: Path = PROJECT_ROOT) -> list[str]:
    """The files a fresh clone of ``root``'s working tree would have (tracked and untracked-not-ignored)."""
    out = subprocess.run(
        ["git", "ls-files", "-co", "--exclude-standard", "-z"], cwd=root, capture_output=True, check=True
    ).stdout
    return sorted({p for p in out.decode().split("\0") if p and (root / p).is_file()})


def _upstream(stages: dict[str, Stage]) -> dict[str, set[str]]:
    """Every stage's upstream stages (transitively), from the deps and outs of dvc.yaml."""

    def overlaps(dep: str, out: str) -> bool:
        return dep == out or dep.startswith(out.rstrip("/") + "/") or out.startswith(dep.rstrip("/") + "/")

    direct = {
        name: {o for o, up in stages.items() if o != name and any(overlaps(d, x) for d in s.deps for x in up.outs)}
        for name, s in stages.items()
    }
    closure: dict[str, set[str]] = {}
    for name in stages:
        seen: set[str] = set()
        todo = list(direct[name])
        while todo:
            n = todo.pop()
            if n not in seen:
                seen.add(n)
                todo.extend(direct[n])
        closure[name] = seen
    return closure


class SmokeProject:
    """A committed copy of the project on the smoke profile; ``repro(stage)`` builds a stage and its upstream.

    Parameters
    ----------
    root
        The copy's folder (created; its parent must not hold a ``shared/`` folder).
    source
        The project to copy (this checkout).
    """

    def __init__(self, root: Path, source: Path = PROJECT_ROOT):
        self.root = root
        self.stages = load_dvc()[1]
        self.upstream = _upstream(self.stages)
        self.done: set[str] = set()
        self.failed: dict[str, str] = {}
        #: Wall-clock seconds of each ``dvc repro`` call, by target (``""``: the whole pipeline).
        self.repro_s: dict[str, float] = {}
        root.mkdir(parents=True)
        for rel in project_files(source):
            dst = root / rel
            dst.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(source / rel, dst, follow_symlinks=False)
        self.run(["git", "init", "-q"])
        self.run(["git", "config", "user.name", "smoke test"])
        self.run(["git", "config", "user.email", "smoke@example.invalid"])
        self.run(["git", "add", "-A"])
        self.run(["git", "commit", "-q", "--no-verify", "-m", "fresh copy for the smoke pipeline"])
        self.run(["python", "-m", "analysis.params", "--set-profile", "smoke"])

    @property
    def env(self) -> dict[str, str]:
        """The environment of every command in the copy: the venv first on PATH, the copy on PYTHONPATH."""
        env = {k: v for k, v in os.environ.items() if k not in _DROPPED_ENV}
        env.update(
            PATH=f"{VENV_BIN}{os.pathsep}{os.environ.get('PATH', '')}",
            PYTHONPATH=str(self.root),
            MPLBACKEND="Agg",
            DVC_NO_ANALYTICS="1",
            PIP_DISABLE_PIP_VERSION_CHECK="1",
        )
        return env

    def run(self, args: list[str], *, check: bool = True, timeout: float = 600, cwd: Path | None = None):
        """Run ``args`` in the copy (or ``cwd``) with :attr:`env`; raise with the output's tail when it fails."""
        proc = subprocess.run(
            args, cwd=cwd or self.root, env=self.env, capture_output=True, text=True, timeout=timeout, check=False
        )
        if check and proc.returncode != 0:
            raise RuntimeError(f"{' '.join(args)} failed in {self.root}:\n{proc.stdout[-3000:]}\n{proc.stderr[-6000:]}")
        return proc

    def repro(self, stage: str | None = None) -> None:
        """``dvc repro [stage]`` in the copy, once per session; fail the calling test when it (or upstream) failed."""
        target = stage or ""
        if target in self.done or "" in self.done:
            return
        needed = set(self.stages) if stage is None else self.upstream[stage] | {stage}
        broken = sorted(needed & set(self.failed))
        if broken:
            pytest.fail(f"stage {broken[0]} failed earlier in {self.root}:\n{self.failed[broken[0]]}")
        t0 = time.perf_counter()
        proc = self.run(["dvc", "repro", *([stage] if stage else [])], check=False, timeout=REPRO_TIMEOUT_S)
        self.repro_s[target] = time.perf_counter() - t0
        if proc.returncode != 0:
            log = f"{proc.stdout[-4000:]}\n{proc.stderr[-6000:]}"
            # blame the stage dvc was running when it stopped (dvc prints "Running stage '<name>':")
            running = [ln.split("'")[1] for ln in proc.stdout.splitlines() if ln.startswith("Running stage '")]
            self.failed[running[-1] if running else target or "pipeline"] = log
            if stage is not None:
                self.failed.setdefault(stage, log)
            pytest.fail(f"dvc repro {target} failed in {self.root} after {self.repro_s[target]:.0f} s:\n{log}")
        self.done |= needed if stage is None else self.upstream[stage] | {stage}
        if stage is None:
            self.done.add("")


_PROJECTS: dict[tuple[str, str], SmokeProject] = {}


def smoke_project_at(tmp_path_factory: pytest.TempPathFactory, folder: str) -> SmokeProject:
    """The session's copy in ``<basetemp>/<folder>`` (a relative path), created on first use."""
    key = (str(tmp_path_factory.getbasetemp()), folder)
    if key not in _PROJECTS:
        _PROJECTS[key] = SmokeProject(tmp_path_factory.getbasetemp() / folder)
    return _PROJECTS[key]
