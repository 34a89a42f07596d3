"""f(s) = det(sum_i A_i(s) e^(-tau_i s)) and f'(s)/f(s), vectorised, with a rounding bound.

Values are returned in logarithmic form (log|f|, arg f) because det of a 10 x 10
polynomial matrix at |s| ~ 1e3 is far outside the double range, while the argument
principle needs only arg f and the Newton step needs only f'/f:

* scalar (n = 1): Horner's rule for every p_i(s), f = sum_i p_i(s) e^(-tau_i s) and
  f' = sum_i (p_i' - tau_i p_i) e^(-tau_i s);
* matrix: M(s) = sum_i A_i(s) e^(-tau_i s) and M'(s); log det M from an LU
  factorisation (``numpy.linalg.slogdet``) and f'/f = trace(M^-1 M') (Jacobi's formula).

The common factor e^(max_i(-tau_i Re s)) is taken out before anything is summed, so
nothing overflows for any Re s.

Every value comes with ``relerr``, an a-priori bound of its relative rounding error
(safety factor SAFETY): for a scalar, eps * sum_i (deg + 2 + tau_i |s|) |p_i|(|s|) |e^(-tau_i s)|
over |f|; for a matrix, the same entrywise bound E propagated through the determinant to
first order, |d det / det| = |trace(M^-1 dM)| <= sum_ij |M^-1_ji| (E_ij + n eps |M_ij|)
(the second term is LU's backward error with partial pivoting).  Where relerr is not small, double
precision cannot decide and :func:`evaluate_mp` (mpmath) is used instead.
"""
from __future__ import annotations

from dataclasses import dataclass

import mpmath
import numpy as np
from numpy.typing import ArrayLike

from ..polynomials import polyder, polyval
from .problem import DelayProblem

__all__ = ["Values", "evaluate", "evaluate_mp", "residual"]

EPS = np.finfo(float).eps
SAFETY = 16.0           # factor on the a-priori rounding bound (the bound is itself generous)
MATRIX_BLOCK = 2048     # points per block for matrix problems (memory: block * n^2 complex)


@dataclass
class Values:
    """log|f|, arg f, f'/f and the relative rounding bound at each point.

    All arrays have the flattened shape of the evaluation points.

    Attributes
    ----------
    logabs : ndarray of float
        log|f(s)| [-] (natural log; -inf at an exact zero).
    phase : ndarray of float
        arg f(s) [rad], in [-pi, pi].
    dlog : ndarray of complex
        f'(s)/f(s) [time unit of the delays] (inf at an exact zero).
    relerr : ndarray of float
        A-priori bound of the relative rounding error of f(s) [-] (inf where unknown).
    """

    logabs: np.ndarray
    phase: np.ndarray
    dlog: np.ndarray
    relerr: np.ndarray


def _rows_at(c, s):
    """Polynomials c (..., d+1) ascending at every point s (N,): (..., N)."""
    return polyval(c[..., None, :], s)


def _scalar(problem, s):
    c = problem.coefs[:, 0, 0, :]                       # (m, d+1)
    tau = problem.delays[:, None]
    P = _rows_at(c, s)
    dP = _rows_at(polyder(c), s)
    ex = -tau * s[None, :]
    shift = ex.real.max(axis=0)
    E = np.exp(ex - shift)
    g = np.sum(P * E, axis=0)
    dg = np.sum((dP - tau * P) * E, axis=0)
    aE = np.abs(E)
    maj = np.sum((c.shape[-1] + 2 + tau * np.abs(s)) * _rows_at(np.abs(c), np.abs(s)) * aE, axis=0)
    with np.errstate(divide="ignore", invalid="ignore"):
        ag = np.abs(g)
        logabs = shift + np.log(ag)
        dlog = dg / g
        relerr = SAFETY * EPS * maj / ag
    return Values(logabs, np.angle(g), dlog, relerr)


def _matrix_block(problem, s):
    c = problem.coefs                                    # (m, n, n, d+1)
    tau = problem.delays
    n = problem.n
    ex = -tau[:, None] * s[None, :]                      # (m, N)
    shift = ex.real.max(axis=0)
    E = np.exp(ex - shift)                               # (m, N)
    P = _rows_at(c, s)                                   # (m, n, n, N)
    dP = _rows_at(polyder(c), s)
    M = np.einsum("iabN,iN->Nab", P, E)
    dM = np.einsum("iabN,iN->Nab", dP - tau[:, None, None, None] * P, E)
    Pabs = _rows_at(np.abs(c), np.abs(s))
    Eabs = np.einsum("iabN,iN->Nab", Pabs * (c.shape[-1] + 2 + tau[:, None, None, None]
                                             * np.abs(s)), np.abs(E))
    N = s.size
    logabs = np.full(N, -np.inf)
    phase = np.zeros(N)
    dlog = np.full(N, np.inf + 0j)
    relerr = np.full(N, np.inf)
    sign, ld = np.linalg.slogdet(M)
    ok = sign != 0
    if np.any(ok):
        Mi = M[ok]
        try:
            inv = np.linalg.inv(Mi)
        except np.linalg.LinAlgError:      # numerically singular somewhere: one at a time
            inv = np.empty_like(Mi)
            for j in range(Mi.shape[0]):
                try:
                    inv[j] = np.linalg.inv(Mi[j])
                except np.linalg.LinAlgError:
                    inv[j] = np.inf
        dlog[ok] = np.einsum("Nij,Nji->N", inv, dM[ok])
        # first order: d(det)/det = trace(M^-1 dM) <= sum_ij |M^-1_ji| |dM_ij|, with dM the
        # entries' rounding bound plus LU's backward error (n eps |M|, partial pivoting)
        relerr[ok] = SAFETY * EPS * np.einsum("Nji,Nij->N", np.abs(inv), Eabs[ok] + n * np.abs(Mi))
        logabs[ok] = n * shift[ok] + ld[ok]
        phase[ok] = np.angle(sign[ok])
    relerr = np.where(np.isfinite(relerr), relerr, np.inf)
    return Values(logabs, phase, dlog, relerr)


def evaluate(problem: DelayProblem, s: ArrayLike) -> Values:
    """log|f|, arg f, f'/f and the relative rounding bound at the points ``s`` (double precision).

    Parameters
    ----------
    problem : DelayProblem
        The characteristic function f(s) = det(sum_i A_i(s) e^(-tau_i s)).
    s : array_like complex
        Points of the s-plane [1/time unit of the delays]; any shape (flattened).

    Returns
    -------
    Values
        Arrays of the flattened shape; at an exact zero log|f| = -inf and relerr = inf.
    """
    s = np.asarray(s, dtype=complex).ravel()
    if problem.n == 1:
        return _scalar(problem, s)
    parts = [_matrix_block(problem, s[i:i + MATRIX_BLOCK]) for i in range(0, max(s.size, 1),
                                                                         MATRIX_BLOCK)]
    return Values(*(np.concatenate([getattr(p, k) for p in parts])
                    for k in ("logabs", "phase", "dlog", "relerr")))


def residual(problem: DelayProblem, s: ArrayLike) -> np.ndarray:
    """Relative residual |f(s)| / (bound of its terms) at ``s`` (about 1e-16 at a good root).

    Parameters
    ----------
    problem : DelayProblem
        The characteristic function.
    s : array_like complex
        Points [1/time unit of the delays]; any shape (flattened).

    Returns
    -------
    ndarray of float
        ``min(SAFETY*EPS/relerr, 1)`` [-] per point: 1 where f is far from zero, of the
        order of the machine epsilon at a root.
    """
    v = evaluate(problem, s)
    with np.errstate(divide="ignore"):
        return np.minimum(SAFETY * EPS / v.relerr, 1.0)


class MpFunction:
    """f and f'/f of a problem in mpmath at ``dps`` digits (coefficients taken exactly).

    Parameters
    ----------
    problem : DelayProblem
        The characteristic function.
    dps : int
        Decimal digits of the mpmath evaluation.
    """

    def __init__(self, problem: DelayProblem, dps: int):
        self.problem = problem
        self.dps = dps
        with mpmath.workdps(dps):
            self.c = [[[[mpmath.mpc(complex(x)) for x in problem.coefs[i, r, q]]
                        for q in range(problem.n)] for r in range(problem.n)]
                      for i in range(problem.delays.size)]
            self.tau = [mpmath.mpf(float(t)) for t in problem.delays]

    @staticmethod
    def _horner2(c, s):
        p = c[-1] * 1
        dp = mpmath.mpc(0)
        for x in reversed(c[:-1]):
            dp = dp * s + p
            p = p * s + x
        return p, dp

    def matrices(self, s):
        """M(s) and M'(s) as mpmath matrices (call inside ``mpmath.workdps``).

        Parameters
        ----------
        s : mpmath.mpc
            Point of the s-plane [1/time unit of the delays].

        Returns
        -------
        M, dM : mpmath.matrix
            ``M(s) = sum_i A_i(s) e^(-tau_i s)`` and its derivative with respect to s.
        """
        n = self.problem.n
        M = mpmath.matrix(n, n)
        dM = mpmath.matrix(n, n)
        for i, tau in enumerate(self.tau):
            e = mpmath.exp(-tau * s)
            for r in range(n):
                for q in range(n):
                    p, dp = self._horner2(self.c[i][r][q], s)
                    M[r, q] += p * e
                    dM[r, q] += (dp - tau * p) * e
        return M, dM

    def f_dlog(self, s):
        """f(s), f'(s)/f(s) and the Frobenius norm of M(s)^-1 at one point (inside ``workdps``).

        Parameters
        ----------
        s : mpmath.mpc
            Point of the s-plane [1/time unit of the delays].

        Returns
        -------
        f : mpmath.mpc
            det M(s).
        dlog : mpmath.mpc
            f'(s)/f(s) (Jacobi's formula trace(M^-1 M') for a matrix); inf where f = 0.
        ninv : mpmath.mpf
            ||M(s)^-1||_F (1/|f| for a scalar); inf where f = 0.
        """
        if self.problem.n == 1:                # scalar: no matrix objects
            f = df = mpmath.mpc(0)
            for i, tau in enumerate(self.tau):
                e = mpmath.exp(-tau * s) if tau else 1
                p, dp = self._horner2(self.c[i][0][0], s)
                f += p * e
                df += (dp - tau * p) * e
            if f == 0:
                return f, mpmath.inf, mpmath.inf
            return f, df / f, 1 / abs(f)
        M, dM = self.matrices(s)
        f = mpmath.det(M)
        if f == 0:
            return f, mpmath.inf, mpmath.inf
        inv = mpmath.inverse(M)
        n = self.problem.n
        tr = mpmath.fsum(inv[i, j] * dM[j, i] for i in range(n) for j in range(n))
        ninv = mpmath.sqrt(mpmath.fsum(abs(inv[i, j]) ** 2 for i in range(n) for j in range(n)))
        return f, tr, ninv

    def newton(self, s0: complex, multiplicity: int = 1, steps: int = 60) -> tuple:
        """Newton's method s <- s - m f/f' at ``dps`` digits.

        Stops when the step falls below ``10**(5 - dps)`` relative to ``1 + |s|``, when
        f'/f is not finite or zero, or after ``steps`` steps.

        Parameters
        ----------
        s0 : complex
            Starting point [1/time unit of the delays].
        multiplicity : int
            Multiplicity m of the root sought [-] (the modified Newton step for multiple roots).
        steps : int
            Most Newton steps [-].

        Returns
        -------
        root : mpmath.mpc
            The last iterate.
        step : float
            |last step| [1/time unit] (the caller judges convergence from it).
        """
        with mpmath.workdps(self.dps):
            s = mpmath.mpc(s0)
            step = mpmath.mpf(1)
            tol = mpmath.mpf(10) ** (-self.dps + 5)
            for _ in range(steps):
                _, dl, _ = self.f_dlog(s)
                if not mpmath.isfinite(dl) or dl == 0:
                    break
                step = multiplicity / dl
                s = s - step
                if abs(step) <= tol * (1 + abs(s)):
                    break
            return s, float(abs(step))


def evaluate_mp(problem: DelayProblem, s: ArrayLike, dps: int,
                fun: MpFunction | None = None) -> Values:
    """As :func:`evaluate`, in mpmath at ``dps`` digits (a Python loop: for few points).

    The rounding bound is the double-precision bound scaled by 10^-dps / eps, with |f|
    from the mpmath value.

    Parameters
    ----------
    problem : DelayProblem
        The characteristic function.
    s : array_like complex
        Points [1/time unit of the delays]; any shape (flattened).
    dps : int
        Decimal digits.
    fun : MpFunction, optional
        A prepared evaluator, reused when its ``dps`` matches.

    Returns
    -------
    Values
        As :func:`evaluate`.
    """
    s = np.asarray(s, dtype=complex).ravel()
    fun = fun if fun is not None and fun.dps == dps else MpFunction(problem, dps)
    vd = evaluate(problem, s)                    # for the majorant (rounding scale)
    logabs = np.empty(s.size)
    phase = np.empty(s.size)
    dlog = np.empty(s.size, complex)
    relerr = np.empty(s.size)
    u = 10.0 ** (-dps)
    with mpmath.workdps(dps):
        for j, z in enumerate(s):
            f, dl, _ = fun.f_dlog(mpmath.mpc(z))
            if f == 0:
                logabs[j], phase[j], dlog[j], relerr[j] = -np.inf, 0.0, np.inf, np.inf
                continue
            la = float(mpmath.log(abs(f)))
            logabs[j] = la
            phase[j] = float(mpmath.arg(f))
            dlog[j] = complex(dl)
            # majorant in log form: log(maj) = log(relerr_d) + logabs_d - log(SAFETY*EPS)
            if np.isfinite(vd.relerr[j]) and np.isfinite(vd.logabs[j]):
                log_maj = np.log(vd.relerr[j]) + vd.logabs[j]
                relerr[j] = np.exp(log_maj - la) * (u / EPS)
            else:
                relerr[j] = _mp_relerr_direct(problem, z, la, u)
    return Values(logabs, phase, dlog, relerr)


def _mp_relerr_direct(problem, z, logabs_f, u):
    """Rounding bound when the double evaluation failed (f numerically 0 there)."""
    c = problem.coefs
    tau = problem.delays
    ex = -tau * z.real
    shift = ex.max()
    P = np.abs(_rows_at(np.abs(c), np.array([abs(z)])))[..., 0]    # (m, n, n)
    ent = np.einsum("iab,i->ab", P * (c.shape[-1] + 2 + tau[:, None, None] * abs(z)),
                    np.exp(ex - shift))
    n = problem.n
    # Hadamard-type bound of det's sensitivity: n * prod of row norms
    log_maj = n * shift + np.sum(np.log(np.maximum(np.sqrt(np.sum(ent ** 2, 1)), 1e-300))) + np.log(n)
    return float(SAFETY * np.exp(log_maj - logabs_f) * u)
