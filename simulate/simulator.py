"""Time-domain simulation of the wear feedback: any linear vehicle, patch, wear law, tracks.

Models (:theory:`wear-laws, tyre-models, general-loop, patch, tracks`): the thesis tyre and quarter car, any
:class:`~stability.vehicle.VehicleModel` given by its contact stiffness K, or a
several-track model (m tracks, an m x m K: the two-rib tyre, the railway wheelset, a
user's MIMO K) with equal radii; Veen's local law (section 4), Sueoka's global law
(section 12) or both at once (``combined``), each linear or (one track) nonlinear; a
point contact or a finite patch (section 11) per track.  The mechanics are linear in
all; only the wear law (and contact loss, Fn <= 0) is nonlinear.  One track is the
m = 1 case of the same loop.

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
convention of :theory:`tyre-models`: u enters the contact force like a bump), or for
Sueoka's law the material removed minus the uniform wear (``uniform_wear_m``, reported
apart): the two laws' spots sit opposite (thesis Fig C.2).  The polar contour draws the
tread at r = R - wear on an imaginary radius R = 1.5 x max|wear| (thesis Fig 3.10) so the
spots show.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace as dc_replace
import math
import warnings

import numpy as np
import scipy.fft

from stability.docpages import theory_page
from stability.errors import ParameterError
from stability.models import rotation_speed
from stability.modes import mode_of, mode_text, spot_words
from stability.parameters import check_speed
from stability.patch import patch_angle
from stability.results import ResultMixin
from stability.wear import SUEOKA_LAWS

from .discretise import ModalFilter

__all__ = ["NO_PATTERN", "SAMPLES_RANGE", "PATCH_MIN_SAMPLES", "ContactLossError", "revolutions_for",
           "DURATION_MAX", "check_run", "simulation_work", "Initiation", "check_profile",
           "read_profile_csv", "SimulationResult", "patch_weights", "Tracks", "simulate"]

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
    model : TyreModel, QuarterCarModel, VehicleModel or a several-track model
        Gives Omega = V/(3.6 r) [rad/s] (:theory:`delay-equation`; track 1's radius).
    speed : float
        Forward speed [km/h].
    duration : float
        Time [s].

    Returns
    -------
    int
        ``max(1, floor(duration/T))`` with T = 2*pi/Omega [s].
    """
    r = float(np.ravel(model.radii)[0])                  # track 1's radius (the only one of one track)
    T = 2 * math.pi / float(rotation_speed(speed, r))
    return max(1, int(math.floor(duration / T + 1e-9)))


#: Longest simulated time [s]: about a century of driving, beyond any tyre's life.
DURATION_MAX = 3.2e9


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
    check_speed(speed, "speed")
    if isinstance(duration, bool) or not isinstance(duration, (int, float, np.number)) \
            or not (math.isfinite(duration) and 0 < duration <= DURATION_MAX):
        raise ParameterError(f"duration = {duration!r} s is outside the allowed range: "
                             f"0 < duration <= {DURATION_MAX:g} s (about a century)", name="duration")
    N = samples_per_rev
    if isinstance(N, bool) or not isinstance(N, (int, np.integer)) \
            or not SAMPLES_RANGE[0] <= N <= SAMPLES_RANGE[1]:
        raise ParameterError(f"samples_per_rev = {samples_per_rev!r} is outside the allowed range "
                             f"{SAMPLES_RANGE[0]}..{SAMPLES_RANGE[1]} (an integer)",
                             name="samples_per_rev")


def simulation_work(model, speed: float, duration: float, samples_per_rev: int = 4096,
                    kmax: int = 30):
    """The work of one :func:`simulate` run, for the budget (:mod:`stability.budget`).

    Parameters
    ----------
    model : TyreModel, QuarterCarModel, VehicleModel or a several-track model
        The model (its radius gives the revolutions, its tracks the samples).
    speed : float
        Forward speed [km/h] (checked).
    duration : float
        Time [s] (checked).
    samples_per_rev : int
        Samples per revolution [-] (checked).
    kmax : int
        Harmonics recorded per revolution [-].

    Returns
    -------
    stability.budget.Work
        Seconds, memory and the words naming ``duration``, ``speed`` and ``samples_per_rev``.
    """
    from stability.budget import simulation_work as work
    revs = revolutions_for(model, speed, duration)
    m = int(model.m)
    return work(revs, int(samples_per_rev), min(int(kmax), int(samples_per_rev) // 2), m,
                what=f"duration = {duration:g} s at speed = {speed:g} km/h with samples_per_rev = "
                     f"{samples_per_rev}: {revs:.3g} revolutions x {samples_per_rev} samples")


# ------------------------------------------------------------------ initiations
@dataclass(frozen=True)
class Initiation:
    """Contact-height disturbance [m] against angle on the tread.

    Parameters
    ----------
    source : {"tyre", "road"}
        "tyre": the profile repeats every revolution at the same place;
        "road": it acts once, during the first revolution.
    length : float, optional
        Length of the rectangular step along the circumference [m]; None (default): the
        model's ``initiation_length`` (1 cm).
    height : float, optional
        Height of the step [m]; None (default): the model's ``initiation_height``, the
        thesis' 1 mm for a tyre, micrometres for a steel wheel (scaled to the contacts'
        static deflection, :attr:`stability.tracks.TracksModel.initiation_height`).
    profile : (angle_deg, height_m) arrays, optional
        A measured height profile (e.g. a tread scan line) instead of the step;
        linear between points, periodic over 360 deg.
    track : int, optional
        Several tracks (:theory:`tracks`): the one track (1..m) the initiation acts
        on; None (default) puts it on every track at the same angle (a weld across
        the tread).
    """

    source: str = "tyre"
    length: float | None = None
    height: float | None = None
    profile: tuple | None = None
    track: int | None = None

    def for_model(self, model) -> Initiation:
        """This initiation with the model's default length and height where they are None.

        Parameters
        ----------
        model : model
            Any model (its ``initiation_length`` and ``initiation_height`` [m]).

        Returns
        -------
        Initiation
        """
        if self.length is not None and self.height is not None:
            return self
        return dc_replace(self, length=model.initiation_length if self.length is None else self.length,
                          height=model.initiation_height if self.height is None else self.height)

    def __post_init__(self):
        if self.source not in ("tyre", "road"):
            raise ParameterError(f"init_source = {self.source!r}: allowed 'tyre' or 'road'",
                                 name="init_source")
        if self.track is not None and (isinstance(self.track, bool)
                                       or not isinstance(self.track, (int, np.integer))
                                       or self.track < 1):
            raise ParameterError(f"init_track = {self.track!r} is outside the allowed range: "
                                 "an integer >= 1 (a track number)", name="init_track")
        if self.profile is None:
            if self.length is not None and not (math.isfinite(self.length) and self.length >= 0):
                raise ParameterError(f"init_length = {self.length} m is outside the allowed range >= 0",
                                     name="init_length")
            if self.height is not None and not math.isfinite(self.height):
                raise ParameterError(f"init_height = {self.height} m must be finite", name="init_height")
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
    from stability.inputs import read_input
    text = read_input(path, "profile").decode("utf-8-sig", errors="replace")   # never a FIFO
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
class SimulationResult(ResultMixin):
    """Outcome of :func:`simulate`.

    One track (tyre, quarter car, vehicle): the arrays below as listed.  m tracks
    (:theory:`tracks`): one more leading axis of length m on ``wear_m``,
    ``force_N``, ``history_*_wear_m`` (revolutions, m), ``harmonics``
    (revolutions, m, kmax + 1) and ``uniform_wear_m`` (m,); track 1 first.

    Attributes
    ----------
    angle_deg : (N,) positions on the circumference [deg]
    wear_m : (N,) stored wear after the last revolution [m]: Veen's u (eq. 3.21), or for
        Sueoka's law the material removed minus the uniform wear ``uniform_wear_m``, or
        for the combined law the height u - (U - uniform) the contact sees (Veen's sign)
    veen_wear_m, sueoka_wear_m : the combined law's two parts (Veen's u and Sueoka's
        material removed minus the uniform wear) [m]; None for one law
    uniform_wear_m : float, Sueoka: the uniform material removed, U0 per revolution [m]
    revolutions : int, duration_s : float (simulated) [s], speed_kmh : float
    history_time_s, history_mean_wear_m, history_max_wear_m : per revolution
    harmonics : (revolutions, kmax + 1) complex Fourier coefficients of u per revolution [m]
    force_N : (N,) normal force over the last revolution [N]
    displacements_m : dict name -> (N,) displacements over the last revolution [m]
    contact_loss : dict or None (time_s, angle_deg, force_N[, track]) where Fn <= 0 was met
    tracks : Tracks, the tracks' radii (as simulated), laws and coefficients
    track_wear_m, track_samples, revolution_s : unequal radii only: each track's stored wear on
        its own N_i samples (``wear_m`` resamples them onto N points), the N_i, and track 1's
        revolution [s]; the history and harmonics are then recorded every min N_i samples
        and ``force_N`` is the last stretch's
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
    tracks: object = None
    veen_wear_m: np.ndarray | None = None
    sueoka_wear_m: np.ndarray | None = None
    track_wear_m: tuple | None = None
    track_samples: np.ndarray | None = None
    revolution_s: float | None = None

    @property
    def m(self) -> int:
        """Number of wear tracks (1 for the one-track models)."""
        return 1 if self.tracks is None else int(self.tracks.m)

    @property
    def laws(self) -> tuple:
        """Wear law per track ("veen", "sueoka" or "combined")."""
        if self.tracks is None:
            return (getattr(self.model, "wear_law", "veen"),)
        return tuple(self.tracks.laws)

    @property
    def sueoka(self) -> bool:
        """Sueoka's law on every track: ``wear_m`` is the material removed beyond the uniform wear."""
        return all(law == "sueoka" for law in self.laws)

    @property
    def combined(self) -> bool:
        """Some track wears by the combined law (``veen_wear_m``, ``sueoka_wear_m`` hold its parts)."""
        return "combined" in self.laws

    @property
    def wear_quantity(self) -> str:
        """What ``wear_m`` is, in words (for plots and JSON)."""
        if self.sueoka:
            return f"material removed U minus the uniform wear (Sueoka, {theory_page('wear-laws')})"
        if self.combined:
            return ("height u - (U - uniform wear): Veen's stored wear minus Sueoka's material "
                    f"removed beyond the uniform wear (combined law, {theory_page('wear-laws')})")
        return f"stored wear u (Veen, {theory_page('wear-laws')}: u enters the force like a bump)"

    @property
    def mean_wear_m(self) -> float:
        """Mean stored wear over the circumference (and the tracks) after the last revolution [m]."""
        return float(np.mean(self.wear_m))

    @property
    def max_wear_m(self) -> float:
        """Largest stored wear after the last revolution [m] (over every track)."""
        return float(np.max(self.wear_m))

    def _last_amplitudes(self) -> np.ndarray:
        """|harmonic k| of the last revolution, k = 1..kmax, the largest over the tracks."""
        a = np.abs(self.harmonics[-1])
        return (a if a.ndim == 1 else a.max(axis=0))[1:]

    @property
    def has_pattern(self) -> bool:
        """False when the wear has no spots: zero, or only uniform (harmonics at rounding level)."""
        a = self._last_amplitudes()
        scale = float(np.max(np.abs(self.wear_m))) if self.wear_m.size else 0.0
        return a.size > 0 and scale > 0 and float(a.max()) > NO_PATTERN * scale

    @property
    def spots(self) -> int:
        """Dominant harmonic (k >= 1) of the last revolution's wear: the spot number.

        0 when the wear has no spot pattern (:attr:`has_pattern` False), e.g. no wear.
        Several tracks: the harmonic largest on any track.
        """
        if not self.has_pattern:
            return 0
        return int(np.argmax(self._last_amplitudes()) + 1)

    def spots_text(self) -> str:
        """The spot numbers in words, for tables and titles.

        The fastest-growing harmonic (:meth:`fastest`) first, the largest amplitude beside
        it where the two differ (the amplitude after a fixed initiation is mostly the
        forced response to it, not what grows).

        Returns
        -------
        str
            e.g. "fastest-growing 5 spots (+1.55e-06/rev, roots); largest amplitude 1 spot",
            "no wear" or "no spot pattern (uniform wear)".
        """
        if not self.has_pattern:
            return "no wear" if not np.any(self.wear_m) else "no spot pattern (uniform wear)"
        if self.m != 1:                # several tracks: the branches are harmonic_modes'
            return f"dominant harmonic {spot_words(self.spots)}, {self.tracks_text()}"
        amp = f"largest amplitude {spot_words(self.spots)}"
        k, g, source = self.fastest()
        if k == 0:
            return amp + "; no harmonic's growth measurable"
        grow = (f"fastest-growing {spot_words(k)} ({g:+.3g}/rev, {source})" if g > 0 else
                f"no spot number grows (slowest decay {spot_words(k)}, {g:+.3g}/rev, {source})")
        return grow if k == self.spots else f"{grow}; {amp}"

    def harmonic_amplitudes(self, k: int) -> np.ndarray:
        """Each track's k-th harmonic of the last revolution's stored heights, with the
        contact's sign (Sueoka's material removed counted negative).

        Parameters
        ----------
        k : int
            Spot number [-].

        Returns
        -------
        np.ndarray complex (m,)
            The amplitudes a_i [m].
        """
        return np.atleast_2d(self.harmonics[-1])[:, k] * (1.0 if self.tracks is None else self.tracks.sign)

    def tracks_text(self, k: int | None = None) -> str:
        """Harmonic k's pattern across the tracks in words (several tracks).

        The mode of the last revolution's k-th harmonic (:func:`stability.modes.mode_of`:
        each track's amplitude and phase against track 1's, as the map's band modes) and
        where track 2's crests lie against track 1's along the circumference.

        Parameters
        ----------
        k : int, optional
            Spot number [-] (default: the dominant harmonic, :attr:`spots`).

        Returns
        -------
        str
            e.g. "staggered: 0.58 at -173.7 deg; track 2's crests +43.4 deg (+227 mm) from
            track 1's".
        """
        k, _, _ = self.crests(k)
        a = self.harmonic_amplitudes(k)
        if not abs(a[0]) > 0:
            return "track 1 does not wear this harmonic"
        md = mode_of(a / a[0])
        off = -md["phase_deg"][1] / k                 # deg of the circumference
        r = float(np.ravel(self.tracks.radii)[0]) if self.tracks is not None else float("nan")
        mm = round(math.radians(off) * r * 1e3) + 0       # + 0: no "-0 mm"
        return (f"{mode_text(md)} deg; track 2's crests {round(off, 1) + 0:+.1f} deg ({mm:+d} mm) "
                "from track 1's")

    def fastest(self) -> tuple[int, float, str]:
        """The fastest-growing harmonic k >= 1, its growth per revolution, and where it is from.

        An exactly linear run (``clip=False``, linear law) measures it: the increments'
        rates are the roots' (:meth:`growth_estimate`).  A clipped or nonlinear run's
        rates mix the harmonics, so there the certified roots of the linearised loop at
        this speed decide (k = 1..kmax of the recorded harmonics, at most 30).

        Returns
        -------
        k : int
            Spot number [-] (0 if no harmonic's growth is measurable).
        growth : float
            Growth per revolution [-].
        source : str
            "measured" or "roots" (several tracks: 0, NaN and a pointer to
            :meth:`harmonic_modes`, which separates their branches).
        """
        if self.m != 1:
            return 0, math.nan, "several tracks: see harmonic_modes"
        if not self.clip and not self.nonlinear:
            try:
                est = self.growth_estimate()
            except ValueError:
                return 0, math.nan, "measured"
            k = est.fastest()
            return k, (float(est.growth[k]) if k else math.nan), "measured"
        from stability.roots import find_roots
        kmax = max(1, min(self.harmonics.shape[1] - 1, 30))
        g = np.asarray(find_roots(self.model, self.speed_kmh, kmax=kmax).growth_per_rev)[1:]
        k = int(np.argmax(g))
        return k + 1, float(g[k]), "roots"

    @property
    def fastest_growing(self) -> int:
        """The fastest-growing harmonic k >= 1 (0 if none): see :meth:`fastest`."""
        return self.fastest()[0] if self.has_pattern else 0

    def growth_estimate(self, last_fraction: float = 0.5):
        """Growth per revolution of every harmonic, how it was found and where it holds.

        From the increments u(n+1) - u(n), which obey the homogeneous recursion of the
        loop whatever fixed initiation acts (:mod:`simulate.growth`).

        Parameters
        ----------
        last_fraction : float
            Fraction of the revolutions used for the fit [-], in (0, 1].

        Returns
        -------
        simulate.growth.GrowthEstimate
        """
        from .growth import estimate_growth
        return estimate_growth(self.harmonics, self.clip, last_fraction)

    def _fit_range(self, last_fraction: float) -> int:
        n = self.harmonics.shape[0]
        start = int(n * (1 - last_fraction))
        if n - start < 3:
            raise ParameterError(f"last_fraction = {last_fraction!r}: too few revolutions to fit a "
                                 "growth rate (need >= 3; simulate longer)")
        return start

    def harmonic_growth(self, k=None, last_fraction: float = 0.5):
        """Growth per revolution of harmonic k after the transient of the initiation.

        One track: a least-squares line through ln|d_k(n)| of the increments
        d(n) = u(n+1) - u(n) over the last ``last_fraction`` of the revolutions; the growth
        is e^slope - 1 per revolution.  With a fixed initiation the increments of a linear
        run obey the homogeneous recursion, so this is e^(2*pi*Re s_k) - 1 of the roots
        (:theory:`delay-equation`); with clipping it is the clipped run's rate
        (:mod:`simulate.growth`, :meth:`growth_estimate` says how it was found).  Several
        tracks: a line through log|a_k(rev)|, one value per track (the fastest branch of
        harmonic k dominates each; :meth:`harmonic_modes` separates the branches).

        Parameters
        ----------
        k : int, optional
            Spot number [-], 0..kmax; default: all.
        last_fraction : float
            Fraction of the revolutions used for the fit [-], in (0, 1].

        Returns
        -------
        float or ndarray
            Growth per revolution [-] of harmonic ``k`` (or of every harmonic; with m
            tracks a leading axis of length m).

        Raises
        ------
        ParameterError
            Fewer than four revolutions, or ``last_fraction`` outside (0, 1].
        """
        if self.m == 1 and self.harmonics.ndim == 2:
            g = self.growth_estimate(last_fraction).growth
            return g if k is None else float(g[k])
        n = self.harmonics.shape[0]
        start = self._fit_range(last_fraction)
        a = np.abs(self.harmonics[start:])
        x = np.arange(start, n, dtype=float) * self._stretch()[0] / self.samples_per_rev
        with np.errstate(divide="ignore"):
            y = np.log(a)
        xm = x - x.mean()
        slope = np.tensordot(xm, y - y.mean(axis=0), axes=(0, 0)) / (xm @ xm)
        g = np.expm1(slope)
        if k is None:
            return g
        return float(g[k]) if g.ndim == 1 else g[..., k]

    def _stretch(self):
        """Samples between records (a revolution of track 1, or L = min N_i), and each track's N_i."""
        N = self.samples_per_rev
        if self.track_samples is None:
            return N, np.full(self.m, N)
        L = int(round(self.history_time_s[0] / self.revolution_s * N))
        return L, np.asarray(self.track_samples)

    def harmonic_modes(self, k: int, last_fraction: float = 0.5):
        """The m branches of harmonic k, fitted: growth, root and mode shape (:theory:`tracks`).

        With m tracks the k-th harmonics of the tracks' heights, a(rev) in C^m, obey one
        linear map per revolution, a(rev + 1) = M_k a(rev), whose eigenvalues are
        e^(2*pi*s_kj) (s_kj the m chain roots of strip k) and whose eigenvectors are the
        mode shapes v (M(s) v = e^(2*pi*s) v).  M_k is fitted by least squares over the
        last ``last_fraction`` of the revolutions; the heights are the stored wear with
        Sueoka tracks' material removed counted negative (the contact's sign).  One track:
        the growth ratio a(rev + 1)/a(rev) fitted the same way.  Unequal radii: the records
        come every L = min N_i samples; track i's harmonic k_i = round(k*N_i/N) is taken
        with the contact's rotation e^(2j*pi*k_i*n/N_i) removed, the map's eigenvalues are
        e^(2*pi*s*L/N), and each eigenvector entry is divided by the record's factor
        C_i(s) = mean of z^d over d = 1..N_i samples ago, z = e^(-2*pi*s/N + 2j*pi*k_i/N_i)
        (a mode's stored profile is not periodic on a track of another length).

        Parameters
        ----------
        k : int
            Spot number [-], 1..kmax.
        last_fraction : float
            Fraction of the revolutions used for the fit [-], in (0, 1].

        Returns
        -------
        growth : ndarray (m,)
            Growth per revolution |e^(2*pi*s)| - 1 [-] of each branch, fastest first.
        s : ndarray complex (m,)
            The fitted roots j*k + Log(eigenvalue)/(2*pi) [1/rad].
        shapes : ndarray complex (m, m)
            Column j: branch j's mode, track 1 normalised to 1 [-] (|v_i| amplitude ratio,
            arg v_i the circumferential shift of track i's polygon [rad of the k-th wave]).

        Raises
        ------
        ParameterError
            Fewer than three revolutions in the fit, or k outside 1..kmax (``name`` ``"k"``).
        """
        kmax = self.harmonics.shape[-1] - 1
        if not 1 <= int(k) <= kmax:
            raise ParameterError(f"k = {k} is outside the recorded harmonics 1..{kmax}", name="k")
        start = self._fit_range(last_fraction)
        k = int(k)
        N = self.samples_per_rev
        L, Ns = self._stretch()
        # track i's own wave number, its harmonic recorded, and the record's sample index
        ki = np.rint(k * Ns / N).astype(int)
        n1 = L * np.arange(start + 1, self.harmonics.shape[0] + 1)
        a = np.array([self.harmonics[start:, ..., kk].reshape(-1, self.m)[:, i]
                      for i, kk in enumerate(ki)])                              # (m, records)
        if self.tracks is not None:
            a = a * self.tracks.sign[:, None]
        # a_i = A v_i C_i e^(sigma t) e^(-j 2 pi k_i n1/N_i): take the contact's rotation out
        # (1 with equal radii, n1 a multiple of N)
        a = a * np.exp(2j * np.pi * ((ki[:, None] * n1[None, :]) % Ns[:, None]) / Ns[:, None])
        X0, X1 = a[:, :-1], a[:, 1:]
        scale = np.max(np.abs(X0), axis=1, keepdims=True)
        scale[scale == 0] = 1.0
        # M = X1 X0^+ (least squares, rows scaled for conditioning)
        Mt, *_ = np.linalg.lstsq((X0 / scale).T, (X1 / scale).T, rcond=None)
        Ms = Mt.T
        lam, V = np.linalg.eig(Ms)
        V = V * scale                                   # back to the tracks' heights
        order = np.argsort(-np.abs(lam))
        lam, V = lam[order], V[:, order]
        # lam = e^(2*pi*s*L/N): s from the branch of the logarithm nearest strip k
        lg = np.log(lam.astype(complex))
        turns = np.rint(k * L / N - lg.imag / (2 * math.pi))
        s = (lg + 2j * math.pi * turns) * N / (2 * math.pi * L)
        if np.any(Ns != N):
            # the record of a mode on track i is v_i*C_i(s): C_i = mean over its N_i samples of
            # z^d, d = 1..N_i samples ago, z = e^(-2*pi*s/N + 2j*pi*k_i/N_i)
            z = np.exp(-2 * math.pi * s[None, :] / N + 2j * math.pi * (ki / Ns)[:, None])
            C = z * (1 - z ** Ns[:, None]) / ((1 - z) * Ns[:, None])
            V = V / C
        with np.errstate(divide="ignore", invalid="ignore"):
            shapes = V / V[0]
        return np.expm1(2 * math.pi * s.real), s, shapes

    def crests(self, k: int | None = None):
        """Where harmonic k's crests sit on each track, and each track's phase against track 1.

        The stored heights' k-th harmonic a_i of the last revolution (the contact's sign:
        Sueoka's material removed counted negative) has its crests at
        theta = (2*pi*n - arg a_i)/k; track i's crests lie -arg(a_i/a_1)/k from track 1's,
        r*|that| along the circumference (:theory:`tracks`'s offset r*arg(v_i)/k).

        Parameters
        ----------
        k : int, optional
            Spot number [-] (default: the dominant harmonic, :attr:`spots`).

        Returns
        -------
        k : int
            The harmonic [-].
        crests_deg : list of ndarray
            Crest angles of each track's height [deg], in 0..360.
        phase_deg : ndarray (m,)
            Phase of each track's harmonic against track 1 [deg of the wave], in (-180, 180].
        """
        k = self.spots if k is None else int(k)
        a = self.harmonic_amplitudes(k)
        phase = np.angle(a)
        shift = np.degrees(np.angle(a / a[0])) if abs(a[0]) > 0 else np.zeros(a.size)
        crests = [np.sort(((2 * np.pi * np.arange(k) - ph) / k) % (2 * np.pi)) * 180 / np.pi
                  for ph in phase]
        return k, crests, shift

    def to_dict(self) -> dict:
        """The result as a JSON-ready dict (the ``wear-sim --json`` output).

        Returns
        -------
        dict
            Model kind, speed [km/h], durations [s], revolutions, settings, wear against
            angle [deg, m], mean and max wear [m], spot number, history [s, m] and contact
            loss; several tracks: per-track arrays (track 1 first), ``tracks`` (m, radii
            [m], kappa [m/N], laws) and ``dominant_phase_deg``, the phase of each track's
            dominant harmonic against track 1's [deg].
        """
        out = {"model": getattr(self.model, "kind", "multi-track"), "speed_kmh": self.speed_kmh,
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
               "wear_quantity": self.wear_quantity}
        if self.combined:
            out["veen_wear_m"] = np.asarray(self.veen_wear_m).tolist()
            out["sueoka_wear_m"] = np.asarray(self.sueoka_wear_m).tolist()
            if self.m == 1:
                out["kappa_veen"] = float(self.tracks.kappa_veen[0])
                out["kappa_s"] = float(self.tracks.kappa_s[0])
        if self.m == 1:
            out.update({"largest_amplitude_spots": self.spots,
                        "fastest_growing_spots": self.fastest_growing,
                        "harmonic_growth_per_rev": self._growth_json(),
                        "wear_law": getattr(self.model, "wear_law", "veen"),
                        "uniform_wear_m": self.uniform_wear_m,
                        "kappa": float(self.model.kappa), "cwear": float(self.model.cwear),
                        "patch_length_m": float(getattr(self.model, "patch_length", 0.0)),
                        "patch_pressure": getattr(self.model, "patch_pressure", "uniform")})
            return out
        t = self.tracks
        out.update({"name": getattr(self.model, "name", ""),
                    "tracks": {"m": self.m, "radii_m": t.radii.tolist(), "wear_laws": list(t.laws),
                               "kappa_veen": t.kappa_veen.tolist(), "kappa_s": t.kappa_s.tolist(),
                               "patch_length_m": t.patch_length.tolist(),
                               "patch_pressure": t.pressure},
                    "uniform_wear_m": np.asarray(self.uniform_wear_m).tolist(),
                    "force_N": self.force_N.tolist()})
        if self.track_samples is not None:
            out["tracks"]["samples_per_rev"] = [int(x) for x in self.track_samples]
            out["track_wear_m"] = [np.asarray(x).tolist() for x in self.track_wear_m]
        if self.has_pattern:
            k, _, shift = self.crests()
            out["dominant_phase_deg"] = shift.tolist()
        return out

    def table_csv(self) -> str:
        """The wear after the last revolution as CSV: angle [deg] and the wear of each track [m].

        One track: the two columns ``angle_deg,wear_m``, the form ``--init-profile`` reads
        (a simulated tread can start another run).  m tracks: ``wear_m_1`` ... ``wear_m_m``
        (track 1 first; with unequal radii each resampled onto the N angles, as in
        ``wear_m``).

        Returns
        -------
        str
            One header line, one row per position on the circumference.
        """
        w = np.atleast_2d(np.asarray(self.wear_m, dtype=float))
        head = "angle_deg,wear_m" if self.m == 1 else "angle_deg," + ",".join(
            f"wear_m_{i + 1}" for i in range(w.shape[0]))
        rows = [head] + [",".join([repr(float(a))] + [repr(float(x)) for x in w[:, j]])
                         for j, a in enumerate(self.angle_deg)]
        return "\n".join(rows) + "\n"

    def _growth_json(self):
        try:
            est = self.growth_estimate()
        except ValueError:
            return None
        return {"growth": [float(x) if m else None for x, m in zip(est.growth, est.measurable)],
                "method": est.method, "first_revolution": est.first + 1,
                "last_revolution": est.last + 2, "clip": est.clip}

    def __repr__(self) -> str:
        law = "Sueoka's" if self.sueoka else "Veen's"
        return (f"SimulationResult({self.model.kind} '{getattr(self.model, 'name', '')}', "
                f"{law} law, {self.speed_kmh:g} km/h, {self.revolutions} revolutions, "
                f"{'nonlinear' if self.nonlinear else 'linear'}, clip={self.clip}, "
                f"max wear {self.max_wear_m:.3g} m, {self.spots_text()})")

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
    """Weights of the contact patch's mean on the sampled circumference (:theory:`patch`).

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


def _patch_mean(patch_length, radius, pressure: str, N: int):
    """The moving weighted mean over each track's patch, on one revolution's samples.

    Parameters
    ----------
    patch_length : ndarray (m,)
        Patch length 2a per track [m] (0: point contact).
    radius : ndarray (m,)
        Radius per track [m].
    pressure : str
        "uniform" or "parabolic".
    N : int
        Samples per revolution.

    Returns
    -------
    callable
        x (m, N) -> its patch means (m, N), circular per row; rows of a point
        contact are returned untouched (today's numbers exactly), and with no patch
        at all the identity.
    """
    phi = np.atleast_1d(patch_angle(patch_length, radius)).astype(float)
    rows = np.flatnonzero(phi > 0)
    if rows.size == 0:
        return lambda x: x
    spectra = {}
    for i in rows:
        cells = 2 * phi[i] * N / (2 * math.pi)
        if cells < PATCH_MIN_SAMPLES:
            need = int(math.ceil(PATCH_MIN_SAMPLES * 2 * math.pi / (2 * phi[i])))
            which = f" of track {i + 1}" if phi.size > 1 else ""
            raise ParameterError(
                f"patch_length{which} = {float(np.ravel(patch_length)[i]):g} m spans only "
                f"{cells:.2f} samples at samples_per_rev = {N}; the simulator needs at least "
                f"{PATCH_MIN_SAMPLES} across the patch (samples_per_rev >= {need})")
        spectra[i] = scipy.fft.rfft(patch_weights(N, phi[i], pressure))

    def mean(x):
        """The patches' weighted means of one revolution's samples (circular, per track).

        Parameters
        ----------
        x : np.ndarray (m, N)
            Samples over one revolution [m], one row per track.
        """
        if every:
            return scipy.fft.irfft(scipy.fft.rfft(x, axis=1) * stacked, n=N, axis=1)
        out = x.copy()
        for i, spectrum in spectra.items():
            out[i] = scipy.fft.irfft(scipy.fft.rfft(x[i]) * spectrum, n=N)
        return out
    every = rows.size == phi.size
    stacked = np.array([spectra[i] for i in rows]) if every else None
    return mean


@dataclass(frozen=True)
class Tracks:
    """The wear tracks of a model as the simulator lays wear down on them (:theory:`wear-laws, tracks`).

    One track for the tyre, the quarter car and a vehicle; m for a several-track
    model.  Every array has one entry per track.

    Attributes
    ----------
    m : int
        Number of tracks.
    radii : ndarray
        Radius per track [m].
    Fn0 : ndarray
        Static normal force per track [N].
    laws : tuple of str
        Wear law per track: "veen", "sueoka" or "combined".
    kappa_veen, kappa_s : ndarray
        Veen's and Sueoka's linear coefficients [m/N] (their sum is the loop's kappa).
    U0 : ndarray
        Sueoka's uniform material removed per revolution [m] (0 without Sueoka's term).
    n : ndarray
        Load exponent of the nonlinear laws [-].
    patch_length : ndarray
        Patch length 2a [m].
    pressure : str
        Patch pressure ("uniform" or "parabolic").
    """

    m: int
    radii: np.ndarray
    Fn0: np.ndarray
    laws: tuple
    kappa_veen: np.ndarray
    kappa_s: np.ndarray
    U0: np.ndarray
    n: np.ndarray
    patch_length: np.ndarray
    pressure: str

    @classmethod
    def of(cls, model, nonlinear: bool = False) -> "Tracks":
        """The tracks of a model, through the model protocol (:theory:`tracks`).

        Parameters
        ----------
        model : model
            Scalar parameters.  Every model gives ``m``, ``radii``, ``Fn0``, ``kappa``,
            ``wear_laws``, ``uniform_wear_per_rev``, ``patch_length`` and ``patch_pressure``
            (one track: each a single entry), and where it can, its own split of kappa into the
            laws' parts ``kappa_split`` (the one-track models, :func:`stability.wear.law_kappas`);
            otherwise kappa_s = n*U0/Fn0 for a combined track (n = 1 where the model has none:
            Archard's law), kappa_s = kappa on a Sueoka track.
        nonlinear : bool
            The nonlinear laws (eq. 3.7 or C.1) are asked for: they are written for one
            track's Magic Formula and load (refused for several tracks).

        Returns
        -------
        Tracks

        Raises
        ------
        ParameterError
            ``nonlinear`` with several tracks, or a combined track of a model without its own
            ``kappa_split`` that gives no uniform wear.
        """
        m = int(model.m)
        if nonlinear and m != 1:
            raise ParameterError("nonlinear = True: the several-track simulator lays down the "
                                 f"linear wear laws only ({theory_page('tracks')}); drop --nonlinear")
        one = lambda a: np.broadcast_to(np.asarray(a, dtype=float), (m,)).copy()
        Fn0, kappa, U0 = one(model.Fn0), one(model.kappa), one(model.uniform_wear_per_rev)
        laws = tuple(model.wear_laws)
        sue = np.array([law == "sueoka" for law in laws])
        comb = np.array([law == "combined" for law in laws])
        n = one(getattr(model, "n", 1.0))
        split = getattr(model, "kappa_split", None)        # the model's own (kappa_veen, kappa_s)
        if split is not None:
            kv, ks = (one(x) for x in split)
        else:                                              # kappa_s = n*U0/Fn0 of a combined track
            if np.any(comb & (U0 <= 0)):
                i = int(np.argmax(comb & (U0 <= 0)))
                raise ParameterError(
                    f"wear_law of track {i + 1} = 'combined' but the model gives it no uniform wear "
                    "(uniform_wear_per_rev = 0): the simulator cannot split kappa into Veen's and "
                    "Sueoka's parts")
            ks = np.where(sue, kappa, np.where(comb, n * U0 / Fn0, 0.0))
            kv = np.where(sue, 0.0, kappa - ks)
        return cls(m=m, radii=one(model.radii), Fn0=Fn0, laws=laws, kappa_veen=kv,
                   kappa_s=ks, U0=np.where(sue | comb, U0, 0.0), n=n,
                   patch_length=one(model.patch_length), pressure=model.patch_pressure)

    @property
    def sign(self) -> np.ndarray:
        """-1 for a track whose stored wear is Sueoka's material removed, else +1 (m,)."""
        return np.array([-1.0 if law == "sueoka" else 1.0 for law in self.laws])

    @property
    def has_veen(self) -> bool:
        """Some track has Veen's local term."""
        return any(law in ("veen", "combined") for law in self.laws)

    @property
    def has_sueoka(self) -> bool:
        """Some track has Sueoka's global term."""
        return any(law in SUEOKA_LAWS for law in self.laws)


def simulate(model, speed: float, duration: float = 100.0, nonlinear: bool = False,
             clip: bool = True, initiation: Initiation | None = None, samples_per_rev: int = 4096,
             seed_wear=None, kmax: int = 30, stop_on_contact_loss: bool = True,
             settled: bool = False, force: bool = False) -> SimulationResult:
    """Simulate the wear feedback (:theory:`wear-laws, tyre-models, general-loop, patch, tracks`) at constant
    speed.

    The loop of any model (tyre, quarter car, :class:`~stability.vehicle.VehicleModel`,
    or a several-track model with m tracks): the mechanics give the contact forces
    from the contact heights w (exact first-order hold of the modes; for a vehicle the
    partial fractions of K, with feedthrough K(inf); for m tracks the modes of the MIMO
    state space, all tracks' heights as its inputs); the force is Fn = Fn0 + dFn
    (shipped models: dFn = cr*(w - zb), eq. 3.1).  Per revolution, at each position on
    each track's circumference:

    * Veen, linear (eq. 3.21 in the form of section 10): u += -kappa*dFn
      (= Cwear*(zb - w) for the shipped models), w = u(t - T) + i(t);
    * Veen, nonlinear (eq. 3.7): u += nu*max(0, |FyMF(Fn0)| - |FyMF(Fn)|)*Fn0^n;
    * Sueoka (section 12, eq. C.1) with U the material removed: each revolution
      removes U0*(Fn/Fn0)^n (nonlinear; U0 = kappa_s*Fn0/n, the uniform wear per
      revolution) or U0 + kappa_s*dFn (linear); the simulator stores the variation
      U - U0*revolutions and the contact sees w = -(U - uniform wear)(t - T) + i(t);
    * combined (section 12): both terms, each as above (Veen's u with kappa_veen,
      Sueoka's material removed with kappa_s), the contact seeing
      w = u - (U - uniform wear) + i.

    Clipping (``clip``) keeps each pointwise increment of material non-negative
    (Veen: W >= 0, the thesis' saturation; Sueoka: U0 + kappa_s*dFn >= 0), each law's
    term on its own.  A contact patch (``patch_length`` > 0, section 11) makes the
    mechanics see the pressure-weighted mean of w over +-phi (phi = patch_length/(2r))
    and lays down the same weighted mean of the pointwise wear; both are circular
    convolutions over one revolution (a passage that straddles the start of a
    revolution takes its tail from the same revolution: an error of order
    growth-per-revolution x patch fraction, ~1e-4 relative on growth rates).

    Several tracks (:theory:`tracks`): with equal radii all tracks turn together, each
    circumference sampled at the same N points, so the delay is N samples on every
    track; track i's wear uses its own kappa_i, law and patch.  Unequal radii: one
    common time step T_1/N, track i's circumference on N_i = round(N*r_i/r_1) samples
    (its radius simulated as r_1*N_i/N, within r_1/(2N)), so its delay is exactly its
    own revolution; the mechanics advance in stretches of min N_i samples
    (:func:`_simulate_unequal`).  The several-track models are linear in the simulator
    (``nonlinear`` is refused).

    Parameters
    ----------
    model : TyreModel, QuarterCarModel, VehicleModel or a several-track model
        Scalar parameters.
    speed : float
        Forward speed [km/h].
    duration : float
        Time [s]; a whole number of revolutions is simulated (at least one).
    nonlinear : bool
        The wear law itself (eq. 3.7 or C.1) instead of its linearisation (one track).
    clip : bool
        One-sided wear (no negative increments of material), as the thesis' Simulink model.
    initiation : Initiation, optional
        Default: a tyre initiation of the model's scale (``initiation_length`` x
        ``initiation_height``: 1 cm x 1 mm for a tyre, micrometres high for a steel wheel),
        on every track; a length or height left None is the model's.
    samples_per_rev : int
        Samples per revolution N (the delay is exactly N samples).
    seed_wear : array (N,) or (m, N), optional
        Initial stored wear [m] per track (u for Veen, the material removed beyond the
        uniform wear for Sueoka, the height u - (U - uniform) for the combined law),
        e.g. for eigen-growth checks with a zero initiation; unequal radii: one array
        of N_i samples per track.
    kmax : int
        Harmonics recorded per revolution.
    stop_on_contact_loss : bool
        Raise :class:`ContactLossError` where Fn <= 0 (else stop and report it).
    settled : bool
        Start the mechanics in the periodic steady state of the first revolution's contact
        heights (as if the wheel had rolled on them for long without wearing) instead of
        at rest: no start-up transient, so harmonics absent from the initial heights are
        not excited (eigen-growth checks of one harmonic among faster ones).
    force : bool
        Go on even when the work is estimated above the budget (:mod:`stability.budget`).

    Returns
    -------
    SimulationResult

    Raises
    ------
    ParameterError
        Bad run settings (named: ``speed``, ``duration``, ``samples_per_rev``, ``kmax``), a patch
        spanning fewer than ``PATCH_MIN_SAMPLES`` samples, an initiation on a track the
        model does not have, or (several tracks) ``nonlinear``.
    WorkBudgetError
        The run is estimated above the budget and not ``force``.
    ContactLossError
        Where Fn <= 0 and ``stop_on_contact_loss``.
    ConvergenceError
        A vehicle whose K has repeated poles, or a defective several-track state matrix.
    """
    if model.shape != ():
        raise ParameterError("simulate needs scalar parameters")
    check_run(speed, duration, samples_per_rev)
    if isinstance(kmax, bool) or not isinstance(kmax, (int, np.integer)) or kmax < 1:
        raise ParameterError(f"kmax = {kmax!r} is outside the allowed range: an integer >= 1 "
                             "(harmonics recorded)", name="kmax")
    from stability.budget import check_work
    check_work(simulation_work(model, speed, duration, samples_per_rev, kmax), force)
    tracks = Tracks.of(model, nonlinear)
    m = tracks.m
    N = int(samples_per_rev)
    # harmonics recorded: no more than a revolution of N samples holds (rfft: N//2 + 1)
    kmax = min(int(kmax), N // 2)
    init = (Initiation() if initiation is None else initiation).for_model(model)
    if init.track is not None and init.track > m:
        raise ParameterError(f"init_track = {init.track} is outside the allowed range 1..{m} "
                             f"(the model has {m} track{'s' if m > 1 else ''})", name="init_track")
    r = float(tracks.radii[0])
    # unequal radii: track i's revolution is its own N_i = round(N*r_i/r_1) samples of the
    # common step, i.e. its radius is simulated as r_1*N_i/N (within r_1/(2N))
    Ns = np.rint(N * tracks.radii / r).astype(int)
    unequal = bool(np.any(Ns != N))
    patch_mean = (None if unequal else
                  _patch_mean(tracks.patch_length, tracks.radii, tracks.pressure, N))
    Om = float(rotation_speed(speed, r))
    T = 2 * math.pi / Om
    revs = revolutions_for(model, speed, duration)
    if duration < T * (1 - 1e-9):           # the simulator steps whole revolutions: say so
        warnings.warn(f"duration = {duration:g} s is shorter than one revolution (T = {T:.4g} s at "
                      f"{speed:g} km/h): one revolution was simulated", stacklevel=2)
    h = T / N
    filt = ModalFilter.from_model(model, h)
    on = np.ones((m, 1)) if init.track is None else (np.arange(m) == init.track - 1)[:, None] * 1.0
    i_cells = on * init.cell_averages(N, r)[None, :]
    zeros = np.zeros((m, N))
    Fn0 = tracks.Fn0[:, None]
    kv, ks, U0 = tracks.kappa_veen[:, None], tracks.kappa_s[:, None], tracks.U0[:, None]
    n_exp = tracks.n[:, None]
    veen, sueoka = tracks.has_veen, tracks.has_sueoka
    sue_only = np.array([law == "sueoka" for law in tracks.laws])[:, None]
    if nonlinear and veen:
        a0, g0 = math.radians(float(model.alpha)), math.radians(float(model.gamma))
        load_curve = model.mf.load_curve(a0, g0)
        Fy_static = abs(float(load_curve(float(model.Fn0))))
        wear_scale = float(model.nu) * float(model.Fn0) ** float(model.n)

    def force(w, y):
        """dFn [N] per track from the heights seen and the mechanics' outputs (eq. 3.1, sections 10, 14).

        Parameters
        ----------
        w : np.ndarray (m, N)
            Contact heights seen over the revolution [m].
        y : np.ndarray
            Outputs of the mechanics: the m contact forces [N] first (then displacements).
        """
        return y[:m]

    def veen_increment(f):
        """Veen's wear per revolution at each position (eq. 3.7 or its linearisation 3.21).

        Parameters
        ----------
        f : ndarray (m, N)
            Contact-force variation dFn [N].

        Returns
        -------
        ndarray (m, N)
            Wear increment u [m], clipped at 0 when ``clip``.
        """
        if nonlinear:
            dW = np.abs(load_curve(Fn0 + f))
            np.subtract(Fy_static, dW, out=dW)
            dW *= wear_scale
        else:
            dW = -kv * f
        return np.maximum(dW, 0.0, out=dW) if clip else dW

    def sueoka_increment(f):
        """Sueoka's material removed per revolution beyond U0 (eq. C.1 or its linear form).

        Parameters
        ----------
        f : ndarray (m, N)
            Contact-force variation dFn [N].

        Returns
        -------
        ndarray (m, N)
            Variation of the material removed about U0 [m], >= -U0 when ``clip``.
        """
        if nonlinear:
            with np.errstate(divide="ignore"):
                x = np.log1p(np.maximum(f / Fn0, -1.0))
            dW = U0 * np.expm1(n_exp * x)        # U0*((Fn/Fn0)^n - 1), C.1
        else:
            dW = ks * f
        return np.maximum(dW, -U0, out=dW) if clip else dW

    if unequal:
        return _simulate_unequal(locals())

    # stored per track: Veen's u (hv) and Sueoka's material removed beyond U0 (hs);
    # the contact sees the height hv - hs; wear_m is hs on Sueoka tracks, else hv - hs
    hv, hs = np.zeros((m, N)), np.zeros((m, N))
    if seed_wear is not None:
        seed = np.array(seed_wear, dtype=float)
        if seed.shape != ((N,) if m == 1 else (m, N)) and seed.shape != (m, N):
            want = f"{N}" if m == 1 else f"({m}, {N})"
            raise ParameterError(f"seed_wear must have shape {want} (tracks x samples_per_rev) [m]")
        seed = seed.reshape(m, N)
        hv = np.where(sue_only, 0.0, seed)
        hs = np.where(sue_only, seed, 0.0)

    all_sueoka = bool(np.all(sue_only))

    def stored():
        """The stored wear per track in the result's convention (see ``wear_m``)."""
        if not sueoka:
            return hv
        return hs if all_sueoka else np.where(sue_only, hs, hv - hs)

    def height():
        """The height the contacts see before the initiation: u - (U - uniform) per track."""
        if not sueoka:
            return hv
        return -hs if not veen else hv - hs

    xi = np.zeros(filt.lam.size, dtype=complex)
    w = patch_mean(height() + i_cells)
    if settled:
        # one revolution from rest ends in E^N*xi0 + z; the periodic state is z/(1 - E^N)
        # (an undamped mode exactly on a harmonic, E^N = 1, has none: it starts at rest)
        _, xi_end = filt.run(xi, w)
        z = filt.finish(xi_end, w[:, -1], w[:, 0])
        gap = 1.0 - filt.E ** N
        ok = np.abs(gap) > 1e-12
        xi = np.where(ok, z / np.where(ok, gap, 1.0), 0.0)
    hist_mean = np.empty((revs, m))
    hist_max = np.empty((revs, m))
    harm = np.empty((revs, m, kmax + 1), dtype=complex)
    contact = None
    done = 0
    xi_start = xi
    for rev in range(revs):
        y, xi_last = filt.run(xi, w, outputs=m)        # the forces; displacements at the end
        dFn = force(w, y)
        Fn = Fn0 + dFn
        lost = bool(np.any(Fn <= 0))
        if lost:
            j = int(np.argmax(np.any(Fn <= 0, axis=0)))
            i_tr = int(np.argmax(Fn[:, j] <= 0))
            contact = {"time_s": (rev + j / N) * T, "angle_deg": 360.0 * j / N,
                       "force_N": float(Fn[i_tr, j]), "revolution": rev}
            if m > 1:
                contact["track"] = i_tr + 1
            if stop_on_contact_loss:
                where = f" on track {i_tr + 1}" if m > 1 else ""
                raise ContactLossError(
                    f"contact lost (Fn = {Fn[i_tr, j]:.1f} N <= 0){where} at t = "
                    f"{contact['time_s']:.4f} s, {contact['angle_deg']:.1f} deg; the model does "
                    "not hold past this point")
        if veen:
            hv = hv + patch_mean(veen_increment(dFn))
        if sueoka:
            hs = hs + patch_mean(sueoka_increment(dFn))
        i_next = i_cells if init.source == "tyre" else zeros
        w_next = patch_mean(height() + i_next)
        xi = filt.finish(xi_last, w[:, -1], w_next[:, 0])     # first-order hold to the next sample
        q = stored()
        hist_mean[rev], hist_max[rev] = q.mean(axis=1), q.max(axis=1)
        harm[rev] = scipy.fft.rfft(q, axis=1)[:, :kmax + 1] / N
        last = (w, y, Fn, xi_start)
        done = rev + 1
        w = w_next
        xi_start = xi
        if lost:                       # reported, not integrated through
            break
    w, y, Fn, xi_start = last
    q = stored()
    y_all = filt.run(xi_start, w)[0] if len(filt.names) > m else y    # the last revolution again
    disp = {name: y_all[j] for j, name in enumerate(filt.names) if j >= m}    # beyond the forces
    # the track axis squeezed for one track (python-control's SISO convention, as RootSet)
    one = (lambda a, axis=0: np.take(a, 0, axis=axis)) if m == 1 else (lambda a, axis=0: a)
    parts = {}
    if "combined" in tracks.laws:
        parts = {"veen_wear_m": one(hv), "sueoka_wear_m": one(hs)}
    uniform = tracks.U0 * done
    return SimulationResult(
        model=model, nonlinear=nonlinear, clip=clip, speed_kmh=float(speed), samples_per_rev=N,
        revolutions=done, duration_s=done * T, angle_deg=360.0 * np.arange(N) / N,
        wear_m=one(q),
        history_time_s=T * np.arange(1, done + 1),
        history_mean_wear_m=one(hist_mean[:done], 1),
        history_max_wear_m=one(hist_max[:done], 1),
        harmonics=one(harm[:done], 1),
        force_N=one(Fn),
        displacements_m=disp, initiation=init, contact_loss=contact,
        requested_duration_s=float(duration),
        uniform_wear_m=one(uniform),
        tracks=tracks, **parts)


def _simulate_unequal(v) -> SimulationResult:
    """The loop of :func:`simulate` for tracks of unequal radii (:theory:`tracks`).

    One common time step h = T_1/N; track i's circumference holds N_i = round(N*r_i/r_1)
    samples, so its delay is exactly its own revolution of N_i steps (its radius is
    simulated as r_1*N_i/N; ``tracks.radii`` of the result holds these).  The mechanics
    advance in stretches of L = min N_i samples: over a stretch every track reads heights
    laid down at least one of its revolutions before, so the whole stretch's inputs are
    known in advance (as a revolution's are with equal radii).  Each stretch reads track
    i at its positions (n mod N_i) and lays the wear down there (a patch: the circular
    mean of that stretch's wear on the track's own circumference).  ``wear_m`` holds each
    track's wear resampled (periodic linear interpolation) onto N points of its own
    circumference, the native samples are ``track_wear_m``; the harmonics and history are
    recorded after every stretch, at times ``history_time_s``.

    Parameters
    ----------
    v : dict
        :func:`simulate`'s local variables (settings, closures, the filter).

    Returns
    -------
    SimulationResult
    """
    m, N, Ns, h, T, tracks, init = v["m"], v["N"], v["Ns"], v["h"], v["T"], v["tracks"], v["init"]
    filt, force, kmax = v["filt"], v["force"], v["kmax"]
    veen, sueoka, sue_only = v["veen"], v["sueoka"], v["sue_only"][:, 0]
    Fn0 = v["Fn0"]
    L = int(Ns.min())
    total = max(1, (v["revs"] * N) // L) * L             # whole stretches, about revs of track 1
    radii = tracks.radii[0] * Ns / N
    means = [_patch_mean(tracks.patch_length[i:i + 1], radii[i:i + 1], tracks.pressure, int(Ns[i]))
             for i in range(m)]
    on = [init.track is None or init.track == i + 1 for i in range(m)]
    cells = [init.cell_averages(int(Ns[i]), float(radii[i])) * (1.0 if on[i] else 0.0) for i in range(m)]
    hv = [np.zeros(n) for n in Ns]
    hs = [np.zeros(n) for n in Ns]
    if v["seed_wear"] is not None:
        seed = [np.asarray(x, dtype=float) for x in v["seed_wear"]]
        if len(seed) != m or any(x.shape != (n,) for x, n in zip(seed, Ns)):
            raise ParameterError("seed_wear with unequal radii: one array per track, of "
                             + ", ".join(str(n) for n in Ns) + " samples")
        for i in range(m):
            (hs if sue_only[i] else hv)[i][:] = seed[i]

    def height(i):
        """Track i's height before the initiation, u - (U - uniform) [m].

        Parameters
        ----------
        i : int
            Track index (0-based).
        """
        return hv[i] - hs[i] if (veen and sueoka) else (-hs[i] if sueoka else hv[i])

    def stored(i):
        """Track i's stored wear in the result's convention [m].

        Parameters
        ----------
        i : int
            Track index (0-based).
        """
        return hs[i] if sue_only[i] else (hv[i] - hs[i] if sueoka else hv[i])

    def seen(i, n):
        """Heights the contact of track i sees at global samples n (patch mean, initiation).

        Parameters
        ----------
        i : int
            Track index (0-based).
        n : ndarray of int
            Global sample indices (time / h).
        """
        pos = n % Ns[i]
        w = means[i](height(i)[None])[0][pos]
        if init.source == "tyre":
            return w + means[i](cells[i][None])[0][pos]
        return w + np.where(n < Ns[i], means[i](cells[i][None])[0][pos], 0.0)

    def lay(buf, i, pos, dW):
        """Lay the stretch's wear dW down on track i at positions pos (patch: circular mean).

        Parameters
        ----------
        buf : list of ndarray
            The tracks' stored wear (Veen's or Sueoka's part) [m], updated in place.
        i : int
            Track index (0-based).
        pos : ndarray of int
            Positions on track i's circumference written in the stretch.
        dW : ndarray
            Wear per position [m].
        """
        add = np.zeros(Ns[i])
        add[pos] = dW
        buf[i] += means[i](add[None])[0]

    xi = np.zeros(filt.lam.size, dtype=complex)
    n_st = total // L
    hist_mean, hist_max = np.empty((n_st, m)), np.empty((n_st, m))
    harm = np.empty((n_st, m, kmax + 1), dtype=complex)
    contact, done, last = None, 0, None
    n = np.arange(L)
    w = np.array([seen(i, n) for i in range(m)])
    for st in range(n_st):
        n0 = st * L
        y, xi_last = filt.run(xi, w)
        dFn = force(w, y)
        Fn = Fn0 + dFn
        if np.any(Fn <= 0):
            j = int(np.argmax(np.any(Fn <= 0, axis=0)))
            i_tr = int(np.argmax(Fn[:, j] <= 0))
            contact = {"time_s": (n0 + j) * h, "angle_deg": 360.0 * ((n0 + j) % Ns[i_tr]) / Ns[i_tr],
                       "force_N": float(Fn[i_tr, j]), "revolution": int((n0 + j) // N),
                       "track": i_tr + 1}
            if v["stop_on_contact_loss"]:
                raise ContactLossError(
                    f"contact lost (Fn = {Fn[i_tr, j]:.1f} N <= 0) on track {i_tr + 1} at t = "
                    f"{contact['time_s']:.4f} s; the model does not hold past this point")
        dWv = v["veen_increment"](dFn) if veen else None
        dWs = v["sueoka_increment"](dFn) if sueoka else None
        for i in range(m):
            pos = (n0 + n) % Ns[i]
            if veen:
                lay(hv, i, pos, dWv[i])
            if sueoka:
                lay(hs, i, pos, dWs[i])
        w_next = np.array([seen(i, n0 + L + n) for i in range(m)])
        xi = filt.finish(xi_last, w[:, -1], w_next[:, 0])
        for i in range(m):
            q = stored(i)
            hist_mean[st, i], hist_max[st, i] = q.mean(), q.max()
            harm[st, i] = scipy.fft.rfft(q)[:kmax + 1] / Ns[i]
        last, done, w = Fn, st + 1, w_next
        if contact is not None:
            break
    native = tuple(stored(i).copy() for i in range(m))
    grid = np.arange(N) / N
    resampled = np.array([np.interp(grid * Ns[i], np.arange(Ns[i] + 1), np.append(q, q[0]))
                          for i, q in enumerate(native)])
    parts = {}
    if "combined" in tracks.laws:
        parts = {"veen_wear_m": [x.copy() for x in hv], "sueoka_wear_m": [x.copy() for x in hs]}
    sim_tracks = dc_replace(tracks, radii=radii)
    t_done = done * L * h
    return SimulationResult(
        model=v["model"], nonlinear=False, clip=v["clip"], speed_kmh=float(v["speed"]),
        samples_per_rev=N, revolutions=int(done * L // N), duration_s=t_done,
        angle_deg=360.0 * grid, wear_m=resampled,
        history_time_s=L * h * np.arange(1, done + 1), history_mean_wear_m=hist_mean[:done],
        history_max_wear_m=hist_max[:done], harmonics=harm[:done], force_N=last,
        displacements_m={}, initiation=init, contact_loss=contact,
        requested_duration_s=float(v["duration"]), uniform_wear_m=tracks.U0 * t_done / (Ns * h),
        tracks=sim_tracks, track_wear_m=native, track_samples=Ns.copy(), revolution_s=T, **parts)
