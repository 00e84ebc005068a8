"""Loops compiled with numba, for the few kernels NumPy cannot vectorise well (sequential
algorithms, long chains of scalar arithmetic per point).

:func:`jit` leaves the function as written and compiles it on its first call, so importing a
module that holds one costs nothing (not even numba's import) and the compiled code is
cached on disk by numba for the next process.
"""

from __future__ import annotations

import functools
from collections.abc import Callable


def jit(func: Callable) -> Callable:
    """`func` compiled by ``numba.njit`` on its first call (once per process, cached on disk)."""

    @functools.cache
    def compiled():
        import numba

        return numba.njit(cache=True)(func)

    @functools.wraps(func)
    def call(*args):
        return compiled()(*args)

    return call
