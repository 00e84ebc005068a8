"""Periodic rainflow counting, vectorised over many signals (nodes × planes).

An engine cycle repeats: the stress history over one cycle is a *block* that is applied again
and again.  An ordinary open-sequence count of one block leaves a residue of half cycles and
loses the largest cycle (global maximum to global minimum) whenever the block does not start at
an extremum.  The periodic count used here (ASTM E1049-85 §5.4.4 note, Downing & Socie 1982):

1. rotate each history so that it starts at its global maximum, and append that maximum at the
   end (the block is closed);
2. reduce it to turning points (plateaus collapsed);
3. count with the three-point stack rule; because the sequence starts and ends at its global
   maximum, every cycle closes and the residue is exactly ``[max, min, max]`` — one full cycle
   from the global maximum to the global minimum, counted last.

Counting ``k`` repetitions of a block therefore gives exactly ``k`` times the cycles of one block.

Hand-written, not delegated to ``rainflow`` or pyLife, because those count one signal per call
in a Python/C loop, while a crankshaft assessment needs 10⁴-10⁶ nodes per speed.  The count is
a sequential stack algorithm, so it is one small loop per signal compiled with numba: a NumPy
version stepping all signals along the turning-point index at once was a quarter of a
durability-sweep speed when profiled, this kernel a small fraction of it
(``benchmarks/fatigue.py`` times the whole assessment).
The tests compare the cycles with both packages.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cranktrain.compiled import jit
from cranktrain.errors import FatigueDataError


@dataclass(frozen=True)
class Cycles:
    """Closed cycles of many signals, padded to a common length.

    Attributes
    ----------
    amplitude : ndarray, shape (..., C)
        Cycle amplitudes ``(max - min)/2`` [unit of the signal]; 0 in padding slots.
    mean : ndarray, shape (..., C)
        Cycle means ``(max + min)/2``; 0 in padding slots.
    count : ndarray, shape (..., C)
        Number of cycles per slot: 1 for a counted cycle (times the block repetitions),
        0 for padding.
    """

    amplitude: np.ndarray
    mean: np.ndarray
    count: np.ndarray

    @property
    def n_cycles(self) -> np.ndarray:
        """Number of counted cycles per signal, shape (...)."""
        return self.count.sum(axis=-1)

    def repeated(self, k: float) -> Cycles:
        """The cycles of ``k`` repetitions of the block."""
        return Cycles(self.amplitude, self.mean, self.count * k)


@jit
def _count_cycles(x):  # pragma: no cover - compiled by numba (its Python body is not traced)
    """Periodic rainflow of each row of `x` (n, T): amplitudes and means (n, C), counts (n,).

    Per signal: rotate to the first global maximum and close the block with it; turning points
    (a zero slope takes the previous non-zero one, a leading plateau counts as falling); the
    three-point stack rule, never on a triple holding the start point; the residue
    ``[max, min, max]`` gives the last cycle.
    """
    n, T = x.shape
    points = np.empty((n, T + 1))
    lengths = np.empty(n, dtype=np.int64)
    for i in range(n):
        start = 0
        for j in range(1, T):
            if x[i, j] > x[i, start]:
                start = j
        points[i, 0] = x[i, start]
        L = 1
        last = 0.0  # last non-zero slope
        before = 0.0  # slope of the previous step, after filling
        for k in range(T):
            d = x[i, (start + k + 1) % T] - x[i, (start + k) % T]
            s = 1.0 if d > 0 else (-1.0 if d < 0 else last)
            if d != 0:
                last = s
            if s == 0:
                s = -1.0  # leading plateau at the maximum: the signal can only go down
            if k > 0 and s != before:
                points[i, L] = x[i, (start + k) % T]
                L += 1
            before = s
        points[i, L] = x[i, start]
        lengths[i] = L + 1
    C = lengths.max() // 2 + 1 if n else 1
    amp = np.zeros((n, C))
    mean = np.zeros((n, C))
    ncyc = np.zeros(n, dtype=np.int64)
    stack = np.empty(T + 1)
    for i in range(n):
        top = 0
        k = 0
        for j in range(lengths[i]):
            stack[top] = points[i, j]
            top += 1
            while top >= 4:
                a, b, c = stack[top - 3], stack[top - 2], stack[top - 1]
                if abs(c - b) < abs(b - a):
                    break
                amp[i, k] = 0.5 * abs(b - a)
                mean[i, k] = 0.5 * (a + b)
                k += 1
                stack[top - 3] = c
                top -= 2
        if top != 3 and lengths[i] > 2:
            raise AssertionError("periodic rainflow: residue not closed")
        hi = stack[0]
        lo = stack[1] if top == 3 else hi
        amp[i, k] = 0.5 * (hi - lo)
        mean[i, k] = 0.5 * (hi + lo)
        ncyc[i] = k + 1
    return amp, mean, ncyc


def periodic_rainflow(history: np.ndarray) -> Cycles:
    """Rainflow count of periodic signals (one block each), vectorised over leading axes.

    Parameters
    ----------
    history : array_like, shape (..., T)
        Signals over one period (e.g. nodes × planes × crank angle).  ``T ≥ 2``.

    Returns
    -------
    Cycles
        Amplitudes, means and counts of shape ``(..., C)`` with ``C`` the largest number of
        cycles of any signal; the last counted cycle of each signal is its max-to-min cycle.

    Examples
    --------
    >>> import numpy as np
    >>> theta = np.linspace(0, 2 * np.pi, 72, endpoint=False)
    >>> c = periodic_rainflow(100 + 50 * np.sin(theta))
    >>> float(c.amplitude[c.count > 0][0]), float(c.mean[c.count > 0][0])
    (50.0, 100.0)
    """
    x = np.asarray(history, dtype=float)
    if x.ndim < 1 or x.shape[-1] < 2:
        raise FatigueDataError("a stress history needs at least two samples over the cycle")
    if not np.all(np.isfinite(x)):
        raise FatigueDataError("stress history contains NaN or infinite values")
    lead = x.shape[:-1]
    amp, mean, ncyc = _count_cycles(np.ascontiguousarray(x.reshape(-1, x.shape[-1])))
    used = int(ncyc.max()) if ncyc.size else 1
    count = (np.arange(used)[None, :] < ncyc[:, None]).astype(float)
    shape = (*lead, used)
    return Cycles(
        amplitude=amp[:, :used].reshape(shape),
        mean=mean[:, :used].reshape(shape),
        count=count.reshape(shape),
    )


def miner_damage(cycles: Cycles, sn_curve, correction) -> np.ndarray:
    """Palmgren-Miner damage of the counted cycles, shape ``cycles.count.shape[:-1]``.

    .. math:: D = \\sum_i n_i / N(\\sigma_{ar,i})

    ``sn_curve`` is an :class:`~cranktrain.durability.sn_curve.SNCurve` (at the survival
    probability wanted) and ``correction`` a mean-stress correction from
    :mod:`cranktrain.durability.mean_stress`.
    """
    sar = correction.equivalent_amplitude(cycles.amplitude, cycles.mean)
    return cycle_sum(cycles.count * sn_curve.damage_per_cycle(sar))


def cycle_sum(x: np.ndarray) -> np.ndarray:
    """Sum over the last (cycle) axis in slot order, one slot at a time.

    Unlike ``np.sum`` (pairwise summation, whose grouping depends on the axis length), the
    result does not depend on how many zero padding slots follow the counted cycles, so a node
    gets bit-identical damage whether it is assessed alone or in a chunk with other nodes.
    """
    x = np.asarray(x)
    total = np.zeros(x.shape[:-1], dtype=np.result_type(x.dtype, float))
    for j in range(x.shape[-1]):
        total += x[..., j]
    return total
