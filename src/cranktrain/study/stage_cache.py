"""What the stages of ``cranktrain run`` share and the thin cache layer around them.

:class:`RunContext` holds the engine, the resolved settings, the store and the results so
far; :func:`cached_stage` runs or reuses one stage, keyed by the inputs the stage reads
(:mod:`cranktrain.study.store`), and records it for the report and ``provenance.json``;
:func:`dataset_stage` does so for a stage whose result is a Dataset (``OUT/<name>.nc``).
"""

from __future__ import annotations

import shutil
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import xarray as xr

from cranktrain import __version__, progress
from cranktrain.results import atomic_path, load_dataset, write_dataset
from cranktrain.spec.engine import Engine
from cranktrain.study import store
from cranktrain.study.fidelity import Fidelity
from cranktrain.study.store import Store, input_key


@dataclass
class StageRecord:
    name: str
    seconds: float
    cached: bool
    path: Path | None


@dataclass
class RunContext:
    """What the stages share: the engine, settings, the store and the results so far."""

    engine: Engine
    out_dir: Path
    fidelity: Fidelity
    speeds: np.ndarray
    store: Store
    scheduler: str | None = None
    quiet: bool = False
    speeds_given: np.ndarray | None = None
    results: dict[str, xr.Dataset] = field(default_factory=dict)
    objects: dict[str, object] = field(default_factory=dict)
    keys: dict[str, str] = field(default_factory=dict)
    records: list[StageRecord] = field(default_factory=list)


def cached_stage(
    ctx: RunContext,
    name: str,
    compute: Callable[[], object],
    *,
    ext: str,
    write: Callable[[object, Path], object],
    read: Callable[[Path], object],
    out_name: str | None = None,
    depends: tuple[str, ...] = (),
    inputs: str | None = None,
    **settings,
):
    """Run or reuse one stage whose result is a file; the key covers the engine file and the
    files it refers to (or, given, `inputs`: a key of the parts of it the stage reads,
    :func:`crankshaft_inputs`), the software version, `settings` and the keys of the `depends`
    stages.  A cached entry is read only when it matches its checksum; a damaged or
    unreadable one is recomputed (one :class:`~cranktrain.errors.CacheWarning`).  With
    `out_name` the result is also copied (atomically) to ``OUT/<out_name>``."""
    key = input_key(
        engine=ctx.engine.inputs_hash if inputs is None else inputs,
        stage=name,
        version=__version__,
        upstream=[ctx.keys[d] for d in depends],
        **settings,
    )
    path = ctx.store.path(name, key, ext)
    t0 = time.perf_counter()
    cached = False
    if path.exists():
        reason = store.damage(path)
        if reason is None:
            try:
                result = read(path)
                cached = True
            except Exception as exc:  # any failure to read a cache entry: recompute it
                reason = f"unreadable: {' '.join(str(exc).split())[:120]}"
        if not cached:
            store.warn_damaged(path, reason)
            store.discard(path)
    if not cached:
        stage_started(ctx, name)
        result = compute()
        write(result, path)  # atomic
        store.seal(path)
    ctx.keys[name] = key
    shown = path
    if out_name is not None:
        shown = ctx.out_dir / out_name
        _publish(path, shown)
    stage_done(ctx, name, t0, cached, shown)
    return result


def stage_started(ctx: RunContext, name: str) -> None:
    """Say on stderr (unless ``ctx.quiet``) that stage `name` starts computing."""
    progress.stage_started(name, quiet=ctx.quiet)


def stage_done(ctx: RunContext, name: str, t0: float, cached: bool, path: Path | None) -> None:
    """Record stage `name`, started at ``time.perf_counter()`` `t0`, among the run's stages
    (the report's provenance table, provenance.json) and say so on stderr."""
    record = StageRecord(name, time.perf_counter() - t0, cached, path)
    ctx.records.append(record)
    progress.stage_done(name, record.seconds, cached, path, quiet=ctx.quiet)


#: ``ioctl`` request of a reflink (``FICLONE``, Linux): a copy that shares the file's blocks
#: until either side is written, on file systems that support it (btrfs, XFS).
_FICLONE = 0x40049409


def _publish(source: Path, target: Path) -> None:
    """Put the cached `source` at `target`, atomically, as an independent file: a reflink where
    the file system makes one (no second copy of the blocks: the reduced body is 335 MB at
    standard fidelity), else a copy.  Never a hard link, which would let an edit of the
    published file change the cache entry."""
    import fcntl

    with atomic_path(target) as tmp, open(source, "rb") as src, open(tmp, "wb") as dst:
        try:
            fcntl.ioctl(dst.fileno(), _FICLONE, src.fileno())
        except OSError:  # no reflinks here (ext4, tmpfs, another file system)
            shutil.copyfileobj(src, dst, 1 << 20)


def dataset_stage(
    ctx: RunContext,
    name: str,
    compute: Callable[[], xr.Dataset],
    depends: tuple[str, ...] = (),
    inputs: str | None = None,
    **settings,
) -> xr.Dataset:
    """A stage whose result is a Dataset: cached as NetCDF, copied to ``OUT/<name>.nc``."""
    ds = cached_stage(
        ctx,
        name,
        compute,
        ext="nc",
        write=write_dataset,
        read=load_dataset,
        out_name=f"{name}.nc",
        depends=depends,
        inputs=inputs,
        **settings,
    )
    ctx.results[name] = ds
    return ds
