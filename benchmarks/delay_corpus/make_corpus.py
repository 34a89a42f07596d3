"""Build the delay-system corpus: one JSON file per problem with complete reference roots.

Run:  python benchmarks/delay_corpus/make_corpus.py [NAME ...]   (a few minutes in all)

Every reference list is computed here, independently of the engine under test
(stability.delay): closed forms (Lambert W for every branch, products of known factors,
commensurate difference equations via their polynomial in z = e^(-s)) polished in mpmath
against the determinant of the stored (double) data, or the mpmath search of refsolve.py.
Every list is checked against an argument-principle count on the region boundary.
"""
from __future__ import annotations

import json
import math
import sys
import time
from pathlib import Path

import mpmath
import numpy as np
from numpy.polynomial import polynomial as P

sys.path.insert(0, str(Path(__file__).resolve().parent))
import refsolve as rs  # noqa: E402

HERE = Path(__file__).resolve().parent
DPS = rs.DPS


# ------------------------------------------------------------------- builders
def scalar(rows, delays):
    """QPmR rows (ascending coefficients per delay) -> matrices list (1 x 1)."""
    return [float(t) for t in delays], [[[_clean(r)]] for r in rows]


def _clean(r):
    r = [float(x) for x in np.asarray(r, float)]
    while len(r) > 1 and r[-1] == 0.0:
        r.pop()
    return r


def state_space(A0, As, taus):
    """x' = A0 x + sum A_i x(t - tau_i): M(s) = sI - A0 - sum A_i e^(-tau_i s)."""
    A0 = np.asarray(A0, float)
    n = A0.shape[0]
    m0 = [[[-A0[r, c], 1.0 if r == c else 0.0] for c in range(n)] for r in range(n)]
    mats = [m0]
    for A in As:
        A = np.asarray(A, float)
        mats.append([[[-A[r, c]] for c in range(n)] for r in range(n)])
    return [0.0] + [float(t) for t in taus], mats


def lambert_roots(a, b, tau, rect, kmax=2000):
    """Roots of s - a - b e^(-tau s) in rect: s = a + W_k(b tau e^(-a tau))/tau, all k."""
    out = []
    with mpmath.workdps(DPS):
        a_, b_, t_ = mpmath.mpf(a), mpmath.mpf(b), mpmath.mpf(tau)
        z = b_ * t_ * mpmath.exp(-a_ * t_)
        for k in range(-kmax, kmax + 1):
            s = a_ + mpmath.lambertw(z, k) / t_
            out.append(complex(s))
    return [s for s in out if rs.inside(s, rect)]


def difference_roots(zpoly, tau, rect, kmax=3000):
    """Roots of sum_j c_j e^(-j tau s) (zpoly ascending in z = e^(-tau s)): s = -(log z_m + 2 pi i k)/tau."""
    out = []
    with mpmath.workdps(DPS):
        zs = mpmath.polyroots([mpmath.mpf(c) for c in reversed(zpoly)], maxsteps=200, extraprec=200)
        t_ = mpmath.mpf(tau)
        for zm in zs:
            for k in range(-kmax, kmax + 1):
                out.append(complex(-(mpmath.log(zm) + 2j * mpmath.pi * k) / t_))
    return [s for s in out if rs.inside(s, rect)]


def poly_roots_exact(coefs):
    """Roots of a polynomial with the stored double coefficients (ascending), mpmath."""
    with mpmath.workdps(DPS):
        return [complex(r) for r in mpmath.polyroots([mpmath.mpf(c) for c in reversed(coefs)],
                                                      maxsteps=200, extraprec=300)]


# ------------------------------------------------------------------- problems
PROBLEMS = {}


def problem(fn):
    PROBLEMS[fn.__name__] = fn
    return fn


def lam_problem(name, source, a, b, tau, rect, note=""):
    d, m = scalar([[-a, 1.0], [-b]], [0.0, tau])
    roots = lambert_roots(a, b, tau, rect)
    return dict(name=name, source=source, delays=d, matrices=m, region=list(rect),
                roots=roots, mult=[1] * len(roots), polish=True,
                how=f"closed form: s = a + W_k(b tau e^(-a tau))/tau over all branches k "
                    f"(mpmath.lambertw, {DPS} digits), polished by mpmath.findroot on the stored "
                    f"data; count by the argument principle on the boundary. {note}")


@problem
def qpmr_ex1_s_plus_exp():
    return lam_problem("QPmR example 1: s + e^(-s)",
                       "Vyhlidal & Zitek 2009 (QPmR), qpmr.quasipoly.examples.vyhlidal2014qpmr_01",
                       0.0, -1.0, 1.0, (-10, 2, -300, 300))


@problem
def lambert_over_500_roots():
    return lam_problem("x' = -0.5 x - 1.2 x(t-2): over 500 roots",
                       "Lambert-W closed form (Asl & Ulsoy 2003; Jarlebring 2008)",
                       -0.5, -1.2, 2.0, (-6, 1, -800, 800))


def _axis_a(target_re):
    # s - a + e^(-tau s), tau = pi/2: a = 0 puts roots at +-i exactly; Re ds/da = 1/(1 + tau^2)
    tau = math.pi / 2
    with mpmath.workdps(DPS):
        def re_of(a):
            return (a + mpmath.lambertw(-mpmath.mpf(tau) * mpmath.exp(-a * tau), 0) / tau).real - target_re
        a = mpmath.findroot(re_of, target_re * (1 + tau ** 2))
    return float(a), tau


@problem
def axis_root_plus_1e9():
    a, tau = _axis_a(1e-9)
    return lam_problem("x' = a x - x(t - pi/2), a ~ 3.5e-9: root pair Re s = +1e-9 (unstable)",
                       "Lambert-W closed form; crossing of x' = -x(t - pi/2) at s = +-i "
                       "(Hayes 1950 stability boundary)", a, -1.0, tau, (-8, 1, -60, 60),
                       note="The principal pair has Re s = +1.0e-9 (sign must come out positive).")


@problem
def axis_root_minus_1e9():
    a, tau = _axis_a(-1e-9)
    return lam_problem("x' = a x - x(t - pi/2), a ~ -3.5e-9: root pair Re s = -1e-9 (stable)",
                       "Lambert-W closed form; Hayes 1950 stability boundary", a, -1.0, tau,
                       (-8, 1, -60, 60), note="The principal pair has Re s = -1.0e-9.")


@problem
def edge_1e3():
    # roots of s + e^-s: W_k(-1); put edges 1e-3 from four of them
    with mpmath.workdps(DPS):
        r = [complex(mpmath.lambertw(-1, k)) for k in range(0, 8)]
    rect = (r[4].real - 1e-3, r[0].real + 1e-3, -r[3].imag + 1e-3, r[4].imag + 1e-3)
    p = lam_problem("s + e^(-s), edges 1e-3 from roots",
                    "QPmR example 1 (Vyhlidal & Zitek 2009) in a rectangle whose four edges pass 1e-3 "
                    "from roots: W_0 (inside, right edge), conj W_3 (outside, bottom edge), "
                    "W_4 (inside, 1e-3 from the top-left corner)",
                    0.0, -1.0, 1.0, rect)
    return p


def similarity(n, seed):
    rng = np.random.default_rng(seed)
    T = np.eye(n) + 0.4 * rng.normal(size=(n, n))
    return T, np.linalg.inv(T)


@problem
def lambert_10x10_one_delay():
    n = 10
    a = np.array([-1.0, -0.5, -2.0, 0.2, -1.5, -0.8, -3.0, 0.1, -0.3, -1.1])
    b = np.array([-1.0, -2.0, 0.5, -0.6, -1.8, 1.2, -2.5, -0.9, -0.4, 0.7])
    T, Ti = similarity(n, 7)
    A0 = T @ np.diag(a) @ Ti
    A1 = T @ np.diag(b) @ Ti
    d, m = state_space(A0, [A1], [1.0])
    rect = (-4, 2, -30, 30)
    roots = []
    for aj, bj in zip(a, b):
        roots += lambert_roots(aj, bj, 1.0, rect)
    return dict(name="10x10 state space T diag(a) T^-1, T diag(b) T^-1, one delay",
                source="constructed: decoupled scalar DDEs x' = a_j x + b_j x(t-1) (Lambert W) mixed by "
                       "a random similarity T (seed 7); like NEP-PACK dep0 but with known spectrum",
                delays=d, matrices=m, region=list(rect), roots=roots, mult=[1] * len(roots), polish=True,
                how="closed form per decoupled factor (all Lambert-W branches); the stored A0, A1 are "
                    "rounded, so each root is polished by mpmath.findroot on mpmath.det(sI - A0 - A1 "
                    "e^-s) of the stored matrices; boundary count with numpy det.")


@problem
def lambert_10x10_ten_delays():
    n = 10
    a = np.array([-1.0, -0.5, -2.0, 0.2, -1.5, -0.8, -3.0, 0.1, -0.3, -1.1])
    b = np.array([-1.0, -2.0, 0.5, -0.6, -1.8, 1.2, -2.5, -0.9, -0.4, 0.7])
    taus = [0.5 + 0.3 * math.sqrt(j + 2) for j in range(n)]
    T, Ti = similarity(n, 11)
    A0 = T @ np.diag(a) @ Ti
    As = []
    for j in range(n):
        D = np.zeros((n, n))
        D[j, j] = b[j]
        As.append(T @ D @ Ti)
    d, m = state_space(A0, As, taus)
    rect = (-3, 1.5, -20, 20)
    roots = []
    for j in range(n):
        roots += lambert_roots(a[j], b[j], taus[j], rect)
    return dict(name="10x10 state space, 10 non-commensurate delays (known spectrum)",
                source="constructed: x_j' = a_j x_j + b_j x_j(t - tau_j), tau_j = 0.5 + 0.3 sqrt(j+2), "
                       "mixed by a random similarity T (seed 11)",
                delays=d, matrices=m, region=list(rect), roots=roots, mult=[1] * len(roots), polish=True,
                how="closed form per decoupled factor (Lambert W, all branches), polished by "
                    "mpmath.findroot on mpmath.det of the stored 10x10 matrix; boundary count.")


@problem
def lambert_4x4_two_delays():
    n = 4
    a = np.array([-1.0, 0.3, -2.0, -0.5])
    b = np.array([-1.5, -1.0, 1.0, -2.0])
    taus = [1.0, math.sqrt(3.0)]
    T, Ti = similarity(n, 3)
    A0 = T @ np.diag(a) @ Ti
    A1 = T @ np.diag([b[0], b[1], 0, 0]) @ Ti
    A2 = T @ np.diag([0, 0, b[2], b[3]]) @ Ti
    d, m = state_space(A0, [A1, A2], taus)
    rect = (-5, 2, -40, 40)
    roots = []
    for j in range(n):
        roots += lambert_roots(a[j], b[j], taus[j // 2], rect)
    return dict(name="4x4 state space, delays 1 and sqrt3 (known spectrum)",
                source="constructed: four scalar Lambert-W DDEs mixed by a random similarity (seed 3)",
                delays=d, matrices=m, region=list(rect), roots=roots, mult=[1] * len(roots), polish=True,
                how="closed form per factor (Lambert W), polished by mpmath.findroot on mpmath.det of the "
                    "stored matrix; boundary count.")


# ---- products of known factors (multiple roots)
@problem
def triple_and_double_roots():
    Q = P.polymul(P.polypow([1.0, 1.0], 3), P.polypow([4.25, -1.0, 1.0], 2))    # exact in double
    rows = [np.concatenate([[0.0], Q]), Q]
    d, m = scalar(rows, [0.0, 1.0])
    rect = (-5, 2, -60, 60)
    lam = lambert_roots(0.0, -1.0, 1.0, rect)
    roots = [complex(-1, 0), complex(0.5, 2), complex(0.5, -2)] + lam
    mult = [3, 2, 2] + [1] * len(lam)
    return dict(name="(s+1)^3 (s^2 - s + 4.25)^2 (s + e^-s): exact triple and double roots",
                source="product of known factors (QPmR multiplicity tests, Vyhlidal & Zitek 2009 sec. 4)",
                delays=d, matrices=m, region=list(rect), roots=roots, mult=mult, polish=False,
                how="exact: integer/dyadic coefficients, so f is exactly the product; -1 (x3), 0.5+-2j (x2), "
                    "Lambert W_k(-1) (simple, mpmath.lambertw); boundary count = sum of multiplicities.")


@problem
def cube_of_lambert_triple_chain():
    # (s + e^-s)^3 = s^3 + 3 s^2 e^-s + 3 s e^-2s + e^-3s: every root triple
    d = [0.0, 1.0, 2.0, 3.0]
    m = [[[[0, 0, 0, 1.0]]], [[[0, 0, 3.0]]], [[[0, 3.0]]], [[[1.0]]]]
    rect = (-5, 1, -40, 40)
    lam = lambert_roots(0.0, -1.0, 1.0, rect)
    return dict(name="(s + e^-s)^3: a chain of exact triple roots",
                source="product of known factors (cube of QPmR example 1)",
                delays=d, matrices=m, region=list(rect), roots=lam, mult=[3] * len(lam), polish=False,
                how="exact: integer coefficients, f = (s + e^-s)^3; roots W_k(-1) (mpmath.lambertw, all "
                    "branches) each of multiplicity 3; boundary count.")


@problem
def near_double_2e8():
    r1, r2 = -0.5, -0.5 + 2e-8
    q = [r1 * r2, -(r1 + r2), 1.0]                   # stored doubles
    rows = [np.concatenate([[0.0], q]), q]
    d, m = scalar(rows, [0.0, 1.0])
    rect = (-5, 2, -40, 40)
    lam = lambert_roots(0.0, -1.0, 1.0, rect)
    quad = poly_roots_exact(q)
    roots = quad + lam
    return dict(name="(s+0.5)(s+0.5-2e-8)(s + e^-s): near-double roots 2e-8 apart",
                source="product of known factors (near-multiple root test)",
                delays=d, matrices=m, region=list(rect), roots=roots, mult=[1] * len(roots), polish=False,
                how="exact: f = q(s)(s + e^-s) with q the stored double quadratic; its two roots (2e-8 "
                    "apart) by mpmath.polyroots of the stored coefficients at 40 digits; Lambert W_k(-1); "
                    "boundary count.")


@problem
def jordan_double_lambert_2x2():
    # [[s + 0.5 + e^(-1.5 s), 1], [0, s + 0.5 + e^(-1.5 s)]]: non-semisimple double roots
    d = [0.0, 1.5]
    m0 = [[[0.5, 1.0], [1.0]], [[0.0], [0.5, 1.0]]]
    m1 = [[[1.0], [0.0]], [[0.0], [1.0]]]
    rect = (-6, 2, -30, 30)
    lam = lambert_roots(-0.5, -1.0, 1.5, rect)
    return dict(name="2x2 Jordan block of s + 0.5 + e^(-1.5 s): double roots",
                source="product of known factors (non-semisimple, cf. Jarlebring 2012 dep_double)",
                delays=d, matrices=[m0, m1], region=list(rect), roots=lam, mult=[2] * len(lam),
                polish=False,
                how="exact: det = (s + 0.5 + e^(-1.5 s))^2; Lambert W roots each of multiplicity 2; "
                    "boundary count.")


# ---- neutral
@problem
def neutral_1_plus_exp_axis_chain():
    d, m = scalar([[1.0], [1.0]], [0.0, 1.0])
    rect = (-1, 1, -100, 100)
    roots = difference_roots([1.0, 1.0], 1.0, rect)
    return dict(name="1 + e^(-s): neutral chain exactly on the imaginary axis",
                source="difference operator 1 + e^(-s) (Hale & Verduyn Lunel 1993, neutral examples)",
                delays=d, matrices=m, region=list(rect), roots=roots, mult=[1] * len(roots), polish=False,
                how="exact: s = i(2k+1)pi, all on the imaginary axis; boundary count.")


@problem
def neutral_double_axis_chain():
    d, m = scalar([[1.0], [2.0], [1.0]], [0.0, 1.0, 2.0])
    rect = (-1, 1, -50, 50)
    roots = difference_roots([1.0, 1.0], 1.0, rect)
    return dict(name="(1 + e^(-s))^2: double roots on the imaginary axis",
                source="square of the difference operator 1 + e^(-s)",
                delays=d, matrices=m, region=list(rect), roots=roots, mult=[2] * len(roots), polish=False,
                how="exact: s = i(2k+1)pi each of multiplicity 2; boundary count.")


@problem
def neutral_chain_near_axis_1e3():
    # (s + 1)(1 + 0.999 e^-s) = 1 + s + 0.999 e^-s + 0.999 s e^-s
    d, m = scalar([[1.0, 1.0], [0.999, 0.999]], [0.0, 1.0])
    rect = (-2, 1, -100, 100)
    with mpmath.workdps(DPS):
        c = mpmath.mpf(0.999)
        roots = [complex(mpmath.log(c) + 1j * (2 * k + 1) * mpmath.pi) for k in range(-40, 40)]
    roots = [complex(-1.0)] + [z for z in roots if rs.inside(z, rect)]
    return dict(name="(s+1)(1 + 0.999 e^-s): neutral chain 1e-3 left of the axis",
                source="product of known factors (neutral, strongly stable difference operator)",
                delays=d, matrices=m, region=list(rect), roots=roots, mult=[1] * len(roots), polish=False,
                how="exact: s = -1 and s = ln(0.999) + i(2k+1)pi (0.999 the stored double); boundary count.")


@problem
def neutral_axis_chain_times_lambert():
    # (1 + e^-s)(s + e^-s) = s + e^-s + s e^-s + e^-2s
    d, m = scalar([[0.0, 1.0], [1.0, 1.0], [1.0]], [0.0, 1.0, 2.0])
    rect = (-6, 1, -80, 80)
    roots = difference_roots([1.0, 1.0], 1.0, rect) + lambert_roots(0.0, -1.0, 1.0, rect)
    return dict(name="(1 + e^-s)(s + e^-s): axis chain plus a retarded chain",
                source="product of known factors (neutral chain on the axis with QPmR example 1)",
                delays=d, matrices=m, region=list(rect), roots=roots, mult=[1] * len(roots), polish=False,
                how="exact: i(2k+1)pi and W_k(-1) (mpmath.lambertw); boundary count.")


# ---- published problems, mpmath search
def generic(name, source, d, m, rect, seeds=(), note="", deflate=(), **kw):
    prob = rs.Problem(d, m, deflate=deflate)
    roots, cnt = rs.solve(prob, rect, seeds=seeds, **kw)
    roots = list(deflate) + roots
    return dict(name=name, source=source, delays=d, matrices=m, region=list(rect), roots=roots,
                mult=[1] * len(roots), polish=False,
                how="mpmath search (refsolve.py): seeds from QPmR and grids, each polished by "
                    f"mpmath.findroot at {DPS} digits on f built from the stored data"
                    f"{' (mpmath.det)' if prob.n > 1 else ''}; region bisected until every "
                    "sub-rectangle's argument-principle count equals its roots; all simple "
                    f"(total count = number of distinct roots). {note}")


@problem
def qpmr_ex2_nine_delays():
    from qpmr.quasipoly import examples as ex
    co, de = ex.vyhlidal2014qpmr_02()
    d, m = scalar(co, de)
    return generic("QPmR example 2: retarded, 9 delays", "Vyhlidal & Zitek 2009, "
                   "qpmr.quasipoly.examples.vyhlidal2014qpmr_02", d, m, (-10, 2, -40, 40))


@problem
def qpmr_ex3_neutral_over_500():
    from qpmr.quasipoly import examples as ex
    co, de = ex.vyhlidal2014qpmr_03()
    d, m = scalar(co, de)
    return generic("QPmR example 3: neutral, 5 delays, over 500 roots", "Vyhlidal & Zitek 2009, "
                   "qpmr.quasipoly.examples.vyhlidal2014qpmr_03", d, m, (-6, 2, -1, 600), mesh=0.04)


@problem
def mazanti_six_root_cluster():
    from qpmr.quasipoly import examples as ex
    co, de = ex.mazanti2021multiplicity()
    d, m = scalar(co, de)
    prob = rs.Problem(d, m)
    # seeds: roots of the Taylor polynomial of f about the designed 6-fold root
    with mpmath.workdps(60):
        c0 = mpmath.mpf(-6.021)
        tay = mpmath.taylor(prob.f_mp, c0, 9)
        zs = mpmath.polyroots(list(reversed(tay)), maxsteps=400, extraprec=400)
    seeds = [complex(c0 + z) for z in zs]
    p = generic("Mazanti 2021: designed 6-fold root split into a cluster within 0.025",
                "Mazanti, Boussaada & Niculescu 2021, qpmr.quasipoly.examples.mazanti2021multiplicity",
                d, m, (-10, 5, -50, 50), seeds=seeds,
                note="Cluster seeds: roots of the degree-9 Taylor polynomial about -6.021 (mpmath.taylor, "
                     "60 digits); count of the cluster disc |s + 6.021| < 0.1 by mpmath argument principle.")
    k = rs.count_disc_mp(prob, -6.021, 0.1)
    inc = [z for z in p["roots"] if abs(z + 6.021) < 0.1]
    assert k == len(inc) == 6, (k, inc)
    return p


@problem
def appeltans_ex26_neutral():
    from qpmr.quasipoly import examples as ex
    co, de = ex.appeltans2023analysis("2.6")
    d, m = scalar(co, de)
    return generic("Appeltans 2023 ex. 2.6: neutral, delays 1 and 2", "Appeltans (2023), "
                   "qpmr.quasipoly.examples.appeltans2023analysis('2.6')", d, m, (-10, 2, -50, 50))


@problem
def qpmr_ndiff01_difference():
    from qpmr.quasipoly import examples as ex
    co, de = ex.ndiff_01()
    d, m = scalar(co, de)
    return generic("QPmR ndiff_01: difference equation, 5 non-commensurate delays",
                   "qpmr.quasipoly.examples.ndiff_01", d, m, (-3, 3, -50, 50), use_qpmr=False, mesh=0.01)


def jarlebring_dep_double():
    pi = math.pi
    den = 8 + 5 * pi
    a1 = 2 / 5 * (65 * pi + 32) / den
    a2 = 9 * pi ** 2 * (13 + 5 * pi) / den
    a3 = 324 / 5 * pi ** 2 * (5 * pi + 4) / den
    b1 = (260 * pi + 128 + 225 * pi ** 2) / (10 * den)
    b2 = 45 * pi ** 2 / den
    b3 = 81 * pi ** 2 * (40 * pi + 32 + 25 * pi ** 2) / (10 * den)
    A0 = [[0, 1, 0], [0, 0, 1], [-a3, -a2, -a1]]
    A1 = [[0, 0, 0], [0, 0, 0], [-b3, -b2, -b1]]
    return A0, A1


@problem
def nlevp_time_delay_dep_double():
    A0, A1 = jarlebring_dep_double()
    d, m = state_space(A0, [A1], [1.0])
    prob = rs.Problem(d, m)
    seeds = []
    for c in (3j * math.pi, -3j * math.pi):
        for k in range(8):
            seeds.append(c + 1e-5 * np.exp(2j * np.pi * k / 8))
    p = generic("NLEVP time_delay / NEP-PACK dep_double: 3x3, double non-semisimple root 3 pi i "
                "(split by rounding)",
                "Jarlebring 2012 (LAA), NLEVP 'time_delay', NEP-PACK nep_gallery('dep_double')",
                d, m, (-8, 2, -60, 60), seeds=seeds,
                note="The designed double root 3 pi i splits (stored doubles) into two simple roots; "
                     "their disc |s - 3 pi i| < 1e-3 counted by mpmath argument principle.")
    k = rs.count_disc_mp(prob, 3j * math.pi, 1e-3)
    inc = [z for z in p["roots"] if abs(z - 3j * math.pi) < 1e-3]
    assert k == len(inc) == 2, (k, inc)
    return p


@problem
def nlevp_neuron_dde():
    k, beta, a12, a21, taus, tau1, tau2 = 0.5, -1.0, 1.0, 2.5, 0.01, 1.0, 1.0
    A0 = -k * np.eye(2)
    d, m = state_space(A0, [beta * np.eye(2), [[0, a12], [0, 0]], [[0, 0], [a21, 0]]],
                       [taus, tau1, tau2])
    # merge the two equal delays tau1 = tau2
    d = d[:3]
    m = [m[0], m[1], [[m[2][r][c] if r == 0 else m[3][r][c] for c in range(2)] for r in range(2)]]
    return generic("NLEVP neuron_dde (default parameters): 2x2, delays 0.01 and 1",
                   "Shayer & Campbell 2000; NLEVP 'neuron_dde' default [0.5,-1,1,2.5,0.01,1,1]",
                   d, m, (-6, 2, -50, 50))


@problem
def ddebiftool_neuron_demo():
    kappa, beta, a12, a21, tau1, _tau2, taus = 0.5, -1.0, 1.0, 2.34, 0.2, 0.2, 1.5
    n = 2
    z = [0.0]
    m0 = [[[kappa, 1.0], z], [z, [kappa, 1.0]]]
    m02 = [[z, [-a12]], [[-a21], z]]          # tau1 = tau2 = 0.2
    ms = [[[-beta], z], [z, [-beta]]]
    del n
    return generic("DDE-BIFTOOL demo 1 (neuron) linearised at 0: 2x2, delays 0.2 and 1.5",
                   "DDE-BIFTOOL demos/neuron/demo1.m (Shayer & Campbell 2000), kappa=0.5, beta=-1, "
                   "a12=1, a21=2.34, tau1=tau2=0.2, taus=1.5",
                   [0.0, tau1, taus], [m0, m02, ms], (-5, 1, -40, 40))


@problem
def random_10x10_three_delays():
    rng = np.random.default_rng(1)
    A0 = -1.5 * np.eye(10) + rng.normal(scale=0.3, size=(10, 10))
    As = [rng.normal(scale=0.3, size=(10, 10)) for _ in range(3)]
    d, m = state_space(A0, As, [1.0, 2.3, 3.7])
    return generic("10x10 random state space, delays 1, 2.3, 3.7",
                   "constructed in the manner of NEP-PACK dep0 (random A_i), numpy seed 1",
                   d, m, (-3, 1, -15, 15), use_qpmr=False, mesh=0.02)


@problem
def neutral_3x3_state_space():
    # x'(t) - C x'(t-1) = A0 x + A1 x(t-1) + A2 x(t-sqrt2):
    # M(s) = s (I - C e^-s) - A0 - A1 e^-s - A2 e^(-sqrt2 s)
    C = np.array([[0.3, 0.1, 0.0], [-0.2, 0.4, 0.1], [0.0, 0.2, -0.5]])
    A0 = np.array([[-2.0, 1.0, 0.0], [0.5, -3.0, 1.0], [0.0, 1.0, -1.5]])
    A1 = np.array([[0.3, 0.0, 0.2], [0.0, -0.4, 0.0], [0.1, 0.0, 0.5]])
    A2 = np.array([[0.0, -0.5, 0.0], [0.2, 0.0, 0.0], [0.0, 0.0, -0.6]])
    n = 3
    m0 = [[[-A0[r, c], 1.0 if r == c else 0.0] for c in range(n)] for r in range(n)]
    m1 = [[[-A1[r, c], -C[r, c]] for c in range(n)] for r in range(n)]
    m2 = [[[-A2[r, c]] for c in range(n)] for r in range(n)]
    return generic("3x3 neutral state space, delays 1 and sqrt2 (rho(C) < 1)",
                   "constructed in the form of TDS-CONTROL's neutral systems (Appeltans & Michiels; "
                   "x' - C x'(t-1) = A0 x + A1 x(t-1) + A2 x(t-sqrt2))",
                   [0.0, 1.0, math.sqrt(2.0)], [m0, m1, m2], (-4, 1, -60, 60), mesh=0.02)


@problem
def neutral_chain_approaching_axis():
    # s (1 + e^-s) + 1: roots near i(2k+1)pi with Re s ~ -1/(2 w^2) -> 0 from the left
    d, m = scalar([[1.0, 1.0], [0.0, 1.0]], [0.0, 1.0])
    return generic("s(1 + e^-s) + 1: neutral chain approaching the imaginary axis (Re s ~ -1/(2 w^2))",
                   "neutral first-order example with a critical difference operator 1 + e^-s "
                   "(Hale & Verduyn Lunel 1993, ch. 9; Michiels & Niculescu 2007 sec. 1.2)",
                   d, m, (-2, 1, -300, 300), mesh=0.01)


@problem
def quintuple_root_times_lambert():
    Q = P.polypow([2.0, 1.0], 5)                    # (s + 2)^5, exact
    rows = [np.concatenate([[0.0], Q]), Q]
    d, m = scalar(rows, [0.0, 1.0])
    rect = (-5, 2, -50, 50)
    lam = lambert_roots(0.0, -1.0, 1.0, rect)
    return dict(name="(s + 2)^5 (s + e^-s): exact root of multiplicity 5",
                source="product of known factors (QPmR multiplicity tests)",
                delays=d, matrices=m, region=list(rect), roots=[complex(-2.0)] + lam,
                mult=[5] + [1] * len(lam), polish=False,
                how="exact: integer coefficients; -2 (x5) and W_k(-1); boundary count.")


@problem
def yuksel_distributed_delay():
    from qpmr.quasipoly import examples as ex
    co, de = ex.yuksel2023distributed()
    d, m = scalar(co, de)
    # f(0) = 0 exactly (every row starts with 0); f(s)/s has a second zero ~1e-15 (the s-coefficients
    # cancel to ~1e-18 relative in the stored doubles): both found in mpmath and divided out first
    prob = rs.Problem(d, m)
    with mpmath.workdps(80):
        r2 = mpmath.findroot(lambda s: prob.f_mp(s) / s, mpmath.mpf("1e-15"), tol=mpmath.mpf(10) ** -70)
    r2 = complex(r2)
    return generic("Yuksel 2023 distributed-delay controller: 120 delays (QPmR example)",
                   "Yuksel et al. 2023 (MSSP 197:110364), qpmr.quasipoly.examples.yuksel2023distributed",
                   d, m, (-12, 1, -0.1, 100), use_qpmr=False, mesh=0.02, deflate=[0j, r2],
                   note=f"s = 0 (exact) and s = {r2.real:.3e} (mpmath, 80 digits, on f(s)/s) are divided out "
                        "before the search.")


@problem
def nearly_equal_delays():
    # s + 0.5 e^-s + 0.5 e^(-(1 + 1e-9) s): two delays 1e-9 apart
    d, m = scalar([[0.0, 1.0], [0.5], [0.5]], [0.0, 1.0, 1.0 + 1e-9])
    return generic("s + 0.5 e^-s + 0.5 e^(-(1+1e-9) s): two delays 1e-9 apart",
                   "perturbation of QPmR example 1 (nearly commensurate delays)",
                   d, m, (-6, 1, -100, 100), mesh=0.02,
                   seeds=lambert_roots(0.0, -1.0, 1.0, (-6, 1, -100, 100)),
                   note="Seeds also from the unperturbed Lambert-W roots.")


@problem
def far_up_window():
    rect = (-12, 1, 10000, 10100)
    return lam_problem("s + e^(-s) in a window at Im s = 1e4", "QPmR example 1 far from the origin",
                       0.0, -1.0, 1.0, rect)


@problem
def neutral_unstable_chain():
    d, m = scalar([[1.0], [2.0]], [0.0, 1.0])
    rect = (-1, 2, -50, 50)
    roots = difference_roots([1.0, 2.0], 1.0, rect)
    return dict(name="1 + 2 e^(-s): unstable neutral chain at Re s = ln 2",
                source="difference operator with |c| > 1 (Hale & Verduyn Lunel 1993)",
                delays=d, matrices=m, region=list(rect), roots=roots, mult=[1] * len(roots), polish=False,
                how="exact: s = ln 2 + i(2k+1) pi (mpmath); boundary count.")


@problem
def neutral_10x10_state_space():
    rng = np.random.default_rng(5)
    n = 10
    C = rng.normal(scale=0.12, size=(n, n))
    A0 = -2.0 * np.eye(n) + rng.normal(scale=0.4, size=(n, n))
    A1 = rng.normal(scale=0.3, size=(n, n))
    m0 = [[[-A0[r, c], 1.0 if r == c else 0.0] for c in range(n)] for r in range(n)]
    m1 = [[[-A1[r, c], -C[r, c]] for c in range(n)] for r in range(n)]
    rho = max(abs(np.linalg.eigvals(C)))
    return generic(f"10x10 neutral state space x' - C x'(t-1) = A0 x + A1 x(t-1), rho(C) = {rho:.2f}",
                   "constructed in the form of TDS-CONTROL neutral systems, numpy seed 5",
                   [0.0, 1.0], [m0, m1], (-4, 1, -8, 8), use_qpmr=False, mesh=0.02)


@problem
def lambert_20x20_one_delay():
    n = 20
    rng = np.random.default_rng(20)
    a = np.round(rng.uniform(-2, 0.3, n), 3)
    b = np.round(rng.uniform(-2, 1, n), 3)
    T, Ti = similarity(n, 21)
    d, m = state_space(T @ np.diag(a) @ Ti, [T @ np.diag(b) @ Ti], [1.0])
    rect = (-3, 1, -10, 10)
    roots = []
    for aj, bj in zip(a, b):
        roots += lambert_roots(aj, bj, 1.0, rect)
    return dict(name="20x20 state space with known spectrum (20 Lambert-W factors), one delay",
                source="constructed: decoupled x' = a_j x + b_j x(t-1) mixed by a random similarity "
                       "(seed 21)",
                delays=d, matrices=m, region=list(rect), roots=roots, mult=[1] * len(roots), polish=True,
                how="closed form per factor (Lambert W), polished by mpmath.findroot on mpmath.det of the "
                    "stored 20x20 matrix; boundary count.")


@problem
def hidden_neutral_2x2():
    # [[s, s], [1, 2 + e^-s]]: det = s (1 + e^-s); neutral although no entry is
    z = [0.0]
    m0 = [[[0.0, 1.0], [0.0, 1.0]], [[1.0], [2.0]]]
    m1 = [[z, z], [z, [1.0]]]
    rect = (-1, 1, -50, 50)
    roots = [0j] + difference_roots([1.0, 1.0], 1.0, rect)
    return dict(name="2x2 [[s, s], [1, 2 + e^-s]]: det s(1 + e^-s), neutral only through the determinant",
                source="product of known factors (the kind must come from det, not from the entries)",
                delays=[0.0, 1.0], matrices=[m0, m1], region=list(rect), roots=roots,
                mult=[1] * len(roots), polish=False,
                how="exact: det = s (1 + e^-s); s = 0 and i(2k+1) pi; boundary count.")


@problem
def hidden_neutral_double_zero_2x2():
    # [[s, s e^-s], [1, 1]]: det = s (1 - e^-s): s = 0 double, 2 pi i k
    z = [0.0]
    m0 = [[[0.0, 1.0], z], [[1.0], [1.0]]]
    m1 = [[z, [0.0, 1.0]], [z, z]]
    rect = (-1, 1, -40, 40)
    chain = [w for w in difference_roots([1.0, -1.0], 1.0, rect) if abs(w) > 1e-30]
    roots = [0j] + chain
    return dict(name="2x2 [[s, s e^-s], [1, 1]]: det s(1 - e^-s), double root at s = 0 on an axis chain",
                source="product of known factors",
                delays=[0.0, 1.0], matrices=[m0, m1], region=list(rect), roots=roots,
                mult=[2] + [1] * len(chain), polish=False,
                how="exact: det = s (1 - e^-s); s = 0 (x2) and 2 pi i k (k != 0); boundary count.")


@problem
def large_delay_dense_chain():
    return lam_problem("x' = -0.5 x - 0.8 x(t - 20): large delay, dense chain near the axis",
                       "Lambert-W closed form (long transport delay)", -0.5, -0.8, 20.0, (-1, 0.5, -30, 30))


@problem
def second_order_3dof_delayed_feedback():
    # M s^2 + D s + K + F e^(-0.3 s) + G e^(-1.1 s): 3-DOF chain with delayed position/velocity feedback
    M = np.diag([1.0, 2.0, 1.5])
    D = np.array([[0.4, -0.2, 0.0], [-0.2, 0.5, -0.3], [0.0, -0.3, 0.3]])
    K = np.array([[20.0, -10.0, 0.0], [-10.0, 25.0, -15.0], [0.0, -15.0, 15.0]])
    F = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [4.0, 0.0, 0.0]])
    G = np.array([[0.0, 0.0, 0.6], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
    n = 3
    m0 = [[[K[r, c], D[r, c], M[r, c]] for c in range(n)] for r in range(n)]
    m1 = [[[F[r, c]] for c in range(n)] for r in range(n)]
    m2 = [[[0.0, G[r, c]] for c in range(n)] for r in range(n)]
    return generic("3x3 second-order system M s^2 + D s + K with delayed feedback (delays 0.3, 1.1)",
                   "constructed in the manner of NLEVP/DDE-BIFTOOL mechanical delay problems",
                   [0.0, 0.3, 1.1], [m0, m1, m2], (-6, 2, -60, 60), mesh=0.02)


@problem
def near_double_2e8_dense_4x4():
    # dense 4x4: T diag(-0.5, -0.5 + 2e-8, a3, a4) T^-1 + T diag(0, 0, b3, b4) T^-1 e^-s
    r1, r2 = -0.5, -0.5 + 2e-8
    a = np.array([r1, r2, -1.0, 0.2])
    b = np.array([0.0, 0.0, -1.5, -0.7])
    T, Ti = similarity(4, 44)
    d, m = state_space(T @ np.diag(a) @ Ti, [T @ np.diag(b) @ Ti], [1.0])
    prob = rs.Problem(d, m)
    rect = (-5, 2, -40, 40)
    roots = lambert_roots(a[2], b[2], 1.0, rect) + lambert_roots(a[3], b[3], 1.0, rect)
    pol = [rs.polish(prob, z) for z in roots]
    near = []
    for z0 in (r1 - 1e-9, r2 + 1e-9, r1 + 0.5e-8, r2 - 0.5e-8):
        near.append(rs.polish(prob, z0))
    near = rs.dedupe([z for z in near if z is not None], rel=1e-14)
    k = rs.count_disc_mp(prob, -0.5 + 1e-8, 1e-4)
    assert k == len(near) == 2, (k, near)
    return dict(name="dense 4x4 with eigenvalue-like roots -0.5 and -0.5+2e-8 (rounded entries)",
                source="constructed: near-double roots 2e-8 apart hidden in a dense matrix (seed 44), "
                       "plus two Lambert-W factors",
                delays=d, matrices=m, region=list(rect), roots=near + pol,
                mult=[1] * (len(near) + len(pol)), polish=False,
                how="the two near-double roots: mpmath.findroot (40 digits) on mpmath.det of the stored "
                    "matrices from four seeds around -0.5, deduplicated, and an mpmath argument-principle "
                    "count of the disc |s + 0.5 - 1e-8| < 1e-4 (= 2); the Lambert-W roots of the other two "
                    "factors polished on the stored data; boundary count.")


@problem
def tight_six_cluster_1p5e3():
    # ((s - 1/2)^6 - 2^-56)(s + e^-s): six simple roots 1/2 + 2^(-28/3) e^(i pi k/3), radius 1.55e-3
    Q = P.polypow([-0.5, 1.0], 6)
    Q[0] -= 2.0 ** -56                      # exact: 2^-6 - 2^-56 is a double
    rows = [np.concatenate([[0.0], Q]), Q]
    d, m = scalar(rows, [0.0, 1.0])
    rect = (-5, 2, -40, 40)
    with mpmath.workdps(DPS):
        rho = mpmath.mpf(2) ** (mpmath.mpf(-28) / 3)
        cl = [complex(mpmath.mpf(0.5) + rho * mpmath.expjpi(mpmath.mpf(k) / 3)) for k in range(6)]
    lam = lambert_roots(0.0, -1.0, 1.0, rect)
    return dict(name="((s - 1/2)^6 - 2^-56)(s + e^-s): six unstable roots on a circle of radius 1.55e-3",
                source="product of known factors (tight multiplicity-6 cluster, cf. Mazanti et al. 2021)",
                delays=d, matrices=m, region=list(rect), roots=cl + lam, mult=[1] * (6 + len(lam)),
                polish=False,
                how="exact: the stored coefficients are exactly (s - 1/2)^6 - 2^-56 (dyadic), so the "
                    "cluster is 1/2 + 2^(-28/3) e^(i pi k/3), k = 0..5 (mpmath); Lambert W_k(-1); "
                    "boundary count.")


# ------------------------------------------------------------------- driver
def finish(p):
    prob = rs.Problem(p["delays"], p["matrices"])
    rect = tuple(p["region"])
    roots, mult = p["roots"], p["mult"]
    if p.get("polish"):
        pol = []
        for z in roots:
            r = rs.polish(prob, z)
            assert r is not None and abs(r - z) < 1e-6 * (1 + abs(z)), (z, r)
            pol.append(r)
        roots = pol
    keep = [(z, k) for z, k in zip(roots, mult) if rs.inside(z, rect)]
    order = sorted(range(len(keep)), key=lambda i: (keep[i][0].imag, keep[i][0].real))
    keep = [keep[i] for i in order]
    zs = [z for z, _ in keep]
    for i, z in enumerate(zs):            # distinct (purely relative: 0 and 1e-15 are two roots)
        assert all(abs(z - w) > 1e-14 * max(abs(z), abs(w)) for w in zs[:i]), ("duplicate", z)
    # every reference root is much closer to a zero of the stored f than a point 1e-4 away (mpmath)
    with mpmath.workdps(DPS):
        for z, _ in keep:
            near = abs(prob.f_mp(z + 1e-4 * (1 + abs(z))))
            assert abs(prob.f_mp(z)) < 1e-6 * near, (p["name"], z)
    cnt = rs.count_rect(prob, rect)
    tot = sum(k for _, k in keep)
    assert cnt == tot, f"{p['name']}: boundary count {cnt} != reference {tot}"
    edge = min(min(z.real - rect[0], rect[1] - z.real, z.imag - rect[2], rect[3] - z.imag) for z in zs) \
        if zs else float("nan")
    out = dict(name=p["name"], source=p["source"], delays=p["delays"], matrices=p["matrices"],
               region=[float(x) for x in rect],
               reference=dict(roots=[[z.real, z.imag] for z in zs], multiplicities=[k for _, k in keep],
                              count=tot, how=p["how"] + f" Boundary count {cnt} (numpy, adaptive phase "
                              f"steps < {rs.MAX_DPHI} rad). Nearest root to an edge: {edge:.3g}."))
    return out


def main(names):
    names = names or list(PROBLEMS)
    for nm in names:
        t = time.perf_counter()
        p = finish(PROBLEMS[nm]())
        (HERE / f"{nm}.json").write_text(json.dumps(p, indent=1) + "\n")
        print(f"{nm:40s} roots {len(p['reference']['roots']):5d} count {p['reference']['count']:5d} "
              f"{time.perf_counter() - t:6.1f} s", flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
