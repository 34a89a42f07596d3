"""Unstable bands of several wear tracks with equal radii, branch by branch (:theory:`tracks`).

With a point contact N(s) = diag(kappa) K(Omega*s) depends on s only through the
physical frequency, so the edge conditions separate as for one track (section 7),
eigenvalue branch by eigenvalue branch:

* modulus: |lambda_j(M(j*W))| = 1, i.e. Re log1p(-nu_j(N(j*W))) = 0, at the physical
  frequency W [rad/s] (speed independent): the eigenvalues are followed along a
  frequency grid (refined around every pole of K) by continuity, each sign change
  solved to rounding, and every segment between grid points is proven to hold no
  crossing or exactly one (:func:`stability.tracks_roots.unit_segments`), except next to
  undamped and lightly damped poles of K and in clusters of branches, where the
  crossings are the grid's samples (:func:`branch_crossings`, :theory:`band-edges`);
* phase: Omega = 2*pi*W/(2*pi*k + arg lambda_j(M(j*W))), V = 3.6*r*Omega [km/h].

Between consecutive edges of branch j and spot number k the branch's root
(:func:`stability.tracks_roots.branch_roots`) at the midpoint decides the sign; the
peak growth comes from a golden-section search on that root, and each band reports
the mode at its peak (amplitude ratio and phase of every track against track 1, and
the words: aligned, staggered, diagonal).  At every grid speed the bands with k >= 1
must number the certified roots with Re s > 0 (``rhp_upper``), else the speed fails; a
root near a pole of K that the wear drives unstable (an undamped or lightly damped mode) makes
an off-chain band (:func:`pole_bands`), as in the one-track map.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from .bands import (BRACKET_ITERATIONS, CROSSING_GRID, INV_PHI, LADDER_STEPS, PEAK_SAMPLES, PEAK_XTOL, Band,
                    _bracketed_roots, true_runs)
from .models import KMH
from .patch import patch_filter
from .progress import Progress
from .tracks import model_title
from .results import ResultMixin
from .tracks_roots import TWO_PI, TrackSystem, _eigvals, branch_roots, mode_of, track_roots, unit_segments

__all__ = ["TrackBand", "TrackMap", "track_map", "branch_crossings", "pole_bands", "pole_mode",
           "track_law_kappas", "track_law_shares"]

CHUNK = 1500                # speeds per call of track_roots
UNDAMPED_RTOL = 1e-9        # |Re p| below this times |p|: an undamped mode (the grid steps around p)


@dataclass
class TrackBand(Band):
    """An unstable band of one eigen-branch of a several-track model.

    Attributes
    ----------
    branch_index : int
        The eigen-branch j (1-based; branches are numbered by their order at the lowest
        frequency of the crossing grid and followed by continuity); 0 for an off-chain band
        (a root near a pole of K, ``branch`` "off-chain", :func:`pole_bands`).
    mode : dict
        The mode at the band's peak: ``ratio`` and ``phase_deg`` per track (track 1
        first) and ``label`` (aligned, staggered, diagonal (x deg)).
    s_peak : complex
        The root at the peak [1/rad] (Im s: spots on track 1).
    spots : tuple of float
        Each track's own number of waves per revolution at the peak, Im(s)*r_i/r_1.
    """

    branch_index: int = 1
    mode: dict = field(default_factory=dict)
    s_peak: complex = complex("nan")
    spots: tuple = ()

    def as_dict(self) -> dict:
        """The band as JSON: speeds [km/h], growth per revolution [-], branch, mode.

        Returns
        -------
        dict
        """
        out = Band.as_dict(self)
        out["branch"] = self.branch_index
        out["root"] = ("off-chain" if self.branch == "off-chain" else "real" if self.k == 0 else "chain")
        out["mode"] = {"ratio": self.mode["ratio"], "phase_deg": self.mode["phase_deg"],
                       "label": self.mode["label"]}
        out["s_peak"] = [float(self.s_peak.real), float(self.s_peak.imag)]
        out["spots_per_track"] = [float(x) for x in self.spots]
        return out


# ---------------------------------------------------------------- branch crossings
def _frequency_grid(sysm: TrackSystem, w_lo: float, w_hi: float) -> np.ndarray:
    """Log-spaced grid refined around every pole (as :func:`stability.bands.crossing_grid`)."""
    grid = [np.geomspace(w_lo, w_hi, CROSSING_GRID)]
    for p in sysm.poles[sysm.poles.imag > 0]:
        if abs(p.real) <= UNDAMPED_RTOL * abs(p):       # an undamped mode: K is infinite at p
            offs = UNDAMPED_RTOL * abs(p) * 4.0 ** np.arange(LADDER_STEPS)
            grid.append(np.concatenate([p.imag - offs, p.imag + offs]))
            continue
        offs = abs(p.real) / 16.0 * 2.0 ** np.arange(LADDER_STEPS)
        grid.append(np.concatenate([p.imag - offs, [p.imag], p.imag + offs]))
    W = np.unique(np.concatenate(grid))
    return W[(W > w_lo) & (W < w_hi)]


def _nu_phys(sysm: TrackSystem, W: np.ndarray, P: np.ndarray | None = None) -> np.ndarray:
    """Eigenvalues of N = diag(kappa) P K(j*W) P, (nW, m); P = diag(F(j*k)) frozen (1: point contact)."""
    N = sysm.kappa[:, None] * sysm.model.K(1j * W)
    if P is not None:
        N = P[:, None] * N * P[None, :]
    return _eigvals(N)


def _track_branches(nu: np.ndarray) -> np.ndarray:
    """Order the eigenvalues of consecutive grid points by continuity (nearest match)."""
    out = nu.copy()
    m = nu.shape[1]
    if m == 2:                     # swap where the crossed pairing is nearer; parity accumulates
        keep = np.abs(nu[1:] - nu[:-1]).sum(axis=1)
        swap = np.abs(nu[1:] - nu[:-1, ::-1]).sum(axis=1)
        parity = np.concatenate([[0], np.cumsum(swap < keep) % 2])
        out[parity == 1] = nu[parity == 1, ::-1]
        return out
    import itertools
    perms = np.array(list(itertools.permutations(range(m))))
    for i in range(1, nu.shape[0]):
        prev = out[i - 1]
        cost = np.abs(nu[i][perms] - prev[None, :]).sum(axis=1)
        out[i] = nu[i][perms[np.argmin(cost)]]
    return out


def branch_crossings(sysm: TrackSystem, w_lo: float, w_hi: float, P: np.ndarray | None = None):
    """Unit crossings |lambda_j(M(j*W))| = 1 of every branch, with the branch data.

    Found on the grid (sign changes along the branches followed by continuity) and proven
    between its points by :func:`_proven_segments`: a crossing the grid missed (two close
    ones in a cell) is added, one the proof rules out is dropped.  Next to undamped and
    lightly damped poles of K, in clusters of branches and for a K without partial
    fractions the crossings are sampled only (:theory:`band-edges`).

    Parameters
    ----------
    sysm : TrackSystem
        The system (point contact).
    w_lo, w_hi : float
        Physical frequency range [rad/s].
    P : np.ndarray (m,), optional
        The patch filters F_i(j*k) frozen at one spot number (None: point contact).

    Returns
    -------
    W : np.ndarray
        The frequency grid [rad/s].
    nu : np.ndarray complex (nW, m)
        Eigenvalues of N(j*W) along the grid, ordered by branch.
    crossings : list of (W*, j, nu*)
        Each crossing frequency [rad/s], its branch (0-based) and the eigenvalue there.
    """
    W = _frequency_grid(sysm, w_lo, w_hi)
    nu = _track_branches(_nu_phys(sysm, W, P))
    f = np.log1p(-nu).real
    proven, holes = _proven_segments(sysm, W, P)
    out = []
    for j in range(sysm.m):
        sgn = np.sign(f[:, j])
        cross = np.flatnonzero(sgn[1:] * sgn[:-1] < 0)
        if cross.size == 0:
            continue
        ref = nu[cross, j].copy()

        def g(x, ref=ref):
            """ln|lambda| of the eigenvalue nearest the bracket's reference branch value.

            Parameters
            ----------
            x : np.ndarray
                Frequencies [rad/s], one per bracket.
            ref : np.ndarray complex
                The branch's eigenvalue at each bracket's left end.
            """
            w = _nu_phys(sysm, np.asarray(x, float), P)
            pick = w[np.arange(w.shape[0]), np.argmin(np.abs(w - ref[:, None]), axis=1)]
            return np.log1p(-pick).real

        roots = _bracketed_roots(g, W[cross], W[cross + 1], f[cross, j], f[cross + 1, j],
                                 BRACKET_ITERATIONS)
        w = _nu_phys(sysm, roots, P)
        pick = w[np.arange(w.shape[0]), np.argmin(np.abs(w - ref[:, None]), axis=1)]
        out += [(float(x), j, complex(p)) for x, p in zip(roots, pick)]
    return W, nu, _reconcile(sysm, W, nu, out, proven, holes, P)


PROOF_STRIDE = 40          # every this many grid points start a segment of the crossings' proof
PROOF_LEVELS = 60          # halvings of a segment at most
PROOF_MAX_SEGMENTS = 100_000   # undecided segments at once at most
HOLE_WIDTH = 1e-9          # an undecided segment narrower than this times W, either in a cluster ...
HOLE_NEAR = 1e-2           # ... or within this times |p| of a pole p of K with |Re p| below this times |p|,
                           # is left to the samples (a cluster, or K's partial fraction dominating)


def _undamped_holes(sysm, W):
    """Intervals [Im p -+ d] about the undamped poles p of K (d the grid's innermost step there)."""
    p = sysm.poles
    und = (p.imag > 0) & (np.abs(p.real) <= UNDAMPED_RTOL * np.abs(p))
    d = UNDAMPED_RTOL * np.abs(p[und])
    return [(float(x - e), float(x + e)) for x, e in zip(p[und].imag, d) if W[0] < x < W[-1]]


def _proven_segments(sysm, W, P):
    """Segments of the grid's range, each holding exactly one proven crossing, with its eigenvalue.

    :func:`stability.tracks_roots.unit_segments` on segments of every PROOF_STRIDE-th grid
    point, halving the undecided ones: the rest of the range is proven free of crossings,
    except holes next to the undamped and lightly damped poles p of K: about an undamped
    pole (|Re p| <= UNDAMPED_RTOL*|p|) K is unbounded, and within HOLE_NEAR*|p| of a pole
    with |Re p| < HOLE_NEAR*|p| the pole's own partial fraction makes the Bauer-Fike bound of
    the other branches too wide once segments are narrower than HOLE_WIDTH*W; and where two
    branches stay within the bound of each other down to that width (a cluster: identical
    tracks, or two branches meeting on the unit circle).  There the grid's samples, refined
    around the poles (:func:`_frequency_grid`), decide alone.  A K without partial fractions
    (a defective A, or its modes too ill-conditioned) has no bound: its whole range is sampled.

    Returns
    -------
    proven : list of (a, b, nu)
        Segment [a, b] [rad/s] with exactly one crossing, of the eigenvalue nearest nu there.
    holes : list of (a, b)
        The intervals left to the samples [rad/s].

    Notes
    -----
    A segment still undecided after PROOF_LEVELS halvings (a crossing of multiplicity two,
    |lambda_j| = 1 tangentially, or branches the eigenvalue test cannot part) becomes a hole:
    its crossings come from the grid's samples, as around the poles.
    """
    if not sysm.modal_ok or not np.all(np.isfinite(sysm.rnorm)):
        return [], [(float(W[0]), float(W[-1]))]        # no partial fractions: no bound, all sampled
    holes = _undamped_holes(sysm, W)
    ends = np.unique(np.concatenate([W[::PROOF_STRIDE], W[-1:], np.ravel(holes)]))
    a, b = ends[:-1], ends[1:]
    mid = 0.5 * (a + b)
    keep = np.ones(a.size, bool)
    for lo, hi in holes:
        keep &= ~((mid > lo) & (mid < hi))
    a, b = a[keep], b[keep]
    found = []
    for level in range(PROOF_LEVELS + 1):
        cnt, _, ref, cluster = unit_segments(sysm, a, b, P)
        one = cnt == 1
        found += list(zip(a[one], b[one], ref[one]))
        und = cnt < 0
        last = level == PROOF_LEVELS or und.sum() > PROOF_MAX_SEGMENTS
        small = und & (((b - a) < HOLE_WIDTH * b) | last) & (cluster | _near_light_pole(sysm, a, b))
        holes += list(zip(a[small], b[small]))
        und &= ~small
        if not und.any():
            return found, _merged(holes)
        if last:        # still undecided (a tangential crossing, or branches the test cannot part):
            holes += list(zip(a[und], b[und]))          # left to the grid's samples, and said so
            return found, _merged(holes)
        mid = 0.5 * (a[und] + b[und])
        a, b = np.concatenate([a[und], mid]), np.concatenate([mid, b[und]])
    return found, holes


def _merged(intervals):
    """Touching or overlapping intervals (a, b) merged, sorted."""
    out = []
    for a, b in sorted(intervals):
        if out and a <= out[-1][1]:
            out[-1] = (out[-1][0], max(out[-1][1], b))
        else:
            out.append((float(a), float(b)))
    return out


def _near_light_pole(sysm, a, b):
    """Segments within HOLE_NEAR*|p| of a pole p of K with |Re p| < HOLE_NEAR*|p|."""
    p = sysm.poles[(sysm.poles.imag > 0) & (np.abs(sysm.poles.real) < HOLE_NEAR * np.abs(sysm.poles))]
    if p.size == 0:
        return np.zeros(a.size, bool)
    gap = np.maximum(0.0, np.maximum(a[:, None] - p.imag, p.imag - b[:, None]))
    return np.any(gap < HOLE_NEAR * np.abs(p), axis=1)


def _reconcile(sysm, W, nu, sampled, proven, holes, P):
    """The crossings: the sampled ones the proof confirms (one per proven segment), and the missed.

    A proven segment holding a sampled crossing keeps it (the numbers of the grid search); one
    holding none (two close crossings between grid points) gets its crossing solved on the
    segment itself, labelled with the branch whose grid eigenvalue is nearest.  A sampled
    crossing in a hole about an undamped pole stays (sampled); one anywhere else outside the
    proven segments would contradict the proof: it is dropped.
    """
    xs = np.array([x for x, _, _ in sampled])
    out = [c for c in sampled if any(lo <= c[0] <= hi for lo, hi in holes)]
    for a, b, ref in proven:
        inside = [i for i in range(len(sampled)) if a <= xs[i] <= b]
        if inside:
            out.append(sampled[min(inside, key=lambda i: abs(sampled[i][2] - ref))])
            continue
        g = lambda x, ref=ref: _nearest_log(sysm, x, P, ref)
        root = float(_bracketed_roots(g, np.array([a]), np.array([b]), g(np.array([a])),
                                      g(np.array([b])), BRACKET_ITERATIONS)[0])
        i = int(np.clip(np.searchsorted(W, root), 0, W.size - 1))
        w = _nu_phys(sysm, np.array([root]), P)[0]
        out.append((root, int(np.argmin(np.abs(nu[i] - ref))), complex(w[np.argmin(np.abs(w - ref))])))
    return sorted(out, key=lambda c: (c[1], c[0]))


def _nearest_log(sysm, x, P, ref):
    """ln|lambda| = Re log1p(-nu) of the eigenvalue of N(j*x) nearest ``ref``."""
    w = _nu_phys(sysm, np.asarray(x, float), P)
    pick = w[np.arange(w.shape[0]), np.argmin(np.abs(w - ref), axis=1)]
    return np.log1p(-pick).real


# ---------------------------------------------------------------- the map
@dataclass
class TrackMap(ResultMixin):
    """Result of :func:`track_map`: the several-track stability map.

    Attributes
    ----------
    model : TracksModel
    velocities : np.ndarray (nV,)
        Grid speeds [km/h].
    k : np.ndarray
        Spot numbers 0..kmax.
    roots : np.ndarray complex (nV, kmax + 1, m)
        The m chain roots per strip at each grid speed [1/rad].
    certified : np.ndarray bool (nV, kmax + 1, m)
    rhp_upper, rhp_real : np.ndarray int (nV,)
    failed_velocities : list of float
    failures : dict
        speed -> reasons.
    bands : list of TrackBand
    band_curves : dict
        (k, branch) -> list of (V, growth per revolution, Im s) along each band.
    """

    model: object
    velocities: np.ndarray
    k: np.ndarray
    roots: np.ndarray
    certified: np.ndarray
    cluster: np.ndarray
    rhp_upper: np.ndarray
    rhp_real: np.ndarray
    failed_velocities: list
    failures: dict
    bands: list
    band_curves: dict = field(default_factory=dict)

    @property
    def converged(self) -> bool:
        """True when no speed failed and every root's sign is proven."""
        return not self.failed_velocities and self.uncertified == 0

    @property
    def uncertified(self) -> int:
        """Number of grid roots whose sign is not proven."""
        return int(np.sum(~self.certified))

    def bands_at(self, v: float, real: bool = False) -> int:
        """Number of bands covering a speed [km/h] (k >= 1, or the real ones).

        Parameters
        ----------
        v : float
            Speed [km/h].
        real : bool
            Count the k = 0 bands instead.

        Returns
        -------
        int
        """
        return sum(1 for b in self.bands if (b.k == 0) == real and b.v_from <= v <= b.v_to)

    def bands_table(self) -> str:
        """Plain-text table of the unstable bands with their branch and mode."""
        r = float(self.model.r)
        m = self.model.m
        head = (f"{'k':>3}  {'br':>2}  {'from [km/h]':>14}  {'to [km/h]':>14}  {'peak growth/rev':>16}  "
                f"{'at [km/h]':>10}  {'growth/1000 km':>14}  mode (ratio, phase [deg] of tracks 2..{m})")
        shares = self.law_shares()
        if shares is not None:
            head += "  [Veen share, Sueoka share]"
        lines = [head, "-" * len(head)]
        for n, b in enumerate(self.bands):
            lo = ("<" if b.open_from else " ") + f"{b.v_from:13.6f}"
            hi = (">" if b.open_to else " ") + f"{b.v_to:13.6f}"
            md = ", ".join(f"{q:.3g} at {p:+.1f}"
                           for q, p in zip(b.mode["ratio"][1:], b.mode["phase_deg"][1:]))
            br = "off" if b.branch == "off-chain" else f"{b.branch_index:2d}"
            sh = ("" if shares is None else "  [-]" if shares[n] is None else
                  f"  [{shares[n]['veen']:.4f}, {shares[n]['sueoka']:.4f}]")
            lines.append(f"{b.k:3d}  {br:>2}  {lo}  {hi}  {b.max_growth_per_rev:16.4e}  "
                         f"{b.v_max_growth:10.3f}  {b.growth_per_1000km(r):14.4g}  "
                         f"{b.mode['label']}: {md}{sh}")
        if not self.bands:
            lines.append("no unstable band in this speed range")
        from .calibration import GROWTH_DEFINITION, wear_rate_text
        lines += [GROWTH_DEFINITION + " (r = track 1's radius)", wear_rate_text(self.model)]
        return "\n".join(lines)

    def law_shares(self) -> list | None:
        """Each band's share of each wear law at its peak (combined law, :func:`track_law_shares`).

        Returns
        -------
        list of dict or None
            Per band ``{"veen": .., "sueoka": ..}`` [-]; None unless the combined law applies.
        """
        return self._law_shares

    @cached_property
    def _law_shares(self) -> list | None:
        return track_law_shares(self.model, self.bands)

    def bands_csv(self) -> str:
        """The unstable bands as CSV (one header line; speeds [km/h], growth [-], phases [deg]).

        Returns
        -------
        str
            Columns k, root ("chain", "off-chain" or "real"), branch, v_from_kmh, v_to_kmh,
            open_from, open_to, peak_growth_per_rev, v_peak_kmh, growth_per_1000km (definition:
            :data:`stability.calibration.GROWTH_DEFINITION`, track 1's radius), mode, then
            ratio_i and phase_deg_i of every track (track 1 first).
        """
        r = float(self.model.r)
        m = self.model.m
        head = ("k,root,branch,v_from_kmh,v_to_kmh,open_from,open_to,peak_growth_per_rev,v_peak_kmh,"
                "growth_per_1000km,mode," + ",".join(f"ratio_{i + 1},phase_deg_{i + 1}" for i in range(m)))
        rows = [head]
        for b in self.bands:
            d = b.as_dict()
            md = ",".join(f"{q!r},{p!r}" for q, p in zip(b.mode["ratio"], b.mode["phase_deg"]))
            rows.append(f"{b.k},{d['root']},{b.branch_index},{b.v_from!r},{b.v_to!r},{int(b.open_from)},"
                        f"{int(b.open_to)},{b.max_growth_per_rev!r},{b.v_max_growth!r},"
                        f"{b.growth_per_1000km(r)!r},\"{b.mode['label']}\",{md}")
        return "\n".join(rows) + "\n"

    def to_dict(self) -> dict:
        """The JSON of ``stability-map`` for a several-track model.

        Returns
        -------
        dict
            Model, parameters, per-track radii and kappa, grid roots per branch,
            counts, failures and the bands (each with ``branch`` and ``mode``).
        """
        from .calibration import calibration_json
        fin = lambda a: np.where(np.isfinite(a), a, np.nan).tolist()
        return {
            "model": self.model.kind,
            "tracks": self.model.m,
            "parameters": self.model.parameters(),
            "radii_m": self.model.radii.tolist(),
            "kappa": self.model.kappa.tolist(),
            "cwear": self.model.cwear.tolist(),
            "velocities_kmh": [float(v) for v in self.velocities],
            "k": [int(x) for x in self.k],
            "roots": {"real": fin(self.roots.real), "imag": fin(self.roots.imag),
                      "certified": self.certified.tolist(), "cluster": self.cluster.tolist()},
            "rhp_upper": [int(x) for x in self.rhp_upper],
            "rhp_real": [int(x) for x in self.rhp_real],
            "failed_velocities": [float(v) for v in self.failed_velocities],
            "failures": [{"speed_kmh": float(v), "reasons": self.failures[v]}
                         for v in self.failed_velocities],
            "uncertified": self.uncertified,
            "bands": self._band_dicts(),
            "calibration": calibration_json(self.model),
        }

    def _band_dicts(self) -> list:
        """The bands for JSON, with growth per 1000 km and (combined law) ``law_share``."""
        r = float(self.model.r)
        out = [dict(b.as_dict(), growth_per_1000km=b.growth_per_1000km(r)) for b in self.bands]
        shares = self.law_shares()
        if shares is not None:
            for d, sh in zip(out, shares):
                d["law_share"] = sh
        return out

    def plot(self, ax=None, show_stable: bool = True):
        """Sueoka's chart of the tracks: bands by branch, coloured by growth, modes marked.

        Parameters
        ----------
        ax : matplotlib Axes, optional
            Where to draw (a new figure if None).
        show_stable : bool
            Also draw the stable grid roots (grey dots).

        Returns
        -------
        matplotlib Axes
        """
        return plot_track_map(self, ax=ax, show_stable=show_stable)


MODE_MARKERS = {"aligned": ("o", "aligned (in phase, ~0 deg)"),
                "staggered": ("s", "staggered (~180 deg)"),
                "diagonal": ("^", "diagonal (phase between)"),
                "track": ("D", "one track alone (decoupled)")}


def plot_track_map(tm: TrackMap, ax=None, show_stable: bool = True):
    """Draw a :class:`TrackMap`: speed [km/h] against spots, each band's mode marked at its peak.

    Parameters
    ----------
    tm : TrackMap
        The map.
    ax : matplotlib Axes, optional
        Where to draw.
    show_stable : bool
        Scatter the stable grid roots.

    Returns
    -------
    matplotlib Axes
    """
    import matplotlib.pyplot as plt
    from matplotlib.collections import LineCollection
    from matplotlib.colors import LogNorm

    if ax is None:
        _, ax = plt.subplots(figsize=(10, 6.5), constrained_layout=True)
    V = tm.velocities
    m = tm.model.m
    if show_stable:
        st = tm.roots.real <= 0
        VV = np.broadcast_to(V[:, None, None], tm.roots.shape)
        ax.scatter(VV[st], tm.roots.imag[st], s=1.0, c="0.8", marker=".", rasterized=True,
                   label="stable root (grid)")
    peaks = [b.max_growth_per_rev for b in tm.bands if b.max_growth_per_rev > 0]
    hi = max(peaks, default=1e-6)
    lo = max(min(peaks, default=1e-9), hi * 1e-4)
    norm = LogNorm(lo, hi)
    cmap = plt.get_cmap("plasma_r")
    off = lambda j: (j - 0.5 * (m - 1)) * 0.22 if m > 1 else 0.0
    for (k, j), pieces in tm.band_curves.items():
        for Vb, gb, yb in pieces:
            pts = np.column_stack([Vb, np.full(Vb.shape, k + off(j))])
            segs = np.stack([pts[:-1], pts[1:]], axis=1)
            lc = LineCollection(segs, cmap=cmap, norm=norm, linewidths=4 if j >= 0 else 2, capstyle="butt")
            lc.set_array(np.clip(0.5 * (gb[:-1] + gb[1:]), lo, hi))
            ax.add_collection(lc)
    for b in tm.bands:
        kind = b.mode["label"].split()[0]
        mk = MODE_MARKERS.get(kind, MODE_MARKERS["diagonal"])[0]
        y = b.k + off(b.branch_index - 1)
        ax.plot([b.v_max_growth], [y], mk, ms=7, mfc="white", mec="k", mew=1.0)
        ph = b.mode["phase_deg"][1]
        if kind == "track":
            ax.annotate(b.mode["label"].split()[1], (b.v_max_growth, y), xytext=(4, 4),
                        textcoords="offset points", fontsize=7)
        elif min(abs(ph), abs(abs(ph) - 180.0)) > 1.0:      # the phase where it is not 0 or 180
            ax.annotate(f"{ph:+.0f}°", (b.v_max_growth, y), xytext=(4, 4), textcoords="offset points",
                        fontsize=7)
        ends = [v for v, o in ((b.v_from, b.open_from), (b.v_to, b.open_to)) if not o]
        ax.plot(ends, [y] * len(ends), "|", color="k", ms=8, mew=1.0)
    sm = plt.cm.ScalarMappable(norm=norm, cmap=cmap)
    cb = ax.figure.colorbar(sm, ax=ax, pad=0.01)
    cb.set_label(r"growth per revolution $e^{2\pi\,\mathrm{Re}\,s}-1$ [-]")
    for kind, (mk, label) in MODE_MARKERS.items():
        ax.plot([], [], mk, ms=7, mfc="white", mec="k", ls="none", label=f"band peak: {label}")
    ax.plot([], [], color=cmap(0.6), lw=4, label="unstable band (branch offset in y; exact edges |)")
    if any(j < 0 for _, j in tm.band_curves):
        ax.plot([], [], color=cmap(0.6), lw=2, label="off-chain band: a root near a pole of K (lowest)")
    ax.set_xlim(V[0], V[-1])
    ax.set_ylim(0, int(tm.k[-1]) + 0.6)
    ax.set_xlabel("speed V [km/h]")
    ax.set_ylabel("Im s = number of spots (polygon order) on track 1 [-]")
    ax.set_title(f"Stability map, {model_title(tm.model)}, {m} tracks, "
                 f"r = {', '.join(f'{r:.4g}' for r in tm.model.radii)} m")
    ax.grid(alpha=0.3)
    ax.legend(loc="lower left", fontsize=8, framealpha=0.9, markerscale=1.5)
    return ax


# ---------------------------------------------------------------- branch roots along speed
class _Branches:
    """The crossing grid's branch data: the start of branch j's root at any (V, k)."""

    def __init__(self, sysm, W, nu):
        self.sysm, self.W, self.nu = sysm, W, nu

    def start(self, V, k, j):
        """Eigenvalue of branch j at W = Omega*k (nearest grid point, then the nearest eigenvalue).

        Parameters
        ----------
        V : array_like
            Speeds [km/h].
        k : array_like
            Spot numbers.
        j : array_like of int
            Branches (0-based).

        Returns
        -------
        Omega : np.ndarray
            Rotation speeds [rad/s].
        nu : np.ndarray complex
            The branch's eigenvalue of N(j*k).
        """
        V, k, j = np.broadcast_arrays(np.asarray(V, float), np.asarray(k, float), np.asarray(j, int))
        Om = V * KMH / self.sysm.r
        Wk = Om * k
        i = np.clip(np.searchsorted(self.W, Wk), 0, self.W.size - 1)
        ref = self.nu[i, j]
        if self.sysm.has_patch:           # the grid is the point contact's: scale it by F(j*k)^2
            F, _ = patch_filter(1j * k[..., None], self.sysm.phi, self.sysm.pressure)
            ref = ref * np.mean(F.real ** 2, axis=-1)
            w = _eigvals(self.sysm.N(1j * k, Om))
        else:
            w = _nu_phys(self.sysm, Wk.ravel()).reshape(Wk.shape + (self.sysm.m,))
        pick = np.take_along_axis(w, np.argmin(np.abs(w - ref[..., None]), axis=-1)[..., None], -1)[..., 0]
        return Om, pick

    def root(self, V, k, j, warm: dict | None = None):
        """Branch j's root s in strip k at speeds V (NaN where lost), its mode and convergence.

        Parameters
        ----------
        V : array_like
            Speeds [km/h].
        k : array_like
            Spot numbers.
        j : array_like of int
            Branches (0-based).
        warm : dict, optional
            Newton starts from the previous call's roots and eigenvalues (``delta``, ``nu``),
            where finite (a search whose speeds move little between calls); updated in place.

        Returns
        -------
        s : np.ndarray complex
            Roots [1/rad].
        v : np.ndarray complex
            Modes (v_1 = 1).
        converged : np.ndarray bool
        """
        if warm and "delta" in warm:
            V, k, j = np.broadcast_arrays(np.asarray(V, float), np.asarray(k, float), np.asarray(j, int))
            Om = V * KMH / self.sysm.r
            d0, n0 = warm["delta"], warm["nu"]
            ok = np.isfinite(d0) & np.isfinite(n0)
            if not ok.all():                         # lost ones start afresh from first order
                _, nf = self.start(V, k, j)
                n0 = np.where(ok, n0, nf)
                d0 = np.where(ok, d0, np.log1p(-nf) / TWO_PI)
            d, nu, v, conv = branch_roots(self.sysm, Om, k, n0, delta0=d0)
        else:
            Om, nu0 = self.start(V, k, j)
            d, nu, v, conv = branch_roots(self.sysm, Om, k, nu0)
        if warm is not None:
            warm["delta"], warm["nu"] = d, np.where(conv, nu, np.nan)
        return 1j * np.asarray(k, float) + d, v, conv


PEAK_GRID = 14              # interior points per step of the peak search (the bracket shrinks 7.5x)


def _grid_peak(f, a, b, n: int = PEAK_GRID):
    """Maximise unimodal f on [a, b] (vectorised over bands) to ``PEAK_XTOL``: n points per step.

    Each step evaluates f at n interior points of every bracket at once and keeps the two
    neighbours of the best (the maximum of a unimodal function lies between them), so the
    bracket shrinks by (n + 1)/2 per call of f: far fewer calls than a golden section's one
    point per call, each call costing little more (the roots are vectorised).

    Parameters
    ----------
    f : callable
        f(V) with V of shape (nbands, n) [km/h] -> values (nbands, n).
    a, b : np.ndarray (nbands,)
        Brackets [km/h].
    n : int
        Interior points per step.

    Returns
    -------
    x, fx : np.ndarray (nbands,)
        The best point [km/h] and f there.
    """
    a, b = np.array(a, float), np.array(b, float)
    t = np.linspace(0.0, 1.0, n + 2)
    best_x, best_f = 0.5 * (a + b), np.full(a.shape, -np.inf)
    rows = np.arange(a.size)
    while np.any(b - a > PEAK_XTOL):
        x = a[:, None] + (b - a)[:, None] * t[None, :]
        fx = f(x[:, 1:-1])
        i = np.argmax(fx, axis=1) + 1
        fi = fx[rows, i - 1]
        better = fi > best_f
        best_x = np.where(better, x[rows, i], best_x)
        best_f = np.where(better, fi, best_f)
        a, b = x[rows, i - 1], x[rows, i + 1]
    return best_x, best_f


def _golden(f, a, b):
    c = b - INV_PHI * (b - a)
    d = a + INV_PHI * (b - a)
    fc, fd = f(c), f(d)
    while np.any(b - a > PEAK_XTOL):
        left = fc > fd
        b = np.where(left, d, b)
        a = np.where(left, a, c)
        c_new = np.where(left, b - INV_PHI * (b - a), d)
        d_new = np.where(left, c, a + INV_PHI * (b - a))
        fn = f(np.where(left, c_new, d_new))
        fc, fd = np.where(left, fn, fd), np.where(left, fc, fn)
        c, d = c_new, d_new
    return np.where(fc > fd, c, d), np.maximum(fc, fd)


PATCH_NEWTON_STEPS = 12      # Newton steps of a patch band edge in (omega, V) from its seed


def _patch_edges(sysm, br, edges, w_lo, w_hi, vmin, vmax, kmax):
    """Band edges with contact patches: seeds with F frozen at F(j*k), Newton in (omega, V).

    With a patch N depends on omega itself, not only on W = Omega*omega (:theory:`patch`), so
    the edge conditions do not separate; the point-contact construction with P = F(j*k) gives
    the seeds (the patch moves edges only at second order), each refined on
    log1p(-nu_j(N(j*omega; V))) = 2*pi*j*(omega - k) to rounding.
    """
    r = sysm.r
    for k in range(1, kmax + 1):
        F, _ = patch_filter(np.full(sysm.m, 1j * k), sysm.phi, sysm.pressure)
        P = F.real
        if np.all(np.abs(P) < 1e-8):           # every track at a notch: the branch is neutral
            continue
        _, _, cross = branch_crossings(sysm, w_lo, w_hi, P)
        for Wc, j, nuc in cross:
            arg = np.log1p(-nuc).imag
            Om = TWO_PI * Wc / (TWO_PI * k + arg)
            V, om = Om * r / KMH, Wc / Om
            if not vmin * (1 - 1e-3) < V < vmax * (1 + 1e-3):
                continue
            ref = nuc

            def resid(o, v, ref=ref):
                """log1p(-nu) - 2*pi*j*(omega - k) of the eigenvalue nearest ref.

                Parameters
                ----------
                o : float
                    Im s of the root on the axis [1/rad].
                v : float
                    Speed [km/h].
                ref : complex
                    The branch's eigenvalue of N last seen.
                """
                w = _eigvals(sysm.N(np.array([1j * o]), np.array([v * KMH / r])))[0]
                nj = w[np.argmin(np.abs(w - ref))]
                return np.log1p(-nj) - TWO_PI * 1j * (o - k), nj

            for _ in range(PATCH_NEWTON_STEPS):
                r0, ref = resid(om, V)
                hw, hv = 1e-7, 1e-7 * V
                jw = (resid(om + hw, V, ref)[0] - r0) / hw
                jv = (resid(om, V + hv, ref)[0] - r0) / hv
                det = jw.real * jv.imag - jv.real * jw.imag
                d_om = (r0.real * jv.imag - jv.real * r0.imag) / det
                d_v = (jw.real * r0.imag - r0.real * jw.imag) / det
                om, V = om - d_om, V - d_v
                if abs(d_v) <= 1e-12 * abs(V):
                    break
            if vmin < V < vmax and np.isfinite(V):
                # the branch index at the edge: the point-contact grid's branch nearest ref/F^2
                i = np.clip(np.searchsorted(br.W, om * V * KMH / r), 0, br.W.size - 1)
                jj = int(np.argmin(np.abs(br.nu[i] * np.mean(P ** 2) - ref)))
                edges[(k, jj)].append(float(V))


def _notch_branch(sysm, br, V, k, j) -> np.ndarray:
    """Branches j of strip k whose root is the exact neutral s = j*k of a patch notch.

    As :func:`stability.tracks_roots.track_roots`: with n tracks at a notch (|F_i(j*k)| below
    PATCH_NOTCH) the n branches of smallest |nu(j*k)| are s = j*k at every speed, never a band.
    """
    from .tracks_roots import PATCH_NOTCH
    out = np.zeros(np.shape(k), bool)
    if not sysm.has_patch or np.size(k) == 0:
        return out
    F, _ = patch_filter(1j * np.asarray(k, float)[:, None], sysm.phi[None, :], sysm.pressure)
    nn = np.sum(np.abs(F) < PATCH_NOTCH, axis=1)
    rows = np.flatnonzero(nn > 0)
    if rows.size:
        Om, nu0 = br.start(V[rows], k[rows], j[rows])
        w = _eigvals(sysm.N(1j * np.asarray(k[rows], float), Om))
        below = np.sum(np.abs(w) < np.abs(nu0)[:, None], axis=1)
        out[rows] = below < nn[rows]
    return out


def track_bands(sysm: TrackSystem, vmin: float, vmax: float, kmax: int, curve_points: int = 60):
    """Every (k, branch) band of a point-contact several-track model in (vmin, vmax) [km/h].

    Parameters
    ----------
    sysm : TrackSystem
    vmin, vmax : float
        Speed range [km/h].
    kmax : int
        Highest spot number.
    curve_points : int
        Points per band of the drawn growth curve.

    Returns
    -------
    bands : list of TrackBand
    curves : dict
        (k, branch) -> list of (V, growth, Im s).
    unresolved : list
        (k, branch, from, to) where the branch root was lost.
    """
    r = sysm.r
    m = sysm.m
    w_lo = 0.5 * vmin * KMH / r
    w_hi = (kmax + 0.5) * vmax * KMH / r
    W, nu, cross = branch_crossings(sysm, w_lo, w_hi)
    br = _Branches(sysm, W, nu)
    edges = {(k, j): [] for k in range(1, kmax + 1) for j in range(m)}
    if sysm.has_patch:
        _patch_edges(sysm, br, edges, w_lo, w_hi, vmin, vmax, kmax)
    for Wc, j, nuc in ([] if sysm.has_patch else cross):
        arg = np.log1p(-nuc).imag
        for k in range(1, kmax + 1):
            Om = TWO_PI * Wc / (TWO_PI * k + arg)
            V = Om * r / KMH
            if vmin < V < vmax:
                edges[(k, j)].append(V)
    ks, js, lo, hi = [], [], [], []
    for (k, j), e in edges.items():
        pts = np.concatenate([[vmin], np.sort(e), [vmax]])
        ks += [k] * (pts.size - 1)
        js += [j] * (pts.size - 1)
        lo += list(pts[:-1])
        hi += list(pts[1:])
    ks, js, lo, hi = (np.array(x) for x in (ks, js, lo, hi))
    s_mid, _, conv = br.root(0.5 * (lo + hi), ks, js)
    unresolved = [(int(k), int(j) + 1, float(a), float(b))
                  for k, j, a, b, c in zip(ks, js, lo, hi, conv) if not c]
    unstable = conv & (s_mid.real > 0) & ~_notch_branch(sysm, br, 0.5 * (lo + hi), ks, js)
    runs = []
    for (k, j) in edges:
        sel = np.flatnonzero((ks == k) & (js == j))
        u = unstable[sel]
        i = 0
        while i < u.size:
            if u[i]:
                i0 = i
                while i + 1 < u.size and u[i + 1]:
                    i += 1
                runs.append((k, j, lo[sel[i0]], hi[sel[i]], i0 == 0, i == u.size - 1))
            i += 1
    if not runs:
        return [], {}, unresolved
    bk = np.array([x[0] for x in runs])
    bj = np.array([x[1] for x in runs])
    ba = np.array([x[2] for x in runs])
    bb = np.array([x[3] for x in runs])
    t = np.linspace(0.0, 1.0, PEAK_SAMPLES)
    samp = ba[:, None] + (bb - ba)[:, None] * t[None, :]
    Rs = np.nan_to_num(br.root(samp, bk[:, None], bj[:, None])[0].real, nan=-np.inf)
    i = np.argmax(Rs, axis=1)
    rows = np.arange(len(runs))
    a0 = samp[rows, np.maximum(i - 1, 0)]
    b0 = samp[rows, np.minimum(i + 1, samp.shape[1] - 1)]
    warm: dict = {}                 # the search moves little between steps: Newton from the last roots
    f = lambda V: np.nan_to_num(br.root(V, bk[:, None], bj[:, None], warm=warm)[0].real, nan=-np.inf)
    vpk, repk = _grid_peak(f, a0.astype(float), b0.astype(float))
    better = Rs[rows, i] > repk
    vpk = np.where(better, samp[rows, i], vpk)
    s_pk, v_pk, _ = br.root(vpk, bk, bj)
    bands = []
    for n, (k, j, a, b, of, ot) in enumerate(runs):
        rp = float(s_pk[n].real) if np.isfinite(s_pk[n]) else float(repk[n])
        bands.append(TrackBand(k=int(k), v_from=float(a), v_to=float(b), open_from=bool(of), open_to=bool(ot),
                               max_growth_per_rev=float(np.expm1(TWO_PI * rp)), v_max_growth=float(vpk[n]),
                               max_re=rp, branch=f"branch {j + 1}", branch_index=int(j) + 1,
                               mode=mode_of(v_pk[n]), s_peak=complex(s_pk[n]),
                               spots=tuple([float(s_pk[n].imag)] * m)))
    tc = np.linspace(0.0, 1.0, curve_points)
    Vc = ba[:, None] + (bb - ba)[:, None] * tc[None, :]
    sc = br.root(Vc, bk[:, None], bj[:, None])[0]
    curves: dict = {}
    for n, b in enumerate(bands):
        curves.setdefault((b.k, b.branch_index - 1), []).append(
            (Vc[n], np.expm1(TWO_PI * np.maximum(np.nan_to_num(sc[n].real), 0.0)), sc[n].imag))
    bands.sort(key=lambda b: (b.k, b.v_from, b.branch_index))
    return bands, curves, unresolved


POLE_EDGE_STEPS = 48          # bisection steps of a pole root's band edge (dv/2^48: rounding)
POLE_EDGE_XTOL = 1e-7         # km/h: the edges' tolerance (as stability.sweep.EDGE_XTOL)


def _pole_unstable(sysm, V, n, k):
    """The root near pole n at speeds V: its value and whether it is unstable with label k."""
    from .tracks_roots import pole_roots
    z = pole_roots(sysm, np.asarray(V, float) * KMH / sysm.r)[0][:, n]
    lab = np.maximum(1, np.rint(np.nan_to_num(z.imag, nan=-1.0))).astype(int)
    return z, (np.nan_to_num(z.real, nan=-1.0) > 0) & (z.imag > 0) & (lab == k)


def pole_mode(sysm, s, Omega) -> np.ndarray:
    """The mode v of a root s that no eigen-branch carries (a root near a pole of K).

    v spans the null space of e^(2*pi*s) I - M(s) = expm1(2*pi*s) I + N(s) (its smallest
    right singular vector), normalised v_1 = 1.

    Parameters
    ----------
    sysm : TrackSystem
    s : complex
        The root [1/rad].
    Omega : float
        Rotation speed [rad/s].

    Returns
    -------
    np.ndarray complex (m,)
    """
    A = np.expm1(TWO_PI * s) * np.eye(sysm.m) + sysm.N(np.array([s]), np.array([Omega]))[0]
    v = np.linalg.svd(A)[2][-1].conj()
    return v / v[0] if abs(v[0]) > 0 else v


def _run_edges(V, j0, j1, inside) -> list[float]:
    """The two edges [km/h] of the run V[j0..j1] of unstable grid speeds, each bisected to
    ``POLE_EDGE_XTOL`` against the stable neighbour (an end of the speed range stays open).

    Parameters
    ----------
    V : np.ndarray
        Grid speeds [km/h].
    j0, j1 : int
        First and last index of the run (inclusive).
    inside : callable
        inside(v) -> bool: v [km/h] is still unstable in this band.

    Returns
    -------
    list of float
        [v_from, v_to] [km/h].
    """
    ends = []
    for i_out, i_in, is_open in ((j0 - 1, j0, j0 == 0), (j1 + 1, j1, j1 == V.size - 1)):
        if is_open:                      # the band runs past the speed range
            ends.append(float(V[i_in]))
            continue
        a, b = float(V[i_out]), float(V[i_in])
        for _ in range(POLE_EDGE_STEPS):
            if abs(b - a) <= POLE_EDGE_XTOL:
                break
            mid = 0.5 * (a + b)
            a, b = (a, mid) if inside(mid) else (mid, b)
        ends.append(0.5 * (a + b))
    return ends


def pole_bands(sysm, V: np.ndarray, prs: np.ndarray, kmax: int):
    """Bands of the unstable roots near the poles of K (off-chain bands, :theory:`tracks`).

    A lightly damped or undamped mode of K can be driven unstable by the wear: its root
    (:func:`stability.tracks_roots.pole_roots`) then has Re s > 0 and is counted in
    ``rhp_upper``, so it makes a band as in the one-track map (:mod:`stability.sweep`): a run
    of grid speeds where the root near pole n is unstable with the label
    k = max(1, round(Im s)), each edge bisected on the root to ``POLE_EDGE_XTOL``, the peak
    refined by a golden-section search, the mode at the peak from :func:`pole_mode`.

    Parameters
    ----------
    sysm : TrackSystem
    V : np.ndarray (nV,)
        Grid speeds [km/h].
    prs : np.ndarray complex (nV, npoles)
        The roots near the poles at the grid speeds [1/rad].
    kmax : int
        Highest spot number.

    Returns
    -------
    bands : list of TrackBand
        Branch "off-chain", ``branch_index`` 0.
    curves : dict
        (k, -1) -> list of (V, growth per revolution, Im s).
    """
    bands, curves = [], {}
    z = np.asarray(prs)
    lab = np.maximum(1, np.rint(np.nan_to_num(z.imag, nan=-1.0))).astype(int)
    uns = (np.nan_to_num(z.real, nan=-1.0) > 0) & (z.imag > 0) & (z.imag < kmax + 0.5)
    for n in range(z.shape[1]):
        for j0, j1 in true_runs(uns[:, n], lab[:, n]):
            k = int(lab[j0, n])
            ends = _run_edges(V, j0, j1, lambda v, n=n, k=k: bool(_pole_unstable(sysm, [v], n, k)[1][0]))
            Vs = V[j0:j1 + 1]
            re = z[j0:j1 + 1, n].real
            i = int(np.argmax(re))
            vpk, repk = float(Vs[i]), float(re[i])
            if 0 < i < Vs.size - 1:
                def f(v, n=n, k=k):
                    """Re s of the root near pole n where it is unstable with label k, else -inf.

                    Parameters
                    ----------
                    v : np.ndarray
                        Speeds [km/h].
                    """
                    zz, u = _pole_unstable(sysm, v, n, k)
                    return np.where(u, zz.real, -np.inf)

                vg, rg = _golden(f, np.array([float(Vs[i - 1])]), np.array([float(Vs[i + 1])]))
                if rg[0] > repk:
                    vpk, repk = float(vg[0]), float(rg[0])
            s_pk = complex(_pole_unstable(sysm, [vpk], n, k)[0][0])
            v_mode = pole_mode(sysm, s_pk, vpk * KMH / sysm.r)
            bands.append(TrackBand(k=k, v_from=ends[0], v_to=ends[1], open_from=bool(j0 == 0),
                                   open_to=bool(j1 == V.size - 1),
                                   max_growth_per_rev=float(np.expm1(TWO_PI * repk)), v_max_growth=vpk,
                                   max_re=repk, branch="off-chain", branch_index=0, mode=mode_of(v_mode),
                                   s_peak=s_pk, spots=tuple([float(s_pk.imag)] * sysm.m)))
            Vc = np.concatenate([[ends[0]], Vs, [ends[1]]])
            zc = _pole_unstable(sysm, Vc, n, k)[0]
            curves.setdefault((k, -1), []).append(
                (Vc, np.expm1(TWO_PI * np.maximum(np.nan_to_num(zc.real), 0.0)), zc.imag))
    return bands, curves


def _real_unstable(roots0):
    """Unstable real roots of strip 0, largest first: (nV, m) Re s, -inf where none."""
    re = np.where((roots0.imag == 0) & (np.nan_to_num(roots0.real, nan=-1.0) > 0), roots0.real, -np.inf)
    return -np.sort(-re, axis=1)


def _real_bands(model, sysm, V, roots0, modes0) -> list:
    """The k = 0 bands: unstable real roots (a negative wear coefficient, a K with K(0) < 0).

    As the one-track map's real bands: layer n is the run of grid speeds with at least n
    unstable real roots (strip 0 holds m roots), each edge bisected on
    :func:`stability.tracks_roots.track_roots` at trial speeds (strip 0 only) to
    ``POLE_EDGE_XTOL``; the peak is the largest grid root of the layer and its mode the
    root's eigenvector.  Returns a list of TrackBand (branch "real").
    """
    from .tracks_roots import track_roots
    rs = _real_unstable(roots0)
    layers = np.sum(np.isfinite(rs), axis=1)

    def n_at(v):
        """Number of unstable real roots at speed v [km/h] (strip 0, counted as the map does)."""
        t = track_roots(model, [v], 1, sysm=sysm, poles=False, count=False)
        return int(np.sum(np.isfinite(_real_unstable(t.roots[:, 0]))))

    out = []
    for layer in range(1, int(layers.max()) + 1):
        present = layers >= layer
        for j0, j1 in true_runs(present):
            ends = _run_edges(V, j0, j1, lambda v, layer=layer: n_at(v) >= layer)
            seg = rs[j0:j1 + 1, layer - 1]
            i = j0 + int(np.argmax(seg))
            re = float(rs[i, layer - 1])
            jb = int(np.flatnonzero(roots0[i].real == re)[0])
            v0 = modes0[i, jb]
            out.append(TrackBand(k=0, v_from=ends[0], v_to=ends[1], open_from=bool(j0 == 0),
                                 open_to=bool(j1 == V.size - 1),
                                 max_growth_per_rev=float(np.expm1(TWO_PI * re)),
                                 v_max_growth=float(V[i]), max_re=re, branch="real", branch_index=jb + 1,
                                 mode=mode_of(v0 if np.all(np.isfinite(v0)) else np.ones(model.m)),
                                 s_peak=complex(roots0[i, jb]), spots=tuple([0.0] * model.m)))
    return out


def track_law_kappas(model):
    """Each track's (kappa_veen, kappa_s) [m/N] under the combined law, or None (:theory:`wear-laws`).

    Parameters
    ----------
    model : TracksModel

    Returns
    -------
    tuple of np.ndarray (m,) or None
        None unless some track has ``wear_law = "combined"`` and kappa is not pinned.
    """
    if "combined" not in tuple(model.wear_laws) or getattr(model, "kappa_pin", None) is not None:
        return None
    if hasattr(model, "_law_kappas"):                 # a user-given K: each track's own laws
        kv, ks = model._law_kappas()
        return np.asarray(kv, float), np.asarray(ks, float)
    from .wear import law_kappas                      # the two-rib tyre: the tyre's, per rib
    kv, ks = (float(x) for x in law_kappas(model.tyre))
    side = 2.0 * (1.0 + model.sigma * model.rib_split)
    return kv * side, ks * side


def track_law_shares(model, bands, sysm: TrackSystem | None = None) -> list | None:
    """Each band's share of each wear law in its peak growth (combined law, :theory:`wear-laws`).

    At the peak root s (chain, off-chain or real alike) with A(s) = e^(2*pi*s) I - M(s) and its
    left and right null vectors u, v, scaling one law's coefficients by (1 + t) moves the root by
    ds/dt = -u^H diag(kappa_law/kappa) N(s) v / u^H A'(s) v (implicit functions, first order), and
    the law's share is Re(ds/dt)/Re s (the shares add to 1 to first order in kappa, as for one
    track: :func:`stability.wear.law_shares`).

    Parameters
    ----------
    model : TracksModel
    bands : list of TrackBand
        Bands with ``s_peak`` [1/rad] and ``v_max_growth`` [km/h].
    sysm : TrackSystem, optional

    Returns
    -------
    list of dict or None
        ``{"veen": .., "sueoka": ..}`` [-] per band (None where the peak root is unknown);
        None unless the combined law applies (:func:`track_law_kappas`).
    """
    laws = track_law_kappas(model)
    if laws is None:
        return None
    sysm = TrackSystem(model) if sysm is None else sysm
    kap = sysm.kappa
    out = []
    for b in bands:
        s = complex(b.s_peak)
        if not np.isfinite(s) or s.real == 0:
            out.append(None)
            continue
        Om = np.array([b.v_max_growth * KMH / sysm.r])
        N, dN = sysm.N(np.array([s]), Om, derivative=True)
        N, dN = N[0], dN[0]
        e = np.exp(TWO_PI * s)
        A = (e - 1.0) * np.eye(sysm.m) + N
        U, _, Vh = np.linalg.svd(A)
        u, v = U[:, -1], Vh[-1].conj()
        den = u.conj() @ (TWO_PI * e * v + dN @ v)
        sh = {}
        for name, kl in zip(("veen", "sueoka"), laws):
            with np.errstate(divide="ignore", invalid="ignore"):
                ratio = np.where(kap != 0, kl / kap, 0.0)
            ds = -(u.conj() @ (ratio[:, None] * N) @ v) / den
            sh[name] = float(ds.real / s.real)
        out.append(sh)
    return out


def track_map(model, vmin: float, vmax: float, dv: float = 0.1, kmax: int = 15,
              progress: bool | None = None, force: bool = False) -> TrackMap:
    """The stability map of a several-track model with equal radii (:theory:`tracks`).

    Parameters
    ----------
    model : TracksModel
        Equal radii and point contacts (unequal radii: :mod:`stability.tracks_unequal`).
    vmin, vmax : float
        Speed range [km/h].
    dv : float
        Grid step [km/h] (the bands are exact whatever the grid).
    kmax : int
        Highest spot number.
    progress : bool, optional
        Progress bar on stderr.
    force : bool
        Go on even when the work is estimated above the budget (:mod:`stability.budget`).

    Returns
    -------
    TrackMap

    Raises
    ------
    ParameterError
        Bad sweep arguments, or a contact patch (not supported by the band search).
    WorkBudgetError
        The map is estimated above the budget and not ``force``.
    """
    from .budget import check_work, track_map_work
    from .sweep import check_sweep_arguments, speed_grid
    check_sweep_arguments(vmin, vmax, dv, kmax)
    check_work(track_map_work(model, float(vmin), float(vmax), float(dv), int(kmax)), force)
    if not model.equal_radii:
        from .tracks_unequal import unequal_map
        return unequal_map(model, vmin, vmax, dv=dv, kmax=kmax, progress=progress)
    sysm = TrackSystem(model)
    V = speed_grid(float(vmin), float(vmax), float(dv))
    parts = []
    bar = Progress(V.size, "roots", enabled=progress)
    try:
        for a in range(0, V.size, CHUNK):
            parts.append(track_roots(model, V[a:a + CHUNK], kmax, sysm=sysm))
            bar.update(min(CHUNK, V.size - a))
    finally:
        bar.close()
    roots = np.concatenate([p.roots for p in parts])
    cert = np.concatenate([p.certified for p in parts])
    clus = np.concatenate([p.cluster for p in parts])
    rhp_u = np.concatenate([p.rhp_upper for p in parts])
    rhp_r = np.concatenate([p.rhp_real for p in parts])
    failures: dict = {}
    for p in parts:
        failures.update(p.failures)
    bands, curves, unresolved = track_bands(sysm, float(vmin), float(vmax), int(kmax))
    if parts and parts[0].pole_roots is not None:
        prs = np.concatenate([p.pole_roots for p in parts])
        pole_b, pole_c = pole_bands(sysm, V, prs, int(kmax))
        bands += pole_b
        for key, pieces in pole_c.items():
            curves.setdefault(key, []).extend(pieces)
    # real (k = 0) bands: the strip-0 roots' signs do not depend on speed
    if (rhp_r > 0).any():
        bands += _real_bands(model, sysm, V, roots[:, 0], np.concatenate([p.modes for p in parts])[:, 0])
    bands.sort(key=lambda b: (b.k, b.v_from, b.branch_index))
    tm = TrackMap(model=model, velocities=V, k=np.arange(kmax + 1), roots=roots, certified=cert, cluster=clus,
                  rhp_upper=rhp_u, rhp_real=rhp_r, failed_velocities=[], failures=failures, bands=bands,
                  band_curves=curves)
    for (k, j, a, b) in unresolved:
        for v in V[(V >= a) & (V <= b)]:
            failures.setdefault(float(v), []).append(f"k = {k}, branch {j}: the root was lost between edges")
    for i, v in enumerate(V):
        if float(v) in failures:
            continue
        if tm.bands_at(v) != rhp_u[i]:
            failures[float(v)] = [f"{tm.bands_at(v)} bands but {int(rhp_u[i])} certified unstable roots"]
        elif tm.bands_at(v, real=True) != rhp_r[i]:
            failures[float(v)] = [f"{tm.bands_at(v, real=True)} real bands but {int(rhp_r[i])} certified "
                                  "unstable real roots"]
    tm.failed_velocities = sorted(failures)
    return tm
