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
from .roots import chain_root, find_roots
from .rootset import RootSet, concat_rootsets

KMAX_LIMIT = 100
EDGE_XTOL = 1e-7      # km/h


@dataclass
class Band:
    """Speed interval where the k-spot root is unstable (Re s_k > 0)."""

    k: int
    v_from: float            # km/h
    v_to: float              # km/h
    open_from: bool          # the band continues below vmin
    open_to: bool            # the band continues above vmax
    max_growth_per_rev: float
    v_max_growth: float      # km/h
    max_re: float            # Re s_k at the peak [per radian]

    def growth_per_1000km(self, r: float) -> float:
        """Amplitude factor gained over 1000 km at the peak, minus 1 [-]."""
        revs = 1e6 / (2 * math.pi * r)
        return math.expm1(revs * math.log1p(self.max_growth_per_rev))

    def as_dict(self) -> dict:
        return {"k": self.k, "v_from": self.v_from, "v_to": self.v_to,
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

    @property
    def converged(self) -> bool:
        return not self.failed_velocities and self.uncertified == 0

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
        lines = [head, "-" * len(head)]
        for b in self.bands:
            lo = ("<" if b.open_from else " ") + f"{b.v_from:13.6f}"
            hi = (">" if b.open_to else " ") + f"{b.v_to:13.6f}"
            lines.append(f"{b.k:3d}  {lo}  {hi}  {b.max_growth_per_rev:16.4e}  "
                         f"{b.v_max_growth:10.3f}  {b.growth_per_1000km(r):14.4g}")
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
        from .plotting import plot_map
        return plot_map(self, ax=ax, show_stable=show_stable)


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
    real_root = rs.chain[:, 0].real.copy()
    return StabilityMap(model=model, velocities=V, k=np.arange(1, kmax + 1),
                        roots=rs.chain[:, 1:], certified=rs.chain_certified[:, 1:],
                        real_root=real_root, rhp_upper=rs.rhp_upper, rhp_real=rs.rhp_real,
                        failed_velocities=failed, failures=failures, bands=bands, rootset=rs,
                        band_curves=curves)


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
