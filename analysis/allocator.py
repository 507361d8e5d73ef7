"""Memory-allocator setting for CPU training loops: keep freed memory in the heap.

A CPU training step allocates and frees the same buffers, each of a megabyte or more, hundreds of times per
epoch: the gathered batch, the noise, and oneDNN's LSTM workspaces and gradients. glibc's ``malloc`` serves
blocks above its *mmap threshold* with fresh ``mmap`` pages and gives them back on ``free``, and it trims the
top of the heap above its *trim threshold*. Either way the next step touches new pages and the kernel
zero-fills every one of them (a minor page fault per 4 KiB). glibc adapts the threshold to the largest
mapped block freed so far. So whether a training process falls into that mode depends on what happened to
be allocated before, and the same loop ran 20-30 % slower in some processes than in others. The slow
processes had about a million more minor faults every two epochs (``benchmarks/bench_coordination.py``).

:func:`retain_freed_memory` fixes both thresholds with ``mallopt`` so that blocks up to
``mmap_threshold_bytes`` are reused from the heap. Up to ``trim_threshold_bytes`` of freed memory then stays
with the process instead of going back to the system. The setting is process-wide and lasts for the
process, because glibc cannot report the adapted value it replaces. On a C library without ``mallopt``
(macOS, musl) it does nothing and returns False.

Examples
--------
>>> applied = retain_freed_memory()
>>> allocator_setting().startswith("glibc") == applied
True
"""

from __future__ import annotations

import ctypes
import platform
import threading

#: ``mallopt`` parameter numbers (glibc ``malloc.h``).
M_TRIM_THRESHOLD = -1
M_MMAP_THRESHOLD = -3

#: The largest mmap threshold every glibc accepts on 64-bit (``HEAP_MAX_SIZE / 2``).
MAX_PORTABLE_MMAP_THRESHOLD_BYTES = 32 << 20

_lock = threading.Lock()
_applied: tuple[int, int] | None = None


def retain_freed_memory(
    mmap_threshold_bytes: int = MAX_PORTABLE_MMAP_THRESHOLD_BYTES, trim_threshold_bytes: int = 128 << 20
) -> bool:
    """Set glibc's mmap and trim thresholds for this process; True if they are now set (idempotent).

    Parameters
    ----------
    mmap_threshold_bytes
        Blocks up to this size come from the heap and are reused after ``free``.
        At most :data:`MAX_PORTABLE_MMAP_THRESHOLD_BYTES`.
    trim_threshold_bytes
        Free memory at the top of the heap is returned to the system only above this size.

    Returns
    -------
    bool
        False where the C library is not glibc or ``mallopt`` refused a value.
    """
    global _applied
    if not 0 < mmap_threshold_bytes <= MAX_PORTABLE_MMAP_THRESHOLD_BYTES:
        raise ValueError(
            f"mmap_threshold_bytes must be in (0, {MAX_PORTABLE_MMAP_THRESHOLD_BYTES}], got {mmap_threshold_bytes}"
        )
    if trim_threshold_bytes < mmap_threshold_bytes:
        raise ValueError(
            f"trim_threshold_bytes ({trim_threshold_bytes}) must be >= mmap_threshold_bytes ({mmap_threshold_bytes})"
        )
    wanted = (int(mmap_threshold_bytes), int(trim_threshold_bytes))
    with _lock:
        if _applied == wanted:
            return True
        if platform.system() != "Linux" or platform.libc_ver()[0] != "glibc":
            return False
        try:
            mallopt = ctypes.CDLL(None).mallopt
        except (OSError, AttributeError):
            return False
        mallopt.argtypes = [ctypes.c_int, ctypes.c_int]
        mallopt.restype = ctypes.c_int
        ok = mallopt(M_MMAP_THRESHOLD, wanted[0]) == 1 and mallopt(M_TRIM_THRESHOLD, wanted[1]) == 1
        _applied = wanted if ok else None
        return ok


def allocator_setting() -> str:
    """The allocator setting in force, in words (for artefacts and reports)."""
    if _applied is None:
        return "C library default"
    return f"glibc mallopt: mmap threshold {_applied[0] >> 20} MiB, trim threshold {_applied[1] >> 20} MiB"
