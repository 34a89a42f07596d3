"""Parameter names, units, allowed ranges, and validation (MODEL.md section 0).

Every parameter is named by the thesis' symbol.  Values may be scalars or
numpy arrays (design studies sweep them); validation checks every element.
Angles (``alpha``, ``gamma``) are in **degrees** in files, on the command line
and in the model objects; the Magic Formula receives radians.
"""
from __future__ import annotations

import difflib
import math
from dataclasses import dataclass

import numpy as np

from .errors import ParameterError
from .magic_formula import MF_KEYS, TIR_SPECS




@dataclass(frozen=True)
class ParameterSpec:
    name: str
    unit: str
    description: str
    rule: str          # "positive", "nonnegative", "angle", "exponent", "finite"

    @property
    def allowed(self) -> str:
        return {
            "positive": "> 0",
            "nonnegative": ">= 0",
            "angle": "-15 .. 15 deg",
            "exponent": "0 < n <= 5",
            "finite": "any finite number",
        }[self.rule]


_SPECS = [
    ParameterSpec("mb", "kg", "belt mass", "positive"),
    ParameterSpec("ma", "kg", "unsprung (axle) mass", "positive"),
    ParameterSpec("ms", "kg", "sprung (body) mass", "positive"),
    ParameterSpec("cb", "N/m", "sidewall stiffness, belt to axle", "positive"),
    ParameterSpec("cr", "N/m", "residual (contact) stiffness, belt to road", "positive"),
    ParameterSpec("cs", "N/m", "suspension stiffness", "positive"),
    ParameterSpec("kb", "Ns/m", "sidewall damping", "nonnegative"),
    ParameterSpec("ks", "Ns/m", "suspension damping", "nonnegative"),
    ParameterSpec("nu", "m/N", "wear coefficient of the local abrasive wear law (eq. 3.7)", "positive"),
    ParameterSpec("n", "-", "normal-force exponent of the wear law (eq. 3.7)", "exponent"),
    ParameterSpec("r", "m", "wheel radius", "positive"),
    ParameterSpec("Fl0", "N", "constant axle load of the tyre model (eq. 3.4)", "nonnegative"),
    ParameterSpec("alpha", "deg", "toe (slip) angle", "angle"),
    ParameterSpec("gamma", "deg", "camber angle", "angle"),
    ParameterSpec("g", "m/s^2", "gravitational acceleration", "positive"),
    ParameterSpec("Fzn", "N", "Magic Formula nominal load", "positive"),
] + [ParameterSpec(k, "-", f"Magic Formula coefficient {k} (App. B)", "finite")
     for k in MF_KEYS if k != "Fzn"] + [ParameterSpec(*s) for s in TIR_SPECS]

SPECS: dict[str, ParameterSpec] = {s.name: s for s in _SPECS}

#: Physical parameters of each model (Magic Formula keys come on top).
MODEL_KEYS = {
    "tyre": ("mb", "cb", "cr", "kb", "nu", "n", "r", "Fl0", "alpha", "gamma", "g"),
    "quarter-car": ("mb", "ma", "ms", "cb", "cr", "cs", "kb", "ks", "nu", "n", "r",
                    "alpha", "gamma", "g"),
}
#: Keys that are not numbers checked by a rule.
EXTRA_KEYS = ("mf_variant", "Cwear")


def valid_keys(model: str) -> tuple[str, ...]:
    """All keys a parameter set of ``model`` may contain."""
    return MODEL_KEYS[model] + MF_KEYS + EXTRA_KEYS


def check_key(name: str, model: str) -> None:
    """Raise :class:`ParameterError` if ``name`` is not a parameter of ``model``."""
    keys = valid_keys(model)
    if name in keys:
        return
    if name in SPECS or name in MODEL_KEYS["quarter-car"]:
        raise ParameterError(
            f"'{name}' is not a parameter of the {model} model; its parameters are: "
            + ", ".join(MODEL_KEYS[model]))
    near = difflib.get_close_matches(name, keys, n=1, cutoff=0.5)
    if not near:   # case slips: 'MB' for 'mb', 'pcy1' for 'pCy1'
        near = [k for k in keys if k.lower() == name.lower()]
    hint = f"; did you mean '{near[0]}'?" if near else ""
    raise ParameterError(f"unknown parameter '{name}' for the {model} model{hint}")


def _describe(value) -> str:
    if np.ndim(value) == 0:
        return repr(float(value)) if not isinstance(value, str) else repr(value)
    return f"array of shape {np.shape(value)}"


def validate_value(name: str, value):
    """Check one numeric parameter and return it as float or float array.

    Raises :class:`ParameterError` naming the parameter, the offending value and
    the allowed range.
    """
    spec = SPECS[name]
    if isinstance(value, (bool, np.bool_)) or isinstance(value, (str, bytes)) or value is None:
        raise ParameterError(
            f"parameter '{name}' must be a number [{spec.unit}], got {type(value).__name__} "
            f"{value!r}; allowed: {spec.allowed}")
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(
            f"parameter '{name}' must be a number [{spec.unit}], got {value!r}; "
            f"allowed: {spec.allowed}") from None
    if arr.dtype.kind not in "fiu" or np.iscomplexobj(value):
        raise ParameterError(f"parameter '{name}' must be real, got {value!r}")
    bad = ~np.isfinite(arr)
    if bad.any():
        v = arr[bad].flat[0] if arr.ndim else float(arr)
        raise ParameterError(
            f"parameter '{name}' = {v} is not finite; allowed: {spec.allowed} [{spec.unit}]")
    checks = {
        "positive": lambda a: a > 0,
        "nonnegative": lambda a: a >= 0,
        "angle": lambda a: np.abs(a) <= 15.0,
        "exponent": lambda a: (a > 0) & (a <= 5),
        "finite": lambda a: np.ones_like(a, dtype=bool),
    }
    ok = checks[spec.rule](arr)
    if not np.all(ok):
        v = arr[~ok].flat[0] if arr.ndim else float(arr)
        raise ParameterError(
            f"parameter '{name}' = {v:g} {spec.unit} is outside the allowed range "
            f"{spec.allowed} ({spec.description})")
    return float(arr) if arr.ndim == 0 else arr


def validate_cwear(value):
    """An explicit Cwear [-] pins the wear coefficient; it must be finite and |Cwear| < 1."""
    if value is None:
        return None
    if isinstance(value, (bool, str)):
        raise ParameterError(f"parameter 'Cwear' must be a number, got {value!r}")
    arr = np.asarray(value, dtype=float)
    if not np.all(np.isfinite(arr)) or np.any(np.abs(arr) >= 1):
        raise ParameterError(f"parameter 'Cwear' = {_describe(value)} must be finite with |Cwear| < 1")
    return float(arr) if arr.ndim == 0 else arr


def stiffness_from_load_curve(mb, fn, Fz, speed, re, qFz1, qFz2, qV1, qV2):
    """Sidewall and residual stiffness of the chapter-4 test tyre (eqs. 4.1-4.5).

    Parameters
    ----------
    mb : float
        Belt mass [kg].
    fn : float
        Measured belt natural frequency [Hz].
    Fz : float
        Static load at which the load curve is linearised [N].
    speed : float
        Test speed [km/h] (the load curve depends on rotation speed).
    re : float
        Effective rolling radius [m].
    qFz1, qFz2, qV1, qV2 : float
        Load-curve coefficients of Table 4.1 ([N/m], [N/m^2], [s^2], [s]).

    Returns
    -------
    cb, cr, ctot : float
        Sidewall stiffness (the larger root), residual stiffness and overall
        stiffness, all [N/m].

    Notes
    -----
    Fz = (1 + qV2*|Omega|)*(qFz2*x^2 + qFz1*x), x = rho + qV1*Omega^2 (4.1-4.2);
    ctot = dFz/drho at the static load (the derivative of 4.1; the printed 4.3 is
    garbled); cb + cr = mb*(2*pi*fn)^2 (4.4) and cb*cr/(cb + cr) = ctot (4.5).
    """
    Omega = speed / (3.6 * re)
    gain = 1.0 + qV2 * abs(Omega)
    x = (-qFz1 + math.sqrt(qFz1 ** 2 + 4.0 * qFz2 * Fz / gain)) / (2.0 * qFz2)
    ctot = gain * (2.0 * qFz2 * x + qFz1)
    total = mb * (2.0 * math.pi * fn) ** 2
    disc = total ** 2 - 4.0 * ctot * total
    if disc < 0:
        raise ParameterError(
            f"no real (cb, cr) satisfy fn = {fn} Hz with ctot = {ctot:.4g} N/m (eqs. 4.4-4.5)")
    cb = 0.5 * (total + math.sqrt(disc))
    cr = total - cb
    return cb, cr, ctot
