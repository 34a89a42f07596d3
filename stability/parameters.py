"""Parameter names, units, allowed ranges, and validation (:theory:`conventions`).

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
from numpy.typing import ArrayLike

from .errors import ParameterError
from .magic_formula import MF_KEYS, TIR_SPECS

__all__ = ["SPEED_MIN", "SPEED_MAX", "DETAIL_SPEED", "KMAX_LIMIT", "check_kmax", "check_speed",
           "MASS_RANGE", "STIFFNESS_MAX", "DAMPING_MAX", "RADIUS_RANGE", "INERTIA_RANGE", "LOAD_MAX",
           "G_RANGE", "MF_COEFFICIENT_MAX", "PATCH_LENGTH_MAX", "ANGLE_MAX_DEG", "EXPONENT_MAX",
           "CONTACT_STIFFNESS_MAX", "ParameterSpec", "SPECS", "TRACK_SPECS", "MODEL_KEYS", "EXTRA_KEYS",
           "OPTIONAL_FIELDS", "EXTRA_UNITS", "CHOICE_KEYS", "check_variable", "unit_of", "TRACK_UNITS",
           "valid_keys", "check_key", "check_keywords", "real_array", "validate_value", "validate_cwear",
           "stiffness_from_load_curve", "split_stiffness"]




#: Speeds the models are meant for [km/h].  Below 1 m/h a revolution takes hours and
#: the belt resonance sits at spot numbers beyond any map; above 1000 km/h (past the
#: land speed record of a wheeled car) no tyre rolls.
SPEED_MIN = 1e-3
SPEED_MAX = 1000.0
#: The speed [km/h] of the one-speed commands (``stability-locus``, ``wear-sim``, ``wear-study``)
#: and of the report's detail pages when none is given: one rule, every command runs with
#: its defaults.
DETAIL_SPEED = 112.0

#: Highest spot number any root computation accepts [-] (spots per revolution).
KMAX_LIMIT = 200


def check_kmax(kmax) -> int:
    """Check a highest spot number: a whole number 1 .. :data:`KMAX_LIMIT`.

    Parameters
    ----------
    kmax : int
        Highest spot number [-] (an integer; a float with an integer value is taken).

    Returns
    -------
    int
        ``kmax`` as int.

    Raises
    ------
    ParameterError
        Not a number, not an integer (``15.5``), or outside 1 .. ``KMAX_LIMIT``; the
        error's ``name`` is ``"kmax"``.
    """
    number = (isinstance(kmax, (int, float, np.integer, np.floating))
              and not isinstance(kmax, (bool, np.bool_)))
    if not number or not math.isfinite(kmax):
        raise ParameterError(f"kmax = {kmax!r} is not a number; it is the highest spot number, an "
                             f"integer 1..{KMAX_LIMIT}", name="kmax")
    if int(kmax) != kmax:
        raise ParameterError(f"kmax = {kmax:g} is not an integer; it is the highest spot number, an "
                             f"integer 1..{KMAX_LIMIT}", name="kmax")
    if not 1 <= kmax <= KMAX_LIMIT:
        raise ParameterError(f"kmax = {int(kmax)} is outside the allowed range 1..{KMAX_LIMIT} (an "
                             "integer)", name="kmax")
    return int(kmax)


def check_speed(value, name: str = "speed") -> float:
    """Check one forward speed against the models' range :data:`SPEED_MIN` .. :data:`SPEED_MAX`.

    Parameters
    ----------
    value : float
        Speed [km/h].
    name : str
        The argument's name, in the message and the error's ``name``.

    Returns
    -------
    float
        The speed [km/h].

    Raises
    ------
    ParameterError
        Not a real number, not finite, or outside ``SPEED_MIN .. SPEED_MAX`` km/h.
    """
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)) \
            or not (math.isfinite(value) and SPEED_MIN <= value <= SPEED_MAX):
        number = isinstance(value, (int, float)) and not isinstance(value, bool)
        shown = f"{value:g}" if number else repr(value)
        raise ParameterError(f"{name} = {shown} km/h is outside the allowed range "
                             f"{SPEED_MIN:g} .. {SPEED_MAX:g} km/h", name=name)
    return float(value)


#: Physical ranges of the parameters.  They are wide (decades around any road
#: vehicle) and exist because outside them the numbers stop meaning anything in
#: double precision: a belt of 1e-300 kg, a sidewall of 1e300 N/m.
MASS_RANGE = (1e-3, 1e5)            # kg: from a toy wheel to a mining truck's corner
STIFFNESS_MAX = 1e10                # N/m (0 < c: a vanishing cr is the analytic no-mechanics limit)
DAMPING_MAX = 1e7                   # Ns/m
RADIUS_RANGE = (0.01, 5.0)          # m
#: Roll inertia of a two-rib tyre's belt ring [kg m^2]: a ring's mb*r^2/2 over the masses and radii.
INERTIA_RANGE = (MASS_RANGE[0] * RADIUS_RANGE[0] ** 2 / 2, MASS_RANGE[1] * RADIUS_RANGE[1] ** 2 / 2)
LOAD_MAX = 1e7                      # N
G_RANGE = (0.01, 100.0)             # m/s^2: the Moon is 1.62, a centrifuge rig ~50
MF_COEFFICIENT_MAX = 1e6            # |p..| of the Magic Formula (App. E values are O(1..10))
PATCH_LENGTH_MAX = 1.0              # m: a patch of 2a = 1 m would cover a third of a 0.5 m wheel
ANGLE_MAX_DEG = 15.0                # deg: |toe|, |camber|; road wheels stay within a few deg
EXPONENT_MAX = 5.0                  # wear-law exponent n (the thesis uses n = 1)
CONTACT_STIFFNESS_MAX = 1e12        # N/m: a wheel-rail Hertz spring is about 1.4e9


@dataclass(frozen=True)
class ParameterSpec:
    """Name, unit, meaning and allowed range of one parameter.

    ``rule`` is "range" (lo < x <= hi, or lo <= x <= hi when ``closed``), "angle",
    "exponent" or "finite" (|x| <= ``hi``; "nonzero" also excludes 0: the Magic
    Formula divides by it).
    """

    name: str
    unit: str
    description: str
    rule: str
    lo: float = 0.0
    hi: float = math.inf
    closed: bool = False

    @property
    def allowed(self) -> str:
        """The allowed range in words, with the unit (used in every ParameterError message)."""
        if self.rule == "range":
            op = ">=" if self.closed else ">"
            unit = "" if self.unit == "-" else " " + self.unit
            return f"{op} {self.lo:g} and <= {self.hi:g}{unit}"
        return {
            "angle": f"-{ANGLE_MAX_DEG:g} .. {ANGLE_MAX_DEG:g} deg",
            "exponent": f"0 < n <= {EXPONENT_MAX:g}",
            "finite": f"a number with |{self.name}| <= {self.hi:g}",
            "nonzero": f"a non-zero number with |{self.name}| <= {self.hi:g}",
        }[self.rule]


def _range(name, unit, description, lo, hi, closed=False):
    return ParameterSpec(name, unit, description, "range", lo, hi, closed)


def _tir_spec(name, unit, description, rule):
    """The spec of an MF 5.2 / 6.x property-file coefficient (rules of magic_formula.TIR_SPECS)."""
    if rule == "positive":
        return _range(name, unit, description, 0.0, math.inf)
    if rule == "nonnegative":
        return _range(name, unit, description, 0.0, math.inf, closed=True)
    return ParameterSpec(name, unit, description, rule, hi=MF_COEFFICIENT_MAX)


_SPECS = [
    _range("mb", "kg", "belt mass", *MASS_RANGE, closed=True),
    _range("ma", "kg", "unsprung (axle) mass", *MASS_RANGE, closed=True),
    _range("ms", "kg", "sprung (body) mass", *MASS_RANGE, closed=True),
    _range("cb", "N/m", "sidewall stiffness, belt to axle", 0.0, STIFFNESS_MAX),
    _range("cr", "N/m", "residual (contact) stiffness, belt to road", 0.0, STIFFNESS_MAX),
    _range("cs", "N/m", "suspension stiffness", 0.0, STIFFNESS_MAX),
    _range("kb", "Ns/m", "sidewall damping", 0.0, DAMPING_MAX, closed=True),
    _range("ks", "Ns/m", "suspension damping", 0.0, DAMPING_MAX, closed=True),
    _range("nu", "m/N", "wear coefficient of the local abrasive wear law (eq. 3.7)", 0.0, 1.0),
    ParameterSpec("n", "-", "normal-force exponent of the wear law (eq. 3.7)", "exponent"),
    _range("r", "m", "wheel radius", *RADIUS_RANGE, closed=True),
    _range("Fl0", "N", "constant axle load of the tyre model (eq. 3.4)", 0.0, LOAD_MAX, closed=True),
    _range("Fn0", "N", "static normal force (of a vehicle model, or of each track)", 0.0, LOAD_MAX),
    _range("patch_length", "m", "contact patch length 2a (0: point contact)", 0.0, PATCH_LENGTH_MAX,
           closed=True),
    ParameterSpec("alpha", "deg", "toe (slip) angle", "angle"),
    ParameterSpec("gamma", "deg", "camber angle", "angle"),
    _range("g", "m/s^2", "gravitational acceleration", *G_RANGE, closed=True),
    _range("Fzn", "N", "Magic Formula nominal load", 1.0, LOAD_MAX, closed=True),
    # the receptance models and the continuous rail (docs/theory/receptance.rst)
    _range("kH", "N/m", "linearised contact (Hertz) stiffness (key contact_stiffness of a receptance set)",
           0.0, CONTACT_STIFFNESS_MAX),
    _range("EI", "N m^2", "bending stiffness of the continuous rail", 0.0, 1e10),
    _range("m_rail", "kg/m", "rail mass per metre m'", 0.0, 1e4),
    _range("k_pad", "N/m^2", "pad stiffness per metre of rail k_p'", 0.0, 1e12),
    _range("c_pad", "N s/m^2", "pad damping per metre of rail c_p'", 0.0, 1e9, closed=True),
    _range("m_sleeper", "kg/m", "sleeper mass per metre of rail m_s'", 0.0, 1e5),
    _range("k_ballast", "N/m^2", "ballast stiffness per metre of rail k_b'", 0.0, 1e12),
    _range("c_ballast", "N s/m^2", "ballast damping per metre of rail c_b'", 0.0, 1e9, closed=True),
    _range("wheelbase", "m", "distance between neighbouring axles on one rail", 0.0, 100.0),
    _range("fit_fmin", "Hz", "lowest frequency of the continuous rail's fit", 0.0, 1e5),
    _range("fit_fmax", "Hz", "highest frequency of the continuous rail's fit", 0.0, 1e5),
    _range("fit_tol", "-", "relative RMS tolerance of a rational fit (the theory page on receptances)",
           0.0, 0.5),
] + [ParameterSpec(k, "-", f"Magic Formula coefficient {k} (App. B)",
                   "nonzero" if k in ("pCy1", "pKy2") else "finite", hi=MF_COEFFICIENT_MAX)
     for k in MF_KEYS if k != "Fzn"] + [_tir_spec(*s) for s in TIR_SPECS]

SPECS: dict[str, ParameterSpec] = {s.name: s for s in _SPECS}

#: The several-track models' own numeric parameters (:theory:`tracks`): the two-rib tyre's
#: roll degree of freedom, the wheelset's contact, track and modes (per mode: ``NAME_i``).
#: The tyre's, the wear laws' and each track's radius and load are in :data:`SPECS`.
TRACK_SPECS: dict[str, ParameterSpec] = {s.name: s for s in [
    _range("Ix", "kg m^2", "roll inertia of the belt ring (two-rib tyre)", *INERTIA_RANGE,
           closed=True),
    _range("b", "m", "lateral offset of each rib from the centre", 0.0, 2.0),
    _range("cth", "Nm/rad", "roll stiffness of the belt", 0.0, STIFFNESS_MAX),
    _range("kth", "Nms/rad", "roll damping of the belt", 0.0, DAMPING_MAX, closed=True),
    _range("kH", "N/m", "linearised Hertz contact stiffness (wheelset)", 0.0, 1e12),
    _range("m_r", "kg", "rail mass per wheel", *MASS_RANGE, closed=True),
    _range("k_p", "N/m", "rail pad stiffness", 0.0, 1e12),
    _range("c_p", "Ns/m", "rail pad damping", 0.0, 1e8, closed=True),
    _range("m_s", "kg", "sleeper mass per wheel", *MASS_RANGE, closed=True),
    _range("k_b", "N/m", "ballast stiffness", 0.0, 1e12),
    _range("c_b", "Ns/m", "ballast damping", 0.0, 1e8, closed=True),
    _range("uniform_wear", "mm per 1000 km", "tread wear rate h of the wheelset (Archard's law)", 0.0, 1e3),
    _range("mode_mass", "kg", "modal mass of each wheelset mode", MASS_RANGE[0], 1e6, closed=True),
    _range("mode_f", "Hz", "undamped frequency of each wheelset mode", 0.0, 1e5),
    _range("mode_zeta", "-", "damping ratio of each wheelset mode", 0.0, 10.0, closed=True),
]}

#: Physical parameters of each model (Magic Formula keys come on top).
MODEL_KEYS = {
    "tyre": ("mb", "cb", "cr", "kb", "nu", "n", "r", "Fl0", "alpha", "gamma", "g"),
    "quarter-car": ("mb", "ma", "ms", "cb", "cr", "cs", "kb", "ks", "nu", "n", "r",
                    "alpha", "gamma", "g"),
    "vehicle": ("Fn0", "nu", "n", "r", "alpha", "gamma", "g"),
}
#: Keys that are not numbers checked by a rule.
EXTRA_KEYS = ("mf_variant", "Cwear", "kappa", "wear_law", "uniform_wear", "a_s", "a_c", "patch_length",
              "patch_pressure")
#: Optional model fields set by these keys (``kappa`` pins the wear-law coefficient).
OPTIONAL_FIELDS = {"wear_law": "wear_law", "uniform_wear": "uniform_wear", "a_s": "a_s", "a_c": "a_c",
                   "patch_length": "patch_length", "patch_pressure": "patch_pressure", "kappa": "kappa_pin"}


#: Units of the keys that no range rule checks (``EXTRA_KEYS``), for labels and messages.
EXTRA_UNITS = {"Cwear": "-", "kappa": "m/N", "uniform_wear": "mm/1000 km", "a_s": "1/rad",
               "a_c": "1/rad", "mf_variant": "", "wear_law": "", "patch_pressure": ""}


#: Keys --set takes that name a choice, not a number: no chart or study can vary them.
CHOICE_KEYS = ("mf_variant", "wear_law", "patch_pressure")


def check_variable(name: str) -> None:
    """Refuse a key that names a choice (``CHOICE_KEYS``) as the variable of a chart or study.

    Parameters
    ----------
    name : str
        A parameter name already checked against the model (``check_parameter``).

    Raises
    ------
    ParameterError
        ``name`` takes a name (e.g. ``wear_law = 'sueoka'``), not a number.
    """
    if name in CHOICE_KEYS:
        raise ParameterError(f"'{name}' takes a name, not a number: it cannot be varied over "
                             "values; set it with --set and vary a number", name=name)


def unit_of(name: str) -> str:
    """The unit of any parameter name (SI; deg for angles; "-" where dimensionless).

    Parameters
    ----------
    name : str
        Thesis symbol, Magic Formula coefficient or one of ``EXTRA_KEYS``.

    Returns
    -------
    str
        The unit, e.g. ``"Ns/m"``; ``"-"`` for a name without one.
    """
    if name in SPECS:
        return SPECS[name].unit
    if name in EXTRA_UNITS:
        return EXTRA_UNITS[name] or "-"
    base = name.rstrip("0123456789").rstrip("_") if name[-1:].isdigit() else name   # NAME_i: track i's
    if base != name and base in SPECS:
        return SPECS[base].unit
    return TRACK_UNITS.get(base, "-")


#: Units of the several-track models' parameters (:theory:`tracks`), a track's ``NAME_i`` as NAME.
TRACK_UNITS = {"rib_split": "-", "b": "m", "Ix": "kg m^2", "cth": "Nm/rad", "kth": "Nms/rad",
               "radius": "m", "dr": "m", "mode_f": "Hz", "mode_mass": "kg", "mode_zeta": "-",
               "mode_shape": "-", "kH": "N/m", "m_r": "kg", "m_s": "kg", "k_p": "N/m", "k_b": "N/m",
               "c_p": "Ns/m", "c_b": "Ns/m", "uniform_wear": "mm per 1000 km", "kappa": "m/N",
               "Fn0": "N", "patch_length": "m"}


def valid_keys(model: str) -> tuple[str, ...]:
    """All keys a parameter set of ``model`` may contain (:theory:`conventions`).

    Parameters
    ----------
    model : str
        ``"tyre"``, ``"quarter-car"`` or ``"vehicle"``.

    Returns
    -------
    tuple of str
        The model's physical keys, the Magic Formula keys, ``mf_variant`` and ``Cwear``.

    Raises
    ------
    KeyError
        ``model`` is not one of the three kinds (callers check it first).
    """
    return MODEL_KEYS[model] + MF_KEYS + EXTRA_KEYS


def check_key(name: str, model: str, extra: tuple = ()) -> None:
    """Check that ``name`` is a parameter of ``model``; suggest the nearest name if not.

    The suggestion ignores case first (``PKY4`` finds ``pKy4``), then takes the
    closest spelling.

    Parameters
    ----------
    name : str
        Parameter name (thesis symbol, case-sensitive).
    model : str
        ``"tyre"``, ``"quarter-car"`` or ``"vehicle"``.
    extra : tuple of str
        Further valid names (a model's own Magic Formula coefficients, e.g. MF 6.x).

    Raises
    ------
    ParameterError
        ``name`` belongs to another model or to none (with a "did you mean" hint).
    """
    keys = tuple(dict.fromkeys(valid_keys(model) + tuple(extra)))
    if name in keys:
        return
    if name in SPECS or name in MODEL_KEYS["quarter-car"]:
        raise ParameterError(
            f"'{name}' is not a parameter of the {model} model; its parameters are: "
            + ", ".join(MODEL_KEYS[model]), name=name)
    near = [k for k in keys if k.lower() == name.lower()]   # case slips: 'PKY4' for 'pKy4'
    other = [s[0] for s in TIR_SPECS if s[0].lower() == name.lower() and s[0] not in keys]
    if not near and other:             # a coefficient of another Magic Formula form
        raise ParameterError(f"unknown parameter '{name}' for the {model} model; did you mean "
                             f"'{other[0]}'? It belongs to the MF 6.x / 5.2 forms of a .tir file "
                             "(--tir), not to this model's Magic Formula", name=name)
    if not near:
        lower = {k.lower(): k for k in keys}
        near = [lower[k] for k in difflib.get_close_matches(name.lower(), list(lower), n=1,
                                                              cutoff=0.5)]
    hint = f"; did you mean '{near[0]}'?" if near else ""
    raise ParameterError(f"unknown parameter '{name}' for the {model} model{hint}", name=name)


def check_keywords(given, allowed, what: str, aliases: dict | None = None) -> None:
    """Refuse a keyword argument that is not a parameter, naming the nearest one.

    For the builders that take ``**parameters`` (``VehicleModel.from_control``,
    ``MultiTrackModel.from_control``, ...): an unknown name is bad input with a hint,
    never a bare ``TypeError`` of the constructor.

    Parameters
    ----------
    given : iterable of str
        The keywords given.
    allowed : sequence of str
        The parameters the builder takes.
    what : str
        The model, in the message (e.g. ``"the multi-track model"``).
    aliases : dict, optional
        Names of the same quantity elsewhere and the name here (``{"r": "radius"}``:
        the one-track models' radius), suggested first.

    Raises
    ------
    ParameterError
        For the first unknown keyword, with a "did you mean" hint where one is close.
    """
    for key in given:
        if key in allowed:
            continue
        near = (aliases or {}).get(key)
        if near is None:
            close = difflib.get_close_matches(key, list(allowed), n=1, cutoff=0.5)
            near = close[0] if close else None
        hint = f"; did you mean '{near}'?" if near else ""
        raise ParameterError(f"unknown parameter '{key}' for {what}{hint} (its parameters: "
                             f"{', '.join(allowed)})", name=key)


def real_array(value, what: str) -> np.ndarray:
    """Nested lists of real numbers (a matrix, a coefficient list) as a float array.

    Stricter than ``np.asarray(value, dtype=float)``, which reads ``True`` as 1 and
    ``"1e5"`` as 100000: booleans, strings and None are refused, and so are ragged lists
    (rows of different lengths) and numbers beyond the double range.

    Parameters
    ----------
    value : float or nested sequence of float
        The numbers (any depth; a scalar gives a 0-d array).
    what : str
        What the value is, for the message (e.g. ``"K's matrix B"``).

    Returns
    -------
    np.ndarray
        Float array (it may hold inf or nan where the input did: check finiteness).
        A boolean, a string or another non-number, or a ragged list.
    """
    def shape_of(v, where):
        if isinstance(v, (list, tuple, np.ndarray)):
            shapes = {shape_of(x, f"{where}[{i}]") for i, x in enumerate(v)}
            if len(shapes) > 1:
                raise ParameterError(f"{what} is ragged (lists of different lengths"
                                     f"{' in ' + where if where else ''}); give a full table of numbers")
            return (len(v),) + (shapes.pop() if shapes else ())
        if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, float, np.integer, np.floating)):
            raise ParameterError(f"{what}{where} = {v!r} is not a number; give real numbers only")
        return ()

    shape_of(value, "")
    try:
        return np.asarray(value, dtype=float)
    except OverflowError:                  # an integer beyond the double range
        raise ParameterError(f"{what} has a number outside the double range (|x| < 1.8e308)") from None


def _describe(value) -> str:
    if np.ndim(value) == 0:
        return repr(float(value)) if not isinstance(value, str) else repr(value)
    return f"array of shape {np.shape(value)}"


def validate_value(name: str, value: ArrayLike) -> float | np.ndarray:
    """Check one numeric parameter against its :class:`ParameterSpec` and return it as float.

    Parameters
    ----------
    name : str
        Parameter name, a key of :data:`SPECS`.
    value : float or array_like
        Value in the parameter's unit (kg, N/m, Ns/m, m/N, m, N, m/s^2; deg for
        ``alpha`` and ``gamma``; [-] for ``n`` and the Magic Formula coefficients);
        arrays are checked element by element.

    Returns
    -------
    float or ndarray
        The value as float (scalar input) or float array.

    Raises
    ------
    ParameterError
        Not a real number, not finite, or outside the allowed range; the message
        names the parameter, the offending value and the range.
    """
    spec = SPECS[name]
    if isinstance(value, (bool, np.bool_)) or isinstance(value, (str, bytes)) or value is None:
        raise ParameterError(
            f"parameter '{name}' must be a number [{spec.unit}], got {type(value).__name__} "
            f"{value!r}; allowed: {spec.allowed}", name=name)
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(
            f"parameter '{name}' must be a number [{spec.unit}], got {value!r}; "
            f"allowed: {spec.allowed}", name=name) from None
    if arr.dtype.kind not in "fiu" or np.iscomplexobj(value):
        raise ParameterError(f"parameter '{name}' must be real, got {value!r}", name=name)
    bad = ~np.isfinite(arr)
    if bad.any():
        v = arr[bad].flat[0] if arr.ndim else float(arr)
        raise ParameterError(
            f"parameter '{name}' = {v} is not finite; allowed: {spec.allowed} [{spec.unit}]", name=name)
    checks = {
        "range": lambda a: ((a >= spec.lo) if spec.closed else (a > spec.lo)) & (a <= spec.hi),
        "angle": lambda a: np.abs(a) <= ANGLE_MAX_DEG,
        "exponent": lambda a: (a > 0) & (a <= EXPONENT_MAX),
        "finite": lambda a: np.abs(a) <= spec.hi,
        "nonzero": lambda a: (a != 0) & (np.abs(a) <= spec.hi),
    }
    ok = checks[spec.rule](arr)
    if not np.all(ok):
        v = arr[~ok].flat[0] if arr.ndim else float(arr)
        raise ParameterError(
            f"parameter '{name}' = {v:g}{'' if spec.unit == '-' else ' ' + spec.unit} is "
            "outside the allowed range: "
            f"{spec.allowed} ({spec.description})", name=name)
    return float(arr) if arr.ndim == 0 else arr


def validate_cwear(value: ArrayLike | None, warn: bool = True) -> float | np.ndarray | None:
    """Check a pinned wear coefficient Cwear [-]: finite and ``|Cwear| < 1``.

    ``|Cwear| < 1``: the per-revolution multiplier mu = 1 - Cwear + Cwear*H keeps the
    static wear feedback 1 - Cwear inside (0, 2) (:theory:`wear-loop`).  A pinned
    Cwear <= 0 is accepted with a :class:`~stability.wear.CwearWarning` (low force
    then no longer causes wear, :theory:`wear-laws`), as for a computed one.

    Parameters
    ----------
    value : float or array_like or None
        Cwear [-] (eq. 3.22); None means "compute it from the Magic Formula".
    warn : bool
        Issue the CwearWarning where Cwear <= 0.

    Returns
    -------
    float or ndarray or None
        The value as float (or float array), None for None.

    Raises
    ------
    ParameterError
        Not a number, not finite, or ``|Cwear| >= 1``.
    """
    if value is None:
        return None
    if isinstance(value, (bool, str, bytes)):
        raise ParameterError(f"parameter 'Cwear' must be a number, got {value!r}", name="Cwear")
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(f"parameter 'Cwear' must be a number, got {value!r}", name="Cwear") from None
    if not np.all(np.isfinite(arr)) or np.any(np.abs(arr) >= 1):
        raise ParameterError(f"parameter 'Cwear' = {_describe(value)} is outside the allowed "
                             "range: finite with |Cwear| < 1", name="Cwear")
    if warn and np.any(arr <= 0):
        from .wear import warn_cwear
        warn_cwear(pinned=True, zero=bool(np.all(arr == 0)))
    return float(arr) if arr.ndim == 0 else arr


def stiffness_from_load_curve(mb: float, fn: float, Fz: float, speed: float, re: float,
                              qFz1: float, qFz2: float, qV1: float,
                              qV2: float) -> tuple[float, float, float]:
    """Sidewall and residual stiffness of the chapter-4 test tyre (eqs. 4.1-4.5, :theory:`tyre-models`).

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

    Raises
    ------
    ParameterError
        An input not a finite number, ``mb, fn, Fz, re, qFz1, qFz2 <= 0``,
        ``speed < 0`` or ``qV2 < 0``, or no real (cb, cr) pair for this ``fn``.

    Notes
    -----
    Fz = (1 + qV2*|Omega|)*(qFz2*x^2 + qFz1*x), x = rho + qV1*Omega^2 (4.1-4.2);
    ctot = dFz/drho at the static load (the derivative of 4.1; the printed 4.3 is
    garbled); cb + cr = mb*(2*pi*fn)^2 (4.4) and cb*cr/(cb + cr) = ctot (4.5).
    """
    given = {"mb": mb, "fn": fn, "Fz": Fz, "speed": speed, "re": re, "qFz1": qFz1,
             "qFz2": qFz2, "qV1": qV1, "qV2": qV2}
    units = {"mb": "kg", "fn": "Hz", "Fz": "N", "speed": "km/h", "re": "m", "qFz1": "N/m",
             "qFz2": "N/m^2", "qV1": "s^2", "qV2": "s"}
    for key, v in given.items():
        if isinstance(v, (bool, str, bytes)) or not isinstance(v, (int, float, np.number)) \
                or not math.isfinite(v):
            raise ParameterError(f"load curve: '{key}' must be a finite number [{units[key]}], "
                                 f"got {v!r}")
    for key in ("mb", "fn", "Fz", "re", "qFz1", "qFz2"):
        if not given[key] > 0:
            raise ParameterError(f"load curve: '{key}' = {given[key]:g} {units[key]} is outside "
                                 "the allowed range > 0 (eqs. 4.1-4.5)")
    if not given["speed"] >= 0 or not given["qV2"] >= 0:
        key = "speed" if not given["speed"] >= 0 else "qV2"
        raise ParameterError(f"load curve: '{key}' = {given[key]:g} {units[key]} is outside "
                             "the allowed range >= 0 (eqs. 4.1-4.5)")
    Omega = speed / (3.6 * re)
    gain = 1.0 + qV2 * abs(Omega)
    x = (-qFz1 + math.sqrt(qFz1 ** 2 + 4.0 * qFz2 * Fz / gain)) / (2.0 * qFz2)
    ctot = gain * (2.0 * qFz2 * x + qFz1)
    cb, cr = split_stiffness(ctot, mb, fn)
    return cb, cr, ctot


def split_stiffness(ctot: float, mb: float, fn: float) -> tuple[float, float]:
    """Sidewall and residual stiffness from the overall stiffness and the belt frequency (eqs. 4.4-4.5).

    cb + cr = mb*(2*pi*fn)^2 (4.4) and cb*cr/(cb + cr) = ctot (4.5); cb is the larger root.

    Parameters
    ----------
    ctot : float
        Overall vertical stiffness at the static load [N/m].
    mb : float
        Belt mass [kg].
    fn : float
        Belt natural frequency [Hz].

    Returns
    -------
    cb, cr : float
        Sidewall and residual stiffness [N/m].

    Raises
    ------
    ParameterError
        No real (cb, cr) pair: mb*(2*pi*fn)^2 < 4*ctot.
    """
    total = mb * (2.0 * math.pi * fn) ** 2
    disc = total ** 2 - 4.0 * ctot * total
    if disc < 0:
        raise ParameterError(
            f"no real (cb, cr) satisfy fn = {fn} Hz with ctot = {ctot:.4g} N/m (eqs. 4.4-4.5)")
    cb = 0.5 * (total + math.sqrt(disc))
    return cb, total - cb
