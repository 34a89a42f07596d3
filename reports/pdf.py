"""The PDF stability report: which spot numbers grow at which speeds, how fast, how sure.

One report for every model (one track or several, :theory:`tracks`).  Pages (A4 portrait,
one topic each), for every model in the report:

1. title: model, its wear tracks (radius, kappa, Cwear, wear law per track), parameter table
   with units and source, natural frequencies, package version, date;
2. the stability map (Sueoka's chart regenerated) and the table of unstable bands
   (exact edges, peak growth per revolution and per 1000 km; branch and mode for several
   tracks);
3. the mode shapes at the band peaks (phasors of every track against track 1, with the
   words and the spots' offsets; only where a band has another track to compare with);
4. for each requested speed: the roots in the s-plane, the encirclement locus
   (thesis view and normalised view) with its count, the simulated wear contour and
   wear against time (the model's own initiation: 1 cm x 1 mm for a tyre, micrometres
   for a steel wheel);
5. the cross-check: for each speed, the unstable k from the roots, from the
   encirclement count and from the simulated harmonic growth, side by side, with
   a verdict, and per spot number and branch the simulated growth and phase between the
   tracks against the certified roots;
6. (``study=True``) the parameter study (thesis chapter 5 for one track; the map's
   exact bands for several tracks).

The file is written whole or not at all (temporary name, then rename).
"""
from __future__ import annotations

from dataclasses import dataclass, field
import datetime as _dt
import math
import os
import textwrap
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from simulate import Initiation, simulate
from simulate.simulator import simulation_work
from simulate.study import has_chapter5_study, parameter_study
from stability import __version__
from stability.budget import REPORT_PAGES_S, Work, check_work, locus_work, map_work, total
from stability.docpages import theory_page
from stability.errors import ParameterError
from stability.locus import encirclement_locus
from stability.magic_formula import MF_KEYS
from stability.modes import round_phase, spot_words
from stability.output import atomic_path, check_output_path
from stability.parameters import DETAIL_SPEED, SPECS, check_speed, unit_of
from stability.plotting import law_title
from stability.progress import Progress
from stability.sweep import check_sweep_arguments, stability_map

if TYPE_CHECKING:
    from stability.locus import Locus

__all__ = ["A4", "PEAK", "peak_speed", "CROSS_CHECK_DURATION", "CROSS_SAMPLES", "CROSS_SEED",
           "CROSS_GROWTH_REL", "CROSS_PHASE_DEG", "DETAIL_DURATION", "STUDY_ANGLES", "STUDY_FACTORS",
           "TRACK_STUDY_VALUES", "PHASORS_PER_PAGE", "MODE_WORDS", "CrossCheck", "ReportData",
           "cross_check", "check_detail_model", "check_speeds", "check_study", "study_maps", "band_study",
           "report_work", "compute_report", "PAGE_TOP", "PAGE_BOTTOM", "LINE_PITCH", "mode_lines",
           "build_report"]

A4 = (8.27, 11.69)
CROSS_CHECK_DURATION = 30.0      # s of exactly linear simulation per speed
CROSS_SAMPLES = 4096             # samples per revolution of the cross-check's simulation
CROSS_SEED = 1e-3                # seed amplitude: this fraction of the model's initiation height
CROSS_GROWTH_REL = 1e-2          # simulated growth within this of the roots' is "close" (issue 21: 1 %)
CROSS_PHASE_DEG = 1.0            # and the phase between the tracks within this [deg]
DETAIL_DURATION = 100.0          # s of the detail page's simulation (the thesis' runs)
STUDY_ANGLES = {"alpha": [0.0, -2.5], "gamma": [-1.0, -2.5]}
STUDY_FACTORS = (0.8, 1.2)
#: The band study's extra values of a several-track builder's own parameters.
TRACK_STUDY_VALUES = {"two-rib-tyre": {"rib_split": [0.15, 0.3]}, "railway-wheelset": {"dr": []}}
PHASORS_PER_PAGE = 20            # phasor diagrams per mode-shape page (5 rows of 4)
MODE_WORDS = {"aligned": "aligned: one radial polygon across the tread / axle (phase ~0 deg)",
              "staggered": "staggered: the tracks' spots shifted by half a wavelength (~180 deg)",
              "diagonal": "diagonal: spots at an angle across the tread (phase between 0 and 180 deg)",
              "track": "one track alone: the other tracks barely move (decoupled)"}


@dataclass
class CrossCheck:
    """Unstable spot numbers, growth and phase at one speed by three independent methods.

    The certified roots, the winding of the encirclement locus and the exactly linear
    simulation (:theory:`wear-loop, outputs, tracks`), for any number m of tracks: per spot
    number k the m branches, fastest first.

    Attributes
    ----------
    speed : float
        Forward speed [km/h].
    k : np.ndarray (kmax,)
        Spot numbers 1..kmax.
    growth_roots, growth_sim : np.ndarray (kmax, m)
        Growth per revolution [-] of each branch, fastest first: e^(2*pi*Re s) - 1 of the
        certified roots, and the simulated harmonics' fitted growth.
    phase_roots, phase_sim : np.ndarray (kmax, m, m)
        [k, branch, track]: phase of track i against track 1 [deg] of the mode
        (M v = e^(2 pi s) v) and of the fitted harmonic mode (0 for one track).
    ratio_roots, ratio_sim : np.ndarray (kmax, m, m)
        The amplitude ratios |v_i| [-], likewise.
    winding : int
        Winding number of det A around the origin on the locus' contour [-] (= rhp_total).
    rhp_upper : int
        Roots with Re s > 0 and 0 < Im s < kmax + 0.5 from the locus [-].
    rhp_total_roots : int
        The certified roots' proven count of roots with Re s > 0 in the same region [-].
    duration : float
        Simulated time [s].
    """

    speed: float
    k: np.ndarray
    growth_roots: np.ndarray
    growth_sim: np.ndarray
    phase_roots: np.ndarray
    phase_sim: np.ndarray
    ratio_roots: np.ndarray
    ratio_sim: np.ndarray
    winding: int
    rhp_upper: int
    rhp_total_roots: int
    duration: float

    @property
    def from_roots(self) -> list:
        """Spot numbers k [-] with a certified chain root Re s_k > 0 (some branch)."""
        return [int(k) for k, g in zip(self.k, self.growth_roots) if np.any(g > 0)]

    @property
    def from_simulation(self) -> list:
        """Spot numbers whose simulated harmonic grows (some branch) [-]."""
        return [int(k) for k, g in zip(self.k, self.growth_sim) if np.any(g > 0)]

    @property
    def simulated_growth(self) -> dict:
        """k -> fitted growth per revolution of the fastest branch of harmonic k [-]."""
        return {int(k): float(g[0]) for k, g in zip(self.k, self.growth_sim)}

    @property
    def growth_error(self) -> np.ndarray:
        """|simulated - roots| / |roots| per (k, branch) [-]."""
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.abs(self.growth_sim - self.growth_roots) / np.abs(self.growth_roots)

    @property
    def phase_error(self) -> np.ndarray:
        """Largest |simulated - roots| phase of the tracks per (k, branch) [deg], wrapped."""
        d = np.abs((self.phase_sim - self.phase_roots + 180.0) % 360.0 - 180.0)
        return np.max(d, axis=-1)

    @property
    def signs_agree(self) -> bool:
        """Every branch grows (or decays) in the simulation as its root says."""
        return bool(np.all(np.sign(self.growth_sim) == np.sign(self.growth_roots)))

    @property
    def close(self) -> bool:
        """Growth within CROSS_GROWTH_REL (1 %) and phases within CROSS_PHASE_DEG (1 deg) everywhere."""
        return (bool(np.all(self.growth_error <= CROSS_GROWTH_REL))
                and bool(np.all(self.phase_error <= CROSS_PHASE_DEG)))

    @property
    def agree(self) -> bool:
        """True when the simulation's signs are the roots' and the winding is the roots' count."""
        return self.signs_agree and self.winding == self.rhp_total_roots

    @property
    def verdict(self) -> str:
        """"agree", or "DISAGREE: " and what differs."""
        if self.agree:
            return "agree"
        why = []
        if self.winding != self.rhp_total_roots:
            why.append(f"winding {self.winding} != {self.rhp_total_roots} certified unstable roots")
        if not self.signs_agree:
            bad = sorted({int(self.k[i]) for i, _ in zip(*np.nonzero(np.sign(self.growth_sim)
                                                                    != np.sign(self.growth_roots)))})
            why.append(f"simulation {self.from_simulation} != roots {self.from_roots} (signs differ at "
                       f"k = {bad})")
        return "DISAGREE: " + "; ".join(why)

    def deviation(self) -> str:
        """The largest growth and phase deviations of the simulation from the roots, in words."""
        ge, pe = self.growth_error, self.phase_error
        i, j = np.unravel_index(int(np.nanargmax(ge)), ge.shape)
        text = (f"growth within {100 * ge[i, j]:.2g} % (worst k = {int(self.k[i])}, |growth| "
                f"{abs(self.growth_roots[i, j]):.2g}/rev)")
        if self.growth_roots.shape[1] > 1:
            text += f", phases within {float(np.max(pe)):.2g} deg"
        return text + (" (close)" if self.close else "")


@dataclass
class ReportData:
    """Everything a report shows, computed before anything is drawn.

    Attributes
    ----------
    model : model
        The model (one track or several).
    map : StabilityMap
        The speed sweep with the unstable bands [km/h].
    speeds : list of float
        Detail speeds [km/h].
    roots : dict of float to RootSet
        Speed [km/h] -> certified roots (s [1/rad], Im s = spots per revolution).
    loci : dict of float to Locus
        Speed [km/h] -> encirclement locus.
    sims : dict of float to SimulationResult
        Speed [km/h] -> the 100 s simulation with the report's initiation (the model's
        own scale unless given).
    cross : list of CrossCheck
        One per speed.
    study : list or None
        The parameter study, if asked for: the chapter-5 ``ParameterStudy`` list (one
        track) or the band-study rows (several tracks, :func:`band_study`).
    provenance : list of str
        Where each group of parameters came from (the title page's first lines).
    """

    model: object
    map: object
    speeds: list
    roots: dict
    loci: dict
    sims: dict
    cross: list
    study: list | None
    provenance: list = field(default_factory=list)
    initiation: object = None


def cross_check(model, speed: float, kmax: int = 15, duration: float = CROSS_CHECK_DURATION,
                locus: Locus | None = None, force: bool = False) -> CrossCheck:
    """Roots, winding and simulated harmonic growth and phase at one speed, any model.

    The simulation is the exactly linear model (no clipping, no initiation, the mechanics
    settled on the seed) started from a small seed in every harmonic 1..kmax on every track
    (each track its own phases, so every branch is excited; CROSS_SEED of the model's
    initiation height: 1 um for a tyre); each harmonic's m branches are fitted by
    :meth:`simulate.simulator.SimulationResult.harmonic_modes` and set beside the certified
    roots of the locus, fastest first (:theory:`wear-loop, outputs, tracks`).

    Parameters
    ----------
    model : model
        Scalar parameters; several tracks need equal radii (the branches of a strip).
    speed : float
        Forward speed [km/h].
    kmax : int
        Highest spot number [-].
    duration : float
        Simulated time [s].
    locus : Locus, optional
        An encirclement locus at this speed with omega_max = kmax + 0.5 [1/rad],
        carrying its roots; reused if given, else computed.
    force : bool
        Go on even when the locus or the simulation is estimated above the budget.

    Returns
    -------
    CrossCheck

    Raises
    ------
    ParameterError
        Invalid speed or model (from the locus or the simulation), or unequal radii.
    WorkBudgetError
        The locus or the simulation is estimated above the budget and not ``force``.
    ContactLossError
        The seeded simulation lost contact.
    """
    check_detail_model(model, [speed])
    loc = locus if locus is not None else encirclement_locus(model, speed, omega_max=kmax + 0.5,
                                                             force=force)
    r = loc.roots
    m = int(model.m)
    N = CROSS_SAMPLES
    th = 2 * math.pi * np.arange(N) / N
    amp = CROSS_SEED * float(model.initiation_height)
    seed = np.array([amp * sum(np.cos(k * th + (0.7 + 0.37 * i) * k + i) for k in range(1, kmax + 1))
                     for i in range(m)])
    sim = simulate(model, speed, duration, clip=False, initiation=Initiation(height=0.0),
                   seed_wear=seed, kmax=kmax, samples_per_rev=N, settled=True, force=force)
    K = np.arange(1, kmax + 1)
    roots = r.branch_roots.reshape((-1,) + r.branch_roots.shape[-2:])[0]           # (kmax + 1, m)
    modes = r.branch_modes.reshape((-1,) + r.branch_modes.shape[-3:])[0]           # (k, branch, track)
    gr, gs = np.zeros((kmax, m)), np.zeros((kmax, m))
    pr, ps, qr, qs = (np.zeros((kmax, m, m)) for _ in range(4))
    for n, k in enumerate(K):
        g, _, shapes = sim.harmonic_modes(int(k))
        order = np.argsort(-roots[k].real)
        gs[n], gr[n] = g, np.expm1(2 * math.pi * roots[k].real)[order]
        ps[n], qs[n] = np.degrees(np.angle(shapes.T)), np.abs(shapes.T)
        v = modes[k][order]                                                    # (branch, track)
        pr[n], qr[n] = np.degrees(np.angle(v)), np.abs(v)
    return CrossCheck(speed=float(speed), k=K, growth_roots=gr, growth_sim=gs, phase_roots=pr,
                      phase_sim=ps, ratio_roots=qr, ratio_sim=qs, winding=int(loc.winding),
                      rhp_upper=int(loc.rhp_upper), rhp_total_roots=int(np.ravel(r.rhp_total)[0]),
                      duration=float(duration))


def check_detail_model(model, speeds) -> None:
    """Refuse detail and cross-check speeds for tracks of unequal radii (named).

    The cross-check pairs each strip's m branches with the simulated harmonic's m modes;
    with unequal radii the branches are the tracks' own chains, of different spot numbers.

    Parameters
    ----------
    model : model
    speeds : sequence of float
        The detail speeds [km/h] (none: nothing to refuse).

    Raises
    ------
    ParameterError
        ``speeds`` given for a model whose tracks' radii differ (``name`` ``"speeds"``).
    """
    if not _is_peak(speeds) and len(speeds) and not model.equal_radii:
        raise ParameterError("--speeds: the detail and cross-check pages take equal radii; "
                             f"'{model.name}' has radii {', '.join(f'{x:g}' for x in model.radii)} m",
                             name="speeds")


#: The report's default detail speed: the peak of the map's fastest-growing band, where the
#: phenomenon shows (:func:`peak_speed`).
PEAK = "peak"


def _is_peak(speeds) -> bool:
    return isinstance(speeds, str) and speeds == PEAK


def peak_speed(smap) -> float:
    """The detail speed a report takes by default: where the map's fastest band peaks.

    The peak speed of the band whose spots grow fastest in time, the largest growth per
    revolution times the revolutions per second (proportional to the peak speed): the
    detail pages simulate a fixed time, and per revolution the thesis tyre's bands all
    peak alike (rounded to 1e-3 km/h where that stays inside the band);
    :data:`stability.parameters.DETAIL_SPEED` (112 km/h, the thesis' detail speed) when no
    spot number grows in the range.

    Parameters
    ----------
    smap : StabilityMap
        The report's map.

    Returns
    -------
    float
        Speed [km/h].
    """
    bands = [b for b in smap.bands if b.k >= 1 and b.max_growth_per_rev > 0]
    if not bands:
        return DETAIL_SPEED
    b = max(bands, key=lambda b: b.max_growth_per_rev * b.v_max_growth)
    v = round(float(b.v_max_growth), 3)
    return v if b.v_from < v < b.v_to else float(b.v_max_growth)


def check_speeds(speeds) -> list | str:
    """Check the report's detail speeds.

    Parameters
    ----------
    speeds : sequence of float or "peak"
        Speeds [km/h]; :data:`PEAK` for the peak of the map's fastest band (:func:`peak_speed`).

    Returns
    -------
    list of float or "peak"
        The speeds [km/h] (none: a report of the map alone).

    Raises
    ------
    ParameterError
        A speed outside the models' range (``name`` ``"speeds"``).
    """
    if _is_peak(speeds):
        return PEAK
    try:
        speeds = [float(v) for v in speeds]
    except (TypeError, ValueError):
        raise ParameterError(f"speeds = {speeds!r} must be numbers [km/h]", name="speeds") from None
    for v in speeds:
        check_speed(v, "speeds")
    return speeds


def check_study(model) -> None:
    """Refuse the study of a model without named mechanical parameters (a user-given m x m K).

    Parameters
    ----------
    model : model

    Raises
    ------
    ParameterError
        For a model without ``study_parameters``.
    """
    if not model.study_parameters:
        raise ParameterError(f"--study: a {model.kind} model's K is user-given, with no named mechanical "
                             "parameters to vary; study it with stability-chart or design_sweep",
                             name="study")


def study_maps(model) -> int:
    """Number of maps the band study draws beside the reference (for the work estimate).

    Parameters
    ----------
    model : model

    Returns
    -------
    int
    """
    return (len(model.study_parameters) * len(STUDY_FACTORS)
            + sum(len(v) for v in TRACK_STUDY_VALUES.get(model.kind, {}).values()))


def band_study(model, vmin: float, vmax: float, dv: float, kmax: int, reference=None,
               force: bool = False) -> list:
    """The parameter study by the stability map: each parameter at 0.8x and 1.2x, and a
    builder's own values (two-rib tyre: ``rib_split``) (:theory:`tracks`).

    Where the chapter-5 study compares simulated wear, this one compares the map's exact
    bands: for every set, the number of bands and the fastest one (k, branch, mode and its
    peak growth per revolution at its speed).

    Parameters
    ----------
    model : model
        The reference model.
    vmin, vmax, dv : float
        The map's speed range and grid [km/h].
    kmax : int
        Highest spot number [-].
    reference : StabilityMap, optional
        The reference model's map (computed if not given).
    force : bool
        Go on even when a map is estimated above the budget (:mod:`stability.budget`).

    Returns
    -------
    list of dict
        One per set: ``name``, ``value``, ``factor`` (None for a value), ``bands``, ``k``,
        ``branch``, ``mode``, ``peak_growth_per_rev`` [-], ``v_peak_kmh``, ``converged``;
        the reference first (``name`` None).

    Raises
    ------
    ParameterError
        A model without named mechanical parameters (a user-given K).
    """
    check_study(model)

    def row(name, value, factor, tm):
        """One study row from a map."""
        up = [b for b in tm.bands if b.k >= 1]
        b = max(up, key=lambda x: x.max_growth_per_rev, default=None)
        return {"name": name, "value": value, "factor": factor, "bands": len(up),
                "k": None if b is None else b.k, "branch": None if b is None else b.branch_index,
                "mode": None if b is None else b.mode["label"],
                "peak_growth_per_rev": None if b is None else b.max_growth_per_rev,
                "v_peak_kmh": None if b is None else b.v_max_growth, "converged": tm.converged}

    one = lambda mi: stability_map(mi, vmin, vmax, dv=dv, kmax=kmax, progress=False, force=force)
    rows = [row(None, None, None, reference if reference is not None else one(model))]
    for name in model.study_parameters:
        base = float(getattr(model, name))
        for f in STUDY_FACTORS:
            rows.append(row(name, base * f, f, one(model.replace(**{name: base * f}))))
    for name, values in TRACK_STUDY_VALUES.get(model.kind, {}).items():
        for val in values:
            rows.append(row(name, float(val), None, one(model.replace(**{name: val}))))
    return rows


def report_work(models, vmin: float, vmax: float, dv: float, kmax: int, speeds: Sequence[float],
                study: bool, study_duration: float = 100.0):
    """The work of a report: per model a map, and per speed roots, locus and two simulations.

    Parameters
    ----------
    models : list of models
        The report's models (any number of tracks).
    vmin, vmax, dv : float
        Speed range and grid of the maps [km/h] (checked).
    kmax : int
        Highest spot number [-].
    speeds : sequence of float or "peak"
        Detail speeds [km/h] (checked); :data:`PEAK` counts as one speed per model of
        equal radii.
    study : bool
        With the parameter study.
    study_duration : float
        Simulated time per chapter-5 study run [s].

    Returns
    -------
    stability.budget.Work
        The sum of the parts (:mod:`stability.budget`), naming ``dv``, ``kmax`` and ``speeds``.
    """
    parts = []
    for m in models:
        one = map_work(m, vmin, vmax, dv, kmax)
        parts.append(one)
        parts.append(Work(seconds=REPORT_PAGES_S, what="pages"))
        for v in _priced(speeds, m):
            parts.append(locus_work(kmax + 0.5, m))
            parts.append(simulation_work(m, v, DETAIL_DURATION))
            parts.append(simulation_work(m, v, CROSS_CHECK_DURATION, CROSS_SAMPLES, kmax))
        if study and has_chapter5_study(m):
            runs = 2 * len(m.study_parameters) + sum(len(v) for v in STUDY_ANGLES.values())
            # one run per value; the reference run is shared with the 112 km/h page
            parts += [simulation_work(m, 112.0, study_duration)] * (runs + 1)
        elif study:
            parts += [one] * study_maps(m)
    return total(parts, f"the report of {len(models)} model(s) (dv = {dv:g} km/h, kmax = {kmax}, "
                        + ("the peak speed" if _is_peak(speeds) else f"{len(speeds)} speeds")
                        + (", study" if study else "") + ")",
                 ("dv", "kmax", "speeds"))


def compute_report(model, vmin: float, vmax: float, speeds: Sequence[float] | str = PEAK,
                   study: bool = False, dv: float = 0.1, kmax: int = 15,
                   study_duration: float = 100.0, progress: bool | None = None,
                   bar: Progress | None = None, force: bool = False,
                   initiation: Initiation | None = None) -> ReportData:
    """All numbers of one model's report (compute first, draw second), any model.

    Parameters
    ----------
    model : model
        Scalar parameters (one track or several).
    vmin, vmax : float
        Speed range of the stability map [km/h].
    speeds : sequence of float or "peak"
        Detail speeds [km/h] (none: no detail and cross-check pages); by default
        (:data:`PEAK`) the peak of the map's fastest band (:func:`peak_speed`), none for
        tracks of unequal radii.
    study : bool
        Run the parameter study (:func:`simulate.study.parameter_study`: thesis chapter 5, 0.8x and 1.2x,
        toe and camber values; else :func:`band_study`).
    dv : float
        Grid step of the map [km/h].
    kmax : int
        Highest spot number [-].
    study_duration : float
        Simulated time per chapter-5 study run [s].
    progress : bool, optional
        Progress bar on stderr (default: when stderr is a terminal); ignored with ``bar``.
    bar : Progress, optional
        A shared progress bar (a multi-model report); not closed here.
    force : bool
        Go on even when the report is estimated above the budget (:func:`report_work`).
    initiation : Initiation, optional
        The detail pages' (and chapter-5 study's) initiation; default the model's own
        (:meth:`simulate.Initiation.for_model`: 1 cm x 1 mm for a tyre, micrometres for a
        steel wheel).

    Returns
    -------
    ReportData

    Raises
    ------
    ParameterError
        Invalid speeds, map arguments or model; detail speeds with unequal radii; a study
        of a model without named parameters.
    WorkBudgetError
        The report is estimated above the budget and not ``force``.
    ContactLossError
        A simulation lost contact.
    """
    speeds = check_speeds(speeds)
    check_sweep_arguments(vmin, vmax, dv, kmax)
    check_detail_model(model, speeds)
    if study:
        check_study(model)
    init = (Initiation() if initiation is None else initiation).for_model(model)
    check_work(report_work([model], vmin, vmax, dv, kmax, speeds, study, study_duration), force)
    own_bar = bar is None
    if own_bar:
        bar = Progress(_steps(1, _priced(speeds, model), study, model), "report", enabled=progress)
    # the whole report was checked above: each part goes on (force=True)
    mp = stability_map(model, vmin, vmax, dv=dv, kmax=kmax, progress=False, force=True)
    if _is_peak(speeds):
        speeds = [peak_speed(mp)] if model.equal_radii else []
    bar.update(1)
    roots, loci, sims, cross = {}, {}, {}, []
    for v in speeds:
        loci[v] = encirclement_locus(model, v, omega_max=kmax + 0.5, force=True)   # roots, contour
        roots[v] = loci[v].roots
        sims[v] = simulate(model, v, DETAIL_DURATION, initiation=init, force=True)
        cross.append(cross_check(model, v, kmax=kmax, locus=loci[v], force=True))
        bar.update(1)
    rows = None
    if study and has_chapter5_study(model):
        rows = []
        # every study's reference is the same run (112 km/h, the report's initiation): once
        ref = sims.get(112.0) if study_duration == DETAIL_DURATION else None
        ref = ref if ref is not None else simulate(model, 112.0, study_duration, initiation=init, force=True)
        for name in model.study_parameters:
            rows.append(parameter_study(model, name, factors=[0.8, 1.2], duration=study_duration,
                                        initiation=init, reference_run=ref, force=True))
            bar.update(1)
        for name, vals in STUDY_ANGLES.items():
            rows.append(parameter_study(model, name, values=vals, duration=study_duration,
                                        initiation=init, reference_run=ref, force=True))
            bar.update(1)
    elif study:
        rows = band_study(model, vmin, vmax, dv, kmax, reference=mp, force=True)
        bar.update(1)
    if own_bar:
        bar.close()
    return ReportData(model=model, map=mp, speeds=list(speeds), roots=roots, loci=loci, sims=sims,
                      cross=cross, study=rows, initiation=init)


def _priced(speeds, model) -> list:
    """The detail speeds as the work estimate counts them (:data:`PEAK`: one speed, none for
    unequal radii; its value is known only after the map)."""
    if _is_peak(speeds):
        return [DETAIL_SPEED] if model.equal_radii else []
    return list(speeds)


def _steps(nmodels, speeds, study, model):
    per = 1 + len(speeds) + ((len(model.study_parameters) + len(STUDY_ANGLES) if has_chapter5_study(model)
                              else 1) if study else 0)
    return nmodels * per


# ------------------------------------------------------------------ drawing
#: Characters of a monospaced table line that fit the A4 page at the table's font size.
TABLE_COLUMNS = 120
PAGE_TOP = 0.93          # figure fraction of the first text line on a text page
PAGE_BOTTOM = 0.04       # figure fraction: bottom margin, no text line reaches below it
LINE_PITCH = 1.55        # line spacing in units of the font size


def _line_height(size: float) -> float:
    """Height of one text line of ``size`` points as a fraction of the A4 page height."""
    return size * LINE_PITCH / 72 / A4[1]


def _text_page(fig, lines, top=PAGE_TOP, size=9, family="monospace", repeat=(),
               continued="(continued)"):
    """Draw ``lines`` from ``top`` down; continue on new pages where the page ends.

    A line is drawn only where its whole height lies above the bottom margin
    PAGE_BOTTOM.  The remaining lines go on fresh figures of the same size, each
    starting at PAGE_TOP with the ``continued`` line and the ``repeat`` lines (a
    table's header).

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The first page.
    lines : sequence of str
    top : float
        Figure fraction of the first line on ``fig``.
    size : float
        Font size [pt].
    family : str
        Font family.
    repeat : sequence of str
        Lines repeated at the top of every continuation page.
    continued : str
        First line of every continuation page.

    Returns
    -------
    list of Figure
        The continuation pages (empty when everything fitted on ``fig``), to be
        saved after ``fig`` in this order.
    """
    more = []
    h = _line_height(size)
    y = top
    page = fig
    for line in lines:
        if y - h < PAGE_BOTTOM:
            page = fig.__class__(figsize=fig.get_size_inches())
            more.append(page)
            y = PAGE_TOP
            for head in [continued, *repeat]:
                page.text(0.07, y, head, family=family, size=size, va="top")
                y -= h
        page.text(0.07, y, line, family=family, size=size, va="top")
        y -= h
    return more


def _loop_lines(m) -> list:
    """The vehicle, the contact patch and the wear law of the loop (:theory:`general-loop, patch,
    wear-laws, tracks`), for any model.

    Parameters
    ----------
    m : model
        Any model of the package.

    Returns
    -------
    list of str
    """
    if getattr(m, "entered_as_K", False):
        num = ", ".join(f"{x:.6g}" for x in m.num)
        den = ", ".join(f"{x:.6g}" for x in m.den)
        vehicle = ["vehicle: K(lambda) [N/m], descending powers of lambda [rad/s]:",
                   *("  " + part for part in textwrap.wrap(f"numerator {num}", 88)),
                   *("  " + part for part in textwrap.wrap(f"denominator {den}", 88)),
                   *("  " + part for part in textwrap.wrap(
                       f"K(inf) = {m.K_inf:.6g} N/m; modes " + ", ".join(f"{p:.4g}" for p in m.poles())
                       + " rad/s", 88))]
    else:
        from stability.characteristic import WearLoopBatch
        p = np.ravel(WearLoopBatch(m, 100.0).physical_poles())      # speed-independent [rad/s]
        up = p[p.imag >= 0]
        up = up[np.argsort(np.abs(up))]
        vehicle = [f"vehicle: the {m.kind} model's {m.m} x {m.m} contact stiffness K(lambda)",
                   f"         ({theory_page('general-loop')},", f"         {theory_page('tracks')})"]
        vehicle += ["  " + part for part in textwrap.wrap(
            "modes of K: " + ", ".join(f"{abs(x) / (2 * math.pi):.4g} Hz "
                                       f"(zeta {-x.real / max(abs(x), 1e-300):.3g})" for x in up), 88)]
    lengths = np.ravel(m.patch_length).astype(float)
    if float(np.max(lengths)) > 0:
        patch = [f"contact patch: 2a = {', '.join(f'{x:g}' for x in lengths)} m, {m.patch_pressure} pressure "
                 f"({theory_page('patch')}),",
                 "               the same symmetric window for the force and the wear"]
    else:
        patch = ["contact patch: none (point contact)"]
    words = {"veen": "Veen's local abrasive law (eq. 3.7, linearised eq. 3.21)",
             "sueoka": f"Sueoka's global law (App. C, {theory_page('wear-laws')})",
             "combined": f"Veen's and Sueoka's laws combined ({theory_page('wear-laws')})"}
    law = ["wear law: " + "; ".join(words.get(w, w) for w in dict.fromkeys(m.wear_laws))]
    if getattr(m, "uniform_wear", None) is not None:
        law[0] += f", tread life {float(np.max(m.uniform_wear)):g} mm/1000 km"
    return vehicle + patch + law


def _tracks_lines(m) -> list:
    """The wear tracks of a model: radius, kappa, Cwear and wear law per track (track 1 first)."""
    equation = "  characteristic equation: " + (
        "det(e^(2 pi s) I - M(s)) = 0, M = I - diag(kappa) F K(Omega s) F" if m.equal_radii else
        "det(I - M(s) E(s)) = 0, E = diag(e^(-2 pi rho_i s)) (radii differ)")
    if m.m == 1:                 # its radius, kappa, Cwear and law are on the lines above
        return [f"1 wear track ({theory_page('tracks')}):", equation]
    lines = [f"{m.m} wear tracks ({theory_page('tracks')}), track 1 first:", "",
             f"  {'track':<6} {'radius [m]':>11} {'kappa [m/N]':>13} {'Cwear [-]':>11}  wear law"]
    laws = m.wear_laws
    radii, kappa, cwear = (np.ravel(x).astype(float) for x in (m.radii, m.kappa, m.cwear))
    for i in range(m.m):
        lines.append(f"  {i + 1:<6d} {radii[i]:>11.6g} {kappa[i]:>13.6g} {cwear[i]:>11.6g}  "
                     f"{laws[i] if i < len(laws) else laws[0]}")
    return lines + [equation]


def _per_track(x, fmt: str) -> str:
    """A per-track quantity as one value (one track) or a comma-separated list, track 1 first."""
    return ", ".join(format(float(v), fmt) for v in np.ravel(x))


def _parameter_lines(m) -> list:
    """The parameter table: every number the model was built from, with units and meaning."""
    lines = [f"  {'symbol':<12} {'value':>14}  {'unit':<9} meaning"]
    long_ = []
    for k, v in m.parameters().items():
        if k in MF_KEYS or k in ("name", "m", "radii", "kappa_tracks"):
            continue
        desc = SPECS[k].description if k in SPECS else ""
        if isinstance(v, (int, float)) and not isinstance(v, bool):
            lines.append(f"  {k:<12} {v:>14.6g}  {unit_of(k):<9} {desc}".rstrip())
        else:
            long_.append((k, str(v)))
    for k, txt in long_:
        for j, part in enumerate(textwrap.wrap(txt, 70)):
            lines.append(f"  {k if j == 0 else '':<12} {part}")
    if getattr(m, "entered_as_K", False):
        lines.append(f"  {'K':<12} {'(above)':>14}  {'N/m':<9} dynamic contact stiffness")
    return lines


def _title_page(fig, data: ReportData):
    m = data.model
    fig.text(0.07, 0.95, "Polygonal tyre wear: stability report", size=18, weight="bold", va="top")
    fig.text(0.07, 0.915, f"{m.kind} model, {law_title(m)}, parameter set '{m.name}'", size=12,
             va="top")
    from stability.calibration import GROWTH_DEFINITION, wear_rate_text, wear_rate_warning
    lines = list(data.provenance) or [f"parameters: '{m.name}' (given as a model)"]
    lines += [f"package polywear {__version__}, {_dt.date.today().isoformat()}",
              f"speed range {data.map.velocities[0]:g}..{data.map.velocities[-1]:g} km/h, "
              f"spot numbers 1..{int(data.map.k[-1])}",
              f"Cwear = {_per_track(m.cwear, '.6g')} (eq. 3.22), kappa = {_per_track(m.kappa, '.6g')} m/N, "
              f"Fn0 = {_per_track(m.Fn0, '.1f')} N",
              (f"belt frequency fn = {float(m.fn):.3f} Hz (eq. 4.4)" if getattr(m, "has_belt", False) else
               f"highest modal frequency |p|/(2 pi) = {float(m.fn):.3f} Hz")]
    lines += _tracks_lines(m) + [""]
    lines += _loop_lines(m)
    lines += textwrap.wrap(wear_rate_text(m), 92)
    warn = wear_rate_warning(m)
    if warn:
        lines += textwrap.wrap("WARNING: " + warn, 92)
    lines += textwrap.wrap(GROWTH_DEFINITION, 92)
    if hasattr(m, "single_mass_estimates"):          # the quarter car's three masses
        f = m.modal_frequencies()
        est = m.single_mass_estimates()
        lines.append("modal frequencies of the 3-mass system: " + ", ".join(f"{x:.3f}" for x in f) + " Hz")
        lines.append("single-mass estimates: " + ", ".join(f"{k} {float(v):.3f} Hz" for k, v in est.items()))
    mf = getattr(m, "mf", None)
    if mf is not None:
        coef = ", ".join(f"{k} {v:g}" for k, v in mf.coefficients().items())
        lines += ["", f"Magic Formula ({mf.variant} form):"]
        if getattr(mf, "source", ""):
            lines[-1] = (f"Magic Formula from the property file '{mf.source}', FITTYP {mf.fittyp} "
                         f"({mf.variant} form), coefficients used:")
        lines += ["  " + part for part in textwrap.wrap(coef, 92)]
    lines += ["", "parameters (shipped sets: Veen 2007, Tables 3.1/3.2, App. E, and",
              f"{theory_page('tracks')}; changes: first line):", ""]
    lines += _parameter_lines(m)
    lines += ["", "Reading: Im s of a root = number of spots (on track 1); growth per revolution = "
              "e^(2 pi Re s) - 1.",
              "Roots are certified (a disc of radius < |Re s| proven to hold exactly one root); the",
              "list is proven complete (Rouche's theorem on every unit strip); the encirclement count",
              "comes from the argument principle on a closed contour, independently of the roots."]
    if m.m > 1:                  # one track: a band has no mode across tracks to read
        lines += ["The mode of a band (its peak) is v with M v = e^(2 pi s) v, v_1 = 1: |v_i| is",
                  "track i's amplitude against track 1, arg v_i its shift along the circumference."]
    return _text_page(fig, lines, top=0.88, size=8)


def _bands_lines(mp):
    """The band table of :meth:`StabilityMap.bands_table`, as lines; its notes below the rows
    (the growth measures' definition, the wear rate) wrapped to the page's width."""
    out = []
    for line in mp.bands_table().splitlines():
        out += textwrap.wrap(line, TABLE_COLUMNS) if len(line) > TABLE_COLUMNS and "  " not in line.strip() \
            else [line]
    return out


def _map_page(fig, data: ReportData):
    """The stability chart and the band table; returns the table's continuation pages."""
    ax = fig.add_axes([0.1, 0.55, 0.85, 0.4])
    data.map.plot(ax=ax)
    m = data.model
    ax.set_title(f"Stability map: {m.kind} model, {law_title(m)}, Cwear = {_per_track(m.cwear, '.4g')}",
                 size=10)
    bands = _bands_lines(data.map)
    wide = max((len(x) for x in bands), default=0) > 110      # the mode columns of several tracks
    lines = ["Unstable bands (edges located to 1e-7 km/h; < or >: continues past the range)", ""]
    lines += bands
    fails = data.map.failed_velocities
    lines += ["", f"speeds failing the completeness check: {len(fails)}; uncertified roots: "
                  f"{data.map.uncertified}"]
    if fails:
        lines += textwrap.wrap(f"first failed speed {fails[0]:g} km/h: "
                               + "; ".join(str(f) for f in data.map.failures[fails[0]]), 120)
    return _text_page(fig, lines, top=0.47, size=5.5 if wide else 8, repeat=bands[:2],
                      continued=f"Unstable bands ({data.model.kind} model, continued)")


def mode_lines(model, mp) -> list:
    """One line per band with other tracks to compare: k, branch, peak speed, ratio and phase per
    track, the words, the spots' offset along the circumference.

    Parameters
    ----------
    model : model
        The model.
    mp : StabilityMap
        Its map.

    Returns
    -------
    list of str
        Phases in deg, spot offsets r*arg(v_i)/k along the circumference in mm (none for one
        track: there is no other track to compare with).
    """
    out = []
    radii = np.ravel(model.radii)
    for b in mp.bands:
        if b.k < 1 or len(b.mode["ratio"]) < 2:
            continue
        parts = []
        for i in range(1, len(b.mode["ratio"])):
            ph = b.mode["phase_deg"][i]
            off = radii[i] * math.radians(ph) / b.k * 1e3
            parts.append(f"track {i + 1}: {b.mode['ratio'][i]:.3g} at {ph:+.1f} deg ({off:+.1f} mm)")
        out.append(f"k {b.k:2d} br {b.branch_index} at {b.v_max_growth:8.3f} km/h: {b.mode['label']:<9} "
                   + "; ".join(parts))
    return out


def _phasor(ax, b):
    """Track i's polygon against track 1's as a phasor |v_i| e^(j arg v_i)."""
    from matplotlib.patches import Circle
    colours = ["k", "tab:red", "tab:blue", "tab:green", "tab:orange"]
    ax.add_patch(Circle((0, 0), 1.0, fill=False, lw=0.4, ls=":", color="0.5"))
    rmax = max(1.0, max(b.mode["ratio"]))
    for i, (q, ph) in enumerate(zip(b.mode["ratio"], b.mode["phase_deg"])):
        ph = math.radians(ph)
        # track 1 thick underneath, the others thinner on top: aligned arrows stay visible
        ax.annotate("", xy=(q * math.cos(ph), q * math.sin(ph)), xytext=(0, 0),
                    arrowprops=dict(arrowstyle="->", color=colours[i % len(colours)],
                                    lw=2.4 if i == 0 else 1.0))
        ax.text(1.12 * q * math.cos(ph), 1.12 * q * math.sin(ph) + 0.18 * rmax * i, str(i + 1), size=6,
                color=colours[i % len(colours)], ha="center", va="center")
    lim = 1.25 * rmax
    ax.set_xlim(-lim, lim)
    ax.set_ylim(-lim, lim)
    ax.set_aspect("equal")
    ax.axhline(0, lw=0.3, color="0.7")
    ax.axvline(0, lw=0.3, color="0.7")
    ax.set_xticks([])
    ax.set_yticks([])
    ax.set_title(f"k = {b.k}, br {b.branch_index}, {b.v_max_growth:.1f} km/h\n{b.mode['label']}, "
                 f"track 2 at {b.mode['phase_deg'][1]:+.0f} deg", size=6)


def _mode_pages(data: ReportData) -> list:
    """The mode-shape pages: phasors of every band at its peak, then the words and the table.

    Only bands with another track to compare with have a phasor (none for one track).
    """
    from matplotlib.figure import Figure
    bands = [b for b in data.map.bands if b.k >= 1 and len(b.mode["ratio"]) > 1]
    figs = []
    for start in range(0, len(bands), PHASORS_PER_PAGE):
        fig = Figure(figsize=A4)
        fig.text(0.07, 0.97, "Mode shapes at the band peaks: track i's polygon against track 1's",
                 size=11, weight="bold", va="top")
        fig.text(0.07, 0.945, "arrow i: amplitude ratio |v_i| (dotted circle: 1) and phase arg v_i "
                 "(anticlockwise, deg) of track i; track 1 = 1 at 0 deg", size=7, va="top")
        for n, b in enumerate(bands[start:start + PHASORS_PER_PAGE]):
            r_, c_ = divmod(n, 4)
            _phasor(fig.add_axes([0.07 + c_ * 0.225, 0.74 - r_ * 0.17, 0.19, 0.14]), b)
        figs.append(fig)
    if bands:
        fig = Figure(figsize=A4)
        words = sorted({b.mode["label"].split()[0] for b in bands})
        lines = ["What the modes mean:", ""] + ["  " + MODE_WORDS.get(w, w) for w in words]
        lines += ["", "The spots on track i sit r*arg(v_i)/k further along the circumference than on "
                  "track 1 (in mm below).", "", *mode_lines(data.model, data.map)]
        figs += [fig, *_text_page(fig, lines, size=6.5)]
    return figs


def _speed_page(fig, data: ReportData, v):
    gs = fig.add_gridspec(3, 2, left=0.1, right=0.96, top=0.91, bottom=0.05, hspace=0.45, wspace=0.35)
    data.roots[v].plot(ax=fig.add_subplot(gs[0, 0]))
    loc = data.loci[v]
    loc.plot_thesis(fig.add_subplot(gs[0, 1]))
    loc.plot_normalised(fig.add_subplot(gs[1, 0]))
    loc.plot_phase(fig.add_subplot(gs[1, 1]))
    sim = data.sims[v]
    sim.plot_contour(fig.add_subplot(gs[2, 0], projection="polar"))
    sim.plot_history(fig.add_subplot(gs[2, 1]))
    for ax in fig.axes:
        ax.title.set_size(8)
        ax.xaxis.label.set_size(7)
        ax.yaxis.label.set_size(7)
        ax.tick_params(labelsize=7)
    fig.suptitle(_speed_title(data, v), size=9)


def _initiation_words(init) -> str:
    """The initiation in words: "tyre initiation 1 cm x 1 mm", "... 1 cm x 3.75 um"."""
    if init.profile is not None:
        return f"{init.source} initiation (a measured profile)"
    h = float(init.height)
    hh = f"{h * 1e3:.3g} mm" if abs(h) >= 1e-4 else f"{h * 1e6:.3g} um"
    return f"{init.source} initiation {float(init.length) * 100:.3g} cm x {hh}"


def _speed_title(data: ReportData, v) -> str:
    """The speed page's title: what grows by the cross-check's linear run, beside the amplitude.

    The fastest-growing spot number is the cross-check's (the exactly linear run, whose
    rates are the roots'), so this page and the cross-check page cannot disagree.
    """
    loc, sim = data.loci[v], data.sims[v]
    cross = next(c for c in data.cross if c.speed == float(v))
    g = cross.simulated_growth
    k = max(g, key=g.get) if g else 0
    if not k:
        grows = "no growth measured"
    elif g[k] > 0:
        grows = f"fastest-growing {spot_words(k)} ({g[k]:+.3g}/rev, linear run = roots)"
    else:
        grows = f"no spot number grows (slowest decay: {spot_words(k)}, {g[k]:+.3g}/rev)"
    amp = (f"largest amplitude {spot_words(sim.spots)}" if sim.has_pattern else "no spot pattern")
    return (f"{data.model.kind} model, {law_title(data.model)}, at {v:g} km/h\nroots, encirclement "
            f"(winding {loc.winding}); {grows}\nsimulated wear (linear, clipped, "
            f"{_initiation_words(sim.initiation)}, {DETAIL_DURATION:g} s): {amp}")


def _cross_lines(data: ReportData):
    out = [f"{'speed km/h':>10}  {'unstable k (roots)':<20} {'winding':>7}  "
           f"{'unstable k (simulation)':<24} verdict"]
    for c in data.cross:
        out.append(f"{c.speed:>10.3f}  {str(c.from_roots):<20} {c.winding:>7}  "
                   f"{str(c.from_simulation):<24} {c.verdict}")
    return out


def _cross_page(fig, data: ReportData):
    lines = ["Cross-check: unstable spot numbers by three independent methods", "",
             "roots: certified characteristic roots with Re s > 0 (k = 1..kmax), fastest branch first;",
             "winding: counter-clockwise winding of det A on the closed right-half contour",
             "         (= number of unstable roots, conjugates counted: 2 per unstable root);",
             f"simulation: exactly linear model (no clipping, no initiation), {CROSS_CHECK_DURATION:g} s, "
             "seeded in every harmonic",
             "            on every track, mechanics settled; each harmonic's branches fitted from",
             "            a(rev + 1) = M_k a(rev) (growth = |eigenvalue| - 1, mode = its eigenvector).",
             "agree: every branch's sign as its root's, and the winding the roots' count.", ""]
    lines += _cross_lines(data)
    lines += [""] + [f"{c.speed:g} km/h ({c.duration:g} s): {c.verdict}; {c.deviation()}" for c in data.cross]
    lines += ["", "simulated growth per revolution of each harmonic (fastest branch) [1e-6]:"]
    for c in data.cross:
        g = ", ".join(f"{k}:{1e6 * v:+.2f}" for k, v in c.simulated_growth.items())
        lines.append(f"  {c.speed:g} km/h:")
        lines += ["      " + w for w in textwrap.wrap(g, 90)]
    for c in data.cross:
        m = c.phase_roots.shape[2]
        which = "" if m == 1 else ("phase of track 2" if m == 2 else f"phases of tracks 2..{m}")
        lines += ["", f"{c.speed:g} km/h:  k  br  growth/rev roots   simulated   rel. diff   "
                  + (which + " roots / simulated [deg]" if which else "")]
        for n, k in enumerate(c.k):
            for j in range(c.growth_roots.shape[1]):
                pairs = zip(c.phase_roots[n, j, 1:], c.phase_sim[n, j, 1:])
                ph = "; ".join(f"{round_phase(a, 2):+7.2f} / {round_phase(b, 2):+7.2f}" for a, b in pairs)
                lines.append(f"{'':>12}{int(k):3d} {j + 1:3d}  {c.growth_roots[n, j]:+12.4e} "
                             f"{c.growth_sim[n, j]:+12.4e} {c.growth_error[n, j]:10.2e}   {ph}".rstrip())
    return _text_page(fig, lines, top=PAGE_TOP, size=6.5,
                      continued=f"Cross-check ({data.model.kind} model, continued)")


def _study_lines(data: ReportData):
    out = [f"{'parameter':<10} {'value':>12} {'rel. mean wear':>15} {'spots eq.5.1':>13} "
           f"{'fastest-growing':>15} {'largest amp.':>12}"]
    for st in data.study:
        unit = unit_of(st.parameter)
        ref = st.reference
        out.append(f"{st.parameter:<10} {ref['value']:>12.5g} {1.0:>15.4f} "
                   f"{ref['spots_eq51']:>13.3f} {ref['fastest_growing_spots']:>15d} "
                   f"{ref['dominant_harmonic']:>12d}   reference [{unit}]")
        for r in st.rows:
            out.append(f"{'':<10} {r.value:>12.5g} {r.relative_mean_wear:>15.4f} {r.spots_eq51:>13.3f} "
                       f"{r.fastest_growing:>15d} {r.dominant_harmonic:>12d}")
    return out


def _band_study_lines(data: ReportData):
    out = [f"{'parameter':<10} {'value':>12} {'factor':>6}  {'bands':>5}  fastest band: {'k':>3} {'br':>3} "
           f"{'peak growth/rev':>15} {'at km/h':>9}  mode"]
    for r in data.study:
        name = "reference" if r["name"] is None else r["name"]
        val = "" if r["value"] is None else f"{r['value']:.5g}"
        fac = "" if r["factor"] is None else f"{r['factor']:g}"
        if r["k"] is None:
            best = f"{'-':>17} {'-':>3} {'-':>15} {'-':>9}  -"
        else:
            best = (f"{r['k']:>17d} {r['branch']:>3d} {r['peak_growth_per_rev']:15.4e} "
                    f"{r['v_peak_kmh']:9.3f}  {r['mode']}")
        out.append(f"{name:<10} {val:>12} {fac:>6}  {r['bands']:>5}  {best}"
                   + ("" if r["converged"] else "  (map not converged)"))
    return out


def _study_page(fig, data: ReportData):
    if has_chapter5_study(data.model):
        lines = [f"Parameter study (thesis chapter 5): 112 km/h, {_initiation_words(data.initiation)},",
                 "each parameter at 0.8x and 1.2x its reference (toe 0 and -2.5 deg, camber -1 and "
                 "-2.5 deg);",
                 "result: mean wear over the last revolution relative to the reference run;",
                 "fastest-growing: the spot number with the largest growth per revolution (certified",
                 "roots at 112 km/h, as on the cross-check page); largest amp.: the harmonic of the",
                 "largest simulated wear (after the bump mostly its forced response, not what grows).",
                 ""]
        table = _study_lines(data)
    else:
        v = data.map.velocities
        from stability.tracks import model_title
        lines = [f"Parameter study ({model_title(data.model)}): each parameter at "
                 + " and ".join(f"{f:g}x" for f in STUDY_FACTORS) + " of its value, from the exact bands",
                 f"of the stability map {v[0]:g}..{v[-1]:g} km/h (several tracks compare the certified "
                 "bands, branch and mode;", "the chapter-5 study of one track compares simulated wear).", ""]
        table = _band_study_lines(data)
    lines += table
    return _text_page(fig, lines, top=PAGE_TOP, size=8 if has_chapter5_study(data.model) else 7,
                      repeat=table[:1], continued=f"Parameter study ({data.model.kind} model, continued)")


def build_report(models, path: str | os.PathLike, vmin: float = 10.0, vmax: float = 130.0,
                 speeds: Sequence[float] | str = PEAK,
                 study: bool = False, dv: float = 0.1, kmax: int = 15, study_duration: float = 100.0,
                 progress: bool | None = None, provenance: Sequence = (),
                 force: bool = False, initiation: Initiation | None = None) -> list:
    """Write the PDF report for one model or a list of models; return the ReportData list.

    Parameters
    ----------
    models : model or list of models
        Any models with scalar parameters (one track or several).
    path : str or Path
        Output file (.pdf); its folder must exist.  Written whole or not at all.
    vmin, vmax, dv : float
        Speed range and grid of the stability map [km/h].
    speeds : sequence of float or "peak"
        Speeds [km/h] for the roots, loci, simulations and cross-check pages (none: the
        map alone; several tracks of unequal radii take none); by default (:data:`PEAK`)
        each model's fastest band's peak (:func:`peak_speed`), where the spots grow.
    study : bool
        Add the parameter-study page (thesis chapter 5 for one track, the map's bands for
        several tracks).
    kmax : int
        Highest spot number [-].
    study_duration : float
        Simulated time per study run [s] (the thesis uses 100 s).
    progress : bool, optional
        Progress on stderr (default: when stderr is a terminal).
    provenance : sequence of str, or one such sequence per model
        Where the parameters came from (the commands' first output lines), printed
        first on the title page.
    force : bool
        Go on even when the report is estimated above the budget (:func:`report_work`).
    initiation : Initiation, optional
        The simulations' initiation; default each model's own (:meth:`simulate.Initiation.for_model`).

    Returns
    -------
    list of ReportData
        One per model.

    Raises
    ------
    ParameterError
        An unusable output path, invalid map arguments (named ``vmin``, ``vmax``, ``dv``,
        ``kmax``), no speed, or a speed outside the models' range (``speeds``).
    WorkBudgetError
        The report is estimated above the budget and not ``force``.
    ContactLossError
        A simulation of the report lost contact (nothing is written).
    """
    if not isinstance(models, (list, tuple)):
        models = [models]
    check_output_path(path, (".pdf",), "report")
    check_sweep_arguments(vmin, vmax, dv, kmax)
    speeds = check_speeds(speeds)
    for m in models:
        check_detail_model(m, speeds)
        if study:
            check_study(m)
    check_work(report_work(models, vmin, vmax, dv, kmax, speeds, study, study_duration), force)
    bar = Progress(sum(_steps(1, _priced(speeds, m), study, m) for m in models) + len(models),
                   "report", enabled=progress)
    try:
        data = [compute_report(m, vmin, vmax, speeds, study, dv, kmax, study_duration, bar=bar,
                               force=True, initiation=initiation)
                for m in models]                                   # the whole report was checked
        per_model = [list(p) for p in provenance] if provenance and not isinstance(
            provenance[0], str) else [list(provenance)] * len(data)
        for d, lines in zip(data, per_model):
            d.provenance = lines
        import matplotlib
        from matplotlib.backends.backend_pdf import PdfPages
        from matplotlib.figure import Figure      # no pyplot: the caller's backend is left alone

        with atomic_path(path) as tmp, matplotlib.rc_context({"pdf.fonttype": 3}):
            with PdfPages(tmp) as pdf:
                info = pdf.infodict()
                info["Title"] = "Polygonal tyre wear: stability report"
                info["Subject"] = ", ".join(f"{d.model.kind} model '{d.model.name}'" for d in data) + \
                    f"; {vmin:g}-{vmax:g} km/h; speeds " + "; ".join(
                        ", ".join(f"{v:g}" for v in d.speeds) or "none" for d in data) + " km/h"
                info["Author"] = f"polywear {__version__}"
                info["CreationDate"] = _dt.datetime.now(_dt.timezone.utc)
                for d in data:
                    pages = [_title_page, _map_page, _mode_pages]
                    pages += [lambda f, d, v=v: _speed_page(f, d, v) for v in d.speeds]
                    pages += ([_cross_page] if d.speeds else []) + ([_study_page] if study else [])
                    for draw in pages:
                        if draw is _mode_pages:          # whole pages of phasors (none for one track)
                            for page in _mode_pages(d):
                                pdf.savefig(page)
                            continue
                        fig = Figure(figsize=A4)
                        more = draw(fig, d) or []       # continuation pages of long tables
                        for page in [fig, *more]:
                            pdf.savefig(page)
                    bar.update(1)
    finally:
        bar.close()
    return data
