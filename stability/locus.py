"""Nyquist-style encirclement loci with rigorous winding counts.

The thesis decides stability from plots of det A(j*omega) (Figs 3.16-3.17 for
the tyre, 3.22-3.23 for the quarter car), read by eye.  Here the count is taken
on a closed contour: the imaginary axis from -j*W to j*W (W = omega_max, a
half-integer), the edges Im s = +-W, and a right edge beyond the proven bound on
Re s.  Counted counter-clockwise, the winding of det A equals the number of
zeros inside, ``rhp_total``.

Why the raw plot misleads: det A = -det M * g with g = 1 - e^(-2*pi*s)*mu(s).
On the imaginary axis |e^(-2*pi*j*omega)| = 1 and mu ~ 1, so det A passes within
about Cwear*|det M| of the origin near every integer omega, while its size
elsewhere is |det M| ~ 1e6..1e22.  Whether each pass goes left or right of the
origin is invisible at any scale that shows the whole curve.  The normalised
view plots g on a logarithmic radius (distance from the origin in decades above
the closest approach, phase kept), a map that preserves the winding about the
origin and makes every pass visible.

Several wear tracks (:theory:`tracks`) count det A = det(diag(e^(2*pi*rho_i*s)) - M(s)) on
the same contour, normalised the same way (g = det(I - E(s) M(s)), E = diag(e^(-2*pi*rho_i*s)));
each structure follows the phase its own way (:mod:`stability.winding`), and the result, its
plot and its JSON are one :class:`Locus` for every model.

The frequency grid (one track) is adaptive (:mod:`stability.wearloop.contour`): bisection until the
phase step of g is below pi/4; ``min_distance_to_origin`` (of g along the
contour) says how close the count came to being ambiguous.  The quarter car's
structural root s = 0 is excluded by an indentation from j*eps to eps.

python-control: its Nyquist tools assume a rational L(s) whose contour at
infinity maps to a point.  With the delay, |L(j*omega)| = |mu| ~ 1 for all
omega, so the curve circles forever and the classical Nyquist count over the
whole axis is undefined: that is where the delay term takes us beyond it.  On
our finite closed contour, though, the sampled return difference is ordinary
frequency-response data: ``control.frd`` of L = g - 1 along the contour and
``control.nyquist_response`` count the encirclements of -1, an independent
cross-check of the winding (``control_count``).
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
import math
from typing import TYPE_CHECKING
import warnings

import numpy as np

from .characteristic import WearLoopBatch
from .roots import KMAX_LIMIT, find_roots
from .errors import ParameterError
from .parameters import check_speed
from .results import ResultMixin
from .winding import winding

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = ["Locus", "encirclement_locus", "default_omega_max", "check_omega_max", "OMEGA_MAX_LIMIT",
           "HALF_INTEGER_TOL"]

HALF_INTEGER_TOL = 1e-12     # omega_max must be a half-integer to this tolerance
#: Largest contour half-height [1/rad]: the root finder's highest spot number + 0.5.
OMEGA_MAX_LIMIT = KMAX_LIMIT + 0.5


@dataclass
class Locus(ResultMixin):
    """Result of :func:`encirclement_locus`, for any number of wear tracks.

    Attributes
    ----------
    model : model
        The model (one track or several).
    speed : float
        Forward speed [km/h].
    omega_max : float
        Half-height W of the contour [1/rad] (normalised; Im s = spots on track 1).
    contour : ndarray complex
        The closed contour in normalised s [1/rad], counter-clockwise, both halves.
    g : ndarray complex
        The normalised characteristic function det(I - E(s) M(s)) on the contour [-]: for one
        track the return difference 1 - e^(-2*pi*s)*mu(s) (:theory:`wear-loop`), for several
        E = diag(e^(-2*pi*rho_i*s)) (:theory:`tracks`).  Same zeros and winding as det A.
    det_A : ndarray complex
        det A on the contour: the thesis' determinant for one track [N/m tyre, (N/m)^3
        quarter car, ``model.det_A_unit()``], det(diag(e^(2*pi*rho_i*s)) - M(s)) [-] for
        several tracks.
    winding : int
        Counter-clockwise winding of det A about the origin = zeros inside.  (At a
        speed on a band edge a root may lie within 1e-11 of the axis; the contour then
        runs along Re s = rho > 0 and that certified root is added to rhp_total, as
        ``message`` says.)
    winding_raw : float
        The accumulated phase / 2*pi before rounding [turns].
    rhp_total, rhp_upper, rhp_real : int
        Counts of :theory:`conventions` for K = omega_max.
    min_distance_to_origin : float
        Smallest |g| on the contour (outside the indentation around s = 0, where
        |g| ~ |g'(0)|*eps by construction).
    points : int
        Evaluations used.
    indented : bool
        True where the contour was indented: around s = 0 (quarter car) or, several tracks,
        right of each pole of K on the imaginary axis (an undamped mode); see
        :attr:`indentation`.
    control_count : int or None
        Encirclements counted by python-control on the same data.
    converged : bool
        True when the count is proven and agrees with the certified roots.
    message : str
        What went wrong or was noted ("" if nothing).
    axis_omega : ndarray
        Imaginary-axis samples omega = Im s [1/rad], both signs, sorted.
    axis_det_A : ndarray complex
        det A(j*omega) there [N/m tyre, (N/m)^3 quarter car].
    integer_passes : ndarray complex
        g(j*k) [-], k = 1..floor(W).
    integer_det_A : ndarray complex
        det A(j*k) [N/m tyre, (N/m)^3 quarter car].
    unstable_k : ndarray of bool
        Per k = 1..floor(W): the k-spot root has Re s > 0.
    roots : RootSet
        The certified roots of the same system (strip-proven counts).
    sigma_right : float
        Right edge of the contour [1/rad], beyond every root.
    """

    model: object
    speed: float
    omega_max: float
    contour: np.ndarray
    g: np.ndarray
    det_A: np.ndarray
    winding: int
    winding_raw: float
    rhp_total: int
    rhp_upper: int
    rhp_real: int
    min_distance_to_origin: float
    points: int
    indented: bool
    converged: bool
    message: str
    axis_omega: np.ndarray       # imaginary-axis samples (both signs), sorted
    axis_det_A: np.ndarray
    integer_passes: np.ndarray   # g at s = j*k, k = 1..floor(W)
    integer_det_A: np.ndarray    # det A at s = j*k
    unstable_k: np.ndarray       # bool per k = 1..floor(W): the k-spot root has Re s > 0
    roots: object = None         # the RootSet of the same system (strip-proven counts)
    sigma_right: float = math.nan

    @cached_property
    def control_count(self) -> int | None:
        """Encirclements counted by python-control on the same contour data (computed on use).

        Importing python-control takes a second or more, so it is done only when the
        cross-check is asked for.
        """
        n_up = (self.g.size + 1) // 2
        return _control_count(self.g[:n_up])

    def __repr__(self) -> str:
        return (f"Locus({self.model.kind} '{getattr(self.model, 'name', '')}', {self.speed:g} km/h, "
                f"|Im s| < {self.omega_max:g}: winding {self.winding}, rhp_total {self.rhp_total} "
                f"(upper {self.rhp_upper}, real {self.rhp_real}), min|g| "
                f"{self.min_distance_to_origin:.3g}, {self.points} points, "
                f"converged={self.converged})")

    @property
    def indentation(self) -> str:
        """Where the contour was indented, as words ("" if it was not)."""
        if not self.indented:
            return ""
        return "around s = 0" if int(self.model.m) == 1 else "right of the poles of K on the axis"

    def to_dict(self) -> dict:
        """Counts and diagnostics as plain JSON data (speed in km/h), one format for any number of tracks.

        Per-track quantities (``cwear``, ``kappa``, ``radii_m``) are lists, track 1 first,
        squeezed to a number for one track (:func:`stability.sweep.per_track`, as the map's).
        """
        from .sweep import per_track
        return {"model": self.model.kind, "tracks": int(self.model.m),
                "radii_m": per_track(self.model.radii), "cwear": per_track(self.model.cwear),
                "kappa": per_track(self.model.kappa), "speed_kmh": float(self.speed),
                "omega_max": float(self.omega_max), "winding": int(self.winding),
                "rhp_total": int(self.rhp_total), "rhp_upper": int(self.rhp_upper),
                "rhp_real": int(self.rhp_real),
                "min_distance_to_origin": (float(self.min_distance_to_origin)
                                           if math.isfinite(self.min_distance_to_origin) else None),
                "points": int(self.points), "indented": bool(self.indented),
                "sigma_right": float(self.sigma_right),
                "winding_offset": (float(abs(self.winding_raw - round(self.winding_raw)))
                                   if math.isfinite(self.winding_raw) else None),
                "control_count": None if self.control_count is None else int(self.control_count),
                "converged": bool(self.converged), "message": self.message}

    def plot(self, fig: Figure | None = None, thesis_range: float | None = None) -> Figure:
        """Thesis view (raw det A and zoom) beside the normalised view and the phase count.

        Parameters
        ----------
        fig : matplotlib.figure.Figure, optional
            Figure to fill; a new one when None.
        thesis_range : float, optional
            Half-width of the thesis view in omega [1/rad] (default 10 tyre, 15 quarter car).

        Returns
        -------
        matplotlib.figure.Figure
            See :func:`stability.plotting.plot_locus`.
        """
        from .plotting import plot_locus
        return plot_locus(self, fig=fig, thesis_range=thesis_range)


    def plot_thesis(self, ax: Axes, thesis_range: float | None = None) -> Axes:
        """det A(j*omega) over the thesis' range (Figs 3.16, 3.22).

        Parameters
        ----------
        ax : matplotlib.axes.Axes
            Where to draw.
        thesis_range : float, optional
            Half-width in omega [1/rad] (default 10 tyre, 15 quarter car).

        Returns
        -------
        matplotlib.axes.Axes
            ``ax``.
        """
        from .plotting import plot_locus_thesis
        return plot_locus_thesis(self, ax=ax, thesis_range=thesis_range)

    def plot_zoom(self, ax: Axes, thesis_range: float | None = None) -> Axes:
        """The thesis view zoomed at the origin (Figs 3.17, 3.23).

        Parameters
        ----------
        ax : matplotlib.axes.Axes
            Where to draw.
        thesis_range : float, optional
            Half-width in omega [1/rad] (default 10 tyre, 15 quarter car).

        Returns
        -------
        matplotlib.axes.Axes
            ``ax``.
        """
        from .plotting import plot_locus_zoom
        return plot_locus_zoom(self, ax=ax, thesis_range=thesis_range)

    def plot_normalised(self, ax: Axes) -> Axes:
        """g on a logarithmic radius: every pass near the origin visible, winding preserved.

        Parameters
        ----------
        ax : matplotlib.axes.Axes
            Where to draw.

        Returns
        -------
        matplotlib.axes.Axes
            ``ax``.
        """
        from .plotting import plot_locus_normalised
        return plot_locus_normalised(self, ax=ax)

    def plot_phase(self, ax: Axes) -> Axes:
        """Accumulated arg g / 2*pi along the contour: the winding as a staircase.

        Parameters
        ----------
        ax : matplotlib.axes.Axes
            Where to draw.

        Returns
        -------
        matplotlib.axes.Axes
            ``ax``.
        """
        from .plotting import plot_locus_phase
        return plot_locus_phase(self, ax=ax)


def default_omega_max(model) -> float:
    """The default contour half-height: just above the thesis' plot range of the model.

    Parameters
    ----------
    model : TyreModel, QuarterCarModel or VehicleModel
        The model (its ``thesis_range``: 10 tyre, 15 quarter car and vehicle).

    Returns
    -------
    float
        thesis_range + 0.5 [1/rad] (10.5 tyre, 15.5 quarter car), a half-integer.
    """
    return float(model.thesis_range) + 0.5


def check_omega_max(omega_max) -> float:
    """Check a contour half-height: a half-integer 1.5 .. :data:`OMEGA_MAX_LIMIT`.

    The contour must pass between two spot numbers (:theory:`outputs`), and no higher
    than the root finder's spot numbers go (``KMAX_LIMIT`` + 0.5).

    Parameters
    ----------
    omega_max : float
        Contour half-height, Im s [1/rad] (spots per revolution).

    Returns
    -------
    float
        ``omega_max`` [1/rad].

    Raises
    ------
    ParameterError
        Not a finite number, outside 1.5 .. 200.5 or not a half-integer (``name``
        ``"omega_max"``).
    """
    ok = (not isinstance(omega_max, bool) and isinstance(omega_max, (int, float, np.integer, np.floating))
          and math.isfinite(omega_max) and 1.5 <= omega_max <= OMEGA_MAX_LIMIT
          and abs(2 * omega_max - round(2 * omega_max)) < HALF_INTEGER_TOL and round(2 * omega_max) % 2 == 1)
    if not ok:
        raise ParameterError(f"omega_max = {omega_max!r} is outside the allowed range: a half-integer "
                             f"1.5, 2.5, .. {OMEGA_MAX_LIMIT:g} (the contour runs between two spot "
                             "numbers)", name="omega_max")
    return float(omega_max)


def encirclement_locus(model, speed: float, omega_max: float | None = None,
                       cwear: float | None = None, force: bool = False) -> Locus:
    """Winding count of det A on the closed right-half contour at one speed [km/h], any model.

    The argument principle on the contour of the module docstring (:theory:`wear-loop, outputs,
    tracks`): counted counter-clockwise, the winding of det A is ``rhp_total``.  The model's
    batch counts it (:mod:`stability.winding`): for one track the thesis' det A through the
    return difference g (adaptive phase steps, the contour moved around roots within rounding
    of the axis); for several tracks det(diag(e^(2*pi*rho_i*s)) - M(s)) with proven phase steps
    (a Lipschitz bound from K's partial fractions).  Either count must agree with the
    certified roots of :func:`stability.roots.find_roots`, an independent proof.

    Parameters
    ----------
    model : model
        Any model with scalar parameters (tyre, quarter car, vehicle, several tracks).
    speed : float
        Forward speed [km/h].
    omega_max : float, optional
        Half-height of the contour [1/rad], a half-integer 1.5 .. :data:`OMEGA_MAX_LIMIT`
        (default: the model's ``thesis_range`` + 0.5: 10.5 tyre, 15.5 quarter car and
        several tracks).  With unequal radii it is moved by up to 0.3 to where every track's
        phase is far from 2*pi*Z (``Locus.omega_max`` says where).
    cwear : float, optional
        Pin the wear coefficient [-] (one track; several tracks pin ``kappa`` on the model).
    force : bool
        Go on even when the work is estimated above the budget (:mod:`stability.budget`).

    Returns
    -------
    Locus
        Contour, g and det A on it, the counts and whether they are proven.

    Raises
    ------
    ParameterError
        If ``omega_max`` is not a half-integer 1.5 .. 200.5 (``name`` ``"omega_max"``),
        ``speed`` is outside the models' speed range (``"speed"``), the model has
        array-valued parameters, or (several tracks) a pole of K lies on the imaginary axis.
    WorkBudgetError
        The locus is estimated above the budget and not ``force``.
    """
    if isinstance(model, str):
        from .presets import load_preset
        model = load_preset(model)
    if omega_max is None:
        omega_max = default_omega_max(model)
    check_omega_max(omega_max)
    check_speed(speed, "speed")
    if model.shape != ():
        raise ParameterError("encirclement_locus needs scalar parameters")
    from .budget import check_work, locus_work
    check_work(locus_work(float(omega_max), model), force)
    kmax = int(omega_max - 0.5)
    batch = WearLoopBatch(model, float(speed), cwear)          # one system for roots and contour
    rs = find_roots(batch, float(speed), kmax=kmax)
    if rs.shape != ():                    # several tracks answer a scalar speed as one row
        rs = rs.reshaped(())
    w = winding(batch, rs, float(omega_max))
    rhp_total, rr = w.rhp_total, w.rhp_real
    ok, message = w.ok, w.message
    if np.any(rs.failed):
        ok = False
        why = "; ".join(m for v in rs.messages.values() for m in v)
        message = "; ".join([message] * bool(message) + ["roots: " + why])
    elif rhp_total != int(np.ravel(rs.rhp_total)[0]):       # two independent proofs must agree
        ok = False
        message = "; ".join([message] * bool(message) + [
            f"the contour counts {rhp_total} unstable roots, the certified roots "
            f"{int(np.ravel(rs.rhp_total)[0])}"])
    if (rhp_total - rr) % 2:
        ok = False
        message = (message + "; " if message else "") + "rhp_total and rhp_real differ by an odd number"
    kw = int(np.floor(w.omega_max))
    return Locus(model=model, speed=float(speed), omega_max=w.omega_max, contour=w.contour,
                 g=w.g, det_A=w.det_A, winding=w.winding, winding_raw=w.winding_raw,
                 rhp_total=rhp_total, rhp_upper=(rhp_total - rr) // 2, rhp_real=rr,
                 min_distance_to_origin=w.min_distance_to_origin, points=w.points,
                 indented=w.indented, converged=ok, message=message, axis_omega=w.axis_omega,
                 axis_det_A=w.axis_det_A, integer_passes=w.integer_passes,
                 integer_det_A=w.integer_det_A,
                 unstable_k=_flat_rows(rs.branch_unstable)[0, 1:kw + 1].any(-1),
                 roots=rs, sigma_right=w.sigma_right)


def _flat_rows(a):
    """A branch array with its batch axes as one (a scalar row first)."""
    return a.reshape((-1,) + a.shape[-2:])


def _control_count(g_up):
    """python-control's encirclement count of -1 by L = g - 1 on the same contour.

    The upper half of the contour is fed as frequency-response data, traversed
    clockwise (the orientation of a Nyquist D-contour), and python-control adds
    the mirror image; its count of clockwise encirclements of -1 is then the
    number of zeros of g inside (no poles of L inside the right-half contour).
    """
    try:
        import control
    except ImportError:      # pragma: no cover - control is a core dependency
        return None
    L = (g_up - 1.0)[::-1]
    omega = np.arange(1, L.size + 1, dtype=float)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sys_frd = control.frd(L, omega)
        resp = control.nyquist_response(sys_frd, omega=omega, warn_encirclements=False,
                                        warn_nyquist=False)
    return int(resp.count)
