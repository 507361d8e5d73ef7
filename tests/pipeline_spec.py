"""Helpers for reading dvc.yaml in tests (not a test module)."""

from __future__ import annotations

import ast
import re
from dataclasses import dataclass
from pathlib import Path

import yaml

from analysis.paths import PROJECT_ROOT

KERNEL = "prosthesis-study"
PARAMS_CALL = re.compile(r"\$\(python -m analysis\.params (\w+)\)")


@dataclass
class Stage:
    name: str
    cmd: str
    deps: list[str]
    params: list[str]
    outs: list[str]
    metrics: list[str]

    @property
    def notebook(self) -> str | None:
        m = re.search(r"papermill\s+(\S+\.ipynb)", self.cmd)
        return m.group(1) if m else None

    @property
    def section(self) -> str | None:
        m = PARAMS_CALL.search(self.cmd)
        return m.group(1) if m else None

    @property
    def all_outputs(self) -> list[str]:
        return self.outs + self.metrics


def _names(entries) -> list[str]:
    out = []
    for e in entries or []:
        out.append(next(iter(e)) if isinstance(e, dict) else e)
    return out


def _lookup(dotted: str, variables: dict):
    value = variables
    for part in dotted.split("."):
        value = value[part]
    return value


def _substitute(obj, variables: dict):
    """DVC-style ``${name}`` / ``${a.b}`` interpolation in strings, lists and dicts."""
    if isinstance(obj, str):
        return re.sub(r"\$\{([\w.]+)\}", lambda m: str(_lookup(m.group(1), variables)), obj)
    if isinstance(obj, list):
        return [_substitute(v, variables) for v in obj]
    if isinstance(obj, dict):
        return {_substitute(k, variables): _substitute(v, variables) for k, v in obj.items()}
    return obj


def _stage(name: str, s: dict, variables: dict) -> Stage:
    s = _substitute(s, variables)
    cmd = s["cmd"] if isinstance(s["cmd"], str) else " && ".join(s["cmd"])
    return Stage(
        name, cmd, _names(s.get("deps")), _names(s.get("params")), _names(s.get("outs")), _names(s.get("metrics"))
    )


def load_dvc() -> tuple[dict, dict[str, Stage]]:
    """dvc.yaml's stages, interpolated with params.yaml and ``vars`` (``foreach`` expanded as ``name@key``)."""
    spec = yaml.safe_load((PROJECT_ROOT / "dvc.yaml").read_text())
    variables: dict = dict(yaml.safe_load((PROJECT_ROOT / "params.yaml").read_text()))
    for v in spec.get("vars", []):
        if isinstance(v, dict):
            variables.update(v)
    stages = {}
    for name, s in spec["stages"].items():
        if "foreach" in s:
            items = s["foreach"]
            if isinstance(items, str):
                items = _lookup(items.strip()[2:-1], variables)
            pairs = items.items() if isinstance(items, dict) else ((str(i), i) for i in items)
            for key, item in pairs:
                stages[f"{name}@{key}"] = _stage(f"{name}@{key}", s["do"], {**variables, "key": key, "item": item})
        else:
            stages[name] = _stage(name, s, variables)
    return variables, stages


def notebook_stages() -> dict[str, Stage]:
    return {n: s for n, s in load_dvc()[1].items() if s.notebook}


def analysis_modules_used(notebook: Path) -> set[str]:
    """Files of the analysis package a notebook uses, following imports transitively."""
    import nbformat

    nb = nbformat.read(notebook, as_version=4)
    source = "\n".join(c.source for c in nb.cells if c.cell_type == "code")
    todo = _imports(ast.parse(source), package=None)
    seen: set[str] = set()
    while todo:
        mod = todo.pop()
        path = _module_file(mod)
        if path is None or path in seen:
            continue
        seen.add(path)
        pkg = mod if path.endswith("__init__.py") else mod.rpartition(".")[0]
        todo |= _imports(ast.parse((PROJECT_ROOT / path).read_text()), package=pkg)
        # importing a.b.c runs a/__init__ and a/b/__init__
        parts = mod.split(".")
        for i in range(1, len(parts)):
            todo.add(".".join(parts[:i]))
    return seen


def _module_file(mod: str) -> str | None:
    if not mod.startswith("analysis"):
        return None
    base = PROJECT_ROOT / Path(*mod.split("."))
    for cand in (base.with_suffix(".py"), base / "__init__.py"):
        if cand.is_file():
            return cand.relative_to(PROJECT_ROOT).as_posix()
    return None


def _imports(tree: ast.AST, package: str | None) -> set[str]:
    mods: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            mods |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            if node.level and package:
                base = package.split(".")
                base = base[: len(base) - (node.level - 1)]
                root = ".".join(base + ([node.module] if node.module else []))
            else:
                root = node.module or ""
            mods.add(root)
            mods |= {f"{root}.{a.name}" for a in node.names}
    return {m for m in mods if m.startswith("analysis")}
