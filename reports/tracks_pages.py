"""The report's pages for several wear tracks (:theory:`tracks`).

:func:`build_tracks_report` writes the report of a several-track model (two-rib tyre,
railway wheelset, any multi-track K): a title page stating the tracks (radius, kappa and
wear law per track), the stability map with its band table (branch and mode of every
band, from :func:`stability.tracks_bands.track_map`), and pages of mode shapes: for each
band at its peak, the amplitude ratio and phase of every track against track 1 drawn as
phasors, with the words (aligned, staggered, diagonal) and the circumferential offset of
track i's spots, r*arg(v_i)/k.  :func:`reports.pdf.build_report` hands several-track models
here.
"""
from __future__ import annotations

from dataclasses import dataclass
import datetime as _dt
import math
import os
import textwrap

import numpy as np

from stability import __version__
from stability.docpages import theory_page
from stability.output import atomic_path, check_output_path
from stability.progress import Progress
from stability.sweep import check_sweep_arguments
from stability.tracks import model_title

from .pdf import A4, _text_page

__all__ = ["build_tracks_report", "tracks_report_main", "mode_lines", "PHASORS_PER_PAGE",
           "TracksCrossCheck", "tracks_cross_check", "tracks_study", "check_study"]

PHASORS_PER_PAGE = 20           # phasor diagrams per mode-shape page (5 rows of 4)
MODE_WORDS = {"aligned": "aligned: one radial polygon across the tread / axle (phase ~0 deg)",
              "staggered": "staggered: the tracks' spots shifted by half a wavelength (~180 deg)",
              "diagonal": "diagonal: spots at an angle across the tread (phase between 0 and 180 deg)",
              "track": "one track alone: the other tracks barely move (decoupled)"}


CROSS_SAMPLES = 4096            # samples per revolution of the cross-check's simulation
CROSS_GROWTH_REL = 1e-2         # simulated growth within this of the roots' (issue 21: 1 %)
CROSS_PHASE_DEG = 1.0           # and the phase between the tracks within this [deg]
CROSS_SEED = 1e-3               # seed amplitude: this fraction of Fn0_i/K_ii(inf) [m]
DETAIL_DURATION = 100.0         # s of the detail page's simulation (the one-track report's)


@dataclass
class TracksCrossCheck:
    """Roots against the simulation at one speed, branch by branch (:theory:`tracks`).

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
        [k, branch, track]: phase of track i against track 1 [deg] of the mode (M v = e^(2 pi s) v)
        and of the fitted harmonic mode.
    ratio_roots, ratio_sim : np.ndarray (kmax, m, m)
        The amplitude ratios |v_i| [-], likewise.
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
    duration: float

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
    def agree(self) -> bool:
        """Signs agree, growth within 1 % and phases within 1 deg for every branch."""
        return (self.signs_agree and bool(np.all(self.growth_error <= CROSS_GROWTH_REL))
                and bool(np.all(self.phase_error <= CROSS_PHASE_DEG)))

    @property
    def verdict(self) -> str:
        """"agree", or what differs (signs, the worst growth and phase deviation)."""
        if self.agree:
            return "agree"
        why = []
        if not self.signs_agree:
            bad = sorted({int(self.k[i]) for i, j in zip(*np.nonzero(np.sign(self.growth_sim)
                                                                    != np.sign(self.growth_roots)))})
            why.append(f"sign differs at k = {bad}")
        ge, pe = self.growth_error, self.phase_error
        if np.any(ge > CROSS_GROWTH_REL):
            i, j = np.unravel_index(int(np.nanargmax(ge)), ge.shape)
            why.append(f"growth off by {100 * ge[i, j]:.2g} % at k = {int(self.k[i])} (|growth| "
                       f"{abs(self.growth_roots[i, j]):.2g}/rev)")
        if np.any(pe > CROSS_PHASE_DEG):
            i, j = np.unravel_index(int(np.nanargmax(pe)), pe.shape)
            why.append(f"phase off by {pe[i, j]:.2g} deg at k = {int(self.k[i])}")
        return ("DIFFER (every sign agrees): " if self.signs_agree else "DIFFER: ") + "; ".join(why)


def tracks_cross_check(model, speed: float, kmax: int = 15, duration: float = 30.0,
                       roots=None) -> TracksCrossCheck:
    """Simulated harmonic growth and phase between the tracks against the certified roots.

    The exactly linear simulation (no clipping, no initiation, the mechanics settled on the
    seed) starts from a small seed in every harmonic 1..kmax on every track (each track its
    own phases, so every branch is excited, CROSS_SEED of Fn0_i/K_ii(inf)); each harmonic's m
    branches are fitted by :meth:`simulate.simulator.SimulationResult.harmonic_modes` and set
    beside the roots of :func:`stability.tracks_roots.track_roots`, fastest first.

    Parameters
    ----------
    model : TracksModel
        Equal radii.
    speed : float
        Forward speed [km/h].
    kmax : int
        Highest spot number [-].
    duration : float
        Simulated time [s].
    roots : TrackRoots, optional
        The roots at this speed (computed if not given).

    Returns
    -------
    TracksCrossCheck

    Raises
    ------
    ParameterError
        Bad speed or model.
    ContactLossError
        The seeded simulation lost contact.
    """
    from simulate import Initiation, simulate
    from stability.tracks_roots import track_roots
    r = roots if roots is not None else track_roots(model, [speed], kmax)
    m = model.m
    N = CROSS_SAMPLES
    th = 2 * np.pi * np.arange(N) / N
    amp = CROSS_SEED * np.asarray(model.Fn0, float) / np.abs(np.diag(model.K_inf))
    seed = np.array([amp[i] * sum(np.cos(k * th + (0.7 + 0.37 * i) * k + i) for k in range(1, kmax + 1))
                     for i in range(m)])
    sim = simulate(model, speed, duration, clip=False, initiation=Initiation(height=0.0), seed_wear=seed,
                   kmax=kmax, samples_per_rev=N, settled=True)
    K = np.arange(1, kmax + 1)
    gr, gs = np.zeros((kmax, m)), np.zeros((kmax, m))
    pr, ps, qr, qs = (np.zeros((kmax, m, m)) for _ in range(4))
    for n, k in enumerate(K):
        g, _, shapes = sim.harmonic_modes(int(k))
        order = np.argsort(-r.roots[0, k].real)
        gs[n], gr[n] = g, r.growth_per_rev[0, k][order]
        ps[n], qs[n] = np.degrees(np.angle(shapes.T)), np.abs(shapes.T)
        v = r.modes[0, k][order]                                          # (branch, track)
        pr[n], qr[n] = np.degrees(np.angle(v)), np.abs(v)
    return TracksCrossCheck(speed=float(speed), k=K, growth_roots=gr, growth_sim=gs, phase_roots=pr,
                            phase_sim=ps, ratio_roots=qr, ratio_sim=qs, duration=float(duration))


TRACK_STUDY_FACTORS = (0.8, 1.2)
TRACK_STUDY_VALUES = {"two-rib-tyre": {"rib_split": [0.15, 0.3]}, "railway-wheelset": {"dr": []}}


def study_maps(model) -> int:
    """Number of maps the study draws beside the reference (for the work estimate).

    Parameters
    ----------
    model : TracksModel

    Returns
    -------
    int
    """
    return (len(model.study_parameters) * len(TRACK_STUDY_FACTORS)
            + sum(len(v) for v in TRACK_STUDY_VALUES.get(model.kind, {}).values()))


def check_study(model) -> None:
    """Refuse the study of a model kind without named mechanical parameters (a user-given K).

    Parameters
    ----------
    model : TracksModel

    Raises
    ------
    ParameterError
        For a model without ``study_parameters`` (a user-given K).
    """
    from stability.errors import ParameterError
    if not model.study_parameters:
        raise ParameterError(f"--study: a {model.kind} model's K is user-given, with no named mechanical "
                             "parameters to vary; study it with stability-chart or design_sweep")


def tracks_study(model, vmin: float, vmax: float, dv: float, kmax: int, reference=None,
                 force: bool = False) -> list:
    """The parameter study of a several-track model: each parameter at 0.8x and 1.2x, and the
    asymmetry (two-rib tyre: ``rib_split``), by the stability map (:theory:`tracks`).

    Where the one-track study (thesis chapter 5) compares simulated wear, this one compares the
    map's exact bands: for every set, the number of bands and the fastest one (k, branch, mode
    and its peak growth per revolution at its speed).

    Parameters
    ----------
    model : TracksModel
        The reference model (equal radii).
    vmin, vmax, dv : float
        The map's speed range and grid [km/h].
    kmax : int
        Highest spot number [-].
    reference : TrackMap, optional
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
        A model kind without named mechanical parameters (a user-given K).
    """
    from stability.tracks_bands import track_map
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

    ref = reference if reference is not None else track_map(model, vmin, vmax, dv=dv, kmax=kmax, force=force)
    rows = [row(None, None, None, ref)]
    for name in model.study_parameters:
        base = float(getattr(model, name))
        for f in TRACK_STUDY_FACTORS:
            mi = model.replace(**{name: base * f})
            rows.append(row(name, base * f, f, track_map(mi, vmin, vmax, dv=dv, kmax=kmax, force=force)))
    for name, values in TRACK_STUDY_VALUES.get(model.kind, {}).items():
        for val in values:
            mi = model.replace(**{name: val})
            rows.append(row(name, float(val), None, track_map(mi, vmin, vmax, dv=dv, kmax=kmax, force=force)))
    return rows


def _study_page(fig, model, rows, vmin, vmax):
    """The study's table: per set, the bands and the fastest band."""
    lines = [f"Parameter study ({model_title(model)}): each parameter at "
             + " and ".join(f"{f:g}x" for f in TRACK_STUDY_FACTORS) + " of its value, from the exact bands",
             f"of the stability map {vmin:g}..{vmax:g} km/h (the one-track report's chapter-5 study "
             "compares simulated wear;", "several tracks compare the certified bands, branch and mode).", "",
             f"{'parameter':<10} {'value':>12} {'factor':>6}  {'bands':>5}  fastest band: {'k':>3} {'br':>3} "
             f"{'peak growth/rev':>15} {'at km/h':>9}  mode"]
    for r in rows:
        name = "reference" if r["name"] is None else r["name"]
        val = "" if r["value"] is None else f"{r['value']:.5g}"
        fac = "" if r["factor"] is None else f"{r['factor']:g}"
        if r["k"] is None:
            best = f"{'-':>17} {'-':>3} {'-':>15} {'-':>9}  -"
        else:
            best = (f"{r['k']:>17d} {r['branch']:>3d} {r['peak_growth_per_rev']:15.4e} "
                    f"{r['v_peak_kmh']:9.3f}  "
                    f"{r['mode']}")
        lines.append(f"{name:<10} {val:>12} {fac:>6}  {r['bands']:>5}  {best}"
                     + ("" if r["converged"] else "  (map not converged)"))
    return _text_page(fig, lines, size=7)


def _detail_page(fig, model, r, v):
    """Roots in the s-plane at one speed, by branch mode, the roots near the poles of K, a table."""
    from stability.tracks_roots import mode_of
    ax = fig.add_axes([0.1, 0.6, 0.85, 0.33])
    roots = r.roots[0]
    kinds = {"aligned": ("o", "tab:blue"), "staggered": ("s", "tab:red"), "diagonal": ("^", "tab:green"),
             "track": ("D", "tab:purple")}
    seen = set()
    for k in range(roots.shape[0]):
        for j in range(roots.shape[1]):
            s = roots[k, j]
            if not np.isfinite(s):
                continue
            kind = mode_of(r.modes[0, k, j])["label"].split()[0]
            mk, col = kinds.get(kind, kinds["diagonal"])
            ax.plot(s.real, s.imag, mk, color=col, ms=5, mfc="none" if s.real <= 0 else col,
                    label=None if kind in seen else f"chain root, mode {kind}")
            seen.add(kind)
    if r.pole_roots is not None:
        pz = r.pole_roots[0]
        pz = pz[np.isfinite(pz) & (pz.imag >= 0) & (pz.imag <= roots.shape[0] - 0.5)]
        if pz.size:
            ax.plot(pz.real, pz.imag, "x", color="k", ms=6, label="root near a pole of K")
    ax.axvline(0.0, color="0.4", lw=0.6)
    ax.set_xscale("symlog", linthresh=1e-6)
    ax.set_xlabel("Re s [1/rad] (growth per revolution e^(2 pi Re s) - 1; filled: unstable)")
    ax.set_ylabel("Im s = spots on track 1 [-]")
    ax.set_title(f"Roots at {v:g} km/h (certified, counts proven: {'yes' if r.complete else 'NO'})", size=10)
    ax.legend(fontsize=7, loc="best")
    ax.grid(alpha=0.3)
    lines = [f"{model_title(model)} at {v:g} km/h: rhp_upper = {int(r.rhp_upper[0])} unstable roots "
             f"(of which {int(r.rhp_pole[0]) if r.rhp_pole is not None else 0} near poles of K), "
             f"rhp_real = {int(r.rhp_real[0])}", "",
             f"{'k':>3} {'br':>3} {'Re s [1/rad]':>14} {'growth/rev':>12}  mode"]
    for k in range(1, roots.shape[0]):
        for j in np.argsort(-roots[k].real):
            md = mode_of(r.modes[0, k, j])
            g = np.expm1(2 * np.pi * roots[k, j].real)
            lines.append(f"{k:3d} {j + 1:3d} {roots[k, j].real:14.6e} {g:12.4e}  "
                         f"{md['label']}: " + ", ".join(f"{q:.3g} at {p:+.1f} deg" for q, p in
                                                         zip(md["ratio"][1:], md["phase_deg"][1:])))
    return _text_page(fig, lines, top=0.52, size=6.5, repeat=lines[2:3])


def _cross_page(fig, model, checks):
    """Cross-check: simulated harmonic growth and phase between tracks against the roots."""
    lines = ["Cross-check: the simulator against the certified roots, branch by branch", "",
             "roots: certified chain roots of each strip k (stability.tracks_roots), fastest first;",
             "simulation: exactly linear (no clipping, no initiation), seeded in every harmonic on",
             "            every track, mechanics settled; each harmonic's m branches fitted from",
             "            a(rev + 1) = M_k a(rev) (growth = |eigenvalue| - 1, mode = its eigenvector).",
             f"agree: every sign, growth within {100 * CROSS_GROWTH_REL:g} %, phases within "
             f"{CROSS_PHASE_DEG:g} deg.", ""]
    for c in checks:
        lines.append(f"{c.speed:g} km/h ({c.duration:g} s): {c.verdict}")
    for c in checks:
        lines += ["", f"{c.speed:g} km/h:  k  br  growth/rev roots   simulated   rel. diff   "
                  "phase of tracks 2.. roots / simulated [deg]"]
        for n, k in enumerate(c.k):
            for j in range(c.growth_roots.shape[1]):
                ph = "; ".join(f"{a:+7.2f} / {b:+7.2f}" for a, b in zip(c.phase_roots[n, j, 1:],
                                                                       c.phase_sim[n, j, 1:]))
                lines.append(f"{'':>12}{int(k):3d} {j + 1:3d}  {c.growth_roots[n, j]:+12.4e} "
                             f"{c.growth_sim[n, j]:+12.4e} {c.growth_error[n, j]:10.2e}   {ph}")
    return _text_page(fig, lines, size=6.5)


def _tracks_lines(model) -> list:
    """The tracks of a several-track model: radius, kappa, Cwear and wear law per track."""
    lines = [f"{model.m} wear tracks ({theory_page('tracks')}), track 1 first:", "",
             f"  {'track':<6} {'radius [m]':>11} {'kappa [m/N]':>13} {'Cwear [-]':>11}  wear law"]
    laws = model.wear_laws
    for i in range(model.m):
        law = laws[i] if i < len(laws) else laws[0]
        lines.append(f"  {i + 1:<6d} {model.radii[i]:>11.6g} {model.kappa[i]:>13.6g} "
                     f"{model.cwear[i]:>11.6g}  {law}")
    lines.append("  radii " + ("equal: det(e^(2 pi s) I - M(s)) = 0, M = I - diag(kappa) F K(Omega s) F"
                               if model.equal_radii else
                               "differ: det(I - M(s) E(s)) = 0, E = diag(e^(-2 pi rho_i s))"))
    p = model.poles()
    up = p[p.imag >= 0]
    up = up[np.argsort(np.abs(up))]
    lines += [""] + ["  " + part for part in textwrap.wrap(
        "modes of K: " + ", ".join(f"{abs(x) / (2 * math.pi):.4g} Hz "
                                   f"(zeta {-x.real / max(abs(x), 1e-300):.3g})" for x in up), 92)]
    return lines


def _title_page(fig, model, tm):
    fig.text(0.07, 0.95, "Polygonal wear of several tracks: stability report", size=16, weight="bold",
             va="top")
    fig.text(0.07, 0.915, f"{model.kind} model, parameter set '{model.name}'", size=12, va="top")
    lines = [f"package polywear {__version__}, {_dt.date.today().isoformat()}",
             f"speed range {tm.velocities[0]:g}..{tm.velocities[-1]:g} km/h, "
             f"spot numbers 1..{int(tm.k[-1])}", ""]
    lines += _tracks_lines(model)
    lines += ["", "parameters:", ""]
    short, long_ = [], []
    for k, v in model.parameters().items():
        txt = f"{v:.6g}" if isinstance(v, float) else str(v)
        (short if len(txt) <= 24 else long_).append((k, txt))
    half = (len(short) + 1) // 2
    for (k1, t1), right in zip(short[:half], short[half:] + [None]):
        lines.append(f"  {k1:<14} {t1:<24}" + (f"  {right[0]:<14} {right[1]}" if right else ""))
    for k, txt in long_:
        for j, part in enumerate(textwrap.wrap(txt, 70)):
            lines.append(f"  {k if j == 0 else '':<14} {part}")
    lines += ["", "Reading: Im s of a root = spots per revolution on track 1; growth per revolution",
              "= e^(2 pi Re s) - 1.  Band edges are closed-form branch by branch; every grid root is",
              "certified and every strip count proven (Rouche), the roots near the poles of K included.",
              "The mode of a band (its peak) is v with M v = e^(2 pi s) v, v_1 = 1: |v_i| is track i's",
              "amplitude against track 1, arg v_i its shift along the circumference."]
    return _text_page(fig, lines, top=0.88, size=8)


def _map_page(fig, model, tm):
    ax = fig.add_axes([0.1, 0.58, 0.85, 0.37])
    tm.plot(ax=ax)
    ax.set_title(f"Stability map ({model.kind}, {model.m} tracks)", size=10)
    lines = ["Unstable bands by branch (br), with the mode at the peak:", ""]
    table = tm.bands_table().splitlines()
    if tm.failed_velocities:
        table += ["", f"failed speeds: {len(tm.failed_velocities)} (first {tm.failed_velocities[0]:g} km/h: "
                  f"{'; '.join(tm.failures[tm.failed_velocities[0]])})"]
    return _text_page(fig, lines + table, top=0.5, size=5.5, repeat=table[:2])


def mode_lines(model, tm) -> list:
    """One line per band: k, branch, peak speed, ratio and phase per track, the words, the offset.

    Parameters
    ----------
    model : TracksModel
        The model.
    tm : TrackMap
        Its map.

    Returns
    -------
    list of str
        Phases in deg, spot offsets r*arg(v_i)/k along the circumference in mm.
    """
    out = []
    for b in tm.bands:
        if b.k < 1:
            continue
        parts = []
        for i in range(1, model.m):
            ph = b.mode["phase_deg"][i]
            off = model.radii[i] * math.radians(ph) / b.k * 1e3
            parts.append(f"track {i + 1}: {b.mode['ratio'][i]:.3g} at {ph:+.1f} deg ({off:+.1f} mm)")
        out.append(f"k {b.k:2d} br {b.branch_index} at {b.v_max_growth:8.3f} km/h: {b.mode['label']:<9} "
                   + "; ".join(parts))
    return out


def _phasor(ax, b, m):
    """Track i's polygon against track 1's as a phasor |v_i| e^(j arg v_i)."""
    colours = ["k", "tab:red", "tab:blue", "tab:green", "tab:orange"]
    ax.add_patch(__import__("matplotlib.patches", fromlist=["Circle"]).Circle(
        (0, 0), 1.0, fill=False, lw=0.4, ls=":", color="0.5"))
    rmax = max(1.0, max(b.mode["ratio"]))
    for i in range(m):
        q, ph = b.mode["ratio"][i], math.radians(b.mode["phase_deg"][i])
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
    ph2 = b.mode["phase_deg"][1] if m > 1 else 0.0
    ax.set_title(f"k = {b.k}, br {b.branch_index}, {b.v_max_growth:.1f} km/h\n{b.mode['label']}, "
                 f"track 2 at {ph2:+.0f} deg", size=6)


def _mode_pages(model, tm):
    """The mode-shape pages: phasors of every band at its peak, then the words and the table."""
    from matplotlib.figure import Figure
    bands = [b for b in tm.bands if b.k >= 1]
    figs = []
    per = PHASORS_PER_PAGE
    for start in range(0, max(len(bands), 1), per):
        fig = Figure(figsize=A4)
        fig.text(0.07, 0.97, "Mode shapes at the band peaks: track i's polygon against track 1's",
                 size=11, weight="bold", va="top")
        fig.text(0.07, 0.945, "arrow i: amplitude ratio |v_i| (dotted circle: 1) and phase arg v_i "
                 "(anticlockwise, deg) of track i; track 1 = 1 at 0 deg", size=7, va="top")
        chunk = bands[start:start + per]
        if not chunk:
            fig.text(0.07, 0.9, "no unstable band in this speed range", size=9, va="top")
        for n, b in enumerate(chunk):
            r_, c_ = divmod(n, 4)
            ax = fig.add_axes([0.07 + c_ * 0.225, 0.74 - r_ * 0.17, 0.19, 0.14])
            _phasor(ax, b, model.m)
        figs.append(fig)
    fig = Figure(figsize=A4)
    words = sorted({b.mode["label"] for b in bands})
    lines = ["What the modes mean:", ""] + ["  " + MODE_WORDS.get(w, w) for w in words]
    lines += ["", "The spots on track i sit r*arg(v_i)/k further along the circumference than on "
              "track 1 (in mm below).", "", *mode_lines(model, tm)]
    more = _text_page(fig, lines, size=6.5)
    return figs + [fig, *more]


def build_tracks_report(model, path: str | os.PathLike, vmin: float = 10.0, vmax: float = 130.0,
                        dv: float = 0.1, kmax: int = 15, progress: bool | None = None,
                        speeds=(), cross_duration: float = 30.0, study: bool = False,
                        force: bool = False):
    """Write the PDF report of a several-track model; return its map.

    Parameters
    ----------
    model : TracksModel
        A several-track model (:theory:`tracks`).
    path : str or Path
        Output file (.pdf); written whole or not at all.
    vmin, vmax, dv : float
        Speed range and grid of the map [km/h].
    kmax : int
        Highest spot number [-].
    progress : bool, optional
        Progress on stderr (default: when stderr is a terminal).
    speeds : sequence of float
        Detail speeds [km/h] (equal radii): per speed a page of the roots in the s-plane with
        their modes, the simulated tread (100 s, the default initiation), and a cross-check
        page of simulated harmonic growth and phase between tracks against the roots.
    cross_duration : float
        Simulated time of each cross-check [s].
    study : bool
        Add the parameter study page (:func:`tracks_study`).
    force : bool
        Go on even when the report is estimated above the budget (:mod:`stability.budget`).

    Returns
    -------
    TrackMap
        The map the report shows (bands with branch and mode).

    Raises
    ------
    ParameterError
        An unusable output path or bad map arguments.
    WorkBudgetError
        The report is estimated above the budget and not ``force``.
    """
    from stability.budget import TRACKS_REPORT_PAGES_S, Work, check_work, total, track_map_work
    from stability.tracks_bands import track_map
    check_output_path(path, (".pdf",), "report")
    check_sweep_arguments(vmin, vmax, dv, kmax)
    speeds = [float(v) for v in speeds]
    if speeds and not model.equal_radii:
        from stability.errors import ParameterError
        raise ParameterError("--speeds: the detail and cross-check pages take equal radii; "
                             f"'{model.name}' has radii {', '.join(f'{x:g}' for x in model.radii)} m")
    if study:
        check_study(model)
    from simulate.simulator import simulation_work
    from stability.parameters import check_speed
    for v in speeds:
        check_speed(v, "speeds")
    one = track_map_work(model, float(vmin), float(vmax), float(dv), int(kmax))
    parts = [one] * (1 + (study_maps(model) if study else 0))
    parts.append(Work(seconds=TRACKS_REPORT_PAGES_S, what="pages"))
    for v in speeds:                 # the detail page's simulation and the cross-check's
        parts.append(simulation_work(model, v, DETAIL_DURATION))
        parts.append(simulation_work(model, v, cross_duration, CROSS_SAMPLES, kmax))
    what = (f"the report of the {model.m}-track model ({one.what}, {len(speeds)} detail speed(s)"
            + (", study" if study else "") + ")")
    check_work(total(parts, what, one.names + ("speeds",)), force)
    bar = Progress(2 + len(speeds) + int(study), "report", enabled=progress)
    try:
        tm = track_map(model, vmin, vmax, dv=dv, kmax=kmax, progress=False, force=True)
        bar.update(1)
        rows = None
        if study:
            rows = tracks_study(model, vmin, vmax, dv, kmax, reference=tm, force=True)
            bar.update(1)
        from simulate import simulate
        from stability.tracks_roots import track_roots
        details = []
        for v in speeds:
            r = track_roots(model, [v], kmax)
            details.append((v, r, simulate(model, v, DETAIL_DURATION),
                            tracks_cross_check(model, v, kmax, cross_duration, roots=r)))
            bar.update(1)
        import matplotlib
        from matplotlib.backends.backend_pdf import PdfPages
        from matplotlib.figure import Figure
        with atomic_path(path) as tmp, matplotlib.rc_context({"pdf.fonttype": 3}):
            with PdfPages(tmp) as pdf:
                info = pdf.infodict()
                info["Title"] = "Polygonal wear of several tracks: stability report"
                info["Subject"] = (f"{model.kind} model '{model.name}', {model.m} tracks; "
                                   f"{vmin:g}-{vmax:g} km/h")
                info["Author"] = f"polywear {__version__}"
                info["CreationDate"] = _dt.datetime.now(_dt.timezone.utc)
                for draw in (_title_page, _map_page):
                    fig = Figure(figsize=A4)
                    for page in [fig, *(draw(fig, model, tm) or [])]:
                        pdf.savefig(page)
                for page in _mode_pages(model, tm):
                    pdf.savefig(page)
                for v, r, sim, _ in details:
                    fig = Figure(figsize=A4)
                    for page in [fig, *(_detail_page(fig, model, r, v) or [])]:
                        pdf.savefig(page)
                    tread = sim.plot()
                    pdf.savefig(tread)
                    import matplotlib.pyplot as plt
                    plt.close(tread)
                if details:
                    fig = Figure(figsize=A4)
                    for page in [fig, *(_cross_page(fig, model, [d[3] for d in details]) or [])]:
                        pdf.savefig(page)
                if rows is not None:
                    fig = Figure(figsize=A4)
                    for page in [fig, *(_study_page(fig, model, rows, vmin, vmax) or [])]:
                        pdf.savefig(page)
        bar.update(1)
    finally:
        bar.close()
    return tm


def tracks_report_main(model, args) -> int:
    """``stability-report`` for a several-track model (called by :mod:`reports.cli`).

    Parameters
    ----------
    model : TracksModel
        The model of the command line.
    args : argparse.Namespace
        Parsed arguments: ``vmin``, ``vmax``, ``dv`` [km/h], ``kmax``, ``speeds`` [km/h],
        ``study``, ``out``, ``force`` and the progress flags.

    Returns
    -------
    int
        Exit status 0 (bad input raises ParameterError: exit 2, nothing written).

    Raises
    ------
    ParameterError
        ``--study`` of a user-given K (no named parameters to vary), ``--speeds`` with unequal
        radii, an unusable ``--out``, or too much work without ``--force``.
    """
    from stability.cli.common import progress_choice
    if args.study:
        check_study(model)
    check_output_path(args.out, (".pdf",), "--out")
    if not model.equal_radii and not getattr(args, "speeds_given", True):
        args.speeds = []               # unequal radii: no detail pages unless asked (then refused)
    from simulate.simulator import ContactLossError
    try:
        build_tracks_report(model, args.out, args.vmin, args.vmax, dv=args.dv, kmax=args.kmax,
                            progress=progress_choice(args), speeds=args.speeds, study=args.study,
                            force=args.force)
    except ContactLossError as exc:
        import sys
        sys.stderr.write(f"stability-report: error: a simulation of the report lost contact: {exc}; "
                         "nothing written\n")
        return 3
    print(f"report: {args.out}")
    return 0
