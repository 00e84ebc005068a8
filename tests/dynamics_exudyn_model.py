"""The flexible crank train built in Exudyn (test-only peer of issue 8).

The *same reduced body*: Exudyn gets the full FE mass and stiffness of our mesh, its node
coordinates and our Craig-Bampton displacement basis without the six interface coordinates of
the flywheel (those are the rigid motions Exudyn's floating frame carries instead, so the
frame follows the flywheel flange; it is the construction of Exudyn's own
``excludeRigidBodyMotion``, which leaves out the static modes of one interface).  From these Exudyn computes its own
reduced matrices and floating-frame inertia invariants (``ObjectFFRFreducedOrderInterface``)
and integrates the full nonlinear floating-frame equations (``ObjectFFRFreducedOrder``, C++
terms, Tait-Bryan frame node).  Only the damping matrix is handed over as ours (the same
sub-block of our modal damping), since Exudyn offers only Rayleigh damping itself.

The rest of the model is built from the same :class:`~cranktrain.dynamics.multibody.model.
CrankTrainModel` data, as in ``tests/rigid_exudyn_model.py``: planar rigid rods (mass, centre of
gravity, inertia) joined by revolute joints (``ObjectJointRevolute2D``, which holds x and y
only, like our planar rods) to the crankpin and to a piston guided by a prismatic joint,
loaded by the model's gas force.  Crankpins and journals are ``MarkerSuperElementPosition``
on the interface node sets with weights whose centroid is the interface reference point (on
the axes), so that on the rigid spider they move exactly like the reference points.  The
interface sets move rigidly in the basis, so a subset of ``marker_nodes`` nodes spread over
each set gives the same motion (checked: 8 nodes and all ~150 agree to 1e-8) at a fraction
of the marker cost, which in Exudyn grows with the node count; the object keeps only the
basis rows of these nodes, its equations use the invariants of the full mesh.  Main
bearings are spherical joints to ground holding x, y (journal 1 also z); the frame's
Tait-Bryan angle about z (the flywheel's rotation) follows ``omega t``.

The initial state is ours (rigid motion plus quasi-static deflection): our coordinates are
split into the flywheel's rigid motion (frame) and the rest (modal coordinates); the rods and
pistons start on their exact kinematics for the deflected crankpins.

Used by ``tests/validation/test_dynamics_exudyn.py`` and ``benchmarks/dynamics.py``.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from cranktrain.dynamics.multibody.bearings import RigidSupport
from cranktrain.dynamics.multibody.slider_crank import slider_state


@dataclass(frozen=True)
class ExudynRun:
    """Exudyn outputs at the end of every step.

    t : (N,) [s]; bearing_force : (n_bearing, N, 2) force of the crankshaft on each main
    bearing, block x, y [N]; free_end_twist : (N,) [rad]; modal : (N, n_e) Exudyn's modal
    coordinates (our coordinates relative to the flywheel's rigid motion); coordinate_names :
    their names; wall_time, cpu_time : seconds spent in ``SolveDynamic`` (``time.perf_counter``,
    ``time.process_time``).
    """

    t: np.ndarray
    bearing_force: np.ndarray
    free_end_twist: np.ndarray
    modal: np.ndarray
    coordinate_names: tuple
    wall_time: float
    cpu_time: float


def _centred_weights(nodes: np.ndarray, reference: np.ndarray) -> np.ndarray:
    """Weights closest to uniform (least squares) with sum 1 and weighted centroid exactly at
    ``reference`` (constraints in x and y; z too when the set is not a plane face)."""
    n = len(nodes)
    rows = [np.ones(n)]
    rhs = [1.0]
    for c in range(3):
        if np.ptp(nodes[:, c]) > 1e-9:
            rows.append(nodes[:, c])
            rhs.append(reference[c])
    A = np.array(rows)
    w0 = np.full(n, 1.0 / n)
    lam = np.linalg.solve(A @ A.T, np.array(rhs) - A @ w0)
    return w0 + A.T @ lam


def _spread(nodes: np.ndarray, coordinates: np.ndarray, count: int | None) -> np.ndarray:
    """Up to `count` nodes of a set, spread over it (farthest-point sampling); all if None."""
    if count is None or len(nodes) <= count:
        return nodes
    x = coordinates[nodes]
    chosen = [int(np.argmax(np.linalg.norm(x - x.mean(0), axis=1)))]
    dist = np.linalg.norm(x - x[chosen[0]], axis=1)
    while len(chosen) < count:
        k = int(np.argmax(dist))
        chosen.append(k)
        dist = np.minimum(dist, np.linalg.norm(x - x[k], axis=1))
    return nodes[np.sort(chosen)]


def _split_rigid(body, reference: str, q: np.ndarray):
    """Our full coordinates (n,) -> translation t and rotation th of the `reference` point
    and the coordinates with that rigid motion (linearised) removed.  A rigid motion moves
    every reference point as ``t + th x (x_j - x_ref)``, ``th`` and no fixed-interface mode."""
    comps = ("ux", "uy", "uz", "rx", "ry", "rz")
    idx = {}
    for name in body.reference_names:
        for c in comps:
            k = body.dof_index(name, c)
            if k is None:
                raise ValueError(f"{name}.{c} is not a Craig-Bampton interface coordinate")
            idx[name, c] = k
    t = np.array([q[idx[reference, c]] for c in comps[:3]])
    th = np.array([q[idx[reference, c]] for c in comps[3:]])
    x0 = body.reference_positions[body.reference(reference)]
    out = np.array(q, dtype=float)
    for j, name in enumerate(body.reference_names):
        motion = np.concatenate([t + np.cross(th, body.reference_positions[j] - x0), th])
        for c, m in zip(comps, motion, strict=True):
            out[idx[name, c]] -= m
    return t, th, out


def add_piston(mbs, ground, slider, small, small_v, m_small, ea, eb, gas_force, w, prestep=None):
    """A rigid 2-D piston at the small end (position `small`, velocity `small_v`), pinned to the
    rod's small-end marker `m_small`, sliding in the bore along `ea` (pin offset along `eb`),
    loaded by ``gas_force(w t)`` [N] along ``-ea`` if given: by a Python load function, or, if
    `prestep` is a list, by a plain load whose (load, gas_force, ea) is appended to it, to be
    set once per step by :func:`set_loads_before_each_step`."""
    import exudyn.itemInterface as eii

    n_pst = mbs.AddNode(
        eii.NodeRigidBody2D(referenceCoordinates=[*small, 0.0], initialVelocities=[*small_v, 0.0])
    )
    o_pst = mbs.AddObject(
        eii.ObjectRigidBody2D(mass=slider.piston_mass, inertia=1e-4, nodeNumber=n_pst)
    )
    m_pst = mbs.AddMarker(eii.MarkerBodyPosition(bodyNumber=o_pst, localPosition=[0, 0, 0]))
    m_pst_rigid = mbs.AddMarker(eii.MarkerBodyRigid(bodyNumber=o_pst, localPosition=[0, 0, 0]))
    mbs.AddObject(eii.ObjectJointRevolute2D(markerNumbers=[m_small, m_pst]))
    m_bore = mbs.AddMarker(
        eii.MarkerBodyRigid(bodyNumber=ground, localPosition=[*(slider.pin_offset * eb), 0])
    )
    mbs.AddObject(
        eii.ObjectJointPrismatic2D(
            markerNumbers=[m_bore, m_pst_rigid],
            axisMarker0=[*ea, 0],
            normalMarker1=[*eb, 0],
            constrainRotation=True,
        )
    )
    if gas_force is None:
        return
    ax, ay = float(ea[0]), float(ea[1])
    if prestep is not None:
        load = mbs.AddLoad(eii.LoadForceVector(markerNumber=m_pst, loadVector=[0, 0, 0]))
        prestep.append((load, gas_force, ax, ay))
        return

    def gas_load(mbs, t, load):
        f = float(gas_force(w * t))
        return [-f * ax, -f * ay, 0.0]

    mbs.AddLoad(
        eii.LoadForceVector(
            markerNumber=m_pst, loadVector=[0, 0, 0], loadVectorUserFunction=gas_load
        )
    )


def set_loads_before_each_step(mbs, loads, w) -> None:
    """Set every ``(load, gas_force, ax, ay)`` of `loads` to ``gas_force(w t)`` along ``-a``
    once per step: Exudyn calls the pre-step function with the time at the end of the step,
    where it evaluates load functions too (the same loads, one Python call per step)."""

    def pre_step(mbs, t):
        for load, gas_force, ax, ay in loads:
            f = float(gas_force(w * t))
            mbs.SetLoadParameter(load, "loadVector", [-f * ax, -f * ay, 0.0])
        return True

    pre_step(mbs, 0.0)
    mbs.SetPreStepUserFunction(pre_step)


def add_ffrf_body(
    mbs, nodes, stiffness, mass, modes, dofs, frame_initial, modal_initial, damping
) -> tuple[int, int, int]:
    """A reduced flexible body in Exudyn (``ObjectFFRFreducedOrder``) with our mode basis.

    nodes : (N, 3) mesh coordinates; stiffness, mass : full FE matrices; modes : (3 N, m)
    kept Craig-Bampton shapes; dofs : full-DOF rows the object keeps (its markers' nodes);
    frame_initial : (coordinates, velocities) of the Rxyz frame node, 6 each;
    modal_initial : (coordinates, rates) of the m modal coordinates; damping : (m, m) reduced
    damping matrix, or a function of the reduced stiffness returning it.

    Returns the frame node, the modal node and the object.
    """
    import exudyn as exu
    import exudyn.FEM as efem
    import exudyn.itemInterface as eii

    fem = efem.FEMinterface()
    fem.nodes = {"Position": np.asarray(nodes, dtype=float)}
    fem.massMatrix = mass.tocsr()
    fem.stiffnessMatrix = stiffness.tocsr()
    fem.modeBasis = {"matrix": np.asarray(modes), "type": "HCBmodes"}
    cms = efem.ObjectFFRFreducedOrderInterface(
        fem,
        rigidBodyNodeType="NodeType.RotationRxyz",
        roundMassMatrix=0.0,
        roundStiffnessMatrix=0.0,
    )
    n_frame = mbs.AddNode(
        eii.NodeRigidBodyRxyz(
            referenceCoordinates=[0.0] * 6,
            initialCoordinates=list(frame_initial[0]),
            initialVelocities=list(frame_initial[1]),
        )
    )
    n_modal = mbs.AddNode(
        eii.NodeGenericODE2(
            numberOfODE2Coordinates=cms.nModes,
            referenceCoordinates=[0.0] * cms.nModes,
            initialCoordinates=list(modal_initial[0]),
            initialCoordinates_t=list(modal_initial[1]),
        )
    )

    def container(a):
        mc = exu.MatrixContainer()
        mc.SetWithDenseMatrix(np.ascontiguousarray(a), useDenseMatrix=False)
        return mc

    if callable(damping):
        damping = damping(cms.stiffnessMatrixReduced)
    body = mbs.AddObject(
        eii.ObjectFFRFreducedOrder(
            nodeNumbers=[n_frame, n_modal],
            stiffnessMatrixReduced=container(cms.stiffnessMatrixReduced),
            massMatrixReduced=container(cms.massMatrixReduced),
            dampingMatrixReduced=container(damping),
            modeBasis=np.ascontiguousarray(cms.modeBasis[dofs]),
            referencePositions=cms.xRef[dofs],
            mass=cms.totalMass,
            inertia=cms.inertiaLocal,
            centerOfMass=cms.chiU,
            mPsiTildePsi=cms.mPsiTildePsi,
            mPsiTildePsiTilde=cms.mPsiTildePsiTilde,
            mPhitTPsi=cms.mPhitTPsi,
            mPhitTPsiTilde=cms.mPhitTPsiTilde,
            mXRefTildePsi=cms.mXRefTildePsi,
            mXRefTildePsiTilde=cms.mXRefTildePsiTilde,
            computeFFRFterms=True,
            visualization=eii.VObjectFFRF(show=False),
        )
    )
    return n_frame, n_modal, body


def exudyn_crank_train(
    model,
    reduced,
    stiffness,
    mass,
    *,
    cycles: float,
    steps_per_cycle: int,
    cycle_angle: float = 4 * np.pi,
    spectral_radius: float = 0.9,
    q0: np.ndarray | None = None,
    qd0: np.ndarray | None = None,
    marker_nodes: int | None = 8,
    newton_tol: float = 1e-8,
    drive: str = "python",
    modified_newton: bool = False,
) -> ExudynRun:
    """Integrate the crank train of `model` in Exudyn from t = 0.

    Parameters
    ----------
    model : CrankTrainModel
        Rigid supports only, drive at ``flywheel``, constant speed omega > 0.
    reduced : ReducedBody
        The reduced body `model.body` was made from (node sets, basis, damping).
    stiffness, mass : sparse (3 N, 3 N)
        Full FE matrices of the mesh.
    cycles, steps_per_cycle : float, int
        Duration in working cycles of ``cycle_angle`` [rad] and fixed steps per cycle.
    q0, qd0 : (n_free,) arrays, optional
        Our initial free coordinates and rates (default: undeformed, rigid motion).
    drive : {"python", "prestep"}
        ``"python"``: the frame's rotation angle ``w t`` by a Python constraint offset
        function and the gas loads by Python load functions (called at every Newton
        iteration); ``"prestep"``: the rotation rate ``w`` as a velocity-level constraint
        (no user function) and the gas loads set once per step (:func:`set_loads_before_each_step`).
    modified_newton : bool
        Exudyn's modified Newton (the Jacobian kept while the iterations converge).
    """
    import exudyn as exu
    import exudyn.itemInterface as eii

    body = model.body
    w = float(model.omega)
    names = list(body.coordinate_names)
    fly = body.reference(model.drive)
    keep = np.array([i for i, nm in enumerate(names) if not nm.startswith(model.drive + ".")])
    if len(keep) != body.n - 6 or any(b.reference == model.drive for b in model.bearings):
        raise ValueError("the drive reference point must be a plain Craig-Bampton interface")
    if not all(isinstance(b, RigidSupport) for b in model.bearings):
        raise ValueError("the Exudyn peer models rigid supports only")

    q_full = model.expand(np.zeros(model.free.size) if q0 is None else q0)
    qd_full = model.expand(np.zeros(model.free.size) if qd0 is None else qd0)
    t_f, th_f, q_rel = _split_rigid(body, model.drive, q_full)
    td_f, thd_f, qd_rel = _split_rigid(body, model.drive, qd_full)
    x_f = body.reference_positions[fly]
    # frame origin = body origin: its displacement is the flywheel's rigid motion at x = 0
    frame_pos = t_f - np.cross(th_f, x_f)
    frame_vel = td_f - np.cross(thd_f, x_f)
    S2 = np.array([[0.0, -1.0], [1.0, 0.0]])
    # turning-frame quantities at t = 0 (turning = block axes) -> block-frame rates
    frame_vel[:2] += w * S2 @ frame_pos[:2]
    ang_rate = thd_f.copy()
    ang_rate[:2] += w * S2 @ th_f[:2]

    # marker node sets (spread subsets of the rigid interface sets, centred weights); the object
    # keeps the mode-basis rows of these nodes only: its equations use the reduced invariants,
    # the rows serve the markers
    itf = {i.name: i for i in reduced.interfaces}
    xyz = np.asarray(reduced.nodes, dtype=float)
    marker_sets = {}
    for name in [b.reference for b in model.bearings] + [c.pin for c in model.cylinders]:
        nodes = _spread(np.asarray(itf[name].nodes), xyz, marker_nodes)
        ref = body.reference_positions[body.reference(name)]
        marker_sets[name] = (nodes, _centred_weights(xyz[nodes], ref))
    rows = np.unique(np.concatenate([v[0] for v in marker_sets.values()]))
    dofs = (3 * rows[:, None] + np.arange(3)).ravel()

    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    ground = mbs.AddObject(eii.ObjectGround(referencePosition=[0, 0, 0]))
    n_ground = mbs.AddNode(eii.NodePointGround(referenceCoordinates=[0, 0, 0]))
    m_ground_coord = mbs.AddMarker(eii.MarkerNodeCoordinate(nodeNumber=n_ground, coordinate=0))

    n_frame, n_modal, crank = add_ffrf_body(
        mbs,
        reduced.nodes,
        stiffness,
        mass,
        np.asarray(reduced.displacement_modes)[:, keep],
        dofs,
        ([*frame_pos, th_f[0], th_f[1], 0.0], [*frame_vel, ang_rate[0], ang_rate[1], w]),
        (q_rel[keep], qd_rel[keep]),
        np.asarray(reduced.damping)[np.ix_(keep, keep)],
    )
    # prescribed speed: Tait-Bryan angle about z of the frame (= flywheel) follows omega t
    m_rz = mbs.AddMarker(eii.MarkerNodeCoordinate(nodeNumber=n_frame, coordinate=5))
    if drive == "python":
        speed = eii.CoordinateConstraint(
            markerNumbers=[m_ground_coord, m_rz],
            offsetUserFunction=lambda mbs, t, itemNumber, offset: w * t,
        )
    elif drive == "prestep":
        speed = eii.CoordinateConstraint(
            markerNumbers=[m_ground_coord, m_rz], offset=w, velocityLevel=True
        )
    else:
        raise ValueError(f"drive must be 'python' or 'prestep', got {drive!r}")
    mbs.AddObject(speed)
    gas_loads = [] if drive == "prestep" else None

    def marker(name):
        nodes, wts = marker_sets[name]
        return mbs.AddMarker(
            eii.MarkerSuperElementPosition(
                bodyNumber=crank,
                meshNodeNumbers=np.searchsorted(rows, nodes).tolist(),
                weightingFactors=wts.tolist(),
            )
        )

    bearing_sensors = []
    for br in model.bearings:
        ref = body.reference_positions[body.reference(br.reference)]
        m_g = mbs.AddMarker(eii.MarkerBodyPosition(bodyNumber=ground, localPosition=list(ref)))
        joint = mbs.AddObject(
            eii.ObjectJointSpherical(
                markerNumbers=[m_g, marker(br.reference)],
                constrainedAxes=[1, 1, 1 if br.axial else 0],
                visualization=eii.VObjectJointSpherical(show=False),
            )
        )
        bearing_sensors.append(
            mbs.AddSensor(
                eii.SensorObject(
                    objectNumber=joint,
                    storeInternal=True,
                    writeToFile=False,
                    outputVariableType=exu.OutputVariableType.Force,
                )
            )
        )

    R0 = np.eye(2)
    for k, cyl in enumerate(model.cylinders):
        sl = cyl.slider
        # deflected crankpin at t = 0 (turning frame = block frame there)
        p, v, a = model.pin_kinematics(
            k, R0[None], q_full[None], qd_full[None], np.zeros((1, body.n))
        )
        st = slider_state(sl, p, v, a)
        ea, eb = sl.axes
        s, sd = float(st.piston_position[0]), float(st.piston_velocity[0])
        small, small_v = s * ea + sl.pin_offset * eb, sd * ea
        u = (small - p[0]) / sl.rod_length
        dv = small_v - v[0]
        omega_rod = float(u[0] * dv[1] - u[1] * dv[0]) / sl.rod_length
        cg = p[0] + sl.rod_cg * u
        cg_v = v[0] + sl.rod_cg * omega_rod * np.array([-u[1], u[0]])
        n_rod = mbs.AddNode(
            eii.NodeRigidBody2D(
                referenceCoordinates=[*cg, float(np.arctan2(u[1], u[0]))],
                initialVelocities=[*cg_v, omega_rod],
            )
        )
        o_rod = mbs.AddObject(
            eii.ObjectRigidBody2D(mass=sl.rod_mass, inertia=sl.rod_inertia, nodeNumber=n_rod)
        )
        m_big = mbs.AddMarker(
            eii.MarkerBodyPosition(bodyNumber=o_rod, localPosition=[-sl.rod_cg, 0, 0])
        )
        m_small = mbs.AddMarker(
            eii.MarkerBodyPosition(
                bodyNumber=o_rod, localPosition=[sl.rod_length - sl.rod_cg, 0, 0]
            )
        )
        mbs.AddObject(eii.ObjectJointRevolute2D(markerNumbers=[marker(cyl.pin), m_big]))
        add_piston(mbs, ground, sl, small, small_v, m_small, ea, eb, cyl.gas_force, w, gas_loads)
    if gas_loads is not None:
        set_loads_before_each_step(mbs, gas_loads, w)

    modal_sensor = mbs.AddSensor(
        eii.SensorNode(
            nodeNumber=n_modal,
            storeInternal=True,
            writeToFile=False,
            outputVariableType=exu.OutputVariableType.Coordinates,
        )
    )
    mbs.Assemble()
    dt = cycle_angle / w / steps_per_cycle
    settings = exu.SimulationSettings()
    n_steps = round(steps_per_cycle * cycles)
    settings.timeIntegration.numberOfSteps = n_steps
    settings.timeIntegration.endTime = n_steps * dt
    settings.timeIntegration.generalizedAlpha.spectralRadius = spectral_radius
    settings.timeIntegration.newton.relativeTolerance = newton_tol
    settings.timeIntegration.newton.absoluteTolerance = 1e-8
    settings.timeIntegration.verboseMode = 0
    settings.timeIntegration.adaptiveStep = False
    settings.timeIntegration.newton.useModifiedNewton = modified_newton
    settings.solution.file.write = False
    settings.solution.sensors.writePeriod = dt
    timing = bool(__import__("os").environ.get("EXU_TIMING"))
    settings.show.computationTime = timing
    settings.show.statistics = timing
    if timing:
        settings.timeIntegration.verboseMode = 1
    settings.linearSolver.solverType = exu.LinearSolverType.EigenSparse
    tic, cpu = time.perf_counter(), time.process_time()
    exu.SolveDynamic(mbs, settings)
    wall, cpu = time.perf_counter() - tic, time.process_time() - cpu

    forces = []
    for s in bearing_sensors:
        data = mbs.GetSensorStoredData(s)
        forces.append(data[1:, 1:3])
    data = mbs.GetSensorStoredData(modal_sensor)
    t, modal = data[1:, 0], data[1:, 1:]
    kept = [names[i] for i in keep]
    twist = modal[:, kept.index(f"{model.free_end}.rz")] if model.free_end else np.zeros_like(t)
    return ExudynRun(
        t=t,
        bearing_force=np.array(forces),
        free_end_twist=twist,
        modal=modal,
        coordinate_names=tuple(kept),
        wall_time=wall,
        cpu_time=cpu,
    )
