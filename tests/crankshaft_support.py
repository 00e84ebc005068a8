"""Sample ``[crankshaft]`` sections and cached coarse meshes for the geometry/FE tests.

``THREE_CYLINDER_CRANKSHAFT`` is the section proposed for the bundled ``three-cylinder``
example (inline-3, 82 mm pitch, crank radius 38 mm, throws 0/240/120 deg).
``OPPOSED_PISTON_CRANKSHAFT`` shows inner and outer throws sharing webs (one cylinder:
outer-inner-outer throws between two main journals).
"""

from __future__ import annotations

import functools
import math
import tomllib

THREE_CYLINDER_CRANKSHAFT = """
[crankshaft]
layout = "J T J T J T J"            # from the nose: J main journal, T throw
main_journal_diameter = "48 mm"
main_journal_length = "22 mm"
pin_diameter = "42 mm"
pin_length = "26 mm"
web_thickness = "17 mm"             # 22 + 2 x 17 + 26 = 82 mm cylinder pitch
web_width = "64 mm"
web_shape = "obround"
fillet_radius_pin = "2.5 mm"
fillet_radius_journal = "2.5 mm"
counterweight_radius = "64 mm"
counterweight_angle = "140 deg"
counterweight_webs = [1, 2, 3, 4, 5, 6]
nose_diameter = "30 mm"
nose_length = "40 mm"
flange_diameter = "90 mm"
flange_thickness = "14 mm"

[crankshaft.mesh]
size = "7 mm"                       # ~132k nodes with fillet_size_factor 1.0 (32 s to mesh)
fillet_size_factor = 1.0            # 0.8 for stress recovery in the fillets (larger mesh)
curved = true
"""

OPPOSED_PISTON_CRANKSHAFT = """
[crankshaft]
layout = "J T T T J"                # outer, inner, outer throw of one opposed-piston cylinder
main_journal_diameter = "70 mm"
main_journal_length = "30 mm"
pin_diameter = ["50 mm", "60 mm", "50 mm"]
pin_length = ["24 mm", "36 mm", "24 mm"]
web_thickness = "20 mm"
web_width = "80 mm"
web_shape = "tapered"
web_axis_width = "90 mm"
fillet_radius_pin = "3 mm"
fillet_radius_journal = "3 mm"
counterweight_radius = "90 mm"
counterweight_angle = "120 deg"
counterweight_webs = [1, 4]
flange_diameter = "110 mm"
flange_thickness = "16 mm"

[crankshaft.mesh]
size = "10 mm"
"""

#: (crank radius [m], throw angle [rad]) per throw of the three-cylinder example.
THREE_CYLINDER_THROWS = [(0.038, 0.0), (0.038, math.radians(240)), (0.038, math.radians(120))]
#: Outer throws (radius 30 mm) opposite the inner throw (45 mm), 8 deg phase difference.
OPPOSED_PISTON_THROWS = [(0.030, math.radians(188)), (0.045, 0.0), (0.030, math.radians(188))]

STEEL = {"youngs_modulus": 206e9, "poisson_ratio": 0.3, "density": 7850.0}


def table(text: str):
    from cranktrain.spec.reader import Table

    return Table(tomllib.loads(text)["crankshaft"], "crankshaft")


@functools.cache
def three_cylinder_geometry():
    from cranktrain.spec.crankshaft import parse_crankshaft

    t = table(THREE_CYLINDER_CRANKSHAFT)
    g = parse_crankshaft(t, THREE_CYLINDER_THROWS)
    t.done()
    return g


@functools.cache
def three_cylinder_coarse_mesh():
    """About 20k nodes: 16 mm elements, fillets not refined (fast, for the default test run)."""
    from cranktrain.geometry.crankshaft import mesh_crankshaft

    return mesh_crankshaft(three_cylinder_geometry(), size=0.016, refine_fillets=False)


@functools.cache
def three_cylinder_coarse_modes():
    from cranktrain.flex.modal import modal_analysis

    return modal_analysis(three_cylinder_coarse_mesh(), n_modes=12, **STEEL)


@functools.cache
def shaft_modes(size: float, n_modes: int, length: float = 0.3, diameter: float = 0.04):
    """(mesh, Modes) of a free-free steel shaft along z (shared by the analytic tests)."""
    from cranktrain.flex.modal import modal_analysis
    from cranktrain.geometry.gmsh_session import mesh_shaft

    mesh = mesh_shaft(diameter, length, size)
    return mesh, modal_analysis(mesh, n_modes=n_modes, **STEEL)
