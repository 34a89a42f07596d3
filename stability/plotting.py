"""Drawing the results: every ``.plot()`` of the package's result objects hands over here.

Compute first, draw second (as in python-control): the result objects hold the
numbers, these functions only draw them and never change them.  matplotlib is
imported inside each function, so importing the package does not import it.

* :func:`plot_roots` - a :class:`~stability.rootset.RootSet` row in the s-plane;
* :func:`plot_map` - Sueoka's chart of a :class:`~stability.sweep.StabilityMap`;
* :func:`plot_locus` and its panels - a :class:`~stability.locus.Locus`;
* :func:`plot_chart` - a :class:`~stability.chart.StabilityChart`.
"""
from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from .chart import StabilityChart
    from .locus import Locus
    from .rootset import RootSet
    from .sweep import StabilityMap

__all__ = ["plot_roots", "plot_map", "plot_locus", "plot_locus_thesis", "plot_locus_zoom",
           "plot_locus_normalised", "plot_locus_phase", "plot_chart", "law_title", "LAW_WORDS"]



def plot_roots(rootset: RootSet, ax: Axes | None = None, index: int | tuple = ()) -> Axes:
    """Roots of one row of a RootSet in the s-plane (Re s in 1e-6 units).

    Stable and unstable wear-chain roots, uncertified ones ringed, the structural
    root s = 0 of the quarter car, and a note on the mechanical roots off scale.

    Parameters
    ----------
    rootset : RootSet
        The roots (normalised s [1/rad]; Im s = spots per revolution).
    ax : matplotlib.axes.Axes, optional
        Where to draw; a new figure when None.
    index : int or tuple, optional
        The row (speed) of the RootSet to draw; ``()`` for a scalar RootSet.

    Returns
    -------
    matplotlib.axes.Axes
        The Axes drawn on.
    """
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(7, 5), constrained_layout=True)
    c = np.atleast_1d(rootset.chain[index])
    scale = 1e6
    unst = np.atleast_1d(rootset.unstable[index])
    cert = np.atleast_1d(rootset.chain_certified[index])
    for sign in (1, -1):
        lab = sign == 1
        ax.scatter(c.real[~unst] * scale, sign * c.imag[~unst], s=22, c="tab:blue",
                   label="stable wear-chain root" if lab else None)
        ax.scatter(c.real[unst] * scale, sign * c.imag[unst], s=40, c="tab:red", marker="D",
                   label="unstable wear-chain root" if lab else None)
        bad = ~cert
        if bad.any():
            ax.scatter(c.real[bad] * scale, sign * c.imag[bad], s=90, facecolors="none",
                       edgecolors="k", label="not certified" if lab else None)
    if rootset.structural_zero:
        ax.scatter([0], [0], marker="s", s=50, c="tab:green", label="structural root s = 0")
    m = np.atleast_1d(rootset.mechanical[index])
    m = m[np.isfinite(m)]
    if m.size:
        ax.annotate(f"{m.size} mechanical root(s) at Re s < {m.real.max():.3g} (off scale)",
                    xy=(0.02, 0.02), xycoords="axes fraction", fontsize=8)
    ax.axvline(0, color="k", lw=0.8)
    ax.set_xlabel(r"Re $s$ [$10^{-6}$ per radian of rotation]")
    ax.set_ylabel(r"Im $s$ = number of spots [-]")
    ax.set_title(f"Characteristic roots at {float(rootset.speeds[index]):.1f} km/h "
                 f"(rhp_total = {int(rootset.rhp_total[index])})")
    ax.grid(alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    return ax


def plot_map(stab_map: StabilityMap, ax: Axes | None = None, show_stable: bool = True,
             growth_max: float | None = None) -> Axes:
    """Sueoka's chart (thesis Fig 2.8): speed against spot number, bands coloured by growth.

    :theory:`outputs`; the dashed line is the shortcut eq. 2.8.

    Parameters
    ----------
    stab_map : StabilityMap
        The map (speeds [km/h], roots in normalised s [1/rad], bands).
    ax : matplotlib.axes.Axes, optional
        Where to draw; a new figure when None.
    show_stable : bool, optional
        Also scatter the stable roots of the speed grid (grey).
    growth_max : float, optional
        Top of the colour scale, growth per revolution [-] (default: the map's peak).

    Returns
    -------
    matplotlib.axes.Axes
        The Axes drawn on (growth per revolution [1e-6] on the colour bar).
    """
    if stab_map.tracks > 1:            # the branches offset in y, each band's mode marked
        return _plot_track_map(stab_map, ax=ax, show_stable=show_stable)
    import matplotlib.pyplot as plt
    from matplotlib.collections import LineCollection
    from matplotlib.colors import Normalize

    if ax is None:
        _, ax = plt.subplots(figsize=(9, 6), constrained_layout=True)
    V = stab_map.velocities
    if show_stable:
        stable = stab_map.roots.real <= 0
        VV = np.broadcast_to(V[:, None], stab_map.roots.shape)
        ax.scatter(VV[stable], stab_map.roots.imag[stable], s=1.5, c="0.75", marker=".",
                   rasterized=True, label="stable root (grid)")
    peak = max([b.max_growth_per_rev for b in stab_map.bands], default=0.0)
    if growth_max is not None:           # a shared colour scale for maps side by side
        peak = float(growth_max)
    norm = Normalize(0.0, peak * 1e6 if peak > 0 else 1.0)
    cmap = plt.get_cmap("plasma_r")
    for curves, off in ((stab_map.band_curves, False), (stab_map.off_chain_curves, True)):
        for k, pieces in curves.items():
            for Vb, gb, yb in pieces:
                pts = np.column_stack([Vb, yb])
                segs = np.stack([pts[:-1], pts[1:]], axis=1)
                lc = LineCollection(segs, cmap=cmap, norm=norm, linewidths=6, capstyle="butt")
                lc.set_array(0.5 * (gb[:-1] + gb[1:]) * 1e6)
                ax.add_collection(lc)
                if off:              # marked: a root off the wear chain
                    ax.plot(Vb, yb, ":", color="k", lw=1.2)
    for b in stab_map.bands:      # exact edges; none where the band runs past the range
        ends = [v for v, o in ((b.v_from, b.open_from), (b.v_to, b.open_to)) if not o]
        ax.plot(ends, [b.k] * len(ends), "|", color="k", ms=12, mew=1.2)
    sm = plt.cm.ScalarMappable(norm=norm, cmap=cmap)
    cb = ax.figure.colorbar(sm, ax=ax, pad=0.01)
    cb.set_label(r"growth per revolution $e^{2\pi\,\mathrm{Re}\,s}-1$ [$10^{-6}$]")
    if stab_map.model.has_belt:    # eq. 2.8 needs the belt frequency of eq. 4.4
        Vc = np.linspace(V[0], V[-1], 400)
        fn = float(stab_map.model.fn)
        ax.plot(Vc, stab_map.model.spots_eq28(Vc), "--", color="tab:green", lw=1.5,
                label=f"eq. 2.8: 7.2$\\pi$ r fn / V (fn = {fn:.1f} Hz)")
    ax.plot([], [], color=cmap(0.6), lw=6, label="unstable band (exact edges |)")
    if stab_map.off_chain_curves:
        ax.plot([], [], ":", color="k", lw=1.2, label="band of a root off the wear chain")
    ax.set_xlim(V[0], V[-1])
    ax.set_ylim(0, int(stab_map.k[-1]) + 0.5)
    ax.set_xlabel("speed V [km/h]")
    ax.set_ylabel("Im s = number of spots [-]")
    name = getattr(stab_map.model, "name", stab_map.model.kind)
    ax.set_title(f"Stability map, {stab_map.model.kind} model ({name}), {law_title(stab_map.model)}, "
                 f"Cwear = {float(stab_map.model.cwear):.4g}")
    ax.grid(alpha=0.3)
    ax.legend(loc="upper right", fontsize=9, framealpha=0.9, markerscale=6)
    return ax


def plot_locus(locus: Locus, fig: Figure | None = None, thesis_range: float | None = None) -> Figure:
    """Thesis view (raw det A and zoom) beside the normalised view and the phase count.

    :theory:`outputs` (encirclement plots, thesis Figs 3.16, 3.17, 3.22, 3.23).

    Parameters
    ----------
    locus : Locus
        The computed locus.
    fig : matplotlib.figure.Figure, optional
        Figure to fill with 2x2 panels; a new one when None.
    thesis_range : float, optional
        Half-width of the thesis view in omega = Im s [1/rad]; default 10 for the
        tyre, 15 for the quarter car (the model's ``thesis_range``).

    Returns
    -------
    matplotlib.figure.Figure
        The figure drawn on.
    """
    import matplotlib.pyplot as plt

    if fig is None:
        fig = plt.figure(figsize=(12, 9), constrained_layout=True)
    axs = fig.subplots(2, 2)
    plot_locus_thesis(locus, axs[0, 0], thesis_range)
    plot_locus_zoom(locus, axs[0, 1], thesis_range)
    plot_locus_normalised(locus, axs[1, 0])
    plot_locus_phase(locus, axs[1, 1])
    fig.suptitle(f"Encirclement locus, {locus.model.kind} model, {law_title(locus.model)}, "
                 f"{locus.speed:g} km/h\n"
                 f"contour |Im s| < {locus.omega_max:g}, min |g| = {locus.min_distance_to_origin:.2e}"
                 + (f", indented {locus.indentation}" if locus.indented else ""))
    return fig


LAW_WORDS = {"veen": "Veen's law", "sueoka": "Sueoka's law", "combined": "combined laws"}


def law_title(model) -> str:
    """The wear law(s) of a model for titles: "Veen's law", "Sueoka's law", ... (one per
    track, track 1 first, where the tracks' laws differ).

    Parameters
    ----------
    model : model
        Any model (its ``wear_laws``).

    Returns
    -------
    str
    """
    laws = tuple(dict.fromkeys(model.wear_laws))
    return " / ".join(LAW_WORDS.get(w, w) for w in laws)





def _thesis_data(locus, thesis_range):
    W = min(locus.model.thesis_range, locus.omega_max) if thesis_range is None else thesis_range
    sel = np.abs(locus.axis_omega) <= W
    scale, unit = locus.model.det_A_unit()
    return W, locus.axis_det_A[sel] / scale, unit


def plot_locus_thesis(locus: Locus, ax: Axes, thesis_range: float | None = None) -> Axes:
    """det A(j*omega) over the thesis' range (Figs 3.16, 3.22).

    Parameters
    ----------
    locus : Locus
        The computed locus.
    ax : matplotlib.axes.Axes
        Where to draw.
    thesis_range : float, optional
        Half-width in omega = Im s [1/rad]; default from the model's ``thesis_range``.

    Returns
    -------
    matplotlib.axes.Axes
        ``ax`` (det A in N/m for the tyre, (N/m)^3 for the quarter car, (rad/s)^n for a
        vehicle of n poles, its den K monic).
    """
    W, d, unit = _thesis_data(locus, thesis_range)
    scale, prefix = _decade(np.max(np.abs(d)) if d.size else 1.0)
    ax.plot(d.real / scale, d.imag / scale, lw=0.8)
    ax.plot(0, 0, "k+", ms=10)
    ax.set_title(f"thesis view: det A(j$\\omega$), $|\\omega|$ <= {W:g}")
    ax.set_xlabel(f"Re det A [{prefix}{unit}]")
    ax.set_ylabel(f"Im det A [{prefix}{unit}]")
    ax.grid(alpha=0.3)
    return ax


def _decade(x: float) -> tuple[float, str]:
    """A power of ten for axis values of size ``x``, and its label ("1e6 " or "")."""
    if not np.isfinite(x) or x <= 0:
        return 1.0, ""
    e = int(np.floor(np.log10(x)))
    e -= e % 3
    return (1.0, "") if e == 0 else (10.0 ** e, f"1e{e} ")


def plot_locus_zoom(locus: Locus, ax: Axes, thesis_range: float | None = None) -> Axes:
    """The thesis view zoomed at the origin (Figs 3.17, 3.23).

    Parameters
    ----------
    locus : Locus
        The computed locus.
    ax : matplotlib.axes.Axes
        Where to draw.
    thesis_range : float, optional
        Half-width in omega = Im s [1/rad]; default from the model's ``thesis_range``.

    Returns
    -------
    matplotlib.axes.Axes
        ``ax`` (det A in N/m for the tyre, (N/m)^3 for the quarter car, (rad/s)^n for a
        vehicle of n poles, its den K monic).
    """
    W, d, unit = _thesis_data(locus, thesis_range)
    kk = np.arange(1, locus.integer_det_A.size + 1)
    near = np.abs(locus.integer_det_A[kk <= W])
    near = near / abs(locus.model.det_A_unit()[0])
    zoom = 3 * near.max() if near.size and near.max() > 0 else 1.0
    scale, prefix = _decade(zoom)
    ax.plot(d.real / scale, d.imag / scale, ".-", lw=0.6, ms=2)
    ax.plot(0, 0, "k+", ms=12)
    ax.set_xlim(-zoom / scale, zoom / scale)
    ax.set_ylim(-zoom / scale, zoom / scale)
    ax.set_title("thesis view at the origin (the passes cannot be read)")
    ax.set_xlabel(f"Re det A [{prefix}{unit}]")
    ax.set_ylabel(f"Im det A [{prefix}{unit}]")
    ax.grid(alpha=0.3)
    return ax


def plot_locus_normalised(locus: Locus, ax: Axes) -> Axes:
    """g on a logarithmic radius: every pass near the origin visible, winding preserved.

    g(s) = det(I - E(s) M(s)) [-], E = diag(e^(-2*pi*rho_i*s)) (:theory:`tracks`; one track
    the return difference 1 - e^(-2*pi*s)*mu(s), :theory:`wear-loop`); radius log10(|g|/r0)
    in decades with r0 = min|g|/3.

    Parameters
    ----------
    locus : Locus
        The computed locus.
    ax : matplotlib.axes.Axes
        Where to draw.

    Returns
    -------
    matplotlib.axes.Axes
        ``ax``.
    """
    r0 = locus.min_distance_to_origin / 3.0
    rho = np.log10(np.abs(locus.g) / r0)
    ph = np.angle(locus.g)
    ax.plot(rho * np.cos(ph), rho * np.sin(ph), lw=0.8, color="tab:purple")
    ax.plot(0, 0, "ko", ms=5, label="origin (g = 0)")
    gp = locus.integer_passes
    unstable = locus.unstable_k
    for sgn in (1, -1):
        gk = gp if sgn == 1 else np.conj(gp)
        rk = np.log10(np.abs(gk) / r0)
        xk, yk = rk * np.cos(np.angle(gk)), rk * np.sin(np.angle(gk))
        ax.scatter(xk[~unstable], yk[~unstable], s=14, c="tab:blue", zorder=3,
                   label="g(jk), k-spot root stable" if sgn == 1 else None)
        ax.scatter(xk[unstable], yk[unstable], s=24, c="tab:red", marker="D", zorder=3,
                   label="g(jk), k-spot root unstable" if sgn == 1 else None)
    c = np.log10(1.0 / r0)
    t = np.linspace(0, 2 * np.pi, 200)
    ax.plot(c * np.cos(t), c * np.sin(t), ":", color="0.5", lw=0.8, label="|g| = 1")
    ax.set_aspect("equal")
    ax.set_title(f"normalised view: g = det(I - E(s)M(s)), log radius; winding {locus.winding}\n"
                 "(E = diag(e$^{-2\\pi\\rho_i s}$); one track: g = 1 - e$^{-2\\pi s}\\mu(s)$)")
    ax.set_xlabel(r"$\log_{10}(|g|/r_0)\,\cos\arg g$ [decades], $r_0$ = min|g|/3")
    ax.set_ylabel(r"$\log_{10}(|g|/r_0)\,\sin\arg g$ [decades]")
    ax.legend(loc="upper right", fontsize=7)
    ax.grid(alpha=0.3)
    return ax


def plot_locus_phase(locus: Locus, ax: Axes) -> Axes:
    """Accumulated arg g / 2*pi along the contour: the winding as a staircase.

    Parameters
    ----------
    locus : Locus
        The computed locus.
    ax : matplotlib.axes.Axes
        Where to draw.

    Returns
    -------
    matplotlib.axes.Axes
        ``ax``.
    """
    steps = np.angle(locus.g[1:] / locus.g[:-1])
    turns = np.concatenate([[0.0], np.cumsum(steps)]) / (2 * np.pi)
    pos = np.linspace(0, 1, locus.g.size)
    ax.plot(pos, turns, lw=1.2)
    ax.set_xlabel("position along the closed contour [fraction]")
    ax.set_ylabel("accumulated arg g / 2$\\pi$ [turns]")
    ax.set_title(f"rhp_total = {locus.rhp_total} (rhp_upper {locus.rhp_upper}, "
                 f"rhp_real {locus.rhp_real})")
    ax.grid(alpha=0.3)
    return ax


def plot_chart(chart: StabilityChart, ax: Axes | None = None) -> Axes:
    """Speed against the parameter; unstable regions shaded, exact boundaries drawn.

    Parameters
    ----------
    chart : StabilityChart
        The two-parameter chart (parameter in its own unit, speed [km/h]).
    ax : matplotlib.axes.Axes, optional
        Where to draw; a new figure when None.

    Returns
    -------
    matplotlib.axes.Axes
        The Axes drawn on.
    """
    import matplotlib.pyplot as plt
    if ax is None:
        _, ax = plt.subplots(figsize=(9, 6), constrained_layout=True)
    _plot_slice_bands(chart, ax)
    cmap = plt.get_cmap("tab20")
    ks = sorted({c.k for c in chart.curves} | set(chart.shading))
    for k in ks:
        color = cmap((k - 1) % 20)
        if k in chart.shading:
            P, V, R = chart.shading[k]
            ax.contourf(P, V, R, levels=[0, np.inf], colors=[color], alpha=0.25)
        first = True
        for c in chart.curves:
            if c.k != k:
                continue
            ax.plot(c.points[:, 0], c.points[:, 1], color=color, lw=1.8,
                    label=f"k = {k} boundary" if first else None)
            first = False
            mid = c.points[len(c.points) // 2]
            ax.annotate(str(k), mid, fontsize=8, color="k", ha="center", va="center",
                        bbox=dict(boxstyle="round,pad=0.15", fc="white", ec=color, lw=0.8))
    from .parameters import unit_of
    unit = unit_of(chart.parameter)
    pad = 0.0 if chart.curves else 0.5 * (chart.range[1] - chart.range[0]) / max(len(chart.slices) - 1, 1)
    ax.set_xlim(chart.range[0] - pad, chart.range[1] + pad)
    ax.set_ylim(*chart.velocities)
    ax.set_xlabel(f"{chart.parameter} [{unit}]")
    ax.set_ylabel("speed V [km/h]")
    how = ("unstable regions (shaded) and exact boundaries Re s_k = 0" if chart.curves else
           f"unstable bands at {len(chart.slices)} values (exact in speed)")
    ax.set_title(f"Stability chart, {chart.model.kind} model '{getattr(chart.model, 'name', '')}', "
                 f"{law_title(chart.model)}:\n{how}", fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
    return ax


MODE_COLOURS = {"aligned": "tab:blue", "staggered": "tab:red", "diagonal": "tab:green",
                "track": "tab:purple", "one": "0.35"}
MODE_NAMES = {"track": "one track alone", "one": "one track"}


def _plot_slice_bands(chart, ax) -> None:
    """Every slice's exact bands as thin bars at its parameter value, coloured by the band's mode.

    Parameters
    ----------
    chart : StabilityChart
        The chart (its ``slices`` and ``slice_bands``).
    ax : matplotlib.axes.Axes
        Where to draw.
    """
    x = np.asarray(chart.slices, float)
    w = (0.8 if not chart.curves else 0.15) * (np.min(np.diff(x)) if x.size > 1 else 1.0)
    span = chart.velocities[1] - chart.velocities[0]
    seen = set()
    for xv, bands in zip(x, chart.slice_bands):
        for b in bands:
            kind = b.mode["label"].split()[0]
            ax.bar(xv, b.v_to - b.v_from, width=w, bottom=b.v_from, color=MODE_COLOURS.get(kind, "0.5"),
                   alpha=0.55, linewidth=0,
                   label=None if kind in seen else f"{MODE_NAMES.get(kind, kind)} band at a slice (exact)")
            seen.add(kind)
            if not chart.curves and b.k > 0 and b.v_to - b.v_from > 0.02 * span:
                ax.text(xv, 0.5 * (b.v_from + b.v_to), str(b.k), ha="center", va="center", fontsize=6)


MODE_MARKERS = {"aligned": ("o", "aligned (in phase, ~0 deg)"),
                "staggered": ("s", "staggered (~180 deg)"),
                "diagonal": ("^", "diagonal (phase between)"),
                "track": ("D", "one track alone (decoupled)")}


#: Fills of the peak markers of a band where one track moves alone (track 1, 2, ...).
TRACK_FILLS = ("tab:green", "tab:orange", "tab:cyan", "tab:pink")


def _plot_track_map(tm, ax=None, show_stable: bool = True):
    """Draw a several-track :class:`~stability.sweep.StabilityMap`: speed [km/h] against spots.

    Each band's mode is marked at its peak.

    Parameters
    ----------
    tm : StabilityMap
        The map of several tracks.
    ax : matplotlib Axes, optional
        Where to draw.
    show_stable : bool
        Scatter the stable grid roots.

    Returns
    -------
    matplotlib Axes
    """
    import matplotlib.pyplot as plt
    from matplotlib.collections import LineCollection
    from matplotlib.colors import LogNorm

    if ax is None:
        _, ax = plt.subplots(figsize=(10, 6.5), constrained_layout=True)
    V = tm.velocities
    m = tm.tracks
    if show_stable:
        st = tm.roots.real <= 0
        VV = np.broadcast_to(V[:, None, None], tm.roots.shape)
        ax.scatter(VV[st], tm.roots.imag[st], s=1.0, c="0.8", marker=".", rasterized=True,
                   label="stable root (grid)")
    peaks = [b.max_growth_per_rev for b in tm.bands if b.max_growth_per_rev > 0]
    hi = max(peaks, default=1e-6)
    lo = max(min(peaks, default=1e-9), hi * 1e-4)
    norm = LogNorm(lo, hi)
    cmap = plt.get_cmap("plasma_r")
    off = lambda j: (j - 0.5 * (m - 1)) * 0.22 if m > 1 else 0.0
    curves = list(tm.band_curves.items()) + [((k, -1), p) for k, p in tm.off_chain_curves.items()]
    for (k, j), pieces in curves:
        for Vb, gb, yb in pieces:
            pts = np.column_stack([Vb, np.full(Vb.shape, k + off(j))])
            segs = np.stack([pts[:-1], pts[1:]], axis=1)
            lc = LineCollection(segs, cmap=cmap, norm=norm, linewidths=4 if j >= 0 else 2, capstyle="butt")
            lc.set_array(np.clip(0.5 * (gb[:-1] + gb[1:]), lo, hi))
            ax.add_collection(lc)
    present = {}                  # legend entries of the markers drawn: key -> (marker, fill, label)
    for b in tm.bands:
        kind = b.mode["label"].split()[0]
        mk, label = MODE_MARKERS.get(kind, MODE_MARKERS["diagonal"])
        fill, key = "white", kind
        if kind == "track":       # one track alone: the track by the marker's fill, no text
            i = int(b.mode["label"].split()[1])
            fill, key = TRACK_FILLS[(i - 1) % len(TRACK_FILLS)], (kind, i)
            label = f"track {i} alone (decoupled)"
        present[key] = (mk, fill, label)
        y = b.k + off(b.branch_index - 1)
        ax.plot([b.v_max_growth], [y], mk, ms=7, mfc=fill, mec="k", mew=1.0, clip_on=False, zorder=4)
        ph = b.mode["phase_deg"][1]
        if kind != "track" and min(abs(ph), abs(abs(ph) - 180.0)) > 1.0:   # a phase not 0 or 180
            ax.annotate(f"{ph:+.0f}°", (b.v_max_growth, y), xytext=(4, 4), textcoords="offset points",
                        fontsize=7)
        ends = [v for v, o in ((b.v_from, b.open_from), (b.v_to, b.open_to)) if not o]
        ax.plot(ends, [y] * len(ends), "|", color="k", ms=8, mew=1.0, clip_on=False)
    sm = plt.cm.ScalarMappable(norm=norm, cmap=cmap)
    cb = ax.figure.colorbar(sm, ax=ax, pad=0.01)
    cb.set_label(r"growth per revolution $e^{2\pi\,\mathrm{Re}\,s}-1$ [-]")
    for key in sorted(present, key=str):
        mk, fill, label = present[key]
        ax.plot([], [], mk, ms=7, mfc=fill, mec="k", ls="none", label=f"band peak: {label}")
    ax.plot([], [], color=cmap(0.6), lw=4, label="unstable band (branch offset in y; exact edges |)")
    if tm.off_chain_curves:
        ax.plot([], [], color=cmap(0.6), lw=2, label="off-chain band: a root near a pole of K (lowest)")
    ax.set_xlim(V[0], V[-1])
    ax.set_ylim(0, int(tm.k[-1]) + 0.6)
    ax.set_xlabel("speed V [km/h]")
    ax.set_ylabel("Im s = number of spots (polygon order) on track 1 [-]")
    from .tracks import model_title
    radii = np.unique(np.asarray(tm.model.radii, float))
    ax.set_title(f"Stability map, {model_title(tm.model)}, {m} tracks, "
                 f"r = {', '.join(f'{r:.4g}' for r in (radii if radii.size > 1 else radii[:1]))} m")
    ax.grid(alpha=0.3)
    # below the axes: over the data it hides the low orders
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.09), ncol=2, fontsize=8, framealpha=0.9)
    return ax
