"""Design-study benchmark: the README's kb chart and the two-model PDF report.

Prints the wall time of

* ``stability_chart(thesis tyre, "kb", (50, 400), 10, 130)`` (13 seeding slices, k = 1..15,
  continuation of every boundary), and
* ``build_report([thesis tyre, thesis quarter car], ..., 10, 130, speeds=[112])`` (maps, roots,
  loci, simulations, cross-check, PDF),

each with its share of root evaluations, and the ratio to a baseline run here: the same
chart's boundary points located by a dense (parameter, speed) grid of Newton roots
thresholded at Re s = 0 (61 x 1201 points per k; boundaries to the grid spacing only).

Run:  python benchmarks/bench_studies.py
"""
import os
import tempfile
import time

import numpy as np

from reports import build_report
from stability import WearLoopBatch, chain_root, load_preset
from stability import stability_chart


def main():
    tyre = load_preset("thesis-tyre")
    qcar = load_preset("thesis-quarter-car")
    stability_chart(tyre, "kb", (50, 400), 90, 120, kmax=6, slices=3, progress=False)    # warm-up
    t0 = time.perf_counter()
    ch = stability_chart(tyre, "kb", (50, 400), 10, 130, progress=False)
    t_chart = time.perf_counter() - t0
    P = np.linspace(50, 400, 61)
    V = np.linspace(10, 130, 1201)
    t0 = time.perf_counter()
    grid = WearLoopBatch(tyre.replace(kb=P[:, None]), V[None, :])
    crossings = 0
    for k in range(1, 16):
        R = chain_root(grid, V[None, :], k).real
        crossings += int(np.sum(np.sign(R[:, 1:]) != np.sign(R[:, :-1])))
    t_grid = time.perf_counter() - t0
    print(f"kb chart: {t_chart:.2f} s, {len(ch.curves)} exact boundary curves "
          f"({sum(len(c.points) for c in ch.curves)} points); dense-grid baseline {t_grid:.2f} s "
          f"for {crossings} crossings to 0.1 km/h (ratio {t_grid / t_chart:.2f}x)")
    path = os.path.join(tempfile.mkdtemp(), "report.pdf")
    t0 = time.perf_counter()
    build_report([tyre, qcar], path, 10, 130, speeds=[112.0], progress=False)
    t_rep = time.perf_counter() - t0
    print(f"two-model report (10-130 km/h, 112 km/h pages): {t_rep:.2f} s, "
          f"{os.path.getsize(path) / 1e6:.2f} MB")


if __name__ == "__main__":
    main()
