"""The command line's edges: bad options, output paths, failing disks, user strings used as file
names.  Every refusal is one line on stderr naming the option or path, exit status 2 for bad
input and 1 when the machine refuses, and nothing is left written (issue reproducers)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st

from cranktrain.cli.common import safe_name
from cranktrain.cli.main import main

#: The command in a fresh process, as a user runs it.
CLI = (sys.executable, "-m", "cranktrain.cli.main")


def _one_error_line(capsys) -> str:
    lines = [ln for ln in capsys.readouterr().err.splitlines() if ln.strip()]
    assert len(lines) == 1, lines
    return lines[0]


@pytest.mark.timeout(120)
@pytest.mark.parametrize(
    ("argv", "fragment"),
    [
        (["--resolution", "nan"], "argument --resolution: 'nan' is not a finite number"),
        (["--resolution", "inf"], "argument --resolution: 'inf' is not a finite number"),
        (["--resolution", "1e-9"], "resolution: 1e-09 deg gives 7.2e+11 crank angles per cycle"),
        (["--speeds", "1000:nan:50"], "--speeds: START:STOP:STEP must be finite"),
        (["--speeds", "1000:inf:50"], "--speeds: START:STOP:STEP must be finite"),
        (["--speeds", "1000:4000:0.0001"], "--speeds: '1000:4000:0.0001' gives 30,000,001 speeds"),
        (["--speeds", "1000:4000:-5"], "--speeds: need 0 < START <= STOP and STEP > 0"),
        (["--speed", "nan"], "--speed: 'nan' is not a finite speed"),
        (["--speed", "inf"], "--speed: 'inf' is not a finite speed"),
        (["--speed", "-5"], "--speed: '-5' must be a positive speed up to 100000 rpm"),
        (["--speed", "1e12"], "--speed: '1e12' must be a positive speed"),
        (["--speed", "9**9**9 rpm"], "--speed: cannot read '9**9**9 rpm' as a speed"),
    ],
)
def test_bad_speeds_and_resolutions(tmp_path, capsys, monkeypatch, argv, fragment):
    """Reproducers: ``--speeds 1000:nan:50`` and ``:inf:`` raised; a tiny resolution tried
    to allocate terabytes."""
    monkeypatch.chdir(tmp_path)
    assert main(["rigid", "three-cylinder", *argv, "-o", "r.nc", "-q"]) == 2
    line = _one_error_line(capsys)
    assert line.startswith("cranktrain rigid: error: ") and fragment in line
    assert not list(tmp_path.iterdir())


@pytest.mark.parametrize(
    ("argv", "fragment"),
    [
        (["dynamics", "three-cylinder", "--harmonics", "1000000000"], "argument --harmonics"),
        (["dynamics", "three-cylinder", "--cycles", "nan"], "argument --cycles: 'nan'"),
        (
            ["modes", "three-cylinder", "--modes", "100000"],
            "argument -n/--modes: '100000' must be at most 500",
        ),
        (["design", "opposed-piston", "--samples", "1000000000000"], "argument -n/--samples"),
        (["torsion", "three-cylinder", "--max-order", "1e9"], "argument --max-order"),
        (["m53", "three-cylinder", "--K", "nan"], "argument --K: 'nan' is not a finite number"),
    ],
)
def test_bad_options_are_one_line(tmp_path, capsys, monkeypatch, argv, fragment):
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    line = _one_error_line(capsys)
    assert fragment in line and line.endswith(f"(see cranktrain {argv[0]} --help)")


def test_output_naming_an_existing_file_or_folder(tmp_path, capsys, monkeypatch):
    """Reproducer: ``run -o`` naming an existing file raised."""
    monkeypatch.chdir(tmp_path)
    Path("f.txt").write_text("x")
    assert main(["run", "three-cylinder", "-o", "f.txt", "-q"]) == 2
    assert "-o: 'f.txt' is a file, not a folder" in _one_error_line(capsys)
    Path("d").mkdir()
    assert main(["rigid", "three-cylinder", "-o", "d", "-q"]) == 2
    assert "-o: 'd' is a folder; give a file name" in _one_error_line(capsys)
    assert main(["rigid", "three-cylinder", "-o", "f.txt/r.nc", "-q"]) == 2
    assert "-o: 'f.txt' is a file, not a folder" in _one_error_line(capsys)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["d", "f.txt"]


def test_os_errors_are_one_line_naming_the_path(tmp_path, capsys, monkeypatch):
    """A refused write (here a permission, simulated: the tests run as root) is one line naming
    the file, exit status 1."""
    import cranktrain.results

    def refuse(ds, path):
        raise PermissionError(13, "Permission denied", str(path))

    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(cranktrain.results, "write_dataset", refuse)
    assert main(["rigid", "three-cylinder", "-o", "r.nc", "-q"]) == 1
    assert _one_error_line(capsys) == "cranktrain rigid: error: r.nc: Permission denied"


@pytest.fixture
def full_disk(tmp_path):
    """A 1 MB tmpfs (needs root and a mount namespace that allows it; skipped otherwise)."""
    mnt = tmp_path / "small"
    mnt.mkdir()
    if os.geteuid() != 0:
        pytest.skip("mounting a small tmpfs needs root")
    done = subprocess.run(
        ["mount", "-t", "tmpfs", "-o", "size=1m", "tmpfs", str(mnt)], capture_output=True
    )
    if done.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here: {done.stderr.decode().strip()}")
    yield mnt
    subprocess.run(["umount", str(mnt)], check=True)


def test_full_disk_is_one_line_and_leaves_nothing(full_disk):
    """Reproducer: a full disk gave a raw ENOSPC traceback (and, inside HDF5, a segmentation
    fault at exit).  In a fresh process, as a user runs it."""
    out = full_disk / "r.nc"
    done = subprocess.run(
        [*CLI, "rigid", "three-cylinder", "--speeds", "1000:4000:100", "-o", str(out), "-q"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 1, done.stderr
    assert done.stderr.splitlines() == [f"cranktrain rigid: error: {out}: No space left on device"]
    assert list(full_disk.iterdir()) == []  # no partial file, no temporary file


def test_full_disk_during_run(full_disk, tmp_path):
    from cranktrain.spec import example_path

    text = example_path("three-cylinder").read_text()
    bare = text[: text.index("[crankshaft]")] + text[text.index("[operating]") :]
    engine = tmp_path / "e.toml"
    engine.write_text(bare[: bare.index("[torsion]")])
    done = subprocess.run(
        [*CLI, "run", str(engine), "-o", str(full_disk), "-q"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 1, done.stderr
    (line,) = done.stderr.splitlines()
    assert line.startswith(f"cranktrain run: error: {full_disk}/") and line.endswith(
        ": No space left on device"
    )
    assert not list(full_disk.rglob("*.part"))


def test_sn_fit_on_a_file_that_is_not_text(tmp_path, capsys):
    """Reproducer: ``sn-fit`` on a non-UTF-8 file raised."""
    path = tmp_path / "t.csv"
    path.write_bytes(b"\xff\xfe\x81amplitude")
    assert main(["sn-fit", str(path)]) == 2
    assert _one_error_line(capsys) == f"cranktrain sn-fit: error: {path}: not a UTF-8 text file"


def test_engine_name_cannot_lead_out_of_the_cache(tmp_path, monkeypatch):
    """Reproducer: ``name = "../../escaped"`` wrote a reduced-body file outside the cache
    folder and the working directory (cli/dynamics.py)."""
    from dataclasses import replace

    from cranktrain.cli.dynamics_bodies import CACHE, reduced_body_cache
    from cranktrain.spec import load_engine

    monkeypatch.chdir(tmp_path)
    engine = load_engine("three-cylinder")
    for name in ("../../escaped", "/etc/passwd", "..", "a/../../b", "\\..\\x", ".hidden"):
        path = reduced_body_cache(replace(engine, name=name), 12.0, 24)
        assert path.parent == Path(CACHE)
        assert path.resolve().parent == (tmp_path / CACHE).resolve()
        assert not path.name.startswith(".")


@given(st.text(max_size=200))
def test_safe_name_is_one_harmless_component(text):
    name = safe_name(text)
    assert name and "/" not in name and "\\" not in name and not name.startswith(".")
    assert Path(name).name == name and len(name) <= 80


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (
            ["dynamics", "three-cylinder", "--mesh-size", "0 mm"],
            "--mesh-size: must be a positive length, got '0 mm'",
        ),
        # a bare number meant mm in dynamics and m in mesh/reduce: the unit is asked for
        (
            ["dynamics", "three-cylinder", "--mesh-size", "12"],
            "--mesh-size: give the unit, e.g. '12 mm'",
        ),
        (["reduce", "three-cylinder", "--size", "16 s"], "--size: '16 s' is not a length"),
    ],
)
def test_element_sizes_take_units(tmp_path, capsys, monkeypatch, argv, message):
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0]
    assert list(tmp_path.iterdir()) == []  # refused before any work
