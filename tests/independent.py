"""Independent mpmath statements of the models, written again from the theory pages (docs/theory) for the
tests.

Nothing here imports the package.  The Magic Formula (docs/theory/magic-formula.rst, both forms),
the wear coefficient Cwear (eq. 3.22, with d|Fy|/dFz by ``mpmath.diff``), the tyre's
2x2 determinant (eqs. 3.29/3.31 expanded by hand), the quarter car's 4x4 determinant
(section 6, ``mpmath.det``), the per-revolution wear multiplier mu(s) = 1 - Cwear +
Cwear*H(s) (section 7) and the wear-chain root of e^(2*pi*s) = mu(s) are stated here a
second time, so that the tests compare the package with numbers it did not compute.
Only the parameters are read from the model objects, as plain numbers under the
thesis' symbols (``model.mb``, ``model.cr``, ...).
"""
from __future__ import annotations

import mpmath
from mpmath import mpf
from scipy.optimize import brentq, minimize_scalar

DPS = 30                     # digits of the independent solves (Re s ~ 1e-6 needs ~10)

#: SWIFT coefficients of the 205/60R15 91V at 2.2 bar, copied from docs/theory/magic-formula.rst.
SWIFT = dict(Fzn="4000", pCy1="1.193", pDy1="-0.990", pDy2="0.145", pDy3="-11.23",
             pEy1="-1.003", pEy2="-0.537", pEy3="-0.083", pEy4="-4.787", pKy1="-14.95",
             pKy2="2.130", pKy3="-0.028", pHy1="0.003", pHy2="-0.001", pHy3="0.075",
             pVy1="0.045", pVy2="-0.024", pVy3="-0.532", pVy4="0.039")

DEG = mpmath.pi / 180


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


def _omega(m, V):
    return mpf(V) / mpf("3.6") / mpf(float(m.r))


class _P:
    """The model's parameters as mpf numbers (attribute access by thesis symbol)."""

    def __init__(self, m):
        self._m = m

    def __getattr__(self, name):
        return mpf(float(getattr(self._m, name)))


def det_tyre(m, V, s, C):
    """det A(s) of the tyre, the 2x2 of eqs. 3.29/3.31 expanded by hand."""
    Om, m = _omega(m, V), _P(m)
    E = mpmath.exp(-2 * mpmath.pi * s)
    P = m.mb * Om ** 2 * s ** 2 + m.kb * Om * s + m.cb + m.cr
    # [[P, -cr*E], [C, -1 + E*(1 - C)]]
    return P * (-1 + E * (1 - C)) - (-m.cr * E) * C


def qcar_matrix(m, V, s, C):
    """The quarter car's A(s) in X = [Zb, Za, Zs, U] (docs/theory/tyre-models.rst, eq. 3.58)."""
    x, m = s * _omega(m, V), _P(m)
    E = mpmath.exp(-2 * mpmath.pi * s)
    a11 = m.mb * x ** 2 + m.kb * x + m.cb + m.cr
    a12 = -(m.kb * x + m.cb)
    a22 = m.ma * x ** 2 + (m.ks + m.kb) * x + m.cs + m.cb
    a23 = -(m.ks * x + m.cs)
    a33 = m.ms * x ** 2 + m.ks * x + m.cs
    return mpmath.matrix([[a11, a12, 0, -m.cr * E],
                          [a12, a22, a23, 0],
                          [0, a23, a33, 0],
                          [C, 0, 0, -1 + E * (1 - C)]])


def det_qcar(m, V, s, C):
    """det A(s) of the quarter car: ``mpmath.det`` of the 4x4 matrix."""
    return mpmath.det(qcar_matrix(m, V, s, C))


def belt_response(m, V, s):
    """H(s) = cr*[M(s)^-1]_11 (section 7): tyre cr/P(s); quarter car from the 3x3 cofactor."""
    kind = m.kind
    x, m = s * _omega(m, V), _P(m)
    a11 = m.mb * x ** 2 + m.kb * x + m.cb + m.cr
    if kind == "tyre":
        return m.cr / a11
    a12 = -(m.kb * x + m.cb)
    a22 = m.ma * x ** 2 + (m.ks + m.kb) * x + m.cs + m.cb
    a23 = -(m.ks * x + m.cs)
    a33 = m.ms * x ** 2 + m.ks * x + m.cs
    cof11 = a22 * a33 - a23 ** 2
    detM = a11 * cof11 - a12 ** 2 * a33
    return m.cr * cof11 / detM


def chain_root(m, V, k, C=None):
    """The k-spot root s_k of e^(2*pi*s) = mu(s) near j*k, at DPS digits (mpmath.findroot).

    Solved in t = s - j*k (e^(2*pi*j*k) = 1 exactly), started at Log(mu(j*k))/(2*pi).
    """
    with mpmath.workdps(DPS):
        C = cwear(m) if C is None else mpf(C)
        jk = mpmath.mpc(0, k)
        mu = lambda s: 1 - C + C * belt_response(m, V, s)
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
