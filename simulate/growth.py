"""Growth per revolution of each harmonic of a simulated wear pattern, as the roots define it.

The simulator records the Fourier coefficients a_k(n) of the stored wear u after every
revolution n.  With an initiation that repeats unchanged every revolution (the tyre's
bump) the linear run is an affine recursion u(n+1) = M u(n) + b (b: the wear the bump
lays down), so u(n) itself does not grow like a root: it tends to the forced pattern,
and a fit of |a_k(n)| measures the response to the bump, not the loop.  Its increments
d(n) = u(n+1) - u(n) obey the homogeneous recursion d(n+1) = M d(n): the constant b
cancels, so after the transient of the mechanics the ratio |d_k(n+1)|/|d_k(n)| is the
modulus of the root's multiplier, e^(2*pi*Re s_k) (:theory:`delay-equation, wear-loop`).  A road
initiation (once) and a seeded run without initiation obey the same recursion, so the
increments serve every run.  The growth per revolution is e^slope - 1 of a least-squares
line through ln|d_k(n)| over the last revolutions.

With clipping (the thesis' saturation, W >= 0) the recursion holds only where wear is
laid down; elsewhere the increment is cut to zero.  That mask couples the harmonics, so
the rates are those of the clipped run: close to the roots' where the mask covers most
of the circumference (the thesis tyre at 112 km/h: 5 spots -1.494e-5 per revolution
against the root's -1.508e-5), a few percent off elsewhere.  The estimate says so.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from stability.errors import ParameterError

__all__ = ["GrowthEstimate", "estimate_growth", "NOISE_FLOOR", "FIT_RMS_LIMIT"]

#: An increment below this fraction of the largest harmonic of u is rounding noise [-].
NOISE_FLOOR = 1e-12
#: Increments below this fraction of the harmonic's own amplitude: the harmonic is constant to
#: rounding (an exactly neutral root, e.g. a patch notch): its growth is the fit of ln|a_k|.
CONSTANT_HARMONIC = 1e-10
#: A fit whose ln|d_k| scatters more than this about its line is no clean exponential [-].
FIT_RMS_LIMIT = 0.05


@dataclass(frozen=True)
class GrowthEstimate:
    """Growth per revolution of each harmonic, how it was found and where it holds.

    Attributes
    ----------
    growth : np.ndarray (kmax + 1,)
        e^slope - 1 per revolution [-] of the increments' harmonic k (NaN: not measurable).
    measurable : np.ndarray of bool (kmax + 1,)
        The increments are above rounding noise and follow one exponential
        (rms of ln|d_k| about the line below :data:`FIT_RMS_LIMIT`).
    fit_rms : np.ndarray (kmax + 1,)
        Scatter of ln|d_k(n)| about the fitted line [-].
    first, last : int
        Revolutions (0-based) of the first and last increment in the fit.
    clip : bool
        The run clipped negative increments (the rates are the clipped run's).
    method : str
        One sentence: how the growth was found, and what clipping changes.
    """

    growth: np.ndarray
    measurable: np.ndarray
    fit_rms: np.ndarray
    first: int
    last: int
    clip: bool
    method: str

    def fastest(self) -> int:
        """The fastest-growing measurable harmonic k >= 1 (0 if none is measurable).

        Returns
        -------
        int
            Spot number [-].
        """
        g = np.where(self.measurable, self.growth, -np.inf)[1:]
        return int(np.argmax(g) + 1) if g.size and np.isfinite(g.max()) else 0

    def __repr__(self) -> str:
        k = self.fastest()
        top = f"fastest k = {k} ({self.growth[k]:+.4g}/rev)" if k else "no measurable harmonic"
        return (f"GrowthEstimate({top}, revolutions {self.first}..{self.last + 1}, "
                f"clip={self.clip})")


def estimate_growth(harmonics: np.ndarray, clip: bool, last_fraction: float = 0.5) -> GrowthEstimate:
    """Growth per revolution of every harmonic from the increments of the wear pattern.

    Parameters
    ----------
    harmonics : np.ndarray (revolutions, kmax + 1) complex
        Fourier coefficients a_k(n) of the stored wear after each revolution [m].
    clip : bool
        Whether the run clipped negative increments (changes the method's text only).
    last_fraction : float
        Fraction of the revolutions fitted [-], in (0, 1]: the transient of the
        initiation and of the mechanics lies before it.

    Returns
    -------
    GrowthEstimate

    Raises
    ------
    ParameterError
        ``last_fraction`` outside (0, 1] (``name`` ``"last_fraction"``), or fewer than
        three increments in the fit.
    """
    if not 0 < last_fraction <= 1:
        raise ParameterError(f"last_fraction = {last_fraction!r} is outside the allowed range (0, 1]",
                             name="last_fraction")
    d = np.diff(np.asarray(harmonics), axis=0)          # increments u(n+1) - u(n) per harmonic
    n = d.shape[0]
    start = int(n * (1 - last_fraction))
    if n - start < 3:
        raise ParameterError("too few revolutions to fit a growth rate (need >= 4 revolutions)",
                             name="last_fraction")
    a = np.abs(d[start:])
    own = np.abs(np.asarray(harmonics)[start + 1:])
    scale = float(np.max(np.abs(harmonics[-1]))) if harmonics.size else 0.0
    constant = np.max(a, axis=0) < CONSTANT_HARMONIC * own[-1]
    a = np.where(constant, own, a)          # a constant harmonic: the fit of ln|a_k| itself
    slope, rms = _log_line(a, start)
    above = np.all(a > NOISE_FLOOR * scale, axis=0) if scale > 0 else np.zeros(a.shape[1], bool)
    ok = above & np.isfinite(slope) & (rms < FIT_RMS_LIMIT)
    growth = np.where(np.isfinite(slope), np.expm1(slope), np.nan)
    method = (f"ratio per revolution of the increments u(n+1) - u(n) of each harmonic, fitted "
              f"over revolutions {start + 1}..{n + 1}: a fixed initiation cancels in them, so "
              "they obey the homogeneous recursion and the ratio is the root's multiplier "
              "e^(2 pi Re s_k)")
    if constant.any():
        method += ("; harmonics whose increments are at rounding level (exactly neutral) from "
                   "the fit of their own amplitude")
    if clip:
        method += ("; with clipping (W >= 0) the recursion holds only where wear is laid down, "
                   "which couples the harmonics: the rates are the clipped run's, close to but "
                   "not exactly the roots' (run with clip=False / --no-clip for the roots' own)")
    return GrowthEstimate(growth=growth, measurable=ok, fit_rms=rms, first=start, last=n - 1,
                          clip=bool(clip), method=method)


def _log_line(a: np.ndarray, start: int) -> tuple[np.ndarray, np.ndarray]:
    """Slope [1/revolution] and rms scatter [-] of least-squares lines through ln a per column."""
    x = np.arange(start, start + a.shape[0], dtype=float)
    xm = x - x.mean()
    with np.errstate(divide="ignore", invalid="ignore"):
        y = np.log(a)
        slope = (xm @ (y - y.mean(axis=0))) / (xm @ xm)
        resid = y - y.mean(axis=0) - np.outer(xm, slope)
        rms = np.sqrt(np.mean(resid ** 2, axis=0))
    return slope, rms
