"""Drawing the simulation results: :class:`~simulate.simulator.SimulationResult` panels.

Compute first, draw second: the result holds the numbers, these functions draw them
(matplotlib imported inside).  Each takes the result and an Axes (or a Figure for
:func:`plot_simulation`) and returns what it drew on.
"""
from __future__ import annotations

import numpy as np

__all__ = ["plot_simulation", "plot_wear", "plot_contour", "plot_history", "plot_force",
           "plot_displacements"]


def _law_and_model(result) -> str:
    """"tyre model, Veen's law": the model and the wear law, for titles."""
    return f"{result.model.kind} model, {'Sueoka' if result.sueoka else 'Veen'}'s law"


def _force_axis(ax) -> None:
    """Force ticks in plain N (no offset text such as +4e3)."""
    ax.ticklabel_format(axis="y", useOffset=False, style="plain")


def plot_simulation(result, fig=None):
    """Four panels: wear against angle, polar contour, wear against time, normal force.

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
        fig = plt.figure(figsize=(12, 9), constrained_layout=True)
    ax1 = fig.add_subplot(2, 2, 1)
    plot_wear(result, ax1)
    ax2 = fig.add_subplot(2, 2, 2, projection="polar")
    plot_contour(result, ax2)
    ax3 = fig.add_subplot(2, 2, 3)
    plot_history(result, ax3)
    ax4 = fig.add_subplot(2, 2, 4)
    if result.displacements_m and result.model.kind == "quarter-car":
        plot_displacements(result, ax4)
    else:
        plot_force(result, ax4)
    kind = "nonlinear" if result.nonlinear else "linear"
    law = "Sueoka's law (material removed)" if result.sueoka else "Veen's law"
    patch = float(getattr(result.model, "patch_length", 0.0))
    contact = (f"{patch * 1e3:g} mm {result.model.patch_pressure} patch" if patch > 0
               else "point contact")
    fig.suptitle(f"{kind} {result.model.kind} model, {law}, {contact}\n{result.speed_kmh:g} km/h, "
                 f"{result.duration_s:.1f} s ({result.revolutions} revolutions), "
                 f"{result.initiation.source} initiation; {result.spots_text()}")
    return fig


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
    ax.plot(result.angle_deg, result.wear_m * 1e6)
    if result.sueoka:
        return _around(ax, "material removed U - uniform wear [µm]",
                            f"material removed, last revolution (uniform "
                            f"{result.uniform_wear_m * 1e6:.3g} µm not shown)")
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
    u = np.append(result.wear_m, result.wear_m[0])
    ax.plot(th, (R - u) * 1e6, color="tab:red",
            label="worn tread, R - (U - uniform)" if result.sueoka else "worn tread, R - u")
    ax.plot(th, np.full(th.size, R * 1e6), ":", color="0.5", label="R = 1.5 max|u|")
    ax.set_ylim(0, 1.05 * (R + np.max(np.abs(u))) * 1e6)
    from .simulator import spot_words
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
    ax.plot(result.history_time_s, result.history_mean_wear_m * 1e6, label="mean")
    ax.plot(result.history_time_s, result.history_max_wear_m * 1e6, label="maximum")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("material removed - uniform [µm]" if result.sueoka else "wear [µm]")
    ax.legend()
    ax.grid(alpha=0.3)
    ax.set_title(("material removed - uniform, against time" if result.sueoka
                  else "wear against time") + f" ({_law_and_model(result)})")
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
    ax.plot(result.angle_deg, result.force_N)
    _force_axis(ax)
    return _around(ax, "normal force Fn [N]",
                   f"normal force over the last revolution ({_law_and_model(result)})")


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
