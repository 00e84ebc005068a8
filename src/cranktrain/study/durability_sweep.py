"""Durability over speed: periodic steady state of the flexible crank train, stress recovery at
the fillets and the fatigue safety factor, one task per speed (run on Dask by the pipeline).

The assessment (S-N curve, factors, correction, stress measure) is the engine file's,
:func:`cranktrain.durability.engine_fatigue.fatigue_settings`; with FKM notch support the
relative stress gradient of every fillet node comes from the reduced body's displacement
modes (:mod:`cranktrain.durability.stress_gradient`).

Each task reads the engine file and the reduced-body file itself (from paths: workers of a
cluster need a shared file system), so only two paths travel to the workers and only a small
per-speed summary comes back (:mod:`cranktrain.study.sweep` stores it atomically).
"""

from __future__ import annotations

import functools

import numpy as np
import xarray as xr

#: Fillet nodes per stress block of a durability task (720 angles: 8 MB per block).
_STRESS_BLOCK = 256

#: Version of the per-speed result's variables, part of the sweep's cache key (a cache entry
#: written before a variable was added is recomputed, never merged without it).  2: the cycle
#: maximum of von Mises at every fillet node (``fillet_max_von_mises``).
RESULT_LAYOUT = 2


@functools.lru_cache(maxsize=2)
def _reduced(rbody_path: str):
    """The reduced body with the fillet stress rows only (a few % of the file), and the fillet
    node ids."""
    from cranktrain.flex.reduction.rbody_file import read_node_sets, read_reduced_body

    sets = read_node_sets(rbody_path)
    fillet = np.unique(np.concatenate([v for k, v in sets.items() if k.startswith("fillet")]))
    return read_reduced_body(rbody_path, recovery=False, stress_nodes=fillet), fillet


@functools.lru_cache(maxsize=2)
def _body(rbody_path: str):
    from cranktrain.dynamics.multibody.bodies import body_from_reduced

    rb, fillet = _reduced(rbody_path)
    body = body_from_reduced(rb)
    rows = np.nonzero(np.isin(body.stress_nodes, fillet))[0]
    return body, rows


@functools.lru_cache(maxsize=2)
def _fillet_modes(rbody_path: str) -> np.ndarray:
    """Stress modes of the fillet rows with the components in the fatigue module's Voigt
    order: (fillet nodes, 6, coordinates), permuted once per worker; for a body with a
    bearing-pressure load path the load patterns' modes follow the coordinates' (they
    multiply the pattern weights, :func:`_recovery_coordinates`)."""
    from cranktrain.durability.critical_plane import from_fe_order

    body, rows = _body(rbody_path)
    modes = body.stress_modes[rows]
    if body.bearing_loads is not None:
        modes = np.concatenate(
            [modes, body.bearing_loads.stress_modes[rows].astype(modes.dtype)], 2
        )
    by_component_last = np.moveaxis(modes, 1, 2)
    return np.ascontiguousarray(np.moveaxis(from_fe_order(by_component_last), 2, 1))


def _recovery_coordinates(model, t, q, qd, qdd) -> np.ndarray:
    """What the fillet modes of :func:`_fillet_modes` multiply: the body's coordinates, then
    the bearing-load pattern weights of the interface forces (if the body has them)."""
    from cranktrain.dynamics.multibody.stress_recovery import bearing_weights

    w = bearing_weights(model, t, q, qd, qdd)
    qb = q[:, : model.body.n]
    return qb if w is None else np.hstack([qb, w])


@functools.lru_cache(maxsize=2)
def _patches(rbody_path: str):
    """Node coordinates [m] and (name, kind, node coordinates) of every interface spider patch."""
    rb, _ = _reduced(rbody_path)
    return rb.nodes, tuple((i.name, i.kind, rb.nodes[i.nodes]) for i in rb.interfaces)


def nearest_patch(rbody_path: str, node: int) -> tuple[str, str, float]:
    """The interface spider patch nearest to mesh `node`: name, spider kind and the distance
    [m] from the node to the patch's nearest node (0 on the patch)."""
    nodes, patches = _patches(rbody_path)
    d = [float(np.min(np.linalg.norm(x - nodes[node], axis=1))) for *_, x in patches]
    k = int(np.argmin(d))
    return patches[k][0], patches[k][1], d[k]


@functools.lru_cache(maxsize=2)
def _fillet_coords(rbody_path: str) -> dict:
    """Coordinates of the ``fillet_node`` dimension: the mesh node number, its position x, y, z
    [m] in the crankshaft's mesh frame and the fillet node set holding it (``fillet_pin_2``;
    the first by name where the sets share a node), so that a durability file stands alone."""
    from cranktrain.flex.reduction.rbody_file import read_node_sets

    rb, _ = _reduced(rbody_path)
    body, rows = _body(rbody_path)
    nodes = body.stress_nodes[rows]
    sets = {k: v for k, v in sorted(read_node_sets(rbody_path).items()) if k.startswith("fillet")}
    label = np.full(nodes.size, "", dtype=object)
    for name, members in reversed(sets.items()):  # the first name wins
        label[np.isin(nodes, members)] = name
    xyz = rb.nodes[nodes]
    coords = {
        "fillet_node": ("fillet_node", nodes, {"units": "1", "long_name": "mesh node number"}),
        "fillet": (
            "fillet_node",
            label.astype(str),
            {"long_name": "fillet node set of the node (mesh node sets fillet_*)"},
        ),
    }
    coords["fillet_spurious"] = (
        "fillet_node",
        _spurious_rows(rbody_path).astype(np.int8),
        {
            "units": "1",
            "long_name": "1: the node's stress is an element artefact, never the critical node "
            "(cranktrain.durability.spurious_nodes)",
        },
    )
    for k, axis in enumerate("xyz"):
        coords[axis] = (
            "fillet_node",
            xyz[:, k],
            {"units": "m", "long_name": f"{axis} of the node, crankshaft mesh frame"},
        )
    return coords


@functools.lru_cache(maxsize=2)
def _engine(engine_path: str):
    from cranktrain.spec import load_engine

    return load_engine(engine_path, warn=False)  # the client has warned already


@functools.lru_cache(maxsize=2)
def _settings(engine_path: str):
    """The engine's fatigue assessment (:func:`~cranktrain.durability.engine_fatigue.fatigue_settings`),
    resolved once per worker (an S-N curve from tests is fitted here)."""
    from cranktrain.durability.engine_fatigue import fatigue_settings

    return fatigue_settings(_engine(engine_path))


@functools.lru_cache(maxsize=2)
def _fillet_gradient_modes(rbody_path: str) -> np.ndarray:
    """Inward-normal derivative of the fillet stress modes (the body's own coordinates, not
    the bearing-load patterns), ``(fillet nodes, 6, coordinates)`` [Pa/m per coordinate] in
    the fatigue module's Voigt order, from the full-mesh displacement modes
    (:func:`cranktrain.durability.stress_gradient.normal_derivative`); read once per worker."""
    from cranktrain.durability.critical_plane import from_fe_order
    from cranktrain.durability.stress_gradient import (
        normal_derivative,
        surface_normals,
        touching_cells,
    )
    from cranktrain.flex.reduction.rbody_file import read_reduced_body

    body, rows = _body(rbody_path)
    fillet = body.stress_nodes[rows]
    rb = read_reduced_body(rbody_path, recovery=True, stress_nodes=fillet)
    normals = surface_normals(rb.nodes, rb.cells, fillet)
    cells = rb.cells[touching_cells(rb.cells, fillet)]
    used = np.unique(cells)  # the elements at the fillets and their nodes only
    local = np.full(len(rb.nodes), -1, dtype=np.int64)
    local[used] = np.arange(used.size)
    n_q = rb.displacement_modes.shape[1]
    shapes = rb.displacement_modes.reshape(-1, 3, n_q)[used].reshape(-1, n_q)
    D = normal_derivative(
        rb.nodes[used],
        local[cells],
        shapes,
        rb.youngs_modulus,
        rb.poisson_ratio,
        local[fillet],
        normals=normals,
    )
    return np.ascontiguousarray(np.moveaxis(from_fe_order(np.moveaxis(D, 1, 2)), 2, 1))


@functools.lru_cache(maxsize=2)
def _spurious_rows(rbody_path: str) -> np.ndarray:
    """Boolean mask over the fillet rows: nodes whose stress is an element artefact
    (:func:`cranktrain.durability.spurious_nodes.spurious_nodes` over the body's displacement
    modes), never taken as the critical node; computed once per worker."""
    from cranktrain.durability.spurious_nodes import spurious_nodes
    from cranktrain.flex.reduction.rbody_file import read_reduced_body

    body, rows = _body(rbody_path)
    fillet = body.stress_nodes[rows]
    rb = read_reduced_body(rbody_path, recovery=True, stress_nodes=fillet)
    return spurious_nodes(
        rb.nodes, rb.cells, rb.displacement_modes, rb.youngs_modulus, rb.poisson_ratio, fillet
    )


def critical_row(safety_factor: np.ndarray, spurious: np.ndarray) -> int:
    """Row of the smallest safety factor among the nodes that are not `spurious` (of all
    nodes if every one is)."""
    if spurious.all():
        return int(np.argmin(safety_factor))
    return int(np.argmin(np.where(spurious, np.inf, safety_factor)))


def speed_durability(
    speed: float, *, engine_path: str, rbody_path: str, harmonics: int, n_angles: int
) -> xr.Dataset:
    """Steady state, fillet stresses and safety factors at one speed [rad/s].

    Besides the safety factors the result says whether the speed sits on a resonance
    (:func:`cranktrain.durability.resonance.resonance_check`: ``resonance_*`` variables) and
    which interface spider patch the critical node is next to (``critical_patch*``); an
    undamped resonance also raises a :class:`~cranktrain.durability.resonance.ResonanceWarning`.
    """
    from cranktrain.durability.critical_plane import von_mises
    from cranktrain.durability.resonance import resonance_check, warn_if_undamped_resonance
    from cranktrain.durability.safety import assess_nodes
    from cranktrain.dynamics.multibody.engine_model import crank_train_model
    from cranktrain.dynamics.multibody.steady_state import periodic_steady_state
    from cranktrain.dynamics.multibody.stress_recovery import stress_from_modes

    engine = _engine(engine_path)
    body, rows = _body(rbody_path)
    fillet_modes = _fillet_modes(rbody_path)
    drive = "flywheel" if "flywheel" in body.reference_names else "flange"
    model = crank_train_model(engine, body, speed, drive=drive)
    ss = periodic_steady_state(model, cycle_angle=engine.cycle_angle, harmonics=harmonics)
    t = (engine.cycle_angle / speed) * np.arange(n_angles) / n_angles
    q = _recovery_coordinates(model, t, *ss.sample(t))

    def stress(a, b):  # fillet rows [a, b): (nodes, theta, 6) in the fatigue module's order
        return np.moveaxis(stress_from_modes(fillet_modes[a:b], q), 1, 2)  # (a view)

    # node blocks small enough to stay in the allocator's heap (a whole-fillet history is a few
    # hundred MB that every task would page-fault in afresh)
    def blocks():
        return (stress(a, a + _STRESS_BLOCK) for a in range(0, len(rows), _STRESS_BLOCK))

    nodes = body.stress_nodes[rows]
    settings = _settings(engine_path)
    crit, method = settings.criterion, settings.method
    support = None
    if settings.factors.notch_support:
        planes = None  # the critical planes of the assessment without notch support
        if method == "critical-plane":
            planes = assess_nodes(blocks, crit, method=method, nodes=nodes)["normal"].values
        G = _relative_gradients(
            blocks(),
            q[:, : body.n],
            fillet_modes,
            _fillet_gradient_modes(rbody_path),
            method,
            planes,
        )
        support = settings.notch_support(G)
    res = assess_nodes(blocks, crit, method=method, nodes=nodes, strength_factor=support)
    peak = np.concatenate([von_mises(b).max(axis=1) for b in blocks()])
    sf = res["safety_factor"].values
    k = critical_row(sf, _spurious_rows(rbody_path))
    rc = resonance_check(model, ss, engine.cycle_angle)
    warn_if_undamped_resonance(rc, speed)
    patch, patch_kind, patch_distance = nearest_patch(rbody_path, int(nodes[k]))
    angle = np.degrees(engine.cycle_angle) * np.arange(n_angles) / n_angles
    extra = {} if support is None else _notch_support_variables(G, support, k, crit.strength)
    return xr.Dataset(
        {
            **extra,
            "min_safety_factor": (
                (),
                sf[k],
                {
                    "units": "1",
                    "long_name": "minimum fatigue safety factor over the fillet nodes "
                    "(nodes of degenerate elements excepted: fillet_spurious)",
                },
            ),
            "critical_node": (
                (),
                int(nodes[k]),
                {"units": "1", "long_name": "mesh node of the minimum"},
            ),
            "hot_spot_von_mises": (
                ("crank_angle",),
                von_mises(stress(k, k + 1)[0]),
                {"units": "Pa", "long_name": "von Mises stress at the critical node"},
            ),
            "fillet_safety_factor": (
                ("fillet_node",),
                sf.astype(np.float32),
                {"units": "1", "long_name": "fatigue safety factor of each fillet node"},
            ),
            "fillet_stress_amplitude": (
                ("fillet_node",),
                res["stress_amplitude"].values.astype(np.float32),
                {"units": "Pa", "long_name": "amplitude of the governing cycle"},
            ),
            "fillet_mean_stress": (
                ("fillet_node",),
                res["mean_stress"].values.astype(np.float32),
                {"units": "Pa", "long_name": "mean stress of the governing cycle"},
            ),
            "fillet_max_von_mises": (
                ("fillet_node",),
                peak.astype(np.float32),
                {"units": "Pa", "long_name": "maximum von Mises stress over the engine cycle"},
            ),
            "fillet_damage": (
                ("fillet_node",),
                res["damage"].values.astype(np.float32),
                {"units": "1", "long_name": "Miner damage per engine cycle"},
            ),
            "harmonics": (
                (),
                ss.harmonics,
                {"units": "1", "long_name": "harmonics of the steady-state solution"},
            ),
            "critical_patch": (
                (),
                patch,
                {"long_name": "interface spider patch nearest to the critical node"},
            ),
            "critical_patch_kind": ((), patch_kind, {"long_name": "its spider kind"}),
            "critical_patch_distance": (
                (),
                patch_distance,
                {"units": "m", "long_name": "distance of the critical node from that patch"},
            ),
            **_resonance_variables(rc),
        },
        coords={
            "crank_angle": ("crank_angle", angle, {"units": "deg", "long_name": "crank angle"}),
            **_fillet_coords(rbody_path),
        },
    )


def _relative_gradients(blocks, q, modes, gradient_modes, method, planes) -> np.ndarray:
    """Relative stress gradient ``G`` [1/m] of every fillet node: of the node's stress measure,
    for the amplitude of its governing cycle (half the difference of the body's coordinates
    between the crank angles of the measure's maximum and minimum; the bearing-load
    corrections, which have no displacement field in the reduced body, are left out of it).

    `q` (angles, coordinates) are the body's coordinates, `modes` and `gradient_modes` the
    stress modes and their inward-normal derivatives (nodes, 6, ...) in the fatigue order,
    `planes` the critical-plane normals (critical-plane methods).
    """
    from cranktrain.durability.critical_plane import (
        abs_max_principal,
        normal_stress_weights,
        signed_von_mises,
    )
    from cranktrain.durability.stress_gradient import relative_gradient

    n = q.shape[1]
    out, a = [], 0
    for block in blocks:
        b = a + len(block)
        if method == "signed-von-mises":
            h, measure, normal = signed_von_mises(block), "von-mises", None
        elif method == "abs-max-principal":
            h, measure, normal = abs_max_principal(block), "abs-max-principal", None
        else:
            normal = planes[a:b]
            h = np.einsum("ntc,cn->nt", block, normal_stress_weights(normal))
            measure = "normal"
        dq = 0.5 * (q[np.argmax(h, axis=1)] - q[np.argmin(h, axis=1)])  # (nodes, n)
        amplitude = np.einsum("icq,iq->ic", modes[a:b, :, :n], dq)
        slope = np.einsum("icq,iq->ic", gradient_modes[a:b], dq)
        out.append(relative_gradient(amplitude, slope, measure, plane_normal=normal))
        a = b
    return np.concatenate(out)


def _notch_support_variables(G, support, k: int, strength: float) -> dict:
    """The per-node stress gradient and notch support, and their hot-spot values."""
    return {
        "fillet_stress_gradient": (
            ("fillet_node",),
            G.astype(np.float32),
            {"units": "1/m", "long_name": "relative stress gradient into the material"},
        ),
        "fillet_notch_support": (
            ("fillet_node",),
            support.astype(np.float32),
            {"units": "1", "long_name": "FKM notch support factor n of each fillet node"},
        ),
        "hot_spot_stress_gradient": (
            (),
            float(G[k]),
            {"units": "1/m", "long_name": "relative stress gradient at the critical node"},
        ),
        "hot_spot_notch_support": (
            (),
            float(support[k]),
            {"units": "1", "long_name": "notch support factor at the critical node"},
        ),
        "hot_spot_fatigue_strength": (
            (),
            float(strength * support[k]),
            {"units": "Pa", "long_name": "fatigue strength (R = -1) at the critical node"},
        ),
    }


def _resonance_variables(rc) -> dict:
    """The :class:`~cranktrain.durability.resonance.ResonanceCheck` as scalar variables."""
    spec = {
        "order": ("1", "engine order checked: most amplified strong harmonic, else dominant one"),
        "share": ("1", "its share of the alternating strain energy"),
        "natural_frequency": ("Hz", "natural frequency of the mode carrying it"),
        "frequency_ratio": ("1", "harmonic frequency / natural frequency"),
        "damping_ratio": ("1", "modal damping ratio of that mode"),
        "amplification": ("1", "single-degree-of-freedom dynamic amplification"),
    }
    out = {
        f"resonance_{name}": ((), float(getattr(rc, name)), {"units": u, "long_name": text})
        for name, (u, text) in spec.items()
    }
    out["resonant"] = (
        (),
        rc.resonant,
        {"units": "1", "long_name": "the response is dominated by a resonance (resonance_check)"},
    )
    return out
