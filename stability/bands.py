"""Exact unstable speed bands of the wear chain, solved for (omega, V) directly.

A band edge is a speed V at which the k-spot root crosses the imaginary axis:
s_k = j*omega with e^(2*pi*j*omega) = mu(j*omega).  The multiplier in physical
frequency, mu(lambda) = 1 - Cwear + Cwear*H(lambda) (lambda = Omega*s [rad/s],
:theory:`wear-loop`), does not depend on speed, so the edge conditions separate:

* modulus: |mu(j*W)| = 1 at the physical frequency W = Omega*omega [rad/s]: a
  speed-independent scalar equation, solved once for all its roots W* (the unit
  crossings) by Brent's method on ln|mu(j*W)|;
* phase: 2*pi*omega = arg mu(j*W*) + 2*pi*k, so for every k the edge lies at
  Omega = 2*pi*W*/(2*pi*k + arg mu(j*W*)), i.e. V = 3.6*r*Omega [km/h].

Every crossing of Re s_k(V) = 0 is one of these (W*, k) pairs, so the edges of
all spot numbers come from a handful of scalar solves, exact to rounding, and no
band is missed however coarse the speed grid is.  Which intervals between edges
are unstable is decided by the exact root at each interval's midpoint.  The peak
growth in a band is found by golden-section search on the exact root Re s_k(V),
bracketed by a sampling of the band (and the first-order peaks of |mu(j*W)|).

Growth per revolution is e^(2*pi*Re s) - 1; per 1000 km it is
(1 + growth)^(1e6/(2*pi*r)).
"""
from __future__ import annotations

from dataclasses import dataclass, field
import math

import numpy as np

from .characteristic import KMH, TWO_PI, WearLoopBatch
from .errors import ParameterError
from .modes import mode_of
from .wearloop.edges import branch_set

__all__ = ["Band", "true_runs", "chain_bands", "BandSearch", "roots_beside_chain_bands", "peak_search",
           "bisect_edges", "ONE_TRACK_MODE", "XTOL", "XTOL_RANGE", "check_xtol", "PEAK_SAMPLES"]

PEAK_SAMPLES = 33         # exact roots sampled in each band to bracket its maxima
#: The default tolerance [km/h] of every band edge found by bisection on certified roots and of
#: every peak speed (``xtol`` of :func:`stability.sweep.stability_map` and the band functions);
#: the chain's edges from the edge equations are exact to rounding whatever it is.
XTOL = 1e-7
XTOL_RANGE = (1e-12, 1.0)  # km/h: the xtol a call may ask for


def true_runs(mask, labels=None) -> list[tuple[int, int]]:
    """The runs of consecutive True entries of ``mask`` (of equal ``labels``, if given).

    The one rule by which neighbouring unstable grid speeds form one band.

    Parameters
    ----------
    mask : array_like of bool
        One entry per grid speed.
    labels : array_like, optional
        A run also ends where the label changes (e.g. the spot number of a root).

    Returns
    -------
    list of (int, int)
        (first, last) index of each run, inclusive, in order.
    """
    mask = np.asarray(mask, bool)
    same = np.ones(max(mask.size - 1, 0), bool) if labels is None else \
        np.asarray(labels)[1:] == np.asarray(labels)[:-1]
    cont = mask[1:] & mask[:-1] & same                 # j and j + 1 in one run
    starts = np.flatnonzero(mask & np.concatenate([[True], ~cont]))
    ends = np.flatnonzero(mask & np.concatenate([~cont, [True]]))
    return [(int(a), int(b)) for a, b in zip(starts, ends)]


#: The mode of one track's root (there are no other tracks to compare).
ONE_TRACK_MODE = {"ratio": [1.0], "phase_deg": [0.0], "label": "one track"}


@dataclass
class Band:
    """Speed interval where a root is unstable (Re s > 0), for any number of tracks.

    Attributes
    ----------
    k : int
        Spot number (of track 1): the strip of the root, round(Im s) (>= 1 off the real axis).
    v_from, v_to : float
        Edges [km/h] (exact crossings of Re s = 0, or the range ends if open).
    open_from, open_to : bool
        The band continues below vmin / above vmax.
    max_growth_per_rev : float
        Peak growth per revolution e^(2*pi*Re s) - 1 [-] in the band.
    v_max_growth : float
        Speed of the peak [km/h].
    max_re : float
        Re s at the peak [1/rad].
    branch : str
        Which root: "chain" (a wear-chain root of strip k), "off-chain" (a root near a pole
        of K, ``RootSet.mechanical``; k is its nearest spot number round(Im s) >= 1) or
        "real" (a real root, k = 0).  Bands with k >= 1 at a speed number ``rhp_upper``
        there, real bands ``rhp_real``.
    branch_index : int
        The eigen-branch of the chain root (1..m; 1 for one track), the track whose chain the
        root continues (unequal radii), or 0 for an off-chain band.
    mode : dict
        The mode at the band's peak: ``ratio`` and ``phase_deg`` per track (track 1 first)
        and ``label`` (aligned, staggered, diagonal (x deg), track i alone; "one track").
    s_peak : complex
        The root at the peak [1/rad] (Im s: spots on track 1).
    spots : tuple of float
        Each track's own number of waves per revolution at the peak, Im(s)*r_i/r_1.
    """

    k: int
    v_from: float
    v_to: float
    open_from: bool
    open_to: bool
    max_growth_per_rev: float
    v_max_growth: float
    max_re: float
    branch: str = "chain"
    branch_index: int = 1
    mode: dict = field(default_factory=lambda: dict(ONE_TRACK_MODE))
    s_peak: complex = complex("nan")
    spots: tuple = ()

    def growth_per_1000km(self, r: float) -> float:
        """Amplitude factor gained over 1000 km at the peak, minus 1 [-] (:theory:`delay-equation`).

        (1 + growth per revolution)^(1e6/(2*pi*r)) - 1.

        Parameters
        ----------
        r : float
            Wheel radius [m].

        Returns
        -------
        float
            Growth over 1000 km [-].
        """
        revs = 1e6 / (2 * math.pi * r)
        exponent = revs * math.log1p(self.max_growth_per_rev)
        return math.expm1(exponent) if exponent < 709.0 else math.inf      # inf past 1e308

    def as_dict(self) -> dict:
        """The band as JSON-ready numbers (speeds in km/h, growth per revolution [-]), any m.

        Returns
        -------
        dict
            ``k``, ``branch`` (chain, off-chain, real), ``branch_index``, the edges and
            whether they are open, the peak growth and its speed, ``mode``, ``s_peak``
            [Re, Im] [1/rad] and ``spots_per_track``.
        """
        s = complex(self.s_peak)
        return {"k": self.k, "branch": self.branch, "branch_index": int(self.branch_index),
                "v_from": self.v_from, "v_to": self.v_to,
                "open_from": self.open_from, "open_to": self.open_to,
                "max_growth_per_rev": self.max_growth_per_rev, "v_max_growth": self.v_max_growth,
                "mode": {"ratio": [float(x) for x in self.mode["ratio"]],
                         "phase_deg": [float(x) for x in self.mode["phase_deg"]],
                         "label": self.mode["label"]},
                "s_peak": [float(s.real), float(s.imag)],
                "spots_per_track": [float(x) for x in self.spots]}


@dataclass
class BandSearch:
    """All bands of one parameter set, with the curves drawn in the chart.

    Attributes
    ----------
    bands : list of Band
        The unstable bands, speeds in km/h.
    curves : dict
        k -> list of (V [km/h], growth per revolution [-], Im s [1/rad]) arrays along each band.
    edges : dict
        k -> exact edge speeds [km/h] in the range.
    unresolved : list of (k, from, to)
        Intervals [km/h] between edges where Newton's method lost the k-spot root
        (e.g. an undamped mode exactly at resonance with it): their stability is not
        decided here, and the map reports them as failures.
    """

    bands: list
    curves: dict         # k -> list of (V, growth per revolution, Im s) arrays along each band
    edges: dict          # k -> exact edge speeds [km/h] in the range
    unresolved: list = field(default_factory=list)   # (k, from, to [km/h]) where the root was lost


PEAK_GRID = 14              # interior points per step of the peak search (the bracket shrinks 7.5x)
EDGE_STEPS = 60             # bisection steps at most (dv/2^60: far past rounding)


def peak_search(f, a, b, n: int = PEAK_GRID, xtol: float = XTOL):
    """Maximise unimodal f on [a, b], vectorised over bands: the one peak search of every band.

    Each step evaluates f at n interior points of every bracket at once and keeps the two
    neighbours of the best (the maximum of a unimodal function lies between them), so the
    bracket shrinks by (n + 1)/2 per call of f: far fewer calls than a golden section's one
    point per call, each call costing little more (the roots are vectorised).

    Parameters
    ----------
    f : callable
        f(V) with V of shape (nbands, n) [km/h] -> values (nbands, n) (-inf where the
        band's root is absent).
    a, b : np.ndarray (nbands,)
        Brackets [km/h].
    n : int
        Interior points per step.
    xtol : float
        Width of the final bracket [km/h].

    Returns
    -------
    x, fx : np.ndarray (nbands,)
        The best point [km/h] and f there.
    """
    a, b = np.array(a, float), np.array(b, float)
    t = np.linspace(0.0, 1.0, n + 2)
    best_x, best_f = 0.5 * (a + b), np.full(a.shape, -np.inf)
    rows = np.arange(a.size)
    while np.any(b - a > xtol):
        x = a[:, None] + (b - a)[:, None] * t[None, :]
        fx = f(x[:, 1:-1])
        i = np.argmax(fx, axis=1) + 1
        fi = fx[rows, i - 1]
        better = fi > best_f
        best_x = np.where(better, x[rows, i], best_x)
        best_f = np.where(better, fi, best_f)
        a, b = x[rows, i - 1], x[rows, i + 1]
    return best_x, best_f


def bisect_edges(inside, v_out, v_in, xtol: float = XTOL):
    """The speeds [km/h] between v_out (outside a band) and v_in (inside) where it begins:
    the one edge bisection of every band found on certified roots, vectorised over edges.

    Parameters
    ----------
    inside : callable
        inside(V, idx) with V (n_live,) [km/h] the trial speeds of the brackets ``idx``
        (indices into the brackets still open) -> int (n_live,): 1 where the band's root is
        unstable there, 0 where not, -1 where the trial speed's roots could not be proven
        (that bracket stops: its edge is known only to lie in it).
    v_out, v_in : array_like (n,)
        Brackets [km/h]: outside and inside the band.
    xtol : float
        Width of the final bracket [km/h].

    Returns
    -------
    edges : np.ndarray (n,)
        The edges [km/h] (midpoints of the final brackets).
    unknown : np.ndarray bool (n,)
        Brackets stopped by a trial speed whose roots could not be proven.
    """
    a, b = np.array(v_out, float), np.array(v_in, float)
    unknown = np.zeros(a.size, bool)
    for _ in range(EDGE_STEPS):
        live = (np.abs(b - a) > xtol) & ~unknown
        if not live.any():
            break
        mid = 0.5 * (a + b)
        ins = np.zeros(a.size, int)
        ins[live] = np.asarray(inside(mid[live], np.flatnonzero(live)), int)
        unknown |= live & (ins < 0)
        live &= ins >= 0
        b = np.where(live & (ins > 0), mid, b)
        a = np.where(live & (ins == 0), mid, a)
    return 0.5 * (a + b), unknown


def check_xtol(xtol) -> float:
    """Check a band tolerance: a number in :data:`XTOL_RANGE` km/h.

    Parameters
    ----------
    xtol : float
        Tolerance of the bisected edges and the peak speeds [km/h].

    Returns
    -------
    float

    Raises
    ------
    ParameterError
        Naming ``xtol`` and its allowed range.
    """
    lo, hi = XTOL_RANGE
    if isinstance(xtol, bool) or not isinstance(xtol, (int, float, np.integer, np.floating)) \
            or not lo <= float(xtol) <= hi:
        raise ParameterError(f"xtol = {xtol!r} is outside the allowed range {lo:g} <= xtol <= {hi:g} km/h",
                             name="xtol")
    return float(xtol)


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


def roots_beside_chain_bands(chain: np.ndarray, chain_unstable: np.ndarray, covered: dict,
                             off_chain: list) -> list:
    """The unstable roots of one speed that the chain bands do not hold: one band per root.

    The chain bands (:func:`chain_bands`) hold one unstable root for every band of spot
    number k that covers the speed.  Next to a lightly damped mode a wear-chain root and a
    mechanical root can swap (the chain Newton then lands on the stable one of the pair,
    the mechanical start on the unstable one): that unstable root is the chain band's,
    not a second band.  Conversely an unstable chain root where no chain band of its k
    covers the speed needs a band of its own.  So per k >= 1, with c chain bands covering
    and u unstable chain roots: where c > u the bands claim the c - u unstable off-chain
    roots nearest j*k; where u > c the u - c unstable chain roots (largest Re first) are
    added; every other unstable off-chain root stays.

    Parameters
    ----------
    chain : np.ndarray complex, shape (kmax + 1, m)
        Chain roots at this speed [1/rad] (index k, branch).
    chain_unstable : np.ndarray of bool, shape (kmax + 1, m)
        Re s > 0, certified.
    covered : dict
        Spot number k >= 1 -> the number of chain bands covering this speed.
    off_chain : list of (int, complex)
        Unstable roots off the chain with Im s > 0, labelled by spot number k >= 1.

    Returns
    -------
    list of (int, complex)
        (k, root) of every unstable root that needs a band besides the chain bands.
    """
    out = list(off_chain)
    chain = np.asarray(chain).reshape(len(chain), -1)
    uns = np.asarray(chain_unstable, bool).reshape(chain.shape)
    for k in range(1, chain.shape[0]):
        c, u = int(covered.get(k, 0)), int(uns[k].sum())
        for _ in range(c - u):                              # covered, its chain root(s) stable
            mine = [i for i, (kk, _) in enumerate(out) if kk == k]
            if not mine:
                break
            out.pop(min(mine, key=lambda i: abs(out[i][1] - 1j * k)))
        if u > c:                                           # unstable chain roots, not covered
            zs = sorted((complex(z) for z in chain[k][uns[k]]), key=lambda z: -z.real)
            out += [(k, z) for z in zs[:u - c]]
    return out
