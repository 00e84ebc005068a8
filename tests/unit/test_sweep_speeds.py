"""The speeds of ``cranktrain run``'s sweeps: the operating range at the fidelity's step, both
ends and the rated speed, each once."""

from __future__ import annotations

import numpy as np
import pytest

from cranktrain.spec import example_names, load_engine
from cranktrain.study.fidelity import FIDELITIES
from cranktrain.study.pipeline import sweep_speeds


@pytest.mark.parametrize("name", example_names())
@pytest.mark.parametrize("fidelity", sorted(FIDELITIES))
def test_each_speed_once_with_the_ends_and_rated(name, fidelity):
    e, f = load_engine(name), FIDELITIES[fidelity]
    op = e.operating
    for step in (None, f.durability_step):
        s = sweep_speeds(e, f, step)
        # the v8's 1000 rpm + 100 x 50 rpm (standard) differs from its 6000 rpm end by
        # round-off: it was swept twice
        assert np.all(np.diff(s) > 1e-6 * s[1:]), s * 30 / np.pi
        assert op.speed_min in s and op.speed_max in s and op.rated_speed in s
