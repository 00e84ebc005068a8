"""Writing results: xarray Datasets to NetCDF or CSV, atomically.

A result file either appears complete or not at all: we write to a temporary file in the
target directory and rename it into place (``os.replace`` is atomic on POSIX).  A write that
fails (a full disk, a permission) removes its temporary file and raises an :class:`OSError`
that names the target file, which the command line prints as one line.

Every NetCDF file carries the CF global attributes ``Conventions``, ``history`` (one line: the
UTC time of writing and the cranktrain version) and ``source`` (:func:`file_attrs`, added by
:func:`write_dataset`).  The rule for the variables in them: every data variable and
coordinate that holds numbers has ``units``, ``"1"`` for dimensionless ones including integer
indices (mode, throw, node numbers) and true/false flags; string labels (names, kinds) have
none.  Units are set where each variable is made, not patched in at writing.
"""

from __future__ import annotations

import contextlib
import io
import os
import tempfile
import time
from collections.abc import Iterator
from pathlib import Path

import xarray as xr

from cranktrain import __version__
from cranktrain.errors import CranktrainError
from cranktrain.xarray_startup import defer_dask_and_pint

defer_dask_and_pint()  # xarray's checks import neither until something else has

#: The CF conventions the NetCDF files follow.
CONVENTIONS = "CF-1.10"

#: Global attributes that describe a file's writing rather than its content (:func:`file_attrs`).
FILE_ATTRS = ("Conventions", "history", "source")


def file_attrs(now: float | None = None) -> dict[str, str]:
    """The global attributes of a NetCDF file written at `now` (a :func:`time.time` value,
    default: now): ``Conventions``, ``history`` ("2026-12-22T10:00:00Z cranktrain 0.1.0") and
    ``source``."""
    stamp = time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime(time.time() if now is None else now))
    return {
        "Conventions": CONVENTIONS,
        "history": f"{stamp} cranktrain {__version__}",
        "source": f"cranktrain {__version__}",
    }


def load_dataset(path: str | os.PathLike) -> xr.Dataset:
    """A NetCDF file of :func:`write_dataset` in memory as the Dataset that was written: without
    the global attributes of the file's writing (:data:`FILE_ATTRS`), so that a result read from
    a file equals the same result computed afresh (the creation time differs between the two)."""
    ds = xr.load_dataset(path, engine="h5netcdf")
    for name in FILE_ATTRS:
        ds.attrs.pop(name, None)
    return ds


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike) -> Iterator[Path]:
    """Yield a temporary path next to `path`; on success rename it to `path`, else delete it.

    An :class:`OSError` that names no file (errors of ``write`` or of HDF5 carry none) is
    raised again naming `path`."""
    path = Path(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".part", dir=path.parent)
    except OSError as exc:
        raise _naming(exc, path) from None
    os.close(fd)
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes 0600; a result file gets the usual permissions
    tmp_path = Path(tmp)
    try:
        yield tmp_path
        os.replace(tmp_path, path)
    except OSError as exc:
        raise _naming(exc, path) from None
    finally:
        if tmp_path.exists():
            tmp_path.unlink()


def _naming(exc: OSError, path: Path) -> OSError:
    """`exc` if it names a file other than a temporary one, else the same error naming `path`."""
    if exc.filename is not None and not str(exc.filename).endswith(".part"):
        return exc
    errno = exc.errno
    reason = os.strerror(errno) if errno else " ".join(str(exc).split())
    return OSError(errno, reason, str(path))


def write_dataset(ds: xr.Dataset, path: str | os.PathLike) -> Path:
    """Write `ds` to ``.nc`` (NetCDF4 via h5netcdf) or ``.csv``, atomically.

    A NetCDF file gets the global attributes of :func:`file_attrs` (replacing any that `ds`
    carries from a file it was read from: the history line is this file's writing); `ds`
    itself is left unchanged.

    A CSV holds one table; variables on other grids than the largest one go to sibling files
    ``<stem>.<dims>.csv`` (listed in the main file's header comments), and scalars are written as
    ``# name = value unit`` comment lines, so nothing is lost.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in {".nc", ".csv"}:
        raise CranktrainError(f"output {path}: unknown extension {suffix!r} (use .nc or .csv)")
    if suffix == ".nc":
        # the file is built in memory and then written in one piece: a full disk then fails in
        # a plain write (one OSError), not inside HDF5, whose half-closed file made h5netcdf's
        # finaliser crash the interpreter (a segmentation fault after the error message)
        buffer = io.BytesIO()
        _write_netcdf(ds.assign_attrs(file_attrs()), buffer)
        with atomic_path(path) as tmp, open(tmp, "wb") as fh:
            fh.write(buffer.getbuffer())
        return path
    groups: dict[tuple, list[str]] = {}
    for name, var in ds.data_vars.items():
        groups.setdefault(tuple(var.dims), []).append(name)
    tables = {dims: names for dims, names in groups.items() if dims}
    main = max(tables, key=lambda d: (len(d), len(tables[d]))) if tables else ()
    siblings = {
        dims: path.with_name(f"{path.stem}.{'-'.join(map(str, dims))}.csv")
        for dims in tables
        if dims != main
    }
    header = ["# cranktrain results; SI units unless noted in the column name"]
    for name in groups.get((), []):
        var = ds[name]
        header.append(f"# {name} = {float(var.values):.10g} {var.attrs.get('units', '')}".rstrip())
    header += [f"# also: {p.name} ({', '.join(tables[d])})" for d, p in siblings.items()]
    with contextlib.ExitStack() as stack:
        tmp_main = stack.enter_context(atomic_path(path))
        _table_csv(ds, tables.get(main, []), tmp_main, header)
        for dims, sib in siblings.items():
            _table_csv(ds, tables[dims], stack.enter_context(atomic_path(sib)), [])
    return path


def _write_netcdf(ds: xr.Dataset, target: io.BytesIO) -> None:
    """NetCDF4 into `target` through xarray's h5netcdf store with a lock of this call's own.

    The buffer is this call's alone, so no lock beyond a thread lock is needed (h5py
    serialises its calls to HDF5 itself).  ``Dataset.to_netcdf`` asks Dask for a lock fitting
    its scheduler instead: it imports ``dask.distributed`` (a large share of a whole
    ``cranktrain rigid`` command, ``benchmarks/startup.py``) and under a Dask client takes a
    cluster-wide lock through the scheduler (a round trip per file).  Dask-backed variables
    are computed first (the store writes in-memory arrays only).
    """
    import threading

    from xarray.backends import H5NetCDFStore

    if ds.chunks:
        ds = ds.compute()
    store = H5NetCDFStore.open(target, mode="w", invalid_netcdf=True, lock=threading.Lock())
    try:
        ds.dump_to_store(store)
    finally:
        store.close()


def _table_csv(ds: xr.Dataset, names: list[str], path: Path, header: list[str]) -> None:
    import pandas as pd

    frame = ds[names].reset_coords(drop=True).to_dataframe() if names else pd.DataFrame()
    frame.columns = [f"{c} [{ds[c].attrs.get('units', '-')}]" for c in frame.columns]
    with open(path, "w", encoding="utf-8") as fh:
        if header:
            fh.write("\n".join(header) + "\n")
        frame.to_csv(fh)
