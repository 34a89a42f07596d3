"""The result of a root computation: :class:`RootSet` (roots, certificates, counts).

A RootSet holds the characteristic roots of the wear loop det(e^(2*pi*s) I - M(s)) = 0
(:theory:`wear-loop, tracks`) for a batch of speeds (and parameter values), for any number m
of wear tracks: the m chain roots of every strip k = 0..kmax (one per eigen-branch of M), the
roots near the poles of K (the mechanical roots), the proof of each root's sign, and the root
counts of :theory:`conventions`.  It says whether every row converged, with residuals, the
method used and, per failed row, structured :class:`~stability.status.Failure` records, in
the manner of scipy's ``RootResults``.

Its names are those of the general engine's :class:`~stability.delay.DelayRoots` for the
same things (:mod:`stability.status`): per root ``roots``, ``certified`` and ``radius``
(chain then mechanical roots); per row ``complete``, ``failed`` and ``status`` (a
:class:`~stability.status.Status`); and :meth:`RootSet.check`.

The chain arrays carry the branch axis last (``branch_roots``: batch shape + (kmax + 1, m)).
As python-control squeezes the responses of a SISO system, the convenience views ``chain``,
``chain_certified``, ... drop that axis when m = 1 (one track), so ``roots.chain[k]`` is the
k-spot root of a tyre; with m >= 2 they are the full arrays.
"""
from __future__ import annotations

from dataclasses import dataclass, field, fields
from typing import TYPE_CHECKING

import numpy as np

from .characteristic import TWO_PI
from .status import Status, row_status, worst

if TYPE_CHECKING:
    from matplotlib.axes import Axes

__all__ = ["RootSet", "concat_rootsets"]


def _batch(default=None):
    """A field whose array has the batch shape in front (joined and reshaped by batch)."""
    if default is None:
        return field(metadata={"batch": True})
    return field(default=default, metadata={"batch": True})


@dataclass
class RootSet:
    """Roots of the wear loop for a batch of speeds (and parameter values), any number of tracks.

    Array attributes have the batch shape ``shape`` (broadcast of speeds and array
    parameters) in front.  Only roots with Im s >= 0 are listed; the others are their
    conjugates.

    Attributes
    ----------
    speeds : ndarray, shape
        Forward speed [km/h].
    k : ndarray (kmax + 1,)
        Strips (spot numbers of track 1) 0..kmax (k = 0: the real roots' strip |Im s| < 1/2).
    tracks : int
        Number of wear tracks m [-].
    branch_roots : ndarray complex, shape + (kmax + 1, m)
        The m chain roots of each strip, s = j*k + delta (normalised s [1/rad]: Im = spots on
        track 1, Re = growth per radian), one per eigen-branch of M (NaN where lost).
    branch_certified : ndarray bool, shape + (kmax + 1, m)
        The sign of Re s is proven (a disc of radius < |Re s| holds exactly one zero, or a
        cluster disc its zeros), or the root is exactly neutral (``branch_neutral``).
    branch_radius : ndarray, shape + (kmax + 1, m)
        Radius of the proven disc [1/rad] (0 where not certified or exact).
    branch_residual : ndarray, shape + (kmax + 1, m)
        Relative residual of the characteristic function at the root [-].
    branch_dps : ndarray int, shape + (kmax + 1, m)
        Decimal digits used (16 = double precision, else the mpmath precision).
    branch_neutral : ndarray bool, shape + (kmax + 1, m)
        Exact roots on the imaginary axis (the structural s = 0 of a K with K(0) = 0; every
        s = j*k without wear; s = j*k at a patch notch): neutral, never counted as unstable.
    branch_cluster : ndarray bool, shape + (kmax + 1, m)
        Roots certified only together with a close neighbour (one disc, two zeros).
    branch_modes : ndarray complex, shape + (kmax + 1, m, m)
        Mode v of each root (M(s) v = e^(2*pi*s) v, v_1 = 1): ``branch_modes[..., k, j, :]`` is
        branch j's, one entry per track: the amplitude ratio and phase of each track's polygon
        against track 1's.
    mechanical : ndarray complex, shape + (n,)
        Roots near the poles of K (the mechanical roots) in the region with Im >= 0
        [1/rad] (NaN where absent).
    mechanical_certified : ndarray bool, shape + (n,)
        The sign of Re s of each mechanical root is proven (False where absent).
    mechanical_radius : ndarray, shape + (n,)
        Radius of a mechanical root's proven disc [1/rad] (NaN where none is kept).
    mechanical_residual : ndarray, shape + (n,)
        Relative residual of each mechanical root [-] (NaN where absent).
    mechanical_modes : ndarray complex, shape + (n, m)
        Mode of each mechanical root (v_1 = 1; ones for one track).
    structural_zero : bool
        s = 0 is an exact neutral root (a vehicle floating on the road, K(0) = 0).
    rhp_upper, rhp_real, rhp_total : ndarray int, shape
        Roots with Re s > 0 (:theory:`conventions`); -1 where they could not be proven.
    region_count, roots_found : ndarray int, shape
        Zeros in the whole region proven by the completeness check, and the number of
        listed roots in it (conjugates included).
    strip_counts : ndarray int, shape + (kmax + 1,)
        Zeros proven in each strip (k = 0: |Im s| < 1/2, conjugates included; k >= 1:
        k - 1/2 < Im s < k + 1/2 right of the strip's left edge); -1 where a strip was not
        counted on its own (the row's count came from a contour or the general solver).
    strip_found : ndarray int, shape + (kmax + 1,)
        Listed roots in each counted strip (as ``strip_counts``; -1 where not counted).
    failed : ndarray bool, shape
        Rows where a root did not converge, could not be certified, or the count does
        not match the roots found; ``failures`` says why.
    failures : dict
        Row index (tuple) -> list of :class:`~stability.status.Failure`: why the row failed.
    notes : dict
        Row index (tuple) -> list of str: remarks that are not failures.
    sigma_min, sigma_max, sigma_bound : float / ndarray
        Region edges and the proven bound on Re s [1/rad].
    kmax : int
        Highest spot number of the chain [-].
    method : str
        "numpy" (double precision, mpmath where needed) or "mpmath".
    dps : int
        Decimal digits of the mpmath work (certificates, polishing) [-].
    cwear_tracks : ndarray, shape + (m,)
        Wear coefficient Cwear of each row and track [-] (eq. 3.22).
    model_kind : str
        The model's kind ("tyre", "quarter-car", "vehicle", "two-rib-tyre", ...).
    contour_points : ndarray int, shape
        Evaluations of the argument-principle contour per row (0 where the strips proved it).
    row_count_method : ndarray str, shape
        Per row, how its count was proven ("strips", "contour", "general solver", "none").
    count_method : str
        How completeness and the counts were proven by default: "strips" (Rouche's theorem
        on every unit strip |Im s - k| < 1/2) or "contour" (the argument principle on the
        region's boundary); see ``row_count_method``.
    rho : ndarray (m,)
        The tracks' radii over track 1's, r_i/r_1 [-] (ones for equal radii).
    """

    speeds: np.ndarray = _batch()
    k: np.ndarray = field()
    tracks: int = field()
    branch_roots: np.ndarray = _batch()
    branch_certified: np.ndarray = _batch()
    branch_radius: np.ndarray = _batch()
    branch_residual: np.ndarray = _batch()
    branch_dps: np.ndarray = _batch()
    branch_neutral: np.ndarray = _batch()
    branch_cluster: np.ndarray = _batch()
    branch_modes: np.ndarray = _batch()
    mechanical: np.ndarray = _batch()
    mechanical_certified: np.ndarray = _batch()
    mechanical_radius: np.ndarray = _batch()
    mechanical_residual: np.ndarray = _batch()
    mechanical_modes: np.ndarray = _batch()
    structural_zero: bool = field()
    rhp_upper: np.ndarray = _batch()
    rhp_real: np.ndarray = _batch()
    rhp_total: np.ndarray = _batch()
    region_count: np.ndarray = _batch()
    roots_found: np.ndarray = _batch()
    strip_counts: np.ndarray = _batch()
    strip_found: np.ndarray = _batch()
    failed: np.ndarray = _batch()
    failures: dict = field()
    sigma_min: float = field()
    sigma_max: np.ndarray = _batch()
    sigma_bound: np.ndarray = _batch()
    kmax: int = field()
    method: str = field()
    dps: int = field()
    cwear_tracks: np.ndarray = _batch()
    model_kind: str = field()
    contour_points: np.ndarray = _batch()
    row_count_method: np.ndarray = _batch()
    count_method: str = "strips"
    notes: dict = field(default_factory=dict)
    rho: np.ndarray = field(default_factory=lambda: np.ones(1))

    # ------------------------------------------------------------ the chain, squeezed for one track
    def _squeezed(self, a: np.ndarray) -> np.ndarray:
        return a[..., 0] if self.tracks == 1 else a

    @property
    def chain(self) -> np.ndarray:
        """Chain roots [1/rad]: shape + (kmax + 1,) for one track, shape + (kmax + 1, m) for m.

        (``branch_roots`` without its branch axis when m = 1.)
        """
        return self._squeezed(self.branch_roots)

    @property
    def chain_certified(self) -> np.ndarray:
        """The chain roots' sign proven (as :attr:`chain`)."""
        return self._squeezed(self.branch_certified)

    @property
    def chain_radius(self) -> np.ndarray:
        """Radius of each chain root's proven disc [1/rad] (as :attr:`chain`)."""
        return self._squeezed(self.branch_radius)

    @property
    def chain_residual(self) -> np.ndarray:
        """Relative residual of each chain root [-] (as :attr:`chain`)."""
        return self._squeezed(self.branch_residual)

    @property
    def chain_dps(self) -> np.ndarray:
        """Decimal digits of each chain root's proof (as :attr:`chain`)."""
        return self._squeezed(self.branch_dps)

    @property
    def chain_neutral(self) -> np.ndarray:
        """Exact neutral chain roots (as :attr:`chain`)."""
        return self._squeezed(self.branch_neutral)

    @property
    def cwear(self) -> np.ndarray:
        """Wear coefficient Cwear [-]: shape for one track, shape + (m,) for m."""
        return self._squeezed(self.cwear_tracks)

    @property
    def messages(self) -> dict:
        """Row index (tuple) -> list of str: the failures' messages (see ``failures``)."""
        return {key: [str(f) for f in v] for key, v in self.failures.items()}

    # ------------------------------------------------------------ shared vocabulary
    def _flat(self, a: np.ndarray) -> np.ndarray:
        """A branch array with its (kmax + 1, m) axes as one, strip by strip."""
        return a.reshape(a.shape[:-2] + (-1,))

    @property
    def roots(self) -> np.ndarray:
        """Listed roots per row: the chain (strip by strip, branch by branch), then the
        mechanical roots, shape + ((kmax + 1)*m + n,) [1/rad]; NaN where a slot is empty."""
        return np.concatenate([self._flat(self.branch_roots), self.mechanical], axis=-1)

    @property
    def certified(self) -> np.ndarray:
        """Per listed root (as :attr:`roots`): its sign of Re s is proven (False for an empty slot)."""
        return np.concatenate([self._flat(self.branch_certified), self.mechanical_certified], axis=-1)

    @property
    def radius(self) -> np.ndarray:
        """Per listed root (as :attr:`roots`): radius of its proven disc [1/rad].

        NaN where not certified or not kept; 0 for the exact neutral roots.
        """
        chain = np.where(self.branch_certified, self.branch_radius, np.nan)
        mech = np.where(self.mechanical_certified, self.mechanical_radius, np.nan)
        return np.concatenate([self._flat(chain), mech], axis=-1)

    @property
    def complete(self) -> np.ndarray:
        """Per row: the proven count of the region equals the roots found (False where not proven)."""
        rc = np.asarray(self.region_count)
        return (rc >= 0) & (rc == np.asarray(self.roots_found))

    @property
    def status(self) -> np.ndarray:
        """Per row, a :class:`~stability.status.Status` (object array of the batch shape).

        OK unless ``failed``; else the worst status of the row's ``failures`` (FAILED for a
        failed row without a record).
        """
        out = np.full(self.shape, Status.OK, dtype=object)
        for idx in zip(*np.nonzero(np.asarray(self.failed, bool))):
            key = tuple(int(x) for x in idx)
            st = row_status(self.failures.get(key, ()))
            out[key] = st if not st.ok else Status.FAILED
        return out

    def check(self) -> RootSet:
        """Return self if every row's status is OK; else raise the worst row's error.

        Returns
        -------
        RootSet
            ``self``.

        Raises
        ------
        ConvergenceError, CertificationError, NumericalError
            For the worst row (see :mod:`stability.status`), naming its speed and why.
        """
        st = np.asarray(self.status)
        bad = worst(st.ravel().tolist())
        if bad.ok:
            return self
        idx = next(i for i in np.ndindex(st.shape) if st[i] is bad)
        why = "; ".join(self.messages.get(tuple(int(x) for x in idx), []))
        bad.raise_for(f"speed {float(self.speeds[idx]):.6g} km/h" + (f": {why}" if why else ""))
        return self

    # ------------------------------------------------------------ derived
    @property
    def shape(self) -> tuple:
        """Batch shape (broadcast of speeds and array parameters)."""
        return self.speeds.shape

    @property
    def converged(self) -> bool:
        """True when every row converged, was certified and passed the completeness check."""
        return not bool(np.any(self.failed))

    @property
    def growth_per_rev(self) -> np.ndarray:
        """Amplitude growth per revolution of each chain root, e^(2*pi*Re s_k) - 1 [-] (as :attr:`chain`)."""
        return np.expm1(TWO_PI * self.chain.real)

    @property
    def spots(self) -> np.ndarray:
        """Im s_k: number of waves (spots) per revolution of track 1 [-] (as :attr:`chain`)."""
        return self.chain.imag

    @property
    def branch_unstable(self) -> np.ndarray:
        """Bool mask of chain roots with Re s > 0, shape + (kmax + 1, m) (exact neutral roots excluded)."""
        return (np.nan_to_num(self.branch_roots.real, nan=-1.0) > 0) & ~self.branch_neutral

    @property
    def unstable(self) -> np.ndarray:
        """Bool mask of chain roots with Re s > 0 (as :attr:`chain`; exact neutral roots excluded)."""
        return self._squeezed(self.branch_unstable)

    @property
    def mechanical_unstable(self) -> np.ndarray:
        """Bool mask of mechanical (off-chain) roots with Re s > 0."""
        m = self.mechanical
        return np.isfinite(m) & (m.real > 0)

    @property
    def uncertified(self) -> int:
        """Number of listed roots whose sign of Re s is not proven."""
        m = np.isfinite(self.mechanical)
        return int(np.sum(~self.branch_certified) + np.sum(~self.mechanical_certified & m))

    def unstable_found(self) -> np.ndarray:
        """Listed roots with Re s > 0 and Im s > 0 per row (rhp_upper from the list)."""
        mech = self.mechanical_unstable & (self.mechanical.imag > 0)
        chain = self.branch_unstable & (self.branch_roots.imag > 0)
        return chain.sum((-2, -1)) + mech.sum(-1)

    def all_roots(self, index: int | tuple = ()) -> np.ndarray:
        """All roots of one row, conjugates included, as a 1-D complex array.

        Parameters
        ----------
        index : int or tuple, optional
            The row; ``()`` for a scalar RootSet.

        Returns
        -------
        np.ndarray, complex
            Chain and mechanical roots and their conjugates, normalised s [1/rad].
        """
        up = np.ravel(self.roots[index])
        up = up[np.isfinite(up)]
        low = np.conj(up[up.imag > 0])
        return np.concatenate([up, low])

    def __repr__(self) -> str:
        speeds = np.ravel(self.speeds)
        where = (f"{speeds[0]:g} km/h" if speeds.size == 1 else
                 f"{speeds.size} speeds {speeds.min():g}..{speeds.max():g} km/h")
        return (f"RootSet({self.model_kind}, {where}, k = 0..{self.kmax}, shape {self.shape}: "
                f"rhp_total {int(np.max(self.rhp_total))} (max), {self.uncertified} uncertified, "
                f"{int(np.sum(self.failed))} failed)")

    def summary(self, index: int | tuple = ()) -> str:
        """A few lines per row: speed, counts, each chain root with its growth and proof.

        Parameters
        ----------
        index : int or tuple, optional
            The row; ``()`` for a scalar RootSet.

        Returns
        -------
        str
            Speed [km/h], Cwear [-], rhp_total, and per k: s [1/rad], growth per
            revolution [-] and how its sign is proven.
        """
        cw = ", ".join(f"{c:.6g}" for c in np.ravel(self.cwear_tracks[index]))
        lines = [f"speed {float(self.speeds[index]):.3f} km/h, Cwear {cw}, "
                 f"rhp_total {int(self.rhp_total[index])}, method {self.method}"]
        growth = np.expm1(TWO_PI * self.branch_roots[index].real)
        for kk in self.k:
            for j in range(self.tracks):
                s = self.branch_roots[index][kk, j]
                cert, neutral = self.branch_certified[index][kk, j], self.branch_neutral[index][kk, j]
                proof = "neutral (exact)" if neutral else ("certified" if cert else "NOT certified")
                br = f" branch {j + 1}" if self.tracks > 1 else ""
                lines.append(f"  k={kk:2d}{br}  s = {s.real:+.6e} {s.imag:+.9f}j  "
                             f"growth/rev {growth[kk, j]:+.3e}  {proof}")
        return "\n".join(lines)

    def plot(self, ax: Axes | None = None, index: int | tuple = ()) -> Axes:
        """Roots of one row in the s-plane (see :func:`stability.plotting.plot_roots`).

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Where to draw; a new figure when None.
        index : int or tuple, optional
            The row; ``()`` for a scalar RootSet.

        Returns
        -------
        matplotlib.axes.Axes
            Re s [1e-6 /rad] against Im s (spots).
        """
        from .plotting import plot_roots
        return plot_roots(self, ax=ax, index=index)

    # ------------------------------------------------------------ batches
    @classmethod
    def batch_fields(cls) -> tuple:
        """Names of the fields whose arrays carry the batch shape in front."""
        return tuple(f.name for f in fields(cls) if f.metadata.get("batch"))

    def reshaped(self, shape: tuple) -> RootSet:
        """The same roots with the flat batch axis reshaped to ``shape`` (in place).

        Parameters
        ----------
        shape : tuple of int
            The new batch shape (its product equals the flat length).

        Returns
        -------
        RootSet
            ``self``, reshaped; message and note keys become multi-indices.
        """
        for name in self.batch_fields():
            a = getattr(self, name)
            setattr(self, name, a.reshape(shape + a.shape[1:]))
        unravel = lambda key: tuple(int(x) for x in np.unravel_index(key[0], shape))
        self.failures = {unravel(k): v for k, v in self.failures.items()}
        self.notes = {unravel(k): v for k, v in self.notes.items()}
        return self


_FILL = {"mechanical": np.nan + 0j, "mechanical_certified": False, "mechanical_residual": np.nan,
         "mechanical_radius": np.nan, "mechanical_modes": np.nan + 0j}


def concat_rootsets(parts: list[RootSet]) -> RootSet:
    """Join RootSets of consecutive 1-D batches (speed chunks or blocks) along axis 0.

    Parameters
    ----------
    parts : list of RootSet
        Flat RootSets with the same kmax, method and model kind.

    Returns
    -------
    RootSet
        One flat RootSet; mechanical columns padded with NaN to the widest part.
    """
    if len(parts) == 1:
        return parts[0]
    first = parts[0]
    failures, notes = {}, {}
    offset = 0
    for p in parts:
        for key, v in p.failures.items():
            failures[(key[0] + offset,)] = v
        for key, v in p.notes.items():
            notes[(key[0] + offset,)] = v
        offset += p.speeds.shape[0]
    width = max(p.mechanical.shape[-1] for p in parts)

    def padded(p, name):
        """Field ``name`` of part ``p``, mechanical columns padded to ``width``.

        Parameters
        ----------
        p : RootSet
            One part.
        name : str
            A batch field of RootSet.
        """
        a = getattr(p, name)
        axis = -2 if name == "mechanical_modes" else -1       # modes: (n, m)
        if name not in _FILL or a.shape[axis] == width:
            return a
        shape = list(a.shape)
        shape[axis] = width
        out = np.full(tuple(shape), _FILL[name], dtype=a.dtype)
        if axis == -1:
            out[..., :a.shape[-1]] = a
        else:
            out[..., :a.shape[-2], :] = a
        return out

    kw = {name: np.concatenate([padded(p, name) for p in parts]) for name in RootSet.batch_fields()}
    same = {f.name: getattr(first, f.name) for f in fields(RootSet)
            if not f.metadata.get("batch") and f.name not in ("failures", "notes")}
    return RootSet(**kw, **same, failures=failures, notes=notes)
