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

import datetime as _dt
import math
import os
import textwrap

import numpy as np

from stability import __version__
from stability.output import atomic_path, check_output_path
from stability.progress import Progress
from stability.sweep import check_sweep_arguments

from .pdf import A4, _text_page

__all__ = ["build_tracks_report", "tracks_report_main", "mode_lines", "PHASORS_PER_PAGE"]

PHASORS_PER_PAGE = 20           # phasor diagrams per mode-shape page (5 rows of 4)
MODE_WORDS = {"aligned": "aligned: one radial polygon across the tread / axle (phase ~0 deg)",
              "staggered": "staggered: the tracks' spots shifted by half a wavelength (~180 deg)",
              "diagonal": "diagonal: spots at an angle across the tread (phase between 0 and 180 deg)",
              "track": "one track alone: the other tracks barely move (decoupled)"}


def _tracks_lines(model) -> list:
    """The tracks of a several-track model: radius, kappa, Cwear and wear law per track."""
    lines = [f"{model.m} wear tracks (docs/theory/tracks.rst), track 1 first:", "",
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
    one = track_map_work(model, float(vmin), float(vmax), float(dv), int(kmax))
    check_work(total([one, Work(seconds=TRACKS_REPORT_PAGES_S, what="pages")],
                     f"the report of the {model.m}-track model ({one.what})", one.names), force)
    bar = Progress(2, "report", enabled=progress)
    try:
        tm = track_map(model, vmin, vmax, dv=dv, kmax=kmax, progress=False, force=True)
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
        Parsed arguments: ``vmin``, ``vmax``, ``dv`` [km/h], ``kmax``, ``study``, ``out``,
        ``force`` and the progress flags.

    Returns
    -------
    int
        Exit status 0 (bad input raises ParameterError: exit 2, nothing written).

    Raises
    ------
    ParameterError
        ``--study`` (the chapter-5 study takes one-track models), an unusable ``--out``,
        or too much work without ``--force``.
    """
    from stability.cli.common import progress_choice
    from stability.errors import ParameterError
    if args.study:
        raise ParameterError("--study: the chapter-5 parameter study takes one-track models; "
                             f"'{model.name}' has {model.m} wear tracks")
    check_output_path(args.out, (".pdf",), "--out")
    build_tracks_report(model, args.out, args.vmin, args.vmax, dv=args.dv, kmax=args.kmax,
                        progress=progress_choice(args), force=args.force)
    print(f"report: {args.out}")
    return 0
