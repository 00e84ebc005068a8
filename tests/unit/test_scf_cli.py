"""``cranktrain scf`` and ``cranktrain m53 --scf``: end to end on a coarse one-bay mesh, the file
read back (.nc and .csv), and every bad input refused in one line naming the field.

The FE-versus-formula agreement itself is checked in
``tests/validation/test_scf_ur_m53.py``; here the mesh is as coarse as the fillets allow
(fillet elements 1.5 r, global 8 mm: about 25k nodes, a few seconds) because only the
plumbing is under test.
"""

from __future__ import annotations

import re
from importlib.resources import files

import numpy as np
import pytest
import xarray as xr

from cranktrain.cli.main import main
from cranktrain.durability.scf import FACTORS
from cranktrain.durability.scf_file import m53_factors, read_scf
from cranktrain.errors import EngineSpecError

#: The coarsest mesh of the bay that still carries its fillets (CLI plumbing only).
COARSE = ["--fillet-size-factor", "1.5", "--size", "8 mm"]


def _one_error_line(capsys) -> str:
    lines = [ln for ln in capsys.readouterr().err.splitlines() if ln.strip()]
    assert len(lines) == 1, lines
    return lines[0]


@pytest.fixture(scope="module")
def scf_files(tmp_path_factory):
    """``cranktrain scf three-cylinder`` written once as .nc (and its printout), then as .csv
    from the same results."""
    import contextlib
    import io

    folder = tmp_path_factory.mktemp("scf")
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        assert main(["scf", "three-cylinder", *COARSE, "-q", "-o", str(folder / "scf.nc")]) == 0
    ds = xr.load_dataset(folder / "scf.nc", engine="h5netcdf")
    from cranktrain.results import write_dataset

    write_dataset(ds, folder / "scf.csv")
    return folder, out.getvalue()


def test_scf_prints_fe_beside_ur_m53_with_validity_and_mesh_quality(scf_files):
    folder, out = scf_files
    assert "finite elements (UR M53 App. III) vs UR M53 formulas" in out
    for throw in (1, 2, 3):  # three equal bays: solved once, listed per throw
        assert re.search(rf"^throw {throw}: [\d,]+ nodes", out, re.M)
    for factor in FACTORS:
        rows = re.findall(rf"^  {factor}\s+([\d.]+)\s+([\d.]+)\s+([\d.]+)", out, re.M)
        assert len(rows) == 3
        fe, emp, ratio = (float(v) for v in rows[0])
        assert ratio == pytest.approx(fe / emp, abs=2e-3)
    assert out.count("validity (inside UR M53 §3.1)") == 3
    assert "mesh quality (UR M53 App. III §2.3)" in out and "< 0.03" in out
    ds = read_scf(folder / "scf.nc")
    assert list(ds["throw"].values) == [1, 2, 3] and list(ds["factor"].values) == list(FACTORS)
    np.testing.assert_allclose(ds["fe"].sel(throw=1), ds["fe"].sel(throw=3))
    assert (ds["covered"] == 1).all() and (ds["in_range"] == 1).all()


def test_scf_csv_reads_back_as_the_nc(scf_files):
    folder, _ = scf_files
    nc, csv = read_scf(folder / "scf.nc"), read_scf(folder / "scf.csv")
    np.testing.assert_allclose(
        csv["fe"].sel(factor=list(FACTORS)), nc["fe"].sel(factor=list(FACTORS)), rtol=1e-9
    )


def _q_rows(out: str) -> dict[tuple[int, str], tuple[float, float, float]]:
    """(throw, location) -> (SCF_bend, SCF_tors, Q) of the m53 table."""
    rows = re.findall(
        r"^\s*(\d+)\s+\d+\s+(crankpin fillet|journal fillet|oil bore)\s+([\d.]+)\s+([\d.]+)"
        r"\s+[\d.]+\s+[\d.]+\s+([\d.]+)",
        out,
        re.M,
    )
    return {(int(t), loc): (float(b), float(s), float(q)) for t, loc, b, s, q in rows}


@pytest.mark.parametrize("suffix", [".nc", ".csv"])
def test_m53_uses_the_fe_factors_of_the_scf_file(scf_files, capsys, suffix):
    folder, _ = scf_files
    assert main(["m53", "three-cylinder", "--speed", "3800"]) == 0
    empirical = _q_rows(capsys.readouterr().out)
    path = folder / f"scf{suffix}"
    assert main(["m53", "three-cylinder", "--speed", "3800", "--scf", str(path)]) == 0
    out = capsys.readouterr().out
    fe = _q_rows(out)
    assert f"fillet SCFs from {path}" in out
    assert f"note: fillet SCFs: finite elements (UR M53 App. III) from {path}" in out
    ds = read_scf(path)
    assert set(fe) == set(empirical)
    for (throw, loc), (bend, tors, q) in fe.items():
        if loc == "crankpin fillet":
            want = ds["fe"].sel(throw=throw, factor=["alpha_B", "alpha_T"]).values
            assert (bend, tors) == pytest.approx(want, abs=6e-4)
        elif loc == "journal fillet":
            want = ds["fe"].sel(throw=throw, factor=["beta_B", "beta_T"]).values
            assert (bend, tors) == pytest.approx(want, abs=6e-4)
        else:  # oil bore: the FE guidance does not cover it, the empirical factors stay
            assert (bend, tors, q) == empirical[(throw, loc)]
    # lower SCFs than the formulas give a larger Q, higher ones a smaller Q
    pin = fe[(1, "crankpin fillet")]
    emp_pin = empirical[(1, "crankpin fillet")]
    if pin[0] < emp_pin[0] and pin[1] < emp_pin[1]:
        assert pin[2] >= emp_pin[2]


def test_m53_factors_refuse_another_geometry(scf_files):
    from dataclasses import replace

    from cranktrain.durability.m53_engine import crank_throws
    from cranktrain.spec import load_engine

    folder, _ = scf_files
    ds = read_scf(folder / "scf.nc")
    _, throw, _ = crank_throws(load_engine("three-cylinder").crankshaft)[0]
    scf = m53_factors(ds, 1, throw)
    assert scf.alpha_B == pytest.approx(float(ds["fe"].sel(throw=1, factor="alpha_B")))
    assert scf.gamma_B is None  # the example has no oil bore
    with pytest.raises(EngineSpecError, match=r"--scf: .* web_thickness = 17 mm, the engine has"):
        m53_factors(ds, 1, replace(throw, web_thickness=0.018))
    # the FE factors depend on the bores: a file of the unbored throw does not fit a bored one
    with pytest.raises(EngineSpecError, match=r"crankpin_bore = 0 mm, the engine has 12 mm"):
        m53_factors(ds, 1, replace(throw, crankpin_bore=0.012))
    with pytest.raises(EngineSpecError, match="has no throw 4"):
        m53_factors(ds, 4, throw)


def _engine_with(tmp_path, old: str, new: str):
    text = (files("cranktrain.examples") / "three-cylinder.toml").read_text()
    assert old in text
    p = tmp_path / "i3.toml"
    p.write_text(text.replace(old, new))
    return p


@pytest.mark.parametrize(
    ("argv", "fragment"),
    [
        (["--fillet-size-factor", "0"], "argument --fillet-size-factor: '0' must be more than 0"),
        (["--fillet-size-factor", "-1"], "argument --fillet-size-factor: '-1' must be more than"),
        (["--fillet-size-factor", "3"], "argument --fillet-size-factor: '3' must be at most 2"),
        (["--fillet-size-factor", "nan"], "argument --fillet-size-factor: 'nan' is not a finite"),
        (["--fillet-size-factor", "x"], "argument --fillet-size-factor: 'x' is not a number"),
        (["--size", "-3 mm"], "--size: must be a positive length, got '-3 mm'"),
        (["--size", "0"], "--size: must be a positive length"),
        (["--size", "3 s"], "--size"),
        (["--size", "abc"], "--size"),
        (["--throw", "0"], "argument --throw: '0' must be at least 1"),
        (["--throw", "7"], "--throw: throw 7 does not lie between two main journals"),
        (["-o", "scf.txt"], "-o: 'scf.txt' has an unknown extension (use .nc or .csv)"),
        (["-o", "sub/"], "-o: 'sub/' is a folder"),
    ],
)
def test_scf_bad_options_one_line(tmp_path, capsys, monkeypatch, argv, fragment):
    monkeypatch.chdir(tmp_path)
    assert main(["scf", "three-cylinder", "-q", *argv]) == 2
    line = _one_error_line(capsys)
    assert line.startswith("cranktrain scf: error: ") and fragment in line, line
    assert not list(tmp_path.iterdir())  # nothing written


def test_scf_engine_without_crankshaft_one_line(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    keep, skip = [], False
    for line in (files("cranktrain.examples") / "three-cylinder.toml").read_text().splitlines():
        if line.startswith("["):
            skip = line.lstrip("[").split("]")[0].split(".")[0] == "crankshaft"
        if not skip:
            keep.append(line)
    p = tmp_path / "bare.toml"
    p.write_text("\n".join(keep) + "\n")
    assert main(["scf", str(p), "-q"]) == 2
    assert "no [crankshaft] section" in _one_error_line(capsys)


def test_scf_fillet_too_large_for_the_half_journal_one_line(tmp_path, capsys):
    # 6 mm fillets on an 11 mm half journal: the one-bay model cannot carry them
    p = _engine_with(tmp_path, 'fillet_radius_journal = "2.5 mm"', 'fillet_radius_journal = "6 mm"')
    assert main(["scf", str(p), "-q", "-o", str(tmp_path / "s.nc")]) == 2
    line = _one_error_line(capsys)
    assert line.startswith("cranktrain scf: error: ") and "crankshaft." in line, line


def test_m53_bad_scf_files_one_line(scf_files, tmp_path, capsys):
    folder, _ = scf_files
    text = tmp_path / "notes.txt"
    text.write_text("hello")
    garbage = tmp_path / "garbage.nc"
    garbage.write_text("not netcdf")
    other = tmp_path / "other.nc"
    xr.Dataset({"x": ("t", [1.0])}).to_netcdf(other, engine="h5netcdf")
    orphan = tmp_path / "orphan.csv"  # a CSV without its throw-dimension sibling
    orphan.write_text((folder / "scf.csv").read_text())
    bad_csv = tmp_path / "bad.csv"
    bad_csv.write_text("a,b\n1,2\n")
    old = tmp_path / "old.nc"  # format 1: no bores among the dimensions
    first = xr.load_dataset(folder / "scf.nc", engine="h5netcdf")
    first = first.drop_sel(dimension=["crankpin_bore", "journal_bore"])
    first.attrs["format"] = "cranktrain-scf 1"
    first.to_netcdf(old, engine="h5netcdf")
    thicker = _engine_with(tmp_path, 'web_thickness = "17 mm"', 'web_thickness = "18 mm"')
    cases = [
        (["three-cylinder", "--scf", str(tmp_path / "missing.nc")], "--scf: no file"),
        (["three-cylinder", "--scf", str(text)], "is not a .nc or .csv file"),
        (["three-cylinder", "--scf", str(garbage)], "--scf: cannot read"),
        (["three-cylinder", "--scf", str(other)], "was not written by `cranktrain scf`"),
        (["three-cylinder", "--scf", str(orphan)], "throw dimensions orphan.throw-dimension.csv"),
        (["three-cylinder", "--scf", str(bad_csv)], "was not written by `cranktrain scf`"),
        ([str(thicker), "--scf", str(folder / "scf.nc")], "web_thickness = 17 mm, the engine has"),
        (["opposed-piston", "--scf", str(folder / "scf.nc")], "no throw sits alone"),
    ]
    # a format-1 file (no bores; its bay models were solid) reads as bores of zero
    old_ds = read_scf(old)
    assert list(old_ds["dimension"].values) == list(read_scf(folder / "scf.nc")["dimension"].values)
    assert float(old_ds["dimensions"].sel(throw=1, dimension="crankpin_bore")) == 0.0
    assert main(["m53", "three-cylinder", "--scf", str(old), "--speed", "3800"]) == 0
    capsys.readouterr()
    for argv, fragment in cases:
        assert main(["m53", *argv, "--speed", "3800"]) == 2, argv
        line = _one_error_line(capsys)
        assert line.startswith("cranktrain m53: error: ") and fragment in line, line


def test_scf_membrane_recovery(scf_files, tmp_path):
    """``--recovery membrane`` reads the fillet stress from the surface strain (plane stress,
    ``cranktrain.flex.surface_stress``): stated in the file; the torsion factors, where the
    fillet stress is shear in the surface, agree with nodal averaging to 1.5 % on this coarse
    mesh (the stepped shaft of docs/fatigue.md: 1.361 against 1.362), the bending ones differ
    by what the nodal average's normal derivative adds (12 % higher with the membrane here)."""
    folder, _ = scf_files
    out = tmp_path / "membrane.nc"
    assert (
        main(["scf", "three-cylinder", *COARSE, "--recovery", "membrane", "-q", "-o", str(out)])
        == 0
    )
    mem, nodal = read_scf(out), read_scf(folder / "scf.nc")
    assert xr.load_dataset(out, engine="h5netcdf").attrs["recovery"] == "membrane"
    for f in ("alpha_T", "beta_T"):
        np.testing.assert_allclose(mem["fe"].sel(factor=f), nodal["fe"].sel(factor=f), rtol=0.015)
    assert np.all(np.isfinite(mem["fe"].values))
