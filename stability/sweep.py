"""Velocity sweeps: the stability map, exact unstable bands, and Sueoka's chart.

For every speed of the grid the roots come from :func:`stability.roots.find_roots`
(certified, with proven counts), all from one
:class:`~stability.characteristic.WearLoopBatch` built once and rescaled to each
speed chunk.  The **unstable bands** are located exactly by
:func:`stability.bands.chain_bands`: band edges solved for (omega, V) directly from
the speed-independent unit crossings of |mu(j*W)|, so no band is missed however
coarse ``dv`` is, and the peak growth by golden-section search on the exact roots.

Growth per revolution is e^(2*pi*Re s) - 1; per 1000 km it is
(1 + growth)^(1e6/(2*pi*r)).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
import math

import numpy as np

from .bands import Band, BandSearch, chain_bands, roots_beside_chain_bands, true_runs
from .characteristic import TWO_PI, WearLoopBatch
from .errors import ParameterError
from .progress import Progress
from .roots import UNDAMPED_TOL, find_roots
from .rootset import RootSet, concat_rootsets
from .results import ResultMixin

__all__ = ["Band", "StabilityMap", "stability_map", "speed_grid", "check_sweep_arguments"]

EDGE_XTOL = 1e-7      # km/h: bisection tolerance of the off-chain band edges


@dataclass
class StabilityMap(ResultMixin):
    """Result of :func:`stability_map`.

    Attributes
    ----------
    velocities : ndarray (nV,)
        Grid speeds [km/h].
    k : ndarray (kmax,)
        Spot numbers 1..kmax.
    roots : ndarray complex (nV, kmax)
        Wear-chain roots s_k at each grid speed (normalised s).
    certified : ndarray bool (nV, kmax)
    real_root : ndarray (nV,)
        The real (k = 0) root; 0 for the quarter car (structural, neutral).
    rhp_upper, rhp_real : ndarray int (nV,)
        Argument-principle counts (:theory:`conventions`, K = kmax + 0.5).
    failed_velocities : list of float
        Grid speeds whose completeness check failed; ``failures`` says why.
    bands : list of Band
        Exact unstable intervals with their peak growth.
    rootset : RootSet
        Everything :func:`find_roots` returned for the grid.
    """

    model: object
    velocities: np.ndarray
    k: np.ndarray
    roots: np.ndarray
    certified: np.ndarray
    real_root: np.ndarray
    rhp_upper: np.ndarray
    rhp_real: np.ndarray
    failed_velocities: list
    failures: dict
    bands: list
    rootset: RootSet
    band_curves: dict = field(default_factory=dict)   # k -> list of (V array, growth array)
    off_chain_curves: dict = field(default_factory=dict)   # the same for roots off the chain

    @property
    def converged(self) -> bool:
        """True when no speed failed and every root's sign is proven."""
        return not self.failed_velocities and self.uncertified == 0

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
        """Grid speeds [km/h] where the bands and the argument-principle counts disagree.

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
        """Growth per revolution e^(2*pi*Re s_k) - 1 [-] of each chain root, (nV, kmax)."""
        return np.expm1(TWO_PI * self.roots.real)

    def bands_table(self) -> str:
        """Plain-text table of the unstable bands."""
        r = float(self.model.r)
        head = (f"{'k':>3}  {'from [km/h]':>14}  {'to [km/h]':>14}  {'peak growth/rev':>16}  "
                f"{'at [km/h]':>10}  {'growth/1000 km':>14}")
        off = any(b.branch != "chain" for b in self.bands)
        if off:
            head += "  root"
        shares = self.law_shares()
        if shares is not None:
            head += "  Veen share  Sueoka share"
        lines = [head, "-" * len(head)]
        for i, b in enumerate(self.bands):
            lo = ("<" if b.open_from else " ") + f"{b.v_from:13.6f}"
            hi = (">" if b.open_to else " ") + f"{b.v_to:13.6f}"
            lines.append(f"{b.k:3d}  {lo}  {hi}  {b.max_growth_per_rev:16.4e}  "
                         f"{b.v_max_growth:10.3f}  {b.growth_per_1000km(r):14.4g}"
                         + (f"  {b.branch}" if off else "")
                         + ("" if shares is None else "  " + (
                             f"{shares[i]['veen']:10.4f}  {shares[i]['sueoka']:12.4f}"
                             if shares[i] else f"{'-':>10}  {'-':>12}")))
        if not self.bands:
            lines.append("no unstable band in this speed range")
        from .calibration import GROWTH_DEFINITION, wear_rate_text
        lines += [GROWTH_DEFINITION, wear_rate_text(self.model)]
        return "\n".join(lines)

    def bands_csv(self) -> str:
        """The unstable bands as CSV (one header line; speeds [km/h], growth [-]).

        Returns
        -------
        str
            Columns k, branch, v_from_kmh, v_to_kmh, open_from, open_to,
            peak_growth_per_rev, v_peak_kmh, growth_per_1000km (definition:
            :data:`stability.calibration.GROWTH_DEFINITION`).
        """
        r = float(self.model.r)
        rows = ["k,branch,v_from_kmh,v_to_kmh,open_from,open_to,peak_growth_per_rev,v_peak_kmh,"
                "growth_per_1000km"]
        for b in self.bands:
            rows.append(f"{b.k},{b.branch},{b.v_from!r},{b.v_to!r},{int(b.open_from)},"
                        f"{int(b.open_to)},{b.max_growth_per_rev!r},{b.v_max_growth!r},"
                        f"{b.growth_per_1000km(r)!r}")
        return "\n".join(rows) + "\n"

    def __repr__(self) -> str:
        v = self.velocities
        bands = ", ".join(f"k={b.k} {b.v_from:.3f}-{b.v_to:.3f}" for b in self.bands[:6])
        more = f", +{len(self.bands) - 6} more" if len(self.bands) > 6 else ""
        return (f"StabilityMap({self.model.kind} '{getattr(self.model, 'name', '')}', "
                f"{v.size} speeds {v[0]:g}..{v[-1]:g} km/h, k = 1..{int(self.k[-1])}, "
                f"{len(self.bands)} band(s) [{bands}{more}], "
                f"{len(self.failed_velocities)} failed, {self.uncertified} uncertified)")

    def to_dict(self) -> dict:
        """The JSON contract of the ``stability-map`` command."""
        from .calibration import calibration_json
        fin = lambda a: [[float(x) for x in row] for row in a]
        return {
            "model": self.model.kind,
            "parameters": self.model.parameters(),
            "cwear": float(self.model.cwear),
            "kappa": float(self.model.kappa),
            "velocities_kmh": [float(v) for v in self.velocities],
            "k": [int(x) for x in self.k],
            "roots": {"real": fin(self.roots.real), "imag": fin(self.roots.imag),
                      "certified": [[bool(x) for x in row] for row in self.certified]},
            "real_root": [float(x) for x in self.real_root],
            "rhp_upper": [int(x) for x in self.rhp_upper],
            "rhp_real": [int(x) for x in self.rhp_real],
            "failed_velocities": [float(v) for v in self.failed_velocities],
            "failures": [{"speed_kmh": float(v), "reasons": self.failures[v]}
                         for v in self.failed_velocities],
            "uncertified": int(self.uncertified),
            "notes": [{"speed_kmh": float(self.velocities[i[0]]), "notes": v}
                      for i, v in sorted(self.rootset.notes.items())],
            "bands": self._band_dicts(),
            "calibration": calibration_json(self.model),
        }

    def law_shares(self) -> list | None:
        """Each band's share of each wear law in its peak growth (combined law, :theory:`wear-laws`).

        Returns
        -------
        list of dict or None
            Per band ``{"veen": .., "sueoka": ..}`` [-] (None for an off-chain band),
            from :func:`stability.wear.band_law_shares`; None unless ``wear_law`` is
            "combined".
        """
        if getattr(self.model, "wear_law", "veen") != "combined":
            return None
        return self._law_shares

    @cached_property
    def _law_shares(self) -> list:
        from .wear import band_law_shares
        return band_law_shares(self.model, self.bands)

    def _band_dicts(self) -> list:
        """The bands for JSON; with the combined law each has ``law_share``."""
        r = float(self.model.r)
        out = [dict(b.as_dict(), growth_per_1000km=b.growth_per_1000km(r)) for b in self.bands]
        shares = self.law_shares()
        if shares is not None:
            for d, sh in zip(out, shares):
                d["law_share"] = sh
        return out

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
                  chunk: int = 200, force: bool = False) -> StabilityMap:
    """Sweep speeds, certify the roots and locate the unstable bands exactly.

    Parameters
    ----------
    model : TyreModel or QuarterCarModel (scalar parameters)
    vmin, vmax : float
        Speed range [km/h], 0 < vmin < vmax.
    dv : float
        Grid step [km/h]; bands are located exactly whatever the grid.
    kmax : int
        Highest spot number, an integer 1 .. 200.
    sigma_min : float
        Left edge of the root region (normalised s).
    progress : bool, optional
        Progress bar on stderr; default: only when stderr is a terminal.
    chunk : int
        Speeds per batch of the root finder [-] (memory against vectorisation).
    force : bool
        Go on even when the work is estimated above the budget (:mod:`stability.budget`).

    Returns
    -------
    StabilityMap
        Roots, counts and exact bands at every grid speed.

    Raises
    ------
    ParameterError
        Bad speed range, step or kmax (named), or array-valued parameters.
    WorkBudgetError
        The map is estimated above :data:`~stability.budget.WORK_BUDGET_S` or
        :data:`~stability.budget.MEMORY_BUDGET_BYTES` and not ``force``.
    """
    check_sweep_arguments(vmin, vmax, dv, kmax)
    if hasattr(model, "radii"):               # several wear tracks (docs/theory/tracks.rst)
        from .tracks_bands import track_map
        return track_map(model, vmin, vmax, dv=dv, kmax=kmax, progress=progress, force=force)
    if model.shape != ():
        raise ParameterError("stability_map needs scalar parameters; use the design-study sweep "
                         "for parameter arrays")
    from .budget import check_work, map_work
    check_work(map_work(model, float(vmin), float(vmax), float(dv), int(kmax)), force)
    kmax = int(kmax)
    V = speed_grid(float(vmin), float(vmax), float(dv))
    bar = Progress(V.size + 1, "stability map", enabled=progress)
    sysm = WearLoopBatch(model, V)            # built once: every later evaluation rescales it
    parts = []
    try:
        for i in range(0, V.size, chunk):
            parts.append(find_roots(sysm, V[i:i + chunk], kmax=kmax, sigma_min=sigma_min))
            bar.update(min(chunk, V.size - i))
        rs = concat_rootsets(parts)
        failed = [float(V[i]) for i in np.flatnonzero(rs.failed)]
        failures = {float(V[i[0]]): msgs for i, msgs in rs.messages.items() if rs.failed[i[0]]}
        found = set_bands(sysm, rs, V, kmax, sigma_min)
        for k, a, b in found.unresolved:      # never silent: the interval is a failure
            v = float(V[np.argmin(np.abs(V - 0.5 * (a + b)))])
            failures.setdefault(v, []).append(
                f"band search: Newton's method lost the k = {k} root between {a:.6f} and "
                f"{b:.6f} km/h (a mode at resonance?); its stability there is not decided")
            if v not in failed:
                failed.append(v)
        failed.sort()
        bar.update(1)
    finally:
        bar.close()
    bands, curves, more_curves = found.bands, found.curves, found.off_chain_curves
    real_root = rs.chain[:, 0].real.copy()
    result = StabilityMap(model=model, velocities=V, k=np.arange(1, kmax + 1),
                          roots=rs.chain[:, 1:], certified=rs.chain_certified[:, 1:],
                          real_root=real_root, rhp_upper=rs.rhp_upper, rhp_real=rs.rhp_real,
                          failed_velocities=failed, failures=failures, bands=bands, rootset=rs,
                          band_curves=curves, off_chain_curves=more_curves)
    # one rule for the whole table: a disagreement with the counts is a failure, never silent
    for v in result.band_mismatches():
        failures.setdefault(v, []).append(
            "the unstable bands and the proven root counts disagree at this speed")
        if v not in failed:
            failed.append(v)
    failed.sort()
    return result


def _unstable_off_chain(rs, i, unstable=None, with_chain=False, covered=None):
    """(label k, branch, root) of every unstable root at grid row i that is not on the chain.

    With ``with_chain`` the chain roots k >= 1 are included too, as (k, "chain").

    Off-chain: roots of ``RootSet.mechanical`` with Re s > 0 and Im s > 0, labelled with
    their nearest spot number max(1, round(Im s)).  Real: the real chain root (k = 0;
    never the quarter car's structural s = 0) and real mechanical roots with Re s > 0.
    ``covered``: the spot numbers whose chain band covers this speed; then the roots the
    chain bands hold are left out, and a swapped chain root counted
    (:func:`stability.bands.roots_beside_chain_bands`).
    """
    out = []
    unstable = rs.unstable[i] if unstable is None else unstable[i]     # the mask of this row
    if unstable[0]:
        out.append((0, "real", complex(rs.chain[i, 0])))
    if with_chain:
        out += [(int(k), "chain", complex(rs.chain[i, k])) for k in np.flatnonzero(unstable) if k > 0]
    off = []
    for z in np.atleast_1d(rs.mechanical[i]):
        if not np.isfinite(z) or not z.real > 0:
            continue
        if z.imag > 0:
            off.append((max(1, int(round(z.imag))), complex(z)))
        else:
            out.append((0, "real", complex(z)))
    if covered is not None and not with_chain:
        off = roots_beside_chain_bands(rs.chain[i], unstable, covered, off)
    return out + [(k, "off-chain", z) for k, z in off]


def _off_chain_bands(sysm, rs, V, kmax, sigma_min, with_chain=False, chain_bands=()):
    """Bands of the unstable roots the wear chain does not hold (off-chain and real).

    Every unstable root that the argument-principle count sees becomes part of a
    band, so that at every speed the bands with k >= 1 number ``rhp_upper``.  A
    band is a run of grid speeds with an unstable root of the same label (k,
    branch); where two such roots share a label the second forms a second layer.
    Each edge between a grid speed with and one without the root is refined by
    bisection on certified roots (:func:`find_roots` at the trial speed) to
    ``EDGE_XTOL``; the peak growth is refined by bounded maximisation around the
    largest sample (as for the chain bands, but without the first-order seeds the
    chain has: a peak narrower than the grid step can be missed there, never its
    band).

    With ``with_chain`` (undamped mechanics, where the chain's closed-form edges do not
    apply: a chain root at resonance leaves its branch) the chain roots' bands are built
    the same way, from the certified roots.

    Returns
    -------
    bands : list of Band
    curves : dict k -> list of (V, growth per revolution, Im s) for the chart
        (with ``with_chain``: a dict branch -> such a dict)
    """
    unstable = rs.unstable                         # the mask once, not once per speed
    covered = lambda v: {b.k for b in chain_bands if b.v_from <= v <= b.v_to}
    cov = np.zeros(unstable.shape, bool)           # (nV, kmax + 1): a chain band covers V
    for b in chain_bands:
        cov[(V >= b.v_from) & (V <= b.v_to), b.k] = True
    swap = (cov[:, 1:] != unstable[:, 1:]).any(axis=1)   # rows where a chain root left its band
    rows = [_unstable_off_chain(rs, i, unstable, with_chain, covered(V[i]) if swap[i] else None)
            for i in range(V.size)]
    labels = sorted({(k, br) for r in rows for k, br, _ in r})
    bands, curves = [], {}
    if not labels:
        return bands, curves

    def count_at(v, label):
        """Unstable roots with this label at speed v [km/h], their largest Re [1/rad], the roots.

        Parameters
        ----------
        v : float
            Speed [km/h].
        label : tuple
            (k, branch) of the band.
        """
        trial = find_roots(sysm, float(v), kmax=kmax, sigma_min=sigma_min)
        here = [z for k, br, z in _unstable_off_chain(_row0(trial), 0, with_chain=with_chain,
                                                      covered=covered(v))
                if (k, br) == label]
        return len(here), max((z.real for z in here), default=-math.inf), here

    for label in labels:
        k, branch = label
        per = [[z for kk, br, z in r if (kk, br) == label] for r in rows]
        n = np.array([len(p) for p in per])
        for layer in range(1, int(n.max()) + 1):
            present = n >= layer
            for j0, j1 in true_runs(present):
                pts = [(float(V[i]), sorted(per[i], key=lambda z: -z.real)[layer - 1])
                       for i in range(j0, j1 + 1)]
                v_from, open_from = float(V[0]), True
                if j0 > 0:
                    v_from, extra = _bisect_edge(lambda v: count_at(v, label), layer,
                                                 float(V[j0 - 1]), float(V[j0]))
                    pts += extra
                    open_from = False
                v_to, open_to = float(V[-1]), True
                if j1 < V.size - 1:
                    v_to, extra = _bisect_edge(lambda v: count_at(v, label), layer,
                                               float(V[j1 + 1]), float(V[j1]))
                    pts += extra
                    open_to = False
                pts.sort(key=lambda t: t[0])
                if layer == 1:
                    pts += _refine_peak(lambda v: count_at(v, label), pts)
                    pts.sort(key=lambda t: t[0])
                vm, zm = max(pts, key=lambda t: t[1].real)
                bands.append(Band(k=k, v_from=v_from, v_to=v_to, open_from=open_from,
                                  open_to=open_to, max_growth_per_rev=float(np.expm1(TWO_PI * zm.real)),
                                  v_max_growth=vm, max_re=float(zm.real), branch=branch))
                if k >= 1:
                    vb = np.array([t[0] for t in pts])
                    zb = np.array([t[1] for t in pts])
                    target = curves.setdefault(branch, {}) if with_chain else curves
                    target.setdefault(k, []).append(
                        (vb, np.expm1(TWO_PI * np.maximum(zb.real, 0.0)), zb.imag))
    return bands, curves


def _refine_peak(count_at, pts):
    """Bounded maximisation of Re s of the band's root around its largest sample.

    Returns the (speed, root) found if it is larger than every sample (an interior
    maximum), else nothing.  Trial speeds use certified roots (:func:`find_roots`).
    """
    j = max(range(len(pts)), key=lambda i: pts[i][1].real)
    if j == 0 or j == len(pts) - 1:
        return []                   # the largest value is at an end: no interior peak known
    best = {}

    def minus_re(v):
        """-Re s of the band's root (inf where it is absent).

        Parameters
        ----------
        v : float
            Speed [km/h].
        """
        n, re, here = count_at(v)
        if n:
            best[v] = max(here, key=lambda z: z.real)
        return -re if n else math.inf

    from scipy.optimize import minimize_scalar     # only where an off-chain band exists

    res = minimize_scalar(minus_re, bounds=(pts[j - 1][0], pts[j + 1][0]), method="bounded",
                          options={"xatol": EDGE_XTOL})
    if res.x in best and best[res.x].real > pts[j][1].real:
        return [(float(res.x), best[res.x])]
    return []


def _row0(rs):
    """A one-speed RootSet viewed as a batch of one row (for _unstable_off_chain)."""
    if rs.chain.ndim == 2:
        return rs
    from dataclasses import replace
    return replace(rs, chain=rs.chain[None], mechanical=rs.mechanical[None],
                   speeds=np.atleast_1d(rs.speeds))


def _bisect_edge(count_at, layer, v_out, v_in):
    """Speed [km/h] between v_out (root absent) and v_in (present) where the root appears.

    Bisection on the certified roots to ``EDGE_XTOL``; returns the edge and the
    (speed, root) pairs met inside the band on the way.
    """
    inside = []
    while abs(v_in - v_out) > EDGE_XTOL:
        mid = 0.5 * (v_in + v_out)
        n, _, here = count_at(mid)
        if n >= layer:
            v_in = mid
            inside.append((mid, sorted(here, key=lambda z: -z.real)[layer - 1]))
        else:
            v_out = mid
    return 0.5 * (v_in + v_out), inside


@dataclass
class SetBands:
    """The bands of one parameter set on a speed grid (:func:`set_bands`).

    Attributes
    ----------
    bands : list of Band
        Every unstable root's band (chain, off-chain, real), sorted by (k, v_from).
    curves : dict
        k -> growth curves of the chain bands, for the plot.
    off_chain_curves : dict
        k -> growth curves of the off-chain bands, for the plot.
    unresolved : list of tuple
        (k, v_a, v_b) [km/h]: intervals where the chain band search lost the root.
    """

    bands: list
    curves: dict
    off_chain_curves: dict
    unresolved: list


def set_bands(sysm: WearLoopBatch, rs, V: np.ndarray, kmax: int, sigma_min: float = -0.05,
              **chain_options) -> SetBands:
    """The one band rule: every band of one parameter set from its roots on a speed grid.

    Chain bands with exact edges (:func:`stability.bands.chain_bands`), off-chain and
    real bands from the certified roots, and, for undamped mechanics (where the
    chain's closed-form edges do not apply), every band from the certified roots.
    :func:`stability_map` and :func:`stability.population.design_sweep` both call it.

    Parameters
    ----------
    sysm : WearLoopBatch
        The system of one parameter set (scalar parameters) at the grid speeds.
    rs : RootSet
        Its roots at the grid speeds ``V`` (flat, one row per speed).
    V : np.ndarray
        The speed grid [km/h], ascending.
    kmax : int
        Highest spot number [-].
    sigma_min : float
        Left edge of the root region [1/rad] (for the roots at trial speeds).
    **chain_options
        Passed to :func:`~stability.bands.chain_bands` (e.g. ``curve_points``).

    Returns
    -------
    SetBands
    """
    undamped = undamped_mechanics(sysm)
    found = (chain_bands(sysm, float(V[0]), float(V[-1]), kmax, grid=V, re_grid=rs.chain[:, 1:].real,
                         **chain_options)
             if not undamped else BandSearch(bands=[], curves={}, edges={}))
    more, more_curves = _off_chain_bands(sysm, rs, V, kmax, sigma_min, with_chain=undamped,
                                         chain_bands=found.bands)
    curves = found.curves
    if undamped:                                # every band from the certified roots
        curves = more_curves.get("chain", {})
        more_curves = more_curves.get("off-chain", {})
    bands = sorted(found.bands + more, key=lambda b: (b.k, b.v_from))
    return SetBands(bands=bands, curves=curves, off_chain_curves=more_curves,
                    unresolved=list(found.unresolved))


def undamped_mechanics(model) -> bool:
    """Whether a model (or a system) has a mechanical pole on the imaginary axis (an undamped mode).

    Its bands then all come from the certified roots (:func:`set_bands`), by bisection
    at trial speeds, which costs far more than the closed-form chain edges.

    Parameters
    ----------
    model : model or WearLoopBatch
        Any model (scalar or array parameters) or its system.

    Returns
    -------
    bool
        True if some pole p has ``|Re p| <= UNDAMPED_TOL * |p|``.
    """
    sysm = model if isinstance(model, WearLoopBatch) else WearLoopBatch(model, 100.0)
    poles = np.ravel(sysm.physical_poles())
    return bool(np.any(np.abs(poles.real) <= UNDAMPED_TOL * np.abs(poles)))


def band_mismatches(bands: list, V: np.ndarray, rs) -> list:
    """Grid speeds [km/h] where the bands and the argument-principle counts disagree.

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
