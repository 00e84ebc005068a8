"""Progress a log file shows (stderr redirected, no terminal): ``cranktrain run``'s stage lines
as each stage starts and ends, the durability sweep's count at a bounded rate, and a local
Dask cluster that closes without shutdown noise (no "Worker process still alive ... killing",
no ``CommClosedError`` tracebacks) while errors logged during the computation still show."""

from __future__ import annotations

import atexit
import logging
import os
import sys
import time

import numpy as np
import pytest
import xarray as xr

from cranktrain import progress
from cranktrain.spec import load_engine
from cranktrain.study import pipeline
from cranktrain.study.stage_cache import dataset_stage


def _fake_stages(names):
    """Stages that each compute a tiny Dataset, saying so on stderr while they compute."""

    def make(name):
        def compute():
            print(f"computing {name}", file=sys.stderr)
            return xr.Dataset({"x": ("i", np.arange(3.0))})

        return lambda ctx: dataset_stage(ctx, name, compute)

    return [(f"title of {n}", make(n)) for n in names]


def _lines(capsys) -> list[str]:
    return [ln for ln in capsys.readouterr().err.splitlines() if ln.strip()]


def test_stage_lines_as_each_stage_starts_and_ends(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(pipeline, "STAGES", _fake_stages(["alpha", "beta"]))
    engine = load_engine("three-cylinder")
    capsys.readouterr()
    ctx = pipeline.run_pipeline(engine, tmp_path, speeds=[300.0])
    lines = _lines(capsys)
    assert lines[0] == "alpha                 started"
    assert lines[1] == "computing alpha"
    assert lines[2].startswith("alpha                  ") and lines[2].endswith(
        " s  " + str(tmp_path / "alpha.nc")
    )
    assert lines[3:5] == ["beta                  started", "computing beta"]
    assert lines[5].endswith(" s  " + str(tmp_path / "beta.nc")) and len(lines) == 6
    # the lines are the run's records, in the same format
    assert [r.name for r in ctx.records] == ["alpha", "beta"]
    assert lines[2] == progress.stage_line(
        "alpha", ctx.records[0].seconds, False, tmp_path / "alpha.nc"
    )
    # rerun: read from the cache, one line each
    pipeline.run_pipeline(engine, tmp_path, speeds=[300.0])
    assert _lines(capsys) == [
        f"alpha                  cached  {tmp_path / 'alpha.nc'}",
        f"beta                   cached  {tmp_path / 'beta.nc'}",
    ]
    # -q: nothing
    (tmp_path / "cache").rename(tmp_path / "old")
    pipeline.run_pipeline(engine, tmp_path, speeds=[300.0], quiet=True)
    assert _lines(capsys) == ["computing alpha", "computing beta"]


def test_count_lines_at_a_bounded_rate(capsys, monkeypatch):
    items = list(progress.progress(range(5000), desc="durability sweep", log=True, unit="speeds"))
    assert items == list(range(5000))
    lines = _lines(capsys)
    assert len(lines) == 2  # start and end: much less than LOG_INTERVAL in between
    assert lines[0].startswith("durability sweep: 0/5000 speeds (")
    assert lines[1].startswith("durability sweep: 5000/5000 speeds (")
    # a slow loop: one line per LOG_INTERVAL at most
    monkeypatch.setattr(progress, "LOG_INTERVAL", 0.05)
    for _ in progress.progress(range(6), desc="slow", log=True):
        time.sleep(0.03)
    lines = _lines(capsys)
    assert lines[0].startswith("slow: 0/6 (") and lines[-1].startswith("slow: 6/6 (")
    assert 3 <= len(lines) <= 5
    # quiet, or no log: nothing (off a terminal the bar is off too)
    list(progress.progress(range(3), desc="q", log=True, quiet=True))
    list(progress.progress(range(3), desc="no log"))
    list(progress.progress([], desc="nothing to do", log=True))
    assert _lines(capsys) == []


def _slow_exit_task(speed: float) -> xr.Dataset:
    """A cheap per-speed result from a worker whose process takes 5 s to exit (longer than
    distributed's 4 s before it kills a closing worker) and that logs one error while it
    computes."""
    if not getattr(_slow_exit_task, "armed", False):
        _slow_exit_task.armed = True
        atexit.register(time.sleep, 5.0)
        logging.getLogger("distributed.worker").error(
            "an error during the computation (pid %d)", os.getpid()
        )
    return xr.Dataset({"torque": ("i", np.full(4, speed))})


class _Collect(logging.Handler):
    def __init__(self):
        super().__init__(logging.DEBUG)
        self.text: list[str] = []

    def emit(self, record):
        self.text.append(self.format(record))  # with the traceback of exc_info


@pytest.mark.timeout(240)
def test_local_dask_sweep_closes_without_shutdown_noise(tmp_path, capfd):
    from cranktrain.study.parallel import dask_client
    from cranktrain.study.sweep import run_sweep

    collect = _Collect()
    loggers = [logging.getLogger(n) for n in ("distributed", "tornado", "asyncio")]
    for lg in loggers:
        lg.addHandler(collect)
    try:
        with dask_client(workers=2) as client:
            ds = run_sweep(
                _slow_exit_task,
                np.linspace(100.0, 420.0, 9),
                tmp_path,
                client=client,
                quiet=False,
                desc="test sweep",
            )
    finally:
        for lg in loggers:
            lg.removeHandler(collect)
    assert ds.sizes["speed"] == 9
    err = capfd.readouterr().err  # this process and the worker processes
    everything = err + "\n".join(collect.text)
    for noise in ("Traceback", "CommClosedError", "still alive", "Port 8787"):
        assert noise not in everything, everything
    # what the workers log while they compute is kept
    assert "an error during the computation" in err
    counts = [ln for ln in err.splitlines() if ln.startswith("test sweep: ")]
    assert counts[0].startswith("test sweep: 0/9 speeds") and counts[-1].startswith(
        "test sweep: 9/9 speeds"
    )
