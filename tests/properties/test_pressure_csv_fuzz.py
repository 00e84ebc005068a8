"""Random CSV content either loads as a pressure trace or raises PressureDataError (issue 2)."""

from __future__ import annotations

import math
import tempfile
from pathlib import Path

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from cranktrain.core.pressure_trace import read_pressure_csv
from cranktrain.errors import PressureDataError

_cell = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.integers(-1000, 1000).map(str),
    st.sampled_from(["", "nan", "-inf", "1e999", "abc", "1,5", "0x10", "#", "  ", "1_0", "١٢"]),
    st.text(max_size=6),
)
_row = st.lists(_cell, min_size=0, max_size=4).map(lambda cells: ",".join(cells))


def _near_valid(n: int, start: float, stretch: float, edits: list[tuple[int, str]]) -> str:
    """A cycle of ``n`` evenly spaced angles from ``start`` [deg], stretched, with some rows replaced."""
    rows = [f"{start + k * 720 / n * stretch},{1 + k}" for k in range(n)]
    for k, cell in edits:
        rows[k % n] = cell
    return "\n".join(rows)


_text = st.one_of(
    st.lists(_row, max_size=30).map("\n".join),
    st.text(max_size=200),
    st.builds(
        _near_valid,
        st.integers(8, 60),
        st.floats(-720, 720),
        st.floats(0.4, 1.2),
        st.lists(st.tuples(st.integers(0, 59), _row), max_size=3),
    ),
)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(text=_text, two_stroke=st.booleans())
def test_random_csv_loads_or_raises_pressure_data_error(text, two_stroke):
    cycle = 2 * math.pi if two_stroke else 4 * math.pi
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "p.csv"
        path.write_text(text, encoding="utf-8", errors="surrogatepass")
        try:
            trace = read_pressure_csv(path, cycle)
        except PressureDataError as exc:
            assert "\n" not in str(exc)
            return
    # a trace that loads is sorted, finite, non-negative and inside one cycle
    assert trace.alpha.size >= 8
    assert np.all(np.diff(trace.alpha) > 0)
    assert trace.alpha[0] >= -cycle / 2 and trace.alpha[-1] < cycle / 2
    assert np.all(np.isfinite(trace.pressure)) and np.all(trace.pressure >= 0)
    assert np.all(np.isfinite(trace(np.linspace(-10, 10, 7))))
