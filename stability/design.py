"""Design studies: sensitivities, two-parameter stability charts, large parameter sweeps.

* :func:`root_sensitivity` - ds_k/dV and ds_k/dp by the implicit-function theorem on
  the root equation e^(2*pi*s) = mu(s; p, V): with G = 1 - e^(-2*pi*s)*mu,
  ds/dtheta = -G_theta/G_s = mu_theta / (2*pi*mu - mu_s).  mu_s is analytic; the
  partial mu_theta at fixed s is a central difference of mu in the parameter
  (mu is smooth in every parameter, so this is accurate to ~1e-10 relative).
* :func:`band_sensitivities` - for every band of a stability map:
  d v_edge/dp = -(dRe s/dp)/(dRe s/dV) at each exact edge, and
  d(peak growth)/dp = 2*pi*e^(2*pi*Re s)*dRe s/dp at the peak (envelope theorem:
  dRe s/dV = 0 there).
* :func:`stability_chart` - boundary curves Re s_k(p, V) = 0 in the (parameter,
  speed) plane, traced by pseudo-arclength continuation from the exact band edges
  on a few parameter slices (not a thresholded grid).
* :func:`design_sweep` - bands and peak growth for many parameter sets (e.g.
  10^5 sampled tyres), in chunks on any ``concurrent.futures.Executor`` (a process
  pool by default; ``dask.distributed``'s ``Client.get_executor()`` for a cluster).
  With ``store=DIR`` every finished chunk is written to disk at once (atomically);
  an interrupted sweep resumes where it stopped without recomputing finished chunks.
"""
from __future__ import annotations

from concurrent.futures import Executor, ProcessPoolExecutor
from dataclasses import dataclass, field
import hashlib
import json
import math
import os
from pathlib import Path

import numpy as np

from .characteristic import TWO_PI, DelaySystem
from .output import atomic_path
from .parameters import ParameterError, check_key
from .progress import Progress
from scipy.optimize import brentq

from .roots import chain_root, find_roots
from .sweep import (_bands_for_k, _first_order_candidates, check_sweep_arguments, speed_grid,
                    stability_map)

REL_STEP = 1e-6


# ---------------------------------------------------------------- sensitivities
def _mu_at(model, speed, s):
    sysm = DelaySystem(model, speed)
    return sysm.mu(np.atleast_1d(s), np.zeros(np.size(s), int))


def _dmu_dparam(model, name, speed, s):
    """Central difference of mu(s) in parameter ``name`` (or 'speed') at fixed s."""
    if name == "speed":
        h = REL_STEP * speed
        return (_mu_at(model, speed + h, s) - _mu_at(model, speed - h, s)) / (2 * h)
    p = float(model.parameters()[name])
    h = REL_STEP * max(abs(p), 1e-3 if name in ("alpha", "gamma") else 1e-12)
    up = model.replace(**{name: p + h})
    dn = model.replace(**{name: p - h})
    return (_mu_at(up, speed, s) - _mu_at(dn, speed, s)) / (2 * h)


def root_sensitivity(model, speed: float, k: int, parameter: str | None = None):
    """The k-spot root and its derivatives by the implicit-function theorem.

    Returns ``(s, ds_dV, ds_dp)``: s (normalised), ds/dV [per km/h] and ds/dp
    [per unit of the parameter; None if no parameter is given].
    """
    if parameter is not None:
        check_key(parameter, model.kind)
    s = complex(chain_root(model, speed, k))
    sysm = DelaySystem(model, speed)
    mu, dmu = sysm.mu_and_derivative(np.array([s]), np.zeros(1, int))
    Gs = TWO_PI * mu[0] - dmu[0]
    ds_dV = complex(_dmu_dparam(model, "speed", speed, s)[0] / Gs)
    ds_dp = None
    if parameter is not None:
        ds_dp = complex(_dmu_dparam(model, parameter, speed, s)[0] / Gs)
    return s, ds_dV, ds_dp


@dataclass
class BandSensitivity:
    k: int
    v_from: float
    v_to: float
    dv_from: float | None       # d v_from / dp [km/h per unit]; None for an open edge
    dv_to: float | None
    max_growth_per_rev: float
    dgrowth: float              # d(peak growth per revolution)/dp [per unit]


def band_sensitivities(stab_map, parameter: str) -> list:
    """d(edge speed)/dp and d(peak growth)/dp for every band of a stability map."""
    model = stab_map.model
    check_key(parameter, model.kind)
    out = []
    for b in stab_map.bands:
        def edge(v, is_open):
            if is_open:
                return None
            _, sv, sp = root_sensitivity(model, v, b.k, parameter)
            return -sp.real / sv.real
        _, _, sp = root_sensitivity(model, b.v_max_growth, b.k, parameter)
        dg = TWO_PI * math.exp(TWO_PI * b.max_re) * sp.real
        out.append(BandSensitivity(k=b.k, v_from=b.v_from, v_to=b.v_to,
                                   dv_from=edge(b.v_from, b.open_from), dv_to=edge(b.v_to, b.open_to),
                                   max_growth_per_rev=b.max_growth_per_rev, dgrowth=dg))
    return out


# ---------------------------------------------------------------- charts
@dataclass
class BoundaryCurve:
    """A traced curve Re s_k(p, V) = 0: points [[p, V], ...] and whether it closes."""

    k: int
    points: np.ndarray
    closed: bool


@dataclass
class StabilityChart:
    """Result of :func:`stability_chart`."""

    model: object
    parameter: str
    range: tuple
    velocities: tuple
    curves: list
    slices: np.ndarray          # parameter values where the exact bands were seeded
    slice_bands: list           # per slice: list of Band
    shading: dict = field(default_factory=dict)   # k -> (P, V, Re s) grid for the fill only

    def to_json(self) -> dict:
        return {"model": self.model.kind, "parameter": self.parameter,
                "range": [float(self.range[0]), float(self.range[1])],
                "velocities_kmh": [float(self.velocities[0]), float(self.velocities[1])],
                "curves": [{"k": c.k, "points": c.points.tolist(), "closed": bool(c.closed)}
                           for c in self.curves]}

    def plot(self, ax=None):
        """Speed against the parameter; unstable regions shaded, exact boundaries drawn."""
        from .plotting import plot_chart
        return plot_chart(self, ax=ax)


class _Surface:
    """F(x, y) = Re s_k at normalised (x, y) in the chart box, with its IFT gradient."""

    def __init__(self, model, name, k, prange, vrange):
        self.model, self.name, self.k = model, name, k
        self.p0, self.dp = prange[0], prange[1] - prange[0]
        self.v0, self.dv = vrange[0], vrange[1] - vrange[0]

    def point(self, z):
        return self.p0 + z[0] * self.dp, self.v0 + z[1] * self.dv

    def value_grad(self, z):
        p, v = self.point(z)
        m = self.model.replace(**{self.name: p})
        s, sv, sp = root_sensitivity(m, v, self.k, self.name)
        return s.real, np.array([sp.real * self.dp, sv.real * self.dv])

    def value(self, z):
        p, v = self.point(z)
        return float(chain_root(self.model.replace(**{self.name: p}), v, self.k).real)


def _trace(surf, z0, direction, start, max_steps=3000):
    """Pseudo-arclength continuation from z0 inside the unit box; returns (points, closed)."""
    pts = [z0]
    z = z0.copy()
    _, g = surf.value_grad(z)
    t = np.array([-g[1], g[0]])
    t = direction * t / np.linalg.norm(t)
    h = 0.01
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
        for _ in range(8):
            F, g = surf.value_grad(zc)
            J = np.array([g, t])
            rhs = np.array([-F, -t @ (zc - zp)])
            try:
                dz = np.linalg.solve(J, rhs)
            except np.linalg.LinAlgError:
                break
            zc = zc + dz
            if np.any(zc < -1e-9) or np.any(zc > 1 + 1e-9):
                break
            if np.linalg.norm(dz) < 1e-10:
                ok = True
                break
        if not ok or np.linalg.norm(zc - z) > 2 * step:
            if at_edge and step < 1e-6:
                return np.array(pts), False
            h = step * 0.5
            if h < 1e-9:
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
        if len(pts) > 10 and _segment_distance(start, z, zc) < 1e-3:
            pts.append(start)
            return np.array(pts), True
        if at_edge:
            return np.array(pts), False           # reached the box edge
        z, t = zc, tn
        h = min(h * 1.3, 0.03)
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


def stability_chart(model, parameter: str, prange, vmin: float, vmax: float, kmax: int = 15,
                    slices: int = 13, dv: float = 1.0, shade: bool = True,
                    progress: bool | None = None) -> StabilityChart:
    """Exact boundary curves of the unstable regions in the (parameter, speed) plane.

    Parameters
    ----------
    model : TyreModel or QuarterCarModel
    parameter : str
        Thesis symbol to vary (kb, cb, cr, alpha, gamma, ms, ...).
    prange : (lo, hi)
        Parameter range [unit of the parameter].
    vmin, vmax : float
        Speed range [km/h].
    kmax : int
        Highest spot number.
    slices : int
        Parameter values at which the exact band edges seed the continuation; a
        61 x 241 grid of Re s_k adds seeds wherever a sign change lies away from
        every traced curve (unstable islands between slices).
    dv : float
        Speed grid of the seeding slices [km/h] (bands are exact whatever the grid).
    shade : bool
        Keep that grid to shade the unstable regions in the plot (the boundaries
        drawn are the traced curves).
    """
    check_key(parameter, model.kind)
    if parameter in ("mf_variant", "Cwear"):
        raise ParameterError(f"'{parameter}' cannot be charted")
    lo, hi = (float(x) for x in prange)
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
        raise ValueError(f"range = {prange} must be two finite numbers, low < high")
    model.replace(**{parameter: lo})   # validates both ends (raises ParameterError)
    model.replace(**{parameter: hi})
    check_sweep_arguments(vmin, vmax, dv, kmax)
    P = np.linspace(lo, hi, slices)
    bar = Progress(slices + kmax, f"chart {parameter}", enabled=progress)
    slice_bands = []
    for p in P:
        mp = stability_map(model.replace(**{parameter: p}), vmin, vmax, dv=dv, kmax=kmax,
                           progress=False)
        slice_bands.append(mp.bands)
        bar.update(1)
    curves = []
    done_by_k = {k: [] for k in range(1, kmax + 1)}

    def trace_from(k, surf, p, v):
        z0 = np.array([(p - lo) / (hi - lo), (v - vmin) / (vmax - vmin)])
        if _near_curve(z0, done_by_k[k], 3e-3):
            return
        fwd, closed = _trace(surf, z0, +1, z0)
        if closed:
            pts = fwd
        else:
            bwd, _ = _trace(surf, z0, -1, z0)
            pts = np.concatenate([bwd[::-1], fwd[1:]])
        done_by_k[k].append(pts)
        phys = np.column_stack([lo + pts[:, 0] * (hi - lo), vmin + pts[:, 1] * (vmax - vmin)])
        curves.append(BoundaryCurve(k=k, points=phys, closed=closed))

    surfaces = {k: _Surface(model, parameter, k, (lo, hi), (vmin, vmax)) for k in range(1, kmax + 1)}
    # 1. seeds: the exact band edges on the parameter slices
    for k in range(1, kmax + 1):
        for p, bands in zip(P, slice_bands):
            for b in bands:
                if b.k != k:
                    continue
                for v, is_open in ((b.v_from, b.open_from), (b.v_to, b.open_to)):
                    if not is_open:
                        trace_from(k, surfaces[k], p, v)
        bar.update(1)
    # 2. seeds from a (parameter, speed) grid: any sign change of Re s_k that no traced
    #    curve passes near (an unstable island between two slices) starts a new trace
    Pg = np.linspace(lo, hi, 61)
    Vg = np.linspace(vmin, vmax, 241)
    mg = model.replace(**{parameter: Pg[:, None]})
    shading = {}
    for k in range(1, kmax + 1):
        R = chain_root(mg, Vg[None, :], k).real
        if not np.any(R > 0):
            continue
        if shade:
            shading[k] = (np.broadcast_to(Pg[:, None], R.shape), np.broadcast_to(Vg[None, :], R.shape), R)
        surf = surfaces[k]
        col = np.argwhere(np.sign(R[:, 1:]) != np.sign(R[:, :-1]))     # along V at fixed p
        for j, i in col:
            zmid = np.array([(Pg[j] - lo) / (hi - lo), (0.5 * (Vg[i] + Vg[i + 1]) - vmin) / (vmax - vmin)])
            if _near_curve(zmid, done_by_k[k], 1e-2):
                continue
            f = lambda v: float(chain_root(model.replace(**{parameter: Pg[j]}), v, k).real)
            trace_from(k, surf, Pg[j], brentq(f, Vg[i], Vg[i + 1], xtol=1e-10))
        row = np.argwhere(np.sign(R[1:, :]) != np.sign(R[:-1, :]))     # along p at fixed V
        for j, i in row:
            zmid = np.array([(0.5 * (Pg[j] + Pg[j + 1]) - lo) / (hi - lo), (Vg[i] - vmin) / (vmax - vmin)])
            if _near_curve(zmid, done_by_k[k], 1e-2):
                continue
            g = lambda p: float(chain_root(model.replace(**{parameter: p}), Vg[i], k).real)
            trace_from(k, surf, brentq(g, Pg[j], Pg[j + 1], xtol=1e-12 * max(1.0, abs(hi))), Vg[i])
    bar.close()
    return StabilityChart(model=model, parameter=parameter, range=(lo, hi), velocities=(vmin, vmax),
                          curves=curves, slices=P, slice_bands=slice_bands, shading=shading)


# ---------------------------------------------------------------- large sweeps
@dataclass
class DesignSweep:
    """Result of :func:`design_sweep` for n parameter sets.

    Attributes
    ----------
    names : tuple of the varied parameters;  values : (n, len(names)) their values
    max_re : (n, kmax) largest Re s_k on the speed grid and refined maxima
    peak_growth : (n, kmax) e^(2*pi*max_re) - 1 [-] per revolution
    bands : structured array, one row per band: point, k, v_from, v_to, open_from,
        open_to, max_growth_per_rev, v_max_growth
    failed : (n,) bool, some speed failed the completeness check
    computed_chunks, loaded_chunks : how the chunks were obtained
    """

    names: tuple
    values: np.ndarray
    speeds: np.ndarray
    max_re: np.ndarray
    peak_growth: np.ndarray
    bands: np.ndarray
    failed: np.ndarray
    computed_chunks: int = 0
    loaded_chunks: int = 0

    def bands_of(self, i: int) -> np.ndarray:
        return self.bands[self.bands["point"] == i]

    @property
    def unstable(self) -> np.ndarray:
        """(n,) some k has a band in the speed range."""
        return np.isin(np.arange(self.values.shape[0]), self.bands["point"])


BAND_DTYPE = np.dtype([("point", "i8"), ("k", "i4"), ("v_from", "f8"), ("v_to", "f8"),
                       ("open_from", "?"), ("open_to", "?"), ("max_growth_per_rev", "f8"),
                       ("v_max_growth", "f8")])


def evaluate_chunk(model, names, values, vmin, vmax, dv, kmax, check=True, offset=0):
    """Bands and peak growth for a block of parameter sets (runs in a worker).

    Roots for the whole block come from one vectorised :func:`find_roots` call
    (parameter arrays broadcast against the speed grid); the band edges are then
    located exactly per parameter set.
    """
    values = np.asarray(values, dtype=float)
    V = speed_grid(vmin, vmax, dv)
    n = values.shape[0]
    block = model.replace(**{nm: values[:, j][:, None] for j, nm in enumerate(names)})
    rs = find_roots(block, V[None, :], kmax=kmax, check=check)
    re = rs.chain[..., 1:].real                        # (n, nV, kmax)
    max_re = re.max(axis=1)
    rows = []
    for i in range(n):
        mi = model.replace(**{nm: float(values[i, j]) for j, nm in enumerate(names)})
        cand = _first_order_candidates(mi, vmin, vmax, kmax)
        for k in range(1, kmax + 1):
            bands, _ = _bands_for_k(mi, k, V, re[i, :, k - 1], cand, vmin, vmax)
            for b in bands:
                rows.append((offset + i, k, b.v_from, b.v_to, b.open_from, b.open_to,
                             b.max_growth_per_rev, b.v_max_growth))
                max_re[i, k - 1] = max(max_re[i, k - 1], b.max_re)
    return {"max_re": max_re, "bands": np.array(rows, dtype=BAND_DTYPE),
            "failed": rs.failed.any(axis=1) if check else np.zeros(n, bool)}


def _job(args):
    return evaluate_chunk(*args)


def _fingerprint(model, names, values, vmin, vmax, dv, kmax, check, chunk_size):
    h = hashlib.sha256()
    h.update(json.dumps({"kind": model.kind, "params": model.parameters(), "names": list(names),
                         "grid": [vmin, vmax, dv, kmax], "check": check, "chunk": chunk_size},
                        sort_keys=True).encode())
    h.update(np.ascontiguousarray(values, dtype=float).tobytes())
    return h.hexdigest()


def design_sweep(model, samples: dict, vmin: float, vmax: float, dv: float = 1.0, kmax: int = 15,
                 executor: Executor | None = None, chunk_size: int = 50, store=None,
                 check: bool = True, progress: bool | None = None, max_workers: int | None = None,
                 on_chunk=None) -> DesignSweep:
    """Bands and peak growth for many parameter sets, in parallel, resumable.

    Parameters
    ----------
    model : the reference model (parameters not in ``samples`` come from it)
    samples : dict name -> array (n,)
        The parameter sets (thesis symbols; e.g. 10^5 sampled tyres).
    vmin, vmax, dv : float
        Speed grid [km/h]; bands are located exactly whatever the grid.
    kmax : int
        Highest spot number.
    executor : concurrent.futures.Executor, optional
        Where chunks run.  Default: a ProcessPoolExecutor on all cores.  For a
        cluster, pass ``dask.distributed.Client(...).get_executor()``.  Pass
        ``"serial"`` to run in this process.
    chunk_size : int
        Parameter sets per chunk.
    store : path, optional
        Folder for the chunk files; finished chunks are kept and reused when the
        same sweep is started again (resume).
    check : bool
        Run the argument-principle completeness check at every speed.
    on_chunk : callable(index), optional
        Called after each chunk is stored (progress hooks, tests).
    """
    check_sweep_arguments(vmin, vmax, dv, kmax)
    if not samples:
        raise ValueError("samples must name at least one parameter")
    names = tuple(samples)
    for nm in names:
        check_key(nm, model.kind)
    cols = [np.asarray(samples[nm], dtype=float).ravel() for nm in names]
    n = cols[0].size
    if any(c.size != n for c in cols) or n == 0:
        raise ValueError("every sample array must have the same, non-zero length")
    values = np.column_stack(cols)
    for j, nm in enumerate(names):          # validate every value before any work
        model.replace(**{nm: values[:, j]})
    chunk_size = int(chunk_size)
    if chunk_size < 1:
        raise ValueError(f"chunk_size = {chunk_size} is outside the allowed range >= 1")
    starts = list(range(0, n, chunk_size))
    folder = None
    if store is not None:
        folder = Path(store)
        folder.mkdir(parents=True, exist_ok=True)
        fp = _fingerprint(model, names, values, vmin, vmax, dv, kmax, check, chunk_size)
        manifest = folder / "manifest.json"
        if manifest.exists():
            old = json.loads(manifest.read_text())
            if old.get("fingerprint") != fp:
                raise ValueError(f"store '{folder}' holds a different sweep; use another folder")
        else:
            with atomic_path(manifest) as tmp:
                Path(tmp).write_text(json.dumps({"fingerprint": fp, "n": n, "names": list(names),
                                                 "chunk_size": chunk_size}))
    results = {}
    loaded = 0
    if folder is not None:
        for ci, s0 in enumerate(starts):
            f = folder / f"chunk_{ci:06d}.npz"
            if f.exists():
                with np.load(f) as z:
                    results[ci] = {"max_re": z["max_re"], "bands": z["bands"], "failed": z["failed"]}
                loaded += 1
    todo = [ci for ci in range(len(starts)) if ci not in results]
    bar = Progress(len(starts), "design sweep", enabled=progress)
    bar.update(loaded)

    def store_chunk(ci, res):
        results[ci] = res
        if folder is not None:
            with atomic_path(folder / f"chunk_{ci:06d}.npz") as tmp:
                with open(tmp, "wb") as fh:
                    np.savez(fh, **res)
        bar.update(1)
        if on_chunk is not None:
            on_chunk(ci)

    args = [(model, names, values[starts[ci]:starts[ci] + chunk_size], vmin, vmax, dv, kmax,
             check, starts[ci]) for ci in todo]
    if executor == "serial" or (executor is None and len(todo) <= 1):
        for ci, a in zip(todo, args):
            store_chunk(ci, _job(a))
    else:
        own = executor is None
        ex = ProcessPoolExecutor(max_workers=max_workers or os.cpu_count()) if own else executor
        try:
            futures = {ex.submit(_job, a): ci for ci, a in zip(todo, args)}
            from concurrent.futures import as_completed
            for fut in as_completed(futures):
                store_chunk(futures[fut], fut.result())
        finally:
            if own:
                ex.shutdown(wait=True, cancel_futures=True)
    bar.close()
    order = range(len(starts))
    max_re = np.concatenate([results[ci]["max_re"] for ci in order])
    bands = np.concatenate([results[ci]["bands"] for ci in order])
    failed = np.concatenate([results[ci]["failed"] for ci in order])
    return DesignSweep(names=names, values=values, speeds=speed_grid(vmin, vmax, dv),
                       max_re=max_re, peak_growth=np.expm1(TWO_PI * max_re), bands=bands,
                       failed=failed, computed_chunks=len(todo), loaded_chunks=loaded)
