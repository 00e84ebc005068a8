"""Fidelity presets of the whole-job pipeline (``--fidelity draft|standard|fine``)."""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class Fidelity:
    """Resolution settings of one pipeline run.

    resolution : crank-angle step of the rigid analysis [rad].
    sweep_step : speed step of the speed sweep [rad/s] (None: the engine file's ``speed_step``).
    mesh_size : global element size of the crankshaft mesh [m] (fillets are refined relative
        to their radius).
    n_modes : number of modes of the modal analysis; also fixed-interface modes of the reduction.
    harmonics : engine orders kept by the periodic steady-state solvers.
    torsion_step : speed step of the torsional forced-response sweep [rad/s] (fine, to resolve
        resonance peaks; the torsional model is cheap).
    fillet_size_factor : element size in the fillets as a fraction of the fillet radius, at
        every fidelity (the fillet stress and its error estimate depend on it,
        :mod:`cranktrain.durability.fillet_error`).
    durability_step : speed step of the flexible-dynamics durability sweep [rad/s].
    """

    name: str
    resolution: float
    sweep_step: float | None
    mesh_size: float
    n_modes: int
    harmonics: int
    torsion_step: float
    fillet_size_factor: float
    durability_step: float


_RPM = 2 * math.pi / 60

FIDELITIES = {
    "draft": Fidelity(
        "draft", math.radians(2.0), 250 * _RPM, 0.016, 12, 12, 25 * _RPM, 2.0, 1000 * _RPM
    ),
    "standard": Fidelity(
        "standard", math.radians(1.0), 50 * _RPM, 0.007, 30, 24, 10 * _RPM, 0.8, 50 * _RPM
    ),
    # fine: 351k nodes for the three-cylinder crankshaft; its double-precision factor (8.8 GB,
    # and the reduction needs one) fits a 24 GB machine with room to spare: the whole run
    # peaked at 13.2 GB.  Fillets at 0.5x their
    # radius would mesh 491k nodes (a factor of about 14 GB); 4 mm with fillets at 0.25x meshed
    # 1.9M nodes and was killed at 24 GB (cranktrain.flex.footprint now refuses such a mesh
    # before assembly).
    "fine": Fidelity("fine", math.radians(0.5), 25 * _RPM, 0.005, 40, 36, 5 * _RPM, 0.6, 25 * _RPM),
}
