"""The file of ``cranktrain scf`` (``scf.nc``, or ``scf.csv`` with its sibling
``scf.throw-dimension.csv``): the FE and empirical fillet factors of every throw with the
mesh-quality measures and the throw dimensions they were computed for; its reader, the UR M53
factors it supplies to ``cranktrain m53 --scf``, and the table the command prints.  The
factors themselves: :mod:`cranktrain.durability.scf`.
"""

from __future__ import annotations

import math
from dataclasses import fields

import numpy as np

from cranktrain.durability.m53 import VALIDITY, CrankThrow, StressConcentration
from cranktrain.durability.scf import (
    AVERAGING_LIMIT,
    FACTORS,
    PRINCIPAL_RATIO_LIMIT,
    ThrowSCF,
    empirical_factors,
)
from cranktrain.errors import EngineSpecError

#: Format tag of ``scf.nc`` files (2: the bores among the dimensions).
FORMAT = "cranktrain-scf 2"
#: Format 1 had no bores: its bay models were solid, so it is read with bores of zero.
FORMAT_1 = "cranktrain-scf 1"

#: Dimensions stored in ``scf.nc`` to recognise the geometry it was computed for: the throw's
#: (:class:`~cranktrain.durability.m53.CrankThrow`) but its oil bore, whose factors stay the
#: empirical ones (the FE guidance does not cover oil bores).
DIMENSIONS = tuple(f.name for f in fields(CrankThrow) if f.name != "oil_bore_diameter")
#: The dimensions of format 1.
_BORES = ("crankpin_bore", "journal_bore")
_FORMAT_1_DIMENSIONS = tuple(d for d in DIMENSIONS if d not in _BORES)


def _with_zero_bores(dimensions):
    """Format-1 throw dimensions (an ``(throw, dimension)`` DataArray) with the bores, zero."""
    import xarray as xr

    zero = xr.zeros_like(dimensions.isel(dimension=slice(0, len(_BORES))))
    zero = zero.assign_coords(dimension=list(_BORES))
    return xr.concat([dimensions, zero], dim="dimension").sel(dimension=list(DIMENSIONS))


def scf_dataset(results: list[ThrowSCF], engine_name: str = ""):
    """The results as an :class:`xarray.Dataset` (written as ``scf.nc`` by ``cranktrain scf``).

    Over ``(throw, factor)``: ``fe``, ``empirical``, ``ratio`` (FE / empirical),
    ``principal_ratio`` and ``averaging_deviation`` (mesh quality at the FE hot spot);
    over ``(throw, dimension)``: ``dimensions`` [m]; over ``throw``: ``covered``, ``in_range``
    (no validity note), ``nodes``, ``cells``, ``size``, ``fillet_size``, ``fillet_edge`` [m],
    ``time`` [s], and ``notes`` / ``hot_spots`` as text.
    """
    import xarray as xr

    throws = [r.throw for r in results]
    fe = np.array([[r.factor(f) for f in FACTORS] for r in results])
    emp = np.array([[getattr(r.empirical, f) for f in FACTORS] for r in results])

    def per_throw(key):
        return np.array([r.mesh[key] for r in results])

    def quality(name):
        return np.array([[getattr(r.fe[f], name) for f in FACTORS] for r in results])

    grid = ("throw", "factor")
    ds = xr.Dataset(
        {
            "fe": (grid, fe, {"units": "1", "long_name": "finite-element SCF (UR M53 App. III)"}),
            "empirical": (grid, emp, {"units": "1", "long_name": "empirical SCF (UR M53 §3)"}),
            "ratio": (grid, fe / emp, {"units": "1", "long_name": "FE / empirical"}),
            "principal_ratio": (
                grid,
                quality("principal_ratio"),
                {
                    "units": "1",
                    "long_name": "smallest / largest principal stress at the hot spot",
                    "limit": PRINCIPAL_RATIO_LIMIT,
                },
            ),
            "averaging_deviation": (
                grid,
                quality("averaging_deviation"),
                {
                    "units": "1",
                    "long_name": "largest unaveraged element stress deviation at the hot spot",
                    "limit": AVERAGING_LIMIT,
                },
            ),
            "dimensions": (
                ("throw", "dimension"),
                np.array([[getattr(r.dimensions, d) for d in DIMENSIONS] for r in results]),
                {"units": "m", "long_name": "UR M53 throw dimensions"},
            ),
            "covered": (
                "throw",
                np.array([int(r.covered) for r in results]),
                {"units": "1", "long_name": "1: one throw between two main bearings (UR M53)"},
            ),
            "in_range": (
                "throw",
                np.array([int(not _range_notes(r)) for r in results]),
                {"units": "1", "long_name": "1: inside the validity ranges of UR M53 §3.1"},
            ),
            "nodes": ("throw", per_throw("nodes"), {"units": "1"}),
            "cells": ("throw", per_throw("cells"), {"units": "1"}),
            "size": ("throw", per_throw("size"), {"units": "m", "long_name": "global size"}),
            "fillet_size": (
                "throw",
                per_throw("fillet_size"),
                {"units": "m", "long_name": "element size asked for in the fillets"},
            ),
            "fillet_edge": (
                "throw",
                per_throw("fillet_edge"),
                {"units": "m", "long_name": "median element edge at the fillet surfaces"},
            ),
            "fillet_radius": ("throw", per_throw("fillet_radius"), {"units": "m"}),
            "time": ("throw", per_throw("time"), {"units": "s", "long_name": "mesh and solve"}),
            "notes": ("throw", np.array(["; ".join(r.notes) for r in results], dtype=object)),
            "hot_spots": (
                "throw",
                np.array(
                    [", ".join(f"{f}: {r.fe[f].fillet}" for f in FACTORS) for r in results],
                    dtype=object,
                ),
            ),
        },
        coords={"throw": throws, "factor": list(FACTORS), "dimension": list(DIMENSIONS)},
    )
    ds.attrs.update(format=FORMAT, engine=engine_name)
    return ds


def _range_notes(r: ThrowSCF) -> list[str]:
    return [n for n in r.notes if "validity range" in n]


def read_scf(path) -> object:
    """An ``scf.nc`` or ``scf.csv`` file of ``cranktrain scf`` as a Dataset (at least ``fe``
    over ``(throw, factor)`` and ``dimensions`` over ``(throw, dimension)``);
    :class:`EngineSpecError` naming ``--scf`` when it is missing, unreadable or not such a
    file.  A CSV needs its sibling ``<stem>.throw-dimension.csv`` (the throw dimensions)."""
    from pathlib import Path

    p = Path(path)
    suffix = p.suffix.lower()
    if suffix not in (".nc", ".csv"):
        raise EngineSpecError(f"--scf: {p} is not a .nc or .csv file of `cranktrain scf`")
    if not p.is_file():
        raise EngineSpecError(f"--scf: no file {p}")
    try:
        ds = _read_scf_csv(p) if suffix == ".csv" else _read_scf_nc(p)
    except (OSError, ValueError, KeyError) as exc:
        raise EngineSpecError(
            f"--scf: cannot read {p} as a file of `cranktrain scf`: {' '.join(str(exc).split())}"
        ) from None
    if ds is None:
        raise EngineSpecError(f"--scf: {p} was not written by `cranktrain scf`")
    fe = ds["fe"].values
    if not np.all(np.isfinite(fe) & (fe > 0)):
        raise EngineSpecError(f"--scf: {p} holds factors that are not positive numbers")
    return ds


def _read_scf_nc(p):
    import xarray as xr

    ds = xr.load_dataset(p, engine="h5netcdf")
    if ds.attrs.get("format") not in (FORMAT, FORMAT_1) or "fe" not in ds or "dimensions" not in ds:
        return None
    if ds.attrs["format"] == FORMAT_1:
        ds = ds.drop_dims("dimension").assign(dimensions=_with_zero_bores(ds["dimensions"]))
    return ds


def _read_scf_csv(p):
    import pandas as pd
    import xarray as xr

    main = pd.read_csv(p, comment="#")
    sibling = p.with_name(f"{p.stem}.throw-dimension.csv")
    if not {"throw", "factor", "fe [1]"} <= set(main.columns):
        return None
    if not sibling.is_file():
        raise OSError(f"its throw dimensions {sibling.name} are missing beside it")
    dims = pd.read_csv(sibling, comment="#")
    if not {"throw", "dimension", "dimensions [m]"} <= set(dims.columns):
        return None
    fe = main.set_index(["throw", "factor"])["fe [1]"].to_xarray()
    dimensions = dims.set_index(["throw", "dimension"])["dimensions [m]"].to_xarray()
    if set(dimensions["dimension"].values) == set(_FORMAT_1_DIMENSIONS):
        dimensions = _with_zero_bores(dimensions)
    if set(fe["factor"].values) != set(FACTORS) or set(dimensions["dimension"].values) != set(
        DIMENSIONS
    ):
        return None
    return xr.Dataset({"fe": fe, "dimensions": dimensions})


def m53_factors(ds, throw: int, dimensions: CrankThrow, path="--scf") -> StressConcentration:
    """UR M53 factors with the FE fillet factors of throw number `throw` from an ``scf.nc``
    Dataset and the empirical oil-bore factors (the FE guidance does not cover oil bores).

    Raises :class:`EngineSpecError` when the file has no such throw or was computed for other
    throw dimensions than `dimensions`.
    """
    if throw not in ds["throw"].values:
        raise EngineSpecError(
            f"--scf: {path} has no throw {throw} (it has {', '.join(map(str, ds['throw'].values))})"
        )
    row = ds.sel(throw=throw)
    for name in DIMENSIONS:
        stored = float(row["dimensions"].sel(dimension=name))
        if not math.isclose(stored, getattr(dimensions, name), rel_tol=1e-6, abs_tol=1e-9):
            raise EngineSpecError(
                f"--scf: {path} was computed for throw {throw} with {name} = "
                f"{stored * 1e3:g} mm, the engine has {getattr(dimensions, name) * 1e3:g} mm"
            )
    empirical, notes = empirical_factors(dimensions)
    values = {f: float(row["fe"].sel(factor=f)) for f in FACTORS}
    return StressConcentration(
        **values,
        gamma_B=empirical.gamma_B,
        gamma_T=empirical.gamma_T,
        notes=(
            "fillet SCFs: finite elements (UR M53 App. III)",
            *(n for n in notes if n.startswith("d_O ")),
        ),
    )


def format_scf_table(results: list[ThrowSCF]) -> list[str]:
    """The table printed by ``cranktrain scf``: FE and empirical side by side."""
    lines = []
    for r in results:
        m = r.mesh
        lines.append(
            f"throw {r.throw}{'' if r.covered else ' (outside UR M53: shares its bay)'}: "
            f"{m['nodes']:,} nodes, global {m['size'] * 1e3:.2g} mm, fillets "
            f"{m['fillet_size'] * 1e3:.2g} mm asked / {m['fillet_edge'] * 1e3:.2g} mm median edge "
            f"= {m['fillet_edge'] / m['fillet_radius']:.2f} r (guidance: <= 0.25 r), "
            f"{m['time']:.0f} s"
        )
        lines.append(
            "  factor   FE      UR M53  FE/M53  hot spot         "
            "sigma_min/max  avg dev  (limits 0.03, 0.05)"
        )
        for f in FACTORS:
            v = r.fe[f]
            emp = getattr(r.empirical, f)
            ok = (
                v.principal_ratio < PRINCIPAL_RATIO_LIMIT
                and v.averaging_deviation < AVERAGING_LIMIT
            )
            lines.append(
                f"  {f:<7s}  {v.value:6.3f}  {emp:6.3f}  {v.value / emp:6.3f}  {v.fillet:<15s}  "
                f"{v.principal_ratio:13.3f}  {v.averaging_deviation:7.3f}  "
                f"{'meets' if ok else 'refine (guidance §2.3)'}"
            )
        q = r.dimensions.ratios()
        ratios = ", ".join(
            f"{k} = {q[k]:.3g} in [{lo:g}, {hi:g}]"
            for k, (lo, hi) in VALIDITY.items()
            if k in ("r_H", "r_G", "s", "w", "b")
        )
        state = "outside" if _range_notes(r) else "inside"
        lines.append(f"  validity ({state} UR M53 §3.1): {ratios}")
        for n in r.notes:
            lines.append(f"  note: {n}")
    lines.append(
        "mesh quality (UR M53 App. III §2.3) at each hot spot: smallest/largest principal "
        f"stress < {PRINCIPAL_RATIO_LIMIT:g} (the stress normal to the surface vanishes), "
        f"unaveraged element stresses within {AVERAGING_LIMIT:.0%} of the nodal average; "
        "fillet elements of at most 0.25 r recommended (--fillet-size-factor)"
    )
    return lines
