"""Determinant characteristic functions f(s) = det(sum_i A_i(s) e^(-tau_i s)) (scalar: n = 1).

The layer's general implementation of the evaluator protocol (:mod:`.evaluator`),
vectorised over the points, with its rounding bound (the model of :mod:`.rounding`):

* scalar (n = 1): Horner's rule for every p_i(s), f = sum_i p_i(s) e^(-tau_i s) and
  f' = sum_i (p_i' - tau_i p_i) e^(-tau_i s);
* matrix: M(s) = sum_(i,k) C_ik s^k e^(-tau_i s) and M'(s) as one matrix product
  (weights s^k e^(-tau_i s) of all points times the coefficient matrices); log det M from
  batched LU factorisations over the stack of points (``numpy.linalg.slogdet``) and
  f'/f = trace(M^-1 M') (Jacobi's formula): O(n^3) per point, never an expansion.

The common factor e^(max_i(-tau_i Re s)) is taken out before anything is summed, so
nothing overflows for any Re s.

Every value comes with ``relerr``, an a-priori bound of its relative rounding error
(:data:`~.rounding.ROUND` per rounding): for a scalar,
ROUND * sum_i (deg + 2 + tau_i |s|) |p_i|(|s|) |e^(-tau_i s)| over |f|; for a matrix, the
entrywise bound E (with the m (d + 1)-term sum) propagated through the determinant to
first order, |d det / det| = |trace(M^-1 dM)| <= sum_ij |M^-1_ji| (E_ij + n U |M_ij|)
(the second term is LU's backward error with partial pivoting).  Where relerr is not
small, double precision cannot decide and :func:`evaluate_mp` (mpmath) is used instead
(:class:`Evaluator`, the layer's :class:`~.evaluator.Resolver`).

The problem is anything with ``coefs`` (m, n, n, d + 1) ascending in s, ``delays`` (m,),
``n`` and ``degree`` (:class:`stability.delay.DelayProblem`).
"""
from __future__ import annotations

import mpmath
import numpy as np
from numpy.typing import ArrayLike

from typing import TYPE_CHECKING

from ..polynomials import polyder, polyval
from .evaluator import Resolver, Values
from .rouche import derivative_majorants, taylor_coefficients
from .rounding import ROUND, SAFETY, U, horner_majorant, rounding_bound
from . import mpproof

if TYPE_CHECKING:
    from ..delay.problem import DelayProblem

__all__ = ["DeterminantFunction", "Evaluator", "MpFunction", "Values", "evaluate", "evaluate_mp",
           "residual", "rouche_data", "matrix_values"]

MATRIX_ELEMENTS = 2 ** 21   # matrix entries per block of points (block = this / n^2; 32 MB per array)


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
        relerr = rounding_bound(maj) / ag
    return Values(logabs, np.angle(g), dlog, relerr)


def matrix_values(problem, s):
    """M(s) and M'(s) at the points ``s`` (N,), scaled by e^(-shift): one matrix product each.

    Parameters
    ----------
    problem : DelayProblem
        The characteristic matrix sum_i A_i(s) e^(-tau_i s).
    s : np.ndarray complex (N,)
        The points [1/time unit of the delays].

    Returns
    -------
    tuple
        ``M, dM`` (N, n, n), ``shift`` (N,), the scaled exponentials E (N, m) and the powers
        s^k (N, d + 1).
    """
    c = problem.coefs                                    # (m, n, n, d+1)
    m, n, _, d1 = c.shape
    tau = problem.delays
    N = s.size
    ex = -tau[:, None] * s[None, :]                      # (m, N)
    shift = ex.real.max(axis=0)
    E = np.exp(ex - shift).T                             # (N, m)
    k = np.arange(d1)
    pw = np.ones((N, d1), complex)                       # s^k by repeated products
    for j in range(1, d1):
        pw[:, j] = pw[:, j - 1] * s
    dpw = np.zeros((N, d1), complex)
    dpw[:, 1:] = k[1:] * pw[:, :-1]                      # k s^(k-1)
    C = c.transpose(0, 3, 1, 2).reshape(m * d1, n * n)
    W = (E[:, :, None] * pw[:, None, :]).reshape(N, m * d1)
    dW = (E[:, :, None] * (dpw[:, None, :] - tau[None, :, None] * pw[:, None, :])).reshape(N, m * d1)
    return (W @ C).reshape(N, n, n), (dW @ C).reshape(N, n, n), shift, E, pw


def _split(a):
    """Dekker's split a = hi + lo with 26-bit halves (products of halves are exact)."""
    t = 134217729.0 * a
    hi = t - (t - a)
    return hi, a - hi


def _dot2(x, y):
    """Row-wise dot products of (R, K) by (K,) in twice the working precision: (hi, lo) (R,).

    Ogita, Rump and Oishi's Dot2 (SIAM J. Sci. Comput. 26, 2005): error-free products
    (Dekker) and sums (Knuth), vectorised over the rows.
    """
    xh, xl = _split(x)
    yh, yl = _split(y)
    p = x[:, 0] * y[0]
    s = ((xh[:, 0] * yh[0] - p) + xh[:, 0] * yl[0] + xl[:, 0] * yh[0]) + xl[:, 0] * yl[0]
    for j in range(1, x.shape[1]):
        h = x[:, j] * y[j]
        r = ((xh[:, j] * yh[j] - h) + xh[:, j] * yl[j] + xl[:, j] * yh[j]) + xl[:, j] * yl[j]
        t = p + h
        z = t - p
        q = (p - (t - z)) + (h - z)
        p = t
        s = s + (q + r)
    return p, s


def _matrix_block(problem, s):
    """log|f|, arg f, f'/f and the rounding bound of a matrix problem at the points ``s``.

    M(s) = sum_(i,k) C_ik s^k e^(-tau_i s) is one matrix product of the weights
    s^k e^(-tau_i s) (N, m (d + 1)) with the coefficient matrices C_ik (m (d + 1), n^2),
    and so are M'(s) and the entries' rounding majorant; the determinant and
    trace(M^-1 M') come from batched LU factorisations over the stack of N matrices.
    """
    c = problem.coefs                                    # (m, n, n, d+1)
    m, n, _, d1 = c.shape
    tau = problem.delays
    N = s.size
    M, dM, shift, E, pw = matrix_values(problem, s)
    C = c.transpose(0, 3, 1, 2).reshape(m * d1, n * n)
    # entries' rounding: the m (d + 1)-term sum, the powers (k products), e^(-tau s) (tau |s|)
    a = np.abs(s)
    g = (m * d1 + d1 + 1) + tau[None, :, None] * a[:, None, None]            # (N, m, 1)
    Wa = (np.abs(E)[:, :, None] * np.abs(pw)[:, None, :] * g).reshape(N, m * d1)
    aC = np.abs(C).T                                     # (n^2, m (d + 1)); entries (r, c) row-major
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
        # entries' rounding bound E = sum_q Wa_q |C_q| plus LU's backward error (n eps |M|,
        # partial pivoting); sum_ij |M^-1_ji| E_ij = sum_q Wa_q <|M^-1|^T, |C_q|> (no E formed)
        ainvT = np.abs(inv).transpose(0, 2, 1).reshape(-1, n * n)
        relerr[ok] = rounding_bound(np.einsum("Nq,Nq->N", ainvT @ aC, Wa[ok])
                                    + n * np.einsum("Nk,Nk->N", ainvT, np.abs(Mi).reshape(-1, n * n)))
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
    block = max(16, MATRIX_ELEMENTS // problem.n ** 2)
    parts = [_matrix_block(problem, s[i:i + block]) for i in range(0, max(s.size, 1), block)]
    return Values.concatenate(parts)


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
        ``min(ROUND/relerr, 1)`` [-] per point: 1 where f is far from zero, of the
        order of the machine epsilon at a root.
    """
    v = evaluate(problem, s)
    with np.errstate(divide="ignore"):
        return np.minimum(ROUND / v.relerr, 1.0)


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
        def correction(s):
            _, dl, _ = self.f_dlog(s)
            if not mpmath.isfinite(dl) or dl == 0:
                return None
            return multiplicity / dl
        return mpproof.newton(correction, s0, self.dps, steps=steps)


    def refine(self, s0: complex, steps: int = 12) -> tuple:
        """A simple root of a matrix problem refined beyond double precision (mixed precision).

        Newton's method on the nonlinear eigenproblem M(s) v = 0, c^H v = 1: the residual
        M(s) v = sum_(i,k) s^k e^(-tau_i s) (C_ik v) is computed in twice double precision
        (:func:`_dot2`; the m (d + 1) scalar weights at ``dps`` digits, s kept at ``dps``);
        the bordered Jacobian [[M(s), M'(s) v], [c^H, 0]] and the corrections are double
        precision (one O(n^3) solve per step instead of an mpmath determinant and inverse).
        The iteration converges linearly, at about the rate eps * cond(Jacobian), to
        the root at about 30 digits; it stops when the correction is below
        10^-(dps/2 + 2) relative (far below what a double root keeps).

        Parameters
        ----------
        s0 : complex
            A double-precision root [1/time unit of the delays].
        steps : int
            Most refinement steps [-].

        Returns
        -------
        root : mpmath.mpc
            The refined root.
        step : float
            |last correction| [1/time unit]; inf when the Jacobian is singular.
        """
        p = self.problem
        n = p.n
        m, d1 = p.delays.size, p.degree + 1
        C = p.coefs.transpose(0, 3, 1, 2).reshape(m * d1 * n, n)          # rows of all C_ik
        Cr = np.concatenate([C.real, -C.imag], axis=1)                 # Re(C v) = [Re C, -Im C].[Re v, Im v]
        Ci = np.concatenate([C.imag, C.real], axis=1)
        with mpmath.workdps(self.dps):
            s = mpmath.mpc(s0)
            M, dM = (a[0] for a in matrix_values(p, np.array([complex(s0)]))[:2])
            try:
                _, _, vh = np.linalg.svd(M)
            except np.linalg.LinAlgError:
                return s, float("inf")
            v = vh[-1].conj()                     # right singular vector of the smallest sigma
            c = v.conj() / np.vdot(v, v).real
            step = float("inf")
            tol = 10.0 ** (-(self.dps // 2) - 2)        # beyond what a double root keeps
            taus = [mpmath.mpf(float(t)) for t in p.delays]
            for it in range(steps):
                sd = complex(s)
                if it:
                    M, dM = (a[0] for a in matrix_values(p, np.array([sd]))[:2])
                # the scale e^(-shift) of matrix_values is common to M and M': ignore it in J
                scale = mpmath.exp(max(-float(t) * sd.real for t in p.delays))
                vv = np.concatenate([v.real, v.imag])
                rh, rl = _dot2(Cr, vv)
                ih, il = _dot2(Ci, vv)
                w = [mpmath.exp(-t * s) / scale * s ** k for t in taus for k in range(d1)]
                wrh = np.array([float(x.real) for x in w])
                wih = np.array([float(x.imag) for x in w])
                wrl = np.array([float(x.real - a) for x, a in zip(w, wrh)])
                wil = np.array([float(x.imag - a) for x, a in zip(w, wih)])
                yrh, yrl, yih, yil = (a.reshape(m * d1, n).T for a in (rh, rl, ih, il))   # (n, Q)
                # r = sum_q w_q y_q with w and y in double-double: one more Dot2 per part
                re_h, re_l = _dot2(np.concatenate([yrh, yih, yrl, yrh, yil, yih], axis=1),
                                   np.concatenate([wrh, -wih, wrh, wrl, -wih, -wil]))
                im_h, im_l = _dot2(np.concatenate([yih, yrh, yil, yih, yrl, yrh], axis=1),
                                   np.concatenate([wrh, wih, wrh, wrl, wih, wil]))
                r = (re_h + re_l) + 1j * (im_h + im_l)
                J = np.zeros((n + 1, n + 1), complex)
                J[:n, :n] = M
                J[:n, n] = dM @ v
                J[n, :n] = c
                rhs = -np.concatenate([r, [c @ v - 1.0]])
                try:
                    sol = np.linalg.solve(J, rhs)
                except np.linalg.LinAlgError:
                    return s, float("inf")
                if not np.all(np.isfinite(sol)):
                    return s, float("inf")
                v = v + sol[:n]
                s = s + mpmath.mpc(complex(sol[n]))
                step = abs(complex(sol[n]))
                if step <= tol * (1 + abs(sd)):
                    break
            return s, step


def evaluate_mp(problem: DelayProblem, s: ArrayLike, dps: int,
                fun: MpFunction | None = None) -> Values:
    """As :func:`evaluate`, in mpmath at ``dps`` digits (a Python loop: for few points).

    The rounding bound is the double-precision bound scaled by 10^-dps / U, with |f|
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
            # majorant in log form: log(maj) = log(relerr_d) + logabs_d - log(ROUND)
            if np.isfinite(vd.relerr[j]) and np.isfinite(vd.logabs[j]):
                log_maj = np.log(vd.relerr[j]) + vd.logabs[j]
                relerr[j] = np.exp(log_maj - la) * (u / U)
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


class DeterminantFunction:
    """The layer's evaluator protocol (:mod:`.evaluator`) for determinant problems, one per row.

    Parameters
    ----------
    problem : DelayProblem or sequence of DelayProblem
        The characteristic function, or one per row (a batch: speeds, parameter sets);
        with a single problem ``rows`` may be None.
    """

    def __init__(self, problem):
        self.problems = list(problem) if isinstance(problem, (list, tuple)) else [problem]
        self.problem = self.problems[0]
        self.mp = {}

    def function(self, dps: int, row: int = 0) -> MpFunction:
        """The mpmath evaluator of a row at ``dps`` digits (made once, then reused).

        Parameters
        ----------
        dps : int
            Decimal digits [-].
        row : int
            The row [-].

        Returns
        -------
        MpFunction
        """
        key = dps if row == 0 else (dps, row)
        fun = self.mp.get(key)
        if fun is None:
            fun = self.mp[key] = MpFunction(self.problems[row], dps)
        return fun

    def _by_row(self, s, rows, one):
        s = np.asarray(s, complex).ravel()
        if rows is None or len(self.problems) == 1:
            return one(0, s)
        rows = np.asarray(rows, int).ravel()
        out = Values(np.empty(s.size), np.empty(s.size), np.empty(s.size, complex),
                     np.empty(s.size))
        for r in np.unique(rows):
            idx = np.flatnonzero(rows == r)
            out.put(idx, one(int(r), s[idx]))
        return out

    def values(self, s: np.ndarray, rows: np.ndarray | None = None) -> Values:
        """Double-precision values (:func:`evaluate`), each point with its row's problem.

        Parameters
        ----------
        s : ndarray complex
            Points [1/time unit of the delays].
        rows : ndarray int, optional
            Row of each point (None: the first problem).

        Returns
        -------
        Values
        """
        return self._by_row(s, rows, lambda r, z: evaluate(self.problems[r], z))

    def values_mp(self, s: np.ndarray, rows: np.ndarray | None, dps: int) -> Values:
        """mpmath values at ``dps`` digits (:func:`evaluate_mp`).

        Parameters
        ----------
        s : ndarray complex
            Points [1/time unit of the delays].
        rows : ndarray int or None
            Row of each point.
        dps : int
            Decimal digits [-].

        Returns
        -------
        Values
        """
        return self._by_row(s, rows, lambda r, z: evaluate_mp(self.problems[r], z, dps,
                                                              self.function(dps, r)))


class Evaluator(Resolver):
    """f of one problem at many points: double precision first, mpmath where it cannot decide.

    The layer's :class:`~.evaluator.Resolver` on :class:`DeterminantFunction`; one evaluator
    is shared by every contour of a solve, so its mpmath set-up (the coefficients at each
    precision) is made once.

    Parameters
    ----------
    problem : DelayProblem
        The characteristic function.

    Attributes
    ----------
    problem : DelayProblem
        The characteristic function.
    mp : dict
        dps -> :class:`MpFunction`, made on first use.
    mp_count : int
        Points evaluated in mpmath so far [-].
    """

    def __init__(self, problem: DelayProblem):
        super().__init__(DeterminantFunction(problem))
        self.problem = problem
        self.mp = self.fn.mp

    def function(self, dps: int) -> MpFunction:
        """The mpmath evaluator at ``dps`` digits (made once, then reused).

        Parameters
        ----------
        dps : int
            Decimal digits [-].

        Returns
        -------
        MpFunction
        """
        return self.fn.function(dps)


def rouche_data(problem: DelayProblem, s0: np.ndarray, rho: np.ndarray) -> tuple:
    """The data of the Rouche disc test (:func:`.rouche.rouche_disc`) for a scalar problem.

    For f = sum_i p_i(s) e^(-tau_i s) (n = 1) and the disc |s - s0| <= rho: f(s0), f'(s0),
    their rounding bounds (the model of :mod:`.rounding`: ROUND * (d + 4 + tau |s0|) * the
    sum of the terms' moduli) and M2, a bound of |f''| on the disc (from the exact Taylor
    coefficients of p_i at s0 and |e^(-tau s)| <= e^(-tau (Re s0 - rho))), all scaled by the
    common factor e^(-shift) (the test is homogeneous).

    Parameters
    ----------
    problem : DelayProblem
        A scalar (n = 1) problem.
    s0 : ndarray complex (N,)
        Disc centres [1/time unit of the delays].
    rho : ndarray float (N,)
        Disc radii [1/time unit].

    Returns
    -------
    f0, f1 : ndarray complex
        f(s0) and f'(s0) (scaled).
    e0, e1 : ndarray float
        Their rounding bounds (scaled).
    M2 : ndarray float
        Bound of |f''| on the disc (scaled).
    """
    c = problem.coefs[:, 0, 0, :]
    tau = problem.delays[None, :]
    d = c.shape[-1] - 1
    t = taylor_coefficients(c[None, :, :], s0[:, None])      # (N, m, d+1)
    p0, p1 = t[:, :, 0], (t[:, :, 1] if d >= 1 else np.zeros_like(t[:, :, 0]))
    ex = -tau * s0[:, None]
    shift = ex.real.max(axis=1, keepdims=True)
    E = np.exp(ex - shift)
    F0 = np.sum(p0 * E, axis=1)
    F1 = np.sum((p1 - tau * p0) * E, axis=1)
    aE = np.abs(E)
    x = np.abs(s0)[:, None]
    absval = horner_majorant(c, x)                            # (N, m): sum |c_k| |s0|^k
    dabs = horner_majorant(polyder(c), x)
    g = d + 4 + tau * np.abs(s0)[:, None]
    e0 = rounding_bound(np.sum(g * absval * aE, axis=1))
    e1 = rounding_bound(np.sum(g * (dabs + tau * absval) * aE, axis=1))
    b0, b1, b2 = derivative_majorants(t, rho[:, None], 3)
    Emax = np.exp(-tau * (s0.real[:, None] - rho[:, None]) - shift)
    M2 = np.sum(Emax * (b2 + 2 * tau * b1 + tau ** 2 * b0), axis=1)
    return F0, F1, e0, e1, M2
