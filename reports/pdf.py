"""The PDF stability report: which spot numbers grow at which speeds, how fast, how sure.

Pages (A4 portrait, one topic each), for every model in the report:

1. title: model, parameter table with units and source, Cwear, natural frequencies,
   package version, date;
2. the stability chart (Sueoka's chart regenerated) and the table of unstable bands
   (exact edges, peak growth per revolution and per 1000 km);
3. for each requested speed: the roots in the s-plane, the encirclement locus
   (thesis view and normalised view) with its count, the simulated wear contour and
   wear against time;
4. the cross-check: for each speed, the unstable k from the roots, from the
   encirclement count and from the simulated harmonic growth, side by side, with
   a verdict;
5. (``study=True``) the parameter study table in the form of thesis chapter 5.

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
from simulate.study import parameter_study
from stability import __version__
from stability.budget import REPORT_PAGES_S, Work, check_work, locus_work, map_work, total
from stability.docpages import theory_page
from stability.errors import ParameterError
from stability.locus import encirclement_locus
from stability.output import atomic_path, check_output_path
from stability.parameters import DETAIL_SPEED, MODEL_KEYS, SPECS, check_speed
from stability.progress import Progress
from stability.sweep import check_sweep_arguments, stability_map

if TYPE_CHECKING:
    from stability.locus import Locus
    from stability.models import QuarterCarModel, TyreModel

A4 = (8.27, 11.69)
CROSS_CHECK_DURATION = 30.0      # s of exactly linear simulation per speed
STUDY_ANGLES = {"alpha": [0.0, -2.5], "gamma": [-1.0, -2.5]}


@dataclass
class CrossCheck:
    """Unstable spot numbers at one speed by three independent methods (:theory:`wear-loop, outputs`).

    Attributes
    ----------
    speed : float
        Forward speed [km/h].
    from_roots : list of int
        Spot numbers k [-] whose certified chain root has Re s_k > 0.
    winding : int
        Winding number of det A(j*omega) around the origin [-] (= rhp_total).
    rhp_upper : int
        Roots with Re s > 0 and 0 < Im s < kmax + 0.5 from the locus [-].
    from_simulation : list of int
        Spot numbers whose simulated harmonic grows [-].
    simulated_growth : dict of int to float
        k -> fitted growth per revolution of harmonic k [-] (e^(2*pi*Re s_k) - 1 in theory).
    """

    speed: float
    from_roots: list
    winding: int
    rhp_upper: int
    from_simulation: list
    simulated_growth: dict = field(default_factory=dict)   # k -> growth per revolution

    @property
    def agree(self) -> bool:
        """True when roots, simulation and winding (= 2 x unstable roots) agree."""
        return (self.from_roots == self.from_simulation
                and self.winding == 2 * len(self.from_roots) and self.rhp_upper == len(self.from_roots))

    @property
    def verdict(self) -> str:
        """"agree", or "DISAGREE: " and what differs."""
        if self.agree:
            return "agree"
        why = []
        if self.winding != 2 * len(self.from_roots):
            why.append(f"winding {self.winding} != 2 x {len(self.from_roots)} unstable roots")
        if self.from_simulation != self.from_roots:
            why.append(f"simulation {self.from_simulation} != roots {self.from_roots}")
        return "DISAGREE: " + "; ".join(why)


@dataclass
class ReportData:
    """Everything a report shows, computed before anything is drawn.

    Attributes
    ----------
    model : TyreModel or QuarterCarModel
        The model.
    map : StabilityMap
        The speed sweep with the unstable bands [km/h].
    speeds : list of float
        Detail speeds [km/h].
    roots : dict of float to RootSet
        Speed [km/h] -> certified roots (s [1/rad], Im s = spots per revolution).
    loci : dict of float to Locus
        Speed [km/h] -> encirclement locus.
    sims : dict of float to SimulationResult
        Speed [km/h] -> the 100 s simulation with the default initiation.
    cross : list of CrossCheck
        One per speed.
    study : list of ParameterStudy or None
        The chapter-5 study, if asked for.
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


def _law(m) -> str:
    """"Veen's law" or "Sueoka's law": the wear law, for titles."""
    return "Sueoka's law" if getattr(m, "wear_law", "veen") == "sueoka" else "Veen's law"


def cross_check(model: TyreModel | QuarterCarModel, speed: float, kmax: int = 15,
                duration: float = CROSS_CHECK_DURATION, locus: Locus | None = None,
                force: bool = False) -> CrossCheck:
    """Roots, winding and simulated harmonic growth at one speed (:theory:`wear-loop, outputs`).

    The simulation is the exactly linear model (no clipping, no initiation) started
    from a small seed (1 µm) in every harmonic 1..kmax; a harmonic is unstable where
    its fitted growth per revolution is positive.

    Parameters
    ----------
    model : TyreModel or QuarterCarModel
        Scalar parameters.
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
        Invalid speed or model (from the locus or the simulation).
    WorkBudgetError
        The locus or the simulation is estimated above the budget and not ``force``.
    ContactLossError
        The seeded simulation lost contact.
    """
    loc = locus if locus is not None else encirclement_locus(model, speed, omega_max=kmax + 0.5,
                                                             force=force)
    r = loc.roots
    N = 4096
    th = 2 * math.pi * np.arange(N) / N
    seed = 1e-6 * sum(np.cos(k * th + 0.7 * k) for k in range(1, kmax + 1))
    sim = simulate(model, speed, duration, clip=False, initiation=Initiation(height=0.0),
                   seed_wear=seed, kmax=kmax, samples_per_rev=N, force=force)
    g = sim.harmonic_growth()
    roots_k = [int(k) for k in range(1, kmax + 1) if r.unstable[k]]
    sim_k = [int(k) for k in range(1, kmax + 1) if g[k] > 0]
    return CrossCheck(speed=float(speed), from_roots=roots_k, winding=loc.winding,
                      rhp_upper=loc.rhp_upper, from_simulation=sim_k,
                      simulated_growth={int(k): float(g[k]) for k in range(1, kmax + 1)})


def check_speeds(speeds) -> list:
    """Check the report's detail speeds.

    Parameters
    ----------
    speeds : sequence of float
        Speeds [km/h].

    Returns
    -------
    list of float
        The speeds [km/h].

    Raises
    ------
    ParameterError
        No speed, or a speed outside the models' range (``name`` ``"speeds"``).
    """
    try:
        speeds = [float(v) for v in speeds]
    except (TypeError, ValueError):
        raise ParameterError(f"speeds = {speeds!r} must be numbers [km/h]", name="speeds") from None
    if not speeds:
        raise ParameterError("speeds must name at least one speed [km/h]", name="speeds")
    for v in speeds:
        check_speed(v, "speeds")
    return speeds


def report_work(models, vmin: float, vmax: float, dv: float, kmax: int, speeds: Sequence[float],
                study: bool, study_duration: float = 100.0):
    """The work of a report: per model a map, and per speed roots, locus and two simulations.

    Parameters
    ----------
    models : list of TyreModel, QuarterCarModel or VehicleModel
        The report's models.
    vmin, vmax, dv : float
        Speed range and grid of the maps [km/h] (checked).
    kmax : int
        Highest spot number [-].
    speeds : sequence of float
        Detail speeds [km/h] (checked).
    study : bool
        With the chapter-5 study.
    study_duration : float
        Simulated time per study run [s].

    Returns
    -------
    stability.budget.Work
        The sum of the parts (:mod:`stability.budget`), naming ``dv``, ``kmax`` and ``speeds``.
    """
    parts = []
    for m in models:
        parts.append(map_work(m, vmin, vmax, dv, kmax))
        parts.append(Work(seconds=REPORT_PAGES_S, what="pages"))
        for v in speeds:
            parts.append(locus_work(kmax + 0.5))
            parts.append(simulation_work(m, v, 100.0))
            parts.append(simulation_work(m, v, CROSS_CHECK_DURATION, 4096, kmax))
        if study:
            runs = 2 * len(m.study_parameters) + sum(len(v) for v in STUDY_ANGLES.values())
            # one run per value; the reference run is shared with the 112 km/h page
            parts += [simulation_work(m, 112.0, study_duration)] * (runs + 1)
    return total(parts, f"the report of {len(models)} model(s) (dv = {dv:g} km/h, kmax = {kmax}, "
                        f"{len(speeds)} speeds" + (", study" if study else "") + ")",
                 ("dv", "kmax", "speeds"))


def compute_report(model: TyreModel | QuarterCarModel, vmin: float, vmax: float,
                   speeds: Sequence[float] = (DETAIL_SPEED,),
                   study: bool = False, dv: float = 0.1, kmax: int = 15,
                   study_duration: float = 100.0, progress: bool | None = None,
                   bar: Progress | None = None, force: bool = False) -> ReportData:
    """All numbers of one model's report (compute first, draw second).

    Parameters
    ----------
    model : TyreModel or QuarterCarModel
        Scalar parameters.
    vmin, vmax : float
        Speed range of the stability map [km/h].
    speeds : sequence of float
        Detail speeds [km/h].
    study : bool
        Run the chapter-5 parameter study (0.8x and 1.2x, toe and camber values).
    dv : float
        Grid step of the map [km/h].
    kmax : int
        Highest spot number [-].
    study_duration : float
        Simulated time per study run [s].
    progress : bool, optional
        Progress bar on stderr (default: when stderr is a terminal); ignored with ``bar``.
    bar : Progress, optional
        A shared progress bar (a multi-model report); not closed here.
    force : bool
        Go on even when the report is estimated above the budget (:func:`report_work`).

    Returns
    -------
    ReportData

    Raises
    ------
    ParameterError
        Invalid speeds, map arguments or model.
    WorkBudgetError
        The report is estimated above the budget and not ``force``.
    ContactLossError
        A simulation lost contact.
    """
    speeds = check_speeds(speeds)
    check_sweep_arguments(vmin, vmax, dv, kmax)
    check_work(report_work([model], vmin, vmax, dv, kmax, speeds, study, study_duration), force)
    own_bar = bar is None
    if own_bar:
        bar = Progress(_steps(1, speeds, study, model), "report", enabled=progress)
    # the whole report was checked above: each part goes on (force=True)
    mp = stability_map(model, vmin, vmax, dv=dv, kmax=kmax, progress=False, force=True)
    bar.update(1)
    roots, loci, sims, cross = {}, {}, {}, []
    for v in speeds:
        loci[v] = encirclement_locus(model, v, omega_max=kmax + 0.5, force=True)   # roots, contour
        roots[v] = loci[v].roots
        sims[v] = simulate(model, v, 100.0, force=True)
        cross.append(cross_check(model, v, kmax=kmax, locus=loci[v], force=True))
        bar.update(1)
    rows = None
    if study:
        rows = []
        # every study's reference is the same run (112 km/h, the default initiation): once
        ref = sims.get(112.0) if study_duration == 100.0 else None
        ref = ref if ref is not None else simulate(model, 112.0, study_duration, force=True)
        for name in model.study_parameters:
            rows.append(parameter_study(model, name, factors=[0.8, 1.2], duration=study_duration,
                                        reference_run=ref, force=True))
            bar.update(1)
        for name, vals in STUDY_ANGLES.items():
            rows.append(parameter_study(model, name, values=vals, duration=study_duration,
                                        reference_run=ref, force=True))
            bar.update(1)
    if own_bar:
        bar.close()
    return ReportData(model=model, map=mp, speeds=list(speeds), roots=roots, loci=loci, sims=sims,
                      cross=cross, study=rows)


def _steps(nmodels, speeds, study, model):
    per = 1 + len(speeds) + (len(model.study_parameters) + len(STUDY_ANGLES) if study else 0)
    return nmodels * per


# ------------------------------------------------------------------ drawing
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
    """The vehicle, the contact patch and the wear law of the loop (:theory:`general-loop, patch, wear-laws`).

    Parameters
    ----------
    m : model
        Any model of the package.

    Returns
    -------
    list of str
    """
    if m.entered_as_K:
        num = ", ".join(f"{x:.6g}" for x in m.num)
        den = ", ".join(f"{x:.6g}" for x in m.den)
        vehicle = ["vehicle: K(lambda) [N/m], descending powers of lambda [rad/s]:",
                   *("  " + part for part in textwrap.wrap(f"numerator {num}", 88)),
                   *("  " + part for part in textwrap.wrap(f"denominator {den}", 88)),
                   *("  " + part for part in textwrap.wrap(
                       f"K(inf) = {m.K_inf:.6g} N/m; modes " + ", ".join(f"{p:.4g}" for p in m.poles())
                       + " rad/s", 88))]
    else:
        vehicle = [f"vehicle: the thesis' {m.kind} model, K = cr*(1 - cr*adj11/det M)",
                   f"         ({theory_page('general-loop')})"]
    if float(np.max(m.patch_length)) > 0:
        patch = [f"contact patch: 2a = {float(m.patch_length):g} m, {m.patch_pressure} pressure "
                 f"({theory_page('patch')}),",
                 "               the same symmetric window for the force and the wear"]
    else:
        patch = ["contact patch: none (point contact)"]
    if m.wear_law == "sueoka":
        how = (f"tread life {m.uniform_wear:g} mm/1000 km" if m.uniform_wear is not None
               else f"a_s = {m.a_s}, a_c = {m.a_c} per rad")
        law = [f"wear law: Sueoka's global law (App. C, {theory_page('wear-laws')}),", f"          {how}"]
    else:
        law = ["wear law: Veen's local abrasive law (eq. 3.7, linearised eq. 3.21)"]
    return vehicle + patch + law


def _title_page(fig, data: ReportData):
    m = data.model
    fig.text(0.07, 0.95, "Polygonal tyre wear: stability report", size=18, weight="bold", va="top")
    fig.text(0.07, 0.915, f"{m.kind} model, {_law(m)}, parameter set '{m.name}'", size=12,
             va="top")
    from stability.calibration import GROWTH_DEFINITION, wear_rate_text, wear_rate_warning
    lines = list(data.provenance) or [f"parameters: '{m.name}' (given as a model)"]
    lines += [f"package polywear {__version__}, {_dt.date.today().isoformat()}",
             f"speed range {data.map.velocities[0]:g}..{data.map.velocities[-1]:g} km/h, "
             f"spot numbers 1..{int(data.map.k[-1])}",
             f"Cwear = {float(m.cwear):.6g} (eq. 3.22), kappa = {float(m.kappa):.6g} m/N, "
             f"Fn0 = {float(m.Fn0):.1f} N",
             (f"belt frequency fn = {float(m.fn):.3f} Hz (eq. 4.4)" if m.has_belt else
              f"highest modal frequency |p|/(2 pi) = {float(m.fn):.3f} Hz")]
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
    lines += ["", "parameters (shipped sets: Veen 2007, Tables 3.1/3.2, App. E; changes: first line):",
              ""]
    lines.append(f"  {'symbol':<8} {'value':>14}  {'unit':<6} meaning")
    params = m.parameters()
    for k in MODEL_KEYS[m.kind]:
        sp = SPECS[k]
        lines.append(f"  {k:<8} {params[k]:>14.6g}  {sp.unit:<6} {sp.description}")
    if m.entered_as_K:
        lines.append(f"  {'K':<8} {'(above)':>14}  {'N/m':<6} dynamic contact stiffness")
    mf = ", ".join(f"{k} {v:g}" for k, v in m.mf.coefficients().items())
    lines += ["", f"Magic Formula ({m.mf.variant} form):"]
    if getattr(m.mf, "source", ""):
        lines[-1] = (f"Magic Formula from the property file '{m.mf.source}', FITTYP {m.mf.fittyp} "
                     f"({m.mf.variant} form), coefficients used:")
    lines += ["  " + part for part in textwrap.wrap(mf, 92)]
    lines += ["", "Reading: Im s of a root = number of spots; growth per revolution = e^(2 pi Re s) - 1.",
              "Roots are certified (a disc of radius < |Re s| proven to hold exactly one root); the",
              "list is proven complete (Rouche's theorem on every unit strip); the encirclement count",
              "comes from the argument principle on a closed contour, independently of the roots."]
    return _text_page(fig, lines, top=0.88)


def _bands_lines(mp):
    """The band table of :meth:`StabilityMap.bands_table`, as lines."""
    return mp.bands_table().splitlines()


def _map_page(fig, data: ReportData):
    """The stability chart and the band table; returns the table's continuation pages."""
    ax = fig.add_axes([0.1, 0.55, 0.85, 0.4])
    data.map.plot(ax=ax)
    ax.set_title(f"Stability map: {data.model.kind} model, {_law(data.model)}, "
                 f"Cwear = {float(data.model.cwear):.4g}", size=10)
    bands = _bands_lines(data.map)
    lines = ["Unstable bands (edges located to 1e-7 km/h; < or >: continues past the range)", ""]
    lines += bands
    fails = data.map.failed_velocities
    lines += ["", f"speeds failing the completeness check: {len(fails)}; uncertified roots: "
                  f"{data.map.uncertified}"]
    return _text_page(fig, lines, top=0.47, size=8, repeat=bands[:2],
                      continued=f"Unstable bands ({data.model.kind} model, continued)")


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


def _speed_title(data: ReportData, v) -> str:
    """The speed page's title: what grows by the cross-check's linear run, beside the amplitude.

    The fastest-growing spot number is the cross-check's (the exactly linear run, whose
    rates are the roots'), so this page and the cross-check page cannot disagree.
    """
    from simulate.simulator import spot_words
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
    return (f"{data.model.kind} model, {_law(data.model)}, at {v:g} km/h\nroots, encirclement "
            f"(winding {loc.winding}); {grows}\nsimulated wear (linear, clipped, tyre initiation "
            f"1 cm x 1 mm, 100 s): {amp}")


def _cross_lines(data: ReportData):
    out = [f"{'speed km/h':>10}  {'unstable k (roots)':<20} {'winding':>7}  "
           f"{'unstable k (simulation)':<24} verdict"]
    for c in data.cross:
        out.append(f"{c.speed:>10.3f}  {str(c.from_roots):<20} {c.winding:>7}  "
                   f"{str(c.from_simulation):<24} {c.verdict}")
    return out


def _cross_page(fig, data: ReportData):
    lines = ["Cross-check: unstable spot numbers by three independent methods", "",
             "roots: certified characteristic roots with Re s > 0 (k = 1..kmax);",
             "winding: counter-clockwise winding of det A on the closed right-half contour",
             "         (= number of unstable roots, conjugates counted: 2 per unstable k);",
             f"simulation: exactly linear model (no clipping, no initiation), {CROSS_CHECK_DURATION:g} s, "
             "seeded in every harmonic;",
             "            harmonics whose fitted growth per revolution is positive.", ""]
    lines += _cross_lines(data)
    lines += ["", "simulated growth per revolution of each harmonic [1e-6]:"]
    for c in data.cross:
        g = ", ".join(f"{k}:{1e6 * v:+.2f}" for k, v in c.simulated_growth.items())
        wrapped = textwrap.wrap(g, 90)
        lines.append(f"  {c.speed:g} km/h:")
        lines += ["      " + w for w in wrapped]
    return _text_page(fig, lines, top=PAGE_TOP, size=8,
                      continued=f"Cross-check ({data.model.kind} model, continued)")


def _study_lines(data: ReportData):
    out = [f"{'parameter':<10} {'value':>12} {'rel. mean wear':>15} {'spots eq.5.1':>13} "
           f"{'fastest-growing':>15} {'largest amp.':>12}"]
    for st in data.study:
        unit = SPECS[st.parameter].unit
        ref = st.reference
        out.append(f"{st.parameter:<10} {ref['value']:>12.5g} {1.0:>15.4f} "
                   f"{ref['spots_eq51']:>13.3f} {ref['fastest_growing_spots']:>15d} "
                   f"{ref['dominant_harmonic']:>12d}   reference [{unit}]")
        for r in st.rows:
            out.append(f"{'':<10} {r.value:>12.5g} {r.relative_mean_wear:>15.4f} {r.spots_eq51:>13.3f} "
                       f"{r.fastest_growing:>15d} {r.dominant_harmonic:>12d}")
    return out


def _study_page(fig, data: ReportData):
    lines = ["Parameter study (thesis chapter 5): 112 km/h, tyre initiation 1 cm x 1 mm,",
             "each parameter at 0.8x and 1.2x its reference (toe 0 and -2.5 deg, camber -1 and -2.5 deg);",
             "result: mean wear over the last revolution relative to the reference run;",
             "fastest-growing: the spot number with the largest growth per revolution (certified",
             "roots at 112 km/h, as on the cross-check page); largest amp.: the harmonic of the",
             "largest simulated wear (after the bump mostly its forced response, not what grows).",
             ""]
    table = _study_lines(data)
    lines += table
    return _text_page(fig, lines, top=PAGE_TOP, size=8, repeat=table[:1],
                      continued=f"Parameter study ({data.model.kind} model, continued)")


def build_report(models, path: str | os.PathLike, vmin: float = 10.0, vmax: float = 130.0,
                 speeds: Sequence[float] = (DETAIL_SPEED,),
                 study: bool = False, dv: float = 0.1, kmax: int = 15, study_duration: float = 100.0,
                 progress: bool | None = None, provenance: Sequence = (),
                 force: bool = False) -> list:
    """Write the PDF report for one model or a list of models; return the ReportData list.

    Parameters
    ----------
    models : model or list of models
        TyreModel / QuarterCarModel objects with scalar parameters.
    path : str or Path
        Output file (.pdf); its folder must exist.  Written whole or not at all.
    vmin, vmax, dv : float
        Speed range and grid of the stability map [km/h].
    speeds : sequence of float
        Speeds [km/h] for the roots, loci, simulations and cross-check pages.
    study : bool
        Add the parameter-study page.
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

    Returns
    -------
    list of ReportData
        One per model (a several-track model: its TrackMap, see :mod:`reports.tracks_pages`).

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
    if len(models) == 1 and hasattr(models[0], "radii"):     # several tracks: reports.tracks_pages
        from .tracks_pages import build_tracks_report
        return [build_tracks_report(models[0], path, vmin, vmax, dv=dv, kmax=kmax, progress=progress,
                                    force=force)]
    check_output_path(path, (".pdf",), "report")
    check_sweep_arguments(vmin, vmax, dv, kmax)
    speeds = check_speeds(speeds)
    check_work(report_work(models, vmin, vmax, dv, kmax, speeds, study, study_duration), force)
    bar = Progress(sum(_steps(1, speeds, study, m) for m in models) + len(models),
                   "report", enabled=progress)
    try:
        data = [compute_report(m, vmin, vmax, speeds, study, dv, kmax, study_duration, bar=bar,
                               force=True) for m in models]      # the whole report was checked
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
                    f"; {vmin:g}-{vmax:g} km/h; speeds {', '.join(f'{v:g}' for v in speeds)} km/h"
                info["Author"] = f"polywear {__version__}"
                info["CreationDate"] = _dt.datetime.now(_dt.timezone.utc)
                for d in data:
                    pages = [_title_page, _map_page]
                    pages += [lambda f, d, v=v: _speed_page(f, d, v) for v in speeds]
                    pages += [_cross_page] + ([_study_page] if study else [])
                    for draw in pages:
                        fig = Figure(figsize=A4)
                        more = draw(fig, d) or []       # continuation pages of long tables
                        for page in [fig, *more]:
                            pdf.savefig(page)
                    bar.update(1)
    finally:
        bar.close()
    return data
