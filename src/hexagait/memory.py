"""Keep a long run's resident memory flat: large freed blocks go back to the system.

glibc's malloc raises its mmap threshold each time a large mmapped block is
freed, so that later blocks of that size (a training step's 4 MB Q-table
temporaries, its trajectories) come from the heap, which it seldom returns:
a 1,000,000-transition soak grew 7.7 % in resident memory while the arrays
it held grew 2 % (docs/performance.md). Fixing the threshold keeps every
large block mmapped and returned when freed. Python has no interface to
malloc's settings, hence ``ctypes``; elsewhere than glibc this does nothing.

The setting is the process's, not a run's: ``Trainer`` sets it when a run
starts, and it stays for the rest of the process, where every large block
(the user's own too) is mmapped and given back when freed.
"""

from __future__ import annotations

import ctypes
import ctypes.util

M_MMAP_THRESHOLD = -3  # glibc's mallopt parameter
DEFAULT_THRESHOLD_BYTES = 256 * 1024


def fix_mmap_threshold(threshold_bytes: int = DEFAULT_THRESHOLD_BYTES) -> bool:
    """Fix glibc's mmap threshold; True where it was set (Linux with glibc)."""
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6")
        mallopt = libc.mallopt
    except (OSError, AttributeError):
        return False
    return bool(mallopt(M_MMAP_THRESHOLD, int(threshold_bytes)))
