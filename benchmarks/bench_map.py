"""stability-map benchmark against QPmR, both models, k = 1..30, 1201 speeds (10-130 km/h).

Prints, per model:

* the library map: :func:`stability.sweep.stability_map` (certified roots, proven
  counts at every speed, exact band edges and peaks), warm;
* the whole command ``stability-map --kmax 30 --json F --out F.png`` start to finish
  (a fresh interpreter: imports, map, chart and JSON);
* the baseline run here in the same script: QPmR (``qpmr`` from PyPI, the
  mapping-based quasi-polynomial root finder of Vyhlidal and Zitek) on the same
  quasi-polynomial det A(s) = e^(-2*pi*s)*N(s) - D(s) at every speed, region
  Re -0.05..0.01, Im 0.5..30.5 (roots only: no certificate, no count, no edges);

and the ratios QPmR / library and QPmR / command.  Without qpmr installed
(``pip install '.[bench]'``) the baseline is reported as skipped.

Run:  python benchmarks/bench_map.py
"""
import math
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

from stability import load_preset
from stability.characteristic import WearLoopBatch
from stability.sweep import speed_grid, stability_map

REGION = (-0.05, 0.01, 0.5, 30.5)
KMAX = 30


def qpmr_map(model, V):
    """QPmR roots at every speed; returns (seconds, roots found per speed)."""
    import warnings
    import qpmr
    sysm = WearLoopBatch(model, V)
    N = sysm.D + sysm.Q                       # det A = e^(-2 pi s)*N(s) - D(s), N = D + Q
    delays = np.array([0.0, 2 * math.pi])
    counts = []
    t0 = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for i in range(V.size):
            roots, _ = qpmr.qpmr(np.array([-sysm.D[i], N[i]]), delays, region=REGION)
            counts.append(len(roots))
    return time.perf_counter() - t0, np.array(counts)


def main():
    V = speed_grid(10.0, 130.0, 0.1)
    tmp = tempfile.mkdtemp()
    for preset in ("thesis-tyre", "thesis-quarter-car"):
        m = load_preset(preset)
        stability_map(m, 10, 130, kmax=KMAX, progress=False)          # warm-up
        t0 = time.perf_counter()
        reps = 5
        for _ in range(reps):
            mp = stability_map(m, 10, 130, kmax=KMAX, progress=False)
        t_lib = (time.perf_counter() - t0) / reps
        cmd = [sys.executable, "-m", "stability.cli.map", "--preset", preset, "--kmax", str(KMAX),
               "--json", os.path.join(tmp, "m.json"), "--out", os.path.join(tmp, "m.png"), "--quiet"]
        t0 = time.perf_counter()
        code = subprocess.run(cmd, env={**os.environ, "MPLBACKEND": "Agg"}).returncode
        t_cmd = time.perf_counter() - t0
        line = (f"{preset:20s} library map {t_lib:.3f} s ({V.size} speeds x k = 1..{KMAX}, "
                f"{len(mp.bands)} bands, failed {len(mp.failed_velocities)}, uncertified "
                f"{mp.uncertified}); command {t_cmd:.2f} s (exit {code})")
        try:
            t_q, counts = qpmr_map(m, V)
        except ImportError:
            print(line + "; QPmR: skipped (pip install '.[bench]')")
            continue
        print(line + f"; QPmR {t_q:.2f} s (roots per speed {counts.min()}..{counts.max()}): "
              f"library {t_q / t_lib:.0f}x, command {t_q / t_cmd:.1f}x faster")


if __name__ == "__main__":
    main()
