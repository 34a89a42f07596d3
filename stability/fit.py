"""A stable, real, proper rational model of sampled receptances (:theory:`receptance`).

The certified solvers need a rational K; measured receptances (and the continuous rail's,
which is not rational) are sampled.  :func:`fit_receptance` fits the p x p samples
R(j*w_k) with one set of poles for every entry (common poles),

    R(lambda) ~ D + sum_n R_n/(lambda - p_n),      Re p_n < 0, D real, R_n real or conjugate pairs,

by relaxed vector fitting (Gustavsen and Semlyen 1999; the relaxed pole identification of
Gustavsen 2006): from starting poles spread over the data's band, each iteration solves a
linear least-squares problem for a scaling function sigma(lambda) with the same poles, whose
zeros are the next poles; unstable ones are flipped into Re < 0.  The residues and D then
follow from one linear least-squares fit with those poles.  Every least-squares row is
weighted by 1/||R(j*w_k)||_F, so what is minimised is the relative error

    e_k = ||R_fit(j*w_k) - R(j*w_k)||_F / ||R(j*w_k)||_F.

The order (the number of poles) is the smallest even number found whose RMS of e_k meets the
tolerance (default :data:`FIT_RTOL` = 0.5 %), capped so the fit cannot chase noise: at most
:data:`ORDER_MAX` poles and a quarter of the data's frequencies, and the search (2, 6, 10, ...
poles, then 2 fewer than the first order that meets the tolerance) stops when
:data:`PLATEAU_POLES` more poles gain less than :data:`PLATEAU_GAIN` (the residual has
reached the data's noise floor).  A :class:`FitReport` travels with the model.

Why our own: :class:`scipy.interpolate.AAA` is scalar and interpolating (not a least-squares
fit with common poles), and scikit-rf's VectorFitting fits network parameters with its own
weighting and pulls in pandas; relaxed vector fitting with common poles is a few dozen
lines of numpy.  The tests check it against AAA's poles on scalar data.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from .errors import ParameterError

__all__ = ["FitReport", "RationalFit", "fit_receptance", "vector_fit", "realise", "FIT_RTOL",
           "ORDER_MAX", "PLATEAU_GAIN", "PLATEAU_POLES", "ORDER_STEP", "VF_ITERATIONS", "VF_RMS_GAIN",
           "RESIDUAL_WINDOW"]

FIT_RTOL = 5e-3          # default tolerance: relative RMS error of the fit (section 15)
ORDER_MAX = 80           # at most this many poles, whatever the data
PLATEAU_GAIN = 0.8       # 8 more poles must bring the RMS below 0.8x, or the search stops
PLATEAU_POLES = 8
ORDER_STEP = 4           # the search tries 2, 6, 10, ... poles, then 2 fewer than the first that meets tol
VF_ITERATIONS = 12       # pole relocations per order (relaxed VF converges in a few)
VF_RMS_GAIN = 0.01       # ... fewer once an iteration improves the RMS error by less than 1 %
COMPRESS = 0.5          # pole identification on the components above 0.5*tol (of the largest)
RESIDUAL_WINDOW = 5      # the local error level: RMS of e_k over +-5 neighbouring frequencies
RANK_RTOL = 1e-12        # singular values of a residue below this times its largest are dropped


# ---------------------------------------------------------------- the vector fitting core
def _basis(s: np.ndarray, poles: np.ndarray) -> np.ndarray:
    """Real-coefficient partial-fraction basis (N, n): 1/(s - a) for a real pole; for a pair
    (a, conj a) 1/(s-a) + 1/(s-conj a) and j/(s-a) - j/(s-conj a) (coefficients c1 + j c2 = residue)."""
    Phi = np.empty((s.size, poles.size), complex)
    i = 0
    while i < poles.size:
        a = poles[i]
        if a.imag == 0:
            Phi[:, i] = 1.0 / (s - a)
            i += 1
        else:
            g1, g2 = 1.0 / (s - a), 1.0 / (s - np.conj(a))
            Phi[:, i] = g1 + g2
            Phi[:, i + 1] = 1j * g1 - 1j * g2
            i += 2
    return Phi


def _real_form(poles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(A, b) with sum_n c_n phi_n(s) = c^T (sI - A)^-1 b for the basis of :func:`_basis`."""
    n = poles.size
    A = np.zeros((n, n))
    b = np.zeros(n)
    i = 0
    while i < n:
        a = poles[i]
        if a.imag == 0:
            A[i, i] = a.real
            b[i] = 1.0
            i += 1
        else:
            A[i:i + 2, i:i + 2] = [[a.real, a.imag], [-a.imag, a.real]]
            b[i] = 2.0
            i += 2
    return A, b


def _canonical(poles: np.ndarray) -> np.ndarray:
    """Poles flipped into Re < 0, real ones first, pairs as (a, conj a) with Im a > 0."""
    p = np.asarray(poles, complex)
    p = np.where(p.real > 0, -p.real + 1j * p.imag, p)
    scale = np.maximum(np.abs(p), 1e-300)
    real = p[np.abs(p.imag) <= 1e-12 * scale].real
    cplx = p[p.imag > 1e-12 * scale]
    out = [complex(x) for x in np.sort(real)]
    for a in cplx[np.argsort(cplx.imag)]:
        out += [complex(a), complex(np.conj(a))]
    return np.array(out, complex)


def _stack(M: np.ndarray) -> np.ndarray:
    """Complex rows as real rows: [Re; Im] along the row axis (-2)."""
    return np.concatenate([M.real, M.imag], axis=-2)


def _starting_poles(w_lo: float, w_hi: float, n: int) -> np.ndarray:
    """n/2 lightly damped pairs log-spaced over the band (Gustavsen's start), scaled units."""
    beta = np.geomspace(w_lo, w_hi, n // 2)
    p = []
    for b in beta:
        p += [complex(-b / 100, b), complex(-b / 100, -b)]
    if n % 2:
        p = [complex(-math.sqrt(w_lo * w_hi), 0.0)] + p
    return _canonical(np.array(p))


def _relocate(s, H, w, poles):
    """One relaxed pole identification: the zeros of sigma, flipped stable."""
    N, nc = H.shape
    n = poles.size
    Phi = _basis(s, poles)
    P1 = np.hstack([Phi, np.ones((N, 1))]) * w[:, None]             # (N, n+1)
    # per entry e: [P1, -H_e P1] [x_e; y] = 0; eliminating x_e leaves the part of -H_e P1
    # orthogonal to range(P1) (the R22 block of the QR of [P1, -H_e P1]), the same P1 for all e
    Q1 = np.linalg.qr(_stack(P1))[0]                               # (2N, n+1)
    Bm = _stack(-H.T[:, :, None] * P1[None])                       # (nc, 2N, n+1)
    Bm = Bm - Q1[None] @ (Q1.T[None] @ Bm)
    rows = np.linalg.qr(Bm, mode="r").reshape(-1, n + 1)
    # relaxation (Gustavsen 2006): Re sum_k sigma(s_k) = N, weighted as the data
    scale = np.linalg.norm(w[:, None] * H) / N
    relax = scale * np.concatenate([np.sum(Phi, axis=0).real, [N]])
    Ms = np.vstack([rows, relax])
    rhs = np.zeros(Ms.shape[0])
    rhs[-1] = scale * N
    col = np.linalg.norm(Ms, axis=0)
    col[col == 0] = 1.0
    y = np.linalg.lstsq(Ms / col, rhs, rcond=None)[0] / col
    ct, dt = y[:n], y[n]
    if abs(dt) < 1e-8:                                              # relaxation degenerate: fix d = 1
        dt = 1.0
        col = np.linalg.norm(rows[:, :n], axis=0)
        col[col == 0] = 1.0
        ct = np.linalg.lstsq(rows[:, :n] / col, -rows[:, n], rcond=None)[0] / col
    A, b = _real_form(poles)
    return _canonical(np.linalg.eigvals(A - np.outer(b, ct) / dt))


def _residues(s, H, w, poles):
    """Least-squares residues (n, nc) complex and constant (nc,) real with the given poles."""
    N = s.size
    n = poles.size
    Phi = _basis(s, poles)
    P1 = np.hstack([Phi, np.ones((N, 1))]) * w[:, None]
    M = _stack(P1)
    rhs = _stack(H * w[:, None])
    col = np.linalg.norm(M, axis=0)
    col[col == 0] = 1.0
    x = np.linalg.lstsq(M / col, rhs, rcond=None)[0] / col[:, None]
    c, d = x[:n], x[n]
    res = np.empty((n, H.shape[1]), complex)
    i = 0
    while i < n:
        if poles[i].imag == 0:
            res[i] = c[i]
            i += 1
        else:
            r = c[i] + 1j * c[i + 1]
            res[i], res[i + 1] = r, np.conj(r)
            i += 2
    return res, d


def vector_fit(omega: ArrayLike, H: ArrayLike, order: int, weight: ArrayLike | None = None,
               iterations: int = VF_ITERATIONS,
               compress: float = 1e-12) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Relaxed vector fitting with common poles: H(j*w) ~ d + sum_n r_n/(j*w - p_n).

    Parameters
    ----------
    omega : array_like
        Angular frequencies [rad/s] (N,), >= 0.
    H : array_like, complex
        Samples (N, nc): nc functions sharing the poles.
    order : int
        Number of poles n >= 1.
    weight : array_like, optional
        Row weights (N,) (default 1/||H(j*w_k)||: relative error).
    iterations : int
        Pole relocations at most (fewer once the RMS error settles, :data:`VF_RMS_GAIN`).
    compress : float
        The poles are identified on the weighted data's principal components of singular
        value >= compress times the largest (the residues are fitted to all the data).

    Returns
    -------
    poles : np.ndarray, complex (n,)
        Re < 0; real poles first, then pairs (a, conj a) [rad/s].
    residues : np.ndarray, complex (n, nc)
        Conjugate for conjugate poles, real for real ones.
    d : np.ndarray, real (nc,)
        The constant term (value at infinite frequency).
    """
    omega = np.asarray(omega, dtype=float)
    H = np.asarray(H, dtype=complex)
    if H.ndim == 1:
        H = H[:, None]
    w = (1.0 / np.maximum(np.linalg.norm(H, axis=1), 1e-300)) if weight is None \
        else np.asarray(weight, dtype=float)
    w0 = float(omega.max())                                      # frequencies scaled to O(1)
    s = 1j * omega / w0
    pos = omega[omega > 0]
    lo = max(float(pos.min()) if pos.size else w0 * 1e-3, w0 * 1e-4) / w0
    poles = _starting_poles(lo, 1.0, int(order))
    # the poles are identified on the data's principal components above compress*(the largest)
    # (weighted as the fit): a symmetric receptance repeats entries, the rails' zero block adds
    # nothing, and components below the tolerance cannot hold a pole the fit needs
    U, S, _ = np.linalg.svd(w[:, None] * H, full_matrices=False)
    r = max(1, int(np.sum(S >= compress * S[0]))) if S.size and S[0] > 0 else 1
    Hid = U[:, :r] * S[:r] / np.where(w > 0, w, 1.0)[:, None]
    best = (math.inf, poles)
    for it in range(int(iterations)):
        poles = _relocate(s, Hid, w, poles)
        res, d = _residues(s, H, w, poles)
        fit = (1.0 / (s[:, None] - poles)) @ res + d
        rms = float(np.sqrt(np.mean((np.linalg.norm(fit - H, axis=1) * w) ** 2)))
        gained = rms < (1.0 - VF_RMS_GAIN) * best[0]
        if rms < best[0]:
            best = (rms, poles)
        if it >= 2 and not gained:                                   # the relocation has settled
            break
    poles = best[1]
    res, d = _residues(s, H, w, poles)
    return poles * w0, res * w0, d


# ---------------------------------------------------------------- realisation
def realise(poles: np.ndarray, residues: np.ndarray, D: np.ndarray) -> tuple[np.ndarray, ...]:
    """A real state space of D + sum_n R_n/(lambda - p_n) (Gilbert's, one block per pole).

    Each residue is factored R_n = U S V^H (rank r_n by :data:`RANK_RTOL`); a real pole gives
    r_n states, a conjugate pair 2*r_n real states.

    Parameters
    ----------
    poles : np.ndarray, complex (n,)
        As :func:`vector_fit` returns them (pairs adjacent, Im > 0 first).
    residues : np.ndarray, complex (n, p, p)
    D : np.ndarray, real (p, p)

    Returns
    -------
    A, B, C, D : np.ndarray
        Real, (ns, ns), (ns, p), (p, ns), (p, p).
    """
    p = D.shape[0]
    As, Bs, Cs = [], [], []
    i = 0
    while i < poles.size:
        a = poles[i]
        U, S, Vh = np.linalg.svd(residues[i])
        r = int(np.sum(S > RANK_RTOL * max(S[0], 1e-300))) if S[0] > 0 else 0
        U, G = U[:, :r], S[:r, None] * Vh[:r]
        if a.imag == 0:
            As.append(a.real * np.eye(r))
            Bs.append(G.real)
            Cs.append(U.real)
            i += 1
        else:
            eye = np.eye(r)
            As.append(np.block([[a.real * eye, -a.imag * eye], [a.imag * eye, a.real * eye]]))
            Bs.append(np.vstack([G.real, G.imag]))
            Cs.append(np.hstack([2 * U.real, -2 * U.imag]))
            i += 2
    ns = sum(x.shape[0] for x in As)
    A = np.zeros((ns, ns))
    B = np.zeros((ns, p))
    C = np.zeros((p, ns))
    k = 0
    for a_, b_, c_ in zip(As, Bs, Cs):
        q = a_.shape[0]
        A[k:k + q, k:k + q] = a_
        B[k:k + q] = b_
        C[:, k:k + q] = c_
        k += q
    return A, B, C, np.asarray(D, dtype=float).copy()


# ---------------------------------------------------------------- the result
@dataclass(frozen=True)
class FitReport:
    """How well a rational model meets its data (:theory:`receptance`).

    Attributes
    ----------
    order : int
        Number of poles [-].
    rms, max : float
        RMS and largest relative error e_k = ||R_fit - R||_F/||R||_F over the data [-].
    f_min, f_max : float
        The data's frequency range [Hz].
    tol : float
        The tolerance asked for (relative RMS) [-].
    converged : bool
        The RMS meets the tolerance.
    message : str
        Why the order was chosen.
    n_freq : int
        Number of data frequencies.
    source : str
        What was fitted (a file name, "rail").
    """

    order: int
    rms: float
    max: float
    f_min: float
    f_max: float
    tol: float
    converged: bool
    message: str
    n_freq: int
    source: str = ""

    def statement(self) -> str:
        """The fit in one line, e.g. ``fit of rail.csv: order 4, RMS 1.2e-13, max 3e-13, data 1-3000 Hz``."""
        what = f"fit of {self.source}" if self.source else "fit"
        flag = "" if self.converged else f" (tolerance {self.tol:.2g} not met: {self.message})"
        return (f"{what}: order {self.order}, relative error RMS {self.rms:.2g}, max {self.max:.2g}, "
                f"data {self.f_min:.4g}-{self.f_max:.4g} Hz ({self.n_freq} frequencies){flag}")

    def as_dict(self) -> dict:
        """The report as JSON: order, rms, max, f_min_hz, f_max_hz, tol, converged, message."""
        return {"source": self.source, "order": self.order, "rms": self.rms, "max": self.max,
                "f_min_hz": self.f_min, "f_max_hz": self.f_max, "n_freq": self.n_freq, "tol": self.tol,
                "converged": self.converged, "message": self.message}


@dataclass(frozen=True, eq=False)
class RationalFit:
    """A fitted receptance D + sum_n R_n/(lambda - p_n) with its data and :class:`FitReport`.

    Attributes
    ----------
    poles : np.ndarray, complex (n,)
        Poles [rad/s], Re < 0.
    residues : np.ndarray, complex (n, p, p)
        Residues [m/N * rad/s].
    D : np.ndarray (p, p)
        Value at infinite frequency [m/N].
    frequency_hz : np.ndarray
        The data's frequencies [Hz].
    data : np.ndarray, complex (nf, p, p)
        The data [m/N].
    error : np.ndarray (nf,)
        Local relative error level of the fit at each data frequency (RMS of e_k over
        +-:data:`RESIDUAL_WINDOW` neighbours) [-].
    uncertainty : float
        The data's stated relative error [-].
    report : FitReport
    """

    poles: np.ndarray
    residues: np.ndarray
    D: np.ndarray
    frequency_hz: np.ndarray
    data: np.ndarray
    error: np.ndarray
    uncertainty: float
    report: FitReport

    @property
    def p(self) -> int:
        """Number of contacts [-]."""
        return int(self.D.shape[0])

    def receptance(self, lam: ArrayLike) -> np.ndarray:
        """The fitted R(lambda) [m/N], shape ``lam.shape + (p, p)``.

        Parameters
        ----------
        lam : array_like, complex
            Physical Laplace values [rad/s].

        Returns
        -------
        np.ndarray, complex
        """
        lam = np.asarray(lam, dtype=complex)
        g = 1.0 / (lam[..., None] - self.poles)
        return np.einsum("...n,nij->...ij", g, self.residues) + self.D

    def state_space(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The fit as a real state space (force in [N], displacement out [m]) (:func:`realise`).

        Returns
        -------
        A, B, C, D : np.ndarray
        """
        return realise(self.poles, self.residues, self.D)

    def relative_error(self, omega: ArrayLike) -> np.ndarray:
        """The fit's relative error level eps(W) [-] plus the stated uncertainty, at W [rad/s].

        Sampled: the local RMS of the residual at the data frequencies, interpolated
        linearly in log-frequency, held constant beyond the data's ends.

        Parameters
        ----------
        omega : array_like
            Angular frequencies [rad/s].

        Returns
        -------
        np.ndarray
        """
        lf = np.log(np.maximum(self.frequency_hz, 1e-300))
        x = np.log(np.maximum(np.asarray(omega, dtype=float) / (2 * math.pi), 1e-300))
        return np.interp(x, lf, self.error) + self.uncertainty

    def error_bound(self, omega: ArrayLike) -> np.ndarray:
        """Bound on ||R_true - R_fit||_2 [m/N] at W [rad/s]: eps(W)*||R_fit(jW)||_F*(1 + fit error).

        Parameters
        ----------
        omega : array_like
            Angular frequencies [rad/s].

        Returns
        -------
        np.ndarray
        """
        omega = np.asarray(omega, dtype=float)
        eps = self.relative_error(omega)
        fit_only = eps - self.uncertainty
        return eps * (1.0 + fit_only) * np.linalg.norm(self.receptance(1j * omega), axis=(-2, -1))

    def plot(self, ax=None):
        """Data against fit, magnitude and phase per entry (:func:`stability.fitplot.plot_fit`).

        Parameters
        ----------
        ax : array of matplotlib Axes, optional
            2 x (p*p) axes (magnitude row, phase row); new ones by default.

        Returns
        -------
        matplotlib.figure.Figure
        """
        from .fitplot import plot_fit
        return plot_fit(self, ax)


def _relative_errors(fitR: np.ndarray, R: np.ndarray) -> np.ndarray:
    return np.linalg.norm(fitR - R, axis=(-2, -1)) / np.maximum(np.linalg.norm(R, axis=(-2, -1)), 1e-300)


def _local_rms(e: np.ndarray) -> np.ndarray:
    k = RESIDUAL_WINDOW
    sq = np.concatenate([[0.0], np.cumsum(e ** 2)])
    i = np.arange(e.size)
    lo, hi = np.maximum(i - k, 0), np.minimum(i + k + 1, e.size)
    return np.sqrt((sq[hi] - sq[lo]) / (hi - lo))


def fit_receptance(frequency_hz: ArrayLike, R: ArrayLike, tol: float = FIT_RTOL, uncertainty: float = 0.0,
                   max_order: int | None = None, order: int | None = None, source: str = "") -> RationalFit:
    """Fit sampled receptances by a stable, real, proper rational model with common poles.

    Parameters
    ----------
    frequency_hz : array_like
        Frequencies [Hz] (nf,), increasing, >= 0.
    R : array_like, complex
        Receptances [m/N] (nf, p, p).
    tol : float
        Relative RMS error to meet (default :data:`FIT_RTOL`).
    uncertainty : float
        The data's stated relative error [-] (carried into the error bound).
    max_order : int, optional
        Cap on the order (default min(ORDER_MAX, nf/4)).
    order : int, optional
        Fit exactly this order (no search).
    source : str
        Name of what is fitted, for the report.

    Returns
    -------
    RationalFit

    Raises
    ------
    ParameterError
        Bad tolerance or order, or data that is zero everywhere.
    """
    f = np.asarray(frequency_hz, dtype=float)
    R = np.asarray(R, dtype=complex)
    if R.ndim == 1:
        R = R[:, None, None]
    nf, shape = R.shape[0], R.shape[1:]
    if not (isinstance(tol, (int, float)) and 0 < tol < 1):
        raise ParameterError(f"fit tolerance = {tol!r} must be a relative error > 0 and < 1", name="fit_tol")
    if not np.any(R):
        raise ParameterError(f"the receptance data{' of ' + source if source else ''} is zero everywhere: "
                             "nothing to fit")
    cap = min(ORDER_MAX, max(2, nf // 4)) if max_order is None else int(max_order)
    if order is not None and not (isinstance(order, (int, np.integer)) and 1 <= order <= max(cap, 1)):
        raise ParameterError(f"fit order = {order!r} must be an integer from 1 to {cap}", name="fit_order")
    omega = 2 * math.pi * f
    H = R.reshape(nf, -1)
    w = 1.0 / np.maximum(np.linalg.norm(H, axis=1), 1e-300)
    zero_rows = np.linalg.norm(H, axis=1) == 0
    w[zero_rows] = 0.0

    def attempt(n):
        poles, res, d = vector_fit(omega, H, n, weight=w, compress=COMPRESS * tol)
        fitR = (np.einsum("kn,nc->kc", 1.0 / (1j * omega[:, None] - poles), res) + d).reshape(R.shape)
        e = _relative_errors(fitR, R)
        e[zero_rows] = 0.0
        return poles, res, d, e, float(np.sqrt(np.mean(e ** 2)))

    tried = {}
    if order is not None:
        n_pick = int(order)
        tried[n_pick] = attempt(n_pick)
        msg = f"order {n_pick} asked for"
    else:
        n_pick, msg = None, ""
        n = 2
        while n <= cap:
            tried[n] = attempt(n)
            rms = tried[n][4]
            if rms <= tol:                          # the search steps 4 poles: 2 fewer may do
                n_pick = n
                if n - 2 >= 2 and n - 2 not in tried:
                    tried[n - 2] = attempt(n - 2)
                    n_pick = n - 2 if tried[n - 2][4] <= tol else n
                msg = f"the smallest order with RMS <= {tol:.2g}"
                break
            earlier = [tried[k][4] for k in tried if k <= n - PLATEAU_POLES]
            if earlier and rms > PLATEAU_GAIN * min(earlier):
                msg = (f"the residual levelled off at {rms:.2g} from order {n - PLATEAU_POLES} to {n} "
                       "(the data's noise floor): higher orders would fit noise")
                break
            n += ORDER_STEP
        else:
            msg = f"the order cap {cap} (ORDER_MAX, or a quarter of the {nf} frequencies) was reached"
        if n_pick is None:
            best = min(v[4] for v in tried.values())
            n_pick = min(k for k, v in tried.items() if v[4] <= 1.1 * best)
    poles, res, d, e, rms = tried[n_pick]
    report = FitReport(order=int(n_pick), rms=rms, max=float(e.max()), f_min=float(f[0]), f_max=float(f[-1]),
                       tol=float(tol), converged=bool(rms <= tol), message=msg, n_freq=int(nf), source=source)
    arr = lambda x: (x.setflags(write=False), x)[1]
    return RationalFit(poles=arr(poles), residues=arr(res.reshape((-1,) + shape)),
                       D=arr(d.real.reshape(shape)),
                       frequency_hz=arr(f.copy()), data=arr(R.copy()), error=arr(_local_rms(e)),
                       uncertainty=float(uncertainty), report=report)
