"""Time-domain simulation of the tyre and quarter-car models with the wear feedback.

Four models (MODEL.md sections 4-6): linear or nonlinear wear law, on the tyre
or the quarter car.  The mechanics are linear in both; only the wear law (and
contact loss, Fn <= 0) is nonlinear.

* The circumference is sampled at N points (``samples_per_rev``): the delay of
  one revolution is exactly N samples and the wear is stored per position.
* Contact input w = u(t - T) + i(t) (eq. 3.21): the stored wear of the previous
  revolution plus the initiation.  Over one revolution w is known in advance, so
  the mechanics are advanced a revolution at a time by the exact first-order
  hold recursion of each mode (:mod:`simulate.discretise`).
* Wear per revolution at each position (eqs. 3.9-3.10, 3.21):
  linear     W = Cwear*(zb - w), clipped to W >= 0 by default (thesis Fig 3.13);
  nonlinear  W = nu*max(0, |FyMF(Fn0)| - |FyMF(Fn)|)*Fn0^n,  Fn = Fn0 + cr*(w - zb)
  (``clip=False`` drops the max, making the linear model exactly linear).
* Initiations (Figs 3.4-3.5): from the tyre (repeats every revolution at the same
  place) or from the road (once, in the first revolution); a rectangular step of
  given length along the circumference and height, or any height profile against
  angle.  Each sample takes the average of the profile over its cell, so results
  converge smoothly with N.

``wear_m`` is the stored wear u after the last revolution, per position (the
sign convention of MODEL.md section 5: u enters the contact force like a bump).
The polar contour draws the tread at r = R - u(theta) on an imaginary radius
R = 1.5 x max|u| (thesis Fig 3.10) so the spots show.
"""
from __future__ import annotations

from dataclasses import dataclass, field
import math
import os
from typing import TYPE_CHECKING

import numpy as np
import scipy.fft
from numpy.typing import ArrayLike

from stability.errors import ParameterError
from stability.parameters import SPEED_MAX, SPEED_MIN
from .discretise import ModalFilter

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from stability.models import QuarterCarModel, TyreModel

#: Below this fraction of the largest |wear| the harmonics 1..kmax are rounding
#: noise: the wear has no spot pattern (e.g. Cwear = 0, or a uniform wear only).
NO_PATTERN = 1e-12
#: Samples per revolution allowed [-]: 16 still resolves the low spot numbers; 2**20
#: (about 1e6) bounds the size of one revolution's arrays.
SAMPLES_RANGE = (16, 2 ** 20)
#: Slack when counting whole revolutions in a duration [-]: a duration that is a
#: whole number of revolutions must not lose the last one to rounding.
REVOLUTION_SLACK = 1e-9


class ContactLossError(RuntimeError):
    """The normal force reached zero: the model's contact assumption no longer holds (MODEL.md section 6)."""


def revolutions_for(model: TyreModel | QuarterCarModel, speed: float, duration: float) -> int:
    """Whole revolutions simulated for ``duration`` at ``speed`` (at least one).

    Parameters
    ----------
    model : TyreModel or QuarterCarModel
        Gives Omega = V/(3.6 r) [rad/s] (MODEL.md section 2).
    speed : float
        Forward speed [km/h].
    duration : float
        Time [s].

    Returns
    -------
    int
        ``max(1, floor(duration/T))`` with T = 2*pi/Omega [s].
    """
    T = 2 * math.pi / float(model.Omega(speed))
    return max(1, int(math.floor(duration / T + REVOLUTION_SLACK)))


def check_run(speed: float, duration: float, samples_per_rev: int) -> None:
    """Check the run settings of :func:`simulate`.

    Parameters
    ----------
    speed : float
        Forward speed [km/h], within ``SPEED_MIN .. SPEED_MAX``.
    duration : float
        Time [s], > 0 and finite.
    samples_per_rev : int
        Samples per revolution [-], an integer within :data:`SAMPLES_RANGE`.

    Raises
    ------
    ParameterError
        A value of the wrong type, not finite or out of range (named).
    """
    if isinstance(speed, bool) or not isinstance(speed, (int, float, np.number)) \
            or not (math.isfinite(speed) and SPEED_MIN <= speed <= SPEED_MAX):
        raise ParameterError(f"speed = {speed!r} km/h is outside the allowed range "
                             f"{SPEED_MIN:g} .. {SPEED_MAX:g} km/h")
    if isinstance(duration, bool) or not isinstance(duration, (int, float, np.number)) \
            or not (math.isfinite(duration) and duration > 0):
        raise ParameterError(f"duration = {duration!r} s is outside the allowed range: duration > 0")
    N = samples_per_rev
    if isinstance(N, bool) or not isinstance(N, (int, np.integer)) \
            or not SAMPLES_RANGE[0] <= N <= SAMPLES_RANGE[1]:
        raise ParameterError(f"samples_per_rev = {samples_per_rev!r} is outside the allowed range "
                             f"{SAMPLES_RANGE[0]}..{SAMPLES_RANGE[1]} (an integer)")


# ------------------------------------------------------------------ initiations
@dataclass(frozen=True)
class Initiation:
    """Contact-height disturbance [m] against angle on the tread (thesis Figs 3.4-3.5, MODEL.md section 8).

    Parameters
    ----------
    source : {"tyre", "road"}
        "tyre": the profile repeats every revolution at the same place;
        "road": it acts once, during the first revolution.
    length : float
        Length of the rectangular step along the circumference [m] (default 1 cm).
    height : float
        Height of the step [m] (default 1 mm).
    profile : (angle_deg, height_m) arrays, optional
        A measured height profile (e.g. a tread scan line, Fig 4.8) instead of the
        step: angle [deg], height [m]; linear between points, periodic over 360 deg.

    Raises
    ------
    ParameterError
        Unknown ``source``, a negative or non-finite ``length``, a non-finite
        ``height``, or an invalid ``profile`` (see :func:`check_profile`).
    """

    source: str = "tyre"
    length: float = 0.01
    height: float = 0.001
    profile: tuple | None = None

    def __post_init__(self):
        if self.source not in ("tyre", "road"):
            raise ParameterError(f"init_source = {self.source!r}: allowed 'tyre' or 'road'")
        if self.profile is None:
            if not (math.isfinite(self.length) and self.length >= 0):
                raise ParameterError(f"init_length = {self.length} m is outside the allowed range >= 0")
            if not math.isfinite(self.height):
                raise ParameterError(f"init_height = {self.height} m must be finite")
        else:
            object.__setattr__(self, "profile", check_profile(self.profile))

    def cell_averages(self, N: int, r: float) -> np.ndarray:
        """Average height over each of the N sample cells of one revolution.

        Parameters
        ----------
        N : int
            Samples per revolution [-].
        r : float
            Wheel radius [m] (turns the step length into an angle).

        Returns
        -------
        ndarray (N,)
            Initiation height i per cell [m] (exact cell averages of the step or of the
            piecewise-linear profile).
        """
        edges = np.linspace(0.0, 2 * math.pi, N + 1)
        if self.profile is None:
            span = self.length / r                 # angular extent [rad]
            if span >= 2 * math.pi:
                return np.full(N, self.height)
            a, b = 0.0, span
            overlap = np.clip(np.minimum(edges[1:], b) - np.maximum(edges[:-1], a), 0, None)
            return self.height * overlap / np.diff(edges)
        ang = np.deg2rad(np.asarray(self.profile[0], float)) % (2 * math.pi)
        hgt = np.asarray(self.profile[1], float)
        order = np.argsort(ang)
        ang, hgt = ang[order], hgt[order]
        # periodic piecewise-linear profile: exact cell averages via the cumulative integral
        a_ext = np.concatenate([ang - 2 * math.pi, ang, ang + 2 * math.pi])
        h_ext = np.concatenate([hgt, hgt, hgt])
        cum = np.concatenate([[0.0], np.cumsum(0.5 * (h_ext[1:] + h_ext[:-1]) * np.diff(a_ext))])

        def integral(x):
            """Integral of the periodic piecewise-linear profile from the start of the extended grid.

            Parameters
            ----------
            x : ndarray
                Angles [rad] in [0, 2*pi].

            Returns
            -------
            ndarray
                Integral of the height [m rad].
            """
            j = np.clip(np.searchsorted(a_ext, x) - 1, 0, a_ext.size - 2)
            dx = x - a_ext[j]
            slope = (h_ext[j + 1] - h_ext[j]) / np.maximum(a_ext[j + 1] - a_ext[j], 1e-300)
            return cum[j] + h_ext[j] * dx + 0.5 * slope * dx ** 2

        return (integral(edges[1:]) - integral(edges[:-1])) / np.diff(edges)


def check_profile(profile: tuple, where: str = "profile") -> tuple[np.ndarray, np.ndarray]:
    """Validate a height profile (angle [deg], height [m]); return it as two float arrays.

    At least two rows, every value finite, and at least two different angles
    (modulo 360 deg); the profile is periodic, piecewise linear between the points.

    Parameters
    ----------
    profile : (array_like, array_like)
        Angles [deg] and heights [m], of equal length.
    where : str
        Name of the source, used in messages.

    Returns
    -------
    tuple of ndarray
        ``(angle_deg, height_m)`` as flat float arrays.

    Raises
    ------
    ParameterError
        Not two equal-length arrays, fewer than two points, a non-finite value, or
        all angles equal modulo 360 deg.
    """
    try:
        ang, hgt = profile
        ang = np.asarray(ang, dtype=float).ravel()
        hgt = np.asarray(hgt, dtype=float).ravel()
    except (TypeError, ValueError):
        raise ParameterError(f"{where} must be two equal-length arrays: angle [deg], "
                             "height [m]") from None
    if ang.size != hgt.size:
        raise ParameterError(f"{where}: {ang.size} angles but {hgt.size} heights")
    if ang.size < 2:
        raise ParameterError(f"{where} needs at least two points, got {ang.size}")
    bad = ~(np.isfinite(ang) & np.isfinite(hgt))
    if bad.any():
        j = int(np.argmax(bad))
        raise ParameterError(f"{where}: point {j + 1} ({ang[j]:g} deg, {hgt[j]:g} m) is not finite")
    if np.unique(np.round(ang % 360.0, 12)).size < 2:
        raise ParameterError(f"{where}: all angles are equal ({ang[0]:g} deg mod 360); "
                             "a profile needs at least two different angles")
    return (ang, hgt)


def read_profile_csv(path: str | os.PathLike) -> tuple[np.ndarray, np.ndarray]:
    """Read a tread scan line: two columns, angle [deg] and height [m] (header optional).

    Every row must have exactly two numbers (a header line of text and # comments
    are allowed); a missing, non-numeric or non-finite value is refused with its
    line number.

    Parameters
    ----------
    path : str or Path
        The CSV file.

    Returns
    -------
    tuple of ndarray
        ``(angle_deg, height_m)`` (see :func:`check_profile`).

    Raises
    ------
    ParameterError
        Unreadable file, a bad row (its line number named), or an invalid profile.
    """
    try:
        with open(path, encoding="utf-8", errors="replace") as f:
            text = f.read()
    except OSError as exc:
        raise ParameterError(f"cannot read profile '{path}': {exc.strerror}") from None
    ang, hgt = [], []
    first = True
    for lineno, raw in enumerate(text.splitlines(), start=1):
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        cells = [c.strip() for c in line.split(",")]
        try:
            values = [float(c) for c in cells]
        except ValueError:
            if first and ang == []:     # a header line
                first = False
                continue
            raise ParameterError(f"profile '{path}' line {lineno}: '{raw.strip()[:40]}' is not "
                                 "two numbers (angle [deg], height [m])") from None
        first = False
        if len(values) != 2:
            raise ParameterError(f"profile '{path}' line {lineno}: {len(values)} columns; "
                                 "a profile has exactly two: angle [deg], height [m]")
        if not all(math.isfinite(v) for v in values):
            raise ParameterError(f"profile '{path}' line {lineno}: '{raw.strip()[:40]}' is not "
                                 "finite")
        ang.append(values[0])
        hgt.append(values[1])
    return check_profile((np.array(ang), np.array(hgt)), f"profile '{path}'")


# ------------------------------------------------------------------ result
@dataclass
class SimulationResult:
    """Outcome of :func:`simulate`.

    Attributes
    ----------
    model : TyreModel or QuarterCarModel
        The model simulated.
    nonlinear : bool
        True: Magic Formula wear law (eq. 3.7); False: linear Cwear law (eq. 3.21).
    clip : bool
        Negative wear increments clipped to zero (thesis Fig 3.13).
    speed_kmh : float
        Forward speed [km/h].
    samples_per_rev : int
        Samples per revolution N [-].
    revolutions : int
        Revolutions simulated [-].
    duration_s : float
        Time simulated, a whole number of revolutions [s].
    angle_deg : ndarray (N,)
        Positions on the circumference [deg].
    wear_m : ndarray (N,)
        Stored wear u after the last revolution [m] (MODEL.md section 5 sign convention).
    history_time_s : ndarray (revolutions,)
        End time of each revolution [s].
    history_mean_wear_m, history_max_wear_m : ndarray (revolutions,)
        Mean and maximum of u after each revolution [m].
    harmonics : ndarray complex (revolutions, kmax + 1)
        Fourier coefficients a_k of u per revolution [m] (k = spots per revolution).
    force_N : ndarray (N,)
        Normal force Fn over the last revolution [N].
    displacements_m : dict of str to ndarray (N,)
        Displacements from equilibrium over the last revolution [m] (zb; za, zs for the
        quarter car).
    initiation : Initiation
        The initiation used.
    contact_loss : dict or None
        Where Fn <= 0 was met: ``time_s`` [s], ``angle_deg`` [deg], ``force_N`` [N],
        ``revolution`` [-]; None if never.
    requested_duration_s : float
        The duration asked for [s].
    """

    model: object
    nonlinear: bool
    clip: bool
    speed_kmh: float
    samples_per_rev: int
    revolutions: int
    duration_s: float
    angle_deg: np.ndarray
    wear_m: np.ndarray
    history_time_s: np.ndarray
    history_mean_wear_m: np.ndarray
    history_max_wear_m: np.ndarray
    harmonics: np.ndarray
    force_N: np.ndarray
    displacements_m: dict
    initiation: Initiation
    contact_loss: dict | None = None
    requested_duration_s: float = field(default=None)

    @property
    def mean_wear_m(self) -> float:
        """Mean stored wear over the circumference after the last revolution [m]."""
        return float(np.mean(self.wear_m))

    @property
    def max_wear_m(self) -> float:
        """Largest stored wear after the last revolution [m]."""
        return float(np.max(self.wear_m))

    @property
    def has_pattern(self) -> bool:
        """False when the wear has no spots: zero, or only uniform (harmonics at rounding level)."""
        a = np.abs(self.harmonics[-1, 1:])
        scale = float(np.max(np.abs(self.wear_m))) if self.wear_m.size else 0.0
        return a.size > 0 and scale > 0 and float(a.max()) > NO_PATTERN * scale

    @property
    def spots(self) -> int:
        """Dominant harmonic (k >= 1) of the last revolution's wear: the spot number.

        0 when the wear has no spot pattern (:attr:`has_pattern` False), e.g. no wear.
        """
        if not self.has_pattern:
            return 0
        return int(np.argmax(np.abs(self.harmonics[-1, 1:])) + 1)

    def spots_text(self) -> str:
        """The spot number in words, for tables and titles.

        Returns
        -------
        str
            "dominant harmonic k spots", "no wear" or "no spot pattern (uniform wear)".
        """
        if self.has_pattern:
            return f"dominant harmonic {self.spots} spots"
        if not np.any(self.wear_m):
            return "no wear"
        return "no spot pattern (uniform wear)"

    def harmonic_growth(self, k: int | None = None,
                        last_fraction: float = 0.5) -> float | np.ndarray:
        """Growth per revolution of harmonic k, fitted over the last revolutions.

        A least-squares line through log|a_k(rev)| over the last ``last_fraction`` of the
        revolutions; the growth is e^slope - 1 per revolution.  It compares with the
        roots as e^(2*pi*Re s_k) - 1 (MODEL.md section 2).

        Parameters
        ----------
        k : int, optional
            Spot number [-], 0..kmax; default: all.
        last_fraction : float
            Fraction of the revolutions used for the fit [-], in (0, 1].

        Returns
        -------
        float or ndarray
            Growth per revolution [-] of harmonic ``k`` (or of every harmonic).

        Raises
        ------
        ValueError
            Fewer than three revolutions in the fit.
        """
        n = self.harmonics.shape[0]
        start = int(n * (1 - last_fraction))
        if n - start < 3:
            raise ValueError("too few revolutions to fit a growth rate (need >= 3)")
        a = np.abs(self.harmonics[start:])
        x = np.arange(start, n, dtype=float)
        with np.errstate(divide="ignore"):
            y = np.log(a)
        xm = x - x.mean()
        slope = (xm @ (y - y.mean(axis=0))) / (xm @ xm)
        g = np.expm1(slope)
        return g if k is None else float(g[k])

    def to_json(self) -> dict:
        """The result as a JSON-ready dict (the ``wear-sim --json`` output).

        Returns
        -------
        dict
            Model kind, speed [km/h], durations [s], revolutions, settings, wear against
            angle [deg, m], mean and max wear [m], spot number, history [s, m] and contact loss.
        """
        return {"model": self.model.kind, "speed_kmh": self.speed_kmh,
                "duration_s": self.requested_duration_s, "simulated_s": self.duration_s,
                "revolutions": self.revolutions, "nonlinear": self.nonlinear, "clip": self.clip,
                "samples_per_rev": self.samples_per_rev,
                "angle_deg": self.angle_deg.tolist(), "wear_m": self.wear_m.tolist(),
                "mean_wear_m": self.mean_wear_m, "max_wear_m": self.max_wear_m,
                "spots": self.spots,
                "history": {"time_s": self.history_time_s.tolist(),
                            "mean_wear_m": self.history_mean_wear_m.tolist(),
                            "max_wear_m": self.history_max_wear_m.tolist()},
                "contact_loss": self.contact_loss}

    # ------------------------------------------------------------- figures
    def plot(self, fig=None) -> Figure:
        """Four panels: wear against angle, polar contour, wear against time, normal force.

        The quarter car's fourth panel shows the displacements and the force (thesis Fig 3.20).

        Parameters
        ----------
        fig : matplotlib.figure.Figure, optional
            Where to draw (default: a new 12 x 9 in figure).

        Returns
        -------
        matplotlib.figure.Figure
        """
        import matplotlib.pyplot as plt

        if fig is None:
            fig = plt.figure(figsize=(12, 9), constrained_layout=True)
        ax1 = fig.add_subplot(2, 2, 1)
        self.plot_wear(ax1)
        ax2 = fig.add_subplot(2, 2, 2, projection="polar")
        self.plot_contour(ax2)
        ax3 = fig.add_subplot(2, 2, 3)
        self.plot_history(ax3)
        ax4 = fig.add_subplot(2, 2, 4)
        if self.model.kind == "quarter-car":
            self.plot_displacements(ax4)
        else:
            self.plot_force(ax4)
        kind = "nonlinear" if self.nonlinear else "linear"
        fig.suptitle(f"{kind} {self.model.kind} model, {self.speed_kmh:g} km/h, "
                     f"{self.duration_s:.1f} s ({self.revolutions} revolutions), "
                     f"{self.initiation.source} initiation; {self.spots_text()}")
        return fig

    @staticmethod
    def _around(ax, ylabel, title):
        """Axes against the position on the circumference.

        Parameters
        ----------
        ax : matplotlib.axes.Axes
            The axes.
        ylabel, title : str
            Labels.

        Returns
        -------
        matplotlib.axes.Axes
        """
        ax.set_xlabel("position on the circumference [deg]")
        ax.set_ylabel(ylabel)
        ax.set_xlim(0, 360)
        ax.grid(alpha=0.3)
        ax.set_title(title)
        return ax

    def plot_wear(self, ax):
        """Wear u after the last revolution against the position [µm vs deg].

        Parameters
        ----------
        ax : matplotlib.axes.Axes
            Where to draw.

        Returns
        -------
        matplotlib.axes.Axes
        """
        ax.plot(self.angle_deg, self.wear_m * 1e6)
        return self._around(ax, "wear u after the last revolution [µm]", "wear over the last revolution")

    def plot_contour(self, ax):
        """Polar wear contour: r = R - u on an imaginary radius R = 1.5 max|u| (thesis Fig 3.10).

        Parameters
        ----------
        ax : matplotlib.projections.polar.PolarAxes
            Polar axes to draw on (radius in µm).

        Returns
        -------
        matplotlib.axes.Axes
        """
        R = 1.5 * max(np.max(np.abs(self.wear_m)), 1e-30)
        th = np.deg2rad(np.append(self.angle_deg, 360.0))
        u = np.append(self.wear_m, self.wear_m[0])
        ax.plot(th, (R - u) * 1e6, color="tab:red", label="worn tread, R - u")
        ax.plot(th, np.full(th.size, R * 1e6), ":", color="0.5", label="R = 1.5 max|u|")
        ax.set_ylim(0, 1.05 * (R + np.max(np.abs(u))) * 1e6)
        ax.set_title("wear contour (radius in µm), "
                     + (f"{self.spots} spots" if self.has_pattern else "no spots"), pad=14)
        ax.legend(loc="lower left", fontsize=8, bbox_to_anchor=(-0.15, -0.12))
        return ax

    def plot_history(self, ax):
        """Mean and maximum wear against time [µm vs s] (thesis Fig 3.15).

        Parameters
        ----------
        ax : matplotlib.axes.Axes
            Where to draw.

        Returns
        -------
        matplotlib.axes.Axes
        """
        ax.plot(self.history_time_s, self.history_mean_wear_m * 1e6, label="mean")
        ax.plot(self.history_time_s, self.history_max_wear_m * 1e6, label="maximum")
        ax.set_xlabel("time [s]")
        ax.set_ylabel("wear [µm]")
        ax.legend()
        ax.grid(alpha=0.3)
        ax.set_title("wear against time")
        return ax

    def plot_force(self, ax):
        """Normal force over the last revolution [N vs deg] (thesis Fig 3.8).

        Parameters
        ----------
        ax : matplotlib.axes.Axes
            Where to draw.

        Returns
        -------
        matplotlib.axes.Axes
        """
        ax.plot(self.angle_deg, self.force_N)
        return self._around(ax, "normal force Fn [N]", "normal force over the last revolution")

    def plot_displacements(self, ax):
        """Displacements [µm] and normal force [N] over the last revolution (thesis Fig 3.20).

        Parameters
        ----------
        ax : matplotlib.axes.Axes
            Where to draw (a twin axis is added for the force).

        Returns
        -------
        matplotlib.axes.Axes
        """
        for name, z in self.displacements_m.items():
            ax.plot(self.angle_deg, z * 1e6, label=name)
        self._around(ax, "displacement from equilibrium [µm]",
                     "displacements and force over the last revolution")
        ax2 = ax.twinx()
        ax2.plot(self.angle_deg, self.force_N, color="k", lw=0.8, label="Fn")
        ax2.set_ylabel("normal force Fn [N]")
        h1, l1 = ax.get_legend_handles_labels()
        h2, l2 = ax2.get_legend_handles_labels()
        ax.legend(h1 + h2, l1 + l2, fontsize=8, loc="upper right")
        return ax


# ------------------------------------------------------------------ simulator
def simulate(model: TyreModel | QuarterCarModel, speed: float, duration: float = 100.0,
             nonlinear: bool = False, clip: bool = True, initiation: Initiation | None = None,
             samples_per_rev: int = 4096, seed_wear: ArrayLike | None = None, kmax: int = 30,
             stop_on_contact_loss: bool = True) -> SimulationResult:
    """Simulate the wear feedback (MODEL.md sections 4-6) at constant speed.

    Parameters
    ----------
    model : TyreModel or QuarterCarModel
        Scalar parameters.
    speed : float
        Forward speed [km/h].
    duration : float
        Time [s]; a whole number of revolutions is simulated (at least one).
    nonlinear : bool
        Magic Formula wear law (eq. 3.7) instead of the linear Cwear law (eq. 3.21).
    clip : bool
        One-sided wear (no negative increments), as the thesis' Simulink model (Fig 3.13).
    initiation : Initiation, optional
        Default: the tyre initiation 1 cm long and 1 mm high.
    samples_per_rev : int
        Samples per revolution N [-] (the delay is exactly N samples).
    seed_wear : array (N,), optional
        Initial stored wear u [m] (for eigen-growth checks with a zero initiation).
    kmax : int
        Harmonics recorded per revolution [-] (at most N // 2).
    stop_on_contact_loss : bool
        Raise :class:`ContactLossError` where Fn <= 0 (else stop and report it).

    Returns
    -------
    SimulationResult

    Raises
    ------
    ParameterError
        Array-valued parameters, or speed, duration or ``samples_per_rev`` out of range.
    ValueError
        ``seed_wear`` without N entries.
    ContactLossError
        Fn <= 0 with ``stop_on_contact_loss``.
    """
    if model.shape != ():
        raise ParameterError("simulate needs scalar parameters")
    check_run(speed, duration, samples_per_rev)
    N = int(samples_per_rev)
    # harmonics recorded: no more than a revolution of N samples holds (rfft: N//2 + 1)
    kmax = min(int(kmax), N // 2)
    init = Initiation() if initiation is None else initiation
    r = float(model.r)
    Om = float(model.Omega(speed))
    T = 2 * math.pi / Om
    revs = max(1, int(math.floor(duration / T + REVOLUTION_SLACK)))
    h = T / N
    filt = ModalFilter.from_model(model, h)
    i_cells = init.cell_averages(N, r)
    zeros = np.zeros(N)
    C = float(model.cwear)
    cr = float(model.cr)
    Fn0 = float(model.Fn0)
    if nonlinear:
        a0, g0 = math.radians(float(model.alpha)), math.radians(float(model.gamma))
        load_curve = model.mf.load_curve(a0, g0)
        Fy_static = abs(float(load_curve(Fn0)))
        wear_scale = float(model.nu) * Fn0 ** float(model.n)

    def wear_increment(zb, w, Fn):
        """Wear per revolution at each position (eq. 3.7 or its linearisation 3.21).

        Parameters
        ----------
        zb : ndarray (N,)
            Belt displacement from equilibrium [m].
        w : ndarray (N,)
            Contact input u(t - T) + i(t) [m].
        Fn : ndarray (N,)
            Normal force [N] (used by the nonlinear law).

        Returns
        -------
        ndarray (N,)
            Wear increment [m], clipped at 0 when ``clip``.
        """
        if nonlinear:
            dW = np.abs(load_curve(Fn))
            np.subtract(Fy_static, dW, out=dW)
            dW *= wear_scale
        else:
            dW = C * (zb - w)
        return np.maximum(dW, 0.0, out=dW) if clip else dW

    u = np.zeros(N) if seed_wear is None else np.array(seed_wear, dtype=float)
    if u.shape != (N,):
        raise ValueError(f"seed_wear must have samples_per_rev = {N} entries")
    xi = np.zeros(filt.lam.size, dtype=complex)
    hist_mean = np.empty(revs)
    hist_max = np.empty(revs)
    harm = np.empty((revs, kmax + 1), dtype=complex)
    contact = None
    done = 0
    for rev in range(revs):
        i_now = i_cells if (init.source == "tyre" or rev == 0) else zeros
        i_next0 = i_cells[0] if init.source == "tyre" else 0.0
        w = u + i_now
        y, xi_last = filt.run(xi, w)
        zb = y[0]
        Fn = Fn0 + cr * (w - zb)
        lost = bool(np.any(Fn <= 0))
        if lost:
            j = int(np.argmax(Fn <= 0))
            contact = {"time_s": (rev + j / N) * T, "angle_deg": 360.0 * j / N,
                       "force_N": float(Fn[j]), "revolution": rev}
            if stop_on_contact_loss:
                raise ContactLossError(
                    f"contact lost (Fn = {Fn[j]:.1f} N <= 0) at t = {contact['time_s']:.4f} s, "
                    f"{contact['angle_deg']:.1f} deg; the model does not hold past this point")
        u = u + wear_increment(zb, w, Fn)
        xi = filt.finish(xi_last, w[-1], u[0] + i_next0)     # first-order hold to the next sample
        hist_mean[rev], hist_max[rev] = u.mean(), u.max()
        harm[rev] = scipy.fft.rfft(u)[:kmax + 1] / N
        last = (w, y, Fn)
        done = rev + 1
        if lost:                       # reported, not integrated through
            break
    w, y, Fn = last
    disp = {name: y[j] for j, name in enumerate(filt.names)}
    return SimulationResult(
        model=model, nonlinear=nonlinear, clip=clip, speed_kmh=float(speed), samples_per_rev=N,
        revolutions=done, duration_s=done * T, angle_deg=360.0 * np.arange(N) / N, wear_m=u,
        history_time_s=T * np.arange(1, done + 1), history_mean_wear_m=hist_mean[:done],
        history_max_wear_m=hist_max[:done], harmonics=harm[:done], force_N=Fn,
        displacements_m=disp, initiation=init, contact_loss=contact,
        requested_duration_s=float(duration))
