"""det Z(s) of several tracks with unequal radii, evaluated directly, with its rounding bound.

The characteristic function of the wear loop with unequal radii (:theory:`tracks`) in the
time of track 1's rotation is

    f(s) = det Z(s),   Z(s) = diag(expm1(2*pi*rho_i*s)) + N(s),   N = diag(kappa) F(s) K(Omega*s) F(s),

det Z = det(E(s))^-1 det(I - M(s) E(s)) with E = diag(e^(-2*pi*rho_i*s)) never zero: its
zeros are the roots, its only poles K's poles p_n/Omega (F is entire).  Away from those
poles the argument principle on f counts the roots, with no patch factors to clear (the
polynomial "loop form" of :func:`stability.tracks_unequal.loop_problem` multiplies rows and
columns by P_i(s)*e^(-a_i*s) and so gains zeros at s = 0 that double precision cannot
resolve next to).

:class:`TrackDeterminant` is the certificate layer's evaluator protocol
(:mod:`stability.certificate.evaluator`) on f, one row per speed, so that the layer's
argument-principle counter (:func:`stability.certificate.argument.count_contours`) counts
discs and strips on it.  Per point, vectorised:

* K(lambda) = D + sum_n R_n/(lambda - p_n) from K's partial fractions (the model's modal
  form, its data taken as exact as the loop form takes them) and dK/ds = -Omega sum_n
  R_n/(lambda - p_n)^2;
* F_i by :func:`stability.patch.patch_filter` (window a_i = phi_i*rho_i), with the bound of its
  rounding from its own growth (:func:`filter_rounding`: the filter is a mean of e^(z*t),
  |F|, |sinh z|, |cosh z| <= cosh(Re z));
* expm1(2*pi*rho_i*s) with the phase reduced mod 2*pi (rho_i*Im s - round(rho_i*Im s), exact
  by Sterbenz's lemma), as expm1(X) cos(2*pi*t) - 2 sin(pi*t)^2 + j e^X sin(2*pi*t);
* each entry's absolute rounding bound by the layer's model (:mod:`stability.certificate.rounding`:
  ROUND per rounding, times the roundings a term sees, times its modulus), and det Z, f'/f and
  the relative bound from :func:`stability.certificate.matrices.determinant_values`.

Where that bound exceeds the layer's RESOLVE the same Z is formed in mpmath
(:meth:`TrackDeterminant.values_mp`; the bound scaled by 10^-dps/U, as the layer's
:func:`~stability.certificate.determinant.evaluate_mp` does).
"""
from __future__ import annotations

import math

import mpmath
import numpy as np
from numpy.typing import ArrayLike

from .certificate.evaluator import Values
from .certificate.matrices import cofactor_bound, determinant_values
from .certificate.rounding import ROUND, U
from .patch import SERIES_RADIUS, SERIES_TERMS, patch_filter
from .units import TWO_PI  # noqa: F401 (re-exported)

__all__ = ["TrackDeterminant", "filter_rounding"]

# roundings per term of the evaluation (counted as in certificate.rounding)
POLE_TERM = 8        # 1/(lambda - p_n) (subtraction, Smith's division), R_n = CV_n WB_n, their product
EXPM1_TERMS = 4      # expm1(X)*cos - 2*sin^2 and e^X*sin: the library functions and products
FILTER_PRODUCTS = 5  # kappa_i*F_i*K_ij*F_j: four products
BLOCK = 1024         # points per evaluation block (its (points, poles) arrays stay in the cache)
GEMM_SIZE = 32768    # multiply-adds per matrix product (below OpenBLAS's threading threshold)
MP_SERIES_MAX = 80   # most terms of the filter's series in mpmath (|z| < 2: term 80 < 1e-200)


def filter_rounding(s: ArrayLike, phi: ArrayLike, pressure: str = "uniform") -> np.ndarray:
    """Bound of the absolute rounding error of :func:`stability.patch.patch_filter`'s F(s).

    With z = phi*s (one rounding) and the filter a weighted mean of e^(z*t), t in [-1, 1]
    (|F|, |sinh z|, |cosh z| <= cosh(Re z)), per branch of patch_filter (ROUND per rounding):

    * series in z^2 (|z| below the pressure's series radius, SERIES_TERMS terms by Horner's
      rule): (3*SERIES_TERMS + 4) roundings of sum c_n |z|^(2n) <= cosh|z|, plus the
      truncated tail <= |z|^(2T)/(2T + 1)! cosh|z|;
    * uniform sinh(z)/z: sinh's own roundings and its argument's (3 + |z|) cosh(Re z), over
      |z|, and the division: (5 + 3/|z|) cosh(Re z);
    * parabolic 3(z cosh z - sinh z)/z^3: (8 + 6 (|z| + 2)^2/|z|^3) cosh(Re z).

    A point contact (phi = 0) is exact (F = 1).

    Parameters
    ----------
    s : array_like complex
        Normalised Laplace values [1/rad].
    phi : array_like
        Patch windows [rad] (0: point contact), broadcast against ``s``.
    pressure : {"uniform", "parabolic"}
        Pressure distribution over the patch.

    Returns
    -------
    np.ndarray
        Bound of |computed F - F| [-].
    """
    phi = np.asarray(phi, dtype=float)
    z = phi * np.asarray(s, dtype=complex)
    az = np.abs(z)
    small = az < SERIES_RADIUS[pressure]
    T = SERIES_TERMS
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        ca = np.cosh(az)
        series = ROUND * (3 * T + 4) * ca + az ** (2 * T) / math.factorial(2 * T + 1) * ca
        cx = np.cosh(z.real)
        if pressure == "uniform":
            closed = ROUND * (5.0 + 3.0 / az) * cx
        else:
            closed = ROUND * (8.0 + 6.0 * (az + 2.0) ** 2 / az ** 3) * cx
    return np.where(phi == 0, 0.0, np.where(small, series, closed))


class TrackDeterminant:
    """f(s) = det Z(s) at rows of speeds: the certificate layer's evaluator protocol.

    Parameters
    ----------
    model : TracksModel
        A several-track model with K's partial fractions (``model._modal`` not None).
    windows : array_like (m,)
        Patch windows a_i = phi_i*rho_i in track 1's time [rad] (0: point contact).
    Omega : array_like
        Track 1's rotation speed of each row [rad/s].

    Attributes
    ----------
    m : int
        Number of tracks.
    Omega : np.ndarray
        Rotation speeds of the rows [rad/s].
    poles : np.ndarray complex
        K's poles p_n [rad/s] (f's poles are p_n/Omega).
    """

    def __init__(self, model, windows: ArrayLike, Omega: ArrayLike):
        p, CV, WB = model._modal
        D = model.state_space()[3]
        self.m = int(D.shape[0])
        self.poles = np.asarray(p, complex)
        R = np.einsum("in,nj->nij", CV, WB).reshape(p.size, -1)       # residues (npoles, m*m)
        self._R, self._aR = R, np.abs(R)
        self._D = D.astype(complex)
        self._Df, self._aDf = self._D.ravel(), np.abs(D).ravel()
        self._CV, self._WB = CV, WB
        self._rows, self._cols = np.divmod(np.arange(self.m * self.m), self.m)
        self._diag = np.arange(self.m) * (self.m + 1)
        self.kappa = np.asarray(model.kappa, dtype=float)
        self.rho = np.asarray(model.rho, dtype=float)
        self.a = np.broadcast_to(np.asarray(windows, float), (self.m,)).copy()
        self.patched = bool(np.any(self.a > 0))
        self._ua, self._ui = np.unique(self.a, return_inverse=True)    # distinct windows
        self.pressure = model.patch_pressure
        self.Omega = np.atleast_1d(np.asarray(Omega, dtype=float))
        self._mp: dict = {}

    def at(self, Omega: ArrayLike) -> TrackDeterminant:
        """The same function at other rows (speed-independent data shared).

        Parameters
        ----------
        Omega : array_like
            Rotation speeds of the new rows [rad/s].

        Returns
        -------
        TrackDeterminant
        """
        new = object.__new__(type(self))
        new.__dict__.update(self.__dict__)
        new.Omega = np.atleast_1d(np.asarray(Omega, dtype=float))
        new._mp = {}
        return new

    def _row_omega(self, n, rows):
        return (np.full(n, self.Omega[0]) if rows is None
                else self.Omega[np.broadcast_to(np.asarray(rows, int), (n,))])

    # ------------------------------------------------------------ double precision
    def matrices(self, s: ArrayLike, Om: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Z(s), dZ/ds and the bound of Z's entries' absolute rounding errors.

        Parameters
        ----------
        s : array_like complex (N,)
            Points [1/rad].
        Om : array_like (N,)
            Track 1's rotation speed at each point [rad/s].

        Returns
        -------
        Z, dZ : np.ndarray complex (N, m, m)
        E : np.ndarray float (N, m, m)
        """
        s = np.asarray(s, dtype=complex).ravel()
        Om = np.broadcast_to(np.asarray(Om, dtype=float), s.shape)
        N, m, npl = s.size, self.m, self.poles.size
        ri, cj = self._rows, self._cols               # entry (i, j) of the m*m, row-major
        lam = Om * s
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            w = 1.0 / (lam[:, None] - self.poles[None, :])             # (N, npoles)
            aw = np.abs(w)
            # each term R_n/(lambda - p_n): lambda's rounding relative to |lambda - p_n|, the
            # subtraction, the division, R_n's and the term's products (POLE_TERM), and the
            # (npoles + 1)-term sum
            awg = aw * (np.abs(lam)[:, None] * aw + (POLE_TERM + npl))
            w2 = w * w
            K = _gemm(w, self._R) + self._Df                            # (N, m*m)
            dK = _gemm(w2, self._R)
            dK *= -Om[:, None]
            eK = ROUND * (_gemm(awg, self._aR) + npl * self._aDf)
            aK = np.abs(K)
            kap, akap = self.kappa[ri], np.abs(self.kappa[ri])
            if self.patched:                 # F per distinct window, then per entry's row and column
                Fu, dFu = patch_filter(s[:, None], self._ua, self.pressure)
                eFu = filter_rounding(s[:, None], self._ua, self.pressure)
                F, dF, eF = Fu[:, self._ui], dFu[:, self._ui], eFu[:, self._ui]
                Fi, Fj, dFi, dFj = F[:, ri], F[:, cj], dF[:, ri], dF[:, cj]
                aFi, aFj = np.abs(Fi), np.abs(Fj)
                FF = Fi * Fj
                Z = kap * FF * K
                dZ = kap * ((dFi * Fj + Fi * dFj) * K + FF * dK)
                E = akap * (aFi * aFj * (eK + ROUND * FILTER_PRODUCTS * aK)
                            + aK * (eF[:, ri] * aFj + aFi * eF[:, cj]))
            else:
                Z = kap * K
                dZ = kap * dK
                E = akap * (eK + ROUND * aK)
            # expm1(2 pi rho s): the phase reduced mod 1 (exact), then the explicit formula
            x = TWO_PI * (self.rho[None, :] * s.real[:, None])
            y = self.rho[None, :] * s.imag[:, None]
            t = y - np.rint(y)
            em, ex = np.expm1(x), np.exp(x)
            c, sn, h = np.cos(TWO_PI * t), np.sin(TWO_PI * t), np.sin(np.pi * t)
            emc, h2 = em * c, 2.0 * h * h
            e = (emc - h2) + 1j * (ex * sn)
            # own roundings; the argument's (x: 3|X|, the phase: 2 pi (|y| + 2|t|)) times |e^w|
            ee = ROUND * (EXPM1_TERMS * (np.abs(emc) + h2 + ex * np.abs(sn))
                          + ex * (3.0 * np.abs(x) + TWO_PI * (np.abs(y) + 2.0 * np.abs(t))))
        d = self._diag
        E[:, d] += ee + ROUND * (np.abs(e) + np.abs(Z[:, d]))           # the sum's rounding
        Z[:, d] += e
        dZ[:, d] += TWO_PI * self.rho * (1.0 + e)
        E = np.where(np.isfinite(E), E, np.inf)
        return Z.reshape(N, m, m), dZ.reshape(N, m, m), E.reshape(N, m, m)

    def values(self, s: np.ndarray, rows: np.ndarray | None = None) -> Values:
        """log|f|, arg f, f'/f and the relative rounding bound (double precision).

        Parameters
        ----------
        s : ndarray complex (N,)
            Points [1/rad].
        rows : ndarray int (N,), optional
            Row (speed) of each point; None: the first row.

        Returns
        -------
        Values
        """
        s = np.asarray(s, dtype=complex).ravel()
        Om = self._row_omega(s.size, rows)
        parts = [determinant_values(*self.matrices(s[i:i + BLOCK], Om[i:i + BLOCK]))
                 for i in range(0, max(s.size, 1), BLOCK)]
        return parts[0] if len(parts) == 1 else Values.concatenate(parts)

    # ------------------------------------------------------------ mpmath
    def _mp_data(self, dps):
        got = self._mp.get(dps)
        if got is None:
            with mpmath.workdps(dps):
                c = lambda x: mpmath.mpc(complex(x))
                got = self._mp[dps] = {
                    "p": [c(x) for x in self.poles],
                    "R": [[[c(self._CV[i, n]) * c(self._WB[n, j]) for n in range(self.poles.size)]
                           for j in range(self.m)] for i in range(self.m)],          # [i][j][n]
                    "D": [[c(self._D[i, j]) for j in range(self.m)] for i in range(self.m)],
                    "coef": [_series_coefficient(self.pressure, n) for n in range(MP_SERIES_MAX)]}
        return got

    def _filter_mp(self, z, dps, coef):
        """F(z) and dF/dz in mpmath: the series for |z| < 2 (no cancellation), else the closed form."""
        if z == 0:
            return mpmath.mpf(1), mpmath.mpf(0)
        if abs(z) < 2:
            tol = mpmath.mpf(10) ** (-dps - 5)
            z2 = z * z
            f, df, zp = mpmath.mpc(0), mpmath.mpc(0), mpmath.mpc(1)     # zp = z^(2n)
            for n, cn in enumerate(coef):
                term = cn * zp
                f += term
                if n:
                    df += 2 * n * term / z
                if n > 2 and abs(term) < tol:
                    break
                zp *= z2
            return f, df
        sh, ch = mpmath.sinh(z), mpmath.cosh(z)
        if self.pressure == "uniform":
            return sh / z, (z * ch - sh) / z ** 2
        return 3 * (z * ch - sh) / z ** 3, 3 * (sh / z ** 2 - 3 * (z * ch - sh) / z ** 4)

    def matrices_mp(self, s: complex, Om: float, dps: int):
        """Z(s) and dZ/ds as mpmath matrices at ``dps`` digits (data taken exactly).

        Parameters
        ----------
        s : complex
            Point [1/rad].
        Om : float
            Track 1's rotation speed [rad/s].
        dps : int
            Decimal digits.

        Returns
        -------
        Z, dZ : mpmath.matrix (m, m)
        """
        data = self._mp_data(dps)
        m = self.m
        with mpmath.workdps(dps):
            z = mpmath.mpc(complex(s))
            Omm = mpmath.mpf(float(Om))
            lam = Omm * z
            w = [1 / (lam - pn) for pn in data["p"]]
            ww = [-Omm * x * x for x in w]
            K = [[data["D"][i][j] + mpmath.fdot(data["R"][i][j], w) for j in range(m)] for i in range(m)]
            dK = [[mpmath.fdot(data["R"][i][j], ww) for j in range(m)] for i in range(m)]
            F, dF = [], []
            for ai in self.a:
                if ai == 0:
                    F.append(mpmath.mpf(1))
                    dF.append(mpmath.mpf(0))
                    continue
                am = mpmath.mpf(float(ai))
                f, dfz = self._filter_mp(am * z, dps, data["coef"])
                F.append(f)
                dF.append(am * dfz)
            Z, dZ = mpmath.matrix(m, m), mpmath.matrix(m, m)
            for i in range(m):
                k = mpmath.mpf(float(self.kappa[i]))
                for j in range(m):
                    Z[i, j] = k * F[i] * K[i][j] * F[j]
                    dZ[i, j] = k * ((dF[i] * F[j] + F[i] * dF[j]) * K[i][j] + F[i] * F[j] * dK[i][j])
                r = 2 * mpmath.pi * mpmath.mpf(float(self.rho[i]))
                Z[i, i] += mpmath.expm1(r * z)
                dZ[i, i] += r * mpmath.exp(r * z)
        return Z, dZ

    def values_mp(self, s: np.ndarray, rows: np.ndarray | None, dps: int) -> Values:
        """As :meth:`values`, in mpmath at ``dps`` digits (a Python loop: for few points).

        The rounding bound is the double evaluation's absolute bound (its propagation through
        det, or the cofactor bound where double precision finds det Z zero) scaled by
        10^-dps/U, over the mpmath |f|.

        Parameters
        ----------
        s : ndarray complex (N,)
            Points [1/rad].
        rows : ndarray int (N,) or None
            Row of each point.
        dps : int
            Decimal digits.

        Returns
        -------
        Values
        """
        s = np.asarray(s, dtype=complex).ravel()
        Om = self._row_omega(s.size, rows)
        Z, dZ, E = self.matrices(s, Om)
        vd = determinant_values(Z, dZ, E)
        with np.errstate(over="ignore", invalid="ignore"):
            absb = np.where(np.isfinite(vd.relerr) & np.isfinite(vd.logabs),
                            vd.relerr * np.exp(vd.logabs), cofactor_bound(Z, E))
        scale = 10.0 ** (-dps) / U
        out = Values(np.full(s.size, -np.inf), np.zeros(s.size), np.full(s.size, np.inf + 0j),
                     np.full(s.size, np.inf))
        with mpmath.workdps(dps):
            for j in range(s.size):
                Zm, dZm = self.matrices_mp(s[j], Om[j], dps)
                if self.m == 2:                                    # as determinant_values
                    f = Zm[0, 0] * Zm[1, 1] - Zm[0, 1] * Zm[1, 0]
                else:
                    f = mpmath.det(Zm)
                if f == 0 or not np.isfinite(absb[j]):
                    continue
                if self.m == 2:
                    tr = (Zm[1, 1] * dZm[0, 0] - Zm[0, 1] * dZm[1, 0] - Zm[1, 0] * dZm[0, 1]
                          + Zm[0, 0] * dZm[1, 1]) / f
                else:
                    inv = mpmath.inverse(Zm)
                    tr = mpmath.fsum(inv[a, b] * dZm[b, a] for a in range(self.m) for b in range(self.m))
                la = float(mpmath.log(abs(f)))
                out.logabs[j], out.phase[j], out.dlog[j] = la, float(mpmath.arg(f)), complex(tr)
                out.relerr[j] = float(np.exp(np.log(absb[j] * scale) - la))
        return out


def _gemm(a, b):
    """a @ b in row blocks of at most GEMM_SIZE // (b's size) rows: OpenBLAS runs a product of
    more than 65536 multiply-adds on several threads, which on a shared machine costs several
    times the product itself."""
    rows = max(16, GEMM_SIZE // max(b.size, 1))
    if a.shape[0] <= rows:
        return a @ b
    return np.concatenate([a[i:i + rows] @ b for i in range(0, a.shape[0], rows)])


def _series_coefficient(pressure, n):
    """c_n of F = sum c_n z^(2n) in mpmath: 1/(2n+1)! (uniform), 3/((2n+1)! (2n+3)) (parabolic)."""
    c = 1 / mpmath.factorial(2 * n + 1)
    return c if pressure == "uniform" else 3 * c / (2 * n + 3)
