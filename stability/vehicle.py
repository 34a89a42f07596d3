"""Any linear vehicle in the wear loop: a model given by its dynamic contact stiffness K.

:theory:`general-loop`: the contact force of any linear, time-invariant vehicle with
one contact point is dFn(lambda) = K(lambda)*w(lambda) (lambda the physical Laplace
variable [rad/s], w the contact height [m], K [N/m]); with the linear wear law of
section 4, u(t) = u(t - T) - kappa*dFn(t), the per-revolution multiplier is

    mu(s) = 1 - kappa*K(Omega*s),    e^(2*pi*s) = mu(s),
    kappa = nu * d|FyMF|/dFz(alpha0, gamma0, Fn0) * Fn0^n   [m/N]   (eq. 3.22 without cr)

and the thesis-visible wear coefficient is Cwear = kappa*K(inf).  The shipped tyre
and quarter car are two instances (K = cr*(1 - cr*adj11/det M)); a
:class:`VehicleModel` holds any other K, entered as a python-control
``TransferFunction`` or ``StateSpace`` (SISO, continuous time, input w [m], output
dFn [N], proper), as numerator and denominator coefficients (descending powers of
lambda, python-control's order) or as state-space matrices A, B, C, D.

Refused, with a clear error: an improper K (the force would respond to the height's
derivatives without limit), discrete-time or MIMO systems, non-finite coefficients,
and poles in the open right half plane (an unstable vehicle).  Poles on the
imaginary axis (undamped modes) are legal, except a pole at lambda = 0.

A pole at 0 (an integrator in K, e.g. ``den = [1, 10, 0]``) is refused by name: K(0)
is infinite, so a constant contact height (a uniform wear, which every wear law
lays down or any disturbance leaves) makes the force grow linearly in time without
limit.  The wear law is linearised about a static normal force Fn0 (:theory:`wear-laws, general-loop`); with
an integrator that operating point does not exist, and
mu(s) = 1 - kappa*K(Omega*s) has a pole at s = 0 inside the k = 0 strip, where the
linear model stops meaning anything.  A factor lambda common to num and den is
cancelled exactly first (K(0) is then finite).  A constant K (``num = [c]``,
``den = [1]``, a pure spring) is legal: mu = 1 - Cwear is a constant, the chain roots
are exactly s = ln(1 - Cwear)/(2*pi) + j*k and there are no mechanical roots.  |K(0)|
below ``STRUCTURAL_ZERO_RTOL`` of K's scale is the structural zero K(0) = 0 (the
vehicle floats on the road: s = 0 is an exact, neutral root).
"""
from __future__ import annotations

from dataclasses import dataclass, replace as _dc_replace
from functools import cached_property
import math

import numpy as np
from numpy.typing import ArrayLike

from .errors import ConvergenceError, ParameterError
from .models import MODELS, ModelBase
from .parameters import real_array
from .wear import check_cwear, combined_kappa, sueoka_kappa, wear_coefficient

__all__ = ["VehicleModel", "STRUCTURAL_ZERO_RTOL", "POLE_RHP_TOL", "check_no_integrator"]

STRUCTURAL_ZERO_RTOL = 1e-9   # |K(0)| <= this * max|K(j*w)|: K(0) = 0 (user coefficients are noisy)
POLE_RHP_TOL = 1e-9           # Re p > this * |p|: a pole in the open right half plane (unstable)
#: Poles of a vehicle's K closer than this (relative to their size) are treated as
#: repeated: the residues r_i = N(p_i)/den'(p_i) would lose all accuracy.
POLE_SEPARATION_RTOL = 1e-6


def check_no_integrator(poles: np.ndarray, what: str = "K", how: str = "") -> None:
    """Refuse a pole of K at lambda = 0 (an integrator), one-track and several-track alike.

    A pole counts as 0 when ``|p| <= POLE_RHP_TOL * max |p|`` (or every pole is 0).

    Parameters
    ----------
    poles : np.ndarray
        K's poles [rad/s] (after cancelling common factors lambda: they are not poles).
    what : str
        K's name in the message (``"vehicle K"``).
    how : str
        How the integrator shows in the input (``"den's constant term is 0"``), optional.

    Raises
    ------
    ParameterError
        K has a pole at 0: a constant contact height would give a force that grows
        without limit, so no static normal force exists to linearise the wear law about.
    """
    poles = np.asarray(poles)
    if poles.size and np.any(np.abs(poles) <= POLE_RHP_TOL * np.abs(poles).max()):
        raise ParameterError(
            f"{what} has a pole at lambda = 0 (an integrator{': ' + how if how else ''}): a "
            "constant contact height would give a force that grows without limit, so there is "
            "no static normal force Fn0 to linearise the wear law about; give K a finite "
            "static stiffness K(0) (or cancel the factor lambda in num and den)")


def _as_coefficients(c, what: str) -> tuple:
    a = np.atleast_1d(real_array(c, f"vehicle {what}"))
    if a.ndim != 1 or a.size == 0:
        raise ParameterError(f"vehicle {what} must be a non-empty list of numbers")
    if not np.all(np.isfinite(a)):
        shown = ", ".join(f"{x:.4g}" for x in a[:4]) + (f", ... ({a.size} in all)" if a.size > 4 else "")
        raise ParameterError(f"vehicle {what} has non-finite coefficients: [{shown}]")
    nz = np.flatnonzero(a)
    if nz.size == 0:
        return (0.0,) if what == "numerator" else ()
    return tuple(float(x) for x in a[nz[0]:])          # leading zeros dropped


@dataclass(frozen=True, eq=False)
class VehicleModel(ModelBase):
    """A vehicle given by its dynamic contact stiffness K(lambda) = num/den [N/m].

    Attributes
    ----------
    num, den : tuple of float
        Coefficients of K's numerator and denominator in **descending** powers of
        the physical Laplace variable lambda [rad/s] (python-control's order);
        num in N/m times den's units.
    Fn0 : float
        Static normal force [N] (no masses are known, so it is a parameter).
    nu : float
        Wear coefficient of the local abrasive wear law [m/N] (eq. 3.7).
    n : float
        Normal-force exponent of the wear law [-].
    r : float
        Wheel (effective rolling) radius [m].
    alpha, gamma : float
        Toe and camber [deg].
    g : float
        Gravitational acceleration [m/s^2] (kept for the Magic Formula sets; unused).
    mf : MagicFormula
        Lateral force characteristic (App. B / E by default).
    Cwear : float, optional
        Pin the thesis-visible wear coefficient Cwear = kappa*K(inf) [-].
    wear_law : str
        "veen" (the local law, section 4), "sueoka" (the global law, section 12) or
        "combined" (both, kappa = kappa_veen + kappa_s).
    uniform_wear : float, optional
        Sueoka: the uniform wear rate h [mm per 1000 km] (tread life).
    a_s, a_c : float, optional
        Sueoka: beta = |a_s*alpha + a_c*gamma| factors [per rad].
    patch_length : float
        Contact patch length 2a [m] (0: point contact; :theory:`patch`).
    patch_pressure : str
        "uniform" or "parabolic" pressure over the patch.
    kappa_pin : float, optional
        Pinned wear-law coefficient kappa [m/N] (``--set kappa=...``).
    name : str
        Label of the parameter set.
    """

    num: tuple = ()
    den: tuple = ()
    Fn0: float = 4000.0
    nu: float = 1.09e-13
    n: float = 1.0
    r: float = 0.300
    alpha: float = -1.0
    gamma: float = 0.0
    g: float = 9.81
    name: str = "vehicle"
    kind = "vehicle"
    entered_as_K = True

    def __post_init__(self):
        num = _as_coefficients(self.num, "numerator")
        den = _as_coefficients(self.den, "denominator")
        if not den:
            raise ParameterError("vehicle denominator must not be zero")
        if len(num) > len(den):
            raise ParameterError(
                f"vehicle K is improper (numerator degree {len(num) - 1} > denominator degree "
                f"{len(den) - 1}): the contact force would respond to the height's derivatives "
                "without limit; give a proper K(lambda) [N/m]")
        while len(den) > 1 and den[-1] == 0.0 and num[-1] == 0.0 and len(num) > 1:
            num, den = num[:-1], den[:-1]          # a common factor lambda cancels exactly
        object.__setattr__(self, "num", num)
        object.__setattr__(self, "den", den)
        super().__post_init__()
        poles = self.poles()
        check_no_integrator(np.zeros(1) if len(den) > 1 and den[-1] == 0.0 else poles, "vehicle K",
                            "den's constant term is 0")
        bad = poles[poles.real > POLE_RHP_TOL * np.maximum(np.abs(poles), 1.0)]
        if bad.size:
            raise ParameterError(
                f"the vehicle is unstable: K has poles in the open right half plane "
                f"({', '.join(f'{p:.4g}' for p in bad[:3])} rad/s); its wear loop has no stable "
                "reference to grow from")

    # ------------------------------------------------------------ construction
    @classmethod
    def from_coefficients(cls, num: ArrayLike, den: ArrayLike, **parameters) -> VehicleModel:
        """A vehicle from K's numerator and denominator (descending powers of lambda).

        Parameters
        ----------
        num, den : array_like
            Coefficients, highest power first (python-control's order) [N/m].
        **parameters
            Fn0 [N] (required), and optionally r [m], nu [m/N], n, alpha, gamma [deg],
            mf, Cwear, name.

        Returns
        -------
        VehicleModel

        Raises
        ------
        ParameterError
            For an improper, unstable or non-finite K, or a missing Fn0.
        """
        from dataclasses import fields

        from .parameters import check_keywords
        check_keywords(parameters, [f.name for f in fields(cls) if f.name not in ("num", "den")],
                       "a vehicle model (VehicleModel)", {"radius": "r", "radii": "r", "kappa": "kappa_pin"})
        if "Fn0" not in parameters:
            raise ParameterError("a vehicle needs its static normal force Fn0 [N]")
        return cls(num=tuple(np.atleast_1d(num)), den=tuple(np.atleast_1d(den)), **parameters)

    @classmethod
    def from_state_space(cls, A: ArrayLike, B: ArrayLike, C: ArrayLike, D: ArrayLike,
                         **parameters) -> VehicleModel:
        """A vehicle from x' = A x + B w, dFn = C x + D w (w [m], dFn [N]).

        Parameters
        ----------
        A, B, C, D : array_like
            State-space matrices (n x n, n x 1, 1 x n, 1 x 1), SI units.
        **parameters
            As :meth:`from_coefficients`.

        Returns
        -------
        VehicleModel

        Raises
        ------
        ParameterError
            For mismatched or non-finite matrices, MIMO systems, or as
            :meth:`from_coefficients`.
        """
        A, B, C, D = (np.atleast_2d(real_array(M, f"vehicle matrix {name}"))
                      for name, M in (("A", A), ("B", B), ("C", C), ("D", D)))
        for name, M in (("A", A), ("B", B), ("C", C), ("D", D)):
            if not np.all(np.isfinite(M)):
                raise ParameterError(f"vehicle matrix {name} has non-finite entries")
        n = A.shape[0]
        if A.shape != (n, n):
            raise ParameterError(f"vehicle matrix A must be square, got shape {A.shape}")
        if B.shape == (1, n) and n != 1:
            B = B.T
        if B.shape != (n, 1) or C.shape != (1, n) or D.shape != (1, 1):
            raise ParameterError(
                f"vehicle K must be SISO (input w, output dFn): got B {B.shape}, C {C.shape}, "
                f"D {D.shape} for {n} states (need {n}x1, 1x{n}, 1x1)")
        den = np.poly(A)                                   # det(lambda*I - A), monic
        num = np.poly(A - B @ C) - den + D[0, 0] * den     # C adj(lambda I - A) B + D det
        return cls.from_coefficients(num, den, **parameters)

    @classmethod
    def from_control(cls, system, **parameters) -> VehicleModel:
        """A vehicle from a python-control ``TransferFunction`` or ``StateSpace``.

        Parameters
        ----------
        system : control.TransferFunction or control.StateSpace
            SISO, continuous time; input the contact height w [m], output dFn [N].
        **parameters
            As :meth:`from_coefficients`.

        Returns
        -------
        VehicleModel

        Raises
        ------
        ParameterError
            For a discrete-time or MIMO system, or as :meth:`from_coefficients`.
        """
        import control

        if getattr(system, "ninputs", 1) != 1 or getattr(system, "noutputs", 1) != 1:
            raise ParameterError(f"vehicle K must be SISO (input w, output dFn), got "
                                 f"{system.ninputs} inputs and {system.noutputs} outputs")
        dt = getattr(system, "dt", 0)
        if dt not in (0, None):
            raise ParameterError(f"vehicle K must be continuous-time, got a discrete-time "
                                 f"system (dt = {dt})")
        if isinstance(system, control.StateSpace):
            return cls.from_state_space(system.A, system.B, system.C, system.D, **parameters)
        if isinstance(system, control.TransferFunction):
            num = np.asarray(system.num[0][0], dtype=float)
            den = np.asarray(system.den[0][0], dtype=float)
            return cls.from_coefficients(num, den, **parameters)
        raise ParameterError(f"vehicle K must be a control.TransferFunction or StateSpace, "
                             f"got {type(system).__name__}")

    def replace(self, **changes) -> VehicleModel:
        """A copy with parameters changed (``num``, ``den``, Fn0, r, nu, ... as attributes).

        Parameters
        ----------
        **changes
            New values by name: ``num``, ``den`` (K's coefficients, descending powers of
            lambda [rad/s]) or a parameter (thesis symbols) [each parameter's unit].
        """
        own = {k: changes.pop(k) for k in ("num", "den") if k in changes}
        base = _dc_replace(self, **own) if own else self
        return ModelBase.replace(base, **changes) if changes else base

    def parameters(self) -> dict:
        """All parameters as a flat dict (angles in degrees), K's coefficients included."""
        out = ModelBase.parameters(self)
        out["num"] = list(self.num)
        out["den"] = list(self.den)
        return out

    # ------------------------------------------------------------ K and the wear law
    def polynomials(self) -> tuple[np.ndarray, np.ndarray]:
        """K's numerator and denominator in **ascending** powers of lambda [rad/s].

        The numerator is padded to the denominator's length; a K(0) below
        STRUCTURAL_ZERO_RTOL of K's scale is set to exactly 0.

        Returns
        -------
        num, den : np.ndarray
        """
        den = np.array(self.den[::-1], dtype=float)
        num = np.zeros(den.size)
        num[:len(self.num)] = self.num[::-1]
        if den[0] != 0 and num[0] != 0:
            w = np.abs(self.poles())
            w = np.concatenate([w[w > 0], [1.0]])
            lam = 1j * np.geomspace(w.min() * 1e-2, w.max() * 1e2, 200)
            scale = np.max(np.abs(np.polyval(num[::-1], lam) / np.polyval(den[::-1], lam)))
            if abs(num[0] / den[0]) <= STRUCTURAL_ZERO_RTOL * scale:
                num[0] = 0.0
        return num, den

    def poles(self) -> np.ndarray:
        """Poles of K [rad/s] (the vehicle's modes)."""
        return np.roots(np.array(self.den, dtype=float))

    def contact_stiffness(self) -> tuple[np.ndarray, np.ndarray]:
        """K's numerator and denominator, ascending in lambda [rad/s] (:meth:`polynomials`).

        Returns
        -------
        num, den : np.ndarray
            Ascending coefficients (num padded to den's length, the structural zero applied).
        """
        return self.polynomials()

    def state_space(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """A realisation of K: x' = A x + B w, dFn = C x + D w (controllable canonical form).

        Returns
        -------
        A, B, C, D : np.ndarray
            Shapes (n, n), (n, 1), (1, n), (1, 1), n = deg den; w [m], dFn [N].
        """
        num, den = self.polynomials()                  # ascending, num padded to den's length
        n = den.size - 1
        a = den / den[-1]                              # monic
        c = num / den[-1]
        D = c[-1]
        A = np.zeros((n, n))
        B = np.zeros((n, 1))
        if n:
            A[:-1, 1:] = np.eye(n - 1)
            A[-1, :] = -a[:-1]
            B[-1, 0] = 1.0
        C = (c[:-1] - D * a[:-1])[None, :]             # strictly proper part
        return A, B, C, np.array([[D]])

    def modes(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Partial fractions K = D + sum_i r_i/(lambda - p_i): the diagonal realisation.

        xi_i' = p_i*xi_i + w, dFn = sum_i r_i*xi_i + D*w with r_i = N(p_i)/den'(p_i),
        N = num - D*den (:theory:`general-loop`); the structural zero K(0) = 0 applied.

        Returns
        -------
        p : np.ndarray, complex, shape (n,)
            Poles [rad/s].
        b : np.ndarray, complex, shape (n, 1)
            Input weights (ones).
        r : np.ndarray, complex, shape (1, n)
            Residues [N/(m s)].
        D : np.ndarray, shape (1, 1)
            K(inf) [N/m].

        Raises
        ------
        ConvergenceError
            If two poles coincide to ``POLE_SEPARATION_RTOL`` (no diagonal realisation).
        """
        num, den = self.polynomials()
        D = num[-1] / den[-1]
        strict = num - D * den                         # N(lambda) = num - D*den, degree < deg den
        strict[-1] = 0.0
        p = np.roots(den[::-1])
        if p.size > 1:
            gap = np.abs(p[:, None] - p[None, :]) + np.diag(np.full(p.size, np.inf))
            scale = np.maximum(np.abs(p)[:, None], np.abs(p)[None, :])
            close = gap <= POLE_SEPARATION_RTOL * np.maximum(scale, 1e-300)
            if np.any(close):
                i, j = np.argwhere(close)[0]
                raise ConvergenceError(
                    f"the vehicle's K has a repeated pole ({p[i]:.6g} and {p[j]:.6g} rad/s): the "
                    "modal simulator needs distinct poles; separate the modes slightly")
        if p.size == 0:                                # a constant K: no modes, only D
            return (np.zeros(0, complex), np.ones((0, 1), complex), np.zeros((1, 0), complex),
                    np.array([[D]]))
        dden = np.arange(1, den.size) * den[1:]        # den' ascending
        r = np.polynomial.polynomial.polyval(p, strict) / np.polynomial.polynomial.polyval(p, dden)
        return p, np.ones((p.size, 1), complex), r.astype(complex)[None, :], np.array([[D]])

    @property
    def K_inf(self) -> float:
        """K at infinite frequency [N/m] (0 for a strictly proper K)."""
        return self.num[0] / self.den[0] if len(self.num) == len(self.den) else 0.0

    def _kappa(self):
        if self.kappa_pin is not None:
            return self.kappa_pin
        if self.Cwear is not None:
            if self.K_inf == 0:
                raise ParameterError("Cwear = kappa*K(inf) cannot be pinned for a strictly proper "
                                     "K (K(inf) = 0); pin kappa instead")
            return self.Cwear / self.K_inf
        if self.wear_law == "sueoka":
            return sueoka_kappa(self.n, self.nu, self.Fn0, self.r, self.alpha, self.gamma,
                                self.uniform_wear, self.a_s, self.a_c)
        if self.wear_law == "combined":       # kappa = kappa_veen + kappa_s (section 12)
            return combined_kappa(self)
        return wear_coefficient(self.nu, 1.0, self.Fn0, self.n, self.mf, self.alpha, self.gamma)

    @cached_property
    def kappa(self):
        """Wear-law coefficient kappa [m/N]: eq. 3.22 without cr, or pinned (kappa, Cwear/K(inf)).

        Raises
        ------
        ParameterError
            The resulting Cwear = kappa*K(inf) has ``|Cwear| >= 1`` (the rule holds however
            Cwear arises), or Cwear is pinned for a strictly proper K.
        """
        kappa = self._kappa()
        if self.Cwear is None:
            how = ("pinned kappa" if self.kappa_pin is not None else
                   "Sueoka's kappa_s" if self.wear_law == "sueoka" else
                   "kappa_veen + kappa_s" if self.wear_law == "combined" else "kappa (eq. 3.22)")
            check_cwear(np.asarray(kappa) * self.K_inf,
                        f"{how} = {float(np.ravel(kappa)[0]):.4g} m/N times K(inf) = "
                        f"{self.K_inf:.4g} N/m; Fn0 = {float(np.ravel(self.Fn0)[0]):.6g} N")
        return kappa

    @cached_property
    def cwear(self):
        """Thesis-visible wear coefficient Cwear = kappa*K(inf) [-] (:theory:`general-loop`)."""
        return self.Cwear if self.Cwear is not None else self.kappa * self.K_inf

    @property
    def fn(self) -> float:
        """Highest undamped natural frequency of the vehicle's modes, |pole|/(2*pi) [Hz].

        For a tyre on a vehicle this is the belt mode, the one eq. 2.8 uses.
        """
        p = self.poles()
        p = p[np.abs(p) > 0]
        return float(np.max(np.abs(p)) / (2 * math.pi)) if p.size else math.nan


MODELS["vehicle"] = VehicleModel
