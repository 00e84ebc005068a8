"""Process memory policy: keep freed memory for reuse instead of handing it back at once.

Why: on virtual machines that return freed guest memory to the host (free-page reporting, as on
the 2-core machines this project is measured on), touching that memory again costs a host page
fault.  Measured with ``np.ones`` of 1 GiB: 0.27 s right after the previous GiB was freed, 8.0 s
five seconds later and 16.4 s twenty seconds later, against 0.16 s for memory the process kept.
glibc gives every block above its mmap threshold (at most 32 MB) back to the kernel the moment
it is freed, so a job that factorises, frees and factorises again, or allocates a few hundred MB
per sweep speed, pays this again and again.

:func:`keep_freed_memory` makes glibc's malloc serve every block from its heap
(``M_MMAP_MAX = 0``) and never trim it (``M_TRIM_THRESHOLD`` unlimited): freed memory stays
mapped and is reused, and the resident size stays near the peak until the process ends.
``cranktrain run`` and its local Dask workers use it; the single-stage commands keep glibc's
default, since their largest cases run close to the machine's memory.  :func:`reusable_bytes`
is what the process holds free that way (the solver's memory check counts it as available).

Written here because it is two ``mallopt`` calls and one ``mallinfo2`` call through ctypes; no
library offers it.  Without glibc both functions do nothing.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import functools

#: mallopt parameters (glibc malloc.h)
_M_TRIM_THRESHOLD = -1
_M_MMAP_MAX = -4

#: Environment of new processes (e.g. Dask workers) with the same policy (glibc tunables read at
#: start-up).
KEEP_FREED_MEMORY_ENV = {"MALLOC_MMAP_MAX_": "0", "MALLOC_TRIM_THRESHOLD_": str(2**62)}


class _MallInfo2(ctypes.Structure):
    _fields_ = [
        (name, ctypes.c_size_t)
        for name in (
            "arena",
            "ordblks",
            "smblks",
            "hblks",
            "hblkhd",
            "usmblks",
            "fsmblks",
            "uordblks",
            "fordblks",
            "keepcost",
        )
    ]


@functools.cache
def _libc():
    name = ctypes.util.find_library("c")
    if name is None:
        return None
    try:
        libc = ctypes.CDLL(name)
        libc.mallopt  # noqa: B018 - glibc (or compatible) only
    except (OSError, AttributeError):
        return None
    return libc


def keep_freed_memory() -> bool:
    """Keep memory this process frees for its own reuse (see the module docstring); True when
    the C library took the settings."""
    libc = _libc()
    if libc is None:
        return False
    # the size_t trim threshold takes -1 as "unlimited"
    return bool(libc.mallopt(_M_MMAP_MAX, 0)) and bool(libc.mallopt(_M_TRIM_THRESHOLD, -1))


def reusable_bytes() -> int:
    """Free memory held in this process's malloc heap [bytes] (0 when unknown)."""
    libc = _libc()
    if libc is None or not hasattr(libc, "mallinfo2"):
        return 0
    libc.mallinfo2.restype = _MallInfo2
    return int(libc.mallinfo2().fordblks)
