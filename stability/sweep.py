"""Velocity sweeps: the stability map, exact unstable bands, and Sueoka's chart.

For every speed of the grid the roots come from :func:`stability.roots.find_roots`
(certified, with argument-principle counts).  The **unstable bands** are then
located exactly along each wear-chain branch s_k(V):

* candidate speeds are added where the first-order theory puts a maximum of
  Re s_k or a crossing of Re s_k = 0: the per-revolution multiplier in physical
  frequency, |mu(j*w)|, does not depend on speed, so its maxima and its unit
  crossings w* map to V = 3.6*r*w*/k for every k.  This is what makes the map
  independent of the grid: no band is missed however coarse ``dv`` is;
* every local maximum of Re s_k(V) on the merged grid is refined by bounded
  scalar maximisation (exact roots, Newton's method at each trial speed);
* every sign change of Re s_k(V) is located by Brent's method on the exact root
  to 1e-7 km/h.

Growth per revolution is e^(2*pi*Re s) - 1; per 1000 km it is
(1 + growth)^(1e6/(2*pi*r)).
"""
from __future__ import annotations

from dataclasses import dataclass, field
import math

import numpy as np
from scipy.optimize import brentq, minimize_scalar

from .characteristic import TWO_PI, DelaySystem, polyval
from .progress import Progress
from .roots import RootSet, chain_root, concat_rootsets, find_roots

KMAX_LIMIT = 100
EDGE_XTOL = 1e-7      # km/h


#: Branches a band can lie on: the wear chain s_k ~ j*k, a root off the chain
#: (RootSet.mechanical: a lightly damped mechanical mode driven unstable), or a
#: real root (k = 0).
BRANCHES = ("chain", "off-chain", "real")


@dataclass
class Band:
    """Speed interval where a root with about k spots is unstable (Re s > 0).

    ``branch`` says which root: "chain" (the wear-chain root s_k), "off-chain"
    (a root of ``RootSet.mechanical``; k is its nearest spot number round(Im s) >= 1)
    or "real" (a real root, k = 0).  Bands with k >= 1 at a speed number
    ``rhp_upper`` there, real bands ``rhp_real``.
    """

    k: int
    v_from: float            # km/h
    v_to: float              # km/h
    open_from: bool          # the band continues below vmin
    open_to: bool            # the band continues above vmax
    max_growth_per_rev: float
    v_max_growth: float      # km/h
    max_re: float            # Re s_k at the peak [per radian]
    branch: str = "chain"

    def growth_per_1000km(self, r: float) -> float:
        """Amplitude factor gained over 1000 km at the peak, minus 1 [-] (inf past 1e308)."""
        revs = 1e6 / (2 * math.pi * r)
        exponent = revs * math.log1p(self.max_growth_per_rev)
        return math.expm1(exponent) if exponent < 709.0 else math.inf

    def as_dict(self) -> dict:
        return {"k": self.k, "branch": self.branch, "v_from": self.v_from, "v_to": self.v_to,
                "open_from": self.open_from, "open_to": self.open_to,
                "max_growth_per_rev": self.max_growth_per_rev, "v_max_growth": self.v_max_growth}


@dataclass
class StabilityMap:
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
        Argument-principle counts (MODEL.md section 0, K = kmax + 0.5).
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
        return not self.failed_velocities and self.uncertified == 0

    def bands_at(self, v: float, real: bool = False) -> int:
        """Number of bands covering speed ``v`` [km/h]: k >= 1 (or the real ones)."""
        return sum(1 for b in self.bands if (b.k == 0) == real and b.v_from <= v <= b.v_to)

    def band_mismatches(self) -> list:
        """Grid speeds [km/h] where the bands and the argument-principle counts disagree.

        At every speed the bands with k >= 1 must number rhp_upper and the real bands
        rhp_real (MODEL.md section 0); rows that failed their own check are left out.
        """
        bad = []
        for i, v in enumerate(self.velocities):
            if self.rootset.failed[i] or self.rhp_upper[i] < 0:
                continue
            if (self.bands_at(v) != self.rhp_upper[i]
                    or self.bands_at(v, real=True) != self.rhp_real[i]):
                bad.append(float(v))
        return bad

    @property
    def uncertified(self) -> int:
        return self.rootset.uncertified

    @property
    def growth_per_rev(self):
        return np.expm1(TWO_PI * self.roots.real)

    def bands_table(self) -> str:
        """Plain-text table of the unstable bands."""
        r = float(self.model.r)
        head = (f"{'k':>3}  {'from [km/h]':>14}  {'to [km/h]':>14}  {'peak growth/rev':>16}  "
                f"{'at [km/h]':>10}  {'growth/1000 km':>14}")
        off = any(b.branch != "chain" for b in self.bands)
        if off:
            head += "  root"
        lines = [head, "-" * len(head)]
        for b in self.bands:
            lo = ("<" if b.open_from else " ") + f"{b.v_from:13.6f}"
            hi = (">" if b.open_to else " ") + f"{b.v_to:13.6f}"
            lines.append(f"{b.k:3d}  {lo}  {hi}  {b.max_growth_per_rev:16.4e}  "
                         f"{b.v_max_growth:10.3f}  {b.growth_per_1000km(r):14.4g}"
                         + (f"  {b.branch}" if off else ""))
        if not self.bands:
            lines.append("no unstable band in this speed range")
        return "\n".join(lines)

    def to_json(self) -> dict:
        """The JSON contract of the ``stability-map`` command."""
        fin = lambda a: [[float(x) for x in row] for row in a]
        return {
            "model": self.model.kind,
            "parameters": self.model.parameters(),
            "cwear": float(self.model.cwear),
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
            "bands": [b.as_dict() for b in self.bands],
        }

    # ------------------------------------------------------------------ chart
    def plot(self, ax=None, show_stable: bool = True):
        """Sueoka's chart (thesis Fig 2.8): speed against spot number, bands coloured by growth."""
        import matplotlib.pyplot as plt
        from matplotlib.collections import LineCollection
        from matplotlib.colors import Normalize

        if ax is None:
            _, ax = plt.subplots(figsize=(9, 6), constrained_layout=True)
        V = self.velocities
        if show_stable:
            stable = self.roots.real <= 0
            VV = np.broadcast_to(V[:, None], self.roots.shape)
            ax.scatter(VV[stable], self.roots.imag[stable], s=1.5, c="0.75", marker=".",
                       rasterized=True, label="stable root (grid)")
        peak = max([b.max_growth_per_rev for b in self.bands], default=0.0)
        norm = Normalize(0.0, peak * 1e6 if peak > 0 else 1.0)
        cmap = plt.get_cmap("plasma_r")
        for curves, off in ((self.band_curves, False), (self.off_chain_curves, True)):
            for k, pieces in curves.items():
                for Vb, gb, yb in pieces:
                    pts = np.column_stack([Vb, yb])
                    segs = np.stack([pts[:-1], pts[1:]], axis=1)
                    lc = LineCollection(segs, cmap=cmap, norm=norm, linewidths=6, capstyle="butt")
                    lc.set_array(0.5 * (gb[:-1] + gb[1:]) * 1e6)
                    ax.add_collection(lc)
                    if off:              # marked: a root off the wear chain
                        ax.plot(Vb, yb, ":", color="k", lw=1.2)
        for b in self.bands:      # exact edges; none where the band runs past the range
            ends = [v for v, o in ((b.v_from, b.open_from), (b.v_to, b.open_to)) if not o]
            ax.plot(ends, [b.k] * len(ends), "|", color="k", ms=12, mew=1.2)
        sm = plt.cm.ScalarMappable(norm=norm, cmap=cmap)
        cb = ax.figure.colorbar(sm, ax=ax, pad=0.01)
        cb.set_label(r"growth per revolution $e^{2\pi\,\mathrm{Re}\,s}-1$ [$10^{-6}$]")
        Vc = np.linspace(V[0], V[-1], 400)
        fn = float(self.model.fn)
        ax.plot(Vc, self.model.spots_eq28(Vc), "--", color="tab:green", lw=1.5,
                label=f"eq. 2.8: 7.2$\\pi$ r fn / V (fn = {fn:.1f} Hz)")
        ax.plot([], [], color=cmap(0.6), lw=6, label="unstable band (exact edges |)")
        if self.off_chain_curves:
            ax.plot([], [], ":", color="k", lw=1.2, label="band of a root off the wear chain")
        ax.set_xlim(V[0], V[-1])
        ax.set_ylim(0, int(self.k[-1]) + 0.5)
        ax.set_xlabel("speed V [km/h]")
        ax.set_ylabel("Im s = number of spots [-]")
        name = getattr(self.model, "name", self.model.kind)
        ax.set_title(f"Stability map, {self.model.kind} model ({name}), "
                     f"Cwear = {float(self.model.cwear):.4g}")
        ax.grid(alpha=0.3)
        ax.legend(loc="upper right", fontsize=9, framealpha=0.9, markerscale=6)
        return ax


# ---------------------------------------------------------------- the sweep
def speed_grid(vmin: float, vmax: float, dv: float) -> np.ndarray:
    """vmin, vmin + dv, ..., with vmax always the last point [km/h]."""
    n = int(math.floor((vmax - vmin) / dv + 1e-9))
    grid = vmin + dv * np.arange(n + 1)
    if vmax - grid[-1] > 1e-9 * max(1.0, vmax):
        grid = np.append(grid, vmax)
    else:
        grid[-1] = vmax
    return grid


def check_sweep_arguments(vmin, vmax, dv, kmax) -> None:
    """Raise ValueError naming the argument and its allowed range."""
    for name, v in (("vmin", vmin), ("vmax", vmax), ("dv", dv)):
        if not isinstance(v, (int, float)) or not math.isfinite(v):
            raise ValueError(f"{name} = {v!r} must be a finite number [km/h]")
    if vmin <= 0:
        raise ValueError(f"vmin = {vmin:g} km/h is outside the allowed range: vmin > 0")
    if vmax <= vmin:
        raise ValueError(f"vmax = {vmax:g} km/h must be larger than vmin = {vmin:g} km/h")
    if dv <= 0 or dv > vmax - vmin:
        raise ValueError(f"dv = {dv:g} km/h is outside the allowed range 0 < dv <= vmax - vmin "
                         f"= {vmax - vmin:g}")
    if isinstance(kmax, bool) or int(kmax) != kmax or not 1 <= kmax <= KMAX_LIMIT:
        raise ValueError(f"kmax = {kmax} is outside the allowed range 1..{KMAX_LIMIT}")


def _first_order_candidates(model, vmin, vmax, kmax):
    """Physical frequencies [rad/s] of maxima of |mu(j*w)| and of |mu(j*w)| = 1 crossings."""
    sysm = DelaySystem(model, 1.0)            # Omega irrelevant: use physical coefficients
    lo = model.Omega(vmin) * 0.5
    hi = model.Omega(vmax) * (kmax + 0.5)
    w = np.geomspace(lo, hi, 40000)
    s = 1j * w
    H = sysm.cr[0] * polyval(sysm.Aphys[0], s) / polyval(sysm.Dphys[0], s)
    C = sysm.C[0]
    a = np.abs(1 - C + C * H)
    i = np.arange(1, w.size - 1)
    peaks = w[i[(a[i] >= a[i - 1]) & (a[i] >= a[i + 1])]]
    sgn = np.sign(a - 1.0)
    cross = np.flatnonzero(sgn[1:] * sgn[:-1] < 0)
    crossings = 0.5 * (w[cross] + w[cross + 1])
    return np.concatenate([peaks, crossings])


def stability_map(model, vmin: float, vmax: float, dv: float = 0.1, kmax: int = 15,
                  sigma_min: float = -0.05, progress: bool | None = None,
                  chunk: int = 200) -> StabilityMap:
    """Sweep speeds, certify the roots and locate the unstable bands exactly.

    Parameters
    ----------
    model : TyreModel or QuarterCarModel (scalar parameters)
    vmin, vmax : float
        Speed range [km/h], 0 < vmin < vmax.
    dv : float
        Grid step [km/h]; bands are located exactly whatever the grid.
    kmax : int
        Highest spot number (1..100).
    sigma_min : float
        Left edge of the root region (normalised s).
    progress : bool, optional
        Progress bar on stderr; default: only when stderr is a terminal.
    """
    check_sweep_arguments(vmin, vmax, dv, kmax)
    if model.shape != ():
        raise ValueError("stability_map needs scalar parameters; use the design-study sweep "
                         "for parameter arrays")
    kmax = int(kmax)
    V = speed_grid(float(vmin), float(vmax), float(dv))
    bar = Progress(V.size + kmax, "stability map", enabled=progress)
    parts = []
    for i in range(0, V.size, chunk):
        parts.append(find_roots(model, V[i:i + chunk], kmax=kmax, sigma_min=sigma_min))
        bar.update(min(chunk, V.size - i))
    rs = concat_rootsets(parts)
    failed = [float(V[i]) for i in np.flatnonzero(rs.failed)]
    failures = {float(V[i[0]]): msgs for i, msgs in rs.messages.items() if rs.failed[i[0]]}

    cand_w = _first_order_candidates(model, vmin, vmax, kmax)
    bands, curves = [], {}
    for k in range(1, kmax + 1):
        kb, cb = _bands_for_k(model, k, V, rs.chain[:, k].real, cand_w, vmin, vmax)
        bands += kb
        if cb:
            curves[k] = cb
        bar.update(1)
    bar.close()
    more, more_curves = _off_chain_bands(model, rs, V, kmax, sigma_min)
    bands = sorted(bands + more, key=lambda b: (b.k, b.v_from))
    real_root = rs.chain[:, 0].real.copy()
    result = StabilityMap(model=model, velocities=V, k=np.arange(1, kmax + 1),
                          roots=rs.chain[:, 1:], certified=rs.chain_certified[:, 1:],
                          real_root=real_root, rhp_upper=rs.rhp_upper, rhp_real=rs.rhp_real,
                          failed_velocities=failed, failures=failures, bands=bands, rootset=rs,
                          band_curves=curves, off_chain_curves=more_curves)
    # one rule for the whole table: a disagreement with the counts is a failure, never silent
    for v in result.band_mismatches():
        failures.setdefault(v, []).append(
            "the unstable bands and the argument-principle counts disagree at this speed")
        if v not in failed:
            failed.append(v)
    failed.sort()
    return result


def _unstable_off_chain(rs, i):
    """(label k, branch, root) of every unstable root at grid row i that is not on the chain.

    Off-chain: roots of ``RootSet.mechanical`` with Re s > 0 and Im s > 0, labelled with
    their nearest spot number max(1, round(Im s)).  Real: the real chain root (k = 0;
    never the quarter car's structural s = 0) and real mechanical roots with Re s > 0.
    """
    out = []
    if rs.unstable[i, 0]:
        out.append((0, "real", complex(rs.chain[i, 0])))
    for z in np.atleast_1d(rs.mechanical[i]):
        if not np.isfinite(z) or not z.real > 0:
            continue
        if z.imag > 0:
            out.append((max(1, int(round(z.imag))), "off-chain", complex(z)))
        else:
            out.append((0, "real", complex(z)))
    return out


def _off_chain_bands(model, rs, V, kmax, sigma_min):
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

    Returns
    -------
    bands : list of Band
    curves : dict k -> list of (V, growth per revolution, Im s) for the chart
    """
    rows = [_unstable_off_chain(rs, i) for i in range(V.size)]
    labels = sorted({(k, br) for r in rows for k, br, _ in r})
    bands, curves = [], {}
    if not labels:
        return bands, curves

    def count_at(v, label):
        """Unstable roots with this label at speed v, and their largest Re, from certified roots."""
        trial = find_roots(model, float(v), kmax=kmax, sigma_min=sigma_min)
        here = [z for k, br, z in _unstable_off_chain(_row0(trial), 0) if (k, br) == label]
        return len(here), max((z.real for z in here), default=-math.inf), here

    for label in labels:
        k, branch = label
        per = [[z for kk, br, z in r if (kk, br) == label] for r in rows]
        n = np.array([len(p) for p in per])
        for layer in range(1, int(n.max()) + 1):
            present = n >= layer
            j = 0
            while j < V.size:
                if not present[j]:
                    j += 1
                    continue
                j0 = j
                while j + 1 < V.size and present[j + 1]:
                    j += 1
                j1 = j
                j += 1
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
                    curves.setdefault(k, []).append(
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
        n, re, here = count_at(v)
        if n:
            best[v] = max(here, key=lambda z: z.real)
        return -re if n else math.inf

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


def _bands_for_k(model, k, V, re_grid, cand_w, vmin, vmax):
    re_k = lambda v: float(chain_root(model, v, k).real)
    extra = 3.6 * float(model.r) * cand_w / k
    extra = extra[(extra > vmin) & (extra < vmax)]
    if extra.size:
        re_extra = chain_root(model, extra, k).real
        Vs = np.concatenate([V, extra])
        Rs = np.concatenate([re_grid, re_extra])
        order = np.argsort(Vs, kind="stable")
        Vs, Rs = Vs[order], Rs[order]
    else:
        Vs, Rs = V.copy(), re_grid.copy()
    # refine every interior local maximum
    i = np.arange(1, Vs.size - 1)
    locmax = i[(Rs[i] >= Rs[i - 1]) & (Rs[i] >= Rs[i + 1])]
    add_V, add_R = [], []
    for j in locmax:
        a, b = Vs[j - 1], Vs[j + 1]
        res = minimize_scalar(lambda v: -re_k(v), bounds=(a, b), method="bounded",
                              options={"xatol": 1e-7})
        if -res.fun > Rs[j]:
            add_V.append(res.x)
            add_R.append(-res.fun)
    if add_V:
        Vs = np.concatenate([Vs, add_V])
        Rs = np.concatenate([Rs, add_R])
        order = np.argsort(Vs, kind="stable")
        Vs, Rs = Vs[order], Rs[order]
    pos = Rs > 0
    if not pos.any():
        return [], []
    # crossings
    edges = []
    for j in np.flatnonzero(pos[1:] != pos[:-1]):
        vc = brentq(re_k, Vs[j], Vs[j + 1], xtol=EDGE_XTOL, rtol=4 * np.finfo(float).eps)
        edges.append((j, vc, bool(pos[j + 1])))      # rising edge if the right side is unstable
    bands, curves = [], []
    start = (0, float(Vs[0]), True) if pos[0] else None
    for j, vc, rising in edges:
        if rising:
            start = (j + 1, vc, False)
        else:
            bands.append(_make_band(model, k, start, (j, vc, False), Vs, Rs))
            start = None
    if start is not None:
        bands.append(_make_band(model, k, start, (Vs.size - 1, float(Vs[-1]), True), Vs, Rs))
    for b in bands:
        vb = np.linspace(b.v_from, b.v_to, 60)
        sb = chain_root(model, vb, k)
        curves.append((vb, np.expm1(TWO_PI * np.maximum(sb.real, 0.0)), sb.imag))
    return bands, curves


def _make_band(model, k, start, stop, Vs, Rs):
    j0, v0, open0 = start
    j1, v1, open1 = stop
    inside = slice(j0, j1 + 1)
    jm = j0 + int(np.argmax(Rs[inside]))
    re_max, v_max = float(Rs[jm]), float(Vs[jm])
    return Band(k=k, v_from=float(v0), v_to=float(v1), open_from=open0, open_to=open1,
                max_growth_per_rev=float(np.expm1(TWO_PI * re_max)), v_max_growth=v_max,
                max_re=re_max)
