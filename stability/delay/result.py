"""The result of :func:`stability.delay.delay_roots`: roots, certificates, counts, verdict."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["DelayRoots"]

AXIS_TOL = 1e-12     # c_D within this of 0: the essential spectrum touches the imaginary axis


@dataclass(frozen=True, eq=False)
class DelayRoots:
    """Zeros of f(s) = det(sum_i A_i(s) e^(-tau_i s)) in a rectangle (like scipy's RootResults).

    s is in the reciprocal of the delays' time unit (for the wear models, per radian of
    rotation: Im s = spots per revolution, MODEL.md section 2).

    Attributes
    ----------
    problem : DelayProblem
        The characteristic function.
    region : tuple of 4 float
        (re_min, re_max, im_min, im_max) actually used [1/time unit].
    roots : ndarray complex
        Distinct roots found, ordered by decreasing Re s [1/time unit].
    multiplicities : ndarray int
        > 1 only for roots that coincide at the working precision of the cluster solver [-].
    certified : ndarray bool
        The disc |s - root| < radius is proven (argument principle) to hold exactly
        ``multiplicity`` zeros.
    radii : ndarray float
        Those discs' radii [1/time unit] (NaN where not certified).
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
    """

    problem: object
    region: tuple
    roots: np.ndarray
    multiplicities: np.ndarray
    certified: np.ndarray
    radii: np.ndarray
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
        """Roots inside the closed rectangle asked for (an edge moved outward adds a thin band)."""
        re0, re1, im0, im1 = self.requested_region or self.region
        r = self.roots
        return (r.real >= re0) & (r.real <= re1) & (r.imag >= im0) & (r.imag <= im1)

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
                "certified": bool(self.certified[i]), "radius": float(self.radii[i]),
                "sign": int(self.sign[i])}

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
        undecided = (self.roots.real > -self.radii_or_inf()) & (self.sign >= 0)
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

    def radii_or_inf(self) -> np.ndarray:
        """Certificate radii with inf where not certified.

        Returns
        -------
        ndarray float
            [1/time unit of the delays].
        """
        return np.where(np.isfinite(self.radii), self.radii, np.inf)

    @property
    def is_stable(self) -> bool | None:
        """True / False / None (undecided): see :meth:`stability` for the reason."""
        return self.stability()[0]

    def check(self) -> DelayRoots:
        """Return self if complete and every root certified; else raise CertificationError.

        Returns
        -------
        DelayRoots
            ``self``.

        Raises
        ------
        CertificationError
            Naming the first failed sub-rectangle (or the uncertified roots).
        """
        from ..errors import CertificationError
        if not self.complete:
            f = self.failures[0] if self.failures else {"rectangle": list(self.region), "message": ""}
            raise CertificationError(f"count {self.count} != roots found {self.found}: "
                                     f"{f['message']} (rectangle {f['rectangle']})")
        if not self.certified.all():
            z = self.roots[~self.certified]
            raise CertificationError(f"{z.size} roots not certified, e.g. {z[0]:.12g}")
        return self

    # ----- output -----------------------------------------------------------------------
    def to_json(self) -> dict:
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
            "radii": [fnum(r) for r in self.radii],
            "certificates": [str(c) for c in self.certificates],
            "sign": [int(x) for x in self.sign],
            "on_axis": [bool(x) for x in self.on_axis],
            "residuals": [fnum(r) for r in self.residuals],
            "kind": self.kind,
            "asymptotes": [float(a) for a in self.asymptotes],
            "spectrum": self.spectrum.to_json(),
            "is_stable": verdict,
            "stability_reason": reason,
            "rightmost": (None if self.rightmost is None else
                          {**self.rightmost, "root": [self.rightmost["root"].real,
                                                      self.rightmost["root"].imag],
                           "radius": fnum(self.rightmost["radius"])}),
            "failures": self.failures,
            "notes": self.notes,
            "region": list(self.region),
            "requested_region": list(self.requested_region or self.region),
            "in_requested_region": [bool(x) for x in self.in_requested_region],
            "method": self.method,
            "evaluations": int(self.evaluations),
            "seconds": float(self.seconds),
            "estimate": self.estimate,
        }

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
        """The rectangle with the roots (certified filled, multiplicity labelled) and asymptotes.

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
