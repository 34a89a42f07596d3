"""Benchmark: stability.delay.delay_roots against QPmR (``qpmr`` 0.1.0) on published problems.

Per problem: roots found by delay_roots (with multiplicity), the argument-principle count,
complete / certified, wall time; QPmR's roots and time on the same quasi-polynomial and
region in the same run, and how the two lists agree (a QPmR root "matches" when one of ours
lies within 1e-8 relative; "QPmR only" roots are checked by an mpmath residual, so a
spurious QPmR root is told apart from one we missed).

Matrix problems are given to QPmR as the expanded quasi-polynomial (stability.delay.spectrum
.expand, exact for these small cases).  Run:  python benchmarks/bench_delay.py  (~2 min).
``--only SUBSTR`` runs the problems whose name contains SUBSTR (e.g. ``--only 32x32``).
"""
from __future__ import annotations

import logging
import math
import time
import warnings

import mpmath
import numpy as np
from numpy.polynomial import polynomial as P

from stability.delay import DelayProblem, delay_roots
from stability.delay.evaluate import MpFunction
from stability.delay.spectrum import expand

REL = 1e-8          # agreement tolerance (relative to 1 + |s|)


def _times(Q, lin=(0, 1)):
    """Q(s) * (s + e^(-s)) as QPmR rows."""
    rows = np.zeros((2, Q.size + 1))
    rows[0, 1:] = Q
    rows[1, :Q.size] = Q
    return rows, np.array([0.0, 1.0])


def problems():
    from qpmr.quasipoly import examples as ex
    out = []

    def qp(name, cd, region, note):
        c, d = cd
        out.append((name, DelayProblem.from_quasipolynomial(c, d),
                    (np.asarray(c, float), np.asarray(d, float)),
                    region, note))

    qp("QPmR ex.1: s + e^-s", ex.vyhlidal2014qpmr_01(), (-10, 2, 0, 300), "Vyhlidal & Zitek 2009")
    qp("QPmR ex.2: retarded, 9 delays", ex.vyhlidal2014qpmr_02(), (-10, 2, 0, 40), "Vyhlidal & Zitek 2009")
    qp("QPmR ex.3: neutral, 5 delays, >500 roots", ex.vyhlidal2014qpmr_03(), (-6, 2, 0, 1000),
       "Vyhlidal & Zitek 2009")
    qp("Mazanti 2021: 6-root cluster", ex.mazanti2021multiplicity(), (-10, 5, -1, 50),
       "multiplicity-6 design, split by rounding within 0.025")
    qp("Appeltans 2023 ex.2.6: neutral", ex.appeltans2023analysis("2.6"), (-10, 2, 0, 100),
       "two delays")
    qp("QPmR ndiff_01: neutral difference eq.", ex.ndiff_01(), (-3, 3, 0, 100),
       "6 non-commensurate delays")
    qp("Triple root -1, doubles 0.5+-2j", _times(P.polymul(P.polyfromroots([-1, -1, -1]),
                                                          P.polypow([4.25, -1, 1], 2)).real),
       (-5, 2, 0.1, 60), "(s+1)^3 (s^2-s+4.25)^2 (s+e^-s)")
    qp("Near-double roots 2e-8 apart", _times(P.polyfromroots([-0.5, -0.5 + 2e-8])), (-5, 2, -30, 30),
       "(s+0.5)(s+0.5-2e-8)(s+e^-s)")
    qp("Neutral chain on the imaginary axis", ([[1], [1]], [0, 1]), (-1, 1, 0.5, 200), "1 + e^-s")
    w = ex.vyhlidal2014qpmr_01()
    x0 = -0.3181315052047641 + 1e-3        # the principal root of s + e^-s, 1e-3 inside the left edge
    qp("Roots 1e-3 from the edge", w, (x0 - 8, x0, 1e-3 + 1.3372357014306895, 120), "s + e^-s")

    # the wear loop (docs/theory/tyre-models.rst) at 100 km/h: a neutral chain with Re s ~ 1e-6
    import stability
    m = stability.load_preset("thesis-tyre")
    V = 100.0
    Om = V / 3.6 / m.r
    Pc = np.array([m.cb + m.cr, m.kb * Om, m.mb * Om ** 2])
    rows = np.zeros((2, 3))
    rows[0] = -Pc
    rows[1] = (1 - m.cwear) * Pc
    rows[1, 0] += m.cwear * m.cr
    qp("Wear loop, thesis tyre, 100 km/h", (rows, [0, 2 * np.pi]), (-0.05, 0.01, 0.5, 10.5),
       "chain roots Re s ~ 1e-6, one unstable")

    # NLEVP time_delay (Jarlebring 2011): double non-semisimple root 3*pi*j (split by rounding)
    pi = math.pi
    a = [2 * (65 * pi + 32) / (5 * (8 + 5 * pi)), 9 * pi ** 2 * (13 + 5 * pi) / (8 + 5 * pi),
         324 * pi ** 2 * (5 * pi + 4) / (5 * (8 + 5 * pi))]
    b = [(260 * pi + 128 + 225 * pi ** 2) / (10 * (8 + 5 * pi)), 45 * pi ** 2 / (8 + 5 * pi),
         81 * pi ** 2 * (40 * pi + 32 + 25 * pi ** 2) / (10 * (8 + 5 * pi))]
    A0 = np.array([[0, 1, 0], [0, 0, 1], [-a[2], -a[1], -a[0]]])
    A1 = np.array([[0, 0, 0], [0, 0, 0], [-b[2], -b[1], -b[0]]])
    pm = DelayProblem.from_state_space(A0, [A1], [1.0])
    out.append(("NLEVP time_delay (3x3, root 3*pi*j)", pm, _expanded(pm), (-8, 2, 0.5, 60),
                "Jarlebring & Michiels 2010"))
    pm = DelayProblem.from_state_space(-np.array([[5, -1], [-2, 6]]), [-np.array([[2, -1], [-4, 1]])], [1.0])
    out.append(("NLEVP time_delay2 (2x2)", pm, _expanded(pm), (-10, 2, 0, 100),
                "Michiels & Niculescu 2007"))
    rng = np.random.default_rng(1)
    A0 = -1.5 * np.eye(10) + rng.normal(scale=0.3, size=(10, 10))
    As = [rng.normal(scale=0.3, size=(10, 10)) for _ in range(3)]
    out.append(("10x10 state space, 3 delays", DelayProblem.from_state_space(A0, As, [1.0, 2.3, 3.7]),
                None, (-3, 1, 0, 30), "QPmR takes scalar quasi-polynomials only"))
    # issue 18: a 32 x 32 system with three delays (minutes before batched LU and
    # mixed-precision refinement; seconds now)
    A0 = -1.5 * np.eye(32) + rng.normal(scale=0.3, size=(32, 32))
    As = [rng.normal(scale=0.3, size=(32, 32)) for _ in range(3)]
    out.append(("32x32 state space, 3 delays", DelayProblem.from_state_space(A0, As, [1.0, 2.3, 3.7]),
                None, (-3, 1, -2, 2), "QPmR takes scalar quasi-polynomials only"))
    return out


def _expanded(pm):
    lam, C, _ = expand(pm)
    return C.real, lam


def _qpmr(cd, region):
    import qpmr
    if cd is None:
        return None, float("nan")
    t = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            z, _ = qpmr.qpmr(cd[0], cd[1], region=list(region))
        except Exception:            # noqa: BLE001 -- a baseline failure is reported, not fatal
            z = None
    dt = time.perf_counter() - t
    return (np.zeros(0) if z is None else np.asarray(z)), dt


def _is_root(problem, z):
    """mpmath residual test of a candidate: Newton at 40 digits stays within 1e-8 relative."""
    f = MpFunction(problem, 40)
    r, step = f.newton(z, 1, steps=30)
    with mpmath.workdps(40):
        return abs(complex(r) - z) < REL * (1 + abs(z)) and step < 1e-20 * (1 + abs(z))


def main(argv=None):
    import argparse
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", help="run only the problems whose name contains this")
    args = ap.parse_args(argv)
    logging.getLogger("qpmr").setLevel(logging.ERROR)
    head = (f"{'problem':42s} {'kind':8s} {'found':>6s} {'count':>6s} {'compl':>5s} {'cert':>9s} "
            f"{'t [s]':>7s} | {'QPmR':>5s} {'t [s]':>7s} {'match':>5s} {'Q only':>6s} "
            f"{'(spur.)':>7s} {'Q miss':>6s} {'t ratio':>8s}")
    print(head)
    print("-" * len(head))
    tot_ours = tot_q = 0.0
    for name, prob, cd, region, _note in problems():
        if args.only and args.only not in name:
            continue
        t = time.perf_counter()
        r = delay_roots(prob, region, force=True)
        dt = time.perf_counter() - t
        q, dq = _qpmr(cd, r.region)
        line = (f"{name:42s} {r.kind:8s} {r.found:6d} {r.count:6d} {r.complete!s:>5s} "
                f"{int(r.certified.sum()):4d}/{r.roots.size:<4d} {dt:7.2f} | ")
        tot_ours += dt
        if q is None:
            print(line + "  n/a")
            continue
        tot_q += dq
        ins = (r.roots.real > r.region[0]) & (r.roots.real < r.region[1]) & \
              (r.roots.imag > r.region[2]) & (r.roots.imag < r.region[3])
        ours = r.roots[ins]
        if q.size:
            d = np.array([np.min(np.abs(ours - z)) / (1 + abs(z)) if ours.size else np.inf for z in q])
            matched = d < REL
        else:
            matched = np.zeros(0, bool)
        q_only = q[~matched]
        spurious = sum(not _is_root(prob, complex(z)) for z in q_only[:50])
        missed = int(sum(np.min(np.abs(q - z)) / (1 + abs(z)) >= REL if q.size else True for z in ours))
        print(line + f"{q.size:5d} {dq:7.2f} {int(matched.sum()):5d} {q_only.size:6d} {spurious:7d} "
              f"{missed:6d} {dq / dt:8.2f}")
    print("-" * len(head))
    print(f"total time: delay_roots {tot_ours:.1f} s, QPmR {tot_q:.1f} s (problems QPmR can take)")
    print("found/count: zeros with multiplicity in the region / argument-principle count; "
          "cert: roots with a proven disc; match: QPmR roots within 1e-8 of one of ours; "
          "Q only: QPmR roots not in our list, (spur.): of which not a root by an mpmath "
          "Newton check; Q miss: our roots QPmR did not report; t ratio: QPmR time / ours.")


if __name__ == "__main__":
    main()
