"""Two-parameter stability charts: the unstable regions in the (parameter, speed) plane, any model.

:func:`stability_chart` maps ``slices`` values of one parameter: every slice's bands come
from :func:`stability.sweep.stability_map` (the one band rule, :func:`stability.sweep.set_bands`:
exact edges in speed, branch and mode for several tracks), so the chart and the map cannot
disagree.  What joins the slices depends on the structure of the wear loop:

* one track (the chain root s_k(p, V) is one scalar function): the boundary curves
  Re s_k(p, V) = 0 are traced by pseudo-arclength continuation (the curves, not a
  thresholded grid), seeded from the slices' exact band edges and from a (parameter,
  speed) grid of exact roots wherever a sign change lies away from every traced curve.
  Each continuation step evaluates the root and both directional derivatives
  (implicit-function theorem, :func:`stability.sensitivity.root_sensitivity`) from one
  system.  The regions are exact in both directions.
* several tracks (m branches per strip, :theory:`tracks`): the slices alone; the regions
  are exact in speed and sampled in the parameter (``slices`` values), each band drawn at
  its value and coloured by its mode (aligned, staggered, diagonal, one track alone).
"""
from __future__ import annotations

from dataclasses import dataclass, field
import math
from typing import TYPE_CHECKING

import numpy as np
from scipy.optimize import brentq

from .characteristic import WearLoopBatch
from .errors import ConvergenceError, ParameterError
from .parameters import check_variable
from .progress import Progress
from .roots import chain_root
from .sensitivity import root_sensitivity
from .sweep import check_sweep_arguments, stability_map
from .results import ResultMixin

if TYPE_CHECKING:
    from matplotlib.axes import Axes

__all__ = ["BoundaryCurve", "StabilityChart", "stability_chart"]

GRID_P, GRID_V = 61, 241     # seeding grid of the chart (parameter x speed)

# Continuation in the unit box (both axes normalised to [0, 1]):
STEP_START = 0.01            # first arclength step: 1 % of the box
STEP_MAX = 0.03              # longest step: 3 % of the box, so the polyline stays smooth
CORRECTOR_TOL = 1e-10        # Newton corrector converged when |dz| < this (box units)
CORRECTOR_ITERATIONS = 8     # corrector Newton steps before the step is halved
ROOT_NOISE = 1e-14           # |Re s_k| below this * k is rounding of the root (|s_k| ~ k): on the
                             # curve (small wear coefficients, e.g. Sueoka's kappa_s: tiny Re s)
CLOSE_TOL = 1e-3             # a chord passing this near the start closes the curve
SEED_NEAR_TOL = 3e-3         # an edge seed this near a traced curve lies on it already
GRID_NEAR_TOL = 1e-2         # a grid sign change this near a traced curve is explained by it


@dataclass
class BoundaryCurve:
    """A traced curve Re s_k(p, V) = 0: points [[p, V], ...] and whether it closes.

    Attributes
    ----------
    k : int
        Spot number of the wear-chain root (Im s_k near k) [-].
    points : np.ndarray, shape (n, 2)
        Points on the curve: parameter [unit of the parameter], speed [km/h].
    closed : bool
        True when the curve closes on itself inside the chart box.
    """

    k: int
    points: np.ndarray
    closed: bool

    def closes_at(self, lo: float, hi: float) -> dict:
        """Where the unstable region behind this curve ends inside the parameter range.

        The region closes toward high (low) parameter values where the curve's largest
        (smallest) parameter is reached at an interior point of the curve and inside the
        range (a tip), not where the curve leaves the chart.

        Parameters
        ----------
        lo, hi : float
            The chart's parameter range [unit of the parameter].

        Returns
        -------
        dict
            ``"high"`` and ``"low"``: (parameter, speed [km/h]) of the tip, or None where
            the region reaches the range's end or leaves the chart there.
        """
        p = self.points
        out = {}
        tol = 1e-9 * max(1.0, abs(hi - lo))
        for side, j in (("high", int(np.argmax(p[:, 0]))), ("low", int(np.argmin(p[:, 0])))):
            at_end = not self.closed and j in (0, len(p) - 1)
            at_range = abs(p[j, 0] - (hi if side == "high" else lo)) <= tol
            out[side] = None if at_end or at_range else (float(p[j, 0]), float(p[j, 1]))
        return out


@dataclass
class StabilityChart(ResultMixin):
    """Result of :func:`stability_chart`.

    Attributes
    ----------
    model : model
        The reference model (one track or several).
    parameter : str
        The parameter that was varied (a thesis symbol, ``rib_split``, ``dr``, ``mode_f_3``, ...).
    range : tuple of float
        (lo, hi) of the parameter [unit of the parameter; deg for alpha, gamma].
    velocities : tuple of float
        (vmin, vmax) [km/h].
    curves : list of BoundaryCurve
        The traced boundaries Re s_k = 0 (one track; empty for several tracks, whose
        regions are the slices' bands).
    slices : np.ndarray
        Parameter values where the exact bands were computed [unit of the parameter].
    slice_bands : list of list of Band
        Per slice, the exact unstable bands of :func:`~stability.sweep.stability_map`
        (speeds in km/h, branch and mode).
    shading : dict
        k -> (P, V, Re s) grids [unit, km/h, 1/rad], for the fill of the plot only.
    unresolved : list of tuple
        (k, parameter, speed [km/h]) where the wear-chain root could not be followed
        (Newton did not converge, e.g. at an undamped resonance, kb = 0, where the chain
        root meets the mechanical pole): a curve ends there or a seed was left out.
        Empty when every curve was traced to its end.
    failed_slices : list of float
        Parameter values whose map failed a check (its ``failures`` say why).
    """

    model: object
    parameter: str
    range: tuple
    velocities: tuple
    curves: list
    slices: np.ndarray          # parameter values where the exact bands were seeded
    slice_bands: list           # per slice: list of Band
    shading: dict = field(default_factory=dict)   # k -> (P, V, Re s) grid for the fill only
    unresolved: list = field(default_factory=list)
    failed_slices: list = field(default_factory=list)

    @property
    def complete(self) -> bool:
        """True when every boundary was followed to its end and every slice's map passed its checks."""
        return not self.unresolved and not self.failed_slices

    def to_dict(self) -> dict:
        """The chart as plain JSON data (range in the parameter's unit, speeds in km/h), any model.

        Per-track quantities are lists (track 1 first; a number for one track,
        :func:`stability.sweep.per_track`); ``slices`` holds every slice's bands
        (:meth:`stability.bands.Band.as_dict`: branch and mode included).
        """
        from .calibration import calibration_json
        from .sweep import per_track
        return {"model": self.model.kind, "tracks": int(self.model.m),
                "cwear": per_track(self.model.cwear), "kappa": per_track(self.model.kappa),
                "parameter": self.parameter,
                "range": [float(self.range[0]), float(self.range[1])],
                "velocities_kmh": [float(self.velocities[0]), float(self.velocities[1])],
                "curves": [self._curve_json(c) for c in self.curves],
                "slices": [{"value": float(x), "bands": [b.as_dict() for b in bands]}
                           for x, bands in zip(self.slices, self.slice_bands)],
                "failed_slices": [float(x) for x in self.failed_slices],
                "calibration": calibration_json(self.model),
                "complete": self.complete,
                "unresolved": [{"k": int(k), "parameter": float(p), "speed_kmh": float(v)}
                               for k, p, v in self.unresolved]}

    def _curve_json(self, c: BoundaryCurve) -> dict:
        tips = c.closes_at(*self.range)
        return {"k": c.k, "points": c.points.tolist(), "closed_loop": bool(c.closed),
                "closed": bool(c.closed or tips["high"] is not None or tips["low"] is not None),
                "closes_at_high": None if tips["high"] is None else
                {"value": tips["high"][0], "speed_kmh": tips["high"][1]},
                "closes_at_low": None if tips["low"] is None else
                {"value": tips["low"][0], "speed_kmh": tips["low"][1]}}

    def closing_lines(self) -> list:
        """One line per region saying where it closes in the parameter, and a summary line.

        Returns
        -------
        list of str
            e.g. "k = 5: closes at kb = 307.8 Ns/m (V = 104.9 km/h)" and "all bands close at
            kb = 307.8 Ns/m" (the largest closing value, when every region closes toward
            high values).
        """
        from .parameters import unit_of
        name = self.parameter
        unit = unit_of(name)
        unit = "" if unit in ("", "-") else " " + unit
        lines, highs = [], []
        for c in self.curves:
            tips = c.closes_at(*self.range)
            parts = [f"closes at {name} = {t[0]:.4g}{unit} (V = {t[1]:.4g} km/h)"
                     for side, t in tips.items() if t is not None]
            if tips["high"] is not None:
                highs.append(tips["high"][0])
            lines.append(f"k = {c.k}: " + ("; ".join(parts) if parts else
                                           "does not close inside the chart (reaches its edge)"))
        if self.curves and len(highs) == len(self.curves):
            lines.append(f"all bands close at {name} = {max(highs):.4g}{unit}")
        elif highs:
            lines.append(f"{len(highs)} of {len(self.curves)} regions close inside the chart, "
                         f"the last at {name} = {max(highs):.4g}{unit}")
        if not self.curves:
            n = sum(len(b) for b in self.slice_bands)
            lines.append(f"{n} band(s) at {len(self.slices)} values of {name} (exact in speed, sampled in "
                         f"{name})")
        return lines

    def bands_csv(self) -> str:
        """The exact bands of every slice as CSV (speeds [km/h], growth [-]), any model.

        Returns
        -------
        str
            Columns parameter, value, k, branch, v_from_kmh, v_to_kmh, open_from,
            open_to, peak_growth_per_rev, v_peak_kmh, branch_index, mode.
        """
        rows = ["parameter,value,k,branch,v_from_kmh,v_to_kmh,open_from,open_to,"
                "peak_growth_per_rev,v_peak_kmh,branch_index,mode"]
        for value, bands in zip(self.slices, self.slice_bands):
            for b in bands:
                rows.append(f"{self.parameter},{float(value)!r},{b.k},{b.branch},{b.v_from!r},"
                            f"{b.v_to!r},{int(b.open_from)},{int(b.open_to)},"
                            f"{b.max_growth_per_rev!r},{b.v_max_growth!r},{b.branch_index},"
                            f"\"{b.mode['label']}\"")
        return "\n".join(rows) + "\n"

    def __repr__(self) -> str:
        ks = sorted({c.k for c in self.curves})
        return (f"StabilityChart({self.model.kind} '{getattr(self.model, 'name', '')}', "
                f"{self.parameter} {self.range[0]:g}..{self.range[1]:g}, "
                f"{self.velocities[0]:g}..{self.velocities[1]:g} km/h, {len(self.curves)} "
                f"boundary curve(s) for k = {ks}, {len(self.slices)} slices)")

    def plot(self, ax: Axes | None = None) -> Axes:
        """Speed against the parameter; unstable regions shaded, exact boundaries drawn.

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Where to draw; a new figure when None (see :func:`stability.plotting.plot_chart`).

        Returns
        -------
        matplotlib.axes.Axes
        """
        from .plotting import plot_chart
        return plot_chart(self, ax=ax)


class _Surface:
    """F(x, y) = Re s_k at normalised (x, y) in the chart box, with its IFT gradient."""

    def __init__(self, model, name, k, prange, vrange):
        self.model, self.name, self.k = model, name, k
        self.p0, self.dp = prange[0], prange[1] - prange[0]
        self.v0, self.dv = vrange[0], vrange[1] - vrange[0]

    def point(self, z: np.ndarray) -> tuple[float, float]:
        """Chart point (parameter [its unit], speed [km/h]) of box coordinates z.

        Parameters
        ----------
        z : np.ndarray, shape (2,)
            Box coordinates (parameter, speed), each normalised to [0, 1] [-].

        Returns
        -------
        tuple of float
            (parameter [its unit], speed [km/h]).
        """
        return self.p0 + z[0] * self.dp, self.v0 + z[1] * self.dv

    def value_grad(self, z: np.ndarray) -> tuple[float, np.ndarray]:
        """Re s_k at box coordinates z and its gradient in box units (implicit-function theorem).

        Parameters
        ----------
        z : np.ndarray, shape (2,)
            Box coordinates (parameter, speed), each normalised to [0, 1] [-].

        Returns
        -------
        value : float
            Re s_k [1/rad].
        grad : np.ndarray, shape (2,)
            d Re s_k / dz [1/rad per box unit].
        """
        p, v = self.point(z)
        m = self.model.replace_unchecked(**{self.name: p})      # inside the validated range [lo, hi]
        s, sv, sp = root_sensitivity(m, v, self.k, self.name)   # one system for all three values
        return s.real, np.array([sp.real * self.dp, sv.real * self.dv])

    def value(self, z: np.ndarray) -> float:
        """Re s_k at box coordinates z.

        Parameters
        ----------
        z : np.ndarray, shape (2,)
            Box coordinates (parameter, speed), each normalised to [0, 1] [-].

        Returns
        -------
        float
            Re s_k [1/rad].
        """
        p, v = self.point(z)
        return float(chain_root(self.model.replace_unchecked(**{self.name: p}), v, self.k).real)


def _trace(surf, z0, direction, start, max_steps=3000, unresolved=None):
    """Pseudo-arclength continuation from z0 inside the unit box; returns (points, closed).

    Where the chain root cannot be followed (ConvergenceError) the step is halved; a
    curve that cannot go on ends there and the point goes to ``unresolved``.
    """
    pts = [z0]
    z = z0.copy()
    _, g = surf.value_grad(z)
    t = np.array([-g[1], g[0]])
    t = direction * t / np.linalg.norm(t)
    h = STEP_START
    at_edge = False
    for _ in range(max_steps):
        # predictor, shortened so that it ends on the box edge at the latest
        with np.errstate(divide="ignore", invalid="ignore"):
            lim = np.where(t > 0, (1 - z) / t, np.where(t < 0, -z / t, np.inf))
        h_box = float(np.min(lim))
        step = min(h, h_box)
        if step < 1e-9:
            return np.array(pts), False          # on the edge, heading out
        at_edge = h_box <= h
        zp = z + step * t
        zc = zp.copy()
        ok = False
        for _ in range(CORRECTOR_ITERATIONS):
            try:
                F, g = surf.value_grad(zc)
            except ConvergenceError:
                break
            J = np.array([g, t])
            rhs = np.array([-F, -t @ (zc - zp)])
            try:
                dz = np.linalg.solve(J, rhs)
            except np.linalg.LinAlgError:
                break
            zc = zc + dz
            if np.any(zc < -1e-9) or np.any(zc > 1 + 1e-9):
                break
            if np.linalg.norm(dz) < CORRECTOR_TOL or abs(F) <= ROOT_NOISE * surf.k:
                ok = True
                break
        if not ok or np.linalg.norm(zc - z) > 2 * step:
            if at_edge and step < 1e-6:
                return np.array(pts), False
            h = step * 0.5
            if h < 1e-9:
                if unresolved is not None:
                    unresolved.append((surf.k, *surf.point(z)))
                break
            continue
        tn = np.array([-g[1], g[0]])
        tn /= np.linalg.norm(tn)
        if tn @ t < 0:
            tn = -tn
        if tn @ t < math.cos(0.3):           # turning too fast: smaller step
            h = step * 0.5
            continue
        pts.append(np.clip(zc, 0, 1))
        # closed: the new chord passes through the start (the curve is the same zero set)
        if len(pts) > 10 and _segment_distance(start, z, zc) < CLOSE_TOL:
            pts.append(start)
            return np.array(pts), True
        if at_edge:
            return np.array(pts), False           # reached the box edge
        z, t = zc, tn
        h = min(h * 1.3, STEP_MAX)
    return np.array(pts), False


def _segment_distance(p, a, b):
    """Distance from point p to the segment a-b (normalised chart coordinates)."""
    ab = b - a
    L2 = float(ab @ ab)
    t = 0.0 if L2 == 0 else min(max(float((p - a) @ ab) / L2, 0.0), 1.0)
    return float(np.linalg.norm(a + t * ab - p))


def _near_curve(z, curves, tol):
    """Does z lie within tol of one of the traced polylines (distance to segments)?"""
    for c in curves:
        a, b = c[:-1], c[1:]
        ab = b - a
        L2 = np.einsum("ij,ij->i", ab, ab)
        t = np.clip(np.einsum("ij,ij->i", z - a, ab) / np.where(L2 > 0, L2, 1.0), 0, 1)
        d = np.linalg.norm(a + t[:, None] * ab - z, axis=1)
        if d.size and d.min() < tol:
            return True
    return False


def stability_chart(model, parameter: str, prange: tuple,
                    vmin: float, vmax: float, kmax: int = 15,
                    slices: int = 13, dv: float = 1.0, shade: bool = True,
                    progress: bool | None = None, force: bool = False) -> StabilityChart:
    """The unstable regions in the (parameter, speed) plane, for any model.

    Every slice's bands come from :func:`~stability.sweep.stability_map` (the one band
    rule).  One track: the boundaries Re s_k = 0 between the slices are traced by
    pseudo-arclength continuation, with s_k the wear-chain root near j*k
    (:theory:`wear-loop`) and its derivatives from the implicit-function theorem: exact in
    both directions.  Several tracks (:theory:`tracks`): the slices' bands, exact in speed
    and sampled in the parameter (see the module docstring).

    Parameters
    ----------
    model : model or str
        The reference model (any model with scalar parameters), or a preset's name.
    parameter : str
        The parameter to vary: a thesis symbol (kb, cb, cr, alpha, gamma, ms, ...) or a
        several-track model's (``rib_split``, ``radius_2``, ``dr``, ``mode_f_3``, ...).
    prange : (lo, hi)
        Parameter range [unit of the parameter].
    vmin, vmax : float
        Speed range [km/h].
    kmax : int
        Highest spot number.
    slices : int
        Parameter values mapped; for one track their exact band edges seed the
        continuation and a GRID_P x GRID_V (61 x 241) grid of Re s_k adds seeds wherever a
        sign change lies away from every traced curve (unstable islands between slices).
    dv : float
        Speed grid of the seeding slices [km/h] (bands are exact whatever the grid).
    shade : bool
        Keep that grid to shade the unstable regions in the plot (the boundaries
        drawn are the traced curves).
    progress : bool or None
        Show a progress bar (None: only on a terminal).
    force : bool
        Go on even when the work is estimated above the budget (:mod:`stability.budget`).

    Returns
    -------
    StabilityChart
        The slices' bands and (one track) the traced curves.

    Raises
    ------
    ParameterError
        For an unknown parameter or one that names a choice (``mf_variant``,
        ``wear_law``, ``patch_pressure``) (``name`` ``"parameter"``), ``prange`` not two
        finite numbers lo < hi or a range end outside the parameter's allowed range
        (``"prange"``), ``slices`` < 2 (``"slices"``), or bad speed arguments.
    WorkBudgetError
        The chart is estimated above the budget and not ``force``.
    """
    if isinstance(model, str):
        from .presets import load_preset
        model = load_preset(model)
    try:
        model.check_parameter(parameter)
        check_variable(parameter)
    except ParameterError as exc:
        raise ParameterError(f"parameter = {parameter!r}: {exc}", name="parameter") from None
    try:
        lo, hi = (float(x) for x in prange)
    except (TypeError, ValueError):
        raise ParameterError(f"prange = {prange!r} must be two finite numbers, low < high",
                             name="prange") from None
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
        raise ParameterError(f"prange = {lo:g} {hi:g} must be two finite numbers, low < high",
                             name="prange")
    for end in (lo, hi):                # both ends are valid parameter sets (named if not)
        try:
            _ = model.replace(**{parameter: end}).cwear
        except ParameterError as exc:
            raise ParameterError(f"prange end {parameter} = {end:g}: {exc}", name="prange") from None
    if isinstance(slices, bool) or not isinstance(slices, (int, np.integer)) or slices < 2:
        raise ParameterError(f"slices = {slices!r} is outside the allowed range: an integer >= 2",
                             name="slices")
    check_sweep_arguments(vmin, vmax, dv, kmax)
    from .budget import chart_work, check_work
    check_work(chart_work(model, parameter, lo, hi, float(vmin), float(vmax), float(dv), int(kmax),
                          int(slices), GRID_P * GRID_V), force)
    P = np.linspace(lo, hi, slices)
    # the boundaries are continued where the chain root is one scalar function (one track)
    traced = WearLoopBatch(model, float(vmin)).scalar_chain
    bar = Progress(slices + (kmax if traced else 0), f"chart {parameter}", enabled=progress)
    curves, unresolved, shading, failed = [], [], {}, []
    try:
        slice_bands = []
        for p in P:
            mp = stability_map(model.replace(**{parameter: p}), vmin, vmax, dv=dv, kmax=kmax,
                               progress=False, force=True)     # the whole chart was checked
            slice_bands.append(mp.bands)
            if mp.failed_velocities:
                failed.append(float(p))
            bar.update(1)
        if traced:
            _continue_boundaries(model, parameter, (lo, hi), (vmin, vmax), kmax, P, slice_bands,
                                 shade, curves, unresolved, shading, bar)
    finally:
        bar.close()
    return StabilityChart(model=model, parameter=parameter, range=(lo, hi), velocities=(vmin, vmax),
                          curves=curves, slices=P, slice_bands=slice_bands, shading=shading,
                          unresolved=unresolved, failed_slices=failed)


def _continue_boundaries(model, parameter, prange, vrange, kmax, P, slice_bands, shade, curves,
                         unresolved, shading, bar):
    """Trace the boundaries Re s_k = 0 of one track by continuation (the module docstring).

    Fills ``curves``, ``unresolved`` and ``shading`` in place.
    """
    lo, hi = prange
    vmin, vmax = vrange
    done_by_k = {k: [] for k in range(1, kmax + 1)}

    def trace_from(k, surf, p, v):
        """Trace the k-curve through (p, v) both ways unless a traced curve passes near.

        Parameters
        ----------
        k : int
            Spot number [-].
        surf : _Surface
            Re s_k over the chart box.
        p : float
            Parameter value on the curve [unit of the parameter].
        v : float
            Speed on the curve [km/h].
        """
        z0 = np.array([(p - lo) / (hi - lo), (v - vmin) / (vmax - vmin)])
        if _near_curve(z0, done_by_k[k], SEED_NEAR_TOL):
            return
        try:
            fwd, closed = _trace(surf, z0, +1, z0, unresolved=unresolved)
            if closed:
                pts = fwd
            else:
                bwd, _ = _trace(surf, z0, -1, z0, unresolved=unresolved)
                pts = np.concatenate([bwd[::-1], fwd[1:]])
        except ConvergenceError:               # the seed itself cannot be followed
            unresolved.append((k, p, v))
            return
        done_by_k[k].append(pts)
        phys = np.column_stack([lo + pts[:, 0] * (hi - lo), vmin + pts[:, 1] * (vmax - vmin)])
        curves.append(BoundaryCurve(k=k, points=phys, closed=closed))

    surfaces = {k: _Surface(model, parameter, k, (lo, hi), (vmin, vmax)) for k in range(1, kmax + 1)}
    # 1. seeds: the exact band edges on the parameter slices
    for k in range(1, kmax + 1):
        for p, bands in zip(P, slice_bands):
            for b in bands:
                if b.k != k or b.branch != "chain":    # the chart traces the wear chain
                    continue
                for v, is_open in ((b.v_from, b.open_from), (b.v_to, b.open_to)):
                    if not is_open:
                        trace_from(k, surfaces[k], p, v)
        bar.update(1)
    # 2. seeds from a (parameter, speed) grid: any sign change of Re s_k that no traced
    #    curve passes near (an unstable island between two slices) starts a new trace
    Pg = np.linspace(lo, hi, GRID_P)
    Vg = np.linspace(vmin, vmax, GRID_V)
    grid_sys = WearLoopBatch(model.replace(**{parameter: Pg[:, None]}), Vg[None, :])   # built once
    for k in range(1, kmax + 1):
        R = chain_root(grid_sys, Vg[None, :], k, strict=False).real   # NaN: not converged
        R = np.broadcast_to(R, (Pg.size, Vg.size))   # a parameter that mu does not depend on
                                                     # (n, nu with Cwear pinned) gives one row
        for j, i in np.argwhere(~np.isfinite(R))[:1]:
            unresolved.append((k, float(Pg[j]), float(Vg[i])))
        if not np.any(R > 0):
            continue
        if shade:
            shading[k] = (np.broadcast_to(Pg[:, None], R.shape), np.broadcast_to(Vg[None, :], R.shape), R)
        surf = surfaces[k]
        fin = np.isfinite(R)
        col = np.argwhere((np.sign(R[:, 1:]) != np.sign(R[:, :-1]))    # along V at fixed p
                          & fin[:, 1:] & fin[:, :-1])
        for j, i in col:
            zmid = np.array([(Pg[j] - lo) / (hi - lo),
                             (0.5 * (Vg[i] + Vg[i + 1]) - vmin) / (vmax - vmin)])
            if _near_curve(zmid, done_by_k[k], GRID_NEAR_TOL):
                continue
            f = lambda v: float(chain_root(model.replace_unchecked(**{parameter: Pg[j]}), v, k).real)
            try:
                v0 = brentq(f, Vg[i], Vg[i + 1], xtol=1e-10)
            except ConvergenceError:
                unresolved.append((k, float(Pg[j]), float(Vg[i])))
                continue
            trace_from(k, surf, Pg[j], v0)
        row = np.argwhere((np.sign(R[1:, :]) != np.sign(R[:-1, :]))    # along p at fixed V
                          & fin[1:, :] & fin[:-1, :])
        for j, i in row:
            zmid = np.array([(0.5 * (Pg[j] + Pg[j + 1]) - lo) / (hi - lo),
                             (Vg[i] - vmin) / (vmax - vmin)])
            if _near_curve(zmid, done_by_k[k], GRID_NEAR_TOL):
                continue
            g = lambda p: float(chain_root(model.replace_unchecked(**{parameter: p}), Vg[i], k).real)
            try:
                p0 = brentq(g, Pg[j], Pg[j + 1], xtol=1e-12 * max(1.0, abs(hi)))
            except ConvergenceError:
                unresolved.append((k, float(Pg[j]), float(Vg[i])))
                continue
            trace_from(k, surf, p0, Vg[i])
