"""Stability chart of a several-track model: speed against one parameter (:theory:`tracks`).

For each of ``slices`` parameter values the exact bands of the several-track map
(:func:`stability.sweep.stability_map`: closed-form edges per branch with equal radii,
bisected certified roots with unequal ones) are computed; the chart draws each band
as a bar at its parameter value, so the regions are exact in speed and sampled in the
parameter (any parameter: ``rib_split``, a track's radius ``radius_2`` or ``dr``, a
mode's frequency ``mode_f_3``, ...).  Each bar is coloured by its mode (aligned,
staggered, diagonal, one track alone).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import ParameterError
from .tracks import model_title
from .results import ResultMixin

__all__ = ["TrackChart", "track_chart"]

_UNITS = {"rib_split": "-", "b": "m", "Ix": "kg m^2", "cth": "Nm/rad", "kth": "Nms/rad", "radius": "m",
          "dr": "m", "mode_f": "Hz", "mode_mass": "kg", "mode_zeta": "-", "mode_shape": "-", "kH": "N/m",
          "m_r": "kg", "m_s": "kg", "k_p": "N/m", "k_b": "N/m", "c_p": "Ns/m", "c_b": "Ns/m",
          "uniform_wear": "mm per 1000 km", "kappa": "m/N", "Fn0": "N", "patch_length": "m"}


def _unit(name: str) -> str:
    """The unit of a several-track parameter (``NAME_i`` as NAME), else the one-track spec's."""
    from .parameters import SPECS
    base = name.rstrip("0123456789").rstrip("_") if name[-1:].isdigit() else name
    if base in _UNITS:
        return _UNITS[base]
    return SPECS[base].unit if base in SPECS else "-"


MODE_COLOURS = {"aligned": "tab:blue", "staggered": "tab:red", "diagonal": "tab:green", "track": "tab:purple"}


@dataclass
class TrackChart(ResultMixin):
    """Result of :func:`track_chart`.

    Attributes
    ----------
    model : TracksModel
        The reference model.
    parameter : str
        The varied parameter.
    values : np.ndarray
        Its values [unit of the parameter].
    velocities : tuple
        (vmin, vmax) [km/h].
    slice_bands : list of list of TrackBand
        The exact bands at each value.
    failed : list of float
        Parameter values whose map failed a check.
    """

    model: object
    parameter: str
    values: np.ndarray
    velocities: tuple
    slice_bands: list
    failed: list

    @property
    def converged(self) -> bool:
        """True when every slice's map passed its checks."""
        return not self.failed

    def to_dict(self) -> dict:
        """The chart as JSON: per parameter value its bands (speeds [km/h], branch, mode).

        Returns
        -------
        dict
        """
        return {"model": self.model.kind, "tracks": self.model.m, "parameter": self.parameter,
                "values": [float(x) for x in self.values],
                "velocities_kmh": [float(self.velocities[0]), float(self.velocities[1])],
                "slices": [{"value": float(x), "bands": [b.as_dict() for b in bands]}
                           for x, bands in zip(self.values, self.slice_bands)],
                "failed_values": [float(x) for x in self.failed]}

    def plot(self, ax=None):
        """Draw the chart: parameter on x, speed [km/h] on y, bands as bars coloured by mode.

        Parameters
        ----------
        ax : matplotlib Axes, optional
            Where to draw.

        Returns
        -------
        matplotlib Axes
        """
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots(figsize=(9, 6.5), constrained_layout=True)
        x = self.values
        w = 0.8 * (np.min(np.diff(x)) if x.size > 1 else 1.0)
        for xv, bands in zip(x, self.slice_bands):
            for b in bands:
                kind = b.mode["label"].split()[0]
                ax.bar(xv, b.v_to - b.v_from, width=w, bottom=b.v_from, color=MODE_COLOURS.get(kind, "0.5"),
                       alpha=0.55, linewidth=0)
                if b.k > 0 and b.v_to - b.v_from > 0.02 * (self.velocities[1] - self.velocities[0]):
                    ax.text(xv, 0.5 * (b.v_from + b.v_to), str(b.k), ha="center", va="center", fontsize=6)
        for kind, c in MODE_COLOURS.items():
            ax.bar([np.nan], [np.nan], color=c, alpha=0.55,
                   label={"track": "one track alone"}.get(kind, kind) + " band (number: spots k)")
        ax.set_xlim(x[0] - w, x[-1] + w)
        ax.set_ylim(*self.velocities)
        ax.set_xlabel(f"{self.parameter} [{_unit(self.parameter)}]")
        ax.set_ylabel("speed V [km/h]")
        ax.set_title(f"Stability chart, {model_title(self.model)}: unstable bands against "
                     f"{self.parameter} (exact in speed, {x.size} values)")
        ax.grid(alpha=0.3)
        ax.legend(loc="lower left", fontsize=8, framealpha=0.9)
        return ax


def track_chart(model, parameter: str, lo: float, hi: float, vmin: float, vmax: float, kmax: int = 15,
                slices: int = 21, dv: float | None = None, force: bool = False) -> TrackChart:
    """The unstable bands of a several-track model at ``slices`` values of one parameter.

    Parameters
    ----------
    model : TracksModel
        The reference model.
    parameter : str
        Any parameter ``replace`` takes (``rib_split``, ``radius_2``, ``dr``, ``mode_f_3``, ...).
    lo, hi : float
        Its range [unit of the parameter].
    vmin, vmax : float
        Speed range [km/h].
    kmax : int
        Highest spot number.
    slices : int
        Number of parameter values (>= 2).
    dv : float, optional
        Speed grid of each map [km/h] (default (vmax - vmin)/100; the bands are exact anyway).
    force : bool
        Go on even when the work is estimated above the budget (:mod:`stability.budget`).

    Returns
    -------
    TrackChart

    Raises
    ------
    ParameterError
        An unknown parameter (``name`` ``"parameter"``), a range end that is not a valid
        model (``"prange"``), slices < 2 (``"slices"``), or bad speed arguments.
    WorkBudgetError
        The chart is estimated above the budget and not ``force``.
    """
    from .budget import check_work, track_chart_work
    from .sweep import check_sweep_arguments, stability_map
    try:
        model.check_parameter(parameter)
    except ParameterError as exc:
        raise ParameterError(f"parameter = {parameter!r}: {exc}", name="parameter") from None
    if isinstance(slices, bool) or not isinstance(slices, (int, np.integer)) or slices < 2:
        raise ParameterError(f"slices = {slices!r} is outside the allowed range: an integer >= 2",
                             name="slices")
    if not (np.isfinite(lo) and np.isfinite(hi) and lo < hi):
        raise ParameterError(f"prange = {lo:g} {hi:g} must be two finite numbers, low < high",
                             name="prange")
    for end in (lo, hi):
        try:
            _ = model.replace(**{parameter: end}).kappa
        except ParameterError as exc:
            raise ParameterError(f"prange end {parameter} = {end:g}: {exc}", name="prange") from None
    values = np.linspace(lo, hi, int(slices))
    if dv is None and all(isinstance(v, (int, float)) and np.isfinite(v) for v in (vmin, vmax)):
        dv = (vmax - vmin) / 100.0
    check_sweep_arguments(vmin, vmax, dv, kmax)
    check_work(track_chart_work(model, float(vmin), float(vmax), float(dv), int(kmax), int(slices)),
               force)
    bands, failed = [], []
    for x in values:
        mp = stability_map(model.replace(**{parameter: float(x)}), vmin, vmax, dv=dv, kmax=kmax,
                           progress=False, force=True)        # the whole chart was checked
        bands.append(mp.bands)
        if not mp.converged:
            failed.append(float(x))
    return TrackChart(model=model, parameter=parameter, values=values, velocities=(vmin, vmax),
                      slice_bands=bands, failed=failed)
