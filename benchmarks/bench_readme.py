"""Time every example of the README and the user guide, as a user would run it (wall and CPU time).

    python benchmarks/bench_readme.py [--skip-long]

Each example runs in a fresh folder; the table gives the wall time, the CPU time of the
process and its children (on a busy machine the CPU time is the better guide to what an
idle 2-core machine takes), and the time the README states for it.
"""
from __future__ import annotations

import os
import resource
import subprocess
import sys
import tempfile
import time

LIBRARY = """
import numpy as np
from stability import load_preset
from stability.roots import find_roots
from stability.sweep import stability_map
from stability.locus import encirclement_locus
from simulate import simulate
from reports import build_report
tyre = load_preset("thesis-tyre")
roots = find_roots(tyre, 112.0, kmax=15)
print(roots.summary())
m = stability_map(tyre.replace(kb=200.0), 10, 130)
loc = encirclement_locus(tyre, 100.0)
sim = simulate(tyre, 112.0, 100.0)
build_report(tyre, "report.pdf", 10, 130, speeds=[100, 112])
"""
VECTOR = """
import numpy as np
from stability import load_preset
from stability.roots import find_roots
tyre = load_preset("thesis-tyre")
find_roots(tyre.replace(kb=np.linspace(100, 300, 21)[:, None]), np.arange(10, 130, 0.1))
"""
SWEEP = """
import numpy as np
from stability import load_preset
from stability import design_sweep
tyre = load_preset("thesis-tyre")
rng = np.random.default_rng(0)
tyres = {"kb": rng.normal(147, 15, 1000), "cb": rng.normal(0.941e6, 0.05e6, 1000)}
result = design_sweep(tyre, tyres, 10, 130, dv=1.0, store="sweep-kb-cb")
"""
VEHICLE = """
import control
from stability import VehicleModel, stability_map
K = control.tf([2.99e5 * 4.6, 2.99e5 * 147, 2.99e5 * 9.41e5], [4.6, 147, 9.41e5 + 2.99e5])
car = VehicleModel.from_control(K, Fn0=4000.1, r=0.3)
stability_map(car, 10, 130).bands
"""

#: (name, command, the README's stated time [s])
EXAMPLES = [
    ("stability-map --vmin 10 --vmax 130", ["stability-map", "--vmin", "10", "--vmax", "130"], 1),
    ("library block (roots, map, locus, simulation, report)", [sys.executable, "-c", LIBRARY], 10),
    ("vectorised find_roots, 21 kb x 1200 speeds", [sys.executable, "-c", VECTOR], 5),
    ("design_sweep, 1000 tyres", [sys.executable, "-c", SWEEP], 60),
    ("VehicleModel.from_control + stability_map", [sys.executable, "-c", VEHICLE], 5),
    ("stability-report --model both --study", ["stability-report", "--model", "both", "--study"],
     30),
    ("delay-roots p.json (s + e^(-s))", ["sh", "-c", "echo '{\"delays\": [0, 1], \"matrices\": "
                                         "[[[[0, 1]]], [[[1]]]], \"region\": [-10, 2, -50, 50]}' "
                                         "> p.json && delay-roots p.json --json roots.json "
                                         "--out roots.png"], 5),
]


def main() -> int:
    """Run every example once and print the table; exit 1 if one fails or overruns.

    Returns
    -------
    int
        0 when every example succeeded within its stated time (CPU time), else 1.
    """
    skip_long = "--skip-long" in sys.argv
    bad = 0
    print(f"{'example':<58} {'wall [s]':>9} {'CPU [s]':>8} {'stated [s]':>10}")
    for name, cmd, stated in EXAMPLES:
        if skip_long and stated > 60:
            continue
        with tempfile.TemporaryDirectory() as folder:
            before = resource.getrusage(resource.RUSAGE_CHILDREN)
            t0 = time.perf_counter()
            p = subprocess.run(cmd, cwd=folder, capture_output=True, text=True,
                               env=dict(os.environ, MPLBACKEND="Agg"))
            wall = time.perf_counter() - t0
            after = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
        ok = p.returncode == 0 and cpu <= stated
        bad += not ok
        print(f"{name:<58} {wall:9.1f} {cpu:8.1f} {stated:10g}"
              + ("" if ok else f"   FAILED (exit {p.returncode}) {p.stderr.strip()[-200:]}"
                 if p.returncode else ("" if ok else "   over the stated time")))
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
