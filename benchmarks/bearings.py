"""Benchmark: the dynamically loaded journal bearings of ``cranktrain run`` per sweep speed.

The bundled inline-3 with a ``[bearings]`` section (25 um clearance, 7 mPa s; journal and pin
sizes from its ``[crankshaft]``), the rigid loads at 2° (the draft fidelity), and per speed
what the ``bearings`` stage does: the periodic orbits of the 4 main and 3 big-end bearings and
one more orbit on the coarse film table (the grid error of the thinnest film).  Timed apart:
the film tables (the pure-squeeze Reynolds solves, once per L/D and grid in a process), a
single orbit, and one whole speed.  Medians of ``--repeat`` runs of wall and CPU time.

No peer: no installed open-source library solves a dynamically loaded finite journal bearing
(ROSS's fluid-flow module solves steady films only), so the table has our figures alone.

    python benchmarks/bearings.py [--repeat 3]
"""

from __future__ import annotations

import argparse
import math
import tomllib

from common import Row, add_table_argument, alternate, emit
from cranktrain.core.rigid import rigid_analysis
from cranktrain.dynamics.multibody import journal_orbit
from cranktrain.spec import example_path, parse_engine
from cranktrain.study.bearing_stage import bearing_analysis, bearing_cases


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    add_table_argument(ap)
    args = ap.parse_args(argv)
    d = tomllib.loads(example_path("three-cylinder").read_text())
    d["bearings"] = {"clearance": "25 um", "oil_viscosity": "7 mPa s"}
    engine = parse_engine(d)
    rigid = rigid_analysis(engine, [3800 * math.pi / 30], 2.0)
    spec = engine.section("bearings")
    ratios = sorted({g.width / g.diameter for g in spec.mains + spec.pins})

    def tables():
        journal_orbit._mobility.cache_clear()
        for r in ratios:
            for grid in (journal_orbit.TABLE_GRID, journal_orbit.COARSE_GRID):
                journal_orbit.squeeze_mobility(r, grid)

    _, _, geo, load, wj, wb, _ = bearing_cases(engine, rigid, 0)[4]
    t = (rigid["crank_angle"].values - rigid["crank_angle"].values[0]) * math.pi / 180 / wj
    big_end = journal_orbit.DynamicBearing(geo.diameter / 2, geo.width, geo.clearance, 7e-3)

    timings, results = alternate(
        {
            "tables": tables,
            "orbit": lambda: big_end.orbit(t, load, wj, wb),
            "speed": lambda: bearing_analysis(engine, rigid),
        },
        args.repeat,
        warmup=True,
    )
    o = results["orbit"]
    for k, tm in timings.items():
        print(f"{k:8s} {tm.text('s')}")
    print(
        f"big-end orbit: {o.cycles} cycles, closure {o.periodicity:.1e} c, "
        f"min film {o.h_min.min() * 1e6:.3f} um"
    )
    n = rigid.sizes["crank_angle"]
    rows = [
        Row(
            "journal-bearing film tables",
            f"{len(ratios)} L/D x 2 grids (96x12, 48x6), 17 eps x 19 directions each",
            timings["tables"].text("s"),
            "none",
            "-",
            "-",
            "once per process; no open-source peer for dynamically loaded finite bearings",
        ),
        Row(
            "journal-bearing orbit (big end)",
            f"inline-3 big end at 3800 rpm, {n} crank angles, {o.cycles} cycles to closure",
            timings["orbit"].text("s"),
            "none",
            "-",
            f"closure {o.periodicity:.1e} c",
            "no open-source peer for dynamically loaded finite bearings",
        ),
        Row(
            "bearings stage per speed",
            "inline-3: 4 main + 3 big-end orbits + 1 coarse-grid orbit, tables built",
            timings["speed"].text("s"),
            "none",
            "-",
            "-",
            "multiply by the sweep's speeds for the stage (14 at draft fidelity)",
        ),
    ]
    emit(args, rows, "benchmarks/bearings.py")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
