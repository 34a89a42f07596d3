"""Time-domain simulation of the wear feedback: any linear vehicle, patch, wear law.

Models (MODEL.md sections 4-6, 10-12): the thesis tyre and quarter car, or any
:class:`~stability.vehicle.VehicleModel` given by its contact stiffness K; Veen's
local law (section 4) or Sueoka's global law (section 12), each linear or nonlinear;
a point contact or a finite patch (section 11).  The mechanics are linear in all;
only the wear law (and contact loss, Fn <= 0) is nonlinear.

* The circumference is sampled at N points (``samples_per_rev``): the delay of
  one revolution is exactly N samples and the wear is stored per position.
* Contact input w = u(t - T) + i(t) (eq. 3.21; Sueoka: w = -(U - uniform)(t - T) + i):
  the stored wear of the previous revolution plus the initiation.  Over one
  revolution w is known in advance, so the mechanics are advanced a revolution at a
  time by the exact first-order hold recursion of each mode
  (:mod:`simulate.discretise`; a vehicle's modes are the partial fractions of K).
* Force: Fn = Fn0 + dFn, dFn = cr*(w - zb) (eq. 3.1) or K applied to w (section 10).
* Wear per revolution at each position (eqs. 3.9-3.10, 3.21, C.1):
  Veen linear     W = -kappa*dFn (= Cwear*(zb - w)), clipped to W >= 0 by default
  (thesis Fig 3.13); Veen nonlinear  W = nu*max(0, |FyMF(Fn0)| - |FyMF(Fn)|)*Fn0^n;
  Sueoka linear   W = U0 + kappa_s*dFn; nonlinear W = U0*(Fn/Fn0)^n (U0 = kappa_s*Fn0/n
  per revolution, the tread life), clipped to W >= 0; only W - U0 is stored.
  (``clip=False`` drops the clipping, making the linear models exactly linear.)
* Contact patch (patch_length > 0): the mechanics see the pressure-weighted mean of w
  over +-phi = +-patch_length/(2r) and each position receives the same weighted mean
  of W (circular convolution per revolution, :func:`patch_weights`).
* Initiations (Figs 3.4-3.5): from the tyre (repeats every revolution at the same
  place) or from the road (once, in the first revolution); a rectangular step of
  given length along the circumference and height, or any height profile against
  angle.  Each sample takes the average of the profile over its cell, so results
  converge smoothly with N.

``wear_m`` is Veen's stored wear u after the last revolution, per position (the sign
convention of MODEL.md section 5: u enters the contact force like a bump), or for
Sueoka's law the material removed minus the uniform wear (``uniform_wear_m``, reported
apart): the two laws' spots sit opposite (thesis Fig C.2).  The polar contour draws the
tread at r = R - wear on an imaginary radius R = 1.5 x max|wear| (thesis Fig 3.10) so the
spots show.
"""
from __future__ import annotations

from dataclasses import dataclass, field
import math

import numpy as np
import scipy.fft

from stability.errors import ParameterError
from stability.parameters import SPEED_MAX, SPEED_MIN
from stability.patch import patch_angle
from .discretise import ModalFilter

#: Below this fraction of the largest |wear| the harmonics 1..kmax are rounding
#: noise: the wear has no spot pattern (e.g. Cwear = 0, or a uniform wear only).
NO_PATTERN = 1e-12
SAMPLES_RANGE = (16, 2 ** 20)
#: A contact patch must span at least this many samples of the circumference: fewer
#: and the sampled mean is a point contact in disguise (its F(j*k) is not resolved).
PATCH_MIN_SAMPLES = 4


class ContactLossError(RuntimeError):
    """The normal force reached zero: the model's contact assumption no longer holds."""


def revolutions_for(model, speed: float, duration: float) -> int:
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
    return max(1, int(math.floor(duration / T + 1e-9)))


def check_run(speed, duration, samples_per_rev) -> None:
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
    """Contact-height disturbance [m] against angle on the tread.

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
        A measured height profile (e.g. a tread scan line) instead of the step;
        linear between points, periodic over 360 deg.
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


def check_profile(profile, where: str = "profile") -> tuple:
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


def read_profile_csv(path) -> tuple:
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
    angle_deg : (N,) positions on the circumference [deg]
    wear_m : (N,) stored wear after the last revolution [m]: Veen's u (eq. 3.21), or for
        Sueoka's law the material removed minus the uniform wear ``uniform_wear_m``
    uniform_wear_m : float, Sueoka: the uniform material removed, U0 per revolution [m]
    revolutions : int, duration_s : float (simulated) [s], speed_kmh : float
    history_time_s, history_mean_wear_m, history_max_wear_m : per revolution
    harmonics : (revolutions, kmax + 1) complex Fourier coefficients of u per revolution [m]
    force_N : (N,) normal force over the last revolution [N]
    displacements_m : dict name -> (N,) displacements over the last revolution [m]
    contact_loss : dict or None (time_s, angle_deg, force_N) where Fn <= 0 was met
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
    uniform_wear_m: float = 0.0

    @property
    def sueoka(self) -> bool:
        """Sueoka's law: ``wear_m`` is the material removed beyond the uniform wear."""
        return getattr(self.model, "wear_law", "veen") == "sueoka"

    @property
    def wear_quantity(self) -> str:
        """What ``wear_m`` is, in words (for plots and JSON)."""
        if self.sueoka:
            return "material removed U minus the uniform wear (Sueoka, MODEL.md section 12)"
        return "stored wear u (Veen, MODEL.md sections 4-5: u enters the force like a bump)"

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

    def harmonic_growth(self, k=None, last_fraction: float = 0.5):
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
                "contact_loss": self.contact_loss,
                "wear_law": getattr(self.model, "wear_law", "veen"),
                "wear_quantity": self.wear_quantity,
                "uniform_wear_m": self.uniform_wear_m,
                "kappa": float(self.model.kappa), "cwear": float(self.model.cwear),
                "patch_length_m": float(getattr(self.model, "patch_length", 0.0)),
                "patch_pressure": getattr(self.model, "patch_pressure", "uniform")}

    # ------------------------------------------------------------- figures
    def plot(self, fig=None):
        """Four panels: wear, polar contour, wear against time, force (see :mod:`simulate.plotting`).

        Parameters
        ----------
        fig : matplotlib Figure, optional
            Where to draw (a new figure if None).

        Returns
        -------
        matplotlib Figure
        """
        from .plotting import plot_simulation
        return plot_simulation(self, fig=fig)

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
        from .plotting import plot_wear
        return plot_wear(self, ax)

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
        from .plotting import plot_contour
        return plot_contour(self, ax)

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
        from .plotting import plot_history
        return plot_history(self, ax)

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
        from .plotting import plot_force
        return plot_force(self, ax)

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
        from .plotting import plot_displacements
        return plot_displacements(self, ax)


# ------------------------------------------------------------------ simulator
def patch_weights(N: int, phi: float, pressure: str) -> np.ndarray:
    """Weights of the contact patch's mean on the sampled circumference (MODEL.md 11).

    The pressure weight q (uniform: 1; parabolic: 1 - (x/phi)^2 on |x| <= phi [rad])
    integrated exactly over each sample cell [(j - 1/2)*h, (j + 1/2)*h], h = 2*pi/N,
    normalised to sum 1: the exact weighted mean of the cell-average signal.  Its
    discrete Fourier transform at harmonic k is F(j*k)*sinc(k*h/2) (uniform), i.e.
    F(j*k) to O((k*h)^2).

    Parameters
    ----------
    N : int
        Samples per revolution.
    phi : float
        Patch half-angle a/r [rad], > 0.
    pressure : {"uniform", "parabolic"}
        Pressure distribution over the patch.

    Returns
    -------
    np.ndarray (N,)
        Circular kernel: entry j mod N weighs the sample j cells away.
    """
    h = 2 * math.pi / N
    m = int(math.ceil(phi / h + 0.5))
    j = np.arange(-m, m + 1)
    a = np.clip((j - 0.5) * h, -phi, phi)
    b = np.clip((j + 0.5) * h, -phi, phi)
    if pressure == "uniform":
        w = b - a
    else:
        w = (b - a) - (b ** 3 - a ** 3) / (3 * phi ** 2)
    kernel = np.zeros(N)
    np.add.at(kernel, j % N, w / w.sum())
    return kernel


def _patch_mean(model, N: int, r: float):
    """The moving weighted mean over the patch as a function of one revolution's samples.

    Identity for a point contact (patch_length = 0: today's numbers exactly).
    """
    phi = float(patch_angle(model.patch_length, r))
    if phi == 0:
        return lambda x: x, phi
    cells = 2 * phi * N / (2 * math.pi)
    if cells < PATCH_MIN_SAMPLES:
        need = int(math.ceil(PATCH_MIN_SAMPLES * 2 * math.pi / (2 * phi)))
        raise ParameterError(
            f"patch_length = {float(model.patch_length):g} m spans only {cells:.2f} samples at "
            f"samples_per_rev = {N}; the simulator needs at least {PATCH_MIN_SAMPLES} across the "
            f"patch (samples_per_rev >= {need})")
    spectrum = scipy.fft.rfft(patch_weights(N, phi, model.patch_pressure))

    def mean(x):
        """The patch's weighted mean of one revolution's samples (circular).

        Parameters
        ----------
        x : np.ndarray
            Samples over one revolution [m].
        """
        return scipy.fft.irfft(scipy.fft.rfft(x) * spectrum, n=N)
    return mean, phi


def simulate(model, speed: float, duration: float = 100.0, nonlinear: bool = False,
             clip: bool = True, initiation: Initiation | None = None, samples_per_rev: int = 4096,
             seed_wear=None, kmax: int = 30, stop_on_contact_loss: bool = True) -> SimulationResult:
    """Simulate the wear feedback (MODEL.md sections 4-6, 10-12) at constant speed.

    The loop of any model (tyre, quarter car, :class:`~stability.vehicle.VehicleModel`):
    the mechanics give dFn from the contact height w (exact first-order hold of the
    modes; for a vehicle the partial fractions of K, with feedthrough K(inf)); the
    force is Fn = Fn0 + dFn (shipped models: dFn = cr*(w - zb), eq. 3.1).  Per
    revolution, at each position on the circumference:

    * Veen, linear (eq. 3.21 in the form of section 10): u += -kappa*dFn
      (= Cwear*(zb - w) for the shipped models), w = u(t - T) + i(t);
    * Veen, nonlinear (eq. 3.7): u += nu*max(0, |FyMF(Fn0)| - |FyMF(Fn)|)*Fn0^n;
    * Sueoka (section 12, eq. C.1) with U the material removed: each revolution
      removes U0*(Fn/Fn0)^n (nonlinear; U0 = kappa_s*Fn0/n, the uniform wear per
      revolution) or U0 + kappa_s*dFn (linear); the simulator stores the variation
      U - U0*revolutions and the contact sees w = -(U - uniform wear)(t - T) + i(t).

    Clipping (``clip``) keeps each pointwise increment of material non-negative
    (Veen: W >= 0, the thesis' saturation; Sueoka: U0 + kappa_s*dFn >= 0).
    A contact patch (``model.patch_length`` > 0, section 11) makes the mechanics see the
    pressure-weighted mean of w over +-phi (phi = patch_length/(2r)) and lays down the
    same weighted mean of the pointwise wear; both are circular convolutions over one
    revolution (a passage that straddles the start of a revolution takes its tail
    from the same revolution: an error of order growth-per-revolution x patch
    fraction, ~1e-4 relative on growth rates).

    Parameters
    ----------
    model : TyreModel, QuarterCarModel or VehicleModel (scalar parameters)
    speed : float
        Forward speed [km/h].
    duration : float
        Time [s]; a whole number of revolutions is simulated (at least one).
    nonlinear : bool
        The wear law itself (eq. 3.7 or C.1) instead of its linearisation.
    clip : bool
        One-sided wear (no negative increments of material), as the thesis' Simulink model.
    initiation : Initiation, optional
        Default: the tyre initiation 1 cm long and 1 mm high.
    samples_per_rev : int
        Samples per revolution N (the delay is exactly N samples).
    seed_wear : array (N,), optional
        Initial stored wear [m] (u for Veen, the material removed beyond the uniform
        wear for Sueoka), e.g. for eigen-growth checks with a zero initiation.
    kmax : int
        Harmonics recorded per revolution.
    stop_on_contact_loss : bool
        Raise :class:`ContactLossError` where Fn <= 0 (else stop and report it).

    Returns
    -------
    SimulationResult

    Raises
    ------
    ParameterError
        Bad run settings, or a patch spanning fewer than ``PATCH_MIN_SAMPLES`` samples.
    ContactLossError
        Where Fn <= 0 and ``stop_on_contact_loss``.
    ConvergenceError
        A vehicle whose K has repeated poles (no modal form).
    """
    if model.shape != ():
        raise ParameterError("simulate needs scalar parameters")
    check_run(speed, duration, samples_per_rev)
    N = int(samples_per_rev)
    # harmonics recorded: no more than a revolution of N samples holds (rfft: N//2 + 1)
    kmax = min(int(kmax), N // 2)
    init = Initiation() if initiation is None else initiation
    r = float(model.r)
    patch_mean, _ = _patch_mean(model, N, r)
    Om = float(model.Omega(speed))
    T = 2 * math.pi / Om
    revs = max(1, int(math.floor(duration / T + 1e-9)))
    h = T / N
    filt = ModalFilter.from_model(model, h)
    vehicle = model.kind == "vehicle"
    sueoka = model.wear_law == "sueoka"
    i_cells = init.cell_averages(N, r)
    zeros = np.zeros(N)
    C = float(model.cwear)
    kappa = float(model.kappa)
    cr = None if vehicle else float(model.cr)
    Fn0 = float(model.Fn0)
    n_exp = float(model.n)
    sign = -1.0 if sueoka else 1.0           # Sueoka: the contact sees minus the material removed
    U0 = kappa * Fn0 / n_exp if sueoka else 0.0     # section 12: kappa_s = n*U0/Fn0
    if nonlinear and not sueoka:
        a0, g0 = math.radians(float(model.alpha)), math.radians(float(model.gamma))
        load_curve = model.mf.load_curve(a0, g0)
        Fy_static = abs(float(load_curve(Fn0)))
        wear_scale = float(model.nu) * Fn0 ** n_exp

    def force(w, y):
        """dFn [N] from the height seen and the mechanics' outputs (eq. 3.1 / section 10).

        Parameters
        ----------
        w : np.ndarray
            Contact height seen over the revolution [m].
        y : np.ndarray
            Outputs of the mechanics (zb [m] first, or dFn [N] for a vehicle).
        """
        return y[0] if vehicle else cr * (w - y[0])

    def wear_increment(w, y, dFn):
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
        if sueoka:                          # variation of the material removed about U0
            if nonlinear:
                with np.errstate(divide="ignore"):
                    x = np.log1p(np.maximum(dFn / Fn0, -1.0))
                dW = U0 * np.expm1(n_exp * x)        # U0*((Fn/Fn0)^n - 1), C.1
            else:
                dW = kappa * dFn
            return np.maximum(dW, -U0, out=dW) if clip else dW
        if nonlinear:
            dW = np.abs(load_curve(Fn0 + dFn))
            np.subtract(Fy_static, dW, out=dW)
            dW *= wear_scale
        elif vehicle:
            dW = -kappa * dFn
        else:
            dW = C * (y[0] - w)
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
    w = patch_mean(sign * u + i_cells)
    for rev in range(revs):
        y, xi_last = filt.run(xi, w)
        dFn = force(w, y)
        Fn = Fn0 + dFn
        lost = bool(np.any(Fn <= 0))
        if lost:
            j = int(np.argmax(Fn <= 0))
            contact = {"time_s": (rev + j / N) * T, "angle_deg": 360.0 * j / N,
                       "force_N": float(Fn[j]), "revolution": rev}
            if stop_on_contact_loss:
                raise ContactLossError(
                    f"contact lost (Fn = {Fn[j]:.1f} N <= 0) at t = {contact['time_s']:.4f} s, "
                    f"{contact['angle_deg']:.1f} deg; the model does not hold past this point")
        u = u + patch_mean(wear_increment(w, y, dFn))
        i_next = i_cells if init.source == "tyre" else zeros
        w_next = patch_mean(sign * u + i_next)
        xi = filt.finish(xi_last, w[-1], w_next[0])     # first-order hold to the next sample
        hist_mean[rev], hist_max[rev] = u.mean(), u.max()
        harm[rev] = scipy.fft.rfft(u)[:kmax + 1] / N
        last = (w, y, Fn)
        done = rev + 1
        w = w_next
        if lost:                       # reported, not integrated through
            break
    w, y, Fn = last
    disp = {} if vehicle else {name: y[j] for j, name in enumerate(filt.names)}
    return SimulationResult(
        model=model, nonlinear=nonlinear, clip=clip, speed_kmh=float(speed), samples_per_rev=N,
        revolutions=done, duration_s=done * T, angle_deg=360.0 * np.arange(N) / N, wear_m=u,
        history_time_s=T * np.arange(1, done + 1), history_mean_wear_m=hist_mean[:done],
        history_max_wear_m=hist_max[:done], harmonics=harm[:done], force_N=Fn,
        displacements_m=disp, initiation=init, contact_loss=contact,
        requested_duration_s=float(duration), uniform_wear_m=U0 * done)
