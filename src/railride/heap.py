"""Freed memory kept for reuse: glibc's malloc thresholds raised for a whole run.

glibc returns every block of 128 KiB or more to the kernel when it is freed (mmap
threshold) and trims the heap's top past 128 KiB; the next array of that size then
arrives as fresh pages, and on this project's virtual machines each first touch of a page
costs more than the arithmetic done on it: the 64-speed batch of bench_engine.py spent half
its time in page faults (24.7 → 11.9 ms CPU with the thresholds raised; rail inputs per
block 11 → 2.7 ms). `keep_freed_memory` raises both thresholds, as railride.studies does
for its workers (WORKER_MALLOC_TRIM), so the arrays of a run are served from memory it has
already touched; `engine.simulate` calls it once, at its first run. The cost: up to
``limit`` bytes of freed memory stay with the process.
"""

from __future__ import annotations

import ctypes

KEEP_BYTES = 256 * 2**20  # freed blocks up to this size stay with the process
_M_TRIM_THRESHOLD, _M_MMAP_THRESHOLD = -1, -3  # mallopt parameters (glibc malloc.h)


def keep_freed_memory(limit: int = KEEP_BYTES) -> bool:
    """Raise glibc's mmap and trim thresholds to ``limit`` bytes for this process.

    Parameters
    ----------
    limit : int, default KEEP_BYTES
        Blocks below this size come from the heap and freed memory up to it is kept
        (bytes).

    Returns
    -------
    bool
        True when set; False where the C library is not glibc (nothing changed).

    Examples
    --------
    >>> keep_freed_memory() in (True, False)
    True
    """
    try:
        mallopt = ctypes.CDLL(None).mallopt  # the process's own symbols: its C library's
    except (OSError, AttributeError, TypeError):  # not glibc (musl, macOS, Windows)
        return False
    return bool(mallopt(_M_MMAP_THRESHOLD, limit)) and bool(mallopt(_M_TRIM_THRESHOLD, limit))
