"""stability-map benchmark: the full command for 10-130 km/h with the plot, both models.

Prints the wall time of the command (in this process, PNG written), split into the
sweep and the drawing, and the ratio to a baseline run here: the plain way to get
band edges, a dense speed grid (0.002 km/h) of Newton roots thresholded at Re s = 0
(edges to 1e-3 km/h only, no completeness check), timed on a twentieth of the range
and scaled.

Run:  python benchmarks/bench_map.py
"""
import os
import tempfile
import time

import numpy as np

from stability import load_preset
from stability.cli.map import main as map_main
from stability.roots import chain_root
from stability.sweep import stability_map


def main():
    out = os.path.join(tempfile.mkdtemp(), "map.png")
    for kind, preset in (("tyre", "thesis-tyre"), ("quarter-car", "thesis-quarter-car")):
        m = load_preset(preset)
        argv = ["--vmin", "10", "--vmax", "130", "--model", kind, "--out", out, "--quiet"]
        t0 = time.perf_counter()
        code = map_main(argv)
        t_cold = time.perf_counter() - t0            # includes importing matplotlib the first time
        t0 = time.perf_counter()
        code = map_main(argv)
        t_cmd = time.perf_counter() - t0
        t0 = time.perf_counter()
        mp = stability_map(m, 10, 130, progress=False)
        t_map = time.perf_counter() - t0
        import matplotlib.pyplot as plt
        t0 = time.perf_counter()
        ax = mp.plot()
        ax.figure.savefig(out, dpi=150)
        plt.close(ax.figure)
        t_plot = time.perf_counter() - t0
        V = np.arange(10, 16, 0.002)          # 1/20 of the range
        t0 = time.perf_counter()
        re = chain_root(m, V[:, None], np.arange(1, 16)[None, :]).real
        edges = int(np.sum(np.diff(np.sign(re), axis=0) != 0))
        t_base = (time.perf_counter() - t0) * 20
        print(f"{kind:12s} command {t_cmd:.2f} s warm, {t_cold:.2f} s cold (exit {code}; sweep {t_map:.2f} s, chart "
              f"{t_plot:.2f} s), {len(mp.bands)} bands, edges to 1e-7 km/h; "
              f"dense-grid baseline {t_base:.2f} s for edges to 1e-3 km/h "
              f"(ratio {t_base / t_cmd:.1f}x)")


if __name__ == "__main__":
    main()
