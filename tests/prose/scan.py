"""Numbers with a result unit in prose (notebook markdown, README, docs) that are not inputs (not a test module).

A number followed by a unit of a result (%, deg, m, s, ...) in prose is either an *input* (a parameter in
``params.yaml``, a dissertation value from ``analysis/reference/dissertation_values.yaml`` or one of its
quotes, or a published figure listed in ``tests/prose/inputs.yaml`` with its source) or a *run result*
typed by hand, which goes stale. Run results reach prose only through code.
"""

from __future__ import annotations

import json
import re
from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[2]

#: Units of results: a number followed by one of these is checked.
UNITS = r"(?:%|percent\b|percentage points?\b|pp\b|deg\b|degrees?\b|°|m\b|cm\b|mm\b|s\b|ms\b|seconds?\b|min\b|minutes?\b|Hz\b|px\b|N m/rad\b)"
NUMBER = r"(?<![\w.])[-+−]?\d+(?:[.,]\d+)?"
#: A number (or a range "a to b", "a-b", "a / b") with its unit.
PATTERN = re.compile(rf"({NUMBER}(?:\s*(?:to|-|–|/|and|or|vs\.?)\s*{NUMBER})*)\s?({UNITS})")
_NUM = re.compile(NUMBER)


@dataclass(frozen=True)
class Hit:
    file: str
    where: str
    text: str
    numbers: tuple[float, ...]


def _floats(text: str) -> tuple[float, ...]:
    out = []
    for m in _NUM.finditer(text):
        try:
            out.append(abs(float(m.group(0).replace("−", "-").replace(",", ""))))
        except ValueError:
            continue
    return tuple(out)


def _walk_numbers(obj) -> Iterator[float]:
    if isinstance(obj, bool):
        return
    if isinstance(obj, (int, float)):
        yield abs(float(obj))
    elif isinstance(obj, dict):
        for k, v in obj.items():
            yield from _walk_numbers(k) if isinstance(k, (int, float)) else iter(())
            yield from _walk_numbers(v)
    elif isinstance(obj, list):
        for v in obj:
            yield from _walk_numbers(v)
    elif isinstance(obj, str):
        yield from _floats(obj)


def input_numbers(root: Path = ROOT) -> set[float]:
    """Every number that is an input: parameters (all profiles, and their comments) and the dissertation's values."""
    nums: set[float] = set()
    params_text = (root / "params.yaml").read_text(encoding="utf-8")
    nums |= set(_walk_numbers(yaml.safe_load(params_text)))
    ref = yaml.safe_load((root / "analysis/reference/dissertation_values.yaml").read_text(encoding="utf-8"))
    for v in ref["values"]:
        nums |= set(_walk_numbers({k: v.get(k) for k in ("value", "sd", "quote", "also_quote", "derived")}))
    # derived forms of an input: a fraction shown as a percentage, seconds shown as milliseconds
    nums |= {round(x * 100, 6) for x in list(nums) if x <= 1} | {round(x * 1000, 6) for x in list(nums) if x < 10}
    # the confidence level of a test at level alpha: 1 - alpha (95 %) and, for TOST, 1 - 2 alpha (90 %)
    nums |= {round((1 - x) * 100, 6) for x in list(nums) if 0 < x < 0.5}
    nums |= {round((1 - 2 * x) * 100, 6) for x in list(nums) if 0 < x < 0.5}
    return nums


def prose_blocks(root: Path = ROOT) -> Iterator[tuple[str, str, str]]:
    """``(file, place, text)`` of every notebook markdown cell, the README, every doc and ``params.yaml``'s comments."""
    for nb in sorted((root / "notebooks").glob("*.ipynb")):
        cells = json.loads(nb.read_text(encoding="utf-8"))["cells"]
        for i, c in enumerate(cells):
            if c["cell_type"] == "markdown":
                yield nb.relative_to(root).as_posix(), f"cell {i}", "".join(c["source"])
    for md in [root / "README.md", *sorted((root / "docs").glob("*.md"))]:
        yield md.relative_to(root).as_posix(), "text", md.read_text(encoding="utf-8")
    lines = (root / "params.yaml").read_text(encoding="utf-8").splitlines()
    yield "params.yaml", "comments", "\n".join(line.split("#", 1)[1] for line in lines if "#" in line)


#: A region of a document that states published values or parameters with their sources (an allow-list in place).
INPUT_REGION = re.compile(r"<!-- prose-inputs:.*?-->.*?<!-- /prose-inputs -->", re.S)


def _strip_code(text: str) -> str:
    text = INPUT_REGION.sub(" ", text)
    text = re.sub(r"```.*?```", " ", text, flags=re.S)
    text = re.sub(r"`[^`]*`", " ", text)
    return re.sub(r"\$[^$]*\$", " ", text)  # math


def scan(blocks: Iterable[tuple[str, str, str]], allowed_numbers: set[float], allowed_phrases: dict) -> list[Hit]:
    """Every number-with-unit in ``blocks`` whose numbers are not all inputs and whose phrase is not allowed."""
    hits = []
    for file, where, text in blocks:
        phrases = allowed_phrases.get(file, {})
        for line in _strip_code(text).splitlines():
            for m in PATTERN.finditer(line):
                nums = _floats(m.group(1))
                if all(round(x, 6) in allowed_numbers for x in nums):
                    continue
                if any(m.group(0) in p and p in line for p in phrases):
                    continue
                hits.append(Hit(file, where, m.group(0), nums))
    return hits


def allowed_inputs(root: Path = ROOT) -> dict:
    """``tests/prose/inputs.yaml``: file -> {phrase: why it is an input}."""
    data = yaml.safe_load((root / "tests/prose/inputs.yaml").read_text(encoding="utf-8")) or {}
    return {f: dict(v or {}) for f, v in data.items()}
