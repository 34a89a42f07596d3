"""Roots benchmark: speed of the full certified sweep, accuracy against mpmath, baselines.

Prints: time for all roots k = 1..30 at 1201 speeds (10-130 km/h, step 0.1) with the
completeness check and certification; the largest difference to an independent
40-digit mpmath solve; and the ratio to two baselines run here on the same subset
of speeds: mpmath.findroot on det A per root, and cxroots (if installed).

Run:  python benchmarks/bench_roots.py
"""
import time

import mpmath
import numpy as np

from stability import load_preset
from stability.reference import det_A_mp, reference_root
from stability.roots import find_roots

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
                z, _ = reference_root(m, v, complex(rs.chain[i, k]), dps=40)
                worst = max(worst, abs(complex(z) - complex(rs.chain[i, k])))
        t_mp = time.perf_counter() - t0
        print(f"accuracy: max |s_double - s_mpmath40| over {sub.size} speeds x {KMAX} roots = {worst:.2e}")
        print(f"subset of {sub.size} speeds: this package {t_sub:.4f} s; mpmath.findroot per root "
              f"{t_mp:.2f} s  (ratio {t_mp / t_sub:,.0f}x)")
        try:
            import cxroots
        except ImportError:
            print("cxroots not installed (pip install '.[bench]'): baseline skipped")
            continue
        few = sub[:3]
        t0 = time.perf_counter()
        found = 0
        for v in few:
            f = lambda s: complex(det_A_mp(m, v, mpmath.mpc(s)))
            rect = cxroots.Rectangle([-0.05, 0.2], [0.5, KMAX + 0.5])
            try:
                res = rect.roots(f, guess_roots_symmetry=None, int_abs_tol=0.1)
                found += len(res.roots)
            except Exception as exc:                # cxroots may give up on this function
                print(f"cxroots at {v} km/h: {type(exc).__name__}: {exc}")
        t_cx = time.perf_counter() - t0
        t_few = t_sub * few.size / sub.size
        print(f"cxroots on {few.size} speeds: {t_cx:.1f} s, {found} roots "
              f"(ratio {t_cx / t_few:,.0f}x to this package on the same speeds)")


if __name__ == "__main__":
    main()
