"""Characteristic matrix A(s) and its determinant (:theory:`tyre-models, wear-loop`).

Time is normalised by the rotation (tau = Omega*t, eqs. 3.23-3.27), so the
delay of one revolution is the term e^(-2*pi*s) and Im s of a root is the number
of waves (spots) per revolution.

Structure used throughout (:theory:`wear-loop`)::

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


from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from .certificate.rounding import EIG_GROWTH, NORM_GROWTH, rounding_bound, rounding_factor, upper
from .errors import ParameterError
from .patch import patch_angle, patch_filter, patch_filter_bound
from .mechanics import STRUCTURAL_ZERO_RTOL  # noqa: F401 (re-exported)
from .polynomials import (compact_rows, pad, polyder, polymul, polyroots_rows, polyval,  # noqa: F401 (re-exported)
                          polyval_rows, scale_to_rotation)
from .units import KMH, TWO_PI  # noqa: F401 (re-exported)

if TYPE_CHECKING:
    from .models import QuarterCarModel, TyreModel

__all__ = ["LOG1P_SWITCH", "log1p_complex", "log_abs_mu", "expm1_complex", "mechanical_polynomials",
           "wear_loop_polynomials", "WearLoopBatch", "TrackSystem", "idle_tracks", "det_A",
           "det_A_and_derivative", "wear_multiplier", "belt_response", "characteristic_matrix",
           "UNDAMPED_TOL", "undamped_mechanics"]



# ----------------------------------------------------------------- the wear term's digits
LOG1P_SWITCH = 0.5     # |w| below this: ln|1 + w| from log1p(2*Re w + |w|^2), no 1 - (1 - x)


def log1p_complex(w: ArrayLike) -> np.ndarray:
    """Log(1 + w), principal branch, accurate to rounding of w itself as w -> 0.

    The real part ln|1 + w| = log1p(2*Re w + |w|^2)/2 keeps its digits when |w| is
    far below 1 (a real wear rate: mu = 1 + w with w ~ 1e-13); the imaginary part is
    atan2(Im w, 1 + Re w).  ``np.log1p`` of a complex number does not do this.
    Where 2*Re w + |w|^2 = 0 the modulus |mu| is 1: this is the band-edge condition
    2*Re G = kappa*|G|^2 for mu = 1 - kappa*G (:theory:`general-loop, patch, wear-laws`), without
    cancellation.

    Parameters
    ----------
    w : array_like, complex
        The wear term mu - 1 [-].

    Returns
    -------
    np.ndarray, complex
        Log(1 + w) [-].
    """
    w = np.asarray(w, dtype=complex)
    out = np.empty(w.shape, complex)
    out.real = log_abs_mu(w)
    out.imag = np.arctan2(w.imag, 1.0 + w.real)
    return out


def log_abs_mu(w: ArrayLike) -> np.ndarray:
    """ln|1 + w| without cancellation (the real part of :func:`log1p_complex`).

    Parameters
    ----------
    w : array_like, complex
        The wear term mu - 1 [-].

    Returns
    -------
    np.ndarray
        ln|mu| [-]; its sign is the sign of 2*Re w + |w|^2.
    """
    w = np.asarray(w, dtype=complex)
    wr, wi = w.real, w.imag
    a2 = wr * wr + wi * wi                         # |w|^2
    x = 2.0 * wr + a2
    with np.errstate(divide="ignore", invalid="ignore"):
        small = a2 < LOG1P_SWITCH ** 2
        if np.all(small):
            return 0.5 * np.log1p(x)
        return np.where(small, 0.5 * np.log1p(np.where(small, x, 0.0)), np.log(np.abs(1.0 + w)))


def expm1_complex(z: ArrayLike) -> np.ndarray:
    """e^z - 1 for complex z, accurate to rounding relative to |e^z - 1| as z -> 0.

    Re = expm1(x)*cos(y) - 2*sin(y/2)^2, Im = e^x*sin(y) (z = x + j*y).

    Parameters
    ----------
    z : array_like, complex
        Argument [-].

    Returns
    -------
    np.ndarray, complex
        e^z - 1 [-].
    """
    z = np.asarray(z, dtype=complex)
    x, y = z.real, z.imag
    with np.errstate(over="ignore", invalid="ignore"):
        sh = np.sin(0.5 * y)
        return (np.expm1(x) * np.cos(y) - 2.0 * sh * sh) + 1j * (np.exp(x) * np.sin(y))


# ----------------------------------------------------------------- polynomials
def mechanical_polynomials(model: TyreModel | QuarterCarModel) -> tuple[np.ndarray, np.ndarray]:
    """Physical-frequency polynomials of the mechanical block (:theory:`wear-loop`).

    Tyre: D = P = mb*l^2 + kb*l + cb + cr (eq. 3.29), adj11 = 1.
    Quarter car: the 3x3 block a11..a33 of eq. 3.58.  Both from the model's
    :meth:`~stability.models.PointContactModel.mechanics` (:mod:`stability.mechanics`).

    Parameters
    ----------
    model : TyreModel or QuarterCarModel
        The model (masses [kg], stiffnesses [N/m], dampings [Ns/m]); array-valued
        parameters give a batch.

    Returns
    -------
    D : np.ndarray
        Ascending coefficients in lambda [rad/s] of det M(lambda), shape
        ``model.shape + (n,)``; coefficient i in [N/m * (s/rad)^i] (tyre) or
        [(N/m)^3 * (s/rad)^i] (quarter car).
    adj11 : np.ndarray
        Ascending coefficients in lambda of the cofactor [adj M]_11 (1 for the tyre;
        [(N/m)^2 * (s/rad)^i] for the quarter car).
    """
    return _mechanics(model).polynomials()


def _mechanics(model):
    """The model's point-contact mechanics, or a ParameterError for a model given by K only."""
    mech = getattr(model, "mechanics", None)
    if mech is None:
        raise ParameterError(f"the {model.kind} model '{model.name}' is given by its contact "
                             "stiffness K only: it has no masses, so no matrix A(s) or belt "
                             "response; use det_A, wear_multiplier or model.K")
    return mech()


def wear_loop_polynomials(model, cwear: ArrayLike | None = None) -> tuple:
    """The wear loop mu(lambda) = 1 + Q(lambda)/D(lambda) in physical frequency
    (:theory:`wear-loop, general-loop`).

    mu = 1 - kappa*K(lambda) with the model's dynamic contact stiffness
    K = num/den [N/m] (:meth:`~stability.models.ModelBase.contact_stiffness`) and the
    wear law's kappa [m/N]: D = den (the mechanical poles) and Q = -kappa*num.  For the
    shipped models den = det M and num = cr*(det M - cr*adj11), kappa = Cwear/cr, so
    Q = Cwear*(cr*adj11 - det M) and mu = 1 - Cwear + Cwear*cr*adj11/det M exactly as
    in section 7.  K(0) below the rounding of its terms is 0 already in num: the
    structural root s = 0.

    Parameters
    ----------
    model : TyreModel, QuarterCarModel or VehicleModel
        The model; array-valued parameters give arrays of polynomials.
    cwear : array_like, optional
        Pin the wear coefficient [-] instead of the model's (kappa = Cwear/K(inf)).

    Returns
    -------
    D, Q : np.ndarray
        Ascending coefficients in lambda [rad/s], shape ``model.shape + (n,)``
        (Q padded to the length of D).
    C : np.ndarray or float
        The wear coefficient Cwear = kappa*K(inf) [-] (reported; eq. 3.22).
    """
    C = model.cwear if cwear is None else np.asarray(cwear, dtype=float)
    num, den = model.contact_stiffness()
    kappa = model.kappa if cwear is None else C / model.K_inf
    return den, -np.asarray(kappa, dtype=float)[..., None] * num, C


# ----------------------------------------------------------------- batches
class WearLoopBatch:
    """The wear loop's batch: a flat batch of characteristic quasi-polynomials
    e^(-2*pi*s)*N(s) - D(s), one per row (speeds x parameter sets).

    (Any other delay system is a :class:`stability.delay.DelayProblem`; this class is the
    wear loop's structured form, which the fast solver works on.)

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
        The model; array-valued parameters give a batch.
    speed : array_like
        Forward speed [km/h].
    cwear : array_like, optional
        Pin the wear coefficient [-] instead of eq. 3.22.

    Attributes
    ----------
    shape : tuple of int
        Broadcast shape of (speed, model parameters).
    size : int
        Number of flat rows.
    speed : np.ndarray
        Forward speed per row [km/h].
    Omega : np.ndarray
        Rotation speed per row, v/r [rad/s].
    C : np.ndarray
        Wear coefficient Cwear per row [-] (eq. 3.22).
    cr : np.ndarray
        Residual stiffness per row [N/m].
    Dphys, Aphys : np.ndarray
        Ascending coefficients in lambda [rad/s] of det M and adj11, one row each.
    D, A, dD, dA : np.ndarray
        The same in normalised s [1/rad], and their s-derivatives.
    structural_zero : bool
        True for the quarter car, whose s = 0 root is structural (:theory:`wear-loop`).
    """

    #: Number of wear tracks (this class: one; several: :class:`~stability.tracks_roots.TrackSystem`).
    m = 1
    #: All tracks have one radius (always, for one track).
    equal_radii = True
    #: The chain root of strip k is one scalar function s_k(p, V) with the closed-form chain
    #: Newton and its implicit-function derivatives (:func:`~stability.wearloop.chain.chain_root`,
    #: :func:`~stability.sensitivity.root_sensitivity`): the chart can continue its boundaries.
    scalar_chain = True

    def __new__(cls, model=None, speed=None, cwear=None):
        # a model with several wear tracks has the matrix structure: its batch is a TrackSystem
        if cls is WearLoopBatch and getattr(model, "m", 1) > 1:
            return object.__new__(TrackSystem)
        return object.__new__(cls)

    def __init__(self, model: TyreModel | QuarterCarModel, speed: ArrayLike,
                 cwear: ArrayLike | None = None):
        Dp, Qp, C = wear_loop_polynomials(model, cwear)
        phi = patch_angle(getattr(model, "patch_length", 0.0), model.r)
        # a parameter mu does not depend on keeps its axis (model.shape)
        pshape = np.broadcast_shapes(Dp.shape[:-1], Qp.shape[:-1], np.shape(C), np.shape(model.r),
                                     model.shape, np.shape(phi))
        self._setup(model, pshape, Dp, Qp, C, model.r, phi, None)
        self._set_speed(speed)

    def _setup(self, model, pshape, Dp, Qp, C, r, phi, phys_poles):
        """The speed-independent part: the model's wear-loop polynomials on ``pshape``."""
        self.model = model
        self.kind = model.kind
        self._pshape = pshape
        self._Dp = np.broadcast_to(Dp, pshape + Dp.shape[-1:])
        self._Qp = np.broadcast_to(Qp, pshape + Qp.shape[-1:])
        self._C = np.broadcast_to(np.asarray(C, dtype=float), pshape)
        self._r = np.broadcast_to(np.asarray(r, dtype=float), pshape)
        self._phi = np.broadcast_to(phi, pshape)
        self.pressure = getattr(model, "patch_pressure", "uniform")
        self.has_patch = bool(np.any(self._phi > 0))
        # s = 0 is an exact root where the wear term vanishes at zero frequency (K(0) = 0)
        self.structural_zero = bool(np.all(self._Qp[..., 0] == 0)) and bool(np.any(self._Qp != 0))
        self._phys_poles = phys_poles
        self._subset = False

    def _same_model(self) -> WearLoopBatch:
        """A new, speed-less system sharing this one's speed-independent part."""
        new = WearLoopBatch.__new__(WearLoopBatch)
        new._setup(self.model, self._pshape, self._Dp, self._Qp, self._C, self._r, self._phi,
                   self._phys_poles)
        return new

    def at_speeds(self, speed: ArrayLike) -> WearLoopBatch:
        """The same system at other speeds, from the cached physical coefficients.

        Parameters
        ----------
        speed : array_like
            Forward speed [km/h]; broadcasts against the model's parameter shape.

        Returns
        -------
        WearLoopBatch
            A new batch; the speed-independent physical poles are shared.

        Raises
        ------
        ValueError
            If this system is a :meth:`subset` (its rows no longer match the model).
        """
        if self._subset:
            raise ValueError("at_speeds needs the whole system, not a subset of its rows")
        new = self._same_model()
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
        self.Dphys = rows_of(self._Dp)
        self.Qphys = rows_of(self._Qp)
        self.D = scale_to_rotation(self.Dphys, self.Omega)
        self.Q = scale_to_rotation(self.Qphys, self.Omega)
        self.dD = polyder(self.D)
        self.dQ = polyder(self.Q)
        self.wear_free = ~np.any(self.Q != 0, axis=1)      # kappa = 0: mu = 1 exactly
        self.phi = flat(self._phi)
        self.size = self.Omega.size
        self._poles = None

    _FLAT = ("speed", "Omega", "C", "Dphys", "Qphys", "D", "Q", "dD", "dQ", "wear_free", "phi")

    def filter2(self, s: ArrayLike, rows: ArrayLike) -> tuple:
        """The contact patch's P(s) = F(s)^2 and P'(s) (:theory:`patch`); (1, 0) without one.

        Parameters
        ----------
        s : array_like, complex
            Normalised Laplace variable [1/rad], flat.
        rows : array_like of int
            Batch row of each entry of ``s``.

        Returns
        -------
        P, dP : np.ndarray or float
            F^2 [-] and d(F^2)/ds [rad].
        """
        if not self.has_patch:
            return 1.0, 0.0
        F, dF = patch_filter(s, self.phi[rows], self.pressure)
        return F * F, 2.0 * F * dF

    def subset(self, rows: ArrayLike) -> WearLoopBatch:
        """The batch rows ``rows`` as a flat system of their own.

        Parameters
        ----------
        rows : array_like of int
            Flat row indices into this batch.

        Returns
        -------
        WearLoopBatch
            A flat system of ``len(rows)`` rows (cannot be re-sped with :meth:`at_speeds`).
        """
        rows = np.asarray(rows, dtype=int)
        poles = self.mechanical_poles()[rows]
        new = self._same_model()
        for name in self._FLAT:
            setattr(new, name, getattr(self, name)[rows])
        new.shape = (rows.size,)
        new.size = rows.size
        new._poles = poles
        new._subset = True
        return new

    def physical_poles(self) -> np.ndarray:
        """Zeros of det M(lambda) [rad/s], shape ``param_shape + (deg,)`` (speed-independent).

        Returns
        -------
        np.ndarray, complex
            The mechanical poles in physical frequency lambda [rad/s], cached.
        """
        if self._phys_poles is None:
            flatD = self._Dp.reshape(-1, self._Dp.shape[-1])
            uniq, inv = np.unique(flatD, axis=0, return_inverse=True)
            roots = polyroots_rows(uniq).astype(complex)[np.ravel(inv)]
            self._phys_poles = roots.reshape(self._pshape + roots.shape[-1:])
        return self._phys_poles

    def mechanical_poles(self) -> np.ndarray:
        """Zeros of det M in normalised s, shape (size, deg).

        The physical poles (rad/s) do not depend on speed; they are found once per
        batch and scaled by 1/Omega.

        Returns
        -------
        np.ndarray, complex, shape (size, deg)
            The poles in s [1/rad], cached.
        """
        if self._poles is None:
            P = self.physical_poles()
            P = np.broadcast_to(P, self.shape + P.shape[-1:]).reshape(self.size, P.shape[-1])
            self._poles = P / self.Omega[:, None]
        return self._poles

    @property
    def rho(self) -> np.ndarray:
        """The tracks' radii over track 1's (one track: [1.0])."""
        return np.ones(1)

    def loop_matrix(self, s: complex, speed: float) -> tuple[np.ndarray, np.ndarray]:
        """N(s) = 1 - mu(s) and dN/ds as 1 x 1 matrices at one speed (the matrix form of one track).

        Parameters
        ----------
        s : complex
            Normalised Laplace value [1/rad].
        speed : float
            Forward speed [km/h].

        Returns
        -------
        N, dN : np.ndarray complex (1, 1)
            N [-] (from the wear term, without cancellation) and dN/ds [rad].
        """
        b = self.at_speeds(float(speed)) if not self._subset else self
        rows = np.zeros(1, dtype=int)
        z = np.array([complex(s)])
        _, dmu = b.mu_and_derivative(z, rows)
        w = b.wear_term(z, rows)
        return -w.reshape(1, 1), -dmu.reshape(1, 1)

    def root_mode(self, s: complex, speed: float) -> np.ndarray:
        """The mode of a root (one track: [1], there is no other track to compare with).

        Parameters
        ----------
        s : complex
            The root [1/rad].
        speed : float
            Forward speed [km/h].

        Returns
        -------
        np.ndarray complex (1,)
        """
        return np.ones(1, complex)

    @property
    def param_shape(self) -> tuple:
        """Broadcast shape of the parameters (without the speeds)."""
        return self._pshape

    @property
    def radius(self) -> np.ndarray:
        """Wheel radius r [m], shape ``param_shape``."""
        return self._r

    def physical_coefficients(self) -> tuple[np.ndarray, np.ndarray]:
        """(D, Q) in physical frequency, shape ``param_shape + (n,)``.

        Ascending coefficients in lambda [rad/s] of the mechanical denominator D
        (det M, the poles of K) and of the wear numerator Q, mu - 1 = Q/D:
        speed-independent (see :func:`wear_loop_polynomials`).
        """
        return self._Dp, self._Qp

    def wear_term(self, s: ArrayLike, rows: ArrayLike) -> np.ndarray:
        """mu(s) - 1 = Q(s)/D(s) [-] (:theory:`wear-loop, general-loop`), without cancellation.

        The numerator polynomial Q = -kappa*K*D is formed from the coefficients, so the
        small difference mu - 1 (of order Cwear) keeps its relative accuracy:
        differences of mu in a parameter (sensitivities) are taken from it.

        Parameters
        ----------
        s : array_like, complex
            Normalised Laplace variable [1/rad], flat.
        rows : array_like of int
            Batch row of each entry of ``s``.

        Returns
        -------
        np.ndarray, complex
            mu(s) - 1 [-].
        """
        P, _ = self.filter2(s, rows)
        return P * polyval(self.Q[rows], s) / polyval(self.D[rows], s)

    def wear_term_and_derivative(self, s: ArrayLike, rows: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """The wear term w = mu - 1 = F^2*Q/D and dw/ds, without forming mu
        (:theory:`wear-loop, general-loop, patch`).

        Parameters
        ----------
        s : array_like, complex
            Normalised Laplace variable [1/rad], flat.
        rows : array_like of int
            Batch row of each entry of ``s``.

        Returns
        -------
        w : np.ndarray, complex
            mu(s) - 1 [-].
        dw : np.ndarray, complex
            dw/ds [rad].
        """
        D = polyval(self.D[rows], s)
        Q = polyval(self.Q[rows], s)
        dD = polyval(self.dD[rows], s)
        dQ = polyval(self.dQ[rows], s)
        P, dP = self.filter2(s, rows)
        q = Q / D
        return P * q, P * (dQ - q * dD) / D + dP * q

    def mu_and_derivative(self, s: ArrayLike, rows: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """Per-revolution wear multiplier mu(s) and d mu/ds (:theory:`wear-loop`).

        Parameters
        ----------
        s : array_like, complex
            Normalised Laplace variable [1/rad], flat.
        rows : array_like of int
            Batch row of each entry of ``s``.

        Returns
        -------
        mu : np.ndarray, complex
            mu(s) = 1 - Cwear + Cwear*H(s) [-].
        dmu : np.ndarray, complex
            d mu/ds [rad].
        """
        D = polyval(self.D[rows], s)
        Q = polyval(self.Q[rows], s)
        dD = polyval(self.dD[rows], s)
        dQ = polyval(self.dQ[rows], s)
        P, dP = self.filter2(s, rows)
        mu = 1.0 + P * Q / D
        dmu = P * (dQ * D - Q * dD) / (D * D) + dP * Q / D
        return mu, dmu

    def mu(self, s: ArrayLike, rows: ArrayLike) -> np.ndarray:
        """Per-revolution wear multiplier mu(s) = 1 + F(s)^2*Q(s)/D(s)
        (:theory:`wear-loop, general-loop, patch`).

        Parameters
        ----------
        s : array_like, complex
            Normalised Laplace variable [1/rad], flat.
        rows : array_like of int
            Batch row of each entry of ``s``.

        Returns
        -------
        np.ndarray, complex
            mu(s) [-].
        """
        return 1.0 + self.wear_term(s, rows)

    def return_difference(self, s: ArrayLike, rows: ArrayLike) -> np.ndarray:
        """Return difference g(s) = 1 - e^(-2*pi*s)*mu(s); det A = -det M * g (:theory:`wear-loop`).

        Parameters
        ----------
        s : array_like, complex
            Normalised Laplace variable [1/rad], flat.
        rows : array_like of int
            Batch row of each entry of ``s``.

        Returns
        -------
        np.ndarray, complex
            g(s) [-].
        """
        return 1.0 - np.exp(-TWO_PI * s) * self.mu(s, rows)

    def return_difference_grid(self, S: np.ndarray, rows: ArrayLike) -> np.ndarray:
        """g on a grid S of shape (len(rows), m): row i of S belongs to batch row rows[i].

        Same values as :meth:`return_difference`, with in-place Horner steps (this is
        the hot path of the argument-principle counts).

        Parameters
        ----------
        S : np.ndarray, complex, shape (len(rows), m)
            Normalised Laplace variable [1/rad].
        rows : array_like of int
            Batch row of each row of ``S``.

        Returns
        -------
        np.ndarray, complex, shape (len(rows), m)
            g(S) [-].
        """
        D = polyval_rows(self.D[rows], S)
        q = polyval_rows(self.Q[rows], S)
        with np.errstate(divide="ignore", invalid="ignore"):    # on a pole: the count says so
            q /= D
        if self.has_patch:
            F, _ = patch_filter(S, self.phi[rows][:, None], self.pressure)
            q *= F * F
        q += 1.0
        E = np.exp(-TWO_PI * S)
        E *= q
        np.subtract(1.0, E, out=E)
        return E

    def numerator(self, s: ArrayLike, rows: ArrayLike) -> tuple:
        """N(s) = D(s) + Q(s) and N'(s), with D and D' (:theory:`wear-loop, general-loop`).

        det A(s) = e^(-2*pi*s)*N(s) - D(s); for the shipped models
        N = (1 - Cwear)*det M + Cwear*cr*adj11.

        Parameters
        ----------
        s : array_like, complex
            Normalised Laplace variable [1/rad], flat.
        rows : array_like of int
            Batch row of each entry of ``s``.

        Returns
        -------
        N, dN, D, dD : np.ndarray, complex
            N(s), dN/ds, D(s) and dD/ds, in the units of D (det M: [N/m] tyre,
            [(N/m)^3] quarter car; derivatives per 1/rad).
        """
        D = polyval(self.D[rows], s)
        dD = polyval(self.dD[rows], s)
        Q = polyval(self.Q[rows], s)
        dQ = polyval(self.dQ[rows], s)
        P, dP = self.filter2(s, rows)
        return D + P * Q, dD + P * dQ + dP * Q, D, dD

    def det_A(self, s: ArrayLike, rows: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """det A(s) = e^(-2*pi*s)*N(s) - D(s) and its analytic derivative (:theory:`wear-loop`).

        Parameters
        ----------
        s : array_like, complex
            Normalised Laplace variable [1/rad], flat.
        rows : array_like of int
            Batch row of each entry of ``s``.

        Returns
        -------
        f, df : np.ndarray, complex
            det A(s) and d det A/ds ([N/m] tyre, [(N/m)^3] quarter car).
        """
        N, dN, D, dD = self.numerator(s, rows)
        E = np.exp(-TWO_PI * s)
        return E * N - D, E * (dN - TWO_PI * N) - dD


# ----------------------------------------------------------------- public API
def idle_tracks(kappa: np.ndarray, B: np.ndarray, C: np.ndarray, D: np.ndarray) -> np.ndarray:
    """Per track: no wear feedback, exactly (kappa_i = 0, or row or column i of K identically 0).

    Row i of N = diag(kappa) F K F vanishes when kappa_i = 0 or K's row i does (C's and D's
    rows i exactly 0); column i when K's column i does (B's and D's columns).  Either way
    det(I - M E) holds the factor 1 - e^(-2*pi*rho_i*s): track i's chain j*n/rho_i are exact
    roots on the imaginary axis at every speed (neutral; :theory:`tracks`).  Exact zeros
    only: a coefficient of 1e-300 is a (weak) feedback and is solved as one.

    Parameters
    ----------
    kappa : np.ndarray (m,)
        Wear coefficients [m/N].
    B, C, D : np.ndarray
        K's state-space matrices (n x m, m x n, m x m).

    Returns
    -------
    np.ndarray bool (m,)
    """
    kappa = np.asarray(kappa, float)
    row = ~np.any(D != 0, axis=1) & ~np.any(C != 0, axis=1)
    col = ~np.any(D != 0, axis=0) & ~np.any(B != 0, axis=0)
    return (kappa == 0) | row | col


class TrackSystem(WearLoopBatch):
    """The wear loop's batch of several tracks: the matrix structure (:theory:`tracks`).

    ``WearLoopBatch(model, speed)`` of a model with m >= 2 tracks is one of these.  It holds
    the speed-independent pieces (K's partial fractions, kappa, the patch angles) and the
    rows' speeds; :meth:`at_speeds` gives the same system at other speeds.

    Parameters
    ----------
    model : TracksModel
        A several-track model (scalar parameters).
    speed : array_like, optional
        Forward speeds [km/h] of the rows (1-D).
    cwear : None
        Not for several tracks (pin ``kappa`` on the model); must be None.

    Attributes
    ----------
    m : int
        Number of tracks.
    kappa : np.ndarray (m,)
        Wear coefficients [m/N].
    phi : np.ndarray (m,)
        Patch half-angles [rad] (0: point contact).
    poles : np.ndarray complex
        Poles p_n of K [rad/s].
    rnorm : np.ndarray
        ||R_n|| of K's partial fractions [N/m * rad/s] (rounding allowance included).
    dnorm : float
        ||D|| = ||K(inf)|| [N/m].
    speed, Omega : np.ndarray (size,)
        The rows' speeds [km/h] and rotation speeds [rad/s].
    """

    #: m branches per strip, none a scalar function of its own: no boundary continuation.
    scalar_chain = False

    def __init__(self, model, speed: ArrayLike | None = None, cwear: ArrayLike | None = None):
        if cwear is not None:
            raise ParameterError("cwear cannot be pinned on a several-track model; pin kappa on the "
                                 "model (kappa = [...] per track)", name="cwear")
        if model.shape != ():
            raise ParameterError("a several-track model takes scalar parameters; use design_sweep "
                                 "for parameter arrays")
        self.model = model
        self.kind = model.kind
        self.m = model.m
        self.equal_radii = bool(model.equal_radii)
        self.kappa = np.asarray(model.kappa, dtype=float)
        self.phi = np.asarray(model.phi, dtype=float)
        self.pressure = model.patch_pressure
        self.has_patch = bool(np.any(self.phi > 0))
        self.r = float(model.r)
        self.structural_zero = False
        A, B, C, D = model.state_space()
        self.D = D
        modal = model._modal
        self.modal_ok = modal is not None
        if modal is not None:
            p, CV, WB = modal
            self.poles = p
            n = A.shape[0]
            cond = float(np.linalg.cond(np.linalg.eig(A)[1])) if A.size else 1.0
            # ||R_n|| = ||CV_n|| ||WB_n|| (rank one), rounded up, widened by the modal form's own
            # error (the layer's model for an eigen-decomposition: cond(V) (n^2 + EIG_GROWTH)
            # roundings), so the bounds hold for K of A, B, C, D as for its partial fractions
            norms = upper(np.linalg.norm(CV, axis=0) * np.linalg.norm(WB, axis=1), 2 * self.m + NORM_GROWTH)
            self.rnorm = norms * (1.0 + rounding_bound(cond, n * n + EIG_GROWTH))
        else:
            self.poles = model.poles()
            self.rnorm = np.full(self.poles.shape, np.inf)
        self.dnorm = float(upper(np.linalg.norm(D, 2), self.m * self.m + NORM_GROWTH))
        self.kmax_abs = float(np.max(np.abs(self.kappa)))
        self.idle = idle_tracks(self.kappa, B, C, D)

    # ------------------------------------------------------------ N(s), N'(s)
        self._set_speed(np.zeros(0) if speed is None else speed)

    def _set_speed(self, speed):
        V = np.atleast_1d(np.asarray(speed, dtype=float))
        if V.ndim != 1:
            raise ParameterError("several-track speeds must be a 1-D array [km/h]", name="speed")
        self.speed = V
        self.shape = V.shape
        self.size = V.size
        self.Omega = V * KMH / self.r

    def at_speeds(self, speed: ArrayLike) -> TrackSystem:
        """The same system at other speeds (the speed-independent pieces shared).

        Parameters
        ----------
        speed : array_like
            Forward speeds [km/h] (1-D).

        Returns
        -------
        TrackSystem
        """
        new = object.__new__(type(self))
        new.__dict__.update(self.__dict__)
        new._set_speed(speed)
        return new

    @property
    def radius(self) -> np.ndarray:
        """Track 1's radius r [m] (rows share it)."""
        return np.asarray(self.r)

    @property
    def rho(self) -> np.ndarray:
        """The tracks' radii over track 1's, r_i/r_1 (m,)."""
        return np.asarray(self.model.rho, float)

    @property
    def wear_free(self) -> np.ndarray:
        """Per row: every track idle (:func:`idle_tracks`): every root exactly neutral, s = j*n/rho_i."""
        return np.full(self.size, bool(np.all(self.idle)))

    def loop_matrix(self, s: complex, speed: float) -> tuple[np.ndarray, np.ndarray]:
        """N(s) = diag(kappa) F K(Omega*s) F and dN/ds at one speed.

        Parameters
        ----------
        s : complex
            Normalised Laplace value [1/rad].
        speed : float
            Forward speed [km/h].

        Returns
        -------
        N, dN : np.ndarray complex (m, m)
            [-] and [rad].
        """
        N, dN = self.N(np.array([complex(s)]), np.array([speed * KMH / self.r]), derivative=True)
        return N[0], dN[0]

    def root_mode(self, s: complex, speed: float) -> np.ndarray:
        """The mode v of a root (the null vector of e^(2*pi*s) I - M(s), v_1 = 1).

        Parameters
        ----------
        s : complex
            The root [1/rad].
        speed : float
            Forward speed [km/h].

        Returns
        -------
        np.ndarray complex (m,)
        """
        return self.null_modes(np.array([[complex(s)]]), np.array([speed * KMH / self.r]))[0, 0]

    def null_modes(self, s: np.ndarray, Omega: np.ndarray) -> np.ndarray:
        """The mode of each root: the null vector of e^(2*pi*s) I - M(s), v_1 = 1, (nV, n, m).

        v spans the null space of expm1(2*pi*s) I + N(s) (its smallest right singular vector);
        NaN where the root is absent or lies on a pole of K.

        Parameters
        ----------
        s : np.ndarray complex (nV, n)
            The roots [1/rad].
        Omega : np.ndarray (nV,)
            Rotation speeds [rad/s].

        Returns
        -------
        np.ndarray complex (nV, n, m)
        """
        nV, n = s.shape
        out = np.full((nV, n, self.m), np.nan + 0j)
        fin = np.isfinite(s)
        if not fin.any():
            return out
        Om = np.broadcast_to(np.asarray(Omega, float)[:, None], s.shape)[fin]
        z = s[fin]
        A = np.expm1(TWO_PI * z)[:, None, None] * np.eye(self.m) + self.N(z, Om)
        ok = np.isfinite(A).all(axis=(1, 2))            # a root on a pole of K has no mode here
        v = np.full((z.size, self.m), np.nan + 0j)
        if ok.any():
            v[ok] = np.linalg.svd(A[ok])[2][:, -1, :].conj()
        first = v[:, :1]
        big = np.abs(first) > 0
        out[fin] = np.where(big, v / np.where(big, first, 1.0), v)
        return out

    def physical_poles(self) -> np.ndarray:
        """Poles of K [rad/s] (speed-independent)."""
        return self.poles

    # ------------------------------------------------------------ N(s), N'(s)
    def N(self, s: ArrayLike, Omega: ArrayLike, derivative: bool = False):
        """N(s) = diag(kappa) F(s) K(Omega*s) F(s) [-] and optionally dN/ds.

        Parameters
        ----------
        s : array_like complex
            Normalised Laplace values [1/rad].
        Omega : array_like
            Rotation speed [rad/s], broadcast against ``s``.
        derivative : bool
            Also return dN/ds.

        Returns
        -------
        N : np.ndarray complex (..., m, m)
        dN : np.ndarray complex (..., m, m), if ``derivative``
        """
        s = np.asarray(s, dtype=complex)
        Om = np.asarray(Omega, dtype=float)
        s, Om = np.broadcast_arrays(s, Om)
        lam = Om * s
        K = self.model.K(lam)
        kap = self.kappa[:, None]
        if not self.has_patch:
            N = kap * K
            if not derivative:
                return N
            return N, kap * Om[..., None, None] * self.model.dK(lam)
        F, dF = patch_filter(s[..., None], self.phi, self.pressure)       # (..., m)
        N = kap * F[..., :, None] * K * F[..., None, :]
        if not derivative:
            return N
        dK = self.model.dK(lam) * Om[..., None, None]
        dN = kap * (dF[..., :, None] * K * F[..., None, :] + F[..., :, None] * dK * F[..., None, :]
                    + F[..., :, None] * K * dF[..., None, :])
        return N, dN

    # ------------------------------------------------------------ bounds
    def _dist(self, lam_lo_re, lam_hi_re, lam_lo_im, lam_hi_im):
        """Distance of every pole to the rectangle(s) of the lambda plane, (..., npoles), rounded down.

        The corners lam = Omega*s and the differences are rounded: the distance is reduced by
        the layer's rounding bound of |p| + |lam| (a few roundings), never below 0.
        """
        p = self.poles
        dx = np.maximum(0.0, np.maximum(lam_lo_re[..., None] - p.real, p.real - lam_hi_re[..., None]))
        dy = np.maximum(0.0, np.maximum(lam_lo_im[..., None] - p.imag, p.imag - lam_hi_im[..., None]))
        with np.errstate(invalid="ignore"):
            corners = [np.abs(x) for x in (lam_lo_re, lam_hi_re, lam_lo_im, lam_hi_im)]
            big = max((float(np.max(c[np.isfinite(c)], initial=0.0)) for c in corners), default=0.0)
            err = rounding_bound(np.abs(p) + big, 4)          # one allowance per pole, the largest corner
            return np.maximum(np.hypot(dx, dy) * rounding_factor(2, -1.0) - err, 0.0)

    def rounding_of(self, B0: ArrayLike) -> np.ndarray:
        """The bound of :meth:`rounding` from a majorant B0 >= kappa*F^2*(||D|| + sum ||R_n||/|lambda - p_n|).

        :meth:`bounds`' B0 over a rectangle holding the points is such a majorant (it bounds
        the sum of the terms' moduli there), so a test that has it needs no second pass.

        Parameters
        ----------
        B0 : array_like
            The majorant [-].

        Returns
        -------
        np.ndarray
            The bound [-].
        """
        return rounding_bound(B0, self.poles.size + (12 if self.has_patch else 6))

    def rounding(self, Om: ArrayLike, s: ArrayLike) -> np.ndarray:
        """Bound of ||fl(N(s)) - N(s)|| of the evaluation :meth:`N` at points (the layer's model).

        N = diag(kappa) F K F with K = D + sum_n R_n/(lambda - p_n) summed term by term: the
        rounding is that of a sum of npoles + 1 terms, products of a few factors each, relative
        to the majorant kappa*F^2*(||D|| + sum_n ||R_n||/|lambda - p_n|) (:meth:`bounds` at the point).

        Parameters
        ----------
        Om : array_like
            Rotation speed [rad/s].
        s : array_like complex
            Points [1/rad], broadcast against ``Om``.

        Returns
        -------
        np.ndarray
            The bound [-] (inf without partial fractions).
        """
        s = np.asarray(s, complex)
        B0, _ = self.bounds(Om, s.real, s.real, s.imag, s.imag)
        return self.rounding_of(B0)

    def bounds(self, Om, re_lo, re_hi, im_lo, im_hi, exclude=None):
        """Bounds of ||N|| and ||dN/ds|| over rectangles of the s plane.

        Parameters
        ----------
        Om : array_like
            Rotation speed [rad/s].
        re_lo, re_hi, im_lo, im_hi : array_like
            The rectangles in s [1/rad] (broadcast together).
        exclude : np.ndarray bool (npoles,), optional
            Poles left out (the bounds are then those of N without their partial fractions).

        Returns
        -------
        B0, B1 : np.ndarray
            sup ||N|| [-] and sup ||dN/ds|| [rad] (inf where a pole touches the rectangle).
        """
        Om, re_lo, re_hi, im_lo, im_hi = np.broadcast_arrays(*(np.asarray(x, dtype=float) for x in
                                                              (Om, re_lo, re_hi, im_lo, im_hi)))
        d = self._dist(Om * re_lo, Om * re_hi, Om * im_lo, Om * im_hi)
        if exclude is not None:
            d = np.where(exclude, np.inf, d)
        with np.errstate(divide="ignore"):
            k0 = self.dnorm + np.sum(self.rnorm / d, axis=-1)
            k1 = np.sum(self.rnorm / d ** 2, axis=-1)
        if self.has_patch:
            smax = np.maximum(np.abs(re_lo), np.abs(re_hi))
            F0 = np.max(patch_filter_bound(smax[..., None], self.phi, 0), axis=-1)
            F1 = np.max(patch_filter_bound(smax[..., None], self.phi, 1), axis=-1)
        else:
            F0, F1 = 1.0, 0.0
        growth = self.poles.size + 8          # the sums over the poles and the products, rounded up
        B0 = upper(self.kmax_abs * F0 * F0 * k0, growth)
        if self.has_patch:
            B1 = upper(self.kmax_abs * (F0 * F0 * Om * k1 + 2 * F0 * F1 * k0), growth)
        else:                     # F' = 0: no 0*inf where a pole touches the rectangle
            B1 = upper(self.kmax_abs * Om * k1, growth)
        return B0, B1


def _grid(model, s, speed, cwear):
    s = np.asarray(s, dtype=complex)
    sysm = WearLoopBatch(model, speed, cwear)
    shape = np.broadcast_shapes(s.shape, sysm.shape)
    rows = np.broadcast_to(np.arange(sysm.size).reshape(sysm.shape), shape).ravel()
    return sysm, np.broadcast_to(s, shape).ravel(), rows, shape


def det_A(model: TyreModel | QuarterCarModel, s: ArrayLike, speed: ArrayLike,
          cwear: ArrayLike | None = None, sign: str = "model") -> np.ndarray:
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
    np.ndarray, complex
        det A(s) [N/m for the tyre; (N/m)^3 for the quarter car] (eqs. 3.29-3.31,
        3.57-3.58 with the sign of :theory:`tyre-models`).

    Raises
    ------
    ValueError
        If ``sign`` is unknown, or ``"printed"`` is asked of the quarter car.
    """
    return det_A_and_derivative(model, s, speed, cwear, sign)[0]


def det_A_and_derivative(model: TyreModel | QuarterCarModel, s: ArrayLike, speed: ArrayLike,
                         cwear: ArrayLike | None = None,
                         sign: str = "model") -> tuple[np.ndarray, np.ndarray]:
    """det A(s) and d det A/ds, both analytic (no finite differences).

    Parameters
    ----------
    model : TyreModel or QuarterCarModel
        The model; array-valued parameters broadcast.
    s : array_like, complex
        Normalised Laplace variable [1/rad].
    speed : array_like
        Forward speed [km/h]; broadcasts against ``s`` and the model's parameters.
    cwear : array_like, optional
        Pin the wear coefficient [-] instead of eq. 3.22.
    sign : {"model", "printed"}
        ``"printed"``: the thesis' printed determinant (eq. 3.35, tyre only).

    Returns
    -------
    f, df : np.ndarray, complex
        det A(s) and d det A/ds ([N/m] tyre, [(N/m)^3] quarter car; df per 1/rad).

    Raises
    ------
    ValueError
        If ``sign`` is unknown, or ``"printed"`` is asked of the quarter car.
    """
    sysm, sf, rows, shape = _grid(model, s, speed, cwear)
    if sign == "model":
        f, df = sysm.det_A(sf, rows)
    elif sign == "printed":
        mech = getattr(model, "mechanics", None)
        if mech is None or mech().n != 1:          # one mass on the contact: the thesis' tyre
            raise ParameterError("sign='printed' exists for the tyre model only (eq. 3.35)")
        P = polyval(sysm.D[rows], sf)
        dP = polyval(sysm.dD[rows], sf)
        E = np.exp(-TWO_PI * sf)
        C = sysm.C[rows]
        cr = np.broadcast_to(np.asarray(model.cr, dtype=float), sysm.param_shape)
        cr = np.broadcast_to(cr, sysm.shape).ravel()[rows]
        f = P * (-1.0 + E * (1.0 - C)) - C * cr * E
        df = dP * (-1.0 + E * (1.0 - C)) + P * (-TWO_PI * E * (1.0 - C)) + TWO_PI * C * cr * E
    else:
        raise ParameterError(f"sign must be 'model' or 'printed', got {sign!r}")
    return f.reshape(shape), df.reshape(shape)


def wear_multiplier(model: TyreModel | QuarterCarModel, s: ArrayLike, speed: ArrayLike,
                    cwear: ArrayLike | None = None) -> np.ndarray:
    """Per-revolution wear multiplier mu(s) = 1 - Cwear + Cwear*H(s) (:theory:`wear-loop`).

    Roots off the mechanical poles satisfy e^(2*pi*s) = mu(s).

    Parameters
    ----------
    model : TyreModel or QuarterCarModel
        The model; array-valued parameters broadcast.
    s : array_like, complex
        Normalised Laplace variable [1/rad].
    speed : array_like
        Forward speed [km/h]; broadcasts against ``s`` and the model's parameters.
    cwear : array_like, optional
        Pin the wear coefficient [-] instead of eq. 3.22.

    Returns
    -------
    np.ndarray, complex
        mu(s) [-].
    """
    sysm, sf, rows, shape = _grid(model, s, speed, cwear)
    return sysm.mu(sf, rows).reshape(shape)


def belt_response(model: TyreModel | QuarterCarModel, s: ArrayLike, speed: ArrayLike) -> np.ndarray:
    """H(s) = cr*[M(s)^-1]_11: belt displacement per unit contact height (:theory:`wear-loop`).

    Parameters
    ----------
    model : TyreModel or QuarterCarModel
        The model; array-valued parameters broadcast.
    s : array_like, complex
        Normalised Laplace variable [1/rad].
    speed : array_like
        Forward speed [km/h]; broadcasts against ``s`` and the model's parameters.

    Returns
    -------
    np.ndarray, complex
        H(s) [-] (m of belt displacement per m of contact height).
    """
    s = np.asarray(s, dtype=complex)
    Dp, Ap = mechanical_polynomials(model)
    lam = s * model.Omega(speed)
    Dp = np.broadcast_to(Dp, np.broadcast_shapes(lam.shape, Dp.shape[:-1]) + Dp.shape[-1:])
    Ap = np.broadcast_to(Ap, Dp.shape[:-1] + Ap.shape[-1:])
    return np.asarray(model.cr) * polyval(Ap, lam) / polyval(Dp, lam)


def characteristic_matrix(model: TyreModel | QuarterCarModel, s: ArrayLike, speed: ArrayLike,
                          cwear: ArrayLike | None = None) -> np.ndarray:
    """A(s) itself: shape ``broadcast(s, speed, params) + (n, n)``, n = 2 or 4.

    Tyre, X = [Zb, U] (from eqs. 3.29, 3.31)::

        [[P(s), -cr*e^(-2*pi*s)], [Cwear, -1 + e^(-2*pi*s)*(1 - Cwear)]]

    Quarter car, X = [Zb, Za, Zs, U] (eqs. 3.57-3.58 with the typos of
    :theory:`tyre-models` corrected).

    Parameters
    ----------
    model : TyreModel or QuarterCarModel
        The model; array-valued parameters broadcast.
    s : array_like, complex
        Normalised Laplace variable [1/rad].
    speed : array_like
        Forward speed [km/h]; broadcasts against ``s`` and the model's parameters.
    cwear : array_like, optional
        Pin the wear coefficient [-] instead of eq. 3.22.

    Returns
    -------
    np.ndarray, complex, shape ``broadcast + (n, n)``
        A(s); mechanical rows in [N/m], the wear row [-].
    """
    mech = _mechanics(model)
    s = np.asarray(s, dtype=complex)
    Om = model.Omega(speed)
    C = model.cwear if cwear is None else cwear
    shape = np.broadcast_shapes(s.shape, np.shape(Om), np.shape(C), model.shape)
    s = np.broadcast_to(s, shape)
    E = np.exp(-TWO_PI * s)
    n = mech.n
    out = np.zeros(shape + (n + 1, n + 1), dtype=complex)
    out[..., :n, :n] = mech.matrix(s * Om)          # the mechanical block M(Omega*s)
    out[..., 0, n] = -mech.kc * E                   # the stored wear pushes the contact
    out[..., n, 0] = C
    out[..., n, n] = -1.0 + E * (1.0 - np.asarray(C))
    return out


#: |Re p| <= this * |p|: an undamped mode, its pole on the imaginary axis (one rule for every use).
UNDAMPED_TOL = 1e-12


def undamped_mechanics(model) -> bool:
    """Whether a model (or a system) has a mechanical pole on the imaginary axis (an undamped mode).

    Parameters
    ----------
    model : model or WearLoopBatch
        Any model (scalar or array parameters) or its system.

    Returns
    -------
    bool
        True if some pole p has ``|Re p| <= UNDAMPED_TOL * |p|``.
    """
    batch = model if isinstance(model, WearLoopBatch) else WearLoopBatch(model, 100.0)
    poles = np.ravel(batch.physical_poles())
    return bool(np.any(np.abs(poles.real) <= UNDAMPED_TOL * np.abs(poles)))
