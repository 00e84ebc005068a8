"""One function per finite-element stage (mesh → K, M → modes → reduced body) and one
precedence for the number of modes (issue 24)."""

from __future__ import annotations

import ast
import copy
from pathlib import Path

import pytest

from cranktrain.errors import EngineSpecError
from cranktrain.flex.crankshaft_fe import DEFAULT_MODES, fe_material, fe_matrices, mode_count
from cranktrain.spec import parse_engine
from cranktrain.study.fidelity import FIDELITIES

SRC = Path(__file__).parents[2] / "src" / "cranktrain"


def _with_modes(engine_dict, modes):
    d = copy.deepcopy(engine_dict)
    d.setdefault("crankshaft", {}).setdefault("reduction", {})["modes"] = modes
    return d


def test_modes_precedence_command_line_engine_file_fidelity_default(engine_dict):
    plain = parse_engine(engine_dict)
    assert plain.crankshaft.reduction.modes is None
    assert mode_count(None, plain) == DEFAULT_MODES == 24
    assert mode_count(None, plain, FIDELITIES["draft"]) == 12
    assert mode_count(None, plain, FIDELITIES["fine"]) == 40
    filed = parse_engine(_with_modes(engine_dict, 18))
    assert filed.crankshaft.reduction.modes == 18
    assert mode_count(None, filed, FIDELITIES["fine"]) == 18  # engine file over the preset
    assert mode_count(7, filed, FIDELITIES["fine"]) == 7  # command line over everything
    assert mode_count(None) == DEFAULT_MODES  # no engine, no preset


@pytest.mark.parametrize("bad", [0, 501, 2.5, "24"])
def test_bad_engine_file_modes_is_one_line_naming_the_field(engine_dict, bad):
    with pytest.raises(EngineSpecError) as info:
        parse_engine(_with_modes(engine_dict, bad))
    msg = str(info.value)
    assert "crankshaft.reduction.modes" in msg and "\n" not in msg


def test_the_pipeline_runs_the_resolved_number_of_modes(engine_dict, tmp_path):
    """The fidelity the stages read carries the resolved count: the engine file's 18 over the
    draft preset's 12, and --modes over both (the report and the cache keys read it there)."""
    from cranktrain.study import pipeline

    seen = []

    def record(ctx):
        seen.append(ctx.fidelity.n_modes)

    engine = parse_engine(_with_modes(engine_dict, 18))
    stages = pipeline.STAGES
    try:
        pipeline.STAGES = [("record", record)]
        pipeline.run_pipeline(engine, tmp_path / "a", fidelity="draft", quiet=True)
        pipeline.run_pipeline(engine, tmp_path / "b", fidelity="draft", modes=9, quiet=True)
    finally:
        pipeline.STAGES = stages
    assert seen == [18, 9]


def test_missing_elastic_constants_name_the_material(engine_dict):
    d = copy.deepcopy(engine_dict)
    d["materials"]["crankshaft"].pop("youngs_modulus")
    with pytest.raises(EngineSpecError, match=r"^materials\.crankshaft: .*youngs_modulus"):
        fe_material(parse_engine(d))


def test_fe_matrices_refuses_a_mesh_too_large_for_the_memory(box_mesh, monkeypatch):
    """The memory check is part of the K, M stage: a mesh that cannot fit is refused before
    assembly, naming the mesh."""
    from cranktrain.errors import SolverError
    from cranktrain.flex import solvers

    monkeypatch.setattr(solvers, "available_memory", lambda: 1e6)
    with pytest.raises(SolverError, match=r"^the test box has 1,533 nodes .* needs about"):
        fe_matrices(box_mesh, 2.1e11, 0.3, 7850.0, what="the test box")


def test_fe_matrices_mass_is_density_times_volume(box_mesh):
    """Reference: a 60 x 20 x 20 mm box of steel weighs ρ V = 7850 kg/m³ × 24e-6 m³."""
    _K, M = fe_matrices(box_mesh, 2.1e11, 0.3, 7850.0)
    assert float(M.sum()) / 3 == pytest.approx(7850.0 * 0.06 * 0.02 * 0.02, rel=1e-12)


def _calls(name: str) -> list[str]:
    """Modules of src/cranktrain that call `name` (a function or attribute of that name)."""
    found = []
    for path in sorted(SRC.rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Call):
                f = node.func
                called = f.id if isinstance(f, ast.Name) else getattr(f, "attr", None)
                if called == name:
                    found.append(str(path.relative_to(SRC)))
    return sorted(set(found))


def test_one_place_assembles_and_checks_memory_for_the_fe_stages():
    """grep for a second copy of the K, M stage: the memory check before assembly and the
    assembly itself are called from the stage function alone (the modal and reduction solvers
    check their own factor again, with PARDISO's exact figure)."""
    assert _calls("check_fe_memory") == ["flex/crankshaft_fe.py"]
    assert _calls("assemble") == ["flex/crankshaft_fe.py"]
    assert _calls("crankshaft_interfaces") == ["flex/crankshaft_fe.py"]
    assert _calls("reduce_crankshaft") == ["flex/crankshaft_fe.py"]


def test_engine_file_modes_change_only_the_modes_and_reduction_keys(engine_dict):
    """The mesh key reads the geometry and mesh options, not the number of modes."""
    from cranktrain.study.crankshaft_stages import crankshaft_inputs

    a = crankshaft_inputs(parse_engine(engine_dict))
    b = crankshaft_inputs(parse_engine(_with_modes(engine_dict, 18)))
    assert a["mesh"] == b["mesh"] and a["modes"] == b["modes"] and a["reduce"] != b["reduce"]


def test_every_fe_subcommand_has_the_same_modes_option():
    from cranktrain.cli.main import build_parser

    parser = build_parser()
    extra = {"convergence": ["--sizes", "12 mm", "8 mm"]}
    for command in ("run", "modes", "reduce", "dynamics", "convergence"):
        base = [command, "three-cylinder", "-o", "x", *extra.get(command, [])]
        assert parser.parse_args([*base, "--modes", "20"]).modes == 20, command
        assert parser.parse_args(base).modes is None, command
