"""The band record and the searches every band uses (:theory:`band-edges`).

* :class:`Band`: one unstable speed interval of one root, with its peak growth, branch and
  mode, for any number of tracks; :class:`BandSearch` the bands of one search;
* :func:`true_runs`: the one rule by which neighbouring unstable grid speeds form one band;
* :func:`peak_search`: the one peak search (vectorised over bands);
* :func:`bisect_edges`: the one edge bisection on certified roots (vectorised over edges);
* :func:`roots_beside_chain_bands`: which unstable roots at a speed the chain bands do not hold;
* :data:`XTOL`: the default tolerance of bisected edges and peak speeds, stated once.

Where the edges come from (the speed-independent edge equations, or bisection) is the
map's business (:mod:`stability.sweep`); growth over distance is :mod:`stability.calibration`'s.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .calibration import amplitude_per_1000km, doubling_km
from .errors import ParameterError

__all__ = ["Band", "true_runs", "BandSearch", "roots_beside_chain_bands", "peak_search",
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

    def amplitude_per_1000km(self, r: float) -> float:
        """The factor the spot amplitude grows by over 1000 km at the peak [-] (:theory:`outputs`).

        (1 + growth per revolution)^(1e6/(2*pi*r)) (:func:`stability.calibration.amplitude_per_1000km`).

        Parameters
        ----------
        r : float
            Wheel radius [m] (track 1's).

        Returns
        -------
        float
            The factor (inf past 1e308).
        """
        return amplitude_per_1000km(self.max_growth_per_rev, r)

    def doubling_km(self, r: float) -> float:
        """The distance [km] over which the spot amplitude doubles at the peak (:theory:`outputs`).

        Parameters
        ----------
        r : float
            Wheel radius [m] (track 1's).

        Returns
        -------
        float
        """
        return doubling_km(self.max_growth_per_rev, r)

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
