"""The winding of the several-track determinant around the unstable region (:theory:`tracks`).

f(s) = det Z(s), Z(s) = diag(expm1(2*pi*rho_i*s)) + N(s) (rho = 1 for equal radii), has the
zeros of det(I - M(s) E(s)) and no poles right of the imaginary axis (K stable).  Its
winding around the rectangle [0, sigma_R] x [-W, W] is the number of roots with Re s > 0
and |Im s| < W (``rhp_total``): sigma_R = c*B/(2*pi) lies right of every root (B bounds
||N|| by K's partial fractions) and the top and bottom edges run where every track's
e^(2*pi*j*rho_i*y) is far from 1.

The phase is followed with proven steps: a segment [a, b] is accepted when
L*|b - a| < min(|f(a)|, |f(b)|) - e, L a bound of |f'| on it (Jacobi's formula,
|f'| <= m*||Z||^(m-1)*||Z'||, with ||N||, ||N'|| from the partial fractions) and e the
rounding bound of the computed f at the ends (:func:`_f_rounding`, the layer's model), the
inequality itself proven against rounding (:func:`stability.certificate.rounding.certainly_below`),
so f stays in the half plane of f(a) and the step's phase change is below pi/2; failing
segments are halved.  This resolves the passes of the contour within ~kappa*|K| of the origin near every
integer, and gives a count independent of the root solvers.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .certificate.rounding import NORM_GROWTH, certainly_below, rounding_bound, upper
from .errors import ConvergenceError, ParameterError
from .models import KMH
from .tracks import model_title
from .tracks_roots import TWO_PI
from .results import ResultMixin

__all__ = ["TrackLocus", "track_locus"]

MAX_POINTS = 3_000_000         # refinement stops here (a root on the contour, within rounding)
START_POINTS = 64              # initial points per unit of contour length
C_RIGHT = 8.0                  # sigma_R = C_RIGHT*B/(2*pi)


def _Z(sysm, rho, s, Om):
    e = np.expm1(TWO_PI * rho * s[:, None])
    Z = sysm.N(s, np.full(s.shape, Om))
    Z[:, np.arange(rho.size), np.arange(rho.size)] += e
    return Z


def _f(sysm, rho, s, Om):
    """det Z(s) (cancellation-free at small kappa)."""
    Z = _Z(sysm, rho, s, Om)
    if rho.size == 2:
        return Z[:, 0, 0] * Z[:, 1, 1] - Z[:, 0, 1] * Z[:, 1, 0]
    return np.linalg.det(Z)


def _f_rounding(sysm, rho, s, Om):
    """Bound of |fl(det Z(s)) - det Z(s)| at the points (the layer's rounding model).

    Z's entries carry the rounding of N (:meth:`~stability.tracks_roots.TrackSystem.rounding`)
    and of expm1(2*pi*rho_i*s) (its argument rounded: 2*pi*rho_i*|s| roundings of size
    |e^(2*pi*rho_i*s)|); the determinant (closed form for m = 2, LU otherwise) is exact for
    Z + E with ||E|| within the layer's backward error of ||Z||.  Then
    |det(Z + E') - det Z| <= m*||E'||*(||Z|| + ||E'||)^(m - 1) for the total perturbation E'.
    """
    m = rho.size
    Z = _Z(sysm, rho, s, Om)
    zn = upper(np.sqrt(np.sum(np.abs(Z) ** 2, axis=(-2, -1))), m * m + NORM_GROWTH)
    grow = np.exp(TWO_PI * rho[None, :] * s.real[:, None])
    e_exp = np.max(rounding_bound(grow, 4 + TWO_PI * rho[None, :] * np.abs(s)[:, None]), axis=1)
    e = sysm.rounding(np.full(s.shape, Om), s) + e_exp + rounding_bound(zn, m * m + NORM_GROWTH)
    with np.errstate(over="ignore", invalid="ignore"):
        return upper(m * e * (zn + e) ** (m - 1), m + 4)


def _lipschitz(sysm, rho, Om, a, b):
    """Bound of |f'| on the segments a -> b (Jacobi's formula and the partial fractions), rounded up."""
    m = rho.size
    lo_re, hi_re = np.minimum(a.real, b.real), np.maximum(a.real, b.real)
    lo_im, hi_im = np.minimum(a.imag, b.imag), np.maximum(a.imag, b.imag)
    B0, B1 = sysm.bounds(np.full(a.shape, Om), lo_re, hi_re, lo_im, hi_im)
    c = 0.5 * (a + b)
    h = 0.5 * np.abs(b - a)
    grow = np.exp(TWO_PI * rho[None, :] * hi_re[:, None])          # |e^(2 pi rho s)| on the segment
    de = TWO_PI * rho[None, :] * grow                                # |d/ds expm1| bound
    e_max = np.abs(np.expm1(TWO_PI * rho[None, :] * c[:, None])) + de * h[:, None]
    Zn = upper(np.max(e_max, axis=1) + B0)
    Zd = upper(np.max(de, axis=1) + B1)
    return upper(m * Zn ** (m - 1) * Zd, m + 2)


def _track(sysm, rho, Om, a, b, n):
    """Points of the segment a -> b, halved until every step is proven (see the module)."""
    t = np.linspace(0.0, 1.0, n)
    s = a + (b - a) * t
    f = _f(sysm, rho, s, Om)
    err = _f_rounding(sysm, rho, s, Om)
    for _ in range(80):
        L = _lipschitz(sysm, rho, Om, s[:-1], s[1:])
        fa, fb = np.abs(f[:-1]) - err[:-1], np.abs(f[1:]) - err[1:]
        bad = ~certainly_below(L * np.abs(s[1:] - s[:-1]), np.minimum(fa, fb))
        if not bad.any():
            return s, f
        if s.size > MAX_POINTS:
            raise ConvergenceError("the determinant's phase could not be followed: a root on the "
                                   f"contour near s = {s[np.argmax(bad)]:.6g}")
        idx = np.flatnonzero(bad)
        mid = 0.5 * (s[idx] + s[idx + 1])
        fm = _f(sysm, rho, mid, Om)
        s = np.insert(s, idx + 1, mid)
        f = np.insert(f, idx + 1, fm)
        err = np.insert(err, idx + 1, _f_rounding(sysm, rho, mid, Om))
    raise ConvergenceError("the determinant's phase could not be followed (refinement limit)")


@dataclass
class TrackLocus(ResultMixin):
    """Result of :func:`track_locus`.

    Attributes
    ----------
    model : TracksModel
    speed : float
        Speed [km/h].
    omega_max : float
        Half-height W of the contour [1/rad] (spots of track 1).
    sigma_right : float
        Right edge of the contour [1/rad].
    s : np.ndarray complex
        Contour points (counter-clockwise from 0 - jW).
    f : np.ndarray complex
        det Z on the contour.
    winding : int
        Zeros inside = roots with Re s > 0 and |Im s| < W (``rhp_total``).
    """

    model: object
    speed: float
    omega_max: float
    sigma_right: float
    s: np.ndarray
    f: np.ndarray
    winding: int

    def to_dict(self) -> dict:
        """The count as JSON (speed [km/h], contour in s [1/rad]).

        Returns
        -------
        dict
        """
        return {"model": self.model.kind, "tracks": self.model.m, "speed_kmh": self.speed,
                "omega_max": self.omega_max, "sigma_right": self.sigma_right, "winding": self.winding,
                "contour_points": int(self.s.size)}

    def plot(self, ax=None):
        """The locus of det Z along the contour, radially compressed so every pass near 0 shows.

        w = f/|f| * (1 + log10(|f|/min|f|)) keeps the winding around the origin.

        Parameters
        ----------
        ax : matplotlib Axes, optional
            Where to draw.

        Returns
        -------
        matplotlib Axes
        """
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots(figsize=(7, 6.5), constrained_layout=True)
        a = np.abs(self.f)
        w = self.f / a * (1 + np.log10(a / a.min()))
        ax.plot(w.real, w.imag, lw=0.5, color="tab:blue", label="det Z along the contour (compressed)")
        ax.plot([0], [0], "k+", ms=12, label="origin")
        ax.set_aspect("equal")
        ax.set_xlabel(r"Re $[\det Z/|\det Z|\,(1+\log_{10}(|\det Z|/\min|\det Z|))]$ [-]")
        ax.set_ylabel("Im of the same [-]")
        ax.set_title(f"{model_title(self.model)}, {self.speed:g} km/h: winding {self.winding}"
                     f" = roots with Re s > 0, |Im s| < {self.omega_max:g}", fontsize=10)
        ax.grid(alpha=0.3)
        ax.legend(loc="upper right", fontsize=8)
        return ax


def track_locus(model, speed: float, omega_max: float = 15.5, force: bool = False) -> TrackLocus:
    """The winding number of det Z(s) around [0, sigma_R] x [-W, W] at one speed.

    Parameters
    ----------
    model : TracksModel
        Any radii, point contacts or patches (track i's window phi_i*rho_i).
    speed : float
        Speed [km/h].
    omega_max : float
        Half-height W [1/rad] (a half-integer; moved by up to 0.3 to where every track's
        phase is far from 2*pi*Z).
    force : bool
        Go on even when the work is estimated above the budget (:mod:`stability.budget`).

    Returns
    -------
    TrackLocus

    Raises
    ------
    ParameterError
        A speed outside the models' range (``name`` ``"speed"``), ``omega_max`` not a
        half-integer 1.5 .. 200.5 (``"omega_max"``), or a pole of K on the imaginary axis in
        the region.
    WorkBudgetError
        The locus is estimated above the budget and not ``force``.
    ConvergenceError
        A root on the contour within rounding.
    """
    from .budget import check_work, track_locus_work
    from .locus import check_omega_max
    from .parameters import check_speed
    from .tracks_unequal import _cuts, _system, no_roots_right_of
    check_speed(speed, "speed")
    check_work(track_locus_work(model, check_omega_max(omega_max)), force)
    sysm = _system(model)                     # patch windows phi_i*rho_i in track 1's time
    rho = model.rho
    Om = float(speed * KMH / sysm.r)
    W = float(_cuts(rho, int(np.floor(omega_max)))[-1])
    B0, _ = sysm.bounds(Om, 0.0, 1e-3, -W, W)
    if not np.isfinite(B0):
        raise ParameterError("the locus needs a K without poles on the imaginary axis in |Im s| < W")
    sR = float(C_RIGHT * B0 / TWO_PI)
    while sysm.has_patch and not no_roots_right_of(model, sysm, Om, 0.0, sR, -W, W):
        sR *= 2.0                             # the patches' filters grow to the right
        if sR > 1.0:
            raise ParameterError("patch_length: the patches' filters leave no bound on the roots' Re s")
    corners = [0.0 - 1j * W, sR - 1j * W, sR + 1j * W, 0.0 + 1j * W, 0.0 - 1j * W]
    pts, vals = [], []
    for a, b in zip(corners[:-1], corners[1:]):
        n = max(int(abs(b - a) * START_POINTS), 16)
        s, f = _track(sysm, rho, Om, a, b, n)
        pts.append(s[:-1])
        vals.append(f[:-1])
    s = np.concatenate(pts + [np.array(corners[-1:])])
    f = np.concatenate(vals + [vals[0][:1]])
    winding = int(np.rint(np.sum(np.angle(f[1:] / f[:-1])) / TWO_PI))
    return TrackLocus(model=model, speed=float(speed), omega_max=W, sigma_right=sR, s=s, f=f, winding=winding)
