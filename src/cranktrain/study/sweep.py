"""Speed sweeps that survive interruption: one result file per speed, computed on Dask.

``run_sweep(task, speeds, folder)`` evaluates ``task(speed) -> xarray.Dataset`` for every speed
whose file ``folder/<prefix>-<speed>.nc`` does not exist yet.  Each worker writes its own file
atomically, seals it with its checksum (:func:`cranktrain.study.store.seal`) and sends back
what it wrote (the per-speed summary, read back from the file); the large arrays a task works
with (stress histories) never leave the worker.  A sweep that was interrupted resumes by
skipping the files present and matching their checksums (a damaged one is recomputed, with a
one-line notice); a task whose worker dies is rescheduled by the Dask scheduler on another
worker, and because each file appears only complete (temporary file + rename) nothing is lost
or duplicated; temporary files of writes cut short by a killed worker before this sweep
started are removed once it has finished.  The results are then combined along a ``speed``
dimension.
"""

from __future__ import annotations

import functools
import time
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np
import xarray as xr

from cranktrain.results import load_dataset, write_dataset
from cranktrain.study import store

#: Attributes of the ``speed`` coordinate of a sweep.
SPEED_ATTRS = {"units": "rad/s", "long_name": "crank speed"}


def speed_file(folder: Path, prefix: str, speed: float) -> Path:
    """File of one speed [rad/s]; the name carries the speed to 1e-6 rad/s."""
    return Path(folder) / f"{prefix}-{speed:.6f}.nc"


def _evaluate(
    speed: float, task: Callable[[float], xr.Dataset], folder: str, prefix: str
) -> xr.Dataset:
    """Compute and store one speed (unless its file exists), and return the file's content:
    the client gets exactly what a resumed sweep would read from disk, without reading the
    files itself one after another."""
    path = speed_file(Path(folder), prefix, speed)
    if not path.exists():
        ds = task(speed)
        if "speed" not in ds.dims:
            ds = ds.expand_dims(speed=[speed])
            ds["speed"].attrs.update(SPEED_ATTRS)
        write_dataset(ds, path)
        store.seal(path)
    return load_dataset(path)


def trusted(path: Path) -> bool:
    """Whether the per-speed file at `path` exists and matches its checksum; a damaged one is
    deleted (with a :class:`~cranktrain.errors.CacheWarning`) so that it is recomputed."""
    if not path.exists():
        return False
    reason = store.damage(path)
    if reason is None:
        return True
    store.warn_damaged(path, reason)
    store.discard(path)
    return False


def remove_stale_parts(
    folder: str | Path, prefix: str = "sweep", *, older_than: float
) -> list[Path]:
    """Delete the temporary files of per-speed writes that never finished.

    A worker killed (SIGKILL, out of memory) while writing leaves its temporary
    ``.<prefix>-<speed>.nc.*.part`` behind; the scheduler has recomputed that speed elsewhere,
    so the leftover is garbage.  Only files last modified before `older_than` (a
    :func:`time.time` value, the start of the sweep) are removed: a write still under way, of
    this sweep or of anyone else, keeps its file.  Returns what was removed.
    """
    removed = []
    for path in sorted(Path(folder).glob(f".{prefix}-*.nc.*.part")):
        try:
            if path.stat().st_mtime < older_than:
                path.unlink()
                removed.append(path)
        except FileNotFoundError:  # its write finished meanwhile
            continue
    return removed


def run_sweep(
    task: Callable[[float], xr.Dataset],
    speeds: Sequence[float],
    folder: str | Path,
    *,
    prefix: str = "sweep",
    client=None,
    quiet: bool = True,
    desc: str | None = None,
    unit: str = "speeds",
) -> xr.Dataset:
    """Evaluate `task` at every speed (on `client` if given) and combine along ``speed``.

    Parameters
    ----------
    task : callable
        ``task(speed [rad/s]) -> xarray.Dataset``; picklable for Dask (module-level function or
        ``functools.partial`` of one) and deterministic.
    speeds : sequence of float
        Speeds [rad/s].
    folder : path
        Where the per-speed files live (the pipeline's cache folder).
    client : distributed.Client, optional
        None evaluates serially in this process.
    quiet : bool
        No progress on stderr; otherwise a bar on a terminal and, where stderr is a log file,
        lines ``desc: done/total unit`` at a bounded rate
        (:func:`cranktrain.progress.progress`).
    desc : str, optional
        What the progress calls the sweep (default ``sweep <prefix>``).
    """
    from cranktrain.progress import progress

    started = time.time()
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    speeds = [float(s) for s in speeds]
    todo = [s for s in speeds if not trusted(speed_file(folder, prefix, s))]
    work = functools.partial(_evaluate, task=task, folder=str(folder), prefix=prefix)
    shown = functools.partial(
        progress, desc=desc or f"sweep {prefix}", total=len(todo), quiet=quiet, log=True, unit=unit
    )
    if client is None:
        done = [work(s) for s in shown(todo)]
    else:
        from distributed import as_completed

        futures = client.map(work, todo, pure=False)
        for _ in shown(as_completed(futures)):
            pass
        done = client.gather(futures)
    remove_stale_parts(folder, prefix, older_than=started)
    computed = dict(zip(todo, done, strict=True))
    parts = [
        computed[s] if s in computed else load_dataset(speed_file(folder, prefix, s))
        for s in speeds
    ]
    out = xr.concat(parts, dim="speed")
    return out.assign_coords(speed=("speed", np.asarray(speeds), SPEED_ATTRS))
