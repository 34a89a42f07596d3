"""Work budgets: what a computation may cost before it starts, stated once.

Every compute function of the package (:func:`~stability.sweep.stability_map`,
:func:`~stability.chart.stability_chart`, :func:`~stability.locus.encirclement_locus`,
:func:`~simulate.simulator.simulate`, :func:`~simulate.study.parameter_study`,
:func:`~reports.pdf.build_report`, :func:`~stability.delay.delay_roots`,
:func:`~stability.population.design_sweep` and the several-track maps, charts, loci and
reports) estimates its work here before any work starts and refuses, with
:class:`~stability.errors.WorkBudgetError`, a request estimated above
:data:`WORK_BUDGET_S` seconds or :data:`MEMORY_BUDGET_BYTES` bytes.  ``force=True``
(the commands' ``--force``) goes on anyway, except where the memory cannot exist
(more than the machine has: WorkBudgetError; more than the process's ulimit leaves:
MemoryError).

The per-unit costs below were measured on the project's 2-core machine shared with
other jobs (each constant says how); they are estimates, meant to tell seconds from
hours, not to predict a run time.  A function that calls another compute function
checks the whole work once and calls it with ``force=True``.
"""
from __future__ import annotations

from dataclasses import dataclass
import math

import numpy as np

from .errors import WorkBudgetError

__all__ = ["WORK_BUDGET_S", "MEMORY_BUDGET_BYTES", "Work", "check_work", "sweep_speeds",
           "map_work", "chart_work", "locus_work", "simulation_work",
           "design_work", "track_map_work", "track_chart_work", "track_locus_work", "track_root_cost",
           "DELAY_POINTS_PER_ROOT", "DELAY_FIXED_POINTS", "DELAY_BYTES_PER_POINT"]

#: Work a computation may start without ``force`` [s].
WORK_BUDGET_S = 60.0
#: Memory a computation may allocate for its result arrays without ``force`` [bytes].
MEMORY_BUDGET_BYTES = 2e9

#: One wear-chain root at one speed inside find_roots, counts and certification included
#: [s]: measured 1.4e-5 (kmax 15) to 1.9e-5 (kmax 50); x1.6 for a busy machine.
COST_PER_SPEED_ROOT_S = 3e-5
#: Extra chain roots per spot number of the band-edge search of a map [-].
BAND_SEARCH_ROOTS_PER_K = 300
#: Result arrays of a map per speed and root [bytes].
BYTES_PER_SPEED_ROOT = 80.0
#: Bands of undamped mechanics (kb = 0, an undamped vehicle mode) come from certified roots
#: by bisection at trial speeds [s per band]: measured 0.75-0.9 s per band (the kb = 0 tyre,
#: 23 bands, 17-20 s whatever dv); assumed :data:`UNDAMPED_BANDS_PER_K` bands per spot number.
COST_PER_UNDAMPED_BAND_S = 1.0
UNDAMPED_BANDS_PER_K = 2
#: Continuation of one spot number's boundary curves in a chart [s] (measured about 0.45 s
#: per k for the thesis tyre's kb chart).
COST_PER_TRACED_K_S = 0.8
#: One point of the chart's seeding grid of Re s_k, per spot number [s] (a tenth of a root).
COST_PER_GRID_ROOT_S = COST_PER_SPEED_ROOT_S / 10
#: One chain root of one track at one speed in a several-track map [s], bands included:
#: measured 1e-4 (equal radii, the wheelset, 301 speeds x 41 x 2) on the 2-core machine.
#: Unequal radii (every root and strip certified, bisected edges), counted on det Z directly
#: (:mod:`stability.unequal_eval`): benchmarks/bench_unequal.py, the wheelset map with
#: dr = 1 mm, 301 speeds x 41 x 2 roots, took 1.24 s with point contacts and 1.56 s with
#: 12 mm patches (library, best of 3, load 2.0 on the 2 cores: 5.0e-5 and 6.3e-5 s per root;
#: 2.9 s and 3.6 s at load 3); priced here at twice that, for a loaded machine.
#: (The loop form alone took 1.5e-3 and 0.12 s per root.)
COST_PER_TRACK_ROOT_S = {"equal": 1e-4, "unequal": 1e-4, "unequal-patch": 1.2e-4}
#: The cost of one track root grows with the number of tracks m as (m/2)**TRACK_COST_EXPONENT
#: (the measured costs above are two tracks'): measured per root on equal radii, under load,
#: a K with distinct poles 6.8e-4 s (m = 2), 1.9e-3 (4), 0.42 (8: the general engine's mpmath
#: certification), a static K with clustered roots 2.5e-3 (2), 1.1e-2 (3), 8.7e-2 (4), 0.21 (5),
#: 0.61 (6): between (m/2)**5 and (m/2)**8; 6 puts m = 8 at the measured 0.4 s.
TRACK_COST_EXPONENT = 6.0
#: One sample of one revolution of the simulator [s]: measured 3e-8 (tyre) and 0.7e-7 to
#: 0.9e-7 (quarter car); plus the per-revolution harmonics.
COST_PER_SAMPLE_S = 1.5e-7
COST_PER_REVOLUTION_S = 2e-5
#: The locus: contour points of the adaptive count per unit of Im s, plus the 8001-point
#: thesis view, each about :data:`COST_PER_LOCUS_POINT_S`; the roots inside the contour
#: cost :data:`LOCUS_ROOTS_PER_SPOT` chain roots per unit of Im s.
LOCUS_POINTS_PER_SPOT = 400
LOCUS_VIEW_POINTS = 8001
COST_PER_LOCUS_POINT_S = 2e-5
LOCUS_ROOTS_PER_SPOT = 50
#: The several-track locus per unit of Im s and track [s], plus a fixed part.
COST_PER_TRACK_LOCUS_SPOT_S = 0.05
TRACK_LOCUS_FIXED_S = 1.0
#: A design sweep's parameter set (:func:`~stability.population.design_sweep`: one vectorised
#: root solve per chunk, then the band rule per set) [s]: a fixed part per set and a part per
#: speed and root; measured (CPU, 2-core machine under load) 40 ms + 4.6e-6 s per root
#: (40 sets at 1952 and 7696 roots per set, and at 1098), x1.6 as above.
COST_PER_DESIGN_SET_S = 0.065
COST_PER_DESIGN_ROOT_S = 7.5e-6
#: The delay root finder: evaluations per expected root (subdivision, Newton, disc) and
#: the fixed contour part [-].
DELAY_POINTS_PER_ROOT = 500
DELAY_FIXED_POINTS = 4000
#: Memory of one sample of the first contour (s, f(s), its curve parameter and index) [bytes].
DELAY_BYTES_PER_POINT = 48.0


@dataclass(frozen=True)
class Work:
    """The estimated cost of one request, and what sets it.

    Attributes
    ----------
    seconds : float
        Estimated run time [s] on the 2-core machine.
    what : str
        The request in words, naming its settings as ``name = value`` (e.g.
        ``"dv = 0.001 km/h over 10..130 km/h with kmax = 15: 1.2e+05 speeds x 16 roots"``).
    names : tuple of str
        The arguments that set the size (the first is the error's ``name``).
    memory_bytes : float
        Estimated memory of the result arrays [bytes].
    """

    seconds: float
    what: str
    names: tuple = ()
    memory_bytes: float = 0.0


def duration_words(seconds: float) -> str:
    """A duration in words ("about 3.2 h", "more than a century").

    Parameters
    ----------
    seconds : float
        Duration [s].

    Returns
    -------
    str
        The duration, rounded to 3 digits in s, min, h or days.
    """
    if not math.isfinite(seconds) or seconds > 3.15e9:
        return "more than a century"
    for unit, size in (("days", 86400.0), ("h", 3600.0), ("min", 60.0)):
        if seconds >= 2 * size:
            return f"about {seconds / size:.3g} {unit}"
    return f"about {seconds:.2g} s"


def memory_left() -> float:
    """Bytes this process may still allocate under its address-space or data ulimit.

    Returns
    -------
    float
        Bytes [B]; ``inf`` where no limit is set (or not on POSIX).
    """
    try:
        import resource
    except ImportError:                # not on POSIX
        return math.inf
    limits = []
    for name in ("RLIMIT_AS", "RLIMIT_DATA"):
        soft = resource.getrlimit(getattr(resource, name))[0] if hasattr(resource, name) else -1
        if soft not in (resource.RLIM_INFINITY, -1) and soft > 0:
            limits.append(float(soft))
    if not limits:
        return math.inf
    used = 0.0
    try:
        with open("/proc/self/status") as fh:
            for line in fh:
                if line.startswith("VmSize:"):
                    used = float(line.split()[1]) * 1024.0
    except OSError:
        pass
    return max(min(limits) - used, 0.0)


def physical_memory() -> float:
    """Physical memory of this machine.

    Returns
    -------
    float
        Bytes [B]; 0 where unknown.
    """
    import os
    try:
        return float(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))
    except (AttributeError, ValueError, OSError):
        return 0.0


def check_work(work: Work, force: bool = False) -> Work:
    """Refuse, before it starts, work estimated above the budget.

    Parameters
    ----------
    work : Work
        The estimate (one of the ``*_work`` functions of this module).
    force : bool
        Go on anyway, unless the memory needed exceeds the machine's physical memory
        or the process's ulimit (that cannot succeed).

    Returns
    -------
    Work
        ``work``, for the caller's record.

    Raises
    ------
    WorkBudgetError
        ``work.seconds`` above :data:`WORK_BUDGET_S` or ``work.memory_bytes`` above
        :data:`MEMORY_BUDGET_BYTES` (without ``force``), or more memory than the machine
        has; one line naming the settings (``name = value``) and ``force=True``.
    MemoryError
        More memory than the process's ulimit leaves (even with ``force``).
    """
    gb = work.memory_bytes / 1e9
    left = memory_left()
    if not work.memory_bytes <= left:   # a ulimit (-v, -d): it would run out, slowly; say so now
        raise MemoryError(f"{work.what} would need {gb:.3g} GB of memory, more than this process "
                          f"may still allocate ({left / 1e9:.3g} GB under its ulimit), even with "
                          "force=True")
    ram = physical_memory()
    if ram and not work.memory_bytes <= ram:
        raise WorkBudgetError(f"{work.what} would need {gb:.3g} GB of memory, more than this "
                              f"machine has ({ram / 1e9:.3g} GB), even with force=True",
                              names=work.names, seconds=work.seconds, memory_bytes=work.memory_bytes)
    if not force and not work.seconds <= WORK_BUDGET_S:
        raise WorkBudgetError(f"{work.what} would take {duration_words(work.seconds)}, more than "
                              f"the {WORK_BUDGET_S:g} s budget; reduce it or pass force=True",
                              names=work.names, seconds=work.seconds, memory_bytes=work.memory_bytes)
    if not force and not work.memory_bytes <= MEMORY_BUDGET_BYTES:
        raise WorkBudgetError(f"{work.what} would need {gb:.3g} GB of memory, more than "
                              f"{MEMORY_BUDGET_BYTES / 1e9:g} GB; reduce it or pass force=True",
                              names=work.names, seconds=work.seconds, memory_bytes=work.memory_bytes)
    return work


# ------------------------------------------------------------------ stability maps and charts
def sweep_speeds(vmin: float, vmax: float, dv: float) -> float:
    """Number of grid speeds of a sweep, computed without building the grid.

    Parameters
    ----------
    vmin, vmax : float
        First and last speed of the sweep [km/h].
    dv : float
        Grid step [km/h], > 0.

    Returns
    -------
    float
        ``floor((vmax - vmin)/dv) + 2`` [-] (the grid plus the end point; a float so that
        absurd steps do not overflow an int).
    """
    return math.floor((vmax - vmin) / dv + 1e-9) + 2.0


def _map_seconds(n_speeds: float, kmax: int, undamped: bool) -> float:
    """One one-track map: the roots on the grid, the band search, undamped bands [s]."""
    seconds = (n_speeds * (kmax + 1) + (kmax + 1) * BAND_SEARCH_ROOTS_PER_K) * COST_PER_SPEED_ROOT_S
    if undamped:
        seconds += UNDAMPED_BANDS_PER_K * kmax * COST_PER_UNDAMPED_BAND_S
    return seconds


def _sweep_words(vmin: float, vmax: float, dv: float, kmax: int) -> str:
    return f"dv = {dv:g} km/h over {vmin:g}..{vmax:g} km/h with kmax = {kmax}"


def _undamped(model) -> bool:
    from .characteristic import undamped_mechanics
    return bool(undamped_mechanics(model))


def map_work(model, vmin: float, vmax: float, dv: float, kmax: int) -> Work:
    """The work of one stability map (one track: :func:`~stability.sweep.stability_map`).

    :data:`COST_PER_SPEED_ROOT_S` per speed and root plus :data:`BAND_SEARCH_ROOTS_PER_K`
    roots per spot number for the band edges; undamped mechanics add
    :data:`COST_PER_UNDAMPED_BAND_S` per band.  A several-track model is priced by
    :func:`track_map_work`.

    Parameters
    ----------
    model : TyreModel, QuarterCarModel, VehicleModel or a several-track model
        The model (undamped mechanics cost more).
    vmin, vmax : float
        Speed range [km/h] (already checked).
    dv : float
        Grid step [km/h], > 0.
    kmax : int
        Highest spot number [-].

    Returns
    -------
    Work
        Seconds, memory and the words naming ``dv`` and ``kmax``.
    """
    if getattr(model, "m", 1) > 1:     # several tracks: priced per track root
        return track_map_work(model, vmin, vmax, dv, kmax)
    n = sweep_speeds(vmin, vmax, dv)
    undamped = _undamped(model)
    return Work(seconds=_map_seconds(n, kmax, undamped),
                what=f"{_sweep_words(vmin, vmax, dv, kmax)}: {n:.3g} speeds x {kmax + 1} roots"
                     + (" (undamped mechanics: bands by bisection)" if undamped else ""),
                names=("dv", "kmax"), memory_bytes=n * (kmax + 1) * BYTES_PER_SPEED_ROOT)


def track_map_work(model, vmin: float, vmax: float, dv: float, kmax: int) -> Work:
    """The work of one several-track map (:func:`~stability.sweep.stability_map`).

    Parameters
    ----------
    model : several-track model
        Gives the number of tracks ``m`` and whether the radii are equal.
    vmin, vmax : float
        Speed range [km/h] (already checked).
    dv : float
        Grid step [km/h], > 0.
    kmax : int
        Highest spot number [-].

    Returns
    -------
    Work
        :data:`COST_PER_TRACK_ROOT_S` per speed, strip and track.
    """
    n = sweep_speeds(vmin, vmax, dv)
    return Work(seconds=n * (kmax + 1) * model.m * track_root_cost(model),
                what=f"{_sweep_words(vmin, vmax, dv, kmax)}: {n:.3g} speeds x {kmax + 1} strips x "
                     f"{model.m} tracks",
                names=("dv", "kmax"),
                memory_bytes=n * (kmax + 1) * model.m * BYTES_PER_SPEED_ROOT)


def track_root_cost(model) -> float:
    """The cost of one chain root of one track at one speed of a several-track model [s].

    :data:`COST_PER_TRACK_ROOT_S` (equal radii, unequal radii, unequal radii with patches:
    two tracks' costs) times ``(m/2)**TRACK_COST_EXPONENT`` for m tracks.

    Parameters
    ----------
    model : several-track model
        Gives ``m``, whether the radii are equal and whether there are patches.

    Returns
    -------
    float
        Seconds per root [s].
    """
    patched = bool(np.any(np.asarray(model.patch_length, float) > 0))
    cost = COST_PER_TRACK_ROOT_S["equal" if model.equal_radii else
                                 "unequal-patch" if patched else "unequal"]
    return cost * max(model.m / 2.0, 1.0) ** TRACK_COST_EXPONENT


def chart_work(model, parameter: str, lo: float, hi: float, vmin: float, vmax: float, dv: float,
               kmax: int, slices: int, grid_points: int) -> Work:
    """The work of a two-parameter chart (:func:`~stability.chart.stability_chart`).

    ``slices`` maps (an undamped end makes its slice cost more; both ends undamped, every
    slice), the seeding grid of ``grid_points`` speeds and parameter values per spot
    number, and the continuation of each spot number's curves.

    Parameters
    ----------
    model : model
        The reference model (several tracks: :func:`track_chart_work`).
    parameter : str
        The varied parameter (already checked).
    lo, hi : float
        Its range [unit of the parameter] (already checked).
    vmin, vmax, dv : float
        Speed range and the slices' grid step [km/h].
    kmax : int
        Highest spot number [-].
    slices : int
        Parameter values mapped [-].
    grid_points : int
        Points of the seeding grid of Re s_k [-].

    Returns
    -------
    Work
        Seconds and memory (one slice's map at a time plus the grid).
    """
    if getattr(model, "m", 1) > 1:             # no continuation: the slices' maps of several tracks
        return track_chart_work(model, vmin, vmax, dv, kmax, slices)
    n = sweep_speeds(vmin, vmax, dv)
    ends = sum(_undamped(model.replace(**{parameter: end})) for end in (lo, hi))
    n_undamped = slices if ends == 2 else ends
    seconds = ((slices - n_undamped) * _map_seconds(n, kmax, False)
               + n_undamped * _map_seconds(n, kmax, True)
               + grid_points * kmax * COST_PER_GRID_ROOT_S + kmax * COST_PER_TRACED_K_S)
    return Work(seconds=seconds,
                what=f"slices = {slices} with kmax = {kmax}: {slices} slices x {n:.3g} speeds x "
                     f"{kmax + 1} roots",
                names=("slices", "kmax"),
                memory_bytes=(n + grid_points) * (kmax + 1) * BYTES_PER_SPEED_ROOT)


def track_chart_work(model, vmin: float, vmax: float, dv: float, kmax: int, slices: int) -> Work:
    """The work of a several-track chart (:func:`~stability.chart.stability_chart`).

    Parameters
    ----------
    model : several-track model
        The reference model.
    vmin, vmax, dv : float
        Speed range and the maps' grid step [km/h].
    kmax : int
        Highest spot number [-].
    slices : int
        Parameter values mapped [-].

    Returns
    -------
    Work
        ``slices`` several-track maps.
    """
    one = track_map_work(model, vmin, vmax, dv, kmax)
    return Work(seconds=slices * one.seconds,
                what=f"slices = {slices} with kmax = {kmax}: {slices} maps of {model.m} tracks",
                names=("slices", "kmax"), memory_bytes=one.memory_bytes)


# ------------------------------------------------------------------ loci
def locus_work(omega_max: float, model=None) -> Work:
    """The work of one encirclement locus (:func:`~stability.locus.encirclement_locus`).

    Parameters
    ----------
    omega_max : float
        Half-height of the contour, Im s [1/rad].
    model : model, optional
        The model; several tracks (``m`` > 1) are priced by :func:`track_locus_work`.

    Returns
    -------
    Work
        The roots inside the contour and the contour points.
    """
    if getattr(model, "m", 1) > 1:             # the det Z counter's cost per strip and track
        return track_locus_work(model, omega_max)
    points = LOCUS_VIEW_POINTS + LOCUS_POINTS_PER_SPOT * omega_max
    return Work(seconds=((omega_max + 0.5) * COST_PER_SPEED_ROOT_S * LOCUS_ROOTS_PER_SPOT
                         + points * COST_PER_LOCUS_POINT_S),
                what=f"omega_max = {omega_max:g}: {points:.3g} contour points", names=("omega_max",))


def track_locus_work(model, omega_max: float) -> Work:
    """The work of one several-track locus (:func:`~stability.locus.encirclement_locus`).

    Parameters
    ----------
    model : several-track model
        Gives the number of tracks ``m``.
    omega_max : float
        Half-height of the contour, Im s [1/rad].

    Returns
    -------
    Work
        Per unit of Im s and track, plus a fixed part, and the certified roots of the strips
        inside the contour at that speed (:func:`track_root_cost` each), which the winding is
        compared with (``stability-locus``).
    """
    strips = math.floor(omega_max) + 1
    return Work(seconds=(omega_max * model.m * COST_PER_TRACK_LOCUS_SPOT_S + TRACK_LOCUS_FIXED_S
                         + strips * model.m * track_root_cost(model)),
                what=f"omega_max = {omega_max:g}: {omega_max:g} strips x {model.m} tracks",
                names=("omega_max",))


# ------------------------------------------------------------------ simulations
def simulation_work(revolutions: float, samples_per_rev: int, harmonics: int, tracks: int = 1,
                    what: str = "") -> Work:
    """The work of one simulation (:func:`~simulate.simulator.simulate`).

    Parameters
    ----------
    revolutions : float
        Revolutions simulated [-].
    samples_per_rev : int
        Samples per revolution [-].
    harmonics : int
        Harmonics recorded per revolution [-].
    tracks : int
        Wear tracks [-].
    what : str
        The request in words (default: the sizes with ``duration`` and ``samples_per_rev``).

    Returns
    -------
    Work
        :data:`COST_PER_SAMPLE_S` per sample and track, :data:`COST_PER_REVOLUTION_S` per
        revolution; the history of ``harmonics + 1`` complex amplitudes and two floats per
        revolution and track.
    """
    seconds = revolutions * (tracks * samples_per_rev * COST_PER_SAMPLE_S + COST_PER_REVOLUTION_S)
    memory = revolutions * tracks * ((harmonics + 1) * 16 + 2 * 8) + 8 * 8 * tracks * samples_per_rev
    return Work(seconds=seconds, memory_bytes=memory, names=("duration", "samples_per_rev", "speed"),
                what=what or (f"duration and samples_per_rev = {samples_per_rev}: "
                              f"{revolutions:.3g} revolutions x {samples_per_rev} samples"))


def total(works, what: str, names: tuple) -> Work:
    """Several requests run one after the other: the seconds add, the memory is the largest.

    Parameters
    ----------
    works : iterable of Work
        The parts.
    what : str
        The whole in words.
    names : tuple of str
        The arguments that set its size.

    Returns
    -------
    Work
        The sum.
    """
    works = list(works)
    return Work(seconds=sum(w.seconds for w in works), what=what, names=tuple(names),
                memory_bytes=max((w.memory_bytes for w in works), default=0.0))


# ------------------------------------------------------------------ design sweeps
def design_work(model, n_sets: int, vmin: float, vmax: float, dv: float, kmax: int,
                workers: int = 1) -> Work:
    """The work of a design sweep (:func:`~stability.population.design_sweep`).

    One-track models: :data:`COST_PER_DESIGN_SET_S` per set plus
    :data:`COST_PER_DESIGN_ROOT_S` per speed and root (and the undamped bands of an
    undamped reference model); several-track models one several-track map per set.
    ``workers`` processes share the sets.

    Parameters
    ----------
    model : model
        The reference model.
    n_sets : int
        Parameter sets still to compute [-] (the chunks of a store already done are free).
    vmin, vmax, dv : float
        Speed range and grid step [km/h].
    kmax : int
        Highest spot number [-].
    workers : int
        Processes working at once [-] (1 for ``executor="serial"``).

    Returns
    -------
    Work
        Wall-clock seconds; memory of the largest per-set part of the result.
    """
    workers = max(int(workers), 1)
    n = sweep_speeds(vmin, vmax, dv)
    if getattr(model, "m", 1) > 1:     # several tracks: priced per track root
        per_set = track_map_work(model, vmin, vmax, dv, kmax).seconds
    else:
        per_set = COST_PER_DESIGN_SET_S + n * (kmax + 1) * COST_PER_DESIGN_ROOT_S
        if _undamped(model):
            per_set += UNDAMPED_BANDS_PER_K * kmax * COST_PER_UNDAMPED_BAND_S
    return Work(seconds=n_sets * per_set / workers,
                what=f"{n_sets} parameter sets on {workers} process(es) with "
                     f"{_sweep_words(vmin, vmax, dv, kmax)}",
                names=("samples", "dv", "kmax"),
                memory_bytes=n_sets * (kmax + 1) * 8.0 * 4)


# ------------------------------------------------------------------ reports
#: Drawing one model's pages of a report [s].
REPORT_PAGES_S = 2.0
#: The report's pages of a several-track model beside its map [s].
TRACKS_REPORT_PAGES_S = 20.0
