"""Drawing the simulation results: :class:`~simulate.simulator.SimulationResult` panels.

Compute first, draw second: the result holds the numbers, these functions draw them
(matplotlib imported inside).  Each takes the result and an Axes (or a Figure for
:func:`plot_simulation`) and returns what it drew on.
"""
from __future__ import annotations

import textwrap

import numpy as np

__all__ = ["plot_simulation", "plot_wear", "plot_contour", "plot_history", "plot_force",
           "plot_displacements", "plot_tread", "track_labels"]


def _law_and_model(result) -> str:
    """"tyre model, Veen's law": the model and the wear law, for titles."""
    return f"{result.model.kind} model, {'Sueoka' if result.sueoka else 'Veen'}'s law"


def _force_axis(ax) -> None:
    """Force ticks in plain N (no offset text such as +4e3)."""
    ax.ticklabel_format(axis="y", useOffset=False, style="plain")


def plot_simulation(result, fig=None):
    """The tread unrolled over five panels: wear against angle, polar contour, wear against
    time, normal force (or the masses' displacements), any number of tracks.

    Parameters
    ----------
    result : SimulationResult
        The simulation.
    fig : matplotlib Figure, optional
        Where to draw (a new figure if None).

    Returns
    -------
    matplotlib Figure
    """
    import matplotlib.pyplot as plt

    if fig is None:
        fig = plt.figure(figsize=(12, 11), constrained_layout=True)
    gs = fig.add_gridspec(3, 2, height_ratios=[0.45 + 0.2 * result.m, 1.0, 1.0])
    # the panels in the order of the one-track figure (wear first), the tread unrolled on top
    ax1 = fig.add_subplot(gs[1, 0])
    ax2 = fig.add_subplot(gs[1, 1], projection="polar")
    ax3 = fig.add_subplot(gs[2, 0])
    ax4 = fig.add_subplot(gs[2, 1])
    plot_tread(result, fig.add_subplot(gs[0, :]))
    plot_wear(result, ax1)
    plot_contour(result, ax2)
    plot_history(result, ax3)
    if len(result.displacements_m) > 1:           # several masses (quarter car): their motion
        plot_displacements(result, ax4)
    else:
        plot_force(result, ax4)
    kind = "nonlinear" if result.nonlinear else "linear"
    law = ("Sueoka's law (material removed)" if result.sueoka else
           "combined law (Veen + Sueoka)" if result.combined else "Veen's law")
    lengths = np.ravel(getattr(result.model, "patch_length", 0.0)).astype(float)
    contact = (f"{', '.join(f'{x * 1e3:g}' for x in lengths)} mm {result.model.patch_pressure} patch"
               if np.max(lengths) > 0 else "point contact")
    run = (f"{result.speed_kmh:g} km/h, {result.duration_s:.1f} s ({result.revolutions} revolutions), "
           f"{result.initiation.source} initiation; {result.spots_text()}")
    fig.suptitle(f"{kind} {result.model.kind} model ({result.m} track{'s' if result.m > 1 else ''}), "
                 f"{law}, {contact}\n" + "\n".join(textwrap.wrap(run, 110)))
    return fig


def _um(x) -> str:
    """A length [m] per track in µm, comma-separated (one value for one track)."""
    return ", ".join(f"{float(v) * 1e6:.3g}" for v in np.ravel(x))


def _rows(a):
    """A per-track array with the tracks first (one track: one row)."""
    return np.atleast_2d(np.asarray(a))


def _columns(a):
    """A per-track history with the tracks last (one track: one column)."""
    a = np.asarray(a)
    return a[:, None] if a.ndim == 1 else a


def _around(ax, ylabel, title):
    """Axes against the position on the circumference."""
    ax.set_xlabel("position on the circumference [deg]")
    ax.set_ylabel(ylabel)
    ax.set_xlim(0, 360)
    ax.grid(alpha=0.3)
    ax.set_title(title)
    return ax


def plot_wear(result, ax):
    """Wear (or material removed) over the last revolution against the position [deg], in µm.

    Parameters
    ----------
    result : SimulationResult
        The simulation.
    ax : matplotlib Axes
        Where to draw.

    Returns
    -------
    matplotlib Axes
    """
    if result.combined:
        ax.plot(result.angle_deg, result.veen_wear_m * 1e6, label="Veen's stored wear u")
        ax.plot(result.angle_deg, result.sueoka_wear_m * 1e6, "--",
                label="Sueoka's material removed U - uniform")
        ax.plot(result.angle_deg, result.wear_m * 1e6, "k", lw=0.8,
                label="height the contact sees, u - (U - uniform)")
        ax.legend(fontsize=8)
        return _around(ax, "wear [µm]", f"both laws, last revolution (uniform "
                            f"{_um(result.uniform_wear_m)} µm removed, not shown)")
    labels = track_labels(result)
    rows = _rows(result.wear_m)
    for i, u in enumerate(rows):
        ax.plot(result.angle_deg, u * 1e6, lw=1.0, label=labels[i])
    if rows.shape[0] > 1:
        ax.legend(fontsize=8)
    if result.sueoka:
        return _around(ax, "material removed U - uniform wear [µm]",
                            f"material removed, last revolution (uniform "
                            f"{_um(result.uniform_wear_m)} µm not shown)")
    return _around(ax, "wear u after the last revolution [µm]", "wear over the last revolution")


def plot_contour(result, ax):
    """The polar wear contour on an imaginary radius R = 1.5 x max|u| (thesis Fig 3.10), µm.

    Parameters
    ----------
    result : SimulationResult
        The simulation.
    ax : matplotlib Axes
        Where to draw.

    Returns
    -------
    matplotlib Axes
    """
    R = 1.5 * max(np.max(np.abs(result.wear_m)), 1e-30)
    th = np.deg2rad(np.append(result.angle_deg, 360.0))
    rows = _rows(result.wear_m)
    labels = track_labels(result)
    colours = ["tab:red", "tab:blue", "tab:green", "tab:orange"]
    for i, w in enumerate(rows):
        u = np.append(w, w[0])
        what = "worn tread, R - (U - uniform)" if result.sueoka else "worn tread, R - u"
        ax.plot(th, (R - u) * 1e6, color=colours[i % len(colours)], lw=1.0,
                label=what + (f", {labels[i]}" if rows.shape[0] > 1 else ""))
    ax.plot(th, np.full(th.size, R * 1e6), ":", color="0.5", label="R = 1.5 max|u|")
    ax.set_ylim(0, 1.05 * (R + np.max(np.abs(rows))) * 1e6)
    from stability.modes import spot_words
    ax.set_title(("material removed, contour (radius in µm)" if result.sueoka
                  else "wear contour (radius in µm)") + f", {_law_and_model(result)}\n"
                 + (f"largest amplitude {spot_words(result.spots)}" if result.has_pattern
                    else "no spots"), pad=14)
    from matplotlib.ticker import MaxNLocator
    ax.yaxis.set_major_locator(MaxNLocator(3))
    ax.yaxis.get_major_formatter().set_useOffset(False)
    ax.set_rlabel_position(157.5)            # radius labels clear of the angle labels
    ax.tick_params(axis="y", labelsize=7)
    ax.legend(loc="lower left", fontsize=7, bbox_to_anchor=(-0.2, -0.2))
    return ax


def plot_history(result, ax):
    """Mean and maximum wear [µm] against time [s] (thesis Fig 3.15).

    Parameters
    ----------
    result : SimulationResult
        The simulation.
    ax : matplotlib Axes
        Where to draw.

    Returns
    -------
    matplotlib Axes
    """
    labels = track_labels(result)
    mean, top = _columns(result.history_mean_wear_m), _columns(result.history_max_wear_m)
    for i in range(mean.shape[1]):
        on = f", {labels[i]}" if mean.shape[1] > 1 else ""
        ax.plot(result.history_time_s, mean[:, i] * 1e6, label="mean" + on)
        ax.plot(result.history_time_s, top[:, i] * 1e6, label="maximum" + on)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("material removed - uniform [µm]" if result.sueoka else "wear [µm]")
    ax.legend()
    ax.grid(alpha=0.3)
    ax.set_title(("material removed - uniform, against time" if result.sueoka
                  else "wear against time") + f"\n({_law_and_model(result)})")
    return ax


def plot_force(result, ax):
    """Normal force Fn [N] over the last revolution (thesis Fig 3.8).

    Parameters
    ----------
    result : SimulationResult
        The simulation.
    ax : matplotlib Axes
        Where to draw.

    Returns
    -------
    matplotlib Axes
    """
    labels = track_labels(result)
    rows = _rows(result.force_N)
    for i, f in enumerate(rows):
        ax.plot(result.angle_deg, f, lw=1.0, label=labels[i])
    if rows.shape[0] > 1:
        ax.legend(fontsize=8)
    _force_axis(ax)
    return _around(ax, "normal force Fn [N]",
                   f"normal force over the last revolution\n({_law_and_model(result)})")


def plot_displacements(result, ax):
    """Displacements [µm] and the normal force [N] over the last revolution (thesis Fig 3.20).

    Parameters
    ----------
    result : SimulationResult
        The simulation.
    ax : matplotlib Axes
        Where to draw.

    Returns
    -------
    matplotlib Axes
    """
    for name, z in result.displacements_m.items():
        ax.plot(result.angle_deg, z * 1e6, label=name)
    _around(ax, "displacement from equilibrium [µm]",
                 "displacements and force over the last revolution")
    ax2 = ax.twinx()
    ax2.plot(result.angle_deg, result.force_N, color="k", lw=0.8, label="Fn")
    ax2.set_ylabel("normal force Fn [N]")
    _force_axis(ax2)
    h1, l1 = ax.get_legend_handles_labels()
    h2, l2 = ax2.get_legend_handles_labels()
    ax.legend(h1 + h2, l1 + l2, fontsize=8, loc="upper right")
    return ax


# ------------------------------------------------------------------ several tracks
def track_labels(result) -> list:
    """Names of the tracks for axes: ribs of the two-rib tyre, wheels of a wheelset, else numbers.

    Parameters
    ----------
    result : SimulationResult
        The simulation (any number of tracks).

    Returns
    -------
    list of str
        One per track, track 1 first.
    """
    names = tuple(getattr(result.model, "track_names", ()))
    if len(names) == result.m:
        return list(names)
    return [f"track {i + 1}" for i in range(result.m)]


def _unit(values_m):
    """A length unit for plots of ``values_m`` [m]: (factor, name) with the largest |value| >= 0.01."""
    top = float(np.max(np.abs(values_m))) if np.size(values_m) else 0.0
    for factor, name in ((1e6, "µm"), (1e9, "nm"), (1e12, "pm")):
        if top * factor >= 0.01:
            return factor, name
    return 1e6, "µm"


def plot_tread(result, ax):
    """The tread unrolled: position on the circumference against track, wear as colour.

    Each track is a band of colour (the stored wear of the last revolution [µm]; Sueoka's
    law: material removed beyond the uniform wear); the crests of the dominant harmonic are
    marked on each track and joined across the tracks, so spots at an angle across the tread
    (diagonal wear, :theory:`tracks`) show as slanted lines.

    Parameters
    ----------
    result : SimulationResult
        The simulation (several tracks).
    ax : matplotlib Axes
        Where to draw.

    Returns
    -------
    matplotlib Axes
    """
    Z = _rows(result.wear_m)
    m, N = Z.shape
    edges = np.append(result.angle_deg, 360.0) - 180.0 / N
    f, unit = _unit(Z)
    Z = Z * f
    # the colour range of the bulk (99.5 % of each track's samples, the largest track's), so
    # that a narrow imprint of the initiation does not wash the spots out (it saturates the
    # colour instead) and the track that wears most keeps its shades
    lim = 1.1 * (max(float(np.percentile(np.abs(z), 99.5)) for z in Z) or float(np.max(np.abs(Z))) or 1.0)
    mesh = ax.pcolormesh(edges, np.arange(m + 1) - 0.5, Z, cmap="RdBu_r", vmin=-lim, vmax=lim,
                         shading="flat", rasterized=True)
    cb = ax.figure.colorbar(mesh, ax=ax, pad=0.01, extend="both")
    cb.set_label(f"material removed - uniform [{unit}]" if result.sueoka else
                 f"height u - (U - uniform) [{unit}]" if result.combined else f"wear u [{unit}]")
    cb.ax.set_xlabel(f"[{unit}]", fontsize=7, labelpad=10)       # below the extend arrow
    ax.set_yticks(range(m), track_labels(result))
    ax.set_ylabel("track [-]")
    ax.set_ylim(m - 0.5, -0.5)
    ax.set_xlim(0, 360)
    ax.set_xlabel("position on the circumference [deg]")
    title = "tread unrolled (last revolution)"
    if result.has_pattern:
        k, crests, shift = result.crests()
        for i, c in enumerate(crests):
            ax.plot(c, np.full(c.size, i), "k.", ms=5)
        r = float(result.tracks.radii[0])
        # join each crest of track 1 to the nearest crest of each next track
        for c0 in crests[0]:
            xs, ys, prev = [c0], [0], c0
            for i in range(1, m):
                d = (crests[i] - prev + 180.0) % 360.0 - 180.0
                j = int(np.argmin(np.abs(d)))
                prev = prev + d[j]
                xs.append(prev)
                ys.append(i)
            ax.plot(xs, ys, "k-", lw=1.0, alpha=0.7)
        first = track_labels(result)[0]
        clean = lambda x, n: round(float(x), n) + 0.0          # no "-0.0", no "-0 mm"
        mm = lambda s: clean(-s / k * np.pi / 180 * r * 1e3, 0)   # the crests' offset [mm]
        offs = "\n".join(f"{label} {clean(-s / k, 1):+.1f} deg ({mm(s):+.0f} mm) from {first}, "
                         f"phase {clean(s, 1):+.1f} deg"
                         for label, s in zip(track_labels(result)[1:], shift[1:]))
        title += (f"\n{k}-spot crests (dots, joined across the tracks):\n{offs}" if offs else
                  f"\n{k}-spot crests (dots)")
    sec = ax.secondary_xaxis("top", functions=(lambda d: d * np.pi / 180 * float(result.tracks.radii[0]),
                                               lambda x: x * 180 / np.pi / float(result.tracks.radii[0])))
    sec.set_xlabel("along the circumference [m]")
    ax.set_title(title, fontsize=9)
    return ax


