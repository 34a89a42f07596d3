"""How fast a spot pattern grows over distance, and the tread wear rate a wear coefficient implies.

One definition for every table, JSON, chart and report (:theory:`outputs, wear-laws`):

* the **amplitude factor per 1000 km** A = (1 + g)^(1e6/(2*pi*r)) = e^(2*pi*Re s * 1e6/(2*pi*r)),
  with g = e^(2*pi*Re s) - 1 the growth per revolution and 1e6/(2*pi*r) the revolutions in
  1000 km: the spot amplitude is A times larger after 1000 km (A = 1.01: one per cent more;
  A = 2: doubled);
* the **doubling distance** d = 1000 km * ln 2 / ln A: the distance over which the amplitude
  doubles.
  Both scale with the wear coefficient kappa, so they are a real tyre's only when kappa is
  calibrated to a real tread wear.
* **implied uniform wear** h [mm per 1000 km]: Sueoka's law lays down the uniform wear
  U0 = kappa*Fn0/n per revolution (kappa_s = n*U0/Fn0), i.e.
  h = kappa*Fn0/n * 1e6/(2*pi*r) * 1e3 mm per 1000 km.  Veen's local law lays down no
  uniform wear (W = 0 at Fn0, section 4); for it h is the uniform wear Sueoka's law with
  the same kappa would mean: the scale of the growth rates in tread terms.

Real tread wear is about 0.01-2 mm per 1000 km (:data:`REAL_WEAR_RANGE`); outside it
:func:`wear_rate_warning` gives one line saying how to calibrate (``wear_law=sueoka``,
``uniform_wear``).  The thesis' kappa (6.05e-11 m/N) means about 128 mm per 1000 km.
"""
from __future__ import annotations

import math
import warnings

import numpy as np

__all__ = ["GROWTH_DEFINITION", "REAL_WEAR_RANGE", "WearRateWarning", "implied_uniform_wear",
           "wear_rate_text", "wear_rate_warning", "warn_wear_rate", "calibration_json",
           "revolutions_per_1000km", "log10_amplitude_per_1000km", "amplitude_per_1000km",
           "doubling_km", "amplitude_text", "growth_json"]

#: The one definition of the growth over distance, printed wherever it is shown.
GROWTH_DEFINITION = ("x/1000 km = (1 + growth/rev)^(1e6/(2 pi r)): the factor the spot amplitude grows "
                     "by over 1000 km; doubles in = the distance over which it doubles, "
                     "1000 km * ln 2 / ln(x/1000 km)")


def revolutions_per_1000km(r: float) -> float:
    """Revolutions of a wheel of radius r [m] in 1000 km [-]: 1e6/(2*pi*r).

    Parameters
    ----------
    r : float
        Radius [m].

    Returns
    -------
    float
    """
    return 1e6 / (2 * math.pi * float(r))


def log10_amplitude_per_1000km(growth_per_rev: float, r: float) -> float:
    """log10 of the amplitude factor per 1000 km (finite where the factor itself overflows).

    Parameters
    ----------
    growth_per_rev : float
        Growth per revolution g = e^(2*pi*Re s) - 1 [-].
    r : float
        Radius [m] (track 1's).

    Returns
    -------
    float
        log10 A [-] (-inf for g = -1).
    """
    g = float(growth_per_rev)
    if g <= -1.0:
        return -math.inf
    return revolutions_per_1000km(r) * math.log1p(g) / math.log(10.0)


def amplitude_per_1000km(growth_per_rev: float, r: float) -> float:
    """The amplitude factor per 1000 km, A = (1 + g)^(1e6/(2*pi*r)) [-] (inf past 1e308).

    Parameters
    ----------
    growth_per_rev : float
        Growth per revolution g [-].
    r : float
        Radius [m] (track 1's).

    Returns
    -------
    float
    """
    x = log10_amplitude_per_1000km(growth_per_rev, r)
    return 10.0 ** x if x < 308.0 else math.inf


def doubling_km(growth_per_rev: float, r: float) -> float:
    """The distance [km] over which the amplitude doubles: 1000 km * ln 2 / ln A (inf for g <= 0).

    Parameters
    ----------
    growth_per_rev : float
        Growth per revolution g [-].
    r : float
        Radius [m] (track 1's).

    Returns
    -------
    float
    """
    g = float(growth_per_rev)
    if not g > 0:
        return math.inf
    return 1000.0 * math.log(2.0) / (revolutions_per_1000km(r) * math.log1p(g))


def amplitude_text(growth_per_rev: float, r: float) -> str:
    """The amplitude factor per 1000 km for a table: 4 significant digits of its excess over 1
    near 1 (1.000027), 4 digits (97.39, 1.811e+04), or 10^x past a billion.

    Parameters
    ----------
    growth_per_rev : float
        Growth per revolution g [-].
    r : float
        Radius [m] (track 1's).

    Returns
    -------
    str
    """
    x = log10_amplitude_per_1000km(growth_per_rev, r)
    if x >= 9.0:
        return f"10^{x:.1f}"
    a = 10.0 ** x
    if 1.0 < a < 1.1:                                      # how much above 1, to 2 digits
        dec = min(12, max(4, 1 - math.floor(math.log10(a - 1.0))))
        return f"{a:.{dec}f}"
    return f"{a:.4g}"


def growth_json(growth_per_rev: float, r: float) -> dict:
    """The growth over distance as JSON-ready numbers (None where a float overflows).

    Parameters
    ----------
    growth_per_rev : float
        Growth per revolution g [-].
    r : float
        Radius [m] (track 1's).

    Returns
    -------
    dict
        ``amplitude_per_1000km`` [-] (None past 1e308), ``log10_amplitude_per_1000km`` [-],
        ``doubling_km`` [km] (None where it does not grow).
    """
    a = amplitude_per_1000km(growth_per_rev, r)
    d = doubling_km(growth_per_rev, r)
    return {"amplitude_per_1000km": a if math.isfinite(a) else None,
            "log10_amplitude_per_1000km": log10_amplitude_per_1000km(growth_per_rev, r),
            "doubling_km": d if math.isfinite(d) else None}
#: Uniform tread wear of real tyres [mm per 1000 km] (low: trucks, high: hard driving).
REAL_WEAR_RANGE = (0.01, 2.0)


class WearRateWarning(UserWarning):
    """The wear coefficient implies a tread wear far outside real tyres'."""


def implied_uniform_wear(model) -> np.ndarray:
    """Uniform tread wear [mm per 1000 km] that each track's kappa means under Sueoka's law.

    h_i = kappa_i*Fn0_i/n_i * 1e6/(2*pi*r_i) * 1e3 (:theory:`wear-laws`, U0 = kappa*Fn0/n per
    revolution); for Veen's law, which lays down no uniform wear, the same formula: the
    uniform wear Sueoka's law with the same kappa would mean.

    Parameters
    ----------
    model : model
        Any model with scalar parameters (one track or several).

    Returns
    -------
    np.ndarray (m,)
        h per track, track 1 first [mm per 1000 km] (NaN where kappa is undefined).
    """
    m = model.m
    try:
        kappa = np.broadcast_to(np.asarray(model.kappa, dtype=float).ravel(), (m,))
    except (ValueError, ArithmeticError, TypeError):
        return np.full(m, math.nan)
    Fn0 = np.broadcast_to(np.asarray(model.Fn0, dtype=float).ravel(), (m,))
    n = np.broadcast_to(np.asarray(getattr(model, "n", 1.0), dtype=float).ravel(), (m,))
    r = np.broadcast_to(np.asarray(model.radii, dtype=float).ravel(), (m,))
    return kappa * Fn0 / n * 1e6 / (2 * math.pi * r) * 1e3


_LAW_NAMES = {"veen": "Veen's law", "combined": "the combined law", "sueoka": "Sueoka's law"}


def _law_text(law: str, h: float) -> str:
    if law == "sueoka":
        return f"Sueoka's law, uniform tread wear {h:.4g} mm per 1000 km"
    return (_LAW_NAMES.get(law, law) + (", no uniform wear" if law == "veen" else "")
            + f"; its kappa in Sueoka's law: {h:.4g} mm per 1000 km")


def wear_rate_text(model) -> str:
    """One line: the wear rate the model implies and what it means for its law (per track).

    Parameters
    ----------
    model : model
        Any model with scalar parameters.

    Returns
    -------
    str
    """
    h = implied_uniform_wear(model)
    laws = list(model.wear_laws)
    if len(set(laws)) == 1 and np.allclose(h, h[0], rtol=1e-12, atol=0, equal_nan=True):
        every = f" (every track, {len(laws)})" if len(laws) > 1 else ""
        return "wear rate" + every + ": " + _law_text(laws[0], float(h[0]))
    return "wear rate: " + "; ".join(f"track {i + 1}: " + _law_text(law, float(x))
                                     for i, (x, law) in enumerate(zip(h, laws)))


def wear_rate_warning(model) -> str | None:
    """The one-line warning when the implied wear is far outside real tread wear, else None.

    Parameters
    ----------
    model : model
        Any model with scalar parameters.

    Returns
    -------
    str or None
    """
    h = implied_uniform_wear(model)
    lo, hi = REAL_WEAR_RANGE
    bad = [i for i, x in enumerate(h) if math.isfinite(x) and not lo <= abs(x) <= hi]
    if not bad:
        return None
    i = bad[0]
    which = f" of track {i + 1}" if model.m > 1 else ""
    kappa = float(np.ravel(model.kappa)[i])
    return (f"the wear coefficient{which} kappa = {kappa:.3g} m/N means {h[i]:.3g} mm of tread per "
            f"1000 km (real treads: {lo:g}-{hi:g}), so the growth per 1000 km is not a real tread's; "
            "calibrate with --set wear_law=sueoka --set uniform_wear=H (H: the tread wear in mm per "
            "1000 km) or pin --set kappa=...")


def warn_wear_rate(model) -> None:
    """Issue :func:`wear_rate_warning` as a :class:`WearRateWarning` (nothing if in range).

    Parameters
    ----------
    model : model
        Any model with scalar parameters.
    """
    text = wear_rate_warning(model)
    if text is not None:
        warnings.warn(text, WearRateWarning, stacklevel=2)


def calibration_json(model) -> dict:
    """The definition and the implied wear rate as JSON-ready numbers (per track).

    Parameters
    ----------
    model : model
        Any model with scalar parameters.

    Returns
    -------
    dict
        ``growth_definition``, ``wear_law`` and ``implied_uniform_wear_mm_per_1000km``
        (per track; numbers for one track), ``implied_uniform_wear_meaning``,
        ``real_wear_range_mm_per_1000km`` and ``warning`` (None when in range).
    """
    h = [float(x) if math.isfinite(x) else None for x in implied_uniform_wear(model)]
    laws = list(model.wear_laws)
    one = len(laws) == 1                      # one track: numbers, not lists (as every output)
    return {"growth_definition": GROWTH_DEFINITION, "wear_law": laws[0] if one else laws,
            "implied_uniform_wear_mm_per_1000km": h[0] if one else h,
            "implied_uniform_wear_meaning": wear_rate_text(model),
            "real_wear_range_mm_per_1000km": list(REAL_WEAR_RANGE),
            "warning": wear_rate_warning(model)}
