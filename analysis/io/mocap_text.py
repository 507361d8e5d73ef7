r"""Text helpers shared by the BVH and ASF/AMC parsers: decoding and fast blocks of numbers.

Private to :mod:`analysis.io.bvh` and :mod:`analysis.io.acclaim`.

Examples
--------
>>> _count_tokens_per_line("1 2 3\n4 5\n").tolist()
[3, 2, 0]
>>> _parse_float_block("1 2\n3", 3).tolist(), _parse_float_block("1 x", 2), _first_bad_token(["1", "nan", "x"])
([1.0, 2.0, 3.0], None, (1, 'nan'))
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence
from pathlib import Path

import numpy as np


def _read_text(path: Path) -> str:
    """Decode a text file: UTF-8 when valid, else Latin-1 (which accepts any byte)."""
    raw = path.read_bytes()
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError:
        return raw.decode("latin-1")


_WHITESPACE = np.zeros(256, dtype=bool)
_WHITESPACE[[9, 10, 11, 12, 13, 32]] = True


def _count_tokens_per_line(block: str) -> np.ndarray:
    """Number of whitespace-separated tokens on each line of ``block`` (vectorised over bytes)."""
    b = np.frombuffer(block.encode("latin-1", errors="replace"), dtype=np.uint8)
    space = _WHITESPACE[b]
    prev_space = np.empty_like(space)
    if b.size:
        prev_space[0] = True
        prev_space[1:] = space[:-1]
    starts = np.flatnonzero(~space & prev_space)
    newlines = np.flatnonzero(b == 10)
    edges = np.concatenate(([0], newlines, [b.size]))
    return np.diff(np.searchsorted(starts, edges))


def _parse_float_block(block: str, expected: int) -> np.ndarray | None:
    """Parse whitespace-separated floats; ``None`` when the block is not exactly ``expected`` finite numbers."""
    if expected == 0:
        return np.zeros(0) if not block.split() else None
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            arr = np.fromstring(block, dtype=np.float64, sep=" ")  # text mode (sep) is not deprecated
        except ValueError:
            return None
    if arr.size != expected or not np.all(np.isfinite(arr)):
        return None
    return arr


def _first_bad_token(tokens: Sequence[str]) -> tuple[int, str] | None:
    """Index and text of the first token that is not a finite number."""
    for i, tok in enumerate(tokens):
        try:
            v = float(tok)
        except ValueError:
            return i, tok
        if not math.isfinite(v):
            return i, tok
    return None
