"""Roots benchmark: speed of the full certified sweep, accuracy against mpmath, baselines.

Prints: time for all roots k = 1..30 at 1201 speeds (10-130 km/h, step 0.1) with the
completeness check and certification; the largest difference to an independent
40-digit mpmath solve; and the ratio to two baselines run here on the same subset
of speeds: mpmath.findroot on det A per root, and cxroots (if installed).

Run:  python benchmarks/bench_roots.py
"""
import contextlib
import io
import os
import sys
import time

import mpmath
import numpy as np

from stability import load_preset
from stability.roots import find_roots

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir, "tests"))
import independent as ind  # noqa: E402  (the tests' oracle: det A written out from the matrices)

KMAX = 30
V = np.round(np.arange(10, 130.0001, 0.1), 10)


def best_of(fn, n=3):
    best = np.inf
    for _ in range(n):
        t = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t)
    return best, out


def main():
    for name in ("thesis-tyre", "thesis-quarter-car"):
        m = load_preset(name)
        t_full, r = best_of(lambda: find_roots(m, V, kmax=KMAX))
        nroots = V.size * KMAX
        print(f"\n== {name}: {V.size} speeds x k = 1..{KMAX}")
        print(f"full sweep (Newton + completeness check + certification): {t_full:.3f} s, "
              f"{nroots / t_full:,.0f} roots/s; failed {int(r.failed.sum())}, "
              f"uncertified {r.uncertified}, mean contour points/speed {r.contour_points.mean():.0f}")

        sub = V[::60]                      # 21 speeds, 10..130 km/h
        t_sub, rs = best_of(lambda: find_roots(m, sub, kmax=KMAX))
        # accuracy and the mpmath baseline: mpmath.findroot on det A per root, 40 digits
        t0 = time.perf_counter()
        worst = 0.0
        for i, v in enumerate(sub):
            for k in range(1, KMAX + 1):
                z, _ = ind.det_root(m, v, complex(rs.chain[i, k]), dps=40, C=float(m.cwear))
                worst = max(worst, abs(complex(z) - complex(rs.chain[i, k])))
        t_mp = time.perf_counter() - t0
        print(f"accuracy: max |s_double - s_mpmath40| over {sub.size} speeds x {KMAX} roots = {worst:.2e}")
        print(f"subset of {sub.size} speeds: this package {t_sub:.4f} s; mpmath.findroot per root "
              f"{t_mp:.2f} s  (ratio {t_mp / t_sub:,.0f}x)")
        cxroots_baseline(m, sub[0], t_sub / sub.size)


def _cxroots_worker(name, v, kmax, queue):
    import cxroots
    m = load_preset(name) if isinstance(name, str) else name
    f = lambda s: complex(ind.det_A(m, v, mpmath.mpc(s), C=float(m.cwear)))
    rect = cxroots.Rectangle([-0.05, 0.2], [0.5, kmax + 0.5])
    t0 = time.perf_counter()
    try:
        with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
            res = rect.roots(f, int_abs_tol=0.1)
        queue.put((time.perf_counter() - t0, len(res.roots), ""))
    except Exception as exc:       # cxroots gives up on roots this close to its subdivisions
        queue.put((time.perf_counter() - t0, 0, f"{type(exc).__name__}: {str(exc).splitlines()[0]}"))


def cxroots_baseline(model, v, t_ours_per_speed, kmax=5, limit=300.0):
    """cxroots on the rectangle holding the roots k = 1..kmax at one speed, in a subprocess."""
    try:
        import cxroots  # noqa: F401
    except ImportError:
        print("cxroots not installed (pip install '.[bench]'): baseline skipped")
        return
    import multiprocessing as mproc
    q = mproc.Queue()
    p = mproc.Process(target=_cxroots_worker, args=(model.name, v, kmax, q))
    p.start()
    p.join(limit)
    if p.is_alive():
        p.terminate()
        print(f"cxroots, k = 1..{kmax} at {v} km/h: no answer within {limit:.0f} s "
              f"(ratio > {limit / t_ours_per_speed:,.0f}x to this package's time per speed for k = 1..30)")
        return
    t_cx, n, err = q.get()
    if err:
        print(f"cxroots, k = 1..{kmax} at {v} km/h: failed after {t_cx:.1f} s ({err}); "
              f"ratio > {t_cx / t_ours_per_speed:,.0f}x to this package's time per speed for k = 1..30")
        return
    print(f"cxroots, k = 1..{kmax} at {v} km/h: {t_cx:.1f} s, {n} roots "
          f"(ratio {t_cx / t_ours_per_speed:,.0f}x to this package's time per speed for k = 1..30)")


if __name__ == "__main__":
    main()
