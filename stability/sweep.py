"""Velocity sweeps: the stability map, exact unstable bands, and Sueoka's chart, for any model.

For every speed of the grid the roots come from :func:`stability.roots.find_roots`
(certified, with proven counts), all from one
:class:`~stability.characteristic.WearLoopBatch` built once and rescaled to each
speed chunk: one track, several tracks with equal radii (the matrix structure) or with
unequal radii (the general engine) alike.  The **unstable bands** come from
:func:`set_bands`, the one band rule: the chain bands with exact edges from the
speed-independent edge equations (:func:`chain_bands`, equal radii; by
bisection of certified roots with unequal radii), the roots off the chain (near the poles of
K) and the real roots from the certified roots, each edge bisected on certified roots, each
peak found by the one peak search.

Growth per revolution is e^(2*pi*Re s) - 1; over distance it is the amplitude factor per
1000 km and the doubling distance (:mod:`stability.calibration`; r: track 1's radius).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
import math

import numpy as np

from .bands import (PEAK_SAMPLES, XTOL, Band, BandSearch, bisect_edges, check_xtol, peak_search,
                    roots_beside_chain_bands, true_runs)
from .calibration import amplitude_text, growth_json
from .characteristic import KMH, TWO_PI, WearLoopBatch
from .errors import ParameterError
from .modes import mode_of, mode_text
from .wearloop.edges import branch_set
from .progress import Progress
from .roots import DPS_DEFAULT, find_roots
from .rootset import RootSet, concat_rootsets
from .results import ResultMixin
from .status import Failure, Reason

__all__ = ["StabilityMap", "stability_map", "speed_grid", "check_sweep_arguments", "set_bands",
           "SetBands", "chain_bands", "band_mismatches", "per_track", "track_root", "follow_root"]



def per_track(values):
    """Per-track values for JSON: a list of m numbers, or one number for one track.

    The one rule of every output (maps, charts, loci, reports): as python-control squeezes
    the responses of a SISO system, one track's per-track quantities are plain numbers.

    Parameters
    ----------
    values : array_like
        One value per track (NaN becomes None).

    Returns
    -------
    float, list of float or None
    """
    v = [None if not math.isfinite(float(x)) else float(x) for x in np.ravel(values)]
    return v[0] if len(v) == 1 else v


def _km(d: float) -> str:
    """A distance [km] for a table (4 digits, "-" where there is none)."""
    return f"{d:.4g} km" if math.isfinite(d) else "-"


def _error_text(e: dict) -> str:
    """One band's edge intervals, growth +- and flags in words (the table's last column)."""
    rng = lambda r: "open" if r is None else f"[{r[0]:.3f}, {r[1]:.3f}]"
    text = f"from {rng(e['v_from_range'])}, to {rng(e['v_to_range'])}"
    if e.get("growth_pm") is not None:
        text += f", +-{e['growth_pm']:.2e}"
    flags = [f for f in ("undecided", "extrapolated") if e.get(f)]
    return text + (" (" + ", ".join(flags) + ")" if flags else "")


@dataclass
class StabilityMap(ResultMixin):
    """Result of :func:`stability_map`, for any number of wear tracks.

    Attributes
    ----------
    model : model
        The model (one track or several).
    velocities : ndarray (nV,)
        Grid speeds [km/h].
    k : ndarray (kmax,)
        Spot numbers 1..kmax.
    rootset : RootSet
        Everything :func:`find_roots` returned for the grid.
    failed_velocities : list of float
        Grid speeds whose roots, counts or bands failed; ``failures`` says why.
    failures : dict
        Speed [km/h] -> list of :class:`~stability.status.Failure`.
    bands : list of Band
        Exact unstable intervals with their peak growth, branch and mode.
    band_curves : dict
        (k, branch) -> list of (V [km/h], growth per revolution [-], Im s) along each chain band.
    off_chain_curves : dict
        k -> the same for the bands of roots off the chain.
    """

    model: object
    velocities: np.ndarray
    k: np.ndarray
    rootset: RootSet
    failed_velocities: list
    failures: dict
    bands: list
    band_curves: dict = field(default_factory=dict)
    off_chain_curves: dict = field(default_factory=dict)

    # ------------------------------------------------------------ the grid's roots
    @property
    def roots(self) -> np.ndarray:
        """Chain roots at each grid speed [1/rad]: (nV, kmax) for one track, (nV, kmax, m) for m."""
        return self.rootset.chain[:, 1:]

    @property
    def certified(self) -> np.ndarray:
        """Their signs proven (as :attr:`roots`)."""
        return self.rootset.chain_certified[:, 1:]

    @property
    def real_root(self) -> np.ndarray:
        """The strip-0 (real) chain roots' real parts [1/rad]: (nV,) for one track, (nV, m) for m.

        0 for a structural root s = 0 (a vehicle floating on the road: neutral).
        """
        return self.rootset.chain[:, 0].real.copy()

    @property
    def rhp_upper(self) -> np.ndarray:
        """Proven count of roots with Re s > 0 and 0 < Im s < kmax + 1/2 per grid speed."""
        return self.rootset.rhp_upper

    @property
    def rhp_real(self) -> np.ndarray:
        """Proven count of real roots s > 0 per grid speed."""
        return self.rootset.rhp_real

    @property
    def converged(self) -> bool:
        """True when no speed failed and every root's sign is proven."""
        return not self.failed_velocities and self.uncertified == 0

    @property
    def status(self):
        """The worst :class:`~stability.status.Status` of the map's failures (OK when none)."""
        from .status import worst
        return worst(f.status for v in self.failures.values() for f in v)

    def check(self) -> StabilityMap:
        """Return self when no speed failed; else raise the worst failure's error.

        Returns
        -------
        StabilityMap
            ``self``.

        Raises
        ------
        ConvergenceError, CertificationError, NumericalError
            As :class:`~stability.status.Status` says, naming the first such speed.
        """
        st = self.status
        if not st.ok:
            v = next(v for v in self.failed_velocities if any(f.status is st for f in self.failures[v]))
            st.raise_for(f"{v:g} km/h: " + "; ".join(str(f) for f in self.failures[v]))
        return self

    def bands_at(self, v: float, real: bool = False) -> int:
        """Number of bands covering a speed.

        Parameters
        ----------
        v : float
            Speed [km/h].
        real : bool
            Count the real (k = 0) bands instead of those with k >= 1.

        Returns
        -------
        int
        """
        return sum(1 for b in self.bands if (b.k == 0) == real and b.v_from <= v <= b.v_to)

    def band_mismatches(self) -> list:
        """Grid speeds [km/h] where the bands and the proven root counts disagree.

        At every speed the bands with k >= 1 must number rhp_upper and the real bands
        rhp_real (:theory:`conventions`); rows that failed their own check are left out.
        """
        return band_mismatches(self.bands, self.velocities, self.rootset)

    @property
    def uncertified(self) -> int:
        """Number of listed roots whose sign of Re s is not proven."""
        return self.rootset.uncertified

    @property
    def growth_per_rev(self):
        """Growth per revolution e^(2*pi*Re s_k) - 1 [-] of each chain root (as :attr:`roots`)."""
        return np.expm1(TWO_PI * self.roots.real)

    @property
    def tracks(self) -> int:
        """Number of wear tracks m [-]."""
        return int(self.rootset.tracks)

    def bands_table(self) -> str:
        """Plain-text table of the unstable bands (with branch and mode for several tracks)."""
        r = float(self.model.r)
        m = self.tracks
        head = f"{'k':>3}  " + (f"{'br':>3}  " if m > 1 else "")
        head += (f"{'from [km/h]':>14}  {'to [km/h]':>14}  {'peak growth/rev':>16}  "
                 f"{'at [km/h]':>10}  {'x/1000 km':>10}  {'doubles in':>12}  root")
        if m > 1:
            head += "       mode (ratio, phase [deg] of " + (
                "track 2)" if m == 2 else f"tracks 2..{m})")
        shares = self.law_shares()
        if shares is not None:
            head += "  [Veen share, Sueoka share]"
        errors = self.data_errors()
        if errors is not None:
            head += "  what the data's error allows: edges in [km/h], +- growth"
        lines = [head, "-" * len(head)]
        for n, b in enumerate(self.bands):
            lo = ("<" if b.open_from else " ") + f"{b.v_from:13.6f}"
            hi = (">" if b.open_to else " ") + f"{b.v_to:13.6f}"
            row = f"{b.k:3d}  "
            if m > 1:
                row += f"{('off' if b.branch_index == 0 else str(b.branch_index)):>3}  "
            row += (f"{lo}  {hi}  {b.max_growth_per_rev:16.4e}  {b.v_max_growth:10.3f}  "
                    f"{amplitude_text(b.max_growth_per_rev, r):>10}  {_km(b.doubling_km(r)):>12}  "
                    f"{b.branch:9s}")
            if m > 1:
                row += f"  {mode_text(b.mode)}"
            if shares is not None:
                row += ("  [-]" if shares[n] is None else
                        f"  [{shares[n]['veen']:.4f}, {shares[n]['sueoka']:.4f}]")
            if errors is not None:
                row += "  " + _error_text(errors[0][n])
            lines.append(row.rstrip())
        if not self.bands:
            lines.append("no unstable band in this speed range")
        if errors is not None and errors[1]:
            lines.append("fit: " + errors[1])
        from .calibration import GROWTH_DEFINITION, wear_rate_text
        lines += [GROWTH_DEFINITION + (" (r = track 1's radius)" if m > 1 else ""),
                  wear_rate_text(self.model)]
        return "\n".join(lines)

    def bands_csv(self) -> str:
        """The unstable bands as CSV (one header line; speeds [km/h], growth [-], phases [deg]).

        Returns
        -------
        str
            Columns k, branch ("chain", "off-chain" or "real"), branch_index, v_from_kmh,
            v_to_kmh, open_from, open_to, peak_growth_per_rev, v_peak_kmh,
            amplitude_per_1000km, doubling_km (definition:
            :data:`stability.calibration.GROWTH_DEFINITION`, track 1's radius), mode, then
            ratio_i and phase_deg_i of every track (track 1 first).
        """
        r = float(self.model.r)
        m = self.tracks
        head = ("k,branch,branch_index,v_from_kmh,v_to_kmh,open_from,open_to,peak_growth_per_rev,"
                "v_peak_kmh,amplitude_per_1000km,doubling_km,mode,"
                + ",".join(f"ratio_{i + 1},phase_deg_{i + 1}" for i in range(m)))
        rows = [head]
        for b in self.bands:
            md = ",".join(f"{q!r},{p!r}" for q, p in zip(b.mode["ratio"], b.mode["phase_deg"]))
            rows.append(f"{b.k},{b.branch},{b.branch_index},{b.v_from!r},{b.v_to!r},{int(b.open_from)},"
                        f"{int(b.open_to)},{b.max_growth_per_rev!r},{b.v_max_growth!r},"
                        f"{b.amplitude_per_1000km(r)!r},{b.doubling_km(r)!r},\"{b.mode['label']}\",{md}")
        return "\n".join(rows) + "\n"

    def __repr__(self) -> str:
        v = self.velocities
        bands = ", ".join(f"k={b.k} {b.v_from:.3f}-{b.v_to:.3f}" for b in self.bands[:6])
        more = f", +{len(self.bands) - 6} more" if len(self.bands) > 6 else ""
        return (f"StabilityMap({self.model.kind} '{getattr(self.model, 'name', '')}', "
                f"{self.tracks} track(s), {v.size} speeds {v[0]:g}..{v[-1]:g} km/h, "
                f"k = 1..{int(self.k[-1])}, {len(self.bands)} band(s) [{bands}{more}], "
                f"{len(self.failed_velocities)} failed, {self.uncertified} uncertified)")

    def to_dict(self) -> dict:
        """The JSON contract of the ``stability-map`` command, one format for any number of tracks.

        Per-track quantities are lists of m entries, squeezed to a number for one track (the
        convention of the roots: [speed][k - 1] for one track, [speed][k - 1][branch] for
        several; :func:`per_track`).

        Returns
        -------
        dict
        """
        from .calibration import calibration_json
        fin = lambda a: np.where(np.isfinite(a), a, np.nan).tolist()
        model = self.model
        rs = self.rootset
        return {
            "model": model.kind,
            "tracks": self.tracks,
            "parameters": model.parameters(),
            "radii_m": per_track(model.radii),
            "cwear": per_track(model.cwear),
            "kappa": per_track(model.kappa),
            "velocities_kmh": [float(v) for v in self.velocities],
            "k": [int(x) for x in self.k],
            "roots": {"real": fin(self.roots.real), "imag": fin(self.roots.imag),
                      "certified": np.asarray(self.certified).tolist()},
            "real_root": fin(self.real_root),
            "rhp_upper": [int(x) for x in self.rhp_upper],
            "rhp_real": [int(x) for x in self.rhp_real],
            "failed_velocities": [float(v) for v in self.failed_velocities],
            "failures": [{"speed_kmh": float(v), "reasons": [str(f) for f in self.failures[v]],
                          "status": [str(f.status) for f in self.failures[v]]}
                         for v in self.failed_velocities],
            "uncertified": int(self.uncertified),
            "notes": [{"speed_kmh": float(self.velocities[i[0]]), "notes": v}
                      for i, v in sorted(rs.notes.items())],
            "bands": self._band_dicts(),
            "fit": [r.as_dict() for r in model.fit_reports],
            "calibration": calibration_json(model),
        }

    def law_shares(self) -> list | None:
        """Each band's share of each wear law in its peak growth (combined law, :theory:`wear-laws`).

        Returns
        -------
        list of dict or None
            Per band ``{"veen": .., "sueoka": ..}`` [-] (None where the peak root is unknown);
            None unless the combined law applies.
        """
        return self._law_shares

    @cached_property
    def _law_shares(self) -> list | None:
        from .lawshares import law_shares_of_bands
        return law_shares_of_bands(self.model, self.bands)

    def _band_dicts(self) -> list:
        """The bands for JSON; with the combined law each has ``law_share``; a K from data adds
        each band's edge intervals (``v_from_range``, ``v_to_range``), ``growth_pm``,
        ``undecided`` and ``extrapolated`` (:func:`stability.uncertainty.band_error_fields`)."""
        r = float(self.model.r)
        out = [dict(b.as_dict(), **growth_json(b.max_growth_per_rev, r)) for b in self.bands]
        shares = self.law_shares()
        if shares is not None:
            for d, sh in zip(out, shares):
                d["law_share"] = sh
        errors = self.data_errors()
        if errors is not None:
            for d, e in zip(out, errors[0]):
                d.update(e)
        return out

    def data_errors(self) -> tuple | None:
        """What the data's error does to each band (a K from data), else None.

        Returns
        -------
        tuple of (list of dict, str) or None
            Per band the fields of :func:`stability.uncertainty.band_error_fields`, and the
            one-line statement of the fits; None for an exact (hand-built) K.
        """
        return self._data_errors

    @cached_property
    def _data_errors(self) -> tuple | None:
        from .uncertainty import band_error_fields, has_data_error
        return band_error_fields(self.model, self.bands) if has_data_error(self.model) else None

    # ------------------------------------------------------------------ chart
    def plot(self, ax=None, show_stable: bool = True, growth_max: float | None = None):
        """Sueoka's chart (thesis Fig 2.8): speed against spot number, bands coloured by growth.

        Parameters
        ----------
        ax : matplotlib Axes, optional
            Where to draw (a new figure if None).
        show_stable : bool
            Also draw the stable grid roots (grey dots).
        growth_max : float, optional
            Top of the colour scale [growth per revolution, -] (default: this map's peak),
            to compare maps side by side.

        Returns
        -------
        matplotlib Axes
        """
        from .plotting import plot_map
        return plot_map(self, ax=ax, show_stable=show_stable, growth_max=growth_max)


# ---------------------------------------------------------------- the sweep
def speed_grid(vmin: float, vmax: float, dv: float) -> np.ndarray:
    """The speed grid vmin, vmin + dv, ..., with vmax always the last point.

    Parameters
    ----------
    vmin, vmax, dv : float
        First and last speed and the step [km/h].

    Returns
    -------
    np.ndarray
        Speeds [km/h].
    """
    n = int(math.floor((vmax - vmin) / dv + 1e-9))
    grid = vmin + dv * np.arange(n + 1)
    if vmax - grid[-1] > 1e-9 * max(1.0, vmax):
        grid = np.append(grid, vmax)
    else:
        grid[-1] = vmax
    return grid


def check_sweep_arguments(vmin, vmax, dv, kmax) -> None:
    """Check a sweep's arguments before any work (the one rule of maps, charts, reports).

    Parameters
    ----------
    vmin, vmax, dv : float
        Speed range and step [km/h].
    kmax : int
        Highest spot number.

    Raises
    ------
    ParameterError
        Naming the argument (``name``: ``"vmin"``, ``"vmax"``, ``"dv"`` or ``"kmax"``) and
        its allowed range: speeds within ``SPEED_MIN .. SPEED_MAX`` km/h, ``vmin < vmax``,
        ``0 < dv <= vmax - vmin``, ``kmax`` an integer 1 .. 200.
    """
    from .parameters import SPEED_MAX, check_kmax, check_speed
    for name, v in (("vmin", vmin), ("vmax", vmax), ("dv", dv)):
        if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)) \
                or not math.isfinite(v):
            raise ParameterError(f"{name} = {v!r} must be a finite number [km/h]", name=name)
    check_speed(vmin, "vmin")
    if not vmin < vmax <= SPEED_MAX:
        raise ParameterError(f"vmax = {vmax:g} km/h is outside the allowed range vmin < vmax <= "
                             f"{SPEED_MAX:g} km/h (vmin is {vmin:g} km/h)", name="vmax")
    if dv <= 0 or dv > vmax - vmin:
        raise ParameterError(f"dv = {dv:g} km/h is outside the allowed range 0 < dv <= vmax - vmin "
                             f"= {vmax - vmin:g} km/h", name="dv")
    check_kmax(kmax)


def stability_map(model, vmin: float, vmax: float, dv: float = 0.1, kmax: int = 15,
                  sigma_min: float = -0.05, progress: bool | None = None,
                  chunk: int = 200, force: bool = False, xtol: float = XTOL,
                  dps: int = DPS_DEFAULT) -> StabilityMap:
    """Sweep speeds, certify the roots and locate the unstable bands exactly, for any model.

    Parameters
    ----------
    model : model or str
        Any model with scalar parameters (the tyre, the quarter car, a vehicle, several
        tracks, a model from data), or a preset's name (:func:`stability.presets.load_preset`).
    vmin, vmax : float
        Speed range [km/h], 0 < vmin < vmax.
    dv : float
        Grid step [km/h]; the bands' edges and peaks do not depend on it (they are solved
        for), but a grid check compares the bands with the proven counts at every grid speed.
    kmax : int
        Highest spot number, an integer 1 .. 200.
    sigma_min : float
        Left edge of the root region (normalised s [1/rad]).
    progress : bool, optional
        Progress bar on stderr; default: only when stderr is a terminal.
    chunk : int
        Speeds per batch of the root finder [-] (memory against vectorisation).
    force : bool
        Go on even when the work is estimated above the budget (:mod:`stability.budget`).
    xtol : float
        Tolerance [km/h] of the band edges found by bisection on certified roots and of the
        peak speeds (default :data:`stability.bands.XTOL`, 1e-7 km/h; the chain's edges from
        the edge equations are exact to rounding whatever it is).
    dps : int
        Decimal digits of the mpmath work where double precision cannot decide a root's sign
        (default :data:`stability.roots.DPS_DEFAULT`, 40; at least 30).

    Returns
    -------
    StabilityMap
        Roots, counts and exact bands at every grid speed.

    Raises
    ------
    ParameterError
        Bad speed range, step or kmax (named), an unknown preset, or array-valued parameters.
    WorkBudgetError
        The map is estimated above :data:`~stability.budget.WORK_BUDGET_S` or
        :data:`~stability.budget.MEMORY_BUDGET_BYTES` and not ``force``.
    """
    if isinstance(model, str):
        from .presets import load_preset
        model = load_preset(model)
    check_sweep_arguments(vmin, vmax, dv, kmax)
    xtol = check_xtol(xtol)
    if model.shape != ():
        raise ParameterError("stability_map needs scalar parameters; use the design-study sweep "
                             "(design_sweep) for parameter arrays")
    from .budget import check_work, map_work
    from .receptance import check_frequency_range
    from .sanity import warn_model
    check_frequency_range(model, float(vmin), float(vmax), int(kmax))   # data must meet the map
    warn_model(model)                        # a wrong-sign K, a wear rate no tread has
    check_work(map_work(model, float(vmin), float(vmax), float(dv), int(kmax)), force)
    kmax = int(kmax)
    V = speed_grid(float(vmin), float(vmax), float(dv))
    bar = Progress(V.size + 1, "stability map", enabled=progress)
    batch = WearLoopBatch(model, V)           # built once: every later evaluation rescales it
    parts = []
    try:
        for i in range(0, V.size, chunk):
            parts.append(find_roots(batch, V[i:i + chunk], kmax=kmax, sigma_min=sigma_min, dps=dps))
            bar.update(min(chunk, V.size - i))
        rs = concat_rootsets(parts)
        failures = {float(V[i[0]]): list(f) for i, f in rs.failures.items() if rs.failed[i[0]]}
        found = set_bands(batch, rs, V, kmax, sigma_min, xtol=xtol, dps=dps)
        for k, a, b in found.unresolved:      # never silent: the interval is a failure
            v = float(V[np.argmin(np.abs(V - 0.5 * (a + b)))])
            failures.setdefault(v, []).append(Failure(
                Reason.BAND_LOST, f"band search: Newton's method lost the k = {k} root between "
                f"{a:.6f} and {b:.6f} km/h (a mode at resonance?); its stability there is not decided", k))
        bar.update(1)
    finally:
        bar.close()
    result = StabilityMap(model=model, velocities=V, k=np.arange(1, kmax + 1), rootset=rs,
                          failed_velocities=[], failures=failures, bands=found.bands,
                          band_curves=found.curves, off_chain_curves=found.off_chain_curves)
    # one rule for the whole table: a disagreement with the counts is a failure, never silent
    for v in result.band_mismatches():
        failures.setdefault(v, []).append(Failure(
            Reason.BAND_MISMATCH, "the unstable bands and the proven root counts disagree at this speed"))
    result.failed_velocities = sorted(failures)
    return result


def chain_bands(batch: WearLoopBatch, vmin: float, vmax: float, kmax: int, curve_points: int = 60,
                grid: np.ndarray | None = None, re_grid: np.ndarray | None = None,
                xtol: float = XTOL) -> BandSearch:
    """Exact unstable bands of every chain root (k = 1..kmax, every branch) in (vmin, vmax) [km/h].

    The edges of every (k, branch) come from the speed-independent edge equations
    (:mod:`stability.wearloop.edges`: one track's |mu(j*W)| = 1, several tracks' eigenvalues
    of M on the unit circle); between consecutive edges the branch's exact root at the
    midpoint decides the sign; each run of unstable intervals is a band, its peak found by
    :func:`peak_search` on the branch's root (:theory:`band-edges`).

    Parameters
    ----------
    batch : WearLoopBatch
        The model's system (one parameter set; equal radii; its speeds do not matter).
    vmin, vmax : float
        Speed range [km/h].
    kmax : int
        Highest spot number.
    curve_points : int
        Points per band of the growth curve drawn in the chart.
    grid, re_grid : arrays, optional
        Speeds [km/h] and Re s_k of one track's chain on them (nV, kmax) already computed:
        a grid speed can confirm the peak (the exact peaks are found either way).
    xtol : float
        Tolerance of the peak speeds [km/h] (default :data:`XTOL`).

    Returns
    -------
    BandSearch
        Bands, their growth curves (keyed (k, branch)) and the exact edges.
    """
    r = float(np.ravel(batch.radius)[0])
    if np.all(batch.wear_free):              # mu = 1: every root neutral, no band
        return BandSearch(bands=[], curves={}, edges={(k, 0): np.array([]) for k in range(1, kmax + 1)})
    w_lo = 0.5 * vmin * KMH / r
    w_hi = (kmax + 0.5) * vmax * KMH / r
    br = branch_set(batch, w_lo, w_hi)
    edges, Wp = br.edges(vmin, vmax, kmax)
    # intervals between consecutive edges; the branch's exact root at each midpoint decides its sign
    ks, js, lo, hi = [], [], [], []
    for (k, j), e in edges.items():
        pts = np.concatenate([[vmin], e, [vmax]])
        ks += [k] * (pts.size - 1)
        js += [j] * (pts.size - 1)
        lo += list(pts[:-1])
        hi += list(pts[1:])
    ks, js, lo, hi = np.array(ks, int), np.array(js, int), np.array(lo, float), np.array(hi, float)
    mid = 0.5 * (lo + hi)
    s_mid, _, conv = br.root(mid, ks, js)
    unresolved = [(int(k), float(a), float(b)) for k, a, b, c in zip(ks, lo, hi, conv) if not c]
    unstable = conv & (np.nan_to_num(s_mid.real, nan=-1.0) > 0) & ~br.neutral(mid, ks, js)
    runs = []
    for (k, j) in edges:
        sel = np.flatnonzero((ks == k) & (js == j))
        for j0, j1 in true_runs(unstable[sel]):
            runs.append((k, j, lo[sel[j0]], hi[sel[j1]], j0 == 0, j1 == sel.size - 1))
    if not runs:
        return BandSearch(bands=[], curves={}, edges=edges, unresolved=unresolved)
    bk = np.array([x[0] for x in runs])
    bj = np.array([x[1] for x in runs])
    ba = np.array([x[2] for x in runs], float)
    bb = np.array([x[3] for x in runs], float)
    # bracket the maxima: samples of each band plus the first-order peaks of |mu|
    t = np.linspace(0.0, 1.0, PEAK_SAMPLES)
    samp = ba[:, None] + (bb - ba)[:, None] * t[None, :]
    if Wp.size:
        fo = 3.6 * r * Wp[None, :] / bk[:, None]          # V = 3.6*r*W/k (km/h), Im s ~ k
        fo = np.where((fo > ba[:, None]) & (fo < bb[:, None]), fo, np.nan)
        samp = np.sort(np.concatenate([samp, fo], axis=1), axis=1)
        samp = np.where(np.isnan(samp), bb[:, None], samp)
    root_re = lambda V: np.nan_to_num(br.root(V, bk[:, None], bj[:, None])[0].real, nan=-np.inf)
    Rs = root_re(samp)
    i = np.argmax(Rs, axis=1)
    rows = np.arange(len(runs))
    il, ir = np.maximum(i - 1, 0), np.minimum(i + 1, samp.shape[1] - 1)
    vpk, repk = peak_search(root_re, samp[rows, il], samp[rows, ir], xtol=xtol)
    better = Rs[rows, i] > repk
    vpk = np.where(better, samp[rows, i], vpk)
    repk = np.where(better, Rs[rows, i], repk)
    if grid is not None and re_grid is not None:     # a grid speed can only confirm the maximum
        for n, (k, j, a, b, _, _) in enumerate(runs):
            inside = (grid >= a) & (grid <= b)
            if inside.any():
                jj = np.argmax(np.where(inside, re_grid[:, k - 1], -np.inf))
                if re_grid[jj, k - 1] > repk[n]:
                    vpk[n], repk[n] = grid[jj], re_grid[jj, k - 1]
    s_pk, v_pk, _ = br.root(vpk, bk, bj)
    m = batch.m
    bands = []
    for n, (k, j, a, b, of, ot) in enumerate(runs):
        rp = float(repk[n])
        sp = complex(rp, float(s_pk[n].imag)) if np.isfinite(s_pk[n]) else complex(rp, float(k))
        bands.append(Band(k=int(k), v_from=float(a), v_to=float(b), open_from=bool(of), open_to=bool(ot),
                          max_growth_per_rev=float(np.expm1(TWO_PI * rp)), v_max_growth=float(vpk[n]),
                          max_re=rp, branch_index=int(j) + 1, mode=mode_of(v_pk[n]), s_peak=sp,
                          spots=tuple([float(sp.imag)] * m)))
    tc = np.linspace(0.0, 1.0, curve_points)
    Vc = ba[:, None] + (bb - ba)[:, None] * tc[None, :]
    sc = br.root(Vc, bk[:, None], bj[:, None])[0]
    curves: dict = {}
    for n, b in enumerate(bands):
        curves.setdefault((b.k, b.branch_index - 1), []).append(
            (Vc[n], np.expm1(TWO_PI * np.maximum(np.nan_to_num(sc[n].real), 0.0)), sc[n].imag))
    return BandSearch(bands=bands, curves=curves, edges=edges, unresolved=unresolved)


def _unstable_off_chain(rs, i, unstable=None, with_chain=False, covered=None):
    """(label k, branch, root) of every unstable root at grid row i that no chain band holds.

    With ``with_chain`` the chain roots k >= 1 are included too, as (k, "chain").

    Off-chain: roots of ``RootSet.mechanical`` with Re s > 0 and Im s > 0, labelled with
    their nearest spot number max(1, round(Im s)).  Real: the real strip-0 chain roots (never
    a structural s = 0) and real mechanical roots with Re s > 0; a complex strip-0 root of
    several tracks with Im s > 0 is labelled k = 1.  ``covered``: per spot number, how many
    chain bands cover this speed; then the roots the chain bands hold are left out, and a
    swapped chain root counted (:func:`stability.bands.roots_beside_chain_bands`).
    """
    out = []
    br = rs.branch_roots[i]
    unstable = rs.branch_unstable[i] if unstable is None else unstable[i]     # (kmax + 1, m)
    for j in np.flatnonzero(unstable[0]):
        z = complex(br[0, j])
        if z.imag == 0:
            out.append((0, "real", z))
        elif z.imag > 0:
            out.append((max(1, int(round(z.imag))), "chain", z))
    if with_chain:
        out += [(int(k), "chain", complex(br[k, j])) for k, j in zip(*np.nonzero(unstable)) if k > 0]
    off = []
    for z in np.atleast_1d(rs.mechanical[i]):
        if not np.isfinite(z) or not z.real > 0:
            continue
        if z.imag > 0:
            off.append((max(1, int(round(z.imag))), complex(z)))
        else:
            out.append((0, "real", complex(z)))
    if covered is not None and not with_chain:
        off = roots_beside_chain_bands(br, unstable, covered, off)
    return out + [(k, "off-chain", z) for k, z in off]


def _covered(chain_bands, v: float) -> dict:
    """Spot number -> how many chain bands cover speed v [km/h]."""
    out: dict = {}
    for b in chain_bands:
        if b.v_from <= v <= b.v_to:
            out[b.k] = out.get(b.k, 0) + 1
    return out


#: Speed steps (at most TRACK_STEPS, each at most TRACK_DV [km/h]) from the nearest known
#: root to a trial speed of a peak search: the root is followed, so it keeps its side of a
#: pole of K it passes close to.  A step is taken when it moves K's nearest pole by at most
#: a third of the pole's gap to the root's chain point and the step back returns to its
#: start (to FOLLOW_RTOL); else it is halved, at most FOLLOW_DEPTH times (where a root of a
#: light mode passes a chain root it moves 5e-4 in 0.03 km/h, 1e-6 from the other chain
#: root of its strip, to which one Newton solve jumps).
TRACK_STEPS = 8
TRACK_DV = 0.05
FOLLOW_DEPTH = 16
FOLLOW_RTOL = 1e-9
#: Trial speeds per step of the peak search on followed roots (cheap: Newton, not proofs),
#: so that a peak narrower than a fifteenth of a coarse grid's bracket is not missed.
TRACK_PEAK_GRID = 64


def track_root(batch: WearLoopBatch, z0: complex, speed: float, steps: int = 200,
               from_speed: float | None = None) -> complex | None:
    """The root near ``z0`` at ``speed``, by damped Newton on the characteristic function.

    With ``from_speed`` (the speed of ``z0`` [km/h]) a root nearer a pole of K than to its
    chain point j*round(Im s) is predicted to move with that pole, p/Omega (a root hugging
    an undamped or light mode keeps its offset from it; a chain root stays put).

    Not a certificate: the guide of a peak search, whose final root is certified by
    :func:`find_roots`.  One track: det A(s) (:meth:`WearLoopBatch.det_A`); several tracks
    of equal radii: det Z(s), Z = expm1(2*pi*s) I + N(s) (:theory:`tracks`), with
    d log det Z/ds = tr(Z^-1 Z').

    Parameters
    ----------
    batch : WearLoopBatch
        The system (scalar parameters).
    z0 : complex
        The start [1/rad]: a root at a nearby speed.
    speed : float
        Forward speed [km/h].
    steps : int
        Newton steps at most.
    from_speed : float, optional
        The speed of ``z0`` [km/h] (the predictor above).

    Returns
    -------
    complex or None
        The root [1/rad]; None where Newton did not converge or left the root's strip.
    """
    one = batch.at_speeds(np.array([float(speed)]))
    m = getattr(one, "m", 1)
    z = complex(z0)
    poles = _poles_in_s(one, speed)                       # K's poles in s [1/rad]
    if from_speed is not None and poles.size:
        before = _poles_in_s(one, from_speed)
        i, to_pole, to_chain = _what_z_hugs(before, z)
        if to_pole < to_chain:
            z += poles[i] - before[i]
    for _ in range(steps):
        if m > 1:
            N, dN = one.loop_matrix(z, float(speed))
            e = np.exp(TWO_PI * z)
            Z = np.expm1(TWO_PI * z) * np.eye(m) + N
            try:
                step = 1.0 / complex(np.trace(np.linalg.solve(Z, TWO_PI * e * np.eye(m) + dN)))
            except (np.linalg.LinAlgError, ZeroDivisionError):
                return None
        else:
            f, df = one.det_A(np.array([z]), np.array([0]))
            if not df[0]:
                return None
            step = complex(f[0] / df[0])
        if not np.isfinite(step):
            return None
        # damped: at most 0.05, and a third of the distance to K's nearest pole
        lim = min(0.05, np.min(np.abs(poles - z), initial=np.inf) / 3.0)
        step = step if abs(step) <= lim else lim * step / abs(step)
        z -= step
        if abs(z.imag - complex(z0).imag) > 0.5:
            return None
        if abs(step) <= 1e-13 * (1.0 + abs(z)):
            return z
    return None


def follow_root(batch: WearLoopBatch, z0: complex, v0: float, v1: float) -> complex | None:
    """The root ``z0`` at speed ``v0`` followed to speed ``v1`` [km/h] by continuation.

    At most :data:`TRACK_STEPS` steps of about :data:`TRACK_DV`, each by :func:`track_root`
    and checked by the step back (halved where that does not return, down to
    :data:`FOLLOW_DEPTH` halvings).  Not a certificate (a peak search's guide).

    Parameters
    ----------
    batch : WearLoopBatch
        The system (scalar parameters).
    z0 : complex
        The root at v0 [1/rad].
    v0, v1 : float
        Speeds [km/h].

    Returns
    -------
    complex or None
        The root at v1 [1/rad]; None where a step could not be checked.
    """
    nstep = int(min(TRACK_STEPS, max(1, math.ceil(abs(v1 - v0) / TRACK_DV))))
    pts = np.linspace(v0, v1, nstep + 1)
    z = complex(z0)
    for a, b in zip(pts[:-1], pts[1:]):
        z = _checked_step(batch, z, float(a), float(b), FOLLOW_DEPTH)
        if z is None:
            return None
    return z


def _poles_in_s(batch, speed):
    """K's poles p/Omega in the normalised s at ``speed`` [km/h] (Omega of track 1) [1/rad]."""
    return np.ravel(batch.physical_poles()) / (float(speed) * KMH / float(np.ravel(batch.radius)[0]))


def _what_z_hugs(poles, z):
    """The pole nearest z (its index), z's distance to it and to its chain point j*round(Im z)."""
    i = int(np.argmin(np.abs(poles - z)))
    return i, abs(z - poles[i]), abs(z - 1j * round(z.imag))


def _pole_shift(batch, z, a, b):
    """How far K's pole nearest z moves from speed a to b, over its gap to z's chain point.

    The gap is the larger of z's distances to that pole and to j*round(Im z): the distance
    between the two things a root can hug.  Where a pole passes a chain point the root
    turns from one to the other, and a step that moves the pole by more than a third of
    the gap can land on the root across.
    """
    pa = _poles_in_s(batch, a)
    if pa.size == 0:
        return 0.0
    i, to_pole, to_chain = _what_z_hugs(pa, z)
    return abs(_poles_in_s(batch, b)[i] - pa[i]) / max(to_pole, to_chain, 1e-300)


def _checked_step(batch, z, a, b, depth):
    """One continuation step a -> b [km/h] (:func:`track_root`), taken when it moves K's
    nearest pole by at most a third of its gap (:func:`_pole_shift`) and the step back
    returns to z (Newton did not go on to another root), else halved."""
    if depth > 0 and _pole_shift(batch, z, a, b) > 1.0 / 3.0:
        whole = None
    else:
        whole = track_root(batch, z, b, from_speed=a)
        back = None if whole is None else track_root(batch, whole, a, from_speed=b)
        if back is not None and abs(back - z) <= FOLLOW_RTOL * (1.0 + abs(z)):
            return whole
    if depth == 0:
        return None
    mid = 0.5 * (a + b)
    zm = _checked_step(batch, z, a, mid, depth - 1)
    return None if zm is None else _checked_step(batch, zm, mid, b, depth - 1)


def _off_chain_bands(batch, rs, V, kmax, sigma_min, with_chain=False, chain_bands=(), xtol=XTOL,
                     dps=DPS_DEFAULT, edges=None):
    """Bands of the unstable roots the wear chain does not hold (off-chain and real).

    Every unstable root that the proven count sees becomes part of a band, so that at every
    speed the bands with k >= 1 number ``rhp_upper``.  A band is a run of grid speeds with
    an unstable root of the same label (k, branch); where two such roots share a label the
    second forms a second layer.  Each edge between a grid speed with and one without the
    root is refined by :func:`~stability.bands.bisect_edges` on certified roots
    (:func:`find_roots` at the trial speeds) to ``xtol``; the peak by
    :func:`~stability.bands.peak_search` around the largest sample (as for the chain bands,
    but without the first-order seeds the chain has: a peak narrower than the grid step can
    be missed there, never its band).

    With ``with_chain`` (undamped mechanics of one track, where the chain's closed-form edges
    do not apply: a chain root at resonance leaves its branch) the chain roots' bands are
    built the same way, from the certified roots.

    With ``edges`` (the edge equations' speeds of every strip, :func:`chain_bands`, and a
    grid that holds a speed between any two consecutive ones, :func:`_with_interval_samples`)
    a bracket holding exactly one edge of its strip has that edge: every root crosses the
    imaginary axis at one of them, so no root needs to be solved there.  Other brackets are
    bisected.

    Returns
    -------
    bands : list of Band
    curves : dict k -> list of (V, growth per revolution, Im s) for the chart
        (with ``with_chain``: a dict branch -> such a dict)
    lost : list of (k, v_a, v_b)
        Edges known only to lie in [v_a, v_b] km/h: a trial speed's roots could not be proven.
    """
    unstable = rs.branch_unstable                  # the mask once, not once per speed
    cov = np.zeros(unstable.shape[:2], int)        # (nV, kmax + 1): chain bands covering V
    for b in chain_bands:
        cov[(V >= b.v_from) & (V <= b.v_to), b.k] += 1
    swap = (cov[:, 1:] != unstable[:, 1:].sum(axis=2)).any(axis=1)   # a chain root left its band
    rows = [_unstable_off_chain(rs, i, unstable, with_chain, _covered(chain_bands, V[i]) if swap[i] else None)
            for i in range(V.size)]
    labels = sorted({(k, br) for r in rows for k, br, _ in r})
    bands, curves = [], {}
    if not labels:
        return bands, curves, []

    def layer_roots(v):
        """Per trial speed v [km/h] (1-D): label -> its unstable roots, largest Re first; None
        where the trial speed's roots are not proven (failed)."""
        trial = find_roots(batch, np.asarray(v, float), kmax=kmax, sigma_min=sigma_min, dps=dps)
        out = []
        for i in range(trial.speeds.size):
            if trial.failed[i]:
                out.append(None)
                continue
            d: dict = {}
            for k, br, z in _unstable_off_chain(trial, i, with_chain=with_chain,
                                                covered=_covered(chain_bands, float(trial.speeds[i]))):
                d.setdefault((k, br), []).append(z)
            out.append({key: sorted(zs, key=lambda z: -z.real) for key, zs in d.items()})
        return out

    runs = []                                      # (label, layer, j0, j1)
    per_label = {}
    for label in labels:
        per = [sorted([z for kk, br, z in r if (kk, br) == label], key=lambda z: -z.real) for r in rows]
        per_label[label] = per
        n = np.array([len(p) for p in per])
        for layer in range(1, int(n.max()) + 1):
            runs += [(label, layer, j0, j1) for j0, j1 in true_runs(n >= layer)]
    # every closed edge at once, bisected on certified roots
    brk = [(n, side) for n, (_, _, j0, j1) in enumerate(runs)
           for side, ok in (("from", j0 > 0), ("to", j1 < V.size - 1)) if ok]
    v_out = np.array([V[runs[n][2] - 1] if side == "from" else V[runs[n][3] + 1] for n, side in brk], float)
    v_in = np.array([V[runs[n][2]] if side == "from" else V[runs[n][3]] for n, side in brk], float)

    def inside(v, idx):
        """The bracket's band still holds its layer's root at trial speeds v [km/h].

        Parameters
        ----------
        v : np.ndarray
            Trial speeds [km/h], one per live bracket.
        idx : np.ndarray of int
            The brackets they belong to.
        """
        found = layer_roots(v)
        out = np.zeros(len(idx), int)
        for i, b in enumerate(idx):
            n = brk[b][0]
            if found[i] is None:        # not proven there: the edge is only bracketed
                out[i] = -1
                continue
            zs = found[i].get(runs[n][0], ())
            out[i] = len(zs) >= runs[n][1]
            if out[i]:                  # a root of the band on the way: a candidate of its peak
                met[n].append((float(v[i]), zs[runs[n][1] - 1]))
        return out

    met = {n: [] for n in range(len(runs))}
    edge = np.zeros(len(brk))
    unknown = np.zeros(len(brk), bool)
    todo = []
    per_k = {}                     # spot number -> its edge speeds, every branch, once
    for (kk, _), xs in (edges or {}).items():
        per_k[kk] = np.union1d(per_k.get(kk, np.zeros(0)), np.ravel(np.asarray(xs, float)))
    for i, (n, _) in enumerate(brk):
        lo, hi = sorted((float(v_out[i]), float(v_in[i])))
        e = per_k.get(runs[n][0][0], np.zeros(0))
        cand = e[(e >= lo) & (e <= hi)]
        if cand.size == 1:
            edge[i] = cand[0]
        else:
            todo.append(i)
    if todo:
        sub = np.array(todo)
        edge[sub], unknown[sub] = bisect_edges(lambda v, idx: inside(v, sub[idx]), v_out[sub], v_in[sub],
                                               xtol)
    ends = {key: float(e) for key, e in zip(brk, edge)}
    lost = [(runs[n][0][0], float(min(a, b)), float(max(a, b)))
            for (n, _), a, b, u in zip(brk, v_out, v_in, unknown) if u]
    # the peaks: the largest of the grid samples and the bisection's roots inside the band,
    # refined by the peak search where it is interior
    vpk, zpk, refine, brackets = {}, {}, [], []
    for n, (label, layer, j0, j1) in enumerate(runs):
        pts = sorted([(float(V[i]), per_label[label][i][layer - 1]) for i in range(j0, j1 + 1)] + met[n],
                     key=lambda t: t[0])
        i = int(np.argmax([z.real for _, z in pts]))
        vpk[n], zpk[n] = pts[i]
        # the peak lies between the neighbours of the largest sample; at the run's first or
        # last sample the neighbour is the band's edge (the root on the axis): a band holding
        # one or two samples of a coarse grid is refined too, so its peak does not depend on it
        lo = pts[i - 1][0] if i > 0 else ends.get((n, "from"), float(V[j0]))
        hi = pts[i + 1][0] if i < len(pts) - 1 else ends.get((n, "to"), float(V[j1]))
        if hi > lo and (lo < pts[i][0] or pts[i][0] < hi):
            refine.append(n)
            brackets.append((lo, hi))
        met[n] = pts
    if refine:
        def f(v):
            """Re s of each band's layer root at trial speeds v (nb, n) [km/h], -inf where absent.

            Parameters
            ----------
            v : np.ndarray
                Trial speeds [km/h], one row per refined band.
            """
            out = np.full(v.shape, -np.inf)
            for r, n in enumerate(refine):
                for c, vv in enumerate(v[r]):
                    v0, z = min(met[n] + tracked[n], key=lambda t: abs(t[0] - vv))   # nearest known
                    z = follow_root(batch, z, v0, float(vv))
                    if z is not None:
                        out[r, c] = z.real
                        tracked[n].append((float(vv), z))
            return out

        tracked = {n: [] for n in refine}       # the search's roots: the next trial's starts

        a = np.array([x for x, _ in brackets], float)
        b = np.array([y for _, y in brackets], float)
        xs, fs = peak_search(f, a, b, n=TRACK_PEAK_GRID, xtol=xtol)
        for n, x, fx in zip(refine, xs, fs):
            if fx > zpk[n].real:        # the search's peak, its root certified there
                label, layer = runs[n][:2]
                found = layer_roots([x])[0]
                zs = [] if found is None else found.get(label, [])
                if len(zs) >= layer and zs[layer - 1].real > zpk[n].real:
                    zpk[n] = zs[layer - 1]
                    vpk[n] = float(x)
    for n, (label, layer, j0, j1) in enumerate(runs):
        k, branch = label
        v_from = ends.get((n, "from"), float(V[j0]))
        v_to = ends.get((n, "to"), float(V[j1]))
        zm = zpk[n]
        mode = mode_of(batch.root_mode(zm, vpk[n]))
        bands.append(Band(k=k, v_from=v_from, v_to=v_to, open_from=j0 == 0, open_to=j1 == V.size - 1,
                          max_growth_per_rev=float(np.expm1(TWO_PI * zm.real)), v_max_growth=vpk[n],
                          max_re=float(zm.real), branch=branch,
                          branch_index=0 if branch == "off-chain" else 1, mode=mode, s_peak=zm,
                          spots=tuple(float(x) for x in zm.imag * np.ravel(batch.rho))))
        if k >= 1:
            pts = sorted(met[n] + [(vpk[n], zm)], key=lambda t: t[0])
            vb = np.array([v_from] + [t[0] for t in pts] + [v_to])
            zb = np.array([complex(0.0, pts[0][1].imag)] + [t[1] for t in pts]
                          + [complex(0.0, pts[-1][1].imag)])
            target = curves.setdefault(branch, {}) if with_chain else curves
            target.setdefault(k, []).append((vb, np.expm1(TWO_PI * np.maximum(zb.real, 0.0)), zb.imag))
    return bands, curves, lost


@dataclass
class SetBands:
    """The bands of one parameter set on a speed grid (:func:`set_bands`).

    Attributes
    ----------
    bands : list of Band
        Every unstable root's band (chain, off-chain, real), sorted by (k, v_from, branch).
    curves : dict
        (k, branch) -> growth curves of the chain bands, for the plot.
    off_chain_curves : dict
        k -> growth curves of the off-chain bands, for the plot.
    unresolved : list of tuple
        (k, v_a, v_b) [km/h]: intervals where the chain band search lost the root.
    """

    bands: list
    curves: dict
    off_chain_curves: dict
    unresolved: list


def set_bands(batch: WearLoopBatch, rs, V: np.ndarray, kmax: int, sigma_min: float = -0.05,
              xtol: float = XTOL, dps: int = DPS_DEFAULT, **chain_options) -> SetBands:
    """The one band rule: every band of one parameter set from its roots on a speed grid.

    Chain bands with exact edges (:func:`chain_bands`; with unequal radii by
    bisection of the certified roots, :func:`stability.tracks_unequal.column_bands`),
    off-chain and real bands from the certified roots, and, for undamped mechanics of one
    track (where the chain's closed-form edges do not apply), every band from the certified
    roots.  :func:`stability_map`, :func:`stability.population.design_sweep` and the charts
    all call it.

    Parameters
    ----------
    batch : WearLoopBatch
        The system of one parameter set (scalar parameters) at the grid speeds.
    rs : RootSet
        Its roots at the grid speeds ``V`` (flat, one row per speed).
    V : np.ndarray
        The speed grid [km/h], ascending.
    kmax : int
        Highest spot number [-].
    sigma_min : float
        Left edge of the root region [1/rad] (for the roots at trial speeds).
    xtol : float
        Tolerance of the bisected edges and the peak speeds [km/h].
    dps : int
        mpmath digits of the roots at trial speeds.
    **chain_options
        Passed to :func:`chain_bands` (e.g. ``curve_points``).

    Returns
    -------
    SetBands
    """
    if not batch.equal_radii:
        from .tracks_unequal import column_bands
        found = column_bands(batch, rs, V, kmax, xtol=xtol)
        return SetBands(bands=found.bands, curves=found.curves, off_chain_curves={},
                        unresolved=list(found.unresolved))
    found = chain_bands(batch, float(V[0]), float(V[-1]), kmax, xtol=xtol, **chain_options)
    # every root that crosses the imaginary axis does it at one of the edge equations' speeds
    # (the chain's and a root's near a pole of K alike): a root found unstable between two
    # consecutive edges is unstable between them, so one certified sample in every interval
    # between edges leaves no band of a root off the chain to miss, however coarse the grid
    Vx, rsx = _with_interval_samples(batch, rs, V, found.edges, kmax, sigma_min, dps, xtol)
    more, more_curves, lost = _off_chain_bands(batch, rsx, Vx, kmax, sigma_min, chain_bands=found.bands,
                                               xtol=xtol, dps=dps, edges=found.edges)
    curves = found.curves
    bands = sorted(found.bands + more, key=lambda b: (b.k, b.v_from, b.branch_index))
    return SetBands(bands=bands, curves=curves, off_chain_curves=more_curves,
                    unresolved=list(found.unresolved) + lost)


def _with_interval_samples(batch, rs, V, edges: dict, kmax: int, sigma_min: float, dps: int,
                           xtol: float = XTOL):
    """The grid with one more certified speed in every interval between consecutive edges that
    holds no grid speed, and the roots there (the rows sorted by speed).

    Edges closer than ``xtol`` are one: the edges are known to xtol, and a speed between two
    of them (two branches crossing the axis together, as the two axles' symmetric pair on
    one rail does) has its roots on the axis within rounding, where no disc is provable.

    Parameters
    ----------
    batch : WearLoopBatch
        The system (equal radii).
    rs : RootSet
        The roots at the grid speeds ``V``.
    V : np.ndarray
        The grid [km/h], ascending.
    edges : dict
        (k, branch) -> edge speeds [km/h] of the edge equations (:func:`chain_bands`).
    kmax : int
        Highest spot number.
    sigma_min : float
        Left edge of the root region [1/rad].
    dps : int
        mpmath digits.
    xtol : float
        Tolerance of the edges [km/h].

    Returns
    -------
    V : np.ndarray
        The speeds [km/h], ascending.
    rs : RootSet
        Their roots.
    """
    e = np.unique(np.concatenate([np.asarray(x, float) for x in edges.values()] + [np.zeros(0)]))
    e = e[(e > V[0]) & (e < V[-1])]
    if e.size == 0:
        return V, rs
    e = e[np.concatenate([[True], np.diff(e) > xtol])]
    pts = np.concatenate([[V[0]], e, [V[-1]]])
    lo, hi = pts[:-1], pts[1:]
    has = np.searchsorted(V, hi, side="left") > np.searchsorted(V, lo, side="right")
    new = 0.5 * (lo + hi)[~has]
    new = new[(hi - lo)[~has] > 0]
    if new.size == 0:
        return V, rs
    extra = find_roots(batch, new, kmax=kmax, sigma_min=sigma_min, dps=dps)
    allr = concat_rootsets([rs, extra])
    order = np.argsort(np.concatenate([V, new]), kind="stable")
    kw = {name: getattr(allr, name)[order] for name in allr.batch_fields()}
    inv = np.empty(order.size, int)
    inv[order] = np.arange(order.size)
    remap = lambda d: {(int(inv[key[0]]),): v for key, v in d.items()}
    from dataclasses import replace
    merged = replace(allr, **kw, failures=remap(allr.failures), notes=remap(allr.notes))
    return np.concatenate([V, new])[order], merged


def band_mismatches(bands: list, V: np.ndarray, rs) -> list:
    """Grid speeds [km/h] where the bands and the proven root counts disagree.

    At every speed the bands with k >= 1 must number rhp_upper and the real bands
    rhp_real (:theory:`conventions`); rows that failed their own check are left out.

    Parameters
    ----------
    bands : list of Band
        The bands of one parameter set (:func:`set_bands`).
    V : np.ndarray
        The speed grid [km/h].
    rs : RootSet
        The roots at ``V`` (one row per speed).

    Returns
    -------
    list of float
        The speeds [km/h] that disagree.
    """
    V = np.asarray(V, dtype=float)
    upper = np.zeros(V.size, int)              # bands covering each speed, k >= 1 and k = 0
    real = np.zeros(V.size, int)
    for b in bands:
        inside = (b.v_from <= V) & (V <= b.v_to)
        if b.k == 0:
            real += inside
        else:
            upper += inside
    checked = ~np.asarray(rs.failed, bool) & (np.asarray(rs.rhp_upper) >= 0)
    bad = checked & ((upper != rs.rhp_upper) | (real != rs.rhp_real))
    return [float(v) for v in V[bad]]
