"""Parameter study of thesis chapter 5: each parameter at 0.8x and 1.2x its reference.

For every value: the mean wear over the last revolution relative to the
reference run, the spot number of eq. 5.1 (= eq. 2.8), the dominant harmonic of
the simulated wear, and for the quarter car the natural periods per revolution
of each mass (:theory:`tyre-models`).  Any model parameter (thesis symbols) or run
setting (``speed`` [km/h], ``duration`` [s], ``init_length`` [m], ``init_height`` [m])
can be varied.
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace as dc_replace
import math
from typing import TYPE_CHECKING

import numpy as np

from stability.budget import check_work, total
from stability.errors import ParameterError
from stability.parameters import DETAIL_SPEED, check_variable
from .simulator import Initiation, check_run, simulate, simulation_work
from stability.results import ResultMixin

if TYPE_CHECKING:
    from stability.models import QuarterCarModel, TyreModel

__all__ = ["RUN_SETTINGS", "FASTEST_FROM", "StudyRow", "ParameterStudy", "has_chapter5_study",
           "parameter_study"]

RUN_SETTINGS = ("speed", "duration", "init_length", "init_height")
#: Where a row's fastest-growing spot number comes from (SimulationResult.fastest).
FASTEST_FROM = ("the harmonic with the largest growth per revolution e^(2 pi Re s) - 1: measured "
                "in an exactly linear run, else (clipped, nonlinear) from the certified roots at "
                "the run's speed")
@dataclass
class StudyRow:
    """One value of a parameter study (thesis chapter 5, :theory:`outputs`).

    Attributes
    ----------
    value : float
        The parameter's value, in its own unit (see :data:`stability.parameters.SPECS`;
        km/h, s, m for the run settings; deg for toe and camber).
    factor : float or None
        Multiple of the reference value [-]; None when absolute values were given.
    relative_mean_wear : float
        Mean wear over the last revolution relative to the reference run [-] (NaN
        against a zero reference).
    mean_wear_m : float
        Mean wear over the last revolution [m].
    spots_eq51 : float
        Spot number of eq. 5.1 (= eq. 2.8) [-] (spots per revolution).
    dominant_harmonic : int
        Harmonic of the largest amplitude in the simulated wear [-] (0: no spot pattern);
        after the default initiation mostly the forced response to it.
    periods_per_rev : dict
        Natural periods per revolution [-]: ``mb`` (tyre); ``mb``, ``ma``, ``ms``
        single-mass estimates and ``modal`` (true modes) for the quarter car
        (:theory:`tyre-models`).
    """
    value: float
    factor: float | None
    relative_mean_wear: float
    mean_wear_m: float
    spots_eq51: float
    dominant_harmonic: int
    periods_per_rev: dict
    fastest_growing: int = 0
    fastest_growth_per_rev: float = float("nan")


@dataclass
class ParameterStudy(ResultMixin):
    """Result of :func:`parameter_study`.

    Attributes
    ----------
    model : TyreModel or QuarterCarModel
        The reference model.
    parameter : str
        The varied parameter or run setting.
    reference : dict
        The reference run: value, ``speed_kmh`` [km/h], ``duration_s`` [s],
        ``mean_wear_m`` [m], ``spots_eq51`` [-], ``dominant_harmonic`` [-],
        ``periods_per_rev`` [-].
    rows : list of StudyRow
        One row per value.
    """

    model: object
    parameter: str
    reference: dict
    rows: list

    def to_dict(self) -> dict:
        """The study as a JSON-ready dict (a relative wear against a zero reference is null).

        Returns
        -------
        dict
        """
        return {"model": self.model.kind, "parameter": self.parameter, "reference": self.reference,
                "rows": [{"value": r.value, "factor": r.factor,
                          "relative_mean_wear": _finite_or_none(r.relative_mean_wear),
                          "mean_wear_m": r.mean_wear_m,
                          "spots_eq51": r.spots_eq51, "dominant_harmonic": r.dominant_harmonic,
                          "largest_amplitude_spots": r.dominant_harmonic,
                          "fastest_growing_spots": r.fastest_growing,
                          "fastest_growth_per_rev": _finite_or_none(r.fastest_growth_per_rev),
                          "periods_per_rev": r.periods_per_rev} for r in self.rows],
                "fastest_growing_from": FASTEST_FROM}

    def table(self) -> str:
        """The study as a text table: value, factor, relative mean wear, spots of eq. 5.1, dominant harmonic.

        Returns
        -------
        str
        """
        head = (f"{'value':>12} {'factor':>7} {'rel. mean wear':>15} {'spots eq5.1':>12} "
                f"{'fastest-growing':>15} {'growth/rev':>11} {'largest amp.':>12}")
        lines = [f"parameter study of '{self.parameter}' ({self.model.kind} model)", head]
        for r in self.rows:
            f = "" if r.factor is None else f"{r.factor:.3g}"
            dom = f"{r.dominant_harmonic:12d}" if r.dominant_harmonic else f"{'none':>12}"
            lines.append(f"{r.value:12.6g} {f:>7} {r.relative_mean_wear:15.4f} {r.spots_eq51:12.3f} "
                         f"{r.fastest_growing:15d} {r.fastest_growth_per_rev:11.3e} {dom}")
        lines.append("fastest-growing: " + FASTEST_FROM + "; largest amp.: the harmonic of the "
                     "largest simulated wear (mostly the response to the initiation)")
        return "\n".join(lines)

    def table_csv(self) -> str:
        """The study as CSV, one row per value (the columns of :meth:`table`, full precision).

        Returns
        -------
        str
            Columns value (the parameter's unit), factor [-] (empty for absolute values),
            relative_mean_wear [-], mean_wear_m [m], spots_eq51 [-], fastest_growing [-],
            fastest_growth_per_rev [-], largest_amplitude_spots [-].
        """
        num = lambda x: "" if x is None or not np.isfinite(x) else repr(float(x))
        rows = ["value,factor,relative_mean_wear,mean_wear_m,spots_eq51,fastest_growing,"
                "fastest_growth_per_rev,largest_amplitude_spots"]
        for r in self.rows:
            rows.append(f"{num(r.value)},{num(r.factor)},{num(r.relative_mean_wear)},{num(r.mean_wear_m)},"
                        f"{num(r.spots_eq51)},{int(r.fastest_growing)},{num(r.fastest_growth_per_rev)},"
                        f"{int(r.dominant_harmonic)}")
        return "\n".join(rows) + "\n"

    def __repr__(self) -> str:
        return (f"ParameterStudy({self.model.kind} '{getattr(self.model, 'name', '')}', "
                f"{self.parameter}: {len(self.rows)} value(s) "
                + ", ".join(f"{r.value:g} -> x{r.relative_mean_wear:.3f}" for r in self.rows[:5])
                + (", ..." if len(self.rows) > 5 else "") + ")")

    def plot(self, ax=None):
        """Mean wear relative to the reference against the parameter's value.

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Where to draw (default: a new 7 x 4.5 in figure).

        Returns
        -------
        matplotlib.axes.Axes
        """
        import matplotlib.pyplot as plt
        if ax is None:
            _, ax = plt.subplots(figsize=(7, 4.5), constrained_layout=True)
        x = [r.value for r in self.rows]
        ax.plot(x, [r.relative_mean_wear for r in self.rows], "o-")
        ax.axhline(1.0, color="0.5", lw=0.8)
        ax.set_xlabel(f"{self.parameter} [{_unit(self.parameter)}]")
        ax.set_ylabel("mean wear relative to the reference [-]")
        ref = self.reference
        ax.set_title(f"Parameter study of {self.parameter} ({self.model.kind} model), "
                     f"{ref['speed_kmh']:g} km/h, {ref['duration_s']:g} s")
        ax.grid(alpha=0.3)
        return ax


def _finite_or_none(x):
    """JSON has no NaN: a relative wear against a zero reference is null."""
    return float(x) if np.isfinite(x) else None


def _unit(name):
    from stability.parameters import SPECS
    return {"speed": "km/h", "duration": "s", "init_length": "m", "init_height": "m"}.get(
        name, SPECS[name].unit if name in SPECS else "-")


def _periods(model, speed):
    p = model.periods_per_revolution(speed)
    out = {k: float(v) for k, v in p.items() if k != "modal"}
    if "modal" in p:                      # the quarter car: the true modes too
        out["modal"] = [float(x) for x in np.ravel(p["modal"])]
    return out


def has_chapter5_study(model) -> bool:
    """Whether the thesis' chapter-5 study applies: the model gives one belt's eq. 5.1 spot
    estimate (``spots_eq28``); several tracks are studied by their map's exact bands.

    Parameters
    ----------
    model : model

    Returns
    -------
    bool
    """
    return callable(getattr(model, "spots_eq28", None))


def parameter_study(model: TyreModel | QuarterCarModel, vary: str, factors: Sequence[float] | None = None,
                    values: Sequence[float] | None = None, speed: float = DETAIL_SPEED,
                    duration: float = 100.0, initiation: Initiation | None = None,
                    reference_run=None, force: bool = False, **sim_options) -> ParameterStudy:
    """Simulate ``model`` with one parameter or run setting varied (thesis chapter 5).

    Every value is checked before any simulation starts.

    Parameters
    ----------
    model : TyreModel or QuarterCarModel
        The reference model (scalar parameters).
    vary : str
        Thesis symbol (``kb``, ``alpha``, ...) or run setting (``speed``, ``duration``,
        ``init_length``, ``init_height``).
    factors : sequence of float, optional
        Multiples of the reference value [-] (default 0.8, 1.0, 1.2).
    values : sequence of float, optional
        Absolute values in the parameter's unit instead of factors (e.g. toe 0, -1,
        -2.5 deg).
    speed : float
        Reference speed [km/h].
    duration : float
        Reference duration [s].
    initiation : Initiation, optional
        Reference initiation (default 1 cm x 1 mm from the tyre).
    reference_run : SimulationResult, optional
        The reference run, already simulated with exactly these settings (a report's
        studies share one); default: simulated here.
    force : bool
        Go on even when the runs together are estimated above the budget
        (:mod:`stability.budget`).
    **sim_options
        Passed to :func:`simulate` (nonlinear, clip, samples_per_rev, ...).

    Returns
    -------
    ParameterStudy

    Raises
    ------
    ParameterError
        Both ``factors`` and ``values``, an empty list, or a key that names a choice
        (``mf_variant``, ``wear_law``, ``patch_pressure``) as ``vary`` (``name``
        ``"vary"``); ``vary`` is not a parameter of the model or a run setting
        (``"vary"``), a value makes the model or the run invalid (named with the value;
        ``name`` ``"values"`` or ``"factors"``), or a several-track model (the study's
        eq. 5.1 spot estimates are one track's).
    WorkBudgetError
        The runs together are estimated above the budget and not ``force``.
    ContactLossError
        A run loses contact (see :func:`simulate`).
    """
    if not has_chapter5_study(model):
        raise ParameterError(f"wear-study takes one-track models (tyre, quarter car, vehicle): its "
                             f"eq. 5.1 spot estimate is one belt's; '{getattr(model, 'name', 'model')}' "
                             f"has {model.m} tracks: run wear-sim for each value, or stability-report "
                             "--study (the exact bands)")
    if factors is not None and values is not None:
        raise ParameterError("give factors or values, not both", name="values")
    if not isinstance(vary, str):
        raise ParameterError(f"vary = {vary!r} must be a parameter name or a run setting", name="vary")
    if vary not in RUN_SETTINGS:
        try:
            model.check_parameter(vary)
            check_variable(vary)
        except ParameterError as exc:
            raise ParameterError(f"vary = {vary!r}: {exc}", name="vary") from None
    init = (Initiation() if initiation is None else initiation).for_model(model)
    base = {"speed": speed, "duration": duration, "init_length": init.length,
            "init_height": init.height}
    if vary in RUN_SETTINGS:
        ref_value = float(base[vary])
    elif vary in model.parameters():
        ref_value = float(model.parameters()[vary])
    elif vary in ("Cwear", "kappa"):           # computed unless pinned: vary about the computed one
        ref_value = float(model.cwear if vary == "Cwear" else model.kappa)
    else:
        raise ParameterError(f"vary = {vary!r}: cannot vary '{vary}'", name="vary")
    if values is None:
        factors = [0.8, 1.0, 1.2] if factors is None else list(factors)
        if not factors:
            raise ParameterError("factors must not be empty", name="factors")
        try:
            vals = [ref_value * float(f) for f in factors]
        except (TypeError, ValueError):
            raise ParameterError(f"factors = {factors!r} must be numbers", name="factors") from None
    else:
        try:
            vals = [float(v) for v in values]
        except (TypeError, ValueError):
            raise ParameterError(f"values = {values!r} must be numbers", name="values") from None
        if not vals:
            raise ParameterError("values must not be empty", name="values")
        factors = [None] * len(vals)

    def settings_of(value):
        """Model and run settings for one value of the varied quantity.

        Parameters
        ----------
        value : float
            The value, in the varied quantity's unit.

        Returns
        -------
        model : TyreModel or QuarterCarModel
        settings : dict
            ``speed`` [km/h], ``duration`` [s], ``init_length`` [m], ``init_height`` [m].
        """
        settings = dict(base)
        m = model
        if vary in RUN_SETTINGS:
            settings[vary] = value
        else:
            m = model.replace(**{vary: value})
        return m, settings

    # every value is checked before any simulation starts, then the work of all the runs
    samples = sim_options.get("samples_per_rev", 4096)
    check_run(speed, duration, samples)        # the reference settings themselves (named)
    works = []
    for value in ([ref_value] if reference_run is None else []) + vals:
        try:
            if not math.isfinite(value):
                raise ParameterError("not a finite number")
            m, settings = settings_of(value)
            _ = m.cwear
            check_run(settings["speed"], settings["duration"], samples)
            dc_replace(init, length=settings["init_length"], height=settings["init_height"])
        except ParameterError as exc:      # named by the list the value came from
            raise ParameterError(str(exc) if exc.name == vary else f"{vary} = {value:g}: {exc}",
                                 name="values" if values is not None else "factors") from None
        works.append(simulation_work(m, settings["speed"], settings["duration"], samples,
                                     sim_options.get("kmax", 30)))
    check_work(total(works, f"{len(works)} runs of duration = {duration:g} s with samples_per_rev = "
                            f"{samples}", ("duration", "samples_per_rev", "speed")), force)

    def run(value):
        """Simulate one value of the varied quantity.

        Parameters
        ----------
        value : float
            The value, in the varied quantity's unit.

        Returns
        -------
        model : TyreModel or QuarterCarModel
        settings : dict
            As :func:`settings_of` returns them.
        result : SimulationResult
        """
        m, settings = settings_of(value)
        ini = dc_replace(init, length=settings["init_length"], height=settings["init_height"])
        res = simulate(m, settings["speed"], settings["duration"], initiation=ini, force=True,
                       **sim_options)                     # the whole study was checked
        return m, settings, res

    if reference_run is not None:          # the same reference run, shared by several studies
        m0, s0, ref = model, dict(base), reference_run
    else:
        m0, s0, ref = run(ref_value)
    ref_mean = ref.mean_wear_m
    k0, g0, _ = ref.fastest()
    reference = {"value": ref_value, "speed_kmh": s0["speed"], "duration_s": s0["duration"],
                 "mean_wear_m": ref_mean, "spots_eq51": float(m0.spots_eq28(s0["speed"])),
                 "dominant_harmonic": ref.spots, "largest_amplitude_spots": ref.spots,
                 "fastest_growing_spots": k0, "fastest_growth_per_rev": g0,
                 "periods_per_rev": _periods(m0, s0["speed"])}
    rows = []
    for value, factor in zip(vals, factors):
        if value == ref_value:
            m, s, res = m0, s0, ref
            k, g = k0, g0
        else:
            m, s, res = run(value)
            k, g, _ = res.fastest()
        rows.append(StudyRow(value=float(value), factor=factor,
                             relative_mean_wear=res.mean_wear_m / ref_mean if ref_mean else float("nan"),
                             mean_wear_m=res.mean_wear_m, spots_eq51=float(m.spots_eq28(s["speed"])),
                             dominant_harmonic=res.spots, periods_per_rev=_periods(m, s["speed"]),
                             fastest_growing=k, fastest_growth_per_rev=g))
    return ParameterStudy(model=model, parameter=vary, reference=reference, rows=rows)
