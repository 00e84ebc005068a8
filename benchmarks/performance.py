"""Run every benchmark and write the table of all ratios to ``docs/performance.md``.

Each script of ``benchmarks/`` runs in its own process, one after the other, with the sizes
below (modest, for a shared 2-core machine) and ``--table``: it appends its rows (operation,
size, cranktrain, peer at its best, ratio, agreement of the answers, note) to one file, from
which the page is written, with the date, the machine and the load during each script.

    .venv/bin/python benchmarks/performance.py            # all of them (about an hour)
    .venv/bin/python benchmarks/performance.py --large    # also the modes at ~200k nodes
    .venv/bin/python benchmarks/performance.py --only rigid,torsion --output p.md
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
DOCS = HERE.parent / "docs" / "performance.md"

#: (name, arguments) of every run; the page lists them as they were run.
RUNS = [
    ("startup", ["--repeat", "7"]),
    ("rigid", ["--repeat", "5", "--speeds", "8"]),
    ("torsion", ["--repeat", "5", "--sweep-speeds", "10001"]),
    ("fatigue", ["--repeat", "3", "--nodes", "2000", "--nodes-plane", "200"]),
    ("modes", ["--repeat", "3"]),
    ("reduce", ["--peer-only", "--repeat", "3"]),
    ("dynamics", ["--repeat", "2"]),
    ("sparse_products", ["--size", "0.007", "--repeat", "20"]),
    ("design", ["--repeat", "3"]),
    ("bearings", ["--repeat", "3"]),
]
LARGE = [("modes", ["--repeat", "1", "--size", "0.0038", "--no-superlu"])]


def machine() -> str:
    info = Path("/proc/cpuinfo").read_text() if Path("/proc/cpuinfo").exists() else ""
    model = next(
        (line.split(":", 1)[1].strip() for line in info.splitlines() if "model name" in line),
        platform.processor() or "unknown CPU",
    )
    mem = 0.0
    if Path("/proc/meminfo").exists():
        for line in Path("/proc/meminfo").read_text().splitlines():
            if line.startswith("MemTotal:"):
                mem = float(line.split()[1]) / 2**20
    return (
        f"{os.cpu_count()} CPUs ({model}), {mem:.1f} GiB memory, Linux {platform.release()}, "
        f"Python {platform.python_version()}"
    )


def cell(text: str) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def _leading_ratio(text: str) -> float:
    """The first number of a ratio cell ("12x (CPU 11x)" -> 12); inf when there is none."""
    head = str(text).lstrip(">= ").split("x")[0]
    try:
        return float(head)
    except ValueError:
        return float("inf")


def write_page(path: Path, rows: list[dict], runs: list[dict], started: str) -> None:
    from common import versions

    lines = [
        "# Performance",
        "",
        "Written by `benchmarks/performance.py` from one run of the benchmark scripts; "
        "regenerate it with `.venv/bin/python benchmarks/performance.py` (add `--large` for "
        "the ~200k-node modes). Every row below was printed by the script named in its note, "
        "in that run; nothing is extrapolated or copied from an earlier run.",
        "",
        f"- Run started {started}; machine: {machine()}.",
        "- The machine is shared with other work: the load average during each script is "
        "listed at the end. Both sides of a ratio ran in turn (A B A B ...) in the same "
        "script, so a change of load falls on both; figures are medians of the repetitions "
        "listed with each script (wall time by `time.perf_counter`, CPU time by "
        "`time.process_time`, or of the child process for whole commands).",
        "- Peers are used as their documentation recommends for speed (see each script's "
        "docstring): pyLife batched over all nodes; scikit-fem with chunked assembly, with "
        "PARDISO (Cholesky) and with SuperLU (COLAMD, faster here than the symmetric "
        "MMD_AT_PLUS_A, which halves the fill); Exudyn's fast build without Python calls per "
        "Newton iteration (and its modified Newton where it helps). 'Warm' excludes the first "
        "call in a process (imports, numba compilation); cold figures are given where they "
        "differ.",
        f"- Versions: {versions('numpy', 'scipy', 'xarray', 'numba')}.",
        "",
        "| operation | size | cranktrain | peer at its best | ratio (peer / cranktrain) "
        "| agreement of answers |",
        "|---|---|---|---|---|---|",
    ]
    notes = []
    for row in rows:
        notes.append(f"{len(notes) + 1}. {row['note']} ({row['script']})".replace(" ()", ""))
        lines.append(
            "| "
            + " | ".join(
                cell(row[k]) for k in ("operation", "size", "ours", "peer", "ratio", "agreement")
            )
            + f" [{len(notes)}] |"
        )
    near = [row for row in rows if _leading_ratio(row["ratio"]) < 2.0]
    lines += ["", "Notes:", "", *notes, ""]
    if near:
        lines += [
            "## Where cranktrain is near its peer or a plain baseline, or behind it",
            "",
            "Rows whose ratio (peer / cranktrain) is below 2 in this run:",
            "",
        ]
        lines += [f"- {row['operation']} ({row['size']}): {row['ratio']}." for row in near]
        lines.append("")
    lines += ["## The runs", ""]
    lines += [
        "| script | arguments | time | load average (1 min) before, after |",
        "|---|---|---|---|",
    ]
    for r in runs:
        lines.append(
            f"| `benchmarks/{r['name']}.py` | `{' '.join(r['args'])}` | {r['seconds']:.0f} s | "
            f"{r['load'][0]:.1f}, {r['load'][1]:.1f} |"
            + ("" if r["status"] == 0 else f" failed (exit {r['status']}) |")
        )
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--large", action="store_true", help="also the ~200k-node modes benchmark")
    ap.add_argument("--only", help="comma-separated script names (default: all)")
    ap.add_argument("--output", type=Path, default=DOCS)
    args = ap.parse_args(argv)
    runs = RUNS + (LARGE if args.large else [])
    if args.only:
        wanted = set(args.only.split(","))
        runs = [r for r in runs if r[0] in wanted]
    started = datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M UTC")
    done = []
    with tempfile.TemporaryDirectory(prefix="performance-") as tmp:
        table = Path(tmp) / "rows.jsonl"
        table.touch()
        for name, extra in runs:
            argv_ = [sys.executable, str(HERE / f"{name}.py"), *extra, "--table", str(table)]
            print(f"== {' '.join(argv_[1:])}", flush=True)
            load0, t0 = os.getloadavg()[0], time.perf_counter()
            status = subprocess.run(argv_, cwd=HERE.parent).returncode
            done.append(
                {
                    "name": name,
                    "args": extra,
                    "seconds": time.perf_counter() - t0,
                    "load": (load0, os.getloadavg()[0]),
                    "status": status,
                }
            )
        rows = [json.loads(line) for line in table.read_text().splitlines() if line.strip()]
    write_page(args.output, rows, done, started)
    print(f"wrote {args.output} ({len(rows)} rows)")
    return 0 if all(r["status"] == 0 for r in done) else 1


if __name__ == "__main__":
    sys.exit(main())
