"""The allocator setting of CPU training loops (analysis.allocator)."""

from __future__ import annotations

import platform
import subprocess
import sys

import pytest

from analysis.allocator import MAX_PORTABLE_MMAP_THRESHOLD_BYTES, allocator_setting, retain_freed_memory

glibc_only = pytest.mark.skipif(
    platform.system() != "Linux" or platform.libc_ver()[0] != "glibc", reason="mallopt is glibc's"
)

# Allocates 64 blocks of 1 MiB, frees them, allocates them again and prints the minor page faults of the
# second round. Under glibc's defaults the first round is mmapped and unmapped, and the second round grows
# the heap with fresh pages; with the freed memory retained the second round reuses the first round's pages.
_PROBE = """
import resource, sys
import numpy as np
from analysis.allocator import retain_freed_memory
if sys.argv[1] == "retain":
    assert retain_freed_memory()
def round_():
    return [np.ones(1 << 17) for _ in range(64)]   # 64 x 1 MiB, every page written
blocks = round_(); del blocks
f0 = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
blocks = round_()
print(resource.getrusage(resource.RUSAGE_SELF).ru_minflt - f0)
"""


def _second_round_faults(mode: str) -> int:
    out = subprocess.run([sys.executable, "-c", _PROBE, mode], capture_output=True, text=True, check=True)
    return int(out.stdout.strip())


@glibc_only
def test_retained_memory_is_reused_without_page_faults():
    default, retained = _second_round_faults("default"), _second_round_faults("retain")
    pages = 64 * (1 << 20) // 4096
    assert default > pages // 2, "the probe must show the default's fresh pages, else it tests nothing"
    assert retained < pages // 20


@glibc_only
def test_setting_is_applied_once_and_reported():
    assert retain_freed_memory() is True
    assert retain_freed_memory() is True
    assert allocator_setting() == "glibc mallopt: mmap threshold 32 MiB, trim threshold 128 MiB"


@pytest.mark.parametrize(
    "mmap, trim, match",
    [
        (0, 1 << 30, "mmap_threshold_bytes"),
        (MAX_PORTABLE_MMAP_THRESHOLD_BYTES + 1, 1 << 30, "mmap_threshold_bytes"),
        (1 << 20, 1 << 10, "trim_threshold_bytes"),
    ],
)
def test_bad_thresholds_are_refused(mmap, trim, match):
    with pytest.raises(ValueError, match=match):
        retain_freed_memory(mmap, trim)
