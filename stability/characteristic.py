"""Characteristic matrix A(s) and its determinant (MODEL.md sections 5-7).

Time is normalised by the rotation (tau = Omega*t, eqs. 3.23-3.27), so the
delay of one revolution is the term e^(-2*pi*s) and Im s of a root is the number
of waves (spots) per revolution.

Structure used throughout (MODEL.md section 7)::

    det A(s) = det M(s) * (e^(-2*pi*s)*mu(s) - 1)
             = e^(-2*pi*s) * N(s) - D(s)
    D(s) = det M(s),   N(s) = mu(s)*D(s) = (1 - Cwear)*D(s) + Cwear*cr*adj11(s)
    mu(s) = 1 - Cwear + Cwear*H(s),   H(s) = cr*[M(s)^-1]_11 = cr*adj11(s)/D(s)

D and adj11 are polynomials in s.  In physical frequency lambda = Omega*s their
coefficients do not depend on speed; in normalised s coefficient i is scaled by
Omega**i.  mu is the per-revolution wear multiplier.

Sign: A(s) follows from the time-domain equations (3.14, 3.29 and 3.47-3.50),
with -cr*e^(-2*pi*s) in the top right.  The thesis prints +cr*e^(-2*pi*s) in
eq. 3.33 and "- Cwear*cr*e^(-2*pi*s)" in eq. 3.35; that form is available as
``det_A(..., sign="printed")`` (tyre model only) to show what it changes.
"""
from __future__ import annotations

import math

import numpy as np

TWO_PI = 2.0 * math.pi
KMH = 1.0 / 3.6          # (km/h) -> (m/s)


# ----------------------------------------------------------------- polynomials
def polyval(c, s):
    """Evaluate polynomials with ascending coefficients ``c[..., i]`` at ``s`` (Horner)."""
    n = c.shape[-1]
    if n == 1:
        return c[..., 0] * np.ones_like(s)
    out = c[..., -1] * s + c[..., -2]
    for i in range(n - 3, -1, -1):
        out = out * s + c[..., i]
    return out


def polyder(c):
    """Derivative of ascending-coefficient polynomials along the last axis."""
    n = c.shape[-1]
    if n == 1:
        return np.zeros_like(c)
    return c[..., 1:] * np.arange(1, n)


def polymul(a, b):
    """Product of ascending-coefficient polynomials (broadcast over leading axes)."""
    na, nb = a.shape[-1], b.shape[-1]
    shape = np.broadcast_shapes(a.shape[:-1], b.shape[:-1]) + (na + nb - 1,)
    out = np.zeros(shape)
    for i in range(na):
        out[..., i:i + nb] += a[..., i:i + 1] * b
    return out


def _stack(*cs):
    sh = np.broadcast_shapes(*(np.shape(c) for c in cs))
    return np.stack([np.broadcast_to(np.asarray(c, dtype=float), sh) for c in cs], axis=-1)


def mechanical_polynomials(model):
    """Physical-frequency polynomials of the mechanical block.

    Returns ``(D, adj11)``: ascending coefficients in lambda [rad/s] of
    det M(lambda) and of the cofactor [adj M]_11, shape ``model.shape + (n,)``.
    Tyre: D = P = mb*l^2 + kb*l + cb + cr (eq. 3.29), adj11 = 1.
    Quarter car: the 3x3 block a11..a33 of eq. 3.58.
    """
    if model.kind == "tyre":
        D = _stack(model.cb + model.cr, model.kb, model.mb)
        adj = np.ones(D.shape[:-1] + (1,))
        return D, adj
    a11 = _stack(model.cb + model.cr, model.kb, model.mb)
    a12 = _stack(-model.cb, -model.kb)                       # = a21
    a22 = _stack(model.cs + model.cb, model.ks + model.kb, model.ma)
    a23 = _stack(-model.cs, -model.ks)                       # = a32
    a33 = _stack(model.cs, model.ks, model.ms)
    adj = polymul(a22, a33) - pad(polymul(a23, a23), 5)
    D = polymul(a11, adj) - pad(polymul(polymul(a12, a12), a33), 7)
    return D, adj


def pad(c, n):
    """Ascending coefficients padded with zeros to length n along the last axis."""
    out = np.zeros(c.shape[:-1] + (n,))
    out[..., :c.shape[-1]] = c
    return out


def compact_rows(keep, *arrays, fills, min_width=0):
    """Per row, move the kept entries to the front (in order) and cut to the widest row."""
    width = max(min_width, int(keep.sum(axis=1).max(initial=0)))
    order = np.argsort(~keep, axis=1, kind="stable")[:, :width]
    kept = np.take_along_axis(keep, order, axis=1)
    return tuple(np.where(kept, np.take_along_axis(a, order, axis=1), f) for a, f in zip(arrays, fills))


def polyroots_rows(c):
    """Roots of each row polynomial (ascending coefficients, shape (n, deg+1)): (n, deg)."""
    lead = c[:, -1:]
    deg = c.shape[-1] - 1
    comp = np.zeros((c.shape[0], deg, deg))
    comp[:, 0, :] = -(c[:, :-1] / lead)[:, ::-1]
    comp[:, np.arange(1, deg), np.arange(deg - 1)] = 1.0
    return np.linalg.eigvals(comp)


def scale_to_rotation(c, Omega):
    """Coefficients in normalised s from physical ones: c_i * Omega**i."""
    Omega = np.asarray(Omega, dtype=float)[..., None]
    return c * Omega ** np.arange(c.shape[-1])


def _horner_rows(c, S):
    """Evaluate row polynomials c (n, deg+1) on S (n, m), in place."""
    out = np.empty_like(S)
    out[...] = c[:, None, -1]
    for i in range(c.shape[-1] - 2, -1, -1):
        out *= S
        out += c[:, None, i]
    return out


# ----------------------------------------------------------------- batches
class DelaySystem:
    """A flat batch of characteristic quasi-polynomials e^(-2*pi*s)*N(s) - D(s).

    Built once from a model and speeds [km/h] (broadcast together); all arrays are
    flattened to length ``size`` and ``shape`` remembers the broadcast shape.
    Evaluation methods take flat ``s`` and the batch ``rows`` each value belongs to.

    The physical-frequency polynomials (lambda = Omega*s [rad/s]), the wear
    coefficient and the mechanical poles do not depend on speed: they are computed
    once, and :meth:`at_speeds` gives the same system at other speeds by rescaling
    them (coefficient i times Omega**i), without touching the model again.

    Parameters
    ----------
    model : TyreModel or QuarterCarModel
    speed : array_like
        Forward speed [km/h].
    cwear : array_like, optional
        Pin the wear coefficient [-] instead of eq. 3.22.
    """

    def __init__(self, model, speed, cwear=None):
        C = model.cwear if cwear is None else cwear
        Dp, Ap = mechanical_polynomials(model)
        pshape = np.broadcast_shapes(Dp.shape[:-1], np.shape(C), np.shape(model.r), np.shape(model.cr))
        self.model = model
        self.kind = model.kind
        self.structural_zero = model.kind == "quarter-car"
        self._pshape = pshape
        self._Dp = np.broadcast_to(Dp, pshape + Dp.shape[-1:])
        self._Ap = np.broadcast_to(Ap, pshape + Ap.shape[-1:])
        self._C = np.broadcast_to(np.asarray(C, dtype=float), pshape)
        self._cr = np.broadcast_to(np.asarray(model.cr, dtype=float), pshape)
        self._r = np.broadcast_to(np.asarray(model.r, dtype=float), pshape)
        self._phys_poles = None
        self._set_speed(speed)

    def at_speeds(self, speed) -> "DelaySystem":
        """The same system at other speeds [km/h], from the cached physical coefficients."""
        if getattr(self, "_subset", False):
            raise ValueError("at_speeds needs the whole system, not a subset of its rows")
        new = object.__new__(DelaySystem)
        new.__dict__.update({k: v for k, v in self.__dict__.items()
                             if k in ("model", "kind", "structural_zero", "_pshape", "_Dp", "_Ap",
                                      "_C", "_cr", "_r")})
        new._phys_poles = self._phys_poles
        new._set_speed(speed)
        return new

    def _set_speed(self, speed):
        speed = np.asarray(speed, dtype=float)
        shape = np.broadcast_shapes(speed.shape, self._pshape)
        flat = lambda a: np.broadcast_to(a, shape).ravel()
        rows_of = lambda a: np.broadcast_to(a, shape + a.shape[-1:]).reshape(-1, a.shape[-1])
        self.shape = shape
        self.speed = flat(speed)
        self.Omega = flat(speed * KMH / self._r)
        self.C = flat(self._C)
        self.cr = flat(self._cr)
        self.Dphys = rows_of(self._Dp)
        self.Aphys = rows_of(self._Ap)
        self.D = scale_to_rotation(self.Dphys, self.Omega)
        self.A = scale_to_rotation(self.Aphys, self.Omega)
        self.dD = polyder(self.D)
        self.dA = polyder(self.A)
        self.size = self.Omega.size
        self._poles = None

    _FLAT = ("speed", "Omega", "C", "cr", "Dphys", "Aphys", "D", "A", "dD", "dA")

    def subset(self, rows) -> "DelaySystem":
        """The batch rows ``rows`` (int array) as a flat system of their own."""
        rows = np.asarray(rows, dtype=int)
        poles = self.mechanical_poles()[rows]
        new = object.__new__(DelaySystem)
        new.__dict__.update(self.__dict__)
        for name in self._FLAT:
            setattr(new, name, getattr(self, name)[rows])
        new.shape = (rows.size,)
        new.size = rows.size
        new._poles = poles
        new._subset = True
        return new

    def physical_poles(self):
        """Zeros of det M(lambda) [rad/s], shape ``param_shape + (deg,)`` (speed-independent)."""
        if self._phys_poles is None:
            flatD = self._Dp.reshape(-1, self._Dp.shape[-1])
            uniq, inv = np.unique(flatD, axis=0, return_inverse=True)
            roots = polyroots_rows(uniq)[np.ravel(inv)]
            self._phys_poles = roots.reshape(self._pshape + roots.shape[-1:])
        return self._phys_poles

    def mechanical_poles(self):
        """Zeros of det M in normalised s, shape (size, deg).

        The physical poles (rad/s) do not depend on speed; they are found once per
        batch and scaled by 1/Omega.
        """
        if self._poles is None:
            P = self.physical_poles()
            P = np.broadcast_to(P, self.shape + P.shape[-1:]).reshape(-1, P.shape[-1])
            self._poles = P / self.Omega[:, None]
        return self._poles

    def H(self, s, rows):
        """Belt response to a unit contact-height input, cr*adj11/det M [-]."""
        return self.cr[rows] * polyval(self.A[rows], s) / polyval(self.D[rows], s)

    def mu_and_derivative(self, s, rows):
        """Per-revolution wear multiplier mu(s) and d mu/ds (normalised s)."""
        D = polyval(self.D[rows], s)
        A = polyval(self.A[rows], s)
        dD = polyval(self.dD[rows], s)
        dA = polyval(self.dA[rows], s)
        Cc = self.C[rows] * self.cr[rows]
        mu = 1.0 - self.C[rows] + Cc * A / D
        dmu = Cc * (dA * D - A * dD) / (D * D)
        return mu, dmu

    def mu(self, s, rows):
        D = polyval(self.D[rows], s)
        A = polyval(self.A[rows], s)
        return 1.0 - self.C[rows] + self.C[rows] * self.cr[rows] * A / D

    def return_difference(self, s, rows):
        """g(s) = 1 - e^(-2*pi*s)*mu(s); det A = -det M * g."""
        return 1.0 - np.exp(-TWO_PI * s) * self.mu(s, rows)

    def return_difference_grid(self, S, rows):
        """g on a grid S of shape (len(rows), m): row i of S belongs to batch row rows[i].

        Same values as :meth:`return_difference`, with in-place Horner steps (this is
        the hot path of the argument-principle counts).
        """
        D = _horner_rows(self.D[rows], S)
        Ac = self.A[rows]
        Cc = (self.C[rows] * self.cr[rows])[:, None]
        if Ac.shape[-1] == 1:
            q = (Cc * Ac[:, None, 0]) / D
        else:
            q = _horner_rows(Ac, S)
            q *= Cc
            q /= D
        q += (1.0 - self.C[rows])[:, None]
        E = np.exp(-TWO_PI * S)
        E *= q
        np.subtract(1.0, E, out=E)
        return E

    def numerator(self, s, rows):
        """N(s) = (1 - Cwear)*D(s) + Cwear*cr*adj11(s) and N'(s)."""
        Cr = self.C[rows]
        Cc = Cr * self.cr[rows]
        D = polyval(self.D[rows], s)
        A = polyval(self.A[rows], s)
        dD = polyval(self.dD[rows], s)
        dA = polyval(self.dA[rows], s)
        return (1.0 - Cr) * D + Cc * A, (1.0 - Cr) * dD + Cc * dA, D, dD

    def det_A(self, s, rows):
        """det A(s) = e^(-2*pi*s)*N(s) - D(s) and its analytic derivative."""
        N, dN, D, dD = self.numerator(s, rows)
        E = np.exp(-TWO_PI * s)
        return E * N - D, E * (dN - TWO_PI * N) - dD


# ----------------------------------------------------------------- public API
def _grid(model, s, speed, cwear):
    s = np.asarray(s, dtype=complex)
    sysm = DelaySystem(model, speed, cwear)
    shape = np.broadcast_shapes(s.shape, sysm.shape)
    rows = np.broadcast_to(np.arange(sysm.size).reshape(sysm.shape), shape).ravel()
    return sysm, np.broadcast_to(s, shape).ravel(), rows, shape


def det_A(model, s, speed, cwear=None, sign: str = "model"):
    """det A(s) of the tyre (2x2) or quarter-car (4x4) model.

    Parameters
    ----------
    model : TyreModel or QuarterCarModel
    s : array_like, complex
        Normalised Laplace variable [1/rad].
    speed : array_like
        Forward speed [km/h]; broadcasts against ``s`` and the model's parameters.
    cwear : array_like, optional
        Pin the wear coefficient [-] instead of eq. 3.22.
    sign : {"model", "printed"}
        ``"printed"`` gives the thesis' printed determinant (eq. 3.35, tyre only),
        P(s)*(-1 + e^(-2*pi*s)*(1 - Cwear)) - Cwear*cr*e^(-2*pi*s).

    Returns
    -------
    det A(s) [N/m for the tyre; (N/m)^3 for the quarter car].
    """
    return det_A_and_derivative(model, s, speed, cwear, sign)[0]


def det_A_and_derivative(model, s, speed, cwear=None, sign: str = "model"):
    """det A(s) and d det A/ds, both analytic (no finite differences)."""
    sysm, sf, rows, shape = _grid(model, s, speed, cwear)
    if sign == "model":
        f, df = sysm.det_A(sf, rows)
    elif sign == "printed":
        if model.kind != "tyre":
            raise ValueError("sign='printed' exists for the tyre model only (eq. 3.35)")
        P = polyval(sysm.D[rows], sf)
        dP = polyval(sysm.dD[rows], sf)
        E = np.exp(-TWO_PI * sf)
        C, cr = sysm.C[rows], sysm.cr[rows]
        f = P * (-1.0 + E * (1.0 - C)) - C * cr * E
        df = dP * (-1.0 + E * (1.0 - C)) + P * (-TWO_PI * E * (1.0 - C)) + TWO_PI * C * cr * E
    else:
        raise ValueError(f"sign must be 'model' or 'printed', got {sign!r}")
    return f.reshape(shape), df.reshape(shape)


def wear_multiplier(model, s, speed, cwear=None):
    """Per-revolution wear multiplier mu(s) = 1 - Cwear + Cwear*H(s) (MODEL.md section 7).

    Roots off the mechanical poles satisfy e^(2*pi*s) = mu(s).
    """
    sysm, sf, rows, shape = _grid(model, s, speed, cwear)
    return sysm.mu(sf, rows).reshape(shape)


def belt_response(model, s, speed):
    """H(s) = cr*[M(s)^-1]_11: belt displacement per unit contact height [-]."""
    sysm, sf, rows, shape = _grid(model, s, speed, None)
    return sysm.H(sf, rows).reshape(shape)


def det_M(model, s, speed):
    """det M(s), the mechanical block (P(s) for the tyre)."""
    sysm, sf, rows, shape = _grid(model, s, speed, None)
    return polyval(sysm.D[rows], sf).reshape(shape)


def characteristic_matrix(model, s, speed, cwear=None):
    """A(s) itself: shape ``broadcast(s, speed, params) + (n, n)``, n = 2 or 4.

    Tyre, X = [Zb, U] (from eqs. 3.29, 3.31)::

        [[P(s), -cr*e^(-2*pi*s)], [Cwear, -1 + e^(-2*pi*s)*(1 - Cwear)]]

    Quarter car, X = [Zb, Za, Zs, U] (eqs. 3.57-3.58 with the typos of
    MODEL.md section 6 corrected).
    """
    s = np.asarray(s, dtype=complex)
    Om = model.Omega(speed)
    C = model.cwear if cwear is None else cwear
    shape = np.broadcast_shapes(s.shape, np.shape(Om), np.shape(C), model.shape)
    s = np.broadcast_to(s, shape)
    E = np.exp(-TWO_PI * s)
    x = s * Om
    b = lambda v: np.broadcast_to(np.asarray(v, dtype=complex), shape)
    C = b(C)
    a44 = -1.0 + E * (1.0 - C)
    m = model
    if m.kind == "tyre":
        P = m.mb * x ** 2 + m.kb * x + m.cb + m.cr
        return np.stack([np.stack([b(P), -m.cr * E], -1), np.stack([C, a44], -1)], -2)
    z = np.zeros(shape, dtype=complex)
    a11 = m.mb * x ** 2 + m.kb * x + m.cb + m.cr
    a12 = -(m.kb * x + m.cb)
    a22 = m.ma * x ** 2 + (m.ks + m.kb) * x + m.cs + m.cb
    a23 = -(m.ks * x + m.cs)
    a33 = m.ms * x ** 2 + m.ks * x + m.cs
    rows = [
        [b(a11), b(a12), z, -m.cr * E],
        [b(a12), b(a22), b(a23), z],
        [z, b(a23), b(a33), z],
        [C, z, z, a44],
    ]
    return np.stack([np.stack(r, -1) for r in rows], -2)
