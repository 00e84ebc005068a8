"""The pipeline's cache: keys (equal inputs, equal keys), checksummed entries, the output
folder's lock and the clean-up of temporary files that killed runs left behind."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest
import xarray as xr

from cranktrain.errors import CacheWarning, CranktrainError
from cranktrain.study.store import (
    Store,
    damage,
    input_key,
    output_lock,
    remove_stale_parts,
    seal,
    seal_path,
)
from cranktrain.study.sweep import run_sweep, speed_file


def test_key_is_order_independent_and_sensitive():
    a = input_key(engine="abc", speeds=[1.0, 2.0], mesh={"size": 0.004, "order": 2})
    b = input_key(mesh={"order": 2, "size": 0.004}, speeds=[1.0, 2.0], engine="abc")
    assert a == b
    assert input_key(engine="abc", speeds=[1.0, 2.5], mesh={"size": 0.004, "order": 2}) != a
    assert input_key(engine="abd", speeds=[1.0, 2.0], mesh={"size": 0.004, "order": 2}) != a


def test_float_noise_does_not_change_key():
    assert input_key(x=0.1 + 0.2) == input_key(x=0.3)


def test_an_entry_is_trusted_only_with_its_checksum(tmp_path):
    s = Store.at(tmp_path / "out")
    p = s.path("modes", "0123")
    assert p.parent == tmp_path / "out" / "cache" and not s.has("modes", "0123")
    p.write_bytes(b"result" * 100)
    assert damage(p) == "no checksum: its write was cut short" and not s.has("modes", "0123")
    seal(p)
    assert damage(p) is None and s.has("modes", "0123")
    assert (
        seal_path(p).read_text().strip() == __import__("hashlib").sha256(p.read_bytes()).hexdigest()
    )
    p.write_bytes(b"result" * 50)  # truncated
    assert damage(p) == "content does not match its checksum"
    p.write_bytes(b"resulT" + b"result" * 99)  # one byte edited, same size
    assert damage(p) == "content does not match its checksum"


def test_stale_parts_older_than_the_start_only(tmp_path):
    (tmp_path / "cache" / "durability-x").mkdir(parents=True)
    old = [
        tmp_path / ".rigid.nc.abc.part",
        tmp_path / "cache" / ".modes-1.nc.def.part",
        tmp_path / "cache" / "durability-x" / ".sweep-1.000000.nc.ghi.part",
    ]
    for p in old:
        p.write_bytes(b"half")
        os.utime(p, (time.time() - 3600, time.time() - 3600))
    started = time.time()
    fresh = tmp_path / "cache" / ".reduce-2.rbody.h5.jkl.part"  # a write under way
    fresh.write_bytes(b"being written")
    keep = tmp_path / "cache" / "rigid-1.nc"
    keep.write_bytes(b"result")
    os.utime(keep, (time.time() - 3600, time.time() - 3600))
    assert sorted(remove_stale_parts(tmp_path, older_than=started)) == sorted(old)
    assert fresh.exists() and keep.exists()


def test_second_holder_of_the_lock_is_refused(tmp_path):
    with (
        output_lock(tmp_path / "out"),
        pytest.raises(CranktrainError) as info,
        output_lock(tmp_path / "out"),
    ):
        pass
    msg = str(info.value)
    assert msg.startswith(
        f"-o: output folder '{tmp_path / 'out'}' is in use by another cranktrain run (pid {os.getpid()}"
    )
    assert "\n" not in msg
    with output_lock(tmp_path / "out"):  # released
        pass


@pytest.mark.timeout(60)
def test_a_killed_holder_leaves_no_stale_lock(tmp_path):
    script = textwrap.dedent(
        f"""
        import time
        from cranktrain.study.store import output_lock
        with output_lock({str(tmp_path)!r}):
            print("locked", flush=True)
            time.sleep(600)
        """
    )
    holder = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "locked"
        with pytest.raises(CranktrainError, match=f"pid {holder.pid}"), output_lock(tmp_path):
            pass
    finally:
        holder.send_signal(signal.SIGKILL)
        holder.wait()
    with output_lock(tmp_path):
        pass


def _task(speed: float) -> xr.Dataset:
    return xr.Dataset({"torque": ("crank_angle", speed * np.arange(8.0))})


def test_sweep_recomputes_a_damaged_speed_and_keeps_foreign_parts(tmp_path):
    speeds = [100.0, 200.0, 300.0]
    ref = run_sweep(_task, speeds, tmp_path)
    assert all(damage(speed_file(tmp_path, "sweep", s)) is None for s in speeds)
    path = speed_file(tmp_path, "sweep", 200.0)
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])  # truncated, e.g. by a full disk long ago
    # a temporary file that another writer keeps writing (newer than this sweep's start)
    foreign = tmp_path / f".{speed_file(tmp_path, 'sweep', 400.0).name}.abc.part"

    def task(speed):
        foreign.write_bytes(b"under way")
        return _task(speed)

    with pytest.warns(CacheWarning, match=r"cache entry sweep-200.000000.nc is damaged"):
        again = run_sweep(task, speeds, tmp_path)
    xr.testing.assert_identical(ref, again)
    assert foreign.exists()


def test_fe_stage_keys_ignore_what_the_fe_stages_do_not_read(tmp_path):
    """Editing the rod length (or a pressure) reuses mesh, modes and reduction; editing the
    crankshaft, its material or the reduction options does not (issue: "changing only the
    rod length re-meshes the crankshaft ... 76 s at draft")."""
    from cranktrain.spec import example_path, load_engine
    from cranktrain.study.crankshaft_stages import crankshaft_inputs

    text = example_path("three-cylinder").read_text()

    def keys(old, new):
        assert old in text, old
        path = tmp_path / "e.toml"
        path.write_text(text.replace(old, new, 1))
        e = load_engine(path)
        return crankshaft_inputs(e), e.inputs_hash

    base, base_hash = keys('rod_length = "128 mm"', 'rod_length = "128 mm"')
    rod, rod_hash = keys('rod_length = "128 mm"', 'rod_length = "131 mm"')
    assert rod == base and rod_hash != base_hash  # the rigid and dynamic stages rerun
    pin, _ = keys('pin_length = "26 mm"', 'pin_length = "25 mm"')
    assert pin["mesh"] != base["mesh"] and pin["reduce"] != base["reduce"]
    steel, _ = keys('youngs_modulus = "206 GPa"', 'youngs_modulus = "208 GPa"')  # crankshaft's
    assert steel["modes"] != base["modes"] and steel["mesh"] == base["mesh"]
    assert steel["reduce"] != base["reduce"]
    damped, _ = keys(
        "[materials.crankshaft]", "[crankshaft.reduction]\ndamping = 0.03\n\n[materials.crankshaft]"
    )
    assert damped["reduce"] != base["reduce"] and damped["mesh"] == base["mesh"]
