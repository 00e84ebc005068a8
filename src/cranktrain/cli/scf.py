"""``cranktrain scf ENGINE``: fillet stress concentration factors the classification way.

Finite-element SCFs of each throw's crankpin and journal fillets under the unit load cases of
IACS UR M53 Appendix III (:mod:`cranktrain.durability.scf`), printed beside the empirical UR
M53 formulas with their validity-range notes and the guidance's mesh-quality criteria, and
written to a file that ``cranktrain m53 --scf FILE`` reads.
"""

from __future__ import annotations

from cranktrain.cli.common import add_engine_argument, add_quiet_argument, bounded


def register(sub):
    p = sub.add_parser(
        "scf",
        help="fillet stress concentration factors by FE (UR M53 App. III) beside UR M53's formulas",
        description=(
            "Mesh one crank bay of ENGINE (main-bearing centre to main-bearing centre) and load it "
            "with the unit torsion, pure bending and three-point bending (shear) cases of IACS "
            "UR M53 Appendix III. The fillet factors alpha_B, beta_B (von Mises, related to "
            "M/W_eqw), alpha_T, beta_T (principal-stress tau_equiv, related to T/W_P) and beta_Q "
            "(method 1) are printed per throw beside the empirical UR M53 factors `cranktrain "
            "m53` uses, with the validity-range notes and the guidance's mesh-quality criteria "
            "at each hot spot (smallest/largest principal stress < 0.03, unaveraged element "
            "stresses within 5 % of the nodal average). Bays that are the same solid are "
            "solved once. The file (.nc or .csv) is read by `cranktrain m53 --scf FILE`."
        ),
    )
    add_engine_argument(p)
    p.add_argument(
        "-o",
        "--output",
        metavar="FILE",
        default="scf.nc",
        help="result file .nc or .csv (default scf.nc)",
    )
    p.add_argument(
        "--fillet-size-factor",
        type=bounded(float, 0.0, 2.0, above=True),
        metavar="F",
        help="element size in the fillets as a fraction of the fillet radius (default 0.5; "
        "the guidance asks for at most 0.25, which costs about four times the nodes)",
    )
    p.add_argument(
        "--size",
        metavar="LENGTH",
        help="global element size of the bay, metres or with units ('6 mm') "
        "(default: a third of the thinnest web)",
    )
    p.add_argument(
        "--recovery",
        choices=("nodal", "membrane"),
        default="nodal",
        help="fillet surface stress: nodal averaging (as `cranktrain run`) or a membrane "
        "coating, plane stress from the surface strain, which scatters less from mesh to mesh "
        "(docs/fatigue.md; default nodal)",
    )
    p.add_argument(
        "--throw",
        type=bounded(int, 1),
        metavar="N",
        help="only throw N (1-based from the nose; default every throw)",
    )
    add_quiet_argument(p)
    p.set_defaults(func=run)
    return p


def run(args) -> int:
    from cranktrain.cli.common import output_file
    from cranktrain.cli.mesh import parse_length, speaker
    from cranktrain.durability.scf import scf_engine
    from cranktrain.durability.scf_file import format_scf_table, scf_dataset
    from cranktrain.results import write_dataset
    from cranktrain.spec import load_engine

    say = speaker(args.quiet)
    output_file(args.output)
    size = parse_length(args.size, "--size")
    engine = load_engine(args.engine)
    results = scf_engine(
        engine,
        throw=args.throw,
        size=size,
        fillet_size_factor=args.fillet_size_factor,
        recovery=args.recovery,
        progress=lambda m: say(f"meshing and solving the {m} ..."),
    )
    print(f"Fillet SCFs of {engine.name}: finite elements (UR M53 App. III) vs UR M53 formulas")
    for line in format_scf_table(results):
        print(line)
    ds = scf_dataset(results, engine.name)
    ds.attrs["recovery"] = args.recovery
    path = write_dataset(ds, args.output)
    print(f"wrote {path}")
    return 0
