"""Freed memory kept in the process heap between cell problems (glibc's malloc; elsewhere nothing is done).

Why: a 1024^2 Reynolds cell allocates about 650 MB and frees it at the end (the Cholesky factor alone is
300 MB; at 2048^2 a cell faults in 3.7 GB).  glibc serves blocks above its mmap threshold (dynamic, at most
32 MB by default) with fresh mappings and hands them back to the kernel on free, and it gives the free top of
its heap back too, so the next cell faults every page in again -- at 4-9 us a fault on this virtual machine.
Measured with cells of one gap in a row in one process (one core; the contact gaps of the Reynolds benchmark's
construction, A/A0 = 0.11):

=======================================  =================  ==================  =======================
glibc setting                            1024^2: faults      1024^2: wall        2048^2: faults / wall
=======================================  =================  ==================  =======================
default                                  125 000 - 220 000   1.97 - 2.31 s       925 000 / 17.6 s
trim threshold 2 GiB only                217 000             2.14 - 2.20 s
mmap threshold 1 GiB only                139 000             2.02 - 2.07 s
both of those                            0 - 4               1.71 - 2.09 s       358 000 - 488 000 / 14.6 - 15.7 s
mmap 2 GiB, never trim (this module)     0 - 4               1.67 - 1.88 s       136 000 / 12.7 s, then 3 / 11.7 s
=======================================  =================  ==================  =======================

(1024^2: medians of the second to seventh calls, alternating processes, over a noisy hour; in quieter moments
the default read 2.05-2.13 s against 1.67-1.75 s for this module's setting.)  Peak memory is the same or a little higher: 912-928
MB against 871 MB at 1024^2, 3.28 GB against 3.12 GB at 2048^2.  What is kept is what the next cell reuses.

What :func:`retain_freed_memory` sets, once per process (``mallopt``): blocks up to :data:`MMAP_THRESHOLD`
(2 GiB less a byte, the most ``mallopt`` takes) come from the heap, and the heap's free memory is not given back
(:data:`TRIM_THRESHOLD` = -1, which mallopt(3) documents as "disables trimming completely").  So a process keeps
its peak heap; larger blocks (the factors of 4096^2 cells) are still mapped and unmapped as before.  Results do not
depend on it.  It is a process-wide setting, so the program chooses it (:mod:`homog.runtime`): where the program
opted in, :class:`homog.reynolds.ReynoldsCell` calls it before its first factorisation; a process that must hand
memory back to the system between cells calls ``retain_freed_memory(False)`` first, which also keeps later
automatic calls from changing it.
"""
from __future__ import annotations

import ctypes
import sys

__all__ = ["retain_freed_memory", "MMAP_THRESHOLD", "TRIM_THRESHOLD"]

MMAP_THRESHOLD = (1 << 31) - 1  # bytes: blocks below 2 GiB from the heap (the most mallopt takes, an int)
TRIM_THRESHOLD = -1  # glibc: -1 = never give the heap's free top back (mallopt(3))
_GLIBC_DEFAULT = 128 * 1024  # glibc's initial mmap and trim thresholds
_M_TRIM_THRESHOLD, _M_MMAP_THRESHOLD = -1, -3  # from glibc's malloc.h

_state = None  # None: not yet set; True / False: what the process runs with


def _mallopt():
    if not sys.platform.startswith("linux"):
        return None
    try:
        libc = ctypes.CDLL(None)
        f = libc.mallopt
        libc.gnu_get_libc_version  # noqa: B018 - glibc only (musl has no mallopt thresholds)
    except (OSError, AttributeError):
        return None
    f.argtypes, f.restype = [ctypes.c_int, ctypes.c_int], ctypes.c_int
    return f


def retain_freed_memory(enable=None) -> bool:
    """Keep freed blocks in the heap for reuse (``enable=True``) or set glibc's initial thresholds again
    (``enable=False``: 128 kB each, fixed -- glibc's own dynamic raising of the mmap threshold stays off once any
    threshold is set).  ``None`` (what an opted-in solve calls, homog.runtime): enable, unless the process already
    chose.

    Returns True when the retaining thresholds are in effect.  Anywhere but glibc it does nothing and
    returns False."""
    global _state
    if enable is None:
        if _state is not None:
            return _state
        enable = True
    elif not isinstance(enable, (bool, int)) or enable not in (0, 1):
        raise ValueError(f"enable = {enable!r}; allowed: True, False or None")
    f = _mallopt()
    if f is None:
        _state = False
        return False
    mmap, trim = (MMAP_THRESHOLD, TRIM_THRESHOLD) if enable else (_GLIBC_DEFAULT, _GLIBC_DEFAULT)
    ok = bool(f(_M_MMAP_THRESHOLD, mmap)) and bool(f(_M_TRIM_THRESHOLD, trim))
    _state = bool(enable) and ok
    return _state
