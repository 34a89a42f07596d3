"""The two mechanical models with the wear feedback (:theory:`tyre-models`).

Models are immutable; :meth:`replace` gives a variant for a design study.  Any
numeric parameter may be a numpy array; it broadcasts against speed and against
the other parameters.

Sign convention (:theory:`tyre-models`, "What U is"): the wear state U enters the
contact force like a bump (Fn rises with U) while the wear law adds to U where
the force is low.  Read literally as "material removed" the feedback sign would
flip.  The equations as written are the definition; they are mathematically the
same as Sueoka's global law (more force, more wear) with U as material removed,
which is why the thesis finds both laws give the same relative trends (App. C).
"""
from __future__ import annotations

from dataclasses import dataclass, field, fields, replace as _dc_replace
from functools import cached_property
import math

import numpy as np
from numpy.typing import ArrayLike

from .mechanics import Mechanics, modal_form
from .magic_formula import MF_CLASSES, MF_KEYS, TIR_KEYS, MagicFormula
from .parameters import (MODEL_KEYS, OPTIONAL_FIELDS, ParameterError, check_key, validate_cwear,
                         validate_value)
from .patch import PATCH_PRESSURES, patch_angle
from .polynomials import polyval
from .wear import (SUEOKA_LAWS, check_cwear, check_pin_and_law, check_wear_law, combined_kappa, law_kappas,
                   sueoka_kappa, warn_cwear, wear_coefficient)
from .units import KMH  # noqa: F401 (re-exported)

__all__ = ["PATCH_ANGLE_MAX", "rotation_speed", "spots_eq28", "ModelBase", "PointContactModel", "TyreModel",
           "QuarterCarModel", "MODELS"]

PATCH_ANGLE_MAX = math.pi / 4   # phi = a/r: a patch beyond a quarter of the wheel is not a patch


def rotation_speed(speed: ArrayLike, r: ArrayLike) -> np.ndarray:
    """Omega = v / r [rad/s] for speed [km/h] and radius r [m] (:theory:`delay-equation`).

    Parameters
    ----------
    speed : array_like
        Forward speed V [km/h].
    r : array_like
        Wheel radius [m].

    Returns
    -------
    np.ndarray
        Rotation speed Omega = V/(3.6*r) [rad/s].
    """
    speed = np.asarray(speed, dtype=float)
    return speed * KMH / r


def spots_eq28(speed: ArrayLike, r: ArrayLike, fn: ArrayLike) -> np.ndarray:
    """Spot-number shortcut, eq. 2.8 / 5.1: 7.2*pi*r*fn/V.

    Parameters
    ----------
    speed : array_like
        Forward speed V [km/h].
    r : array_like
        Wheel (effective) radius [m].
    fn : array_like
        Belt natural frequency [Hz] (eq. 4.4).

    Returns
    -------
    np.ndarray
        Number of belt periods per revolution [-], the expected spot number.
    """
    return 7.2 * math.pi * np.asarray(r) * np.asarray(fn) / np.asarray(speed, dtype=float)


@dataclass(frozen=True, eq=False)
class ModelBase:
    """Behaviour shared by every model (parameters, replace, the wear law, Magic Formula).

    The tyre, the quarter car and any :class:`~stability.vehicle.VehicleModel` derive
    from it; their own parameters are those of ``MODEL_KEYS[kind]``.  The fields here
    are common to all: the Magic Formula, the wear-law settings and pins, the contact
    patch (:theory:`magic-formula, wear-laws, general-loop, patch`) and the set's name.
    """

    mf: MagicFormula = field(default_factory=MagicFormula)
    Cwear: float | None = None
    wear_law: str = "veen"
    uniform_wear: float | None = None
    a_s: float | None = None
    a_c: float | None = None
    patch_length: float = 0.0
    patch_pressure: str = "uniform"
    kappa_pin: float | None = None
    name: str = "model"
    kind = ""                       # "tyre", "quarter-car" or "vehicle" (class attribute)

    def __post_init__(self):
        for name in MODEL_KEYS[self.kind]:
            object.__setattr__(self, name, validate_value(name, getattr(self, name)))
        object.__setattr__(self, "Cwear", validate_cwear(self.Cwear))
        check_wear_law(self.wear_law, self.uniform_wear, self.a_s, self.a_c)
        if self.kappa_pin is not None:
            bad = isinstance(self.kappa_pin, (bool, str, bytes))
            if not bad:
                try:
                    k = np.asarray(self.kappa_pin, dtype=float)
                except (TypeError, ValueError):
                    bad = True
            if bad or np.iscomplexobj(self.kappa_pin) or not np.all(np.isfinite(k)):
                raise ParameterError(f"parameter 'kappa' = {self.kappa_pin!r} must be a finite "
                                     "number [m/N] (the wear-law coefficient; Cwear = kappa*K(inf) "
                                     "must satisfy |Cwear| < 1)")
            if self.Cwear is not None:
                raise ParameterError("pin Cwear or kappa, not both: Cwear = kappa*K(inf)")
            object.__setattr__(self, "kappa_pin", float(k) if k.ndim == 0 else k)
            if np.any(k <= 0):            # as for a pinned Cwear <= 0 (validate_cwear)
                warn_cwear(pinned=True, zero=bool(np.all(k == 0)), name="kappa")
        check_pin_and_law(self.wear_law, self.Cwear is not None or self.kappa_pin is not None)
        object.__setattr__(self, "patch_length", validate_value("patch_length", self.patch_length))
        if self.patch_pressure not in PATCH_PRESSURES:
            raise ParameterError(f"patch_pressure = {self.patch_pressure!r} is not allowed; use "
                                 + " or ".join(repr(p) for p in PATCH_PRESSURES))
        if np.any(patch_angle(self.patch_length, self.r) >= PATCH_ANGLE_MAX):
            raise ParameterError(f"patch_length = {self.patch_length} m covers more than a quarter "
                                 f"of the circumference of r = {self.r} m (phi = a/r < pi/4)")
        if not isinstance(self.mf, MF_CLASSES):
            raise ParameterError("mf must be a MagicFormula, MagicFormula52 or MagicFormula6")
        for k, v in self.mf.coefficients().items():
            validate_value(k, v)

    # ---------------------------------------------------------------- API
    def replace(self, **changes) -> ModelBase:
        """Return a copy with parameters changed (thesis symbols, angles in degrees).

        Magic Formula coefficients (``pDy1``, ..., ``Fzn``) and ``mf_variant``
        may be given directly; they go to the Magic Formula object.

        Parameters
        ----------
        **changes
            New values keyed by thesis symbol (:theory:`conventions`): masses [kg],
            stiffnesses [N/m], dampings [Ns/m], ``nu`` [m/N], ``n`` [-], ``r`` [m],
            ``Fl0`` [N], ``alpha``/``gamma`` [deg], ``g`` [m/s^2], ``Cwear`` [-],
            Magic Formula coefficients [-] (``Fzn`` [N]), ``mf_variant``, ``name``.

        Returns
        -------
        TyreModel or QuarterCarModel
            A validated copy (name suffixed with ``*`` unless given).

        Raises
        ------
        ParameterError
            For an unknown name, a coefficient of another Magic Formula form, or a
            value out of its allowed range.
        """
        mf_changes = {}
        own = {}
        for key, value in changes.items():
            if key == "name":
                own[key] = value
                continue
            if key in self.mf.coefficients():      # any coefficient of this form (MF 5.2/6.x too)
                mf_changes[key] = value
                continue
            if key == "kappa":                     # the pin of the wear-law coefficient
                own["kappa_pin"] = value
                continue
            if key in MF_KEYS or key in TIR_KEYS:
                raise ParameterError(f"'{key}' is not a coefficient of the {self.mf.variant} "
                                     f"Magic Formula of '{self.name}'; its coefficients are: "
                                     + ", ".join(self.mf.coefficients()))
            check_key(key, self.kind, tuple(self.mf.coefficients()))
            if key == "mf_variant":
                mf_changes["variant"] = value
            else:
                own[key] = value
        if mf_changes:
            own["mf"] = self.mf.replace(**mf_changes)
        own.setdefault("name", self.name + "*" if not self.name.endswith("*") else self.name)
        return _dc_replace(self, **own)

    def check_parameter(self, name: str) -> None:
        """Raise :class:`ParameterError` unless ``name`` is a parameter of this model.

        Model parameters, ``Cwear``, ``mf_variant`` and every coefficient of the
        model's own Magic Formula form (MF 5.2 / 6.x coefficients included).

        Parameters
        ----------
        name : str
            Thesis symbol or Magic Formula coefficient name.

        Raises
        ------
        ParameterError
            If ``name`` is not a parameter of this model.
        """
        if name not in self.mf.coefficients():
            check_key(name, self.kind)

    def replace_unchecked(self, **changes):
        """:meth:`replace` for numeric values that need no new validation (engine hot paths).

        For values inside a range whose ends were validated by :meth:`replace` (chart
        continuation) or within a difference step of a valid value (sensitivities).
        Names must be model parameters or Magic Formula coefficients.

        Parameters
        ----------
        **changes : float or ndarray
            New values by parameter name (thesis symbols) [each parameter's unit].
        """
        values = {f.name: getattr(self, f.name) for f in fields(self)}
        coefficients = self.mf.coefficients()
        mf_changes = {k: v for k, v in changes.items() if k in coefficients}
        for k, v in changes.items():
            if k not in mf_changes:
                values[OPTIONAL_FIELDS.get(k, k)] = v if np.ndim(v) else float(v)
        if mf_changes:
            values["mf"] = self.mf.replace(**mf_changes)
        return type(self)._unchecked(values)

    @classmethod
    def _unchecked(cls, values: dict):
        """An instance from its field values, without ``__post_init__``'s validation.

        Cached properties (the wear coefficients) start empty: they are derived anew.
        """
        new = object.__new__(cls)
        for f in fields(cls):
            object.__setattr__(new, f.name, values[f.name])
        return new

    def parameters(self) -> dict:
        """All parameters as a flat dict keyed by thesis symbol (angles in degrees).

        Returns
        -------
        dict
            Thesis symbol -> float or list (units of :theory:`conventions`), Magic
            Formula coefficients, ``mf_variant`` and, if pinned, ``Cwear``.
        """
        out = {k: _plain(getattr(self, k)) for k in MODEL_KEYS[self.kind]}
        out.update({k: _plain(v) for k, v in self.mf.coefficients().items()})
        out["mf_variant"] = self.mf.variant
        out["wear_law"] = self.wear_law
        out["patch_length"] = _plain(self.patch_length)
        out["patch_pressure"] = self.patch_pressure
        for k in ("uniform_wear", "a_s", "a_c"):
            if getattr(self, k) is not None:
                out[k] = _plain(getattr(self, k))
        if self.Cwear is not None:
            out["Cwear"] = _plain(self.Cwear)
        if self.kappa_pin is not None:
            out["kappa"] = _plain(self.kappa_pin)
        return out

    @property
    def shape(self) -> tuple:
        """Broadcast shape of the array-valued parameters (() for scalars)."""
        extra = ("Cwear", "kappa_pin", "uniform_wear", "a_s", "a_c", "patch_length")
        return np.broadcast_shapes(*(np.shape(getattr(self, k)) for k in MODEL_KEYS[self.kind]),
                                   *(np.shape(getattr(self, k)) for k in extra
                                     if getattr(self, k) is not None),
                                   *(np.shape(v) for v in self.mf.coefficients().values()))

    @cached_property
    def cwear(self):
        """Linearised wear coefficient Cwear [-] (eq. 3.22 / 3.51), or the pinned ``Cwear``."""
        if self.Cwear is not None:
            return self.Cwear
        if self.kappa_pin is not None:         # Cwear = kappa*K(inf), K(inf) = cr (section 10)
            return check_cwear(self.kappa_pin * self.cr, f"pinned kappa = {_first(self.kappa_pin):.4g} "
                               f"m/N times K(inf) = cr = {_first(self.cr):.4g} N/m")
        if self.wear_law == "sueoka":          # Cwear = kappa_s*K(inf), K(inf) = cr (section 12)
            ks = sueoka_kappa(self.n, self.nu, self.Fn0, self.r, self.alpha, self.gamma,
                              self.uniform_wear, self.a_s, self.a_c)
            return check_cwear(self.cr * ks, f"Sueoka's kappa_s = {_first(ks):.4g} m/N times "
                               f"K(inf) = cr = {_first(self.cr):.4g} N/m")
        if self.wear_law == "combined":        # kappa = kappa_veen + kappa_s (section 12)
            return self.cr * combined_kappa(self, self.cr)
        return wear_coefficient(self.nu, self.cr, self.Fn0, self.n, self.mf, self.alpha, self.gamma)

    @property
    def kappa(self):
        """Wear-law coefficient kappa = Cwear/cr [m/N] (:theory:`general-loop`)."""
        return self.cwear / self.cr

    @property
    def fn(self):
        """Belt natural frequency fn = sqrt((cb + cr)/mb)/(2*pi) [Hz] (eq. 4.4)."""
        return np.sqrt((self.cb + self.cr) / self.mb) / (2.0 * math.pi)

    # ---------------------------------------------------------------- the wear loop's protocol
    #: Number of wear tracks m [-] (every model gives it; several-track models m >= 2).
    m = 1
    #: All tracks have one radius (always true of one track).
    equal_radii = True
    #: Each track's name on plots and in tables, track 1 first.
    track_names = ("track 1",)
    #: The :class:`~stability.fit.FitReport` of every part of K fitted to data (none: K exact).
    fit_reports = ()
    #: Parameters may be arrays: one batch of the solver holds many parameter sets.
    batches = True

    @property
    def radii(self) -> np.ndarray:
        """Each track's radius [m], shape ``shape + (m,)`` (one track: [r])."""
        return np.asarray(self.r, dtype=float)[..., None]

    @property
    def rho(self) -> np.ndarray:
        """Each track's radius over track 1's [-] (one track: [1.0])."""
        return np.ones(1)

    @property
    def wear_laws(self) -> tuple:
        """Each track's wear law (one track: its ``wear_law``)."""
        return (self.wear_law,)

    @property
    def uniform_wear_per_rev(self) -> np.ndarray:
        """Sueoka's uniform material removed per revolution U0 = kappa_s*Fn0/n [m] per track
        (:theory:`wear-laws`; 0 without Sueoka's term), shape ``shape + (1,)``."""
        if self.wear_law not in SUEOKA_LAWS:
            return np.zeros(np.shape(self.r) + (1,))
        ks = np.asarray(law_kappas(self)[1], float)
        return (ks * np.asarray(self.Fn0, float) / np.asarray(self.n, float))[..., None]

    @property
    def kappa_split(self) -> tuple:
        """Each track's (kappa_veen, kappa_s) [m/N], shapes ``shape + (1,)``.

        (:func:`stability.wear.law_kappas`, one track.)
        """
        kv, ks = law_kappas(self)
        return np.asarray(kv, float)[..., None], np.asarray(ks, float)[..., None]

    #: The default initiation of the simulator (:class:`simulate.Initiation`): the thesis'
    #: tyre bump (section 5), a step 1 cm long [m] ...
    initiation_length = 0.01
    #: ... and 1 mm high [m] (several-track models scale it to their contacts' deflection).
    initiation_height = 0.001

    def combined_law_kappas(self) -> tuple | None:
        """Each track's (kappa_veen, kappa_s) [m/N] under the combined law, or None.

        Returns
        -------
        tuple of np.ndarray (m,) or None
            None unless the combined law applies (:theory:`wear-laws`).
        """
        if self.wear_law != "combined":
            return None
        kv, ks = law_kappas(self)
        return np.atleast_1d(np.asarray(kv, float)), np.atleast_1d(np.asarray(ks, float))

    # ---------------------------------------------------------------- the model as its K
    #: Half-width of the thesis' det A plots in omega = Im s [1/rad] (Figs 3.16, 3.22).
    thesis_range = 15.0
    #: The belt frequency fn of eq. 4.4 exists (the spot-number shortcut eq. 2.8 applies).
    has_belt = False
    #: The model was entered as its K (a user's vehicle): its sign and phase are checked.
    entered_as_K = False
    #: Parameters a set may list that the model does not use: name -> why.
    unused_parameters = {}
    #: Where the static normal force Fn0 comes from (for messages).
    Fn0_origin = "a parameter"
    #: Mechanical parameters the report's study varies (x0.8, x1.2); a vehicle's are its K,
    #: so it varies the load and the wear.
    study_parameters = ("Fn0", "nu")

    def contact_stiffness(self) -> tuple[np.ndarray, np.ndarray]:
        """K(lambda) = num/den [N/m]: ascending coefficients in lambda [rad/s] (:theory:`general-loop`).

        The one definition the wear loop, the simulator and the locus derive from.

        Returns
        -------
        num, den : np.ndarray
            Ascending coefficients, shape ``shape + (n,)`` (num padded to den's length);
            a K(0) below rounding of K's scale is exactly 0 (the structural zero).
        """
        raise NotImplementedError(f"{type(self).__name__} does not define its contact stiffness")

    def K(self, lam: ArrayLike) -> np.ndarray:
        """Dynamic contact stiffness K(lambda) [N/m] (:theory:`general-loop`).

        Parameters
        ----------
        lam : array_like, complex
            Physical Laplace variable [rad/s]; broadcasts against ``shape``.

        Returns
        -------
        np.ndarray, complex
            K [N/m].
        """
        num, den = self.contact_stiffness()
        lam = np.asarray(lam, dtype=complex)
        return polyval(num, lam) / polyval(den, lam)

    def state_space(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """x' = A x + B w, y = C x + D w: the mechanics from the contact height w [m].

        Output 0 is the contact force dFn [N] (its transfer function is K); further
        outputs are named by :attr:`output_names`.  Scalar parameters only.

        Returns
        -------
        A, B, C, D : np.ndarray
            Shapes (n, n), (n, 1), (p, n), (p, 1), SI units.
        """
        raise NotImplementedError(f"{type(self).__name__} does not define its state space")

    def modes(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Modal form of :meth:`state_space`: xi' = lam*xi + b*w, y = c xi + D w.

        Returns
        -------
        lam : np.ndarray, complex, shape (n,)
            Poles [rad/s].
        b : np.ndarray, complex, shape (n, 1)
            Input weights of the modes [per m of height].
        c : np.ndarray, complex, shape (p, n)
            Output weights (outputs of :attr:`output_names`).
        D : np.ndarray, shape (p, 1)
            Feedthrough (K(inf) [N/m] for the force).

        Raises
        ------
        ConvergenceError
            If the state matrix is defective (no diagonal, modal form).
        """
        return modal_form(*self.state_space())

    @property
    def output_names(self) -> tuple:
        """Names of the outputs of :meth:`state_space`, ``"dFn"`` first."""
        return ("dFn",)

    def det_A_unit(self) -> tuple[float, str]:
        """The divisor and unit label of det A = e^(-2*pi*s)*N - D for plots.

        det A is in the units of K's denominator D; a model given by K alone has no
        physical scale for it, so D is made monic: (rad/s)^n for n poles.

        Returns
        -------
        scale : float
            Divisor of det A (D's leading coefficient) [D's units per (rad/s)^n].
        unit : str
            Label of det A / scale (matplotlib mathtext).
        """
        den = self.contact_stiffness()[1]
        return float(den[..., -1]), f"(rad/s)$^{den.shape[-1] - 1}$, den K monic"

    def Omega(self, speed: ArrayLike) -> np.ndarray:
        """Rotation speed Omega = v/r [rad/s] at a forward speed (:theory:`delay-equation`).

        Parameters
        ----------
        speed : array_like
            Forward speed [km/h].

        Returns
        -------
        np.ndarray
            Omega [rad/s].
        """
        return rotation_speed(speed, self.r)

    def periods_per_revolution(self, speed: ArrayLike) -> dict:
        """Natural periods of the belt per revolution (eq. 2.8; the quarter car gives all masses).

        Parameters
        ----------
        speed : array_like
            Forward speed [km/h].

        Returns
        -------
        dict
            ``mb`` -> 7.2*pi*r*fn/V [-], belt periods per revolution.
        """
        return {"mb": self.spots_eq28(speed)}

    def spots_eq28(self, speed: ArrayLike) -> np.ndarray:
        """Expected spot number at a forward speed, eq. 2.8 / 5.1.

        Parameters
        ----------
        speed : array_like
            Forward speed [km/h].

        Returns
        -------
        np.ndarray
            7.2*pi*r*fn/V [-], belt periods per revolution.
        """
        return spots_eq28(speed, self.r, self.fn)


def _first(v) -> float:
    return float(np.ravel(v)[0])


def _plain(v):
    return float(v) if np.ndim(v) == 0 else np.asarray(v).tolist()


class PointContactModel(ModelBase):
    """A model with masses on one contact spring cr: K, state space and det A from its
    :meth:`mechanics` (:mod:`stability.mechanics`, :theory:`tyre-models, general-loop`)."""

    has_belt = True

    def mechanics(self) -> Mechanics:
        """The mass, damping and free stiffness matrices and the contact stiffness cr.

        Returns
        -------
        Mechanics
            Batch shape ``shape`` for array-valued parameters.
        """
        raise NotImplementedError

    def contact_stiffness(self) -> tuple[np.ndarray, np.ndarray]:
        """K = cr*(det M - cr*adj11)/det M [N/m], ascending in lambda [rad/s] (:theory:`general-loop`).

        Returns
        -------
        num, den : np.ndarray
            Ascending coefficients, shape ``shape + (2n + 1,)``; den = det M(lambda).
        """
        return self.mechanics().contact_stiffness()

    @property
    def K_inf(self):
        """K at infinite frequency: the contact stiffness cr [N/m] (the contact is stiff)."""
        return self.cr

    def state_space(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """x = [q, q'], outputs dFn = cr*(w - zb) [N] then the displacements q [m].

        Returns
        -------
        A, B, C, D : np.ndarray
            Shapes (2n, 2n), (2n, 1), (1 + n, 2n), (1 + n, 1), SI units.
        """
        return self.mechanics().state_space()

    @property
    def output_names(self) -> tuple:
        """``("dFn", "zb", ...)``: the contact force, then the displacements."""
        return ("dFn",) + self.mechanics().names

    def det_A_unit(self) -> tuple[float, str]:
        """det A = det of the (n+1) x (n+1) matrix A(s) is in (N/m)^n for n masses.

        Returns
        -------
        scale : float
            1 (det A is plotted as it is).
        unit : str
            "N/m" (tyre) or "(N/m)$^n$" (matplotlib mathtext).
        """
        n = self.mechanics().n
        return 1.0, "N/m" if n == 1 else f"(N/m)$^{n}$"


@dataclass(frozen=True, eq=False)
class TyreModel(PointContactModel):
    """Rigid-ring tyre, one degree of freedom (thesis Fig 3.1, eqs. 3.1-3.14).

    Belt mass ``mb`` between the fixed axle (sidewall stiffness ``cb``, damping
    ``kb``) and the road (residual stiffness ``cr``), point contact.  Defaults are
    thesis Table 3.1 (``Fl0`` is the axle load; Fn0 = Fl0 + mb*g = 4000.1 N).

    Attributes
    ----------
    mb : float
        Belt mass [kg].
    cb : float
        Sidewall stiffness [N/m].
    cr : float
        Residual (contact) stiffness [N/m].
    kb : float
        Sidewall damping [Ns/m].
    nu : float
        Wear coefficient of the abrasive law [m/N] (eq. 3.9).
    n : float
        Load exponent of the wear law [-].
    r : float
        Wheel radius [m].
    Fl0 : float
        Constant axle load [N].
    alpha : float
        Toe angle [deg].
    gamma : float
        Camber angle [deg].
    g : float
        Gravitational acceleration [m/s^2].
    mf : MagicFormula
        The lateral-force Magic Formula (:theory:`magic-formula`).
    Cwear : float or None
        Optional pinned wear coefficient [-] instead of eq. 3.22.
    wear_law : str
        "veen" (the local abrasive law, section 4; default), "sueoka" (the global law,
        section 12: Cwear = kappa_s*cr) or "combined" (both: Cwear = (kappa_veen + kappa_s)*cr).
    uniform_wear : float or None
        Sueoka: the uniform wear rate h [mm per 1000 km] (tread life).
    a_s, a_c : float or None
        Sueoka: beta = |a_s*alpha + a_c*gamma| factors [per rad].
    patch_length : float
        Contact patch length 2a [m] (0: point contact; :theory:`patch`).
    patch_pressure : str
        "uniform" or "parabolic" pressure over the patch.
    kappa_pin : float or None
        Pinned wear-law coefficient kappa [m/N] (``--set kappa=...``), instead of
        eq. 3.22 or Sueoka's kappa_s; Cwear = kappa*K(inf).
    name : str
        Label used in outputs.
    """

    mb: float = 4.6
    cb: float = 0.941e6
    cr: float = 0.299e6
    kb: float = 147.0
    nu: float = 1.09e-13
    n: float = 1.0
    r: float = 0.300
    Fl0: float = 3955.0
    alpha: float = -1.0
    gamma: float = 0.0
    g: float = 9.81
    name: str = "thesis-tyre"
    kind = "tyre"
    thesis_range = 10.0
    study_parameters = ("mb", "cb", "cr", "kb")
    unused_parameters = {"ma": "the tyre model has no unsprung mass (Table 3.1 lists ma unused)"}
    Fn0_origin = "Fl0 + mb*g"

    def mechanics(self) -> Mechanics:
        """Belt mb on the sidewall (cb, kb) to the fixed axle, cr to the road (eq. 3.14).

        Returns
        -------
        Mechanics
            One degree of freedom zb [m].
        """
        return Mechanics.from_matrices([[self.mb]], [[self.kb]], [[self.cb]], self.cr, ("zb",))

    @property
    def Fn0(self):
        """Static normal force Fn0 = Fl0 + mb*g [N] (eq. 3.4)."""
        return self.Fl0 + self.mb * self.g

    def equilibrium(self) -> dict:
        """Static equilibrium (eqs. 3.4-3.6).

        Returns
        -------
        dict
            ``Fn0`` [N], belt position ``Zb0`` [m], axle position ``Za0`` [m].
        """
        Fn0 = self.Fn0
        Zb0 = -Fn0 / self.cr
        Za0 = -self.Fl0 / self.cb - Fn0 / self.cr
        return {"Fn0": Fn0, "Zb0": Zb0, "Za0": Za0}

    def modal_frequencies(self) -> np.ndarray:
        """Undamped natural frequency of the belt (eq. 4.4).

        Returns
        -------
        np.ndarray, shape ``shape + (1,)``
            fn = sqrt((cb + cr)/mb)/(2*pi) [Hz].
        """
        return np.asarray(self.fn)[..., None]


@dataclass(frozen=True, eq=False)
class QuarterCarModel(PointContactModel):
    """Quarter car with the rigid-ring tyre (thesis Fig 3.18, eqs. 3.37-3.58).

    Belt ``mb``, unsprung mass ``ma``, sprung mass ``ms``; sidewall ``cb``, ``kb``
    between belt and unsprung mass; suspension ``cs``, ``ks`` between unsprung and
    sprung mass; residual stiffness ``cr`` to the road.  Defaults are thesis
    Table 3.2.  The static load follows from the masses: Fn0 = (ma + ms + mb)*g
    (eq. 3.43).

    Attributes
    ----------
    mb, ma, ms : float
        Belt, unsprung and sprung mass [kg].
    cb, cr, cs : float
        Sidewall, residual (contact) and suspension stiffness [N/m].
    kb, ks : float
        Sidewall and suspension damping [Ns/m].
    nu : float
        Wear coefficient of the abrasive law [m/N] (eq. 3.9).
    n : float
        Load exponent of the wear law [-].
    r : float
        Wheel radius [m].
    alpha, gamma : float
        Toe and camber angle [deg].
    g : float
        Gravitational acceleration [m/s^2].
    mf : MagicFormula
        The lateral-force Magic Formula (:theory:`magic-formula`).
    Cwear : float or None
        Optional pinned wear coefficient [-] instead of eq. 3.22 / 3.51.
    wear_law : str
        "veen" (the local abrasive law, section 4; default), "sueoka" (the global law,
        section 12: Cwear = kappa_s*cr) or "combined" (both: Cwear = (kappa_veen + kappa_s)*cr).
    uniform_wear : float or None
        Sueoka: the uniform wear rate h [mm per 1000 km] (tread life).
    a_s, a_c : float or None
        Sueoka: beta = |a_s*alpha + a_c*gamma| factors [per rad].
    patch_length : float
        Contact patch length 2a [m] (0: point contact; :theory:`patch`).
    patch_pressure : str
        "uniform" or "parabolic" pressure over the patch.
    kappa_pin : float or None
        Pinned wear-law coefficient kappa [m/N] (``--set kappa=...``), instead of
        eq. 3.22 or Sueoka's kappa_s; Cwear = kappa*K(inf).
    name : str
        Label used in outputs.
    """

    mb: float = 4.6
    ma: float = 20.0
    ms: float = 383.0
    cb: float = 0.941e6
    cr: float = 0.299e6
    cs: float = 19.6e3
    kb: float = 147.0
    ks: float = 490.0
    nu: float = 1.09e-13
    n: float = 1.0
    r: float = 0.300
    alpha: float = -1.0
    gamma: float = 0.0
    g: float = 9.81
    name: str = "thesis-quarter-car"
    kind = "quarter-car"
    study_parameters = ("mb", "ma", "ms", "cb", "cr", "cs", "kb", "ks")
    Fn0_origin = "from the masses"

    def mechanics(self) -> Mechanics:
        """Belt, unsprung and sprung mass in a chain (eqs. 3.47-3.49), cr to the road.

        Returns
        -------
        Mechanics
            Degrees of freedom zb, za, zs [m].
        """
        kb, ks, cb, cs = self.kb, self.ks, self.cb, self.cs
        return Mechanics.from_matrices(
            [[self.mb, 0.0, 0.0], [0.0, self.ma, 0.0], [0.0, 0.0, self.ms]],
            [[kb, -kb, 0.0], [-kb, kb + ks, -ks], [0.0, -ks, ks]],
            [[cb, -cb, 0.0], [-cb, cb + cs, -cs], [0.0, -cs, cs]], self.cr, ("zb", "za", "zs"))

    @property
    def Fn0(self):
        """Static normal force Fn0 = (ma + ms + mb)*g [N] (eq. 3.43)."""
        return (self.ma + self.ms + self.mb) * self.g

    def equilibrium(self) -> dict:
        """Static equilibrium (eqs. 3.43-3.46).

        Returns
        -------
        dict
            ``Fn0`` [N]; belt, unsprung and sprung mass positions ``Zb0``, ``Za0``,
            ``Zs0`` [m].
        """
        Fn0 = self.Fn0
        Zb0 = -Fn0 / self.cr
        Za0 = Zb0 - (self.ma + self.ms) * self.g / self.cb
        Zs0 = Za0 - self.ms * self.g / self.cs
        return {"Fn0": Fn0, "Zb0": Zb0, "Za0": Za0, "Zs0": Zs0}

    def mass_stiffness(self) -> tuple[np.ndarray, np.ndarray]:
        """Mass and stiffness matrices of X = [zb, za, zs] (eqs. 3.47-3.49, no damping).

        Returns
        -------
        M : np.ndarray, shape ``shape + (3, 3)``
            Mass matrix [kg].
        K : np.ndarray, shape ``shape + (3, 3)``
            Stiffness matrix [N/m].
        """
        mech = self.mechanics()
        K = mech.stiffness.copy()
        K[..., 0, 0] = K[..., 0, 0] + mech.kc
        return mech.mass, K

    def modal_frequencies(self) -> np.ndarray:
        """True undamped modal frequencies of the 3-mass system (:theory:`tyre-models`).

        Returns
        -------
        np.ndarray, shape ``shape + (3,)``
            Frequencies [Hz], ascending.
        """
        M, K = self.mass_stiffness()
        w2 = np.linalg.eigvals(np.linalg.solve(M, K)).real
        return np.sqrt(np.sort(w2, axis=-1)) / (2.0 * math.pi)

    def single_mass_estimates(self) -> dict:
        """Single-mass frequency estimates [Hz] of :theory:`tyre-models`.

        fn_mb = sqrt((cb + cr)/mb)/(2*pi), fn_ma = sqrt((ctot + cs)/ma)/(2*pi),
        fn_ms = sqrt(1/(1/cs + 1/cb + 1/cr)/ms)/(2*pi), ctot = cb*cr/(cb + cr).

        Returns
        -------
        dict
            ``mb``, ``ma``, ``ms`` -> frequency estimate [Hz].
        """
        ctot = self.cb * self.cr / (self.cb + self.cr)
        two_pi = 2.0 * math.pi
        return {
            "mb": np.sqrt((self.cb + self.cr) / self.mb) / two_pi,
            "ma": np.sqrt((ctot + self.cs) / self.ma) / two_pi,
            "ms": np.sqrt(1.0 / (1.0 / self.cs + 1.0 / self.cb + 1.0 / self.cr) / self.ms) / two_pi,
        }

    def periods_per_revolution(self, speed: ArrayLike) -> dict:
        """Natural periods per revolution of each mass (thesis Tables 5.12-5.14, :theory:`tyre-models`).

        Parameters
        ----------
        speed : array_like
            Forward speed [km/h].

        Returns
        -------
        dict
            The single-mass estimates (keys ``mb``, ``ma``, ``ms``) and the true
            modal values (key ``modal``, ascending), all in periods per revolution [-].
        """
        T = 2.0 * math.pi / self.Omega(speed)
        out = {k: v * T for k, v in self.single_mass_estimates().items()}
        out["modal"] = self.modal_frequencies() * np.asarray(T)[..., None]
        return out


MODELS = {"tyre": TyreModel, "quarter-car": QuarterCarModel}
"""Model classes by kind; :class:`stability.vehicle.VehicleModel` registers "vehicle"."""
