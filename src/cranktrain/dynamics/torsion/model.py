"""Lumped torsional model of a crank train: inertias joined by shaft sections, with dampers.

A model is a set of rotating inertias (damper ring, pulley, nose, throws, flywheel, load)
joined by torsionally elastic *links* (shaft sections, damper rubber, couplings).  Each link
may carry a viscous damping coefficient, a hysteretic loss factor and a distributed inertia
(consistent mass, as for a uniform shaft element), and its stiffness and loss factor may depend
on frequency (tuned rubber dampers).  Each inertia may carry absolute (to ground) viscous
damping and a grounding stiffness.  Modal damping ratios can be added on top.

Equation of motion for a harmonic excitation :math:`\\Re\\{F e^{i\\omega t}\\}`:

.. math::

    \\bigl[K(\\omega)\\,(1 + i\\,\\eta(\\omega)) - \\omega^2 M + i\\omega C\\bigr] X = F

with twist angles :math:`X` [rad], torques :math:`F` [N m].

Hand-written rather than built on a peer library: we need the dynamic stiffness for thousands of
frequencies at once (one batched complex solve), frequency-dependent links, and plain NumPy
arrays throughout; the assembly itself is a few lines.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

__all__ = [
    "TorsionModel",
    "chain",
    "houdaille_damper",
    "reciprocating_inertia",
    "tuned_rubber_damper",
]


def _ro(a, dtype=float) -> np.ndarray:
    out = np.array(a, dtype=dtype, copy=True)
    out.setflags(write=False)
    return out


@dataclass(frozen=True, eq=False)
class TorsionModel:
    """A lumped torsional model (all SI).

    Parameters
    ----------
    names : tuple of str
        Name of every inertia (degree of freedom), in order.
    inertia : array (n,)
        Mass moment of inertia of each inertia [kg m²] (may be 0 where links carry inertia).
    ends : int array (m, 2)
        Indices of the two inertias each link joins.
    stiffness : array (m,)
        Torsional stiffness of each link [N m/rad] (its value where `table_frequency` is set is
        ignored in favour of the table).
    link_damping : array (m,)
        Relative viscous damping of each link [N m s/rad].
    loss_factor : array (m,)
        Hysteretic loss factor η of each link [-]: damping torque i·η·k·Δθ.
    link_inertia : array (m,)
        Distributed inertia of each link [kg m²], lumped with the consistent matrix
        (J/6)[[2, 1], [1, 2]] of a uniform shaft element.
    absolute_damping : array (n,)
        Viscous damping of each inertia to ground [N m s/rad].
    ground_stiffness : array (n,)
        Stiffness of each inertia to ground [N m/rad] (0 for a free crank train).
    modal_damping : array (n,) or None
        Damping ratio ζ of each undamped mode of (M, K) added as a modal damping matrix
        :math:`C = M\\Phi\\,\\mathrm{diag}(2\\zeta_i\\omega_i)\\,\\Phi^T M` (mass-normalised Φ).
    table_frequency : tuple of (array or None), length m
        For frequency-dependent links, the frequencies [Hz] of their stiffness/loss table.
    table_stiffness, table_loss_factor : tuple of (array or None)
        The stiffness [N m/rad] and loss factor [-] at those frequencies (linear interpolation,
        constant beyond the table).
    link_names : tuple of str
        Name of each link (e.g. ``"crank-1..crank-2"``).
    polar_modulus : array (m,)
        Polar section modulus W_p = π d³/16 (hollow: π (d⁴ - d_i⁴)/(16 d)) of each link [m³] for
        the shear stress τ = T / W_p; NaN where unknown.
    excited : dict name -> cylinder index (0-based)
        Which inertia carries which cylinder's torque.
    coupling_stiffness, coupling_mass : array (n, n) or None
        Symmetric matrices added to K [N m/rad] and M [kg m²] beyond the links and inertias:
        the part of a condensed crankshaft (:mod:`.crankshaft`) that a chain of links cannot
        hold (non-adjacent stations coupled through webs and bending).  The stiffness has zero
        row sums (a rigid rotation stores no energy).  With either set the model is no chain
        (dense solver).
    coupling_loss_factor : float
        Hysteretic loss factor of the coupling stiffness [-].
    """

    names: tuple[str, ...]
    inertia: np.ndarray
    ends: np.ndarray
    stiffness: np.ndarray
    link_damping: np.ndarray
    loss_factor: np.ndarray
    link_inertia: np.ndarray
    absolute_damping: np.ndarray
    ground_stiffness: np.ndarray
    modal_damping: np.ndarray | None = None
    table_frequency: tuple = ()
    table_stiffness: tuple = ()
    table_loss_factor: tuple = ()
    link_names: tuple[str, ...] = ()
    polar_modulus: np.ndarray | None = None
    excited: dict = field(default_factory=dict)
    coupling_stiffness: np.ndarray | None = None
    coupling_mass: np.ndarray | None = None
    coupling_loss_factor: float = 0.0

    def __post_init__(self) -> None:
        n = len(self.names)
        for key in ("coupling_stiffness", "coupling_mass"):
            val = getattr(self, key)
            if val is not None:
                val = _ro(val)
                if val.shape != (n, n) or not np.allclose(
                    val, val.T, rtol=0, atol=1e-12 * np.abs(val).max()
                ):
                    raise ValueError(f"{key}: expected a symmetric ({n}, {n}) matrix")
                object.__setattr__(self, key, val)
        object.__setattr__(self, "inertia", _ro(self.inertia))
        object.__setattr__(self, "ends", _ro(np.reshape(self.ends, (-1, 2)), int))
        m = self.ends.shape[0]
        for key in ("stiffness", "link_damping", "loss_factor", "link_inertia"):
            object.__setattr__(self, key, _ro(np.broadcast_to(getattr(self, key), (m,))))
        for key in ("absolute_damping", "ground_stiffness"):
            object.__setattr__(self, key, _ro(np.broadcast_to(getattr(self, key), (n,))))
        if self.modal_damping is not None:
            object.__setattr__(
                self, "modal_damping", _ro(np.broadcast_to(self.modal_damping, (n,)))
            )
        for key in ("table_frequency", "table_stiffness", "table_loss_factor"):
            val = tuple(getattr(self, key)) or (None,) * m
            if len(val) != m:
                raise ValueError(f"{key}: expected {m} entries (one per link), got {len(val)}")
            object.__setattr__(self, key, tuple(None if v is None else _ro(v) for v in val))
        if not self.link_names:
            object.__setattr__(
                self, "link_names", tuple(f"{self.names[i]}..{self.names[j]}" for i, j in self.ends)
            )
        pm = np.full(m, np.nan) if self.polar_modulus is None else self.polar_modulus
        object.__setattr__(self, "polar_modulus", _ro(np.broadcast_to(pm, (m,))))
        object.__setattr__(self, "excited", dict(self.excited))
        # --- checks
        if self.inertia.shape != (n,):
            raise ValueError(f"inertia: expected {n} values, got shape {self.inertia.shape}")
        if (
            np.any(self.ends < 0)
            or np.any(self.ends >= n)
            or np.any(self.ends[:, 0] == self.ends[:, 1])
        ):
            raise ValueError("ends: each link must join two different inertias of the model")
        for key in (
            "inertia",
            "link_inertia",
            "link_damping",
            "loss_factor",
            "absolute_damping",
            "ground_stiffness",
            "stiffness",
        ):
            if np.any(~np.isfinite(getattr(self, key))) or np.any(getattr(self, key) < 0):
                raise ValueError(f"{key}: values must be finite and non-negative")
        if np.any(np.diag(self.mass_matrix()) <= 0):
            raise ValueError("every inertia needs a positive mass moment (own or from its links)")

    # ------------------------------------------------------------------ sizes
    @property
    def n_dof(self) -> int:
        return len(self.names)

    @property
    def n_links(self) -> int:
        return self.ends.shape[0]

    @property
    def frequency_dependent(self) -> np.ndarray:
        """Boolean mask of links whose stiffness or loss factor is tabulated over frequency."""
        return np.array([f is not None for f in self.table_frequency], dtype=bool)

    def index(self, name: str) -> int:
        """Index of the inertia called `name`."""
        try:
            return self.names.index(name)
        except ValueError:
            raise KeyError(
                f"no inertia called {name!r} in the model (have {', '.join(self.names)})"
            ) from None

    # ------------------------------------------------------------------ matrices
    def _incidence(self) -> np.ndarray:
        """(m, n) matrix B with B[l, j] - B[l, i] = +1/-1, so the twist of link l is B @ x."""
        b = np.zeros((self.n_links, self.n_dof))
        rows = np.arange(self.n_links)
        b[rows, self.ends[:, 0]] = -1.0
        b[rows, self.ends[:, 1]] = 1.0
        return b

    def _link_matrix(self, values: np.ndarray) -> np.ndarray:
        b = self._incidence()
        return b.T @ (values[:, None] * b)

    @property
    def coupled(self) -> bool:
        """True when coupling matrices are set (see the class docstring)."""
        return self.coupling_stiffness is not None or self.coupling_mass is not None

    def mass_matrix(self) -> np.ndarray:
        """M [kg m²], (n, n): inertias on the diagonal plus consistent link inertia (plus the
        coupling mass)."""
        m = np.diag(np.asarray(self.inertia, float))
        if self.coupling_mass is not None:
            m = m + self.coupling_mass
        e = self.ends
        js = self.link_inertia / 6.0
        np.add.at(m, (e[:, 0], e[:, 0]), 2 * js)
        np.add.at(m, (e[:, 1], e[:, 1]), 2 * js)
        np.add.at(m, (e[:, 0], e[:, 1]), js)
        np.add.at(m, (e[:, 1], e[:, 0]), js)
        return m

    def stiffness_matrix(self, frequency: float | None = None) -> np.ndarray:
        """K [N m/rad], (n, n): real stiffness, tabulated links evaluated at `frequency` [Hz]
        (at the first table entry when None)."""
        k = self.link_stiffness(
            np.array([0.0 if frequency is None else frequency]), first=frequency is None
        )[0]
        out = self._link_matrix(k) + np.diag(self.ground_stiffness)
        if self.coupling_stiffness is not None:
            out = out + self.coupling_stiffness
        return out

    def loss_stiffness_matrix(self, frequency: float) -> np.ndarray:
        """The structural-damping part ``K η`` [N m/rad], (n, n), of the complex stiffness
        ``K (1 + iη)`` (links and coupling; tabulated links evaluated at `frequency` [Hz])."""
        f = np.array([frequency], float)
        out = self._link_matrix(self.link_stiffness(f)[0] * self.link_loss_factor(f)[0])
        if self.coupling_stiffness is not None:
            out = out + self.coupling_stiffness * self.coupling_loss_factor
        return out

    def link_stiffness(self, frequency: np.ndarray, *, first: bool = False) -> np.ndarray:
        """Stiffness of every link at each frequency [Hz]: array (len(frequency), m)."""
        f = np.atleast_1d(np.asarray(frequency, float))
        out = np.broadcast_to(self.stiffness, (f.size, self.n_links)).copy()
        for link, tf in enumerate(self.table_frequency):
            if tf is not None:
                table = self.table_stiffness[link]
                out[:, link] = table[0] if first else np.interp(f, tf, table)
        return out

    def link_loss_factor(self, frequency: np.ndarray) -> np.ndarray:
        """Loss factor of every link at each frequency [Hz]: array (len(frequency), m)."""
        f = np.atleast_1d(np.asarray(frequency, float))
        out = np.broadcast_to(self.loss_factor, (f.size, self.n_links)).copy()
        for link, tf in enumerate(self.table_frequency):
            if tf is not None and self.table_loss_factor[link] is not None:
                out[:, link] = np.interp(f, tf, self.table_loss_factor[link])
        return out

    def viscous_damping_matrix(self) -> np.ndarray:
        """C [N m s/rad], (n, n): link and absolute viscous damping plus modal damping."""
        c = self._link_matrix(self.link_damping) + np.diag(self.absolute_damping)
        if self.modal_damping is not None and np.any(self.modal_damping):
            c = c + self.modal_damping_matrix()
        return c

    def modal_damping_matrix(self) -> np.ndarray:
        """The modal part :math:`M\\Phi\\,\\mathrm{diag}(2\\zeta\\omega)\\,\\Phi^T M` of C."""
        from scipy.linalg import eigh

        m = self.mass_matrix()
        w2, phi = eigh(self.stiffness_matrix(), m)  # mass-normalised: phi.T M phi = I
        omega = np.sqrt(np.clip(w2, 0.0, None))
        zeta = np.zeros(self.n_dof) if self.modal_damping is None else self.modal_damping
        mp = m @ phi
        return mp @ ((2.0 * zeta * omega)[:, None] * mp.T)

    def dynamic_stiffness(self, omega: np.ndarray) -> np.ndarray:
        """Z(ω) = K(ω)(1 + iη(ω)) − ω²M + iωC for every ω [rad/s]: complex array (..., n, n).

        Constant parts are assembled once; only frequency-dependent links are evaluated per
        frequency, so the cost is one (W, n, n) array for W frequencies.
        """
        omega = np.asarray(omega, float)
        shape = omega.shape
        w = omega.reshape(-1)
        fd = self.frequency_dependent
        kc = np.where(fd, 0.0, self.stiffness)
        eta_c = np.where(fd, 0.0, self.loss_factor)
        k0 = self._link_matrix(kc * (1.0 + 1j * eta_c)) + np.diag(self.ground_stiffness)
        if self.coupling_stiffness is not None:
            k0 = k0 + self.coupling_stiffness * (1.0 + 1j * self.coupling_loss_factor)
        m = self.mass_matrix()
        c = self.viscous_damping_matrix()
        # real and imaginary parts written in place: one (W, n, n) array, no temporaries
        z = np.empty((w.size, self.n_dof, self.n_dof), complex)
        np.multiply.outer(-(w**2), m, out=z.real)
        z.real += k0.real
        np.multiply.outer(w, c, out=z.imag)
        z.imag += k0.imag
        if np.any(fd):
            b = self._incidence()[fd]  # (p, n)
            outer = np.einsum("pi,pj->pij", b, b)  # (p, n, n)
            f = w / (2 * np.pi)
            kf = self.link_stiffness(f)[:, fd] * (1.0 + 1j * self.link_loss_factor(f)[:, fd])
            z = z + np.einsum("wp,pij->wij", kf, outer)
        return z.reshape(*shape, self.n_dof, self.n_dof)

    def chain_order(self) -> np.ndarray | None:
        """A numbering of the inertias along the chain if the links form one unbranched path
        (so the dynamic stiffness is tridiagonal in that numbering) and there is no modal
        damping (which couples all inertias); otherwise None."""
        n, e = self.n_dof, self.ends
        if self.modal_damping is not None and np.any(self.modal_damping):
            return None
        if self.coupled:
            return None
        if n == 1:
            return np.zeros(1, int)
        if e.shape[0] != n - 1:
            return None
        degree = np.bincount(e.ravel(), minlength=n)
        if np.any(degree > 2) or np.any(degree == 0):
            return None
        nbrs: list[list[int]] = [[] for _ in range(n)]
        for i, j in e:
            nbrs[i].append(int(j))
            nbrs[j].append(int(i))
        start = int(np.nonzero(degree == 1)[0][0])
        order, prev = [start], -1
        while len(order) < n:
            nxt = [v for v in nbrs[order[-1]] if v != prev]
            if not nxt:
                return None
            prev = order[-1]
            order.append(nxt[0])
        if len(set(order)) != n:
            return None
        # orientation (irrelevant to the solver): inertia 0, usually the free end, before the
        # largest inertia (the flywheel)
        if order.index(0) > order.index(int(np.argmax(self.inertia))):
            order.reverse()
        return np.array(order)

    def element_terms(self, omega: np.ndarray):
        """Parts of Z(ω) by element (no modal damping, no coupling matrices).

        Returns
        -------
        link_diag, link_off : complex arrays (W, m)
            Each link's contribution to the diagonal of both its ends and to the off-diagonal
            entry between them.
        node : complex array (W, n)
            Each inertia's own diagonal term (inertia, absolute damping, ground stiffness).
        """
        w = np.asarray(omega, float).reshape(-1)
        wc = (1j * w)[:, None]
        w2 = (w**2)[:, None]
        fd = self.frequency_dependent
        kt = np.broadcast_to(self.stiffness * (1.0 + 1j * self.loss_factor), (w.size, self.n_links))
        if np.any(fd):
            f = w / (2 * np.pi)
            kt = self.link_stiffness(f) * (1.0 + 1j * self.link_loss_factor(f))
        link_diag = kt + wc * self.link_damping - w2 * (self.link_inertia / 3.0)
        link_off = -kt - wc * self.link_damping - w2 * (self.link_inertia / 6.0)
        node = self.ground_stiffness + wc * self.absolute_damping - w2 * self.inertia
        return link_diag, link_off, node

    def dynamic_stiffness_bands(self, omega: np.ndarray, order: np.ndarray):
        """The three diagonals of Z(ω) in the chain numbering `order` (see :meth:`chain_order`).

        Returns
        -------
        lower, diag, upper : complex arrays (W, n-1), (W, n), (W, n-1) for W frequencies.
        """
        w = np.asarray(omega, float).reshape(-1)
        n = self.n_dof
        pos = np.empty(n, int)
        pos[order] = np.arange(n)
        zl_diag, zl_off, node = self.element_terms(w)
        diag = node[:, order]
        pi, pj = pos[self.ends[:, 0]], pos[self.ends[:, 1]]
        lo, hi = np.minimum(pi, pj), np.maximum(pi, pj)
        diag[:, lo] += zl_diag  # in a path each position is the lower end of at most one link
        diag[:, hi] += zl_diag
        off = np.empty((w.size, max(n - 1, 0)), complex)
        off[:, lo] = zl_off
        return off, diag, off

    def twist_operator(self) -> np.ndarray:
        """(m, n) matrix giving the twist θ_j − θ_i of every link from the angles [rad]."""
        return self._incidence()

    def replace(self, **changes) -> TorsionModel:
        """A copy with some fields changed (the model itself is immutable)."""
        from dataclasses import replace

        return replace(self, **changes)


# ---------------------------------------------------------------------- builders
def chain(
    inertia: Sequence[float],
    stiffness: Sequence[float],
    *,
    names: Sequence[str] | None = None,
    link_damping: Sequence[float] | float = 0.0,
    loss_factor: Sequence[float] | float = 0.0,
    link_inertia: Sequence[float] | float = 0.0,
    absolute_damping: Sequence[float] | float = 0.0,
    ground_stiffness: Sequence[float] | float = 0.0,
    modal_damping: Sequence[float] | float | None = None,
    polar_modulus: Sequence[float] | None = None,
    excited: dict | None = None,
) -> TorsionModel:
    """A straight chain of n inertias joined by n − 1 links (link i joins inertia i and i+1).

    Examples
    --------
    >>> m = chain([1.0, 1.0], [1.0e4])
    >>> m.n_dof, m.n_links
    (2, 1)
    """
    inertia = np.asarray(inertia, float)
    n = inertia.size
    stiffness = np.asarray(stiffness, float)
    if stiffness.size != n - 1:
        raise ValueError(
            f"stiffness: a chain of {n} inertias needs {n - 1} links, got {stiffness.size}"
        )
    ends = np.column_stack([np.arange(n - 1), np.arange(1, n)])
    return TorsionModel(
        names=tuple(names) if names is not None else tuple(f"mass-{i + 1}" for i in range(n)),
        inertia=inertia,
        ends=ends,
        stiffness=stiffness,
        link_damping=link_damping,
        loss_factor=loss_factor,
        link_inertia=link_inertia,
        absolute_damping=absolute_damping,
        ground_stiffness=ground_stiffness,
        modal_damping=modal_damping,
        polar_modulus=polar_modulus,
        excited=excited or {},
    )


def _attach(
    model: TorsionModel,
    hub: str,
    ring_name: str,
    ring_inertia: float,
    *,
    stiffness: float,
    damping: float,
    loss_factor: float,
    freq=None,
    k_table=None,
    eta_table=None,
) -> TorsionModel:
    h = model.index(hub)
    ring = model.n_dof
    tf = [*model.table_frequency, None if freq is None else np.asarray(freq, float)]
    tk = [*model.table_stiffness, None if k_table is None else np.asarray(k_table, float)]
    te = [*model.table_loss_factor, None if eta_table is None else np.asarray(eta_table, float)]
    md = None if model.modal_damping is None else np.append(model.modal_damping, 0.0)

    def pad(a):
        return None if a is None else np.pad(a, ((0, 1), (0, 1)))

    return TorsionModel(
        names=(*model.names, ring_name),
        inertia=np.append(model.inertia, ring_inertia),
        ends=np.vstack([model.ends, [h, ring]]),
        stiffness=np.append(model.stiffness, stiffness),
        link_damping=np.append(model.link_damping, damping),
        loss_factor=np.append(model.loss_factor, loss_factor),
        link_inertia=np.append(model.link_inertia, 0.0),
        absolute_damping=np.append(model.absolute_damping, 0.0),
        ground_stiffness=np.append(model.ground_stiffness, 0.0),
        modal_damping=md,
        table_frequency=tuple(tf),
        table_stiffness=tuple(tk),
        table_loss_factor=tuple(te),
        link_names=(*model.link_names, f"{hub}..{ring_name}"),
        polar_modulus=np.append(model.polar_modulus, np.nan),
        excited=model.excited,
        coupling_stiffness=pad(model.coupling_stiffness),
        coupling_mass=pad(model.coupling_mass),
        coupling_loss_factor=model.coupling_loss_factor,
    )


def houdaille_damper(
    model: TorsionModel, hub: str, ring_inertia: float, damping: float, *, name: str = "damper-ring"
) -> TorsionModel:
    """Add a viscous (Houdaille) damper: a free ring of inertia [kg m²] coupled to inertia
    `hub` only by a viscous film of coefficient `damping` [N m s/rad]."""
    if not ring_inertia > 0 or not damping >= 0:
        raise ValueError("houdaille_damper: ring_inertia must be positive and damping non-negative")
    return _attach(model, hub, name, ring_inertia, stiffness=0.0, damping=damping, loss_factor=0.0)


def tuned_rubber_damper(
    model: TorsionModel,
    hub: str,
    ring_inertia: float,
    stiffness,
    loss_factor,
    *,
    frequency=None,
    damping: float = 0.0,
    name: str = "damper-ring",
) -> TorsionModel:
    """Add a tuned rubber damper: a ring of inertia [kg m²] on a rubber element of
    stiffness [N m/rad] and loss factor η [-] (complex stiffness k(1 + iη)).

    With `frequency` [Hz] given, `stiffness` and `loss_factor` are tables over it
    (rubber stiffens and its loss changes with frequency); otherwise constants.
    """
    if not ring_inertia > 0:
        raise ValueError("tuned_rubber_damper: ring_inertia must be positive")
    if frequency is None:
        return _attach(
            model,
            hub,
            name,
            ring_inertia,
            stiffness=float(stiffness),
            damping=damping,
            loss_factor=float(loss_factor),
        )
    f = np.asarray(frequency, float)
    k = np.broadcast_to(np.asarray(stiffness, float), f.shape)
    eta = np.broadcast_to(np.asarray(loss_factor, float), f.shape)
    if f.ndim != 1 or np.any(np.diff(f) <= 0):
        raise ValueError("tuned_rubber_damper: frequency must be a strictly increasing 1-D table")
    return _attach(
        model,
        hub,
        name,
        ring_inertia,
        stiffness=float(k[0]),
        damping=damping,
        loss_factor=float(eta[0]),
        freq=f,
        k_table=k,
        eta_table=eta,
    )


def reciprocating_inertia(
    mass: float, crank_radius: float, rod_ratio: float, *, samples: int = 720
) -> float:
    """Cycle-mean equivalent inertia of a reciprocating mass on its throw [kg m²].

    The kinetic energy ½ m ẋ² of a piston group with ẋ = ω dx/dθ equals that of an inertia
    J(θ) = m (dx/dθ)² on the crank; its mean over a revolution is the usual constant share in a
    lumped torsional model (the angle-dependent part acts as a parametric excitation and is
    left out of the linear model):

    .. math::

        \\bar J = m\\,\\overline{(dx/d\\theta)^2}, \\qquad
        \\frac{dx}{d\\theta} = r\\sin\\theta\\Bigl(1 + \\frac{\\lambda\\cos\\theta}{\\sqrt{1-\\lambda^2\\sin^2\\theta}}\\Bigr)

    ≈ m r² (1/2 + λ²/8) for small λ = r / l.  The mean is taken on `samples` points (spectrally
    accurate for this smooth periodic integrand).

    Examples
    --------
    >>> round(reciprocating_inertia(1.0, 0.05, 1e-9) / 0.05**2, 12)
    0.5
    """
    theta = np.linspace(0.0, 2 * np.pi, samples, endpoint=False)
    s, c = np.sin(theta), np.cos(theta)
    dx = crank_radius * s * (1.0 + rod_ratio * c / np.sqrt(1.0 - (rod_ratio * s) ** 2))
    return float(mass * np.mean(dx**2))
