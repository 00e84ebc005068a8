"""Process memory policy: small pages for NumPy arrays, and freed memory kept for reuse.

Why: on virtual machines that hand freed guest memory back to the host (free-page reporting,
as on the 2-core machines this project is measured on), memory the guest no longer holds costs
a host page fault when it is first touched: touching 1 GiB blocks one after the other in a
fresh process is fast for the first few GiB (free memory the guest still held), then tens of
times slower; memory this process kept after freeing it is as fast as the first.

:func:`keep_freed_memory` makes glibc's malloc serve every block from its heap
(``M_MMAP_MAX = 0``) and never trim it (``M_TRIM_THRESHOLD`` unlimited): freed memory stays
mapped and is reused, and the resident size stays near the peak until the process ends
(glibc's default hands every block above its mmap threshold, at most 32 MB, back to the kernel
the moment it is freed, so a job that factorises, frees and factorises again pays twice).
``cranktrain run`` and its local Dask workers use it; the single-stage commands keep glibc's
default, since their largest cases run close to the machine's memory.  :func:`reusable_bytes`
is what the process holds free that way (the solver's memory check counts it as available);
:func:`release_freed_memory` hands it back when a local Dask cluster is started.

:func:`avoid_huge_pages`: NumPy asks for transparent huge pages (``madvise(MADV_HUGEPAGE)``)
for every array above 4 MB.  A huge page needs 2 MB of contiguous free memory, which the guest
rarely holds, so such requests take the slow path above: ``np.ones`` of 1 GiB was tens of
times slower with huge pages than with small pages (``NUMPY_MADVISE_HUGEPAGE=0``), and a whole
``cranktrain run`` of the three-cylinder engine at standard fidelity about a tenth slower.
Every ``cranktrain`` command turns the request off; local Dask workers get the same setting.

Written here because it is two ``mallopt`` calls, one ``mallinfo2`` call through ctypes and one
NumPy switch; no library offers it.  Without glibc the malloc functions do nothing.
"""

from __future__ import annotations

import ctypes
import functools

#: mallopt parameters (glibc malloc.h)
_M_TRIM_THRESHOLD = -1
_M_MMAP_MAX = -4

#: Environment of new processes (e.g. Dask workers) with the same policy (glibc tunables and
#: NumPy's huge-page switch, read at start-up).
WORKER_MEMORY_ENV = {
    "MALLOC_MMAP_MAX_": "0",
    "MALLOC_TRIM_THRESHOLD_": str(2**62),
    "NUMPY_MADVISE_HUGEPAGE": "0",
}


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
    import ctypes.util  # imports subprocess (30 ms): only for the malloc functions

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


def avoid_huge_pages() -> bool:
    """Stop NumPy from asking for transparent huge pages for its large arrays (see the module
    docstring); True when this NumPy has the switch, or when NumPy is not imported yet (it then
    reads ``NUMPY_MADVISE_HUGEPAGE=0`` at import: a command that never needs NumPy does not
    pay for importing it)."""
    import os
    import sys

    if "numpy" not in sys.modules:
        os.environ["NUMPY_MADVISE_HUGEPAGE"] = "0"
        return True
    import numpy as np

    core = getattr(np, "_core", None) or np.core
    switch = getattr(core.multiarray, "_set_madvise_hugepage", None)
    if switch is None:
        return False
    switch(False)
    return True


def release_freed_memory() -> bool:
    """Hand the free memory of this process's malloc heap back to the kernel now
    (``malloc_trim(0)``), e.g. before other processes need it; True when glibc released some.

    A process under :func:`keep_freed_memory` holds its peak: 6.8 GB after the FE stages of a
    standard-fidelity run.  Memory just freed is still backed by the host for a few seconds,
    so processes started right after get it at the fast first-touch rate instead of the slow
    one (the two fresh workers of the durability sweep of such runs were measured faster with
    the memory released than without).
    """
    libc = _libc()
    if libc is None or not hasattr(libc, "malloc_trim"):
        return False
    return bool(libc.malloc_trim(0))


def reusable_bytes() -> int:
    """Free memory held in this process's malloc heap [bytes] (0 when unknown)."""
    libc = _libc()
    if libc is None or not hasattr(libc, "mallinfo2"):
        return 0
    libc.mallinfo2.restype = _MallInfo2
    return int(libc.mallinfo2().fordblks)
