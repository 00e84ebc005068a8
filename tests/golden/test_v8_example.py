"""``cranktrain run v8``: the bundled 90° cross-plane V8 through the whole chain (rigid, FE
modes, reduction, flexible dynamics with two rods on each crankpin, durability, report).

Its balance against the textbook closed forms: ``tests/analytic/test_v_engine_balance.py``
(default suite); this end-to-end run is long and runs with ``-m slow``.  The three-cylinder run covers the chain in the
default suite (``tests/golden/test_pipeline_examples.py``).
"""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr

from cranktrain.cli.main import main


@pytest.mark.slow
def test_v8_run_end_to_end(tmp_path):
    from cranktrain.flex.reduction.rbody_file import read_reduced_body

    out = tmp_path / "v8"
    assert main(["run", "v8", "-o", str(out), "-q"]) == 0
    for name in (
        "rigid.nc",
        "modes.nc",
        "crankshaft.rbody.h5",
        "dynamics.nc",
        "durability.nc",
        "safety_factor.pvd",
        "bearings.nc",
        "report.html",
    ):
        assert (out / name).stat().st_size > 0, name
    rigid = xr.load_dataset(out / "rigid.nc")
    assert rigid.sizes["cylinder"] == 8
    # the reduced body of the four-pin crankshaft as stiff as its FE model (measured at draft:
    # 0.03-0.53 % on the first five elastic modes)
    modes = xr.load_dataset(out / "modes.nc")
    elastic = modes["frequency"].values[modes["mode_type"].values != "rigid-body"]
    rb = read_reduced_body(out / "crankshaft.rbody.h5", recovery=False, stress_nodes=[])
    np.testing.assert_allclose(rb.frequencies[6:11], elastic[:5], rtol=0.01)
    assert [i.name for i in rb.interfaces if i.name.startswith("pin")] == [
        "pin_1",
        "pin_2",
        "pin_3",
        "pin_4",
    ]
    dur = xr.load_dataset(out / "durability.nc")
    rpm = dur["speed_rpm"].values
    assert np.all(np.diff(rpm) > 0)  # each sweep speed once
    assert np.isfinite(dur.attrs["min_safety_factor"])
    assert np.isfinite(dur.attrs["min_safety_factor_error"])
    assert dur.attrs["verdict"] in ("PASS", "FAIL", "NOT CONVERGED")
    # the example's [bearings]: five mains and eight big ends (two on each crankpin)
    brg = xr.load_dataset(out / "bearings.nc")
    assert brg.sizes["bearing"] == 13
    assert np.all(np.isfinite(brg["min_film_thickness"].values))
