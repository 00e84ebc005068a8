"""A valid 16-throw inline engine reduces at the draft fidelity (issue reproducer: "block Lanczos:
12 eigenpairs not converged ... (raise max_dim or the tolerance)", an option `run` does not
offer).  Its 32 alike webs put the 12 lowest fixed-interface modes in one cluster (20.18-20.30
kHz); the solver enlarges its basis until they converge."""

from __future__ import annotations

import numpy as np
import pytest

from cranktrain.spec import example_path, parse_engine


def inline_16() -> str:
    """The bundled three-cylinder engine stretched to 16 cylinders at 45 deg firing intervals."""
    t = example_path("three-cylinder").read_text()
    a, b = t.index("\n[[cylinder]]") + 1, t.index("# One counterweight per throw")
    cylinders = "".join(f'[[cylinder]]\nthrow_angle = "{45 * k % 360} deg"\n\n' for k in range(16))
    t = t[:a] + cylinders + t[b:]
    t = t[: t.index("# One counterweight per throw")] + t[t.index("# Parametric crankshaft") :]
    t = t.replace("firing_order = [1, 2, 3]\n", "")
    t = t.replace('layout = "J T J T J T J"', 'layout = "' + "J T " * 16 + 'J"')
    t = t.replace("counterweight_webs = [1, 2, 3, 4, 5, 6]", "counterweight_webs = []")
    t = t.replace('counterweight_radius = "64 mm"\n', "").replace(
        'counterweight_angle = "140 deg"\n', ""
    )
    return t[: t.index("# Torsional multi-mass model")]


def test_the_engine_is_valid():
    import tomllib

    engine = parse_engine(tomllib.loads(inline_16()))
    assert len(engine.cylinders) == 16 and engine.n_throws == 16
    assert len(engine.crankshaft.throws) == 16 and len(engine.crankshaft.journals) == 17


@pytest.mark.slow
@pytest.mark.timeout(1800)
def test_sixteen_throws_reduce_at_draft_fidelity(tmp_path, monkeypatch):
    import cranktrain.flex.reduction.craig_bampton as cb
    from cranktrain.flex.assembly import assemble
    from cranktrain.flex.reduction.body import reduce_body
    from cranktrain.flex.reduction.craig_bampton import ModalDamping
    from cranktrain.flex.reduction.crankshaft_interfaces import crankshaft_interfaces
    from cranktrain.geometry.crankshaft import mesh_crankshaft
    from cranktrain.spec import load_engine
    from cranktrain.study.fidelity import FIDELITIES

    path = tmp_path / "inline-16.toml"
    path.write_text(inline_16())
    engine = load_engine(path)
    fid = FIDELITIES["draft"]  # as `cranktrain run` meshes and reduces it
    mesh = mesh_crankshaft(engine.crankshaft, size=fid.mesh_size, refine_fillets=False)
    mat = engine.materials["crankshaft"]
    K, M = assemble(mesh, mat.youngs_modulus, mat.poisson_ratio, mat.density)
    calls = []
    solver = cb.block_lanczos

    def recorded(solve, mass, n, k, **kw):
        lam, X = solver(solve, mass, n, k, **kw)
        # are they eigenpairs of the held crankshaft? (K_ii)^-1 M_ii x = x / lambda, checked
        # with the factor itself (independent of the Lanczos recurrence) while it exists
        residual = np.linalg.norm(solve(mass(X)) - X / lam, axis=0) / np.linalg.norm(
            X / lam, axis=0
        )
        calls.append((lam, residual))
        return lam, X

    monkeypatch.setattr(cb, "block_lanczos", recorded)
    body = reduce_body(
        mesh.nodes,
        mesh.cells,
        K,
        M,
        crankshaft_interfaces(mesh, engine.crankshaft.reduction.spider_map, engine.crankshaft),
        mat.youngs_modulus,
        mat.poisson_ratio,
        mat.density,
        n_modes=fid.n_modes,
        damping=ModalDamping(ratio=engine.crankshaft.reduction.damping),
        precision="single",
    )
    assert body.n_coordinates == 6 * 35 + fid.n_modes  # 17 journals, 16 pins, nose, flange
    ((lam, residual),) = calls
    f = np.sqrt(lam) / (2 * np.pi)
    np.testing.assert_allclose(body.fixed_interface_frequencies, f, rtol=1e-12)
    # a cluster: the 12 lowest lie within 5.3 % of each other (measured with the default
    # averaging spiders; within 1 % on the rigid spiders this test was written for)
    assert np.ptp(f) / f[0] < 0.06
    # ARPACK's criterion at the solver's 1e-9 bounds the residual by about 1e-9 relative
    assert residual.max() < 1e-7
