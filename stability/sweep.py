"""Velocity sweeps: the stability map, exact unstable bands, and Sueoka's chart.

For every speed of the grid the roots come from :func:`stability.roots.find_roots`
(certified, with proven counts), all from one
:class:`~stability.characteristic.DelaySystem` built once and rescaled to each
speed chunk.  The **unstable bands** are located exactly by
:func:`stability.bands.chain_bands`: band edges solved for (omega, V) directly from
the speed-independent unit crossings of |mu(j*W)|, so no band is missed however
coarse ``dv`` is, and the peak growth by golden-section search on the exact roots.

Growth per revolution is e^(2*pi*Re s) - 1; per 1000 km it is
(1 + growth)^(1e6/(2*pi*r)).
"""
from __future__ import annotations

from dataclasses import dataclass, field
import math

import numpy as np

from .bands import Band, chain_bands
from .characteristic import TWO_PI, DelaySystem
from .progress import Progress
from .roots import KMAX_LIMIT, find_roots
from .rootset import RootSet, concat_rootsets

__all__ = ["Band", "StabilityMap", "stability_map", "speed_grid", "check_sweep_arguments"]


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
    bar = Progress(V.size + 1, "stability map", enabled=progress)
    sysm = DelaySystem(model, V)            # built once: every later evaluation rescales it
    parts = []
    try:
        for i in range(0, V.size, chunk):
            parts.append(find_roots(sysm, V[i:i + chunk], kmax=kmax, sigma_min=sigma_min))
            bar.update(min(chunk, V.size - i))
        rs = concat_rootsets(parts)
        failed = [float(V[i]) for i in np.flatnonzero(rs.failed)]
        failures = {float(V[i[0]]): msgs for i, msgs in rs.messages.items() if rs.failed[i[0]]}
        found = chain_bands(sysm, float(vmin), float(vmax), kmax, grid=V, re_grid=rs.chain[:, 1:].real)
        bands, curves = found.bands, found.curves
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
    real_root = rs.chain[:, 0].real.copy()
    return StabilityMap(model=model, velocities=V, k=np.arange(1, kmax + 1),
                        roots=rs.chain[:, 1:], certified=rs.chain_certified[:, 1:],
                        real_root=real_root, rhp_upper=rs.rhp_upper, rhp_real=rs.rhp_real,
                        failed_velocities=failed, failures=failures, bands=bands, rootset=rs,
                        band_curves=curves)
