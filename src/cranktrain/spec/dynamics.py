"""The optional ``[dynamics]`` section: drive and main-bearing settings of the flexible crank train.

::

    [dynamics]
    drive = "load"                    # "speed" (prescribed constant speed, default) or "load"
    load_torque = "90 N m"            # T0, resisting (negative: driving), for drive = "load"
    load_coefficient = 0.0            # c [N m s²] of T = T0 + c ω|ω| (dyno / propeller law)
    flywheel_inertia = "0.12 kg m^2"  # default: the engine file's top-level flywheel_inertia
    bearings = "ocvirk"               # "rigid" (default), "spring" or "ocvirk"
    bearing_stiffness = "5e8 N/m"     # spring bearings
    bearing_damping = "2e3 N s/m"     # spring bearings
    bearing_clearance = "30 um"       # ocvirk: radial clearance, a value or one per journal
    bearing_width = "20 mm"           # ocvirk: a value or one per journal
    oil_viscosity = "0.01 Pa s"       # ocvirk: a value or one per journal
    journal_radius = "24 mm"          # ocvirk: default half the [crankshaft] journal diameter
    flexible_rod = true               # reduced flexible rods built from the engine file
    rod_small_end_bore = "19 mm"      # default 0.45 x the big-end bore ([crankshaft] pin_diameter)
    rod_mesh_size = "6 mm"            # rod element size (default 6 mm)
    rod_modes = 6                     # fixed-interface modes of the reduced rod (default 6)

Command-line options of ``cranktrain dynamics`` override these values.
"""

from __future__ import annotations

from dataclasses import dataclass

from cranktrain.errors import EngineSpecError
from cranktrain.spec.reader import Table

DRIVES = ("speed", "load")
BEARINGS = ("rigid", "spring", "ocvirk")


@dataclass(frozen=True)
class DynamicsSpec:
    """Parsed ``[dynamics]`` section, SI units; tuples hold one value per journal."""

    drive: str = "speed"
    load_torque: float = 0.0
    load_coefficient: float = 0.0
    flywheel_inertia: float = 0.0
    bearings: str = "rigid"
    bearing_stiffness: float = 5e8
    bearing_damping: float = 2e3
    bearing_clearance: float | tuple | None = None
    bearing_width: float | tuple | None = None
    oil_viscosity: float | tuple | None = None
    journal_radius: float | tuple | None = None
    flexible_rod: bool = False
    rod_small_end_bore: float | None = None
    rod_mesh_size: float = 6e-3
    rod_modes: int = 6


def _value_or_list(t: Table, key: str, kind: str):
    if isinstance(t.data.get(key), list):
        return t.quantities(key, kind, positive=True)
    return t.quantity(key, kind, None, positive=True)


def parse(table: Table, engine) -> DynamicsSpec:
    """Entry point used by :func:`cranktrain.spec.load_engine` for ``[dynamics]``."""
    spec = DynamicsSpec(
        drive=table.string("drive", "speed", choices=DRIVES),
        load_torque=table.quantity("load_torque", "torque", 0.0),
        load_coefficient=table.number("load_coefficient", 0.0, nonnegative=True),
        flywheel_inertia=table.quantity(
            "flywheel_inertia", "inertia", engine.flywheel_inertia, nonnegative=True
        ),
        bearings=table.string("bearings", "rigid", choices=BEARINGS),
        bearing_stiffness=table.quantity("bearing_stiffness", "stiffness", 5e8, positive=True),
        bearing_damping=table.quantity("bearing_damping", "damping", 2e3, nonnegative=True),
        bearing_clearance=_value_or_list(table, "bearing_clearance", "length"),
        bearing_width=_value_or_list(table, "bearing_width", "length"),
        oil_viscosity=_value_or_list(table, "oil_viscosity", "viscosity"),
        journal_radius=_value_or_list(table, "journal_radius", "length"),
        flexible_rod=table.boolean("flexible_rod", False),
        rod_small_end_bore=table.quantity("rod_small_end_bore", "length", None, positive=True),
        rod_mesh_size=table.quantity("rod_mesh_size", "length", 6e-3, positive=True),
        rod_modes=table.integer("rod_modes", 6, minimum=0),
    )
    if spec.bearings == "ocvirk":
        missing = [
            k
            for k in ("bearing_clearance", "bearing_width", "oil_viscosity")
            if getattr(spec, k) is None
        ]
        if missing:
            raise EngineSpecError(f"{table.field(missing[0])}: required with bearings = 'ocvirk'")
    return spec
