"""The parametric crankshaft in SI units: main journals, throws (web · crankpin · web) and webs
along the axis ``z`` from the nose, with fillets, undercuts, counterweights, nose, flange and
oil bores; its derived sizes, volume, mesh-size estimate and the geometric checks.  Parsed
from an engine file's ``[crankshaft]`` section by :mod:`cranktrain.spec.crankshaft` (which
describes the frame and the keys), built into CAD and meshed by
:mod:`cranktrain.geometry.crankshaft`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from cranktrain.errors import GeometryError
from cranktrain.spec.crankshaft_reduction import CrankshaftReductionOptions

WEB_SHAPES = ("obround", "tapered")

#: Largest dimension of any crankshaft part [m] (the largest marine crankshafts have journals
#: of about 1 m diameter): a larger value is a unit slip and would mesh for hours.
MAX_DIMENSION = 5.0
#: Most tet10 cells a crankshaft may be meshed with, estimated before meshing
#: (:meth:`CrankshaftGeometry.estimated_cells`): about 5M nodes, well past what the FE stages
#: can hold in memory (:mod:`cranktrain.flex.footprint`).
MAX_MESH_CELLS = 3_000_000
#: Tet10 cells per volume ``h^3`` of a mesh of element size ``h``, a lower bound: the bundled
#: three-cylinder crankshaft meshes with 21 (7 mm) to 43 (16 mm) per ``h^3``.
CELLS_PER_SIZE_CUBED = 8.0


@dataclass(frozen=True)
class Journal:
    """A main journal: centre position on ``z`` [m], diameter [m], length [m]."""

    index: int
    position: float
    diameter: float
    length: float

    @property
    def z_start(self) -> float:
        return self.position - self.length / 2

    @property
    def z_end(self) -> float:
        return self.position + self.length / 2


@dataclass(frozen=True)
class Throw:
    """A crankpin: centre position on ``z`` [m], diameter and length [m], crank radius [m] and
    throw angle ψ [rad]."""

    index: int
    position: float
    diameter: float
    length: float
    crank_radius: float
    throw_angle: float

    @property
    def center(self) -> tuple[float, float]:
        """Pin axis (x, y) in the crank frame at θ = 0 [m]."""
        return (
            self.crank_radius * math.sin(self.throw_angle),
            self.crank_radius * math.cos(self.throw_angle),
        )

    @property
    def z_start(self) -> float:
        return self.position - self.length / 2

    @property
    def z_end(self) -> float:
        return self.position + self.length / 2


@dataclass(frozen=True)
class Web:
    """A crank web from ``z_start`` to ``z_end`` [m] joining the main axis and the pins of the
    throws listed (0-based indices); ``counterweight`` tells whether it carries a sector."""

    index: int
    z_start: float
    z_end: float
    throws: tuple[int, ...]
    counterweight: bool

    @property
    def thickness(self) -> float:
        return self.z_end - self.z_start


@dataclass(frozen=True)
class CrankshaftMeshOptions:
    """Meshing defaults of the engine file: global size [m], fillet size factor [-], curved.

    The default fillet factor is the standard fidelity's: 6 mm with fillets at 0.8x their
    radius meshes the three-cylinder crankshaft with 199k nodes in 11 s.  0.25 (the default
    before) meshed 1.86M nodes at 7 mm in 174 s, several times what a 24 GB machine can
    analyse (:mod:`cranktrain.flex.footprint` refuses it).
    """

    size: float = 0.006
    fillet_size_factor: float = 0.8
    curved: bool = True


@dataclass(frozen=True)
class CrankshaftGeometry:
    """A parametric crankshaft in SI units (see the module docstring for the meaning).

    Made by :func:`parse_crankshaft`, or directly (then call :meth:`validate`).
    """

    journals: tuple[Journal, ...]
    throws: tuple[Throw, ...]
    webs: tuple[Web, ...]
    web_width: float
    web_axis_width: float
    web_shape: str
    fillet_radius_pin: float
    fillet_radius_journal: float
    undercut_depth_pin: float = 0.0
    undercut_depth_journal: float = 0.0
    counterweight_radius: float = 0.0
    counterweight_angle: float = 0.0
    nose_diameter: float = 0.0
    nose_length: float = 0.0
    flange_diameter: float = 0.0
    flange_thickness: float = 0.0
    oil_bore_diameter: float = 0.0
    mesh: CrankshaftMeshOptions = CrankshaftMeshOptions()
    layout: tuple[str, ...] = ()
    reduction: CrankshaftReductionOptions = field(default_factory=CrankshaftReductionOptions)

    # ------------------------------------------------------------------ derived
    @property
    def z_front(self) -> float:
        """Front end (nose tip) [m]."""
        return (
            min(self.journals[0].z_start, self.webs[0].z_start if self.webs else math.inf)
            - self.nose_length
        )

    @property
    def z_body_end(self) -> float:
        ends = [j.z_end for j in self.journals] + [w.z_end for w in self.webs]
        return max(ends)

    @property
    def z_rear(self) -> float:
        """Rear end (flange face) [m]."""
        return self.z_body_end + self.flange_thickness

    @property
    def length(self) -> float:
        return self.z_rear - self.z_front

    def web_radius_pin(self) -> float:
        return self.web_width / 2

    def web_radius_axis(self) -> float:
        return (self.web_axis_width if self.web_shape == "tapered" else self.web_width) / 2

    def volume(self) -> float:
        """Approximate volume of the solid [m³] (journals, pins, nose, flange as cylinders;
        webs as their outline over their thickness), for the mesh-size estimate."""
        cyl = lambda d, h: math.pi * d * d / 4 * h  # noqa: E731
        v = sum(cyl(j.diameter, j.length) for j in self.journals)
        v += sum(cyl(t.diameter, t.length) for t in self.throws)
        v += cyl(self.nose_diameter, self.nose_length) + cyl(
            self.flange_diameter, self.flange_thickness
        )
        reach = max((t.crank_radius for t in self.throws), default=0.0)
        w = max(self.web_width, self.web_axis_width)
        outline = w * reach + math.pi * w * w / 4
        sector = (
            0.5
            * self.counterweight_angle
            * max(self.counterweight_radius**2 - self.web_radius_axis() ** 2, 0.0)
        )
        for web in self.webs:
            v += web.thickness * (outline + (sector if web.counterweight else 0.0))
        return v

    def estimated_cells(
        self, size: float, fillet_size_factor: float | None, refine_fillets: bool = True
    ) -> float:
        """A lower estimate of the tet10 cells of a mesh of this crankshaft: the volume at
        :data:`CELLS_PER_SIZE_CUBED` per ``size^3``, plus, with refined fillets, the fillet
        surfaces (a quarter torus per fillet) covered with triangles of the fillet element
        size, one cell each."""
        cells = CELLS_PER_SIZE_CUBED * self.volume() / size**3
        if refine_fillets and fillet_size_factor:
            for radius, rf in [(t.diameter / 2, self.fillet_radius_pin) for t in self.throws] + [
                (j.diameter / 2, self.fillet_radius_journal) for j in self.journals
            ]:
                if rf > 0:
                    h = min(size, fillet_size_factor * rf)
                    area = 2 * math.pi * radius * (math.pi / 2) * rf
                    cells += 2 * area / (0.43 * h * h)  # both ends of the pin or journal
        return cells

    def check_mesh_size(
        self,
        size: float,
        fillet_size_factor: float | None,
        refine_fillets: bool = True,
        field: str = "crankshaft.mesh.size",
    ) -> None:
        """Raise :class:`GeometryError` naming `field` when the mesh would have more than
        :data:`MAX_MESH_CELLS` cells (:meth:`estimated_cells`), before any meshing."""
        if not (size > 0 and math.isfinite(size)):
            raise GeometryError(f"{field}: the element size must be positive, got {size!r} m")
        if fillet_size_factor is not None and not (
            fillet_size_factor > 0 and math.isfinite(fillet_size_factor)
        ):
            raise GeometryError(
                f"{field}: fillet_size_factor must be positive, got {fillet_size_factor!r}"
            )
        cells = self.estimated_cells(size, fillet_size_factor, refine_fillets)
        if cells > MAX_MESH_CELLS:
            fillets = (
                f", fillets at {fillet_size_factor:g} x their radius"
                if refine_fillets and fillet_size_factor
                else ""
            )
            raise GeometryError(
                f"{field}: {size * 1e3:g} mm{fillets} would mesh this crankshaft with at least "
                f"{cells:.2g} tet10 cells; at most {MAX_MESH_CELLS:.0e} are allowed (a larger "
                "element size or fillet_size_factor)"
            )

    def shifted(self, dz: float) -> CrankshaftGeometry:
        """The same crankshaft moved by `dz` [m] along its axis."""
        from dataclasses import replace

        return replace(
            self,
            journals=tuple(replace(j, position=j.position + dz) for j in self.journals),
            throws=tuple(replace(t, position=t.position + dz) for t in self.throws),
            webs=tuple(replace(w, z_start=w.z_start + dz, z_end=w.z_end + dz) for w in self.webs),
        )

    # ------------------------------------------------------------------ checks
    def validate(self, path: str = "crankshaft") -> CrankshaftGeometry:
        """Raise :class:`GeometryError` naming the fields if the parts cannot form a solid
        crankshaft that the mesher can build; return self otherwise."""
        f = lambda key: f"{path}.{key}"  # noqa: E731
        mm = lambda v: f"{v * 1e3:g} mm"  # noqa: E731
        if not self.journals:
            raise GeometryError(f"{f('layout')}: needs at least one main journal (J)")
        rfp, rfj = self.fillet_radius_pin, self.fillet_radius_journal
        for w in self.webs:
            t = w.thickness
            if t <= 0:
                raise GeometryError(
                    f"{f('web_thickness')}: web {w.index + 1} has no thickness ({mm(t)}); "
                    "journals or pins overlap"
                )
            need = max(rfp + self.undercut_depth_pin, rfj + self.undercut_depth_journal)
            if t <= need:
                raise GeometryError(
                    f"{f('web_thickness')}: web {w.index + 1} is {mm(t)} thick, not more than the fillet "
                    f"radius plus undercut {mm(need)} (fillet_radius_pin/fillet_radius_journal)"
                )
        for j in self.journals:
            if rfj >= j.diameter / 2:
                raise GeometryError(
                    f"{f('main_journal_diameter')}: journal {j.index + 1} of {mm(j.diameter)} is "
                    f"not larger than twice fillet_radius_journal ({mm(2 * rfj)})"
                )
            if j.diameter <= 0 or j.length <= 0:
                raise GeometryError(
                    f"{f('main_journal_diameter')}: journal {j.index + 1} needs a positive "
                    "diameter and length"
                )
            if j.length <= 2 * rfj:
                raise GeometryError(
                    f"{f('main_journal_length')}: journal {j.index + 1} is {mm(j.length)} long, "
                    f"shorter than two fillet_radius_journal ({mm(2 * rfj)})"
                )
        for a, b in zip(self.journals, self.journals[1:], strict=False):
            if b.z_start < a.z_end - 1e-12:
                raise GeometryError(
                    f"{f('main_journal_positions')}: journals {a.index + 1} and {b.index + 1} "
                    f"overlap ({mm(a.z_end)} > {mm(b.z_start)})"
                )
        rw_pin, rw_axis = self.web_radius_pin(), self.web_radius_axis()
        for t in self.throws:
            rp = t.diameter / 2
            if rfp >= rp:
                raise GeometryError(
                    f"{f('pin_diameter')}: pin {t.index + 1} of {mm(t.diameter)} is not larger than "
                    f"twice fillet_radius_pin ({mm(2 * rfp)})"
                )
            if t.length <= 2 * rfp:
                raise GeometryError(
                    f"{f('pin_length')}: pin {t.index + 1} is {mm(t.length)} long, shorter "
                    f"than two fillet_radius_pin ({mm(2 * rfp)})"
                )
            if rw_pin < rp + rfp:
                raise GeometryError(
                    f"{f('web_width')}: {mm(self.web_width)} does not cover pin {t.index + 1} "
                    f"(needs at least pin_diameter + 2 fillet_radius_pin = {mm(2 * (rp + rfp))}): "
                    "the pin would not reach the web fully"
                )
            if t.crank_radius <= 0:
                raise GeometryError(
                    f"{f('throws')}: throw {t.index + 1} has crank radius {mm(t.crank_radius)}"
                )
        for j in self.journals:
            if rw_axis < j.diameter / 2 + rfj:
                raise GeometryError(
                    f"{f('web_axis_width' if self.web_shape == 'tapered' else 'web_width')}: "
                    f"{mm(2 * rw_axis)} at the main axis does not cover journal {j.index + 1} "
                    f"(needs main_journal_diameter + 2 fillet_radius_journal = {mm(j.diameter + 2 * rfj)})"
                )
        if self.counterweight_radius and any(w.counterweight for w in self.webs):
            if self.counterweight_radius <= rw_axis:
                raise GeometryError(
                    f"{f('counterweight_radius')}: {mm(self.counterweight_radius)} is inside the "
                    f"web ({mm(rw_axis)} at the axis)"
                )
            if not 0 < self.counterweight_angle < 2 * math.pi:
                raise GeometryError(f"{f('counterweight_angle')}: must lie between 0 and 360 deg")
        if self.nose_length > 0 and not self.nose_diameter > 0:
            raise GeometryError(f"{f('nose_diameter')}: needed when nose_length is given")
        if self.flange_thickness > 0 and not self.flange_diameter > 0:
            raise GeometryError(f"{f('flange_diameter')}: needed when flange_thickness is given")
        if self.oil_bore_diameter:
            small = min([t.diameter for t in self.throws] + [j.diameter for j in self.journals])
            if self.oil_bore_diameter >= small / 3:
                raise GeometryError(
                    f"{f('oil_bore_diameter')}: {mm(self.oil_bore_diameter)} is too large for "
                    f"the smallest journal or pin ({mm(small)}); keep it below a third"
                )
        return self
