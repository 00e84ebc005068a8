"""Energy balance of the time integrator (issue 8: with zero damping and no gas load the energy is
conserved to the integrator's order).

At prescribed speed the quantity the model conserves is E* = E - omega L_z (the crankshaft's Jacobi
integral in the turning frame plus the rods' and pistons' kinetic energy; see
`CrankTrainModel.energy`), with dE*/dt = -omega tau_rods.  Without rods the system is autonomous in
the turning frame and E* is a quadratic invariant: the trapezoidal rule (rho_inf = 1) keeps it to
round-off.  With rods the balance error must fall at second order with the step."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from dynamics_support import synthetic_crank


@pytest.fixture(scope="module")
def model():
    from cranktrain.dynamics.multibody.bodies import body_from_reduced
    from cranktrain.dynamics.multibody.engine_model import crank_train_model
    from cranktrain.spec import load_engine

    body = body_from_reduced(synthetic_crank()[0])
    body = body.with_damping(np.zeros_like(body.damping))
    return crank_train_model(load_engine("three-cylinder"), body, 3000 * np.pi / 30, gas=False)


def _run(model, steps, rho, cycles=0.05):
    from cranktrain.dynamics.multibody.time_domain import initial_state, integrate

    q0, qd0 = initial_state(model)
    rng = np.random.default_rng(7)
    kick = (1e-2 * np.max(np.abs(qd0)) + 1e-4) * rng.standard_normal(q0.size)  # excite vibration
    return integrate(model, cycles, steps, rho_inf=rho, q0=q0, qd0=qd0 + kick)


def _balance(model, res):
    e = model.energy(res.t, res.q, res.qd)
    p = -model.omega * model.rod_torque(res.t, res.q, res.qd, res.qdd)
    w = np.concatenate([[0.0], np.cumsum(0.5 * (p[1:] + p[:-1]) * np.diff(res.t))])
    return e - e[0] - w, e


def test_crankshaft_alone_conserves_its_energy_to_round_off(model):
    alone = dataclasses.replace(model, cylinders=())
    res = _run(alone, 2880, 1.0)
    bal, _e = _balance(alone, res)
    vib = np.max(np.abs(0.5 * np.einsum("ti,ij,tj->t", res.qd, alone.body.mass, res.qd)))
    assert np.max(np.abs(bal)) < 1e-7 * vib
    damped = _run(alone, 2880, 0.6)
    bal_d, _ = _balance(alone, damped)
    assert bal_d[-1] < -1e-4 * vib  # numerical dissipation of rho_inf < 1 removes energy


def test_energy_balance_with_rods_converges_at_second_order(model):
    errs = []
    for steps in (1440, 2880):
        bal, e = _balance(model, _run(model, steps, 1.0))
        errs.append(np.max(np.abs(bal)) / np.ptp(e))
    rate = np.log2(errs[0] / errs[1])
    assert errs[0] < 1e-3
    assert 1.7 < rate < 2.6, (errs, rate)
