"""The synthetic cohort's data tables (``analysis/synth/data/*.yaml``), read and checked.

The building dimensions, the CHAMP course layouts, the classroom furniture, the renderer's materials and
the published gait curves live in YAML files beside this module, each number with its source as a
comment or field. This module reads them and checks their shape; a malformed table raises
:class:`analysis.io.DataFormatError` naming the file, the place in it and what was expected.

YAML numbers are read by Python's ``float``/``int`` from their decimal text, so a value written as
Python writes it (``repr``) loads as exactly the same float; integers stay integers.

Examples
--------
>>> tables = load_table("buildings.yaml")
>>> sorted(tables["buildings"])
['A', 'B', 'C', 'D']
>>> number(0.25, "t.yaml", "x"), number(3, "t.yaml", "n", integer=True)
(0.25, 3)
>>> number_range([0.15, 0.1], "t.yaml", "riser_m")
Traceback (most recent call last):
...
analysis.io.errors.DataFormatError: t.yaml: riser_m: expected [lo, hi] with lo <= hi, found [0.15, 0.1]
"""

from __future__ import annotations

import functools
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import yaml

from ..io.errors import DataFormatError

__all__ = ["DATA_DIR", "load_table", "mapping", "number", "number_range", "numbers"]

#: Folder of the synthetic cohort's tables (shipped as package data).
DATA_DIR: Path = Path(__file__).with_name("data")


@functools.cache
def _read(path: Path) -> Any:
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise DataFormatError(path, "file", "a readable YAML table", str(exc)) from exc
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise DataFormatError(path, "file", "valid YAML", str(exc).replace("\n", " ")) from exc


def load_table(name: str | Path) -> dict:
    """The top-level mapping of a table (``name`` relative to :data:`DATA_DIR`, or a path); cached, do not modify."""
    path = Path(name) if Path(name).is_absolute() else DATA_DIR / name
    return mapping(_read(path), path, "top level")


def _display(path: str | Path) -> str:
    p = Path(path)
    return p.name if p.is_absolute() else str(path)


def mapping(value: Any, path: str | Path, where: str, keys: tuple[str, ...] = ()) -> dict:
    """``value`` as a mapping with string keys that holds at least ``keys``."""
    if not isinstance(value, Mapping) or not all(isinstance(k, str) for k in value):
        raise DataFormatError(_display(path), where, "a mapping with string keys", type(value).__name__)
    missing = [k for k in keys if k not in value]
    if missing:
        raise DataFormatError(_display(path), where, f"keys {list(keys)}", f"no {missing}")
    return dict(value)


def number(value: Any, path: str | Path, where: str, *, integer: bool = False) -> float | int:
    """``value`` unchanged when it is a number (an integer when ``integer``): an int stays an int, so
    ``3`` and ``3.0`` keep their types; booleans and strings are refused."""
    ok = isinstance(value, int) if integer else isinstance(value, (int, float))
    if not ok or isinstance(value, bool):
        raise DataFormatError(_display(path), where, "an integer" if integer else "a number", repr(value))
    return value


def numbers(value: Any, path: str | Path, where: str, n: int | None = None, *, integer: bool = False) -> tuple:
    """``value`` as a tuple of numbers (exactly ``n`` of them when given)."""
    if not isinstance(value, (list, tuple)) or (n is not None and len(value) != n):
        raise DataFormatError(_display(path), where, f"a list of {n if n is not None else 'some'} numbers", repr(value))
    return tuple(number(v, path, f"{where}[{i}]", integer=integer) for i, v in enumerate(value))


def number_range(value: Any, path: str | Path, where: str, *, integer: bool = False) -> tuple:
    """``value`` as a ``(lo, hi)`` tuple with ``lo <= hi``."""
    lo, hi = numbers(value, path, where, 2, integer=integer)
    if lo > hi:
        raise DataFormatError(_display(path), where, "[lo, hi] with lo <= hi", repr(list(value)))
    return lo, hi
