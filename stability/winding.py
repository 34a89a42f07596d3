"""The winding of the characteristic function around the right half of the root region.

The encirclement locus (:func:`stability.locus.encirclement_locus`) counts the roots with
Re s > 0 and |Im s| < W by the argument principle on a closed contour: the imaginary axis
from -j*W to j*W, the edges Im s = +-W and a right edge beyond every root.  The function
whose winding is counted and the way its phase is followed depend on the structure of the
wear loop: :func:`winding` counts with the one suited to the system (the fast scalar
counter for m = 1, the matrix counter for several tracks), and both return one
:class:`Winding`:

* one track (:func:`scalar_winding`): det A = -det M * g with the return difference
  g = 1 - e^(-2*pi*s)*mu(s) (:theory:`wear-loop`), followed by the certificate layer's
  adaptive counter (:func:`stability.wearloop.contour.rhp_count`: phase steps below pi/4 with
  rounding bounds of g), the contour moved around certified roots within rounding of the
  axis and indented around a structural s = 0 (:func:`stability.wearloop.axis.axis_setup`);
* several tracks (:func:`matrix_winding`): det A = det(diag(e^(2*pi*rho_i*s)) - M(s)) =
  det Z(s), Z = diag(expm1(2*pi*rho_i*s)) + N(s) (:theory:`tracks`; rho = 1 for equal
  radii), which has no poles right of the imaginary axis.  The phase is followed with
  proven steps: a segment [a, b] is accepted when L*|b - a| < min(|f(a)|, |f(b)|) - e
  (e the rounding bound of the computed f at the ends, the inequality itself proven against
  rounding by :func:`stability.certificate.rounding.certainly_below`), L a bound of |f'| on it
  (Jacobi's formula, |f'| <= m*||Z||^(m-1)*||Z'||, with ||N||, ||N'|| from K's partial
  fractions), so f stays in the half plane of f(a) and the step's phase change is below pi/2;
  failing segments are halved.  The right edge sigma_R = c*B/(2*pi) lies right of every
  root (B bounds ||N||), and W is moved (unequal radii) to where every track's
  e^(2*pi*j*rho_i*W) is far from 1.  A pole of K on the imaginary axis (an undamped mode)
  is passed on a half circle right of it (:func:`_axis_bumps`) that leaves out no zero.

Both normalise the same way for the plots: g(s) = det(I - E(s)*M(s)), E = diag(e^(-2*pi*rho_i*s))
(for one track the return difference itself), which has the zeros of det A and the same
winding (det A/g is an exponential without zeros).  Because the system is real,
g(conj s) = conj g(s): the winding is twice the change of arg g along the upper half of
the contour, from the right edge on the real axis up, left along Im s = W and down the
imaginary axis to s = 0.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .characteristic import TrackSystem
from .certificate.rounding import NORM_GROWTH, certainly_below, rounding_bound, upper
from .errors import ConvergenceError, ParameterError
from .models import KMH
from .polynomials import polyval
from .wearloop.axis import axis_setup
from .wearloop.contour import contour_features, count_positive_real_roots, rhp_count
from .units import TWO_PI  # noqa: F401 (re-exported)

__all__ = ["Winding", "winding", "scalar_winding", "matrix_winding", "THESIS_VIEW_POINTS", "AXIS_TOL",
           "CONTOUR_DPS", "MAX_POINTS", "START_POINTS", "C_RIGHT"]

THESIS_VIEW_POINTS = 8001    # uniform samples of the thesis view (about 400 per unit of omega)
AXIS_TOL = 1e-300            # a contour point is on the left edge when its Re s equals sigma_left
CONTOUR_DPS = 40             # mpmath digits for the contour set-up when the roots used float
MAX_POINTS = 3_000_000       # matrix counter: refinement stops here (a root on the contour)
START_POINTS = 64            # matrix counter: initial points per unit of contour length
C_RIGHT = 8.0                # matrix counter: sigma_R = C_RIGHT*B/(2*pi)
AXIS_POLE_RTOL = 1e-9        # matrix counter: a pole of K with |Re p| <= this * |p| is on the axis
BUMP_CHORDS = 8              # matrix counter: chords of the half circle around such a pole


@dataclass
class Winding:
    """The winding count on the closed contour and the views the locus draws.

    Attributes
    ----------
    omega_max : float
        Half-height W of the contour [1/rad] (spots of track 1).
    sigma_right : float
        Right edge of the contour [1/rad].
    contour : np.ndarray complex
        The closed contour, counter-clockwise (upper half, then its mirror image) [1/rad].
    g : np.ndarray complex
        The normalised characteristic function det(I - E(s) M(s)) on the contour [-].
    det_A : np.ndarray complex
        The characteristic determinant det A on the contour (units of ``model.det_A_unit()``).
    winding : int
        Counter-clockwise winding of det A about the origin = zeros inside.
    winding_raw : float
        The accumulated phase / 2*pi before rounding [turns].
    rhp_total : int
        Zeros with Re s > 0 inside: the winding plus certified roots within rounding of
        the axis that the contour went around.
    rhp_real : int
        Real zeros s > 0.
    min_distance_to_origin : float
        Smallest |g| on the contour (outside a deliberate indentation around s = 0).
    points : int
        Evaluations used.
    indented : bool
        The contour was indented around a structural root s = 0.
    ok : bool
        The count is proven.
    message : str
        What went wrong or was noted ("" if nothing).
    axis_omega : np.ndarray
        Imaginary-axis samples omega = Im s [1/rad], both signs, sorted.
    axis_det_A : np.ndarray complex
        det A(j*omega) there.
    integer_passes : np.ndarray complex
        g(j*k) [-], k = 1..floor(W).
    integer_det_A : np.ndarray complex
        det A(j*k).
    """

    omega_max: float
    sigma_right: float
    contour: np.ndarray
    g: np.ndarray
    det_A: np.ndarray
    winding: int
    winding_raw: float
    rhp_total: int
    rhp_real: int
    min_distance_to_origin: float
    points: int
    indented: bool
    ok: bool
    message: str
    axis_omega: np.ndarray
    axis_det_A: np.ndarray
    integer_passes: np.ndarray
    integer_det_A: np.ndarray


def _closed(s_up, f_up):
    """The closed counter-clockwise contour from its upper half (real system: the mirror image)."""
    return (np.concatenate([s_up, np.conj(s_up[::-1])[1:]]),
            np.concatenate([f_up, np.conj(f_up[::-1])[1:]]))


# ----------------------------------------------------------------- one track
def winding(sysm, rs, omega_max: float) -> Winding:
    """The winding of the wear loop's characteristic function on the right-half contour.

    One track (a :class:`~stability.characteristic.WearLoopBatch`) is counted by
    :func:`scalar_winding`, several tracks (a
    :class:`~stability.characteristic.TrackSystem`) by :func:`matrix_winding`.

    Parameters
    ----------
    sysm : WearLoopBatch
        The system at one speed.
    rs : RootSet
        Its certified roots at that speed.
    omega_max : float
        Half-height of the contour [1/rad], a half-integer.

    Returns
    -------
    Winding
    """
    if isinstance(sysm, TrackSystem):
        return matrix_winding(sysm, rs, omega_max)
    return scalar_winding(sysm, rs, omega_max)


def scalar_winding(sysm, rs, omega_max: float) -> Winding:
    """The winding of g = 1 - e^(-2*pi*s)*mu(s) on the right-half contour (one track).

    Parameters
    ----------
    sysm : WearLoopBatch
        The one-track system at one speed.
    rs : RootSet
        Its certified roots up to k = floor(omega_max) (they place the contour's seeds
        and move it around roots within rounding of the axis).
    omega_max : float
        Half-height [1/rad], a half-integer.

    Returns
    -------
    Winding
    """
    kmax = int(omega_max - 0.5)
    sR = np.atleast_1d(rs.sigma_max).astype(float)
    ax = axis_setup(sysm, np.atleast_2d(rs.chain), np.atleast_2d(rs.chain_certified),
                    np.atleast_2d(rs.mechanical), np.atleast_2d(rs.mechanical_certified),
                    np.atleast_1d(rs.sigma_bound), rs.dps if rs.method == "mpmath" else CONTOUR_DPS)
    eps = ax.eps if (sysm.structural_zero and ax.eps[0] > 0) else None
    res = rhp_count(sysm, ax, np.atleast_2d(rs.chain), contour_features(sysm, np.atleast_2d(rs.mechanical)),
                    sR, omega_max, keep_points=True)
    rr = int(count_positive_real_roots(sysm, max(float(ax.eps[0]), float(ax.sigma_left[0])), sR)[0])
    real_proven = rr >= 0                       # -1: the real axis could not be covered by proven discs
    rr = rr + int(ax.near_real[0]) if real_proven else -1
    s_up, g_up = res.path[0]
    contour, g = _closed(s_up, g_up)
    det = -polyval(sysm.D[0], contour) * g
    on_axis = np.abs(s_up.real - ax.sigma_left[0]) < AXIS_TOL
    w_up = s_up.imag[on_axis]
    wa = np.concatenate([-w_up[::-1], w_up])
    ga = np.concatenate([np.conj(g_up[on_axis][::-1]), g_up[on_axis]])
    # the thesis view also gets a dense uniform grid (the adaptive one is sparse between passes)
    wu = np.linspace(-omega_max, omega_max, THESIS_VIEW_POINTS)
    gu = sysm.return_difference(1j * wu, np.zeros(wu.size, int))
    wa = np.concatenate([wa, wu])
    ga = np.concatenate([ga, gu])
    order = np.argsort(wa)
    wa = wa[order]
    da = -polyval(sysm.D[0], 1j * wa) * ga[order]
    kk = np.arange(1, kmax + 1).astype(float)
    passes = sysm.return_difference(1j * kk, np.zeros(kk.size, int))
    det_int = -polyval(sysm.D[0], 1j * kk) * passes
    # closest approach of g to the origin, the deliberate indentation around s = 0 aside
    away = np.abs(s_up) > 2 * (eps[0] if eps is not None else 0.0)
    winding = int(res.count[0])
    return Winding(omega_max=float(omega_max), sigma_right=float(sR[0]), contour=contour, g=g,
                   det_A=det, winding=winding, winding_raw=float(res.winding_raw[0]),
                   rhp_total=winding + int(ax.near_total[0]), rhp_real=rr,
                   min_distance_to_origin=float(np.min(np.abs(g_up[away]))), points=int(res.points[0]),
                   indented=eps is not None,
                   ok=bool(res.ok[0]) and not ax.unresolvable[0] and real_proven,
                   message="; ".join(m for m in (res.message[0], ax.notes.get(0, ""),
                                                 "" if real_proven else "the real roots in (0, sigma_right] "
                                                 "could not be isolated by proven discs") if m),
                   axis_omega=wa, axis_det_A=da, integer_passes=passes, integer_det_A=det_int)


# ----------------------------------------------------------------- several tracks
def _Z(sysm, rho, s, Om):
    e = np.expm1(TWO_PI * rho * s[:, None])
    Z = sysm.N(s, np.full(s.shape, Om))
    Z[:, np.arange(rho.size), np.arange(rho.size)] += e
    return Z


def _det_Z(sysm, rho, s, Om):
    """det Z(s) (cancellation-free at small kappa for two tracks)."""
    s = np.atleast_1d(np.asarray(s, complex))
    Z = _Z(sysm, rho, s, Om)
    if rho.size == 2:
        return Z[:, 0, 0] * Z[:, 1, 1] - Z[:, 0, 1] * Z[:, 1, 0]
    return np.linalg.det(Z)


def _normalised(rho, s, f):
    """g = det(I - E M) = e^(-2*pi*sum(rho)*s) det Z."""
    return f * np.exp(-TWO_PI * float(np.sum(rho)) * s)


def _lipschitz(sysm, rho, Om, a, b):
    """Bound of |f'| on the segments a -> b (Jacobi's formula and the partial fractions)."""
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


def _f_rounding(sysm, rho, s, Om):
    """Bound of |fl(det Z(s)) - det Z(s)| at the points (the layer's rounding model).

    Z's entries carry the rounding of N (:meth:`~stability.characteristic.TrackSystem.rounding`)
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


def _follow(sysm, rho, Om, a, b, n):
    """Points of the segment a -> b, halved until every step is proven (see the module)."""
    t = np.linspace(0.0, 1.0, n)
    s = a + (b - a) * t
    f = _det_Z(sysm, rho, s, Om)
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
        s = np.insert(s, idx + 1, mid)
        f = np.insert(f, idx + 1, _det_Z(sysm, rho, mid, Om))
        err = np.insert(err, idx + 1, _f_rounding(sysm, rho, mid, Om))
    raise ConvergenceError("the determinant's phase could not be followed (refinement limit)")


def _axis_bumps(sysm, rs, Om: float, W: float) -> list:
    """(Im p/Omega, radius) of each pole of K on the imaginary axis with 0 < Im < W [1/rad].

    A pole on the axis (an undamped mode; |Re p| below :data:`AXIS_POLE_RTOL` of |p|) is passed
    on a half circle right of it, of a quarter of its distance to every listed root (the
    certified, complete roots of the row), to the other poles and to the real axis and the
    top edge: no zero lies in the half disc left out, so the count is the right half plane's.
    """
    p = np.asarray(sysm.physical_poles(), complex) / Om
    on = (np.abs(p.real) <= AXIS_POLE_RTOL * np.abs(p)) & (p.imag > 0) & (p.imag < W)
    if not on.any():
        return []
    roots = np.concatenate([np.ravel(rs.branch_roots), np.ravel(rs.mechanical)])
    roots = roots[np.isfinite(roots)]
    out = []
    for y in np.sort(p[on].imag)[::-1]:                  # top down, the contour's direction
        others = np.concatenate([roots, p[np.abs(p - 1j * y) > 0]])
        gap = min(float(np.min(np.abs(others - 1j * y), initial=np.inf)), y, W - y)
        out.append((float(y), 0.25 * gap))
    return out


def _indented_axis(W: float, bumps: list) -> list:
    """The points of the axis from j*W down to 0, passing each pole on a half circle right of it."""
    pts = [1j * W]
    for y, r in bumps:
        theta = np.linspace(0.5 * np.pi, -0.5 * np.pi, BUMP_CHORDS + 1)
        pts += list(1j * y + r * np.exp(1j * theta))
    return pts + [0j]


def matrix_winding(sysm, rs, omega_max: float) -> Winding:
    """The winding of det Z on [0, sigma_R] x [-W, W] with proven phase steps (several tracks).

    Parameters
    ----------
    sysm : TrackSystem
        The several-track system (its model gives the radii and patches).
    rs : RootSet
        Its certified roots at the speed (the row's speed; the count of real roots).
    omega_max : float
        Half-height [1/rad], a half-integer (moved by up to 0.3 with unequal radii to
        where every track's phase is far from 2*pi*Z).

    Returns
    -------
    Winding
        ``ok`` False (with ``message``) where a root lies on the contour within rounding.

    Raises
    ------
    ParameterError
        A pole of K right of Re s = 1e-3 (an unstable K), or patches that leave no bound on
        the roots' Re s.
    """
    from .tracks_unequal import cut_lines, no_roots_right_of, patched_system
    model = sysm.model
    speed = float(np.ravel(rs.speeds)[0])
    win = patched_system(model)              # patch windows phi_i*rho_i in track 1's time
    rho = np.asarray(model.rho, float)
    Om = float(speed * KMH / win.r)
    W = float(cut_lines(rho, int(np.floor(omega_max)))[-1])
    bumps = _axis_bumps(win, rs, Om, W)
    B0, _ = win.bounds(Om, 0.0, 1e-3, -W, W)
    if not np.isfinite(B0):
        # a pole of K on the axis: a zero right of sigma0 has e^(2*pi*rho_min*Re s) - 1 <=
        # ||N(s)||, bounded on [sigma0, 10] x [-W, W], which no pole touches (K is stable)
        sig0 = 1e-3
        B0, _ = win.bounds(Om, sig0, 10.0, -W, W)
        if not np.isfinite(B0):
            raise ParameterError("the locus needs a K whose poles lie left of Re s = 1e-3 in "
                                 "|Im s| < W")
        B0 = max(float(B0), TWO_PI * sig0 / C_RIGHT)
    sR = float(C_RIGHT * B0 / (TWO_PI * min(1.0, float(np.min(rho)))))
    while win.has_patch and not no_roots_right_of(model, win, Om, 0.0, sR, -W, W):
        sR *= 2.0                             # the patches' filters grow to the right
        if sR > 1.0:
            raise ParameterError("patch_length: the patches' filters leave no bound on the roots' Re s")
    corners = [sR + 0j, sR + 1j * W] + _indented_axis(W, bumps)   # the upper half, counter-clockwise
    pts, vals = [], []
    ok, message = True, ""
    for a, b in zip(corners[:-1], corners[1:]):
        n = max(int(abs(b - a) * START_POINTS), 16)
        try:
            s, f = _follow(win, rho, Om, a, b, n)
        except ConvergenceError as exc:
            ok, message = False, str(exc)
            s = a + (b - a) * np.linspace(0.0, 1.0, n)
            f = _det_Z(win, rho, s, Om)
        pts.append(s[:-1])
        vals.append(f[:-1])
    s_up = np.concatenate(pts + [np.array(corners[-1:])])
    f_up = np.concatenate(vals + [_det_Z(win, rho, corners[-1:], Om)])
    raw = 2.0 * float(np.sum(np.angle(f_up[1:] / f_up[:-1]))) / TWO_PI
    winding = int(np.rint(raw))
    contour, det = _closed(s_up, f_up)
    g = _normalised(rho, contour, det)
    # the thesis view: det A(j*omega) on a uniform grid, and the passes at the integers
    wa = np.linspace(-W, W, THESIS_VIEW_POINTS)
    da = _det_Z(win, rho, 1j * wa, Om)
    kk = np.arange(1, int(np.floor(W)) + 1).astype(float)
    det_int = _det_Z(win, rho, 1j * kk, Om)
    return Winding(omega_max=W, sigma_right=sR, contour=contour, g=g, det_A=det, winding=winding,
                   winding_raw=raw, rhp_total=winding, rhp_real=int(np.ravel(rs.rhp_real)[0]),
                   min_distance_to_origin=float(np.min(np.abs(g))), points=int(s_up.size),
                   indented=bool(bumps), ok=ok, message=message, axis_omega=wa, axis_det_A=da,
                   integer_passes=_normalised(rho, 1j * kk, det_int), integer_det_A=det_int)
