"""The result of a root computation: :class:`RootSet` (roots, certificates, counts).

A RootSet holds the characteristic roots of det A (MODEL.md section 7) for a batch
of speeds (and parameter values): the wear chain s_k, k = 0..kmax, the mechanical
roots, the proof of each root's sign, and the root counts of MODEL.md section 0.
It says whether every row converged, with residuals and the method used, in the
manner of scipy's ``RootResults``.

Its names are those of the general engine's :class:`~stability.delay.DelayRoots` for the
same things (:mod:`stability.status`): per root ``roots``, ``certified`` and ``radius``
(chain then mechanical roots); per row ``complete``, ``failed`` and ``status`` (a
:class:`~stability.status.Status`); and :meth:`RootSet.check`.
"""
from __future__ import annotations

from dataclasses import dataclass, field, fields
from typing import TYPE_CHECKING

import numpy as np

from .characteristic import TWO_PI
from .status import Status, worst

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
    """Roots of det A for a batch of speeds (and parameter values).

    Array attributes have the batch shape ``shape`` (broadcast of speeds and
    array parameters) in front.  Only roots with Im s >= 0 are listed; the others
    are their conjugates.

    Attributes
    ----------
    speeds : ndarray, shape
        Forward speed [km/h].
    k : ndarray (kmax + 1,)
        Spot numbers 0..kmax of the wear chain (k = 0: the real root).
    chain : ndarray complex, shape + (kmax + 1,)
        Wear-chain roots s_k (normalised s [1/rad]: Im = spots, Re = growth per radian).
    chain_certified : ndarray bool, shape + (kmax + 1,)
        The sign of Re s_k is proven (a disc of radius < |Re s_k| holds exactly one
        zero), or the root is exactly neutral (``chain_neutral``).
    chain_radius : ndarray, shape + (kmax + 1,)
        Radius of the proven disc [1/rad] (0 where not certified or exact).
    chain_residual : ndarray, shape + (kmax + 1,)
        |det A| at the root relative to the size of its two terms [-].
    chain_dps : ndarray int, shape + (kmax + 1,)
        Decimal digits used (16 = double precision, else the mpmath precision).
    chain_neutral : ndarray bool, shape + (kmax + 1,)
        Exact roots on the imaginary axis (the quarter car's structural s = 0; every
        s = j*k when Cwear = 0): neutral, never counted as unstable.
    mechanical : ndarray complex, shape + (m,)
        Mechanical roots in the region with Im >= 0 [1/rad] (NaN where absent).
    mechanical_certified : ndarray bool, shape + (m,)
        The sign of Re s of each mechanical root is proven (False where absent).
    mechanical_residual : ndarray, shape + (m,)
        Relative residual |det A| of each mechanical root [-] (NaN where absent).
    structural_zero : bool
        True for the quarter car: s = 0 is an exact neutral root (chain[..., 0]).
    rhp_upper, rhp_real, rhp_total : ndarray int, shape
        Roots with Re s > 0 (MODEL.md section 0); -1 where they could not be proven.
    region_count, roots_found : ndarray int, shape
        Zeros of det A in the whole region proven by the completeness check, and the
        number of listed roots in it (conjugates included).
    failed : ndarray bool, shape
        Rows where a root did not converge, could not be certified, or the count does
        not match the roots found; ``messages`` says why.
    messages : dict
        Row index (tuple) -> list of str: why the row failed.
    notes : dict
        Row index (tuple) -> str: remarks that are not failures.
    sigma_min, sigma_max, sigma_bound : float / ndarray
        Region edges and the proven bound on Re s [1/rad].
    kmax : int
        Highest spot number of the chain [-].
    method : str
        "numpy" (double precision, mpmath where needed) or "mpmath".
    dps : int
        Decimal digits of the mpmath work (certificates, polishing) [-].
    cwear : ndarray, shape
        Wear coefficient Cwear of each row [-] (eq. 3.22).
    model_kind : str
        "tyre" or "quarter-car".
    contour_points : ndarray int, shape
        Evaluations of the argument-principle contour per row (0 where the strips proved it).
    row_count_method : ndarray str, shape
        Per row, "strips" or "contour" (see ``count_method``).
    count_method : str
        How completeness and the counts were proven: "strips" (Rouche's theorem on
        every unit strip |Im s - k| < 1/2, with the certified signs) or "contour"
        (the argument principle on the region's boundary); rows where the strip
        bounds do not hold fall back to the contour, see ``row_count_method``.
    """

    speeds: np.ndarray = _batch()
    k: np.ndarray = field()
    chain: np.ndarray = _batch()
    chain_certified: np.ndarray = _batch()
    chain_radius: np.ndarray = _batch()
    chain_residual: np.ndarray = _batch()
    chain_dps: np.ndarray = _batch()
    chain_neutral: np.ndarray = _batch()
    mechanical: np.ndarray = _batch()
    mechanical_certified: np.ndarray = _batch()
    mechanical_residual: np.ndarray = _batch()
    structural_zero: bool = field()
    rhp_upper: np.ndarray = _batch()
    rhp_real: np.ndarray = _batch()
    rhp_total: np.ndarray = _batch()
    region_count: np.ndarray = _batch()
    roots_found: np.ndarray = _batch()
    failed: np.ndarray = _batch()
    messages: dict = field()
    sigma_min: float = field()
    sigma_max: np.ndarray = _batch()
    sigma_bound: np.ndarray = _batch()
    kmax: int = field()
    method: str = field()
    dps: int = field()
    cwear: np.ndarray = _batch()
    model_kind: str = field()
    contour_points: np.ndarray = _batch()
    row_count_method: np.ndarray = _batch()
    count_method: str = "strips"
    notes: dict = field(default_factory=dict)

    # ------------------------------------------------------------ shared vocabulary
    @property
    def roots(self) -> np.ndarray:
        """Listed roots per row: the chain, then the mechanical roots, shape + (kmax + 1 + m,) [1/rad].

        NaN where a mechanical slot is empty.
        """
        return np.concatenate([self.chain, self.mechanical], axis=-1)

    @property
    def certified(self) -> np.ndarray:
        """Per listed root (as :attr:`roots`): its sign of Re s is proven (False for an empty slot)."""
        return np.concatenate([self.chain_certified, self.mechanical_certified], axis=-1)

    @property
    def radius(self) -> np.ndarray:
        """Per listed root (as :attr:`roots`): radius of its proven disc [1/rad].

        NaN where not certified, and for mechanical roots (whose proof keeps no radius);
        0 for the exact neutral roots.
        """
        chain = np.where(self.chain_certified, self.chain_radius, np.nan)
        return np.concatenate([chain, np.full(self.mechanical.shape, np.nan)], axis=-1)

    @property
    def complete(self) -> np.ndarray:
        """Per row: the proven count of the region equals the roots found (False where not proven)."""
        rc = np.asarray(self.region_count)
        return (rc >= 0) & (rc == np.asarray(self.roots_found))

    @property
    def status(self) -> np.ndarray:
        """Per row, a :class:`~stability.status.Status` (object array of the batch shape).

        Derived from the row's fields: OK unless ``failed``; else NOT_CONVERGED (a chain
        root is not finite), COUNT_FAILED (the count was attempted but not proven),
        INCOMPLETE (count and roots found disagree), UNCERTIFIED (a listed root's sign is
        not proven) or FAILED (another check; ``messages`` says which), in that order.
        """
        failed = np.asarray(self.failed, bool)
        fin = np.isfinite(self.mechanical)
        unc = (~self.chain_certified).any(-1) | (~self.mechanical_certified & fin).any(-1)
        rc, rf = np.asarray(self.region_count), np.asarray(self.roots_found)
        checked = np.asarray(self.row_count_method) != "none"
        nonconv = ~np.isfinite(self.chain).all(-1)
        out = np.full(self.shape, Status.OK, dtype=object)
        for cond, st in ((failed, Status.FAILED), (failed & unc, Status.UNCERTIFIED),
                         (failed & (rc >= 0) & (rc != rf), Status.INCOMPLETE),
                         (failed & (rc < 0) & checked, Status.COUNT_FAILED),
                         (failed & nonconv, Status.NOT_CONVERGED)):
            out = np.where(cond, np.full(self.shape, st, dtype=object), out)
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
        """Amplitude growth per revolution of each chain root, e^(2*pi*Re s_k) - 1 [-]."""
        return np.expm1(TWO_PI * self.chain.real)

    @property
    def spots(self) -> np.ndarray:
        """Im s_k: number of waves (spots) per revolution [-]."""
        return self.chain.imag

    @property
    def unstable(self) -> np.ndarray:
        """Bool mask of chain roots with Re s > 0 (exactly neutral roots excluded)."""
        return (self.chain.real > 0) & ~self.chain_neutral

    @property
    def mechanical_unstable(self) -> np.ndarray:
        """Bool mask of mechanical (off-chain) roots with Re s > 0."""
        m = self.mechanical
        return np.isfinite(m) & (m.real > 0)

    @property
    def uncertified(self) -> int:
        """Number of listed roots whose sign of Re s is not proven."""
        m = np.isfinite(self.mechanical)
        return int(np.sum(~self.chain_certified) + np.sum(~self.mechanical_certified & m))

    def unstable_found(self) -> np.ndarray:
        """Listed roots with Re s > 0 and Im s > 0 per row (rhp_upper from the list)."""
        mech = self.mechanical_unstable & (self.mechanical.imag > 0)
        chain = self.unstable.copy()
        chain[..., 0] = False
        return chain.sum(-1) + mech.sum(-1)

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
        c = np.atleast_1d(self.chain[index])
        m = np.atleast_1d(self.mechanical[index])
        m = m[np.isfinite(m)]
        up = np.concatenate([c, m])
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
        lines = [f"speed {float(self.speeds[index]):.3f} km/h, Cwear {float(self.cwear[index]):.6g}, "
                 f"rhp_total {int(self.rhp_total[index])}, method {self.method}"]
        for kk, s, cert, neutral, g in zip(self.k, self.chain[index], self.chain_certified[index],
                                           self.chain_neutral[index], self.growth_per_rev[index]):
            proof = "neutral (exact)" if neutral else ("certified" if cert else "NOT certified")
            lines.append(f"  k={kk:2d}  s = {s.real:+.6e} {s.imag:+.9f}j  growth/rev {g:+.3e}  {proof}")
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
        self.messages = {unravel(k): v for k, v in self.messages.items()}
        self.notes = {unravel(k): v for k, v in self.notes.items()}
        return self


_FILL = {"mechanical": np.nan + 0j, "mechanical_certified": False, "mechanical_residual": np.nan}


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
    messages, notes = {}, {}
    offset = 0
    for p in parts:
        for key, v in p.messages.items():
            messages[(key[0] + offset,)] = v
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
        if name not in _FILL or a.shape[-1] == width:
            return a
        out = np.full(a.shape[:-1] + (width,), _FILL[name], dtype=a.dtype)
        out[..., :a.shape[-1]] = a
        return out

    kw = {name: np.concatenate([padded(p, name) for p in parts]) for name in RootSet.batch_fields()}
    same = {f.name: getattr(first, f.name) for f in fields(RootSet)
            if not f.metadata.get("batch") and f.name not in ("messages", "notes")}
    return RootSet(**kw, **same, messages=messages, notes=notes)
