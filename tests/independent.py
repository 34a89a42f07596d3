"""The tests' one independent oracle: the models written again, in mpmath, from the theory
pages (docs/theory) for the tests and the benchmarks.

Nothing here imports the package.  Only the parameters are read from the model objects,
as plain numbers under the thesis' symbols (``model.mb``, ``model.cr``, ...).  Stated once
each, here:

* the Magic Formula (docs/theory/magic-formula.rst, both forms) and the wear coefficient
  Cwear (eq. 3.22, with d|Fy|/dFz by ``mpmath.diff``);
* the mechanics in the physical Laplace variable lambda [rad/s]: the tyre's P (eq. 3.29)
  and the quarter car's 3x3 entries a11..a33 (section 6, eq. 3.58), the only place the
  quarter car's mechanics are written in the tests;
* from them: the tyre's 2x2 determinant det A (eqs. 3.29/3.31, expanded by hand), the
  quarter car's 4x4 (``mpmath.det``) and its expansion along the wear column (for the
  counts, where it is evaluated thousands of times), the belt response H = cr*[M^-1]_11,
  the contact stiffness K = cr*(1 - H) (section 10) and the wear multiplier
  mu = 1 - Cwear + Cwear*H (section 7);
* roots: Newton on det A (mpmath's numerical derivative), the chain root of
  e^(2*pi*s) = mu(s), band edges and peaks by Brent / bounded search on it;
* counts: the argument principle on the right half plane (:func:`count_zeros`, adaptive,
  in mpmath) for any analytic function, and :func:`rhp_counts` for the shipped models,
  the independent answer to the package's ``rhp_upper`` and ``rhp_real``.
"""
from __future__ import annotations

import cmath
import math

import mpmath
from mpmath import mpf
from scipy.optimize import brentq, minimize_scalar

DPS = 30                     # digits of the independent solves (Re s ~ 1e-6 needs ~10)
GUARD_DIGITS = 30            # extra digits for det A: mpmath.det cancels ~21 near a quarter-car root

#: SWIFT coefficients of the 205/60R15 91V at 2.2 bar, copied from docs/theory/magic-formula.rst.
SWIFT = dict(Fzn="4000", pCy1="1.193", pDy1="-0.990", pDy2="0.145", pDy3="-11.23",
             pEy1="-1.003", pEy2="-0.537", pEy3="-0.083", pEy4="-4.787", pKy1="-14.95",
             pKy2="2.130", pKy3="-0.028", pHy1="0.003", pHy2="-0.001", pHy3="0.075",
             pVy1="0.045", pVy2="-0.024", pVy3="-0.532", pVy4="0.039")

DEG = mpmath.pi / 180
TYRE_NAMES = ("mb", "kb", "cb", "cr")
QCAR_NAMES = TYRE_NAMES + ("ma", "ms", "cs", "ks")


# ------------------------------------------------------------------ Magic Formula, Cwear
def fy0(Fz, alpha, gamma=0, variant="thesis"):
    """Pure lateral force [N] of docs/theory/magic-formula.rst; alpha, gamma in radians.

    ``variant="pacejka2002"``: (1 - pKy3*|gamma|) in Ky and the whole SVy bracket,
    camber term included, multiplied by Fz.
    """
    p = {k: mpf(v) for k, v in SWIFT.items()}
    Fz, alpha, gamma = mpf(Fz), mpf(alpha), mpf(gamma)
    Fzn = p["Fzn"]
    dfz = (Fz - Fzn) / Fzn
    SHy = p["pHy1"] + p["pHy2"] * dfz + p["pHy3"] * gamma
    ay = alpha + SHy
    Cy = p["pCy1"]
    Dy = Fz * (p["pDy1"] + p["pDy2"] * dfz) * (1 - p["pDy3"] * gamma ** 2)
    Ey = (p["pEy1"] + p["pEy2"] * dfz) * (1 - (p["pEy3"] + p["pEy4"] * gamma) * mpmath.sign(ay))
    if variant == "thesis":
        Kcam = 1 - p["pKy3"] * gamma ** 2
        SVy = Fz * (p["pVy1"] + p["pVy2"] * dfz) + (p["pVy3"] + p["pVy4"] * dfz) * gamma
    elif variant == "pacejka2002":
        Kcam = 1 - p["pKy3"] * abs(gamma)
        SVy = Fz * ((p["pVy1"] + p["pVy2"] * dfz) + (p["pVy3"] + p["pVy4"] * dfz) * gamma)
    else:
        raise ValueError(variant)
    Ky = p["pKy1"] * Fzn * mpmath.sin(2 * mpmath.atan(Fz / (p["pKy2"] * Fzn))) * Kcam
    By = Ky / (Cy * Dy)
    return Dy * mpmath.sin(Cy * mpmath.atan((1 - Ey) * By * ay + Ey * mpmath.atan(By * ay))) + SVy


def static_load(m):
    """Fn0 [N]: tyre Fl0 + mb*g (eq. 3.4), quarter car (ms + ma + mb)*g (eq. 3.43)."""
    kind, m = m.kind, _P(m)
    if kind == "tyre":
        return m.Fl0 + m.mb * m.g
    return (m.ms + m.ma + m.mb) * m.g


def cwear(m, variant=None):
    """Cwear = nu*cr*d|Fy|/dFz(alpha0, gamma0, Fn0)*Fn0^n (eq. 3.22); a pinned Cwear wins."""
    if getattr(m, "Cwear", None) is not None:
        return mpf(float(m.Cwear))
    variant = variant or m.mf.variant
    with mpmath.workdps(DPS):
        q = _P(m)
        a, g = q.alpha * DEG, q.gamma * DEG
        Fn0 = static_load(m)
        d = mpmath.diff(lambda Fz: abs(fy0(Fz, a, g, variant)), Fn0)
        return q.nu * q.cr * d * Fn0 ** q.n


class _P:
    """The model's parameters as mpf numbers (attribute access by thesis symbol)."""

    def __init__(self, m):
        self._m = m

    def __getattr__(self, name):
        return mpf(float(getattr(self._m, name)))


def _mpf(x):
    """An mpf, exact from a double (an mpf argument is kept at its own precision)."""
    return x if isinstance(x, mpmath.mpf) else mpf(float(x))


def _omega(m, V):
    """Omega = V/(3.6*r) [rad/s] (section 2), V in km/h."""
    return _mpf(V) / mpf("3.6") / _mpf(m.r)


# ------------------------------------------------------------------ the mechanics (the one statement)
class Mechanics:
    """The shipped models' mechanics at physical lambda [rad/s] (sections 5 and 6).

    ``kind`` "tyre": P(lambda) = mb*l^2 + kb*l + cb + cr (eq. 3.29); "quarter-car": the
    3x3 entries of eq. 3.58 (a11, a12, a22, a23, a33; a13 = 0, symmetric).  The
    parameters are read once, as mpf numbers (``ctx=mpmath.mp``) or as floats
    (``ctx=mpmath.fp``, the counts' fast path).
    """

    def __init__(self, m, ctx=mpmath.mp):
        self.kind = m.kind
        names = TYRE_NAMES if self.kind == "tyre" else QCAR_NAMES
        for name in names:
            value = float(getattr(m, name))
            setattr(self, name, ctx.mpf(value) if ctx is mpmath.mp else value)

    def entries(self, lam):
        """(a11, a12, a22, a23, a33) of the quarter car [N/m] at lambda [rad/s] (eq. 3.58)."""
        a11 = self.mb * lam ** 2 + self.kb * lam + self.cb + self.cr
        a12 = -(self.kb * lam + self.cb)
        a22 = self.ma * lam ** 2 + (self.ks + self.kb) * lam + self.cs + self.cb
        a23 = -(self.ks * lam + self.cs)
        a33 = self.ms * lam ** 2 + self.ks * lam + self.cs
        return a11, a12, a22, a23, a33

    def det_and_cofactor(self, lam):
        """(det M, [adj M]_11) at lambda: tyre (P, 1); quarter car from the 3x3 entries."""
        if self.kind == "tyre":
            return self.mb * lam ** 2 + self.kb * lam + self.cb + self.cr, 1
        a11, a12, a22, a23, a33 = self.entries(lam)
        cof11 = a22 * a33 - a23 ** 2
        return a11 * cof11 - a12 ** 2 * a33, cof11

    def H(self, lam):
        """Belt response H = cr*[M^-1]_11 [-] (section 7): tyre cr/P."""
        detM, cof11 = self.det_and_cofactor(lam)
        return self.cr * cof11 / detM

    def K(self, lam):
        """Dynamic contact stiffness K = cr*(1 - H) [N/m] (section 10)."""
        return self.cr * (1 - self.H(lam))


def contact_stiffness(m):
    """K(lambda) [N/m] in mpmath as a function of physical lambda [rad/s] (section 10).

    A vehicle (``m.num``, ``m.den``: descending powers) is its own K; the shipped models
    give cr*(1 - H) from :class:`Mechanics`.
    """
    if m.kind == "vehicle":
        num = [_mpf(c) for c in m.num]
        den = [_mpf(c) for c in m.den]
        return lambda lam: mpmath.polyval(num, lam) / mpmath.polyval(den, lam)
    return Mechanics(m).K


def det_tyre(m, V, s, C):
    """det A(s) of the tyre, the 2x2 of eqs. 3.29/3.31 expanded by hand."""
    mech = Mechanics(m)
    E = mpmath.exp(-2 * mpmath.pi * s)
    P, _ = mech.det_and_cofactor(s * _omega(m, V))
    # [[P, -cr*E], [C, -1 + E*(1 - C)]]
    return P * (-1 + E * (1 - C)) - (-mech.cr * E) * C


def qcar_matrix(m, V, s, C):
    """The quarter car's A(s) in X = [Zb, Za, Zs, U] (docs/theory/tyre-models.rst, eq. 3.58)."""
    mech = Mechanics(m)
    a11, a12, a22, a23, a33 = mech.entries(s * _omega(m, V))
    E = mpmath.exp(-2 * mpmath.pi * s)
    return mpmath.matrix([[a11, a12, 0, -mech.cr * E],
                          [a12, a22, a23, 0],
                          [0, a23, a33, 0],
                          [C, 0, 0, -1 + E * (1 - C)]])


def det_qcar(m, V, s, C):
    """det A(s) of the quarter car: ``mpmath.det`` of the 4x4 matrix."""
    return mpmath.det(qcar_matrix(m, V, s, C))


def det_A(m, V, s, C=None):
    """det A(s) of either shipped model at V [km/h]; C = None: the independent Cwear."""
    C = cwear(m) if C is None else _mpf(C)
    return (det_tyre if m.kind == "tyre" else det_qcar)(m, V, s, C)


def det_A_function(m, V, C=None, ctx=mpmath.mp, with_scale=False):
    """s -> det A(s), fast: the determinant expanded along the wear column U.

    For A = [[M, -cr*E*e1], [C*e1^T, -1 + E*(1 - C)]] (eqs. 3.29/3.31, 3.58):
    det A = (-1 + E*(1 - C))*det M + C*cr*E*[adj M]_11 (tyre: det M = P, adj = 1).  The
    parameters are read once; the counts evaluate this thousands of times.
    ``ctx=mpmath.fp``: in double precision; ``with_scale``: return (det A, the size of its
    terms), which bounds the rounding error of the double-precision value.
    """
    mech = Mechanics(m, ctx)
    with mpmath.workdps(DPS + GUARD_DIGITS):
        Om = _omega(m, V)
    C = cwear(m) if C is None else _mpf(C)
    if ctx is mpmath.fp:
        Om, C = float(Om), float(C)
    exp, pi = ctx.exp, ctx.pi         # mpmath.pi at the precision of each call

    def f(s):
        E = exp(-2 * pi * s)
        detM, cof11 = mech.det_and_cofactor(s * Om)
        value = (-1 + E * (1 - C)) * detM + C * mech.cr * E * cof11
        if with_scale:
            return value, (1 + abs(E)) * abs(detM) + abs(C * mech.cr * E * cof11)
        return value
    return f


def belt_response(m, V, s):
    """H(s) = cr*[M(s)^-1]_11 (section 7) at normalised s, V [km/h]."""
    return Mechanics(m).H(s * _omega(m, V))


def wear_multiplier(m, V, s, C=None):
    """mu(s) = 1 - Cwear + Cwear*H(s) [-] (section 7)."""
    C = cwear(m) if C is None else _mpf(C)
    return 1 - C + C * belt_response(m, V, s)


# ------------------------------------------------------------------ roots
def det_root(m, V, s0, dps=40, C=None):
    """Root of the oracle's det A near ``s0`` at ``dps`` digits, and a scale-free residual.

    Newton (``mpmath.findroot``) with mpmath's own numerical derivative (``mpmath.diff``),
    independent of the package's analytic one; a secant started a hair away from s0 can
    jump to a neighbouring root on such a steep function.  ``GUARD_DIGITS`` more digits:
    the quarter car's det A is of order 1e22 with entries up to 1e12 (mpmath.det cancels
    about 21 digits near a root).  ``C = None``: the oracle's own Cwear (eq. 3.22).

    Returns (root [1/rad], |det A(root)| / |det A(root + 1e-3)| [-]).
    """
    with mpmath.workdps(dps + GUARD_DIGITS):
        C = cwear(m) if C is None else mpf(C)
        f = lambda s: det_A(m, V, s, C)
        z = mpmath.findroot(f, mpmath.mpc(s0), solver="newton", df=lambda s: mpmath.diff(f, s),
                            verify=False)
        return z, abs(f(z)) / abs(f(z + mpmath.mpf("1e-3")))


def chain_root(m, V, k, C=None):
    """The k-spot root s_k of e^(2*pi*s) = mu(s) near j*k, at DPS digits (mpmath.findroot).

    Solved in t = s - j*k (e^(2*pi*j*k) = 1 exactly), started at Log(mu(j*k))/(2*pi).
    """
    with mpmath.workdps(DPS):
        C = cwear(m) if C is None else mpf(C)
        jk = mpmath.mpc(0, k)
        mu = lambda s: wear_multiplier(m, V, s, C)
        g = lambda t: mpmath.exp(2 * mpmath.pi * t) - mu(jk + t)
        t0 = mpmath.log(mu(jk)) / (2 * mpmath.pi)
        t = mpmath.findroot(g, t0, tol=mpf(10) ** (-2 * DPS + 8))
        assert abs(g(t)) < mpf(10) ** (-DPS + 5), "independent chain root did not converge"
        return jk + t


def re_chain(m, V, k, C=None):
    """Re s_k [per radian] as a float."""
    return float(chain_root(m, float(V), k, C).real)


def band_edge(m, k, Va, Vb, C=None, xtol=1e-10):
    """Speed [km/h] in (Va, Vb) where Re s_k changes sign (Brent on the independent root)."""
    return brentq(lambda V: re_chain(m, V, k, C), Va, Vb, xtol=xtol)


def max_re(m, k, Va, Vb, C=None):
    """max Re s_k over [Va, Vb] (bounded scalar search on the independent root)."""
    res = minimize_scalar(lambda V: -re_chain(m, V, k, C), bounds=(Va, Vb), method="bounded",
                          options={"xatol": 1e-6})
    return -res.fun, res.x


# ------------------------------------------------------------------ counts (argument principle)
#: Right edge of the counting rectangle [1/rad].  A root has |e^(2*pi*s)| = |mu(s)|, so
#: Re s <= ln(max|mu|)/(2*pi) (section 7); 3 holds every root while |Cwear*H| < e^(6*pi) ~ 1.5e8
#: on the axis.  The ranges the tests draw (damping down to 1 % of the thesis', Cwear <= 0.5)
#: keep max|H| below ~1e4.
SIGMA_RIGHT = 3.0
START_STEP = 0.25              # first subdivision of the edges [1/rad]
STEP_CHANGE = 0.5              # accept a step when f changes by less than 0.5*min|f| ...
MIDPOINT_BEND = 0.15           # ... and its midpoint is within 0.15*min|f| of the chord
SMALLEST_STEP = 1e-13          # relative to 1 + |s|: finer positions are mpmath numbers ...
MP_SMALLEST_STEP = 1e-25       # ... down to this (at DPS = 30 digits)
FAST_RELATIVE = 1e-11          # double values with |f| below this times their terms' size: mpmath
REAL_SAMPLES = 241             # samples of the real segment for the real roots


class CountError(ArithmeticError):
    """The adaptive argument principle did not settle (a zero on or too near the contour)."""


class _Sampler:
    """f on the contour: the double-precision ``fast`` (value, scale) where it is exact to
    ~1e-5 relative, else ``f`` in mpmath (at the same point, exactly converted)."""

    def __init__(self, f, fast, structural, dps):
        self.f, self.fast, self.structural, self.dps = f, fast, structural, dps
        self.evaluations = self.precise = 0

    def __call__(self, s):
        self.evaluations += 1
        if isinstance(s, mpmath.mpc):                 # a position finer than doubles resolve
            self.precise += 1
            with mpmath.workdps(self.dps):
                value = self.f(s)
                return complex(value / s if self.structural else value)
        if s == 0:
            if not self.structural:
                return complex(self.f(mpmath.mpf(0)))
            with mpmath.workdps(self.dps + 40):     # g(0) = f'(0) for g = f(s)/s
                return complex(mpmath.diff(self.f, 0))
        if self.fast is not None:
            value, scale = self.fast(s)
            if abs(value) > FAST_RELATIVE * scale:
                return value / s if self.structural else value
        self.precise += 1
        with mpmath.workdps(self.dps):
            z = mpmath.mpc(s.real, s.imag)
            value = self.f(z)
            return complex(value / z if self.structural else value)


def _phase_change(g, a, b, ga, gb):
    """Change of arg g along the straight segment a -> b, by bisection until every step
    is near-linear and small against |g| (so that its image cannot wind about 0)."""
    stack = [(a, b, ga, gb)]
    total = 0.0
    while stack:
        a, b, ga, gb = stack.pop()
        m = (a + b) / 2
        gm = g(m)
        small = min(abs(ga), abs(gb), abs(gm))
        if small == 0:
            raise CountError(f"a zero on the contour near {m}")
        if abs(gb - ga) <= STEP_CHANGE * small and abs(gm - (ga + gb) / 2) <= MIDPOINT_BEND * small:
            total += cmath.phase(gm / ga) + cmath.phase(gb / gm)
            continue
        if abs(b - a) < SMALLEST_STEP * (1 + abs(m)):
            if not isinstance(a, mpmath.mpc):         # go on in mpmath positions
                a, b, m = (mpmath.mpc(z.real, z.imag) for z in (a, b, m))
            elif abs(b - a) < MP_SMALLEST_STEP * (1 + abs(m)):
                raise CountError(f"no settled phase near {complex(m)}: a zero within "
                                 f"~{MP_SMALLEST_STEP:g} of the contour")
        stack.append((m, b, gm, gb))
        stack.append((a, m, ga, gm))
    return total


def count_zeros(f, top, sigma_right=SIGMA_RIGHT, structural=False, fast=None, dps=DPS):
    """Zeros of f in 0 < Re s < sigma_right, |Im s| < top, by the argument principle.

    ``f`` (mpmath) is analytic there with f(conj s) = conj f(s) (real coefficients);
    ``fast`` (optional) is the same function in double precision returning (value, size
    of its terms), used where the value is far above its rounding.  The closed rectangle's
    winding is twice that of its upper half path: (sigma_right, 0) up to (sigma_right,
    top), left to (0, top), down the imaginary axis to 0.  Each edge is bisected until
    every step is near-linear and small against |f| (:func:`_phase_change`), which
    resolves the passes within ~Cwear of the origin near every integer Im s.
    ``structural``: f has a simple zero at s = 0 (the quarter car), divided out (f(s)/s,
    its value at 0 the derivative, by ``mpmath.diff``); it is not counted.  The real zeros
    in (0, sigma_right) are counted by sign changes on REAL_SAMPLES points (denser near 0).

    Returns (total, real, evaluations): zeros inside, conjugates counted separately; of
    them on the real axis; evaluations of f.  Raises :class:`CountError` when the phase
    does not add up to a whole number of turns or does not settle.
    """
    with mpmath.workdps(dps):              # mpmath positions (near a zero) at dps digits
        return _count_zeros(_Sampler(f, fast, structural, dps), top, sigma_right)


def _count_zeros(g, top, sigma_right):
    """:func:`count_zeros` with the sampler ``g`` of f."""
    corners = [complex(sigma_right, 0), complex(sigma_right, top), complex(0, top), 0j]
    values = [g(z) for z in corners]
    phase = 0.0
    for i in range(3):
        z0, z1 = corners[i], corners[i + 1]
        n = max(1, math.ceil(abs(z1 - z0) / START_STEP))
        points = [z0 + (z1 - z0) * j / n for j in range(n + 1)]
        vals = [values[i]] + [g(z) for z in points[1:-1]] + [values[i + 1]]
        phase += sum(_phase_change(g, points[j], points[j + 1], vals[j], vals[j + 1])
                     for j in range(n))
    turns = phase / math.pi
    total = round(turns)
    if abs(turns - total) > 1e-6:
        raise CountError(f"the phase adds up to {turns} turns, not a whole number")
    # real zeros: sign changes of the real function g on (0, sigma_right)
    xs = [sigma_right * (j / (REAL_SAMPLES - 1)) ** 2 for j in range(REAL_SAMPLES)]
    signs = [math.copysign(1.0, g(complex(x, 0)).real) for x in xs]
    real = sum(1 for a, b in zip(signs, signs[1:]) if a != b)
    if (total - real) % 2:
        raise CountError(f"{total} zeros with {real} real ones: a real zero was missed")
    return total, real, g.evaluations


def rhp_counts(m, V, kmax, C=None, sigma_right=SIGMA_RIGHT):
    """(rhp_upper, rhp_real) of a shipped model at V [km/h] for |Im s| < kmax + 1/2.

    The argument principle (:func:`count_zeros`) on the oracle's det A (expanded along the
    wear column, :func:`det_A_function`, in double precision where that is exact enough,
    else in mpmath); the quarter car's structural s = 0 is divided out, as
    :theory:`conventions` counts it as neutral.  ``C = None``: the oracle's Cwear.
    """
    f = det_A_function(m, V, C)
    fast = det_A_function(m, V, C, ctx=mpmath.fp, with_scale=True)
    total, real, _ = count_zeros(f, kmax + 0.5, sigma_right, structural=m.kind != "tyre", fast=fast)
    return (total - real) // 2, real


def two_rib_roll_det(s, V, cw):
    """det(e^(2 pi s) I - M(s)) * Q(lambda) of the two-rib tyre with kth = 0 (roll undamped).

    Written out from docs/theory/tracks.rst with the preset's numbers (mb, cb, cr, kb of the
    thesis tyre; Ix = 0.21 kg m^2, b = 0.07 m, cth = 2.4e4 N m/rad, r = 0.3 m, each rib half
    of cr, kappa = Cwear/cr per track); Q, the roll polynomial, clears the pole of K at the
    roll frequency.

    Parameters
    ----------
    s : complex
        Normalised Laplace value [1/rad].
    V : float
        Speed [km/h].
    cw : float
        The thesis tyre's Cwear [-] (:func:`cwear`).
    """
    mp = mpmath.mpf
    kap = mpmath.mpf(cw) / mp("0.299e6")
    mb, cb, cr, kb = mp("4.6"), mp("0.941e6"), mp("0.299e6"), mp(147)
    Ix, b, cth = mp("0.21"), mp("0.07"), mp("2.4e4")
    lam = mpmath.mpc(s) * mp(V) / mp("3.6") / mp("0.3")
    P = mb * lam ** 2 + kb * lam + cb + cr
    Q = Ix * lam ** 2 + cth + cr * b ** 2
    h = cr / 2
    K11 = h - h * h * (1 / P + b * b / Q)
    K12 = -h * h * (1 / P - b * b / Q)
    e = mpmath.exp(2 * mpmath.pi * mpmath.mpc(s))
    M = mpmath.matrix([[1 - 2 * kap * K11, -2 * kap * K12], [-2 * kap * K12, 1 - 2 * kap * K11]])
    return mpmath.det(e * mpmath.eye(2) - M) * Q


def tracks_det(A, B, C, D, kappa, radii, V, s):
    """det(I - M(s) E(s)) of several tracks from K's state space (docs/theory/tracks.rst).

    K(lambda) = C (lambda I - A)^-1 B + D at lambda = Omega*s, Omega = V/r_1 (time by track
    1's rotation), M = I - diag(kappa) K, E = diag(e^(-2 pi (r_i/r_1) s)).

    Parameters
    ----------
    A, B, C, D : nested lists or arrays
        K's matrices (n x n, n x m, m x n, m x m) [SI].
    kappa : sequence
        Wear coefficient per track [m/N].
    radii : sequence
        Track radii [m] (numbers, strings or mpf: mpf(x) of each).
    V : float
        Speed [km/h].
    s : complex
        Normalised Laplace value [1/rad].
    """
    A, B, C, D = (mpmath.matrix(X.tolist() if hasattr(X, "tolist") else X) for X in (A, B, C, D))
    r = [mpmath.mpf(x) for x in radii]
    s = mpmath.mpc(s)
    lam = s * mpmath.mpf(V) / mpmath.mpf("3.6") / r[0]
    K = C * (mpmath.inverse(lam * mpmath.eye(A.rows) - A) * B) + D
    m = len(r)
    kap = [mpmath.mpf(float(x)) for x in kappa]
    M = mpmath.eye(m) - mpmath.matrix([[kap[i] * K[i, j] for j in range(m)] for i in range(m)])
    E = mpmath.diag([mpmath.exp(-2 * mpmath.pi * (x / r[0]) * s) for x in r])
    return mpmath.det(mpmath.eye(m) - M * E)
