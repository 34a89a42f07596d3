"""The result of :func:`stability.delay.delay_roots`: roots, certificates, counts, verdict.

Its names are those of the wear loop's :class:`~stability.rootset.RootSet` for the same
things (:mod:`stability.status`): per root ``certified`` and ``radius``; for the result
``complete``, ``failed``, ``status`` (a :class:`~stability.status.Status`) and
:meth:`DelayRoots.check`.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..status import Status, worst
from ..results import ResultMixin

__all__ = ["DelayRoots"]

AXIS_TOL = 1e-12     # c_D within this of 0: the essential spectrum touches the imaginary axis


@dataclass(frozen=True, eq=False)
class DelayRoots(ResultMixin):
    """Zeros of f(s) = det(sum_i A_i(s) e^(-tau_i s)) in a rectangle (like scipy's RootResults).

    s is in the reciprocal of the delays' time unit (for the wear models, per radian of
    rotation: Im s = spots per revolution, :theory:`delay-equation`).

    Attributes
    ----------
    problem : DelayProblem
        The characteristic function.
    region : tuple of 4 float
        (re_min, re_max, im_min, im_max) actually used [1/time unit].
    roots : ndarray complex
        Distinct roots found, ordered by decreasing Re s [1/time unit].
    multiplicities : ndarray int
        Zeros the entry stands for [-]: > 1 only for a ``cluster``.
    certified : ndarray bool
        The disc |s - root| < radius is proven (Rouche or the argument principle) to hold
        exactly ``multiplicity`` zeros.
    radius : ndarray float
        Those discs' radii [1/time unit] (NaN where not certified); ``radii`` is the
        same array.
    sign : ndarray int
        Certified sign of Re s: +1, -1, or 0 where the disc reaches the imaginary axis
        (a root on or within rounding of the axis, or not certified).
    residuals : ndarray float
        |f(root)| relative to the size of its terms [-].
    count : int
        Zeros in the rectangle by the argument principle on its boundary, with
        multiplicity (-1 if that count failed).
    complete : bool
        True when ``count`` equals the sum of the multiplicities of the roots found
        inside the rectangle and no sub-rectangle failed.
    failures : list of dict
        Each failed (sub-)rectangle: "rectangle", "count", "found", "message".
    method : str
        The method used, in words.
    spectrum : Spectrum
        Kind (retarded / neutral / advanced), chain asymptotes, essential spectrum.
    notes : list of str
        Remarks that are not failures (e.g. an edge through a zero moved outward;
        ``region`` is then the rectangle actually used).
    requested_region : tuple of 4 float or None
        The rectangle asked for [1/time unit] (``region`` differs only where an edge was moved).
    certificates : ndarray of str
        Per root: "rouche" (Rouche's theorem with rounding bounds, scalar simple roots),
        "argument principle" (the count on the disc's boundary), or "" (not certified).
    evaluations : int
        Evaluations of f spent [-].
    seconds : float
        Wall time [s].
    estimate : dict
        The work estimate made before starting (:func:`~stability.delay.estimate_work`).
    on_boundary : ndarray bool
        Per root: it lies on the boundary of the requested rectangle (on an edge or a
        corner, within its certified disc or rounding): neither inside nor outside.
    cluster : ndarray bool
        Per root: the entry is ``multiplicity`` >= 2 zeros that no certificate could tell
        apart (a k-fold root, or k simple roots closer than the precision can separate),
        all inside the disc of ``radius`` around ``roots``.  Zeros that can be separated
        are always reported one by one.
    """

    problem: object
    region: tuple
    roots: np.ndarray
    multiplicities: np.ndarray
    certified: np.ndarray
    radius: np.ndarray
    sign: np.ndarray
    residuals: np.ndarray
    count: int
    complete: bool
    failures: list
    method: str
    spectrum: object
    notes: list = field(default_factory=list)
    requested_region: tuple = None
    certificates: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=object))
    evaluations: int = 0
    seconds: float = 0.0
    estimate: dict = field(default_factory=dict)
    on_boundary: np.ndarray = None
    cluster: np.ndarray = None

    def __post_init__(self):
        nr = np.asarray(self.roots).size
        if self.on_boundary is None:
            object.__setattr__(self, "on_boundary", np.zeros(nr, bool))
        if self.cluster is None:
            object.__setattr__(self, "cluster", np.asarray(self.multiplicities) > 1)

    # ----- the shared vocabulary (stability.status) -------------------------------------
    @property
    def radii(self) -> np.ndarray:
        """The certified discs' radii [1/time unit]: the same array as ``radius``."""
        return self.radius

    @property
    def status(self) -> Status:
        """What happened, as a :class:`~stability.status.Status` (OK, or what failed).

        The worst of the failures' statuses (a failed count, a count that the roots do
        not add up to, Newton not converging in a cell), else UNCERTIFIED when a root's
        disc is not proven, else OK.
        """
        if self.failures or not self.complete:
            found = [f.get("status", Status.INCOMPLETE) for f in self.failures]
            found = [Status[f] if isinstance(f, str) else f for f in found]
            if self.count < 0:
                found.append(Status.COUNT_FAILED)
            return worst(found) if found and not worst(found).ok else Status.INCOMPLETE
        if not np.all(self.certified):
            return Status.UNCERTIFIED
        return Status.OK

    @property
    def failed(self) -> bool:
        """True unless the status is OK (complete, every root certified)."""
        return not self.status.ok

    # ----- derived quantities -----------------------------------------------------------
    @property
    def kind(self) -> str:
        """The spectrum's kind: "retarded", "neutral", "advanced" or "unknown"."""
        return self.spectrum.kind

    @property
    def asymptotes(self) -> np.ndarray:
        """Re s of the neutral chains' vertical asymptotes (empty for retarded systems)."""
        return self.spectrum.asymptotes

    @property
    def found(self) -> int:
        """Zeros found in the rectangle, with multiplicity."""
        r = self.roots
        ins = ((r.real > self.region[0]) & (r.real < self.region[1])
               & (r.imag > self.region[2]) & (r.imag < self.region[3]))
        return int(self.multiplicities[ins].sum())

    @property
    def in_requested_region(self) -> np.ndarray:
        """Roots inside the closed rectangle asked for, or ``on_boundary`` of it (an edge moved
        outward adds a thin band outside)."""
        re0, re1, im0, im1 = self.requested_region or self.region
        r = self.roots
        return ((r.real >= re0) & (r.real <= re1) & (r.imag >= im0) & (r.imag <= im1)
                | np.asarray(self.on_boundary, bool))

    @property
    def on_axis(self) -> np.ndarray:
        """Roots whose disc reaches the imaginary axis (on it or within rounding of it)."""
        return self.sign == 0

    @property
    def rightmost(self) -> dict | None:
        """The root with the largest Re s, with its certificate (None if no root)."""
        if not self.roots.size:
            return None
        i = int(np.argmax(self.roots.real))
        return {"root": complex(self.roots[i]), "multiplicity": int(self.multiplicities[i]),
                "certified": bool(self.certified[i]), "radius": float(self.radius[i]),
                "sign": int(self.sign[i]), "on_boundary": bool(self.on_boundary[i]),
                "cluster": bool(self.cluster[i])}

    def stability(self) -> tuple:
        """Stability verdict with its reason (Hale & Verduyn Lunel 1993, Thm 9.3.6 ff.).

        Returns
        -------
        verdict : bool or None
            True (exponentially stable), False, or None (not decided here).
        reason : str
            Why, in words.
        """
        sp = self.spectrum
        if sp.kind == "advanced":
            return False, "advanced type: root chains go to Re s -> +infinity"
        if sp.kind == "neutral" and sp.essential_sup is not None and sp.essential_sup >= -AXIS_TOL:
            return False, (f"neutral: the essential spectrum reaches Re s = {sp.essential_sup:.6g} >= 0 "
                           "(difference operator not stable)")
        pos = (self.sign > 0) & self.certified
        if np.any(pos):
            z = self.roots[pos][np.argmax(self.roots[pos].real)]
            return False, f"certified root with Re s > 0 at {z.real:.6g}{z.imag:+.6g}j"
        if not self.complete:
            return None, "the root list is not complete (see failures)"
        undecided = (self.roots.real > -self.radius_or_inf()) & (self.sign >= 0)
        if np.any(undecided):
            return None, "a root on or within rounding of the imaginary axis (sign not decided)"
        if sp.kind == "unknown" or sp.root_bound is None:
            return None, "no bound on the right half-plane roots (spectrum not analysed)"
        R = sp.root_bound
        re0, re1, im0, im1 = self.region
        covers_im = (im0 < -R and im1 > R) or (self.problem.is_real and im0 < 0 and im1 > R)
        if not (re0 < 0 and re1 > R and covers_im):
            return None, (f"the region does not hold the whole right half-plane bound |s| <= {R:.6g} "
                          "(0 <= Re s; see spectrum.root_bound)")
        return True, "no root with Re s >= 0 (count complete, signs certified)" + (
            f"; essential spectrum at Re s <= {sp.essential_sup:.6g}" if sp.kind == "neutral" else "")

    def radius_or_inf(self) -> np.ndarray:
        """Certificate radii with inf where not certified.

        Returns
        -------
        ndarray float
            [1/time unit of the delays].
        """
        return np.where(np.isfinite(self.radius), self.radius, np.inf)

    radii_or_inf = radius_or_inf

    @property
    def is_stable(self) -> bool | None:
        """True / False / None (undecided): see :meth:`stability` for the reason."""
        return self.stability()[0]

    def check(self) -> DelayRoots:
        """Return self if the status is OK; else raise the status' error.

        Returns
        -------
        DelayRoots
            ``self``.

        Raises
        ------
        CertificationError
            The count failed or does not match the roots found (naming the first failed
            sub-rectangle), or a root is not certified.
        ConvergenceError
            Newton's method did not converge in a one-zero cell.
        """
        st = self.status
        if st.ok:
            return self
        if self.failures:
            f = self.failures[0]
            detail = (f"count {self.count}, roots found {self.found}: {f['message']} "
                      f"(rectangle {f['rectangle']})")
        elif not self.complete:
            detail = f"count {self.count}, roots found {self.found}"
        else:
            z = self.roots[~self.certified]
            detail = f"{z.size} roots not certified, e.g. {z[0]:.12g}"
        st.raise_for(detail)
        return self

    # ----- output -----------------------------------------------------------------------
    def to_dict(self) -> dict:
        """The result as a JSON-ready dict (the ``delay-roots --json`` output).

        Complex numbers are ``[re, im]`` pairs [1/time unit]; non-finite radii and
        residuals are null.

        Returns
        -------
        dict
        """
        verdict, reason = self.stability()

        def fnum(x):
            """A finite number as float, else None (JSON null).

            Parameters
            ----------
            x : float
                The number.

            Returns
            -------
            float or None
            """
            return float(x) if np.isfinite(x) else None
        return {
            "roots": [[float(z.real), float(z.imag)] for z in self.roots],
            "multiplicities": [int(m) for m in self.multiplicities],
            "count": int(self.count) if self.count >= 0 else None,
            "found": self.found,
            "complete": bool(self.complete),
            "certified": [bool(c) for c in self.certified],
            "radius": [fnum(r) for r in self.radius],
            "radii": [fnum(r) for r in self.radius],
            "on_boundary": [bool(x) for x in self.on_boundary],
            "cluster": [bool(x) for x in self.cluster],
            "certificates": [str(c) for c in self.certificates],
            "sign": [int(x) for x in self.sign],
            "on_axis": [bool(x) for x in self.on_axis],
            "residuals": [fnum(r) for r in self.residuals],
            "kind": self.kind,
            "asymptotes": [float(a) for a in self.asymptotes],
            "spectrum": self.spectrum.to_dict(),
            "is_stable": verdict,
            "stability_reason": reason,
            "rightmost": (None if self.rightmost is None else
                          {**self.rightmost, "root": [self.rightmost["root"].real,
                                                      self.rightmost["root"].imag],
                           "radius": fnum(self.rightmost["radius"])}),
            "status": self.status.name,
            "status_message": self.status.message,
            "failures": [{**f, "status": (f["status"].name if isinstance(f.get("status"), Status)
                                          else f.get("status", Status.INCOMPLETE.name))}
                         for f in self.failures],
            "notes": self.notes,
            "region": list(self.region),
            "requested_region": list(self.requested_region or self.region),
            "in_requested_region": [bool(x) for x in self.in_requested_region],
            "method": self.method,
            "evaluations": int(self.evaluations),
            "seconds": float(self.seconds),
            "estimate": self.estimate,
        }

    def table_csv(self) -> str:
        """The roots as CSV, one row per root (the ``delay-roots --csv`` output).

        Returns
        -------
        str
            Columns re, im [1/time unit], multiplicity [-], certified (1/0), radius
            [1/time unit] (empty where not certified), sign (+1, -1, 0), on_boundary
            (1/0), certificate.
        """
        rows = ["re,im,multiplicity,certified,radius,sign,on_boundary,certificate"]
        for z, m, c, r, sg, b, how in zip(self.roots, self.multiplicities, self.certified, self.radius,
                                          self.sign, self.on_boundary, self.certificates):
            rad = repr(float(r)) if np.isfinite(r) else ""
            rows.append(f"{float(z.real)!r},{float(z.imag)!r},{int(m)},{int(bool(c))},{rad},{int(sg)},"
                        f"{int(bool(b))},{how}")
        return "\n".join(rows) + "\n"

    def summary(self) -> str:
        """One line: kind, roots found, count, completeness, certificates, verdict, time.

        Returns
        -------
        str
        """
        v, reason = self.stability()
        return (f"{self.kind} system, n = {self.problem.n}: {self.roots.size} distinct roots "
                f"({self.found} with multiplicity) in the region, argument-principle count "
                f"{self.count}, complete {self.complete}, certified {int(self.certified.sum())}/"
                f"{self.roots.size}; stable: {v} ({reason}); {self.seconds:.2f} s")

    def plot(self, ax=None):
        """The rectangle with the roots (certified filled, multiplicity labelled, roots on the
        boundary boxed) and the asymptotes.

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Where to draw (default: a new 7 x 6 in figure).

        Returns
        -------
        matplotlib.axes.Axes
        """
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots(figsize=(7, 6), constrained_layout=True)
        re0, re1, im0, im1 = self.region
        ax.plot([re0, re1, re1, re0, re0], [im0, im0, im1, im1, im0], "k-", lw=0.8, label="region")
        z = self.roots
        c = self.certified
        ax.plot(z[c].real, z[c].imag, "o", ms=4, color="C0", label="root, certified")
        if np.any(~c):
            ax.plot(z[~c].real, z[~c].imag, "x", ms=6, color="C3", label="root, not certified")
        b = np.asarray(self.on_boundary, bool)
        if np.any(b):
            ax.plot(z[b].real, z[b].imag, "s", ms=9, mfc="none", color="C1",
                    label="on the boundary")
        for zi, m in zip(z, self.multiplicities):
            if m > 1:
                ax.annotate(f"x{m}", (zi.real, zi.imag), textcoords="offset points", xytext=(4, 4),
                            fontsize=8)
        first = True
        for a in self.asymptotes:
            ax.axvline(a, color="C2", ls="--", lw=0.9, label="chain asymptote" if first else None)
            first = False
        for lo, hi in (self.spectrum.essential_intervals if not self.asymptotes.size else []):
            ax.axvspan(lo, hi, color="C2", alpha=0.15, label="essential spectrum" if first else None)
            first = False
        if re0 < 0 < re1:
            ax.axvline(0, color="0.5", lw=0.6)
        pad = 0.03 * (re1 - re0)
        ax.set_xlim(re0 - pad, re1 + pad)
        ax.set_ylim(im0 - 0.03 * (im1 - im0), im1 + 0.03 * (im1 - im0))
        ax.set_xlabel("Re s [1/time unit of the delays]")
        ax.set_ylabel("Im s [rad per time unit of the delays]")
        ax.set_title(f"{self.kind}: {self.found} roots found, count {self.count}, "
                     f"{'complete' if self.complete else 'INCOMPLETE'}")
        ax.grid(alpha=0.3)
        ax.legend(loc="best", fontsize=8)
        return ax
