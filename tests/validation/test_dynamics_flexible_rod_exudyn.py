"""Peer check of the flexible rod (issue 8): the same reduced rod in Exudyn.

Exudyn gets the rod's full FE mass and stiffness, its nodes and our Craig-Bampton basis
without the big-end interface's six coordinates (the rigid motions that Exudyn's floating
frame carries instead: the frame is the big-end spider), and without the small end's three
out-of-plane coordinates (held in our planar rod too).  It computes its own reduced matrices
and floating-frame invariants (``ObjectFFRFreducedOrderInterface``) and integrates the full
nonlinear floating-frame equations (``ObjectFFRFreducedOrder``).  The big end follows the
crankpin motion of our periodic solution (coordinate constraints on the frame node, its
out-of-plane coordinates held, its rotation free: the revolute joint); the small end is joined
(``ObjectJointRevolute2D``) to a piston guided by a prismatic joint and loaded by the same gas
force.  Both models damp the rod by the same stiffness-proportional matrix ``beta K``.

Compared over cylinder 1's firing (half a cycle, from our state at t = 0): the rod stretch
(Exudyn: the small end's axial coordinate in the big-end frame, equal to ours to first order
in the eye rotation) and the force of the rod on the crankpin (minus the constraint forces).
"""

from __future__ import annotations

import numpy as np
import pytest

from dynamics_exudyn_model import _centred_weights, add_ffrf_body, add_piston
from dynamics_rod_support import reduced_rod, with_rods
from dynamics_support import synthetic_crank

exu = pytest.importorskip("exudyn")

W = 3800 * np.pi / 30
# Exudyn's generalized-alpha: with little numerical damping (0.9) its constraint forces
# carry a start-up transient from the initial accelerations (about 10 % of the pin force,
# decaying over ~100 steps, measured); 0.3 damps it within 10 steps
RHO = 0.3
SKIP = 10  # steps left out of the comparison (0.25 deg of crank angle each)
BETA = 3e-6  # stiffness-proportional damping [s]: 2 % at the rod's first mode (2.2 kHz)


def _exudyn_rod(model, k, ss, rb, K, M, cycles, steps_per_cycle):
    import exudyn.itemInterface as eii

    cyl = model.cylinders[k]
    rod, sl = cyl.rod, cyl.slider
    names = [i.name for i in rb.interfaces]
    kb, ks = names.index("big_end"), names.index("small_end")
    B = np.asarray(rb.interface_map)
    drop = [int(np.argmax(np.abs(B[6 * kb + c]))) for c in range(6)]
    drop += [int(np.argmax(np.abs(B[6 * ks + c]))) for c in (2, 3, 4)]  # SE uz, rx, ry
    keep = np.setdiff1d(np.arange(rb.n_coordinates), drop)
    ix = {
        "ux": int(np.argmax(np.abs(B[6 * ks + 0]))),
        "uy": int(np.argmax(np.abs(B[6 * ks + 1]))),
        "rz": int(np.argmax(np.abs(B[6 * ks + 5]))),
    }
    be_rz = int(np.argmax(np.abs(B[6 * kb + 5])))

    # our state at t = 0: crankpin, rod coordinates -> CB coordinates in the big-end frame
    t0 = np.zeros(1)
    q, qd, qdd = ss.sample(t0)
    R = model.rotation(model.theta(t0))
    p, v, _ = model.pin_kinematics(k, R, q, qd, qdd)
    st = model.cylinder_state(k, p, v, 0 * v, q, qd, qdd, model.gas(cyl, model.theta(t0)))
    idx = model.rod_coordinates(k)
    L = rod.length

    def to_exudyn(x):
        qcb = rod.basis @ x
        th = qcb[be_rz]  # big-end spider rotation relative to the chord
        rel = qcb.copy()
        rel[be_rz] -= th
        rel[ix["uy"]] -= th * L
        rel[ix["rz"]] -= th
        return th, rel[keep]

    th0, z0 = to_exudyn(q[0, idx])
    thd0, zd0 = to_exudyn(qd[0, idx])
    phi0 = float(st.rod_angle[0]) + th0
    phid0 = float(st.rod_angular_velocity[0]) + thd0

    se_nodes = np.asarray(rb.interfaces[ks].nodes)
    dofs = (3 * se_nodes[:, None] + np.arange(3)).ravel()

    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    ground = mbs.AddObject(eii.ObjectGround(referencePosition=[0, 0, 0]))
    n_ground = mbs.AddNode(eii.NodePointGround(referenceCoordinates=[0, 0, 0]))
    m_gc = mbs.AddMarker(eii.MarkerNodeCoordinate(nodeNumber=n_ground, coordinate=0))
    n_frame, n_modal, body = add_ffrf_body(
        mbs,
        rb.nodes,
        K,
        M,
        np.asarray(rb.displacement_modes)[:, keep],
        dofs,
        (
            [float(p[0, 0]), float(p[0, 1]), 0.0, 0.0, 0.0, phi0],
            [float(v[0, 0]), float(v[0, 1]), 0.0, 0.0, 0.0, phid0],
        ),
        (z0, zd0),
        lambda k_reduced: BETA * k_reduced,
    )
    # big end on our crankpin trajectory; out of plane held; rotation about z free
    # our crankpin trajectory as its own Fourier series (evaluating the full band-limited
    # solution per Newton iteration would dominate the run time; a piecewise-linear table
    # would make the prescribed acceleration, hence the constraint force, jump)
    n_s = ss.q.shape[0]
    tg = ss.period * np.arange(n_s) / n_s
    pg = model.pin_kinematics(k, model.rotation(model.theta(tg)), *ss.sample(tg))[0]
    coef = np.fft.rfft(pg, axis=0) / n_s
    coef[1:] *= 2.0
    harm = 2 * np.pi / ss.period * np.arange(coef.shape[0])

    def pin(t, c):
        return float(np.real(np.exp(1j * harm * t) @ coef[:, c]))

    pin_constraints = []
    for c in range(5):
        m = mbs.AddMarker(eii.MarkerNodeCoordinate(nodeNumber=n_frame, coordinate=c))
        kw = {}
        if c < 2:
            kw["offsetUserFunction"] = lambda mbs, t, item, offset, c=c: pin(t, c)
        pin_constraints.append(
            mbs.AddObject(eii.CoordinateConstraint(markerNumbers=[m_gc, m], **kw))
        )
    m_small = mbs.AddMarker(
        eii.MarkerSuperElementPosition(
            bodyNumber=body,
            meshNodeNumbers=list(range(len(se_nodes))),
            weightingFactors=_centred_weights(
                np.asarray(rb.nodes)[se_nodes], np.asarray(rb.interfaces[ks].reference)
            ).tolist(),
        )
    )
    ea, eb = sl.axes
    s, sd = float(st.piston_position[0]), float(st.piston_velocity[0])
    small, small_v = s * ea + sl.pin_offset * eb, sd * ea
    add_piston(mbs, ground, sl, small, small_v, m_small, ea, eb, cyl.gas_force, W)
    sens = [
        mbs.AddSensor(
            eii.SensorObject(
                objectNumber=pc,
                storeInternal=True,
                writeToFile=False,
                outputVariableType=exu.OutputVariableType.Force,
            )
        )
        for pc in pin_constraints[:2]
    ]
    s_modal = mbs.AddSensor(
        eii.SensorNode(
            nodeNumber=n_modal,
            storeInternal=True,
            writeToFile=False,
            outputVariableType=exu.OutputVariableType.Coordinates,
        )
    )
    mbs.Assemble()
    dt = 4 * np.pi / W / steps_per_cycle
    settings = exu.SimulationSettings()
    n_steps = round(steps_per_cycle * cycles)
    settings.timeIntegration.numberOfSteps = n_steps
    settings.timeIntegration.endTime = n_steps * dt
    settings.timeIntegration.generalizedAlpha.spectralRadius = RHO
    settings.timeIntegration.newton.relativeTolerance = 1e-9
    settings.timeIntegration.newton.absoluteTolerance = 1e-9
    settings.timeIntegration.verboseMode = 0
    settings.timeIntegration.adaptiveStep = False
    settings.solution.file.write = False
    settings.solution.sensors.writePeriod = dt
    settings.linearSolver.solverType = exu.LinearSolverType.EigenSparse
    exu.SolveDynamic(mbs, settings)
    force = np.stack([mbs.GetSensorStoredData(s_)[1:, 1] for s_ in sens], -1)
    data = mbs.GetSensorStoredData(s_modal)
    kept = list(keep)
    stretch = data[1:, 1 + kept.index(ix["ux"])]
    return data[1:, 0], stretch, force


@pytest.fixture(scope="module")
def setup():
    from cranktrain.dynamics.multibody.bodies import body_from_reduced
    from cranktrain.dynamics.multibody.engine_model import crank_train_model
    from cranktrain.dynamics.multibody.flexible_rod import rod_from_reduced
    from cranktrain.dynamics.multibody.steady_state import periodic_steady_state
    from cranktrain.spec import load_engine

    rb, _mesh, K, M = reduced_rod()
    rod = rod_from_reduced(rb)
    rod = rod.with_damping(BETA * rod.stiffness)
    crank = body_from_reduced(synthetic_crank()[0])
    model = with_rods(crank_train_model(load_engine("three-cylinder"), crank, W), rod)
    ss = periodic_steady_state(model, harmonics=64, adaptive=False)
    return model, ss, rb, K, M


def test_exudyn_rod_on_our_crankpin_motion_gives_our_stretch_and_pin_force(setup):
    model, ss, rb, K, M = setup
    t, stretch_ex, force_ex = _exudyn_rod(model, 0, ss, rb, K, M, 0.5, 1440)
    q, qd, qdd = ss.sample(t)
    R = model.rotation(model.theta(t))
    p, v, a = model.pin_kinematics(0, R, q, qd, qdd)
    cyl = model.cylinders[0]
    F = model.cylinder_state(0, p, v, a, q, qd, qdd, model.gas(cyl, model.theta(t))).force
    stretch = q[:, model.rod_coordinates(0)[0]]
    s_err = np.max(np.abs(stretch_ex - stretch)) / np.max(np.abs(stretch))
    f_err = np.max(np.abs(force_ex - F)[SKIP:]) / np.max(np.abs(F))
    # issue 8 / brief: within 2 %; measured 7.6e-4 (stretch) and 6.3e-4 (pin force)
    assert s_err < 2e-2, s_err
    assert f_err < 2e-2, f_err
