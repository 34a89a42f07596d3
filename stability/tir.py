"""MF-Tyre property files (.tir): reader and writer (:theory:`tir`).

Tyre engineers keep Magic Formula data in ASCII property files (MF-Tyre 5.x /
PAC2002, MF 6.1 / 6.2, MF-Swift)::

    !: header lines start with '!'
    [MODEL]
    FITTYP            = 61            $ Magic Formula version
    LONGVL            = 16.7          $ reference speed [m/s]
    [LATERAL_COEFFICIENTS]
    PCY1              = 1.193D+00     $ Fortran exponents are read

:func:`load_tir` reads a file onto a base parameter set (a model) and returns a
:class:`TirResult` that says which parameters came from the file and which from
the base set; :func:`write_tir` writes a model (or a bare Magic Formula set) as a
file other tools read.

What is read (everything else in the file is ignored):

* ``[MODEL] FITTYP``: 6, 21, 52 -> MF 5.2 / PAC2002 (:class:`MagicFormula52`),
  61 -> MF 6.1, 62 -> MF 6.2 (:class:`MagicFormula6`); any other value is refused.
* Pure lateral force: every coefficient the version uses is required
  (``[LATERAL_COEFFICIENTS]``, ``FNOMIN``; MF 6.x also ``NOMPRES`` and, unless a
  pressure is given, ``INFLPRES``); only the scaling factors of
  ``[SCALING_COEFFICIENTS]`` may be absent (then 1).
* ``BELT_MASS`` ([MASS] or [INERTIA]) -> ``mb``.
* Radius ``r``: the effective rolling radius of MF-Tyre where the file has
  BREFF, DREFF, FREFF and Q_RE0 (Q_V1 optional, 0) and a vertical stiffness,
  evaluated at the model's static load Fn0 and the speed ``speed``::

      R_Omega = R0*(Q_RE0 + Q_V1*(Omega*R0/V0)**2)
      Re      = R_Omega - (Fz0/Cz)*(DREFF*atan(BREFF*Fn0/Fz0) + FREFF*Fn0/Fz0)

  with Omega = v/Re solved by fixed-point iteration, R0 = UNLOADED_RADIUS,
  V0 = LONGVL, Fz0 = FNOMIN, Cz = VERTICAL_STIFFNESS*(1 + PFZ1*dpi) (PFZ1 only
  in MF 6.x).  Without those terms r = UNLOADED_RADIUS and a :class:`TirWarning`.
* The MF-Swift load curve Q_FZ1, Q_FZ2, Q_V1, Q_V2 (dimensionless) converted to
  section 9's constants (qFz1 = Q_FZ1*FNOMIN/R0, qFz2 = Q_FZ2*FNOMIN/R0**2,
  qV2 = Q_V2*R0/LONGVL, qV1 = Q_V1*R0**3/LONGVL**2; MF 6.x multiplies the
  force by 1 + PFZ1*dpi).  Q_FZ1 absent: Q_FZ1 = sqrt((Cz*R0/FNOMIN)**2 -
  4*Q_FZ2) from VERTICAL_STIFFNESS Cz; Q_FZ2, Q_V1, Q_V2 absent: 0 (a linear,
  speed-independent spring, as MF-Tyre 5.2's plain vertical stiffness).  This
  gives the overall stiffness ctot = dFz/drho at Fn0 and ``speed`` (eqs.
  4.1-4.3); with the belt frequency ``fn`` (a measured value the user gives, as
  chapter 4 did) cb and cr follow from eqs. 4.4-4.5 (the larger root is cb).
  Without ``fn``, cb and cr stay those of the base set.
* Contact length 2a at Fn0, reported only (the package has no contact-patch
  parameter): MF 6.x a = R0*(Q_RA2*Fn0/(Cz*R0) + Q_RA1*sqrt(Fn0/(Cz*R0))),
  MF 5.2 a = R0*(Q_A2*Fn0/FNOMIN + Q_A1*sqrt(Fn0/FNOMIN)).

Files as real writers produce them are read: '!' header lines, '$' comments
(also after a value), quoted strings, section and key names in any case,
sections in any order, Fortran exponents (``1.0D-3``), Windows line ends,
tables (``{...}`` rows in [SHAPE] and the like, skipped).  Refused with one line
``FILE:LINE: KEY: reason`` (a :class:`~stability.errors.ParameterError`): a
malformed line, a key given twice in one section, a missing required key, a
non-finite value, a string where a number belongs, units other than SI in
[UNITS], an unsupported FITTYP.
"""
from __future__ import annotations

import math
import os
import re
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from .docpages import theory_page
from .errors import ConvergenceError, ParameterError
from .magic_formula import MagicFormula, MagicFormula6, MagicFormula52
from .output import atomic_path
from .inputs import read_input
from .parameters import MODEL_KEYS, SPEED_MAX, SPEED_MIN, split_stiffness, stiffness_from_load_curve

if TYPE_CHECKING:
    from matplotlib.axes import Axes

    from .models import QuarterCarModel, TyreModel

__all__ = ["FITTYP_VERSIONS", "TirFile", "TirResult", "TirWarning", "load_tir", "read_tir",
           "write_tir"]

#: FITTYP values and the Magic Formula version each selects (docs/theory/tir.rst).
FITTYP_VERSIONS = {6: "MF 5.2", 21: "MF 5.2", 52: "MF 5.2", 61: "MF 6.1", 62: "MF 6.2"}

#: Lateral coefficients each version's pure lateral force uses (all required).
MF52_LATERAL = ("PCY1", "PDY1", "PDY2", "PDY3", "PEY1", "PEY2", "PEY3", "PEY4",
                "PKY1", "PKY2", "PKY3", "PHY1", "PHY2", "PHY3", "PVY1", "PVY2", "PVY3", "PVY4")
MF6_LATERAL = ("PCY1", "PDY1", "PDY2", "PDY3", "PEY1", "PEY2", "PEY3", "PEY4", "PEY5",
               "PKY1", "PKY2", "PKY3", "PKY4", "PKY5", "PKY6", "PKY7", "PHY1", "PHY2",
               "PVY1", "PVY2", "PVY3", "PVY4", "PPY1", "PPY2", "PPY3", "PPY4", "PPY5")
MF52_SCALING = ("LFZO", "LCY", "LMUY", "LEY", "LKY", "LHY", "LVY", "LGAY")
MF6_SCALING = ("LFZO", "LCY", "LMUY", "LEY", "LKY", "LKYC", "LHY", "LVY")

#: [UNITS] entries and the spellings of their SI unit that writers use.
SI_UNITS = {
    "LENGTH": {"meter", "metre", "meters", "metres", "m"},
    "FORCE": {"newton", "newtons", "n"},
    "ANGLE": {"radian", "radians", "rad"},
    "MASS": {"kg", "kilogram", "kilograms"},
    "TIME": {"second", "seconds", "sec", "s"},
    "PRESSURE": {"pascal", "pascals", "pa"},
}

#: Fixed-point iteration of the effective rolling radius: relative step at which
#: it has converged (near machine precision; the map contracts by ~1e-3 a step)
#: and the most steps allowed.
RE_RTOL = 1e-14
RE_MAX_ITER = 100

_KEY_VALUE = re.compile(r"^([A-Za-z_][A-Za-z0-9_]*)\s*=\s*(.*?)\s*$")
_SECTION = re.compile(r"^\[\s*([A-Za-z0-9_ ]*?)\s*\]$")
_NUMBER = re.compile(r"^[+-]?(\d+\.?\d*|\.\d+)([eEdD][+-]?\d+)?$")
_NONFINITE = re.compile(r"^[+-]?(nan|inf|infinity)$", re.IGNORECASE)
_TABLE_ROW = re.compile(r"^[\s0-9eEdD.+-]+$")


class TirWarning(UserWarning):
    """A property file was read with an assumption the user should know (one line)."""


def _package_name(key: str) -> str:
    """File key to the package's coefficient name: PCY1 -> pCy1, FNOMIN -> Fzn."""
    special = {"FNOMIN": "Fzn", "INFLPRES": "pi", "NOMPRES": "pi0"}
    if key in special:
        return special[key]
    if key.startswith("P") and len(key) >= 4:
        return "p" + key[1] + key[2].lower() + key[3:]
    return key                          # scaling factors keep their names (LMUY, ...)


def _file_key(name: str) -> str:
    """The inverse of :func:`_package_name`."""
    special = {"Fzn": "FNOMIN", "pi": "INFLPRES", "pi0": "NOMPRES"}
    return special.get(name, name.upper())


# ---------------------------------------------------------------- reading
@dataclass(frozen=True)
class TirEntry:
    """One ``KEY = value`` line: value is a float or a string.

    Attributes
    ----------
    section : str
        Section name, upper case ("" before the first section).
    key : str
        Key, upper case.
    value : float or str
        The value, in the file's (SI) unit.
    line : int
        Line number in the file (1-based).
    """

    section: str
    key: str
    value: float | str
    line: int


@dataclass(frozen=True)
class TirFile:
    """A parsed property file: entries by (SECTION, KEY), both upper case.

    Use :meth:`find` / :meth:`number`; they report errors as
    ``FILE:LINE: KEY: reason``.

    Attributes
    ----------
    path : str
        The file.
    entries : dict
        (SECTION, KEY) -> TirEntry.
    sections : dict
        SECTION -> line of its first header.
    nlines : int
        Number of lines in the file.
    """

    path: str
    entries: dict
    sections: dict          # SECTION -> line of its first header
    nlines: int

    def error(self, line: int, key: str, reason: str) -> ParameterError:
        """A ParameterError reading ``FILE:LINE: KEY: reason`` (returned, not raised).

        Parameters
        ----------
        line : int
            Line number in the file.
        key : str
            The key concerned.
        reason : str
            What is wrong.

        Returns
        -------
        ParameterError
            The exception, for the caller to raise.
        """
        return ParameterError(f"{self.path}:{line}: {key}: {reason}")

    def find(self, key: str, *sections: str) -> TirEntry | None:
        """The entry ``key``: first in ``sections`` (in order), else in any section but [UNITS].

        Parameters
        ----------
        key : str
            Key, any case.
        *sections : str
            Sections to look in first, upper case, in order.

        Returns
        -------
        TirEntry or None
            The entry (the earliest line if found elsewhere), or None.
        """
        key = key.upper()
        for s in sections:
            e = self.entries.get((s, key))
            if e is not None:
                return e
        hits = [e for (s, k), e in self.entries.items() if k == key and s != "UNITS"]
        return min(hits, key=lambda e: e.line) if hits else None

    def number(self, key: str, *sections: str, required_by: str | None = None,
               default: float | None = None) -> float | None:
        """The numeric value of ``key``; missing: ``default``, or refused if ``required_by``.

        Parameters
        ----------
        key : str
            Key, any case.
        *sections : str
            Sections to look in first (see :meth:`find`).
        required_by : str, optional
            What needs the key; if given, a missing key is refused.
        default : float, optional
            Value when missing and not required.

        Returns
        -------
        float or None
            The value in the file's SI unit, or ``default``.

        Raises
        ------
        ParameterError
            The key is missing but required, or its value is a string.
        """
        e = self.find(key, *sections)
        if e is None:
            if required_by is not None:
                where = sections[0] if sections else "the file"
                line = self.sections.get(where, self.nlines)
                raise self.error(line, key.upper(), f"required by {required_by} but missing "
                                 f"(expected in [{where}])")
            return default
        if isinstance(e.value, str):
            raise self.error(e.line, e.key, f"must be a number, got '{e.value}'")
        return e.value


def _strip_comment(text: str) -> str:
    """Drop a '$' comment that is not inside a quoted string."""
    quote = None
    for i, c in enumerate(text):
        if quote:
            if c == quote:
                quote = None
        elif c in "'\"":
            quote = c
        elif c == "$":
            return text[:i]
    return text


def read_tir(path: str | os.PathLike) -> TirFile:
    """Parse a property file (no interpretation yet; see :func:`load_tir`).

    Parameters
    ----------
    path : str or Path
        The .tir file.

    Returns
    -------
    TirFile
        Its entries by (SECTION, KEY).

    Raises
    ------
    ParameterError
        Unreadable file, malformed line, duplicate key in a section, non-finite value.
    """
    path = Path(path)
    data = read_input(path, "property file")            # a regular file, never a FIFO or device
    if data.startswith(b"\xef\xbb\xbf"):                 # a UTF-8 byte-order mark (editors add it)
        data = data[3:]
    text = data.decode("latin-1")                       # any byte decodes; keys are ASCII
    lines = text.splitlines()                           # \n, \r\n and \r line ends
    entries: dict = {}
    sections: dict = {}
    section, in_table = "", False
    for no, raw in enumerate(lines, start=1):
        s = raw.strip()
        if not s or s.startswith("!"):
            continue
        s = _strip_comment(s).strip()
        if not s:
            continue
        m = _SECTION.match(s)
        if m:
            section, in_table = m.group(1).upper(), False
            sections.setdefault(section, no)
            continue
        if s.startswith("{"):
            in_table = True                             # a table header such as {pen fz}
            continue
        m = _KEY_VALUE.match(s)
        if m is None:
            if in_table and _TABLE_ROW.match(s):
                continue
            word = s.split("=")[0].split()[0] if s.split("=")[0].split() else s
            raise ParameterError(f"{path}:{no}: {word}: malformed line '{s}' "
                                 "(expected KEY = value)")
        key, rhs = m.group(1).upper(), m.group(2)
        value = _parse_value(path, no, key, rhs)
        if (section, key) in entries:
            first = entries[(section, key)].line
            raise ParameterError(f"{path}:{no}: {key}: given twice in [{section}] "
                                 f"(first on line {first})")
        entries[(section, key)] = TirEntry(section, key, value, no)
    return TirFile(str(path), entries, sections, max(len(lines), 1))


def _parse_value(path, no: int, key: str, rhs: str):
    if not rhs:
        raise ParameterError(f"{path}:{no}: {key}: malformed line: no value after '='")
    if rhs[0] in "'\"":
        if len(rhs) < 2 or rhs[-1] != rhs[0]:
            raise ParameterError(f"{path}:{no}: {key}: malformed line: unterminated string {rhs}")
        return rhs[1:-1].strip()
    if _NONFINITE.match(rhs):
        raise ParameterError(f"{path}:{no}: {key}: value {rhs} is not finite")
    if _NUMBER.match(rhs):
        v = float(rhs.replace("D", "E").replace("d", "e"))
        if not math.isfinite(v):
            raise ParameterError(f"{path}:{no}: {key}: value {rhs} is not finite (overflows)")
        return v
    if re.match(r"^[A-Za-z_][A-Za-z0-9_.\-]*$", rhs):
        return rhs                                       # an unquoted word, e.g. ASCII
    raise ParameterError(f"{path}:{no}: {key}: malformed value '{rhs}' "
                         "(a number, a quoted string or one word)")


def _check_units(tf: TirFile) -> None:
    for (section, key), e in tf.entries.items():
        if section != "UNITS" or key not in SI_UNITS:
            continue
        unit = str(e.value).strip().lower()
        if unit not in SI_UNITS[key]:
            raise tf.error(e.line, key, f"unit '{e.value}' is not SI "
                           f"(allowed: {', '.join(sorted(SI_UNITS[key]))})")


def _fittyp(tf: TirFile) -> int:
    v = tf.number("FITTYP", "MODEL", required_by="the Magic Formula version")
    e = tf.find("FITTYP", "MODEL")
    if v != int(v) or int(v) not in FITTYP_VERSIONS:
        raise tf.error(e.line, "FITTYP", f"FITTYP = {v:g} is not supported; allowed: 6, 21, 52 "
                       "(MF 5.2 / PAC2002), 61 (MF 6.1), 62 (MF 6.2)")
    return int(v)


# ---------------------------------------------------------------- result
@dataclass(frozen=True)
class TirResult:
    """A property file applied to a base parameter set.

    Attributes
    ----------
    path : str
        The file.
    fittyp : int
        Its FITTYP.
    version : str
        The Magic Formula version it selects.
    mf : MagicFormula52 or MagicFormula6
        The pure lateral force read from the file.
    model : TyreModel or QuarterCarModel
        The base set with the file's values applied.
    from_file : dict
        Parameter -> file key(s) and line it came from.
    from_base : tuple of str
        Physical parameters kept from the base set.
    defaulted : tuple of str
        Scaling factors absent from the file (taken as 1).
    radius_method : str
        How ``r`` was obtained (effective rolling radius or UNLOADED_RADIUS).
    speed : float
        Speed [km/h] at which the radius and the load curve were evaluated.
    Fn0 : float
        Static load [N] at which they were evaluated.
    load_curve : dict or None
        Section 9's qFz1 [N/m], qFz2 [N/m^2], qV1 [s^2], qV2 [s], converted.
    ctot : float or None
        Overall vertical stiffness dFz/drho at Fn0 and ``speed`` [N/m].
    fn : float or None
        Belt frequency [Hz] the user gave (cb and cr then come from the file).
    contact_length : float or None
        Contact length 2a at Fn0 [m] (reported only; not a model parameter).
    notes : tuple of str
        The warnings issued while reading.
    """

    path: str
    fittyp: int
    version: str
    mf: object
    model: object
    from_file: dict
    from_base: tuple
    defaulted: tuple
    radius_method: str
    speed: float
    Fn0: float
    load_curve: dict | None = None
    ctot: float | None = None
    fn: float | None = None
    contact_length: float | None = None
    notes: tuple = field(default_factory=tuple)

    def plot(self, ax: Axes | None = None) -> Axes:
        """Fy0 against slip [deg] at 0.5, 1 and 1.5 times FNOMIN, the model's camber, and Fn0.

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Where to draw; a new figure when None.

        Returns
        -------
        matplotlib.axes.Axes
            Slip angle [deg] against Fy0 [N].
        """
        import matplotlib.pyplot as plt
        if ax is None:
            ax = plt.figure(figsize=(6, 4), layout="constrained").add_subplot()
        alpha = np.linspace(-12.0, 12.0, 241)
        gamma = float(np.deg2rad(self.model.gamma))
        for f, style in ((0.5, ":"), (1.0, "-"), (1.5, "--")):
            Fz = f * self.mf.Fzn
            ax.plot(alpha, self.mf.lateral_force(Fz, np.deg2rad(alpha), gamma), style,
                    label=f"Fz = {Fz:.0f} N")
        ax.plot(alpha, self.mf.lateral_force(self.Fn0, np.deg2rad(alpha), gamma), "k-", lw=0.8,
                label=f"Fn0 = {self.Fn0:.0f} N")
        ax.axvline(float(self.model.alpha), color="grey", lw=0.8, label="toe of the model")
        ax.set_xlabel("slip angle alpha [deg]")
        ax.set_ylabel("pure lateral force Fy0 [N]")
        ax.set_title(f"{Path(self.path).name}: FITTYP {self.fittyp} ({self.version}), "
                     f"camber {float(self.model.gamma):g} deg", size=9)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        return ax

    def summary(self) -> str:
        """A few lines saying what came from the file."""
        lines = [f"{self.path}: FITTYP {self.fittyp} ({self.version})",
                 "from the file: " + ", ".join(f"{k} <- {v}" for k, v in self.from_file.items()),
                 "from the base set: " + ", ".join(self.from_base),
                 f"radius r = {float(self.model.r):.6g} m ({self.radius_method}) at "
                 f"Fn0 = {self.Fn0:.6g} N, {self.speed:g} km/h"]
        if self.defaulted:
            lines.append("scaling factors absent (1): " + ", ".join(self.defaulted))
        if self.ctot is not None:
            lines.append(f"overall vertical stiffness ctot = {self.ctot:.6g} N/m")
        if self.contact_length is not None:
            lines.append(f"contact length 2a = {self.contact_length:.6g} m (reported only)")
        return "\n".join(lines)


def _warn(notes: list, message: str) -> None:
    notes.append(message)                 # warned by load_tir once the file is accepted


def _emit(notes) -> None:
    for message in notes:
        warnings.warn(message, TirWarning, stacklevel=3)


def _read_mf(tf: TirFile, fittyp: int, pressure, notes: list):
    """The Magic Formula object of the file, the lines used and the defaulted scaling factors."""
    version = FITTYP_VERSIONS[fittyp]
    six = fittyp in (61, 62)
    lateral, scaling = (MF6_LATERAL, MF6_SCALING) if six else (MF52_LATERAL, MF52_SCALING)
    need = f"the {version} lateral force"
    kw, used = {}, {}
    for key in ("FNOMIN",) + lateral:
        kw[_package_name(key)] = tf.number(key, "VERTICAL" if key == "FNOMIN" else
                                           "LATERAL_COEFFICIENTS", required_by=need)
        used[_package_name(key)] = tf.find(key, "VERTICAL", "LATERAL_COEFFICIENTS").line
    if six:
        kw["pi0"] = tf.number("NOMPRES", "OPERATING_CONDITIONS", required_by=need)
        used["pi0"] = tf.find("NOMPRES", "OPERATING_CONDITIONS").line
        if pressure is None:
            kw["pi"] = tf.number("INFLPRES", "OPERATING_CONDITIONS",
                                 required_by=f"{need} (or give a pressure)")
            used["pi"] = tf.find("INFLPRES", "OPERATING_CONDITIONS").line
        else:
            kw["pi"] = float(pressure)
        phy3 = tf.number("PHY3", "LATERAL_COEFFICIENTS")
        if phy3:
            _warn(notes, f"{tf.path}:{tf.find('PHY3').line}: PHY3 = {phy3:g} is not part of the "
                  f"{version} lateral force (the camber stiffness PKY6, PKY7 is); ignored")
    elif pressure is not None:
        raise ParameterError(f"{tf.path}: pressure: MF 5.2 (FITTYP {fittyp}) has no pressure "
                             "terms; a pressure applies to MF 6.1 / 6.2 files only")
    defaulted = []
    for key in scaling:
        v = tf.number(key, "SCALING_COEFFICIENTS")
        if v is None:
            defaulted.append(key)
            v = 1.0
        else:
            used[key] = tf.find(key, "SCALING_COEFFICIENTS").line
        kw[key] = v
    lmuv = tf.number("LMUV", "SCALING_COEFFICIENTS")
    if lmuv:
        _warn(notes, f"{tf.path}:{tf.find('LMUV').line}: LMUV = {lmuv:g} (friction decay with "
              "slip speed) is not modelled in the steady lateral force; ignored")
    for key in ("FNOMIN", "LFZO", "INFLPRES", "NOMPRES"):
        e = tf.find(key)
        if e is not None and _package_name(key) in kw and isinstance(e.value, float) and not e.value > 0:
            raise tf.error(e.line, key, f"{key} = {e.value:g} must be > 0")
    name = Path(tf.path).name
    if six:
        mf = MagicFormula6(**kw, variant=f"mf{fittyp}", source=name, fittyp=fittyp)
    else:
        mf = MagicFormula52(**kw, source=name, fittyp=fittyp)
    return mf, used, tuple(defaulted)


def _load_curve(tf: TirFile, R0, Fz0, V0, pfac):
    """Section 9's load-curve constants from Q_FZ1, Q_FZ2, Q_V1, Q_V2, or None; also Cz [N/m]."""
    qfz2 = tf.number("Q_FZ2", "VERTICAL", default=0.0)
    qfz1 = tf.number("Q_FZ1", "VERTICAL")
    cz = tf.number("VERTICAL_STIFFNESS", "VERTICAL")
    if qfz1 is None and cz is None:
        return None, None, {}
    used = {}
    if qfz1 is None:            # MF 6.x: Q_FZ1 follows from Cz at FNOMIN (docs/theory/tir.rst)
        arg = (cz * R0 / Fz0) ** 2 - 4.0 * qfz2
        if arg <= 0:
            raise tf.error(tf.find("VERTICAL_STIFFNESS").line, "VERTICAL_STIFFNESS",
                           f"(Cz*R0/FNOMIN)^2 - 4*Q_FZ2 = {arg:g} <= 0: no Q_FZ1 follows")
        qfz1 = math.sqrt(arg)
        used["Q_FZ1"] = "VERTICAL_STIFFNESS"
    if cz is None:              # the stiffness at FNOMIN, standstill, of the same curve
        cz = Fz0 / R0 * math.sqrt(qfz1 ** 2 + 4.0 * qfz2)
    if V0 is None:
        raise tf.error(tf.sections.get("MODEL", tf.nlines), "LONGVL",
                       "required by the speed terms of the load curve but missing")
    qv1 = tf.number("Q_V1", "VERTICAL", default=0.0)
    qv2 = tf.number("Q_V2", "VERTICAL", default=0.0)
    curve = {"qFz1": qfz1 * Fz0 / R0 * pfac, "qFz2": qfz2 * Fz0 / R0 ** 2 * pfac,
             "qV1": qv1 * R0 ** 3 / V0 ** 2, "qV2": qv2 * R0 / V0}
    return curve, cz, used


def _ctot(curve: dict, Fz, Omega):
    """dFz/drho of the load curve (4.1-4.2) at load Fz [N] and spin Omega [rad/s], [N/m]."""
    gain = 1.0 + curve["qV2"] * abs(Omega)
    # x = rho + dr solves qFz2*x^2 + qFz1*x = Fz/gain (the stable root form, also for qFz2 = 0)
    x = 2.0 * Fz / gain / (curve["qFz1"] + math.sqrt(curve["qFz1"] ** 2 + 4.0 * curve["qFz2"] * Fz / gain))
    return gain * (2.0 * curve["qFz2"] * x + curve["qFz1"])


def _effective_radius(tf, R0, Fz0, V0, Cz, Fn0, v):
    """MF-Tyre's effective rolling radius at load Fn0 [N] and speed v [m/s], or None."""
    terms = {k: tf.number(k, "VERTICAL") for k in ("BREFF", "DREFF", "FREFF", "Q_RE0")}
    if any(t is None for t in terms.values()) or Cz is None:
        return None
    qv1 = tf.number("Q_V1", "VERTICAL", default=0.0)
    if qv1 and V0 is None:
        raise tf.error(tf.sections.get("MODEL", tf.nlines), "LONGVL",
                       "required by Q_V1 of the rolling radius but missing")
    load = Fz0 / Cz * (terms["DREFF"] * math.atan(terms["BREFF"] * Fn0 / Fz0)
                       + terms["FREFF"] * Fn0 / Fz0)
    Re = R0
    for _ in range(RE_MAX_ITER):
        Omega = v / Re
        R_Omega = R0 * (terms["Q_RE0"] + (qv1 * (Omega * R0 / V0) ** 2 if qv1 else 0.0))
        new = R_Omega - load
        if new <= 0:
            raise tf.error(tf.find("Q_RE0").line, "Q_RE0", f"effective rolling radius "
                           f"{new:g} m <= 0 at Fn0 = {Fn0:g} N")
        if abs(new - Re) <= RE_RTOL * R0:
            return new
        Re = new
    raise ConvergenceError(f"{tf.path}: effective rolling radius did not converge in "
                           f"{RE_MAX_ITER} steps (last step {abs(new - Re):.3g} m)")


def load_tir(path: str | os.PathLike, base: TyreModel | QuarterCarModel | None = None, *,
             fn: float | None = None, speed: float | None = None,
             pressure: float | None = None) -> TirResult:
    """Read an MF-Tyre property file onto a base parameter set.

    Parameters
    ----------
    path : str or Path
        The .tir file.
    base : TyreModel or QuarterCarModel, optional
        The set whose parameters the file does not give (default: preset
        ``thesis-tyre``).  Its parameters must be scalars.
    fn : float, optional
        Measured belt natural frequency [Hz]; with the file's load curve it gives
        cb and cr (eqs. 4.4-4.5).  Without it cb and cr stay the base set's.
    speed : float, optional
        Speed [km/h] at which the effective rolling radius and the load curve
        are evaluated (default: the file's LONGVL, its reference speed).
    pressure : float, optional
        Inflation pressure [Pa] for MF 6.x (default: the file's INFLPRES).

    Returns
    -------
    TirResult
        The applied model and where each parameter came from.

    Raises
    ------
    ParameterError
        A bad file (one line ``FILE:LINE: KEY: reason``) or bad arguments.
    ConvergenceError
        The effective rolling radius iteration did not converge.

    Warns
    -----
    TirWarning
        r = UNLOADED_RADIUS because the file lacks the effective-rolling-radius
        terms; coefficients in the file that the version does not use.
    """
    if base is None:
        from .presets import load_preset
        base = load_preset("thesis-tyre")
    kind = getattr(base, "kind", type(base).__name__)
    if kind not in ("tyre", "quarter-car"):
        raise ParameterError(f"--tir sets a tyre's Magic Formula, belt mass and radius; the base set "
                             f"'{getattr(base, 'name', base)}' is a {kind} model without a tyre "
                             "(give --preset or --params of a tyre or quarter-car set)")
    if any(np.ndim(getattr(base, k)) for k in MODEL_KEYS[base.kind]):
        raise ParameterError("load_tir needs a base set with scalar parameters")
    for name, v, rule in (("fn", fn, "> 0 [Hz]"), ("pressure", pressure, "> 0 [Pa]")):
        if v is not None and not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
            raise ParameterError(f"{name} = {v!r} must be a finite number {rule}")
    if speed is not None and not (isinstance(speed, (int, float)) and math.isfinite(speed)
                                  and SPEED_MIN <= speed <= SPEED_MAX):
        raise ParameterError(f"speed = {speed!r} km/h (the speed the file is evaluated at, "
                             f"--tir-speed) is outside the allowed range {SPEED_MIN:g} .. "
                             f"{SPEED_MAX:g} km/h")
    tf = read_tir(path)
    _check_units(tf)
    fittyp = _fittyp(tf)
    version = FITTYP_VERSIONS[fittyp]
    notes: list = []
    mf, used_mf, defaulted = _read_mf(tf, fittyp, pressure, notes)
    from_file = {k: f"{_file_key(k)} (line {line})" for k, line in used_mf.items()}
    if pressure is not None:
        from_file["pi"] = f"pressure argument {pressure:g} Pa"

    R0 = tf.number("UNLOADED_RADIUS", "DIMENSION", required_by="the wheel radius")
    Fz0 = mf.Fzn
    V0 = tf.number("LONGVL", "MODEL")
    if V0 is not None and not SPEED_MIN <= 3.6 * V0 <= SPEED_MAX:
        raise tf.error(tf.find("LONGVL", "MODEL").line, "LONGVL",
                       f"LONGVL = {V0:g} m/s is outside the allowed range {SPEED_MIN / 3.6:.3g} .. "
                       f"{SPEED_MAX / 3.6:.4g} m/s (the reference speed; the speed terms divide by it)")
    six = fittyp in (61, 62)
    dpi = (mf.pi - mf.pi0) / mf.pi0 if six else 0.0
    pfz1 = tf.number("PFZ1", "VERTICAL", default=0.0) if six else 0.0
    if speed is None:
        if V0 is None:
            raise tf.error(tf.sections.get("MODEL", tf.nlines), "LONGVL",
                           "no speed given and no reference speed LONGVL in the file")
        speed = 3.6 * V0
    v = speed / 3.6

    changes = {}
    belt = tf.find("BELT_MASS", "MASS", "INERTIA")
    if belt is not None:
        changes["mb"] = tf.number("BELT_MASS", "MASS", "INERTIA")
        from_file["mb"] = f"BELT_MASS (line {belt.line})"
    Fn0 = float(base.replace(**changes).Fn0) if changes else float(base.Fn0)

    curve, Cz0, curve_used = _load_curve(tf, R0, Fz0, V0, 1.0 + pfz1 * dpi)
    Cz = None if Cz0 is None else Cz0 * (1.0 + pfz1 * dpi)
    Re = _effective_radius(tf, R0, Fz0, V0, Cz, Fn0, v)
    if Re is None:
        r = R0
        radius_method = "UNLOADED_RADIUS (no effective-rolling-radius terms)"
        _warn(notes, f"{tf.path}: no effective-rolling-radius terms (BREFF, DREFF, FREFF, Q_RE0 "
              f"and a vertical stiffness); r = UNLOADED_RADIUS = {R0:g} m")
        from_file["r"] = f"UNLOADED_RADIUS (line {tf.find('UNLOADED_RADIUS').line})"
    else:
        r = Re
        radius_method = (f"effective rolling radius (BREFF, DREFF, FREFF, Q_RE0, Q_V1) at "
                         f"{speed:g} km/h")
        from_file["r"] = "BREFF, DREFF, FREFF, Q_RE0, Q_V1, UNLOADED_RADIUS, VERTICAL_STIFFNESS"
    changes["r"] = r

    ctot = None
    if curve is not None:
        Omega = v / r
        ctot = _ctot(curve, Fn0, Omega)
    if fn is not None:
        if curve is None:
            raise ParameterError(f"{tf.path}: fn: a belt frequency was given but the file has "
                                 "no load curve (Q_FZ1 or VERTICAL_STIFFNESS) to split")
        mb = changes.get("mb", base.mb)
        if curve["qFz2"] != 0:
            cb, cr, ctot = stiffness_from_load_curve(mb, fn, Fn0, speed, r, curve["qFz1"],
                                                     curve["qFz2"], curve["qV1"], curve["qV2"])
        else:
            cb, cr = split_stiffness(ctot, mb, fn)      # linear curve (Q_FZ2 = 0)
        changes.update(cb=cb, cr=cr)
        src = ("Q_FZ1, Q_FZ2, Q_V1, Q_V2" if "Q_FZ1" not in curve_used
               else "VERTICAL_STIFFNESS, Q_FZ2, Q_V1, Q_V2")
        from_file["cb"] = from_file["cr"] = f"{src} with fn = {fn:g} Hz (eqs. 4.4-4.5)"

    contact = _contact_length(tf, six, R0, Fz0, Cz, Fn0)
    model = _apply(base, mf, changes, Path(tf.path).name)
    from_base = tuple(k for k in MODEL_KEYS[base.kind] if k not in from_file)
    _emit(notes)              # only now: a refused file gives its one line and nothing else
    return TirResult(path=tf.path, fittyp=fittyp, version=version, mf=mf, model=model,
                     from_file=from_file, from_base=from_base, defaulted=defaulted,
                     radius_method=radius_method, speed=float(speed), Fn0=float(model.Fn0),
                     load_curve=curve, ctot=ctot, fn=fn, contact_length=contact,
                     notes=tuple(notes))


def _contact_length(tf, six, R0, Fz0, Cz, Fn0):
    """Contact length 2a [m] at Fn0 (MF-Swift), or None where the file lacks the terms."""
    if six:
        q1, q2 = tf.number("Q_RA1", "CONTACT_PATCH"), tf.number("Q_RA2", "CONTACT_PATCH")
        if q1 is None or q2 is None or Cz is None or (q1 == 0 and q2 == 0):
            return None
        ratio = Fn0 / (Cz * R0)                       # deflection / R0
    else:
        q1 = tf.number("Q_A1", "VERTICAL", "CONTACT_PATCH")
        q2 = tf.number("Q_A2", "VERTICAL", "CONTACT_PATCH")
        if q1 is None or q2 is None or (q1 == 0 and q2 == 0):
            return None
        ratio = Fn0 / Fz0
    return 2.0 * R0 * (q2 * ratio + q1 * math.sqrt(ratio))


def _apply(base, mf, changes: dict, filename: str):
    from dataclasses import replace as dc_replace
    name = f"{base.name.rstrip('*')} + {filename}"
    return dc_replace(base, mf=mf, name=name, **changes)


# ---------------------------------------------------------------- writing
def _fmt(v) -> str:
    return repr(float(v))           # shortest text that reads back to the same float


def write_tir(obj, path: str | os.PathLike, *, radius: float | None = None) -> None:
    """Write a parameter set as an MF-Tyre property file (SI units).

    Parameters
    ----------
    obj : TyreModel, QuarterCarModel, MagicFormula, MagicFormula52 or MagicFormula6
        The set.  A model also gives BELT_MASS = mb, UNLOADED_RADIUS = r and a
        linear load curve of stiffness ctot = cb*cr/(cb + cr) (Q_FZ1 =
        ctot*r/FNOMIN, Q_FZ2 = Q_V1 = Q_V2 = 0) with effective-rolling-radius
        terms that make Re = r exactly (Q_RE0 = 1, BREFF = DREFF = FREFF = 0), so
        :func:`load_tir` with ``fn = model.fn`` returns mb, r, cb and cr.
    path : str or Path
        Output file, written whole or not at all.
    radius : float, optional
        UNLOADED_RADIUS [m] for a bare Magic Formula set (required then).

    Notes
    -----
    :class:`MagicFormula` sets are written as MF 5.2 (FITTYP 6, the PAC2002
    value) with scaling factors 1.  Its ``thesis`` form differs from MF 5.2 in
    two camber terms (:theory:`magic-formula`); where pKy3, pVy3 or pVy4 are
    nonzero a :class:`TirWarning` says so (the two forms agree at zero camber).

    Raises
    ------
    ParameterError
        Array-valued parameters, a bare Magic Formula set without ``radius``.
    """
    model = obj if hasattr(obj, "kind") else None
    mf = model.mf if model is not None else obj
    if not isinstance(mf, (MagicFormula, MagicFormula52, MagicFormula6)):
        raise ParameterError(f"write_tir needs a model or a Magic Formula set, got {type(obj).__name__}")
    values = dict(mf.coefficients())
    if model is not None:
        values.update({k: getattr(model, k) for k in MODEL_KEYS[model.kind]})
    bad = [k for k, v in values.items() if np.ndim(v)]
    if bad:
        raise ParameterError(f"write_tir: parameter '{bad[0]}' is an array; a property file "
                             "holds one tyre (pick one element)")
    if model is None and radius is None:
        raise ParameterError("write_tir: give radius= (UNLOADED_RADIUS [m]) for a bare Magic "
                             "Formula set")
    R0 = float(model.r) if model is not None else float(radius)
    if not (math.isfinite(R0) and R0 > 0):
        raise ParameterError(f"write_tir: radius = {radius!r} must be a finite number > 0 [m]")

    if isinstance(mf, MagicFormula6):
        fittyp = int(mf.variant[2:])                   # "mf61" -> 61, "mf62" -> 62
        lateral, scaling = MF6_LATERAL, MF6_SCALING
    else:
        fittyp = mf.fittyp if isinstance(mf, MagicFormula52) else 6
        lateral, scaling = MF52_LATERAL, MF52_SCALING
    if isinstance(mf, MagicFormula) and mf.variant == "thesis" and any(
            getattr(mf, k) != 0 for k in ("pKy3", "pVy3", "pVy4")):
        warnings.warn(f"write_tir: the thesis form of pKy3, pVy3, pVy4 ({theory_page('magic-formula')}) "
                      "is written as MF 5.2, whose camber terms differ; the two agree at zero camber",
                      TirWarning, stacklevel=2)
    if model is not None and model.cb < model.cr:
        warnings.warn("write_tir: cb < cr; reading the file back with fn gives them swapped "
                      "(eqs. 4.4-4.5 take the larger root as cb)", TirWarning, stacklevel=2)
    src = f"parameter set '{model.name}'" if model is not None else "a Magic Formula set"
    out = ["[MDI_HEADER]",
           "FILE_TYPE                = 'tir'",
           "FILE_VERSION             = 3.0",
           "FILE_FORMAT              = 'ASCII'",
           f"! written by polywear from {src}",
           "$----------------------------------------------------------------units",
           "[UNITS]",
           "LENGTH                   = 'meter'",
           "FORCE                    = 'newton'",
           "ANGLE                    = 'radian'",
           "MASS                     = 'kg'",
           "TIME                     = 'second'",
           "$----------------------------------------------------------------model",
           "[MODEL]"]
    if fittyp in (6, 21, 52):
        out.append("PROPERTY_FILE_FORMAT     = 'PAC2002'")
    out += [f"FITTYP                   = {fittyp:<24d} $ {FITTYP_VERSIONS[fittyp]}",
            "TYRESIDE                 = 'LEFT'",
            f"LONGVL                   = {16.7!r:<24} $ reference speed [m/s] (no speed terms below)",
            "$------------------------------------------------------------dimension",
            "[DIMENSION]",
            f"UNLOADED_RADIUS          = {_fmt(R0):<24} $ free radius [m]"]
    if fittyp in (61, 62):
        out += ["$-------------------------------------------------operating conditions",
                "[OPERATING_CONDITIONS]",
                f"INFLPRES                 = {_fmt(mf.pi):<24} $ inflation pressure [Pa]",
                f"NOMPRES                  = {_fmt(mf.pi0):<24} $ nominal pressure [Pa]"]
    if model is not None:
        out += ["$--------------------------------------------------------------inertia",
                "[INERTIA]",
                f"BELT_MASS                = {_fmt(model.mb):<24} $ belt mass [kg]"]
    out += ["$-------------------------------------------------------------vertical",
            "[VERTICAL]",
            f"FNOMIN                   = {_fmt(mf.Fzn):<24} $ nominal load [N]"]
    if model is not None:
        ctot = float(model.cb * model.cr / (model.cb + model.cr))
        out += [f"VERTICAL_STIFFNESS       = {_fmt(ctot):<24} $ cb*cr/(cb + cr) [N/m] (eq. 4.5)",
                f"Q_FZ1                    = {_fmt(ctot * R0 / mf.Fzn):<24} $ linear load curve",
                "Q_FZ2                    = 0.0",
                "Q_V1                     = 0.0",
                "Q_V2                     = 0.0",
                "Q_RE0                    = 1.0                      $ Re = UNLOADED_RADIUS",
                "BREFF                    = 0.0",
                "DREFF                    = 0.0",
                "FREFF                    = 0.0"]
    out += ["$-------------------------------------------------scaling coefficients",
            "[SCALING_COEFFICIENTS]"]
    out += [f"{k:<24} = {_fmt(values.get(k, 1.0))}" for k in scaling]
    out += ["$-------------------------------------------------lateral coefficients",
            "[LATERAL_COEFFICIENTS]"]
    out += [f"{k:<24} = {_fmt(values[_package_name(k)])}" for k in lateral]
    with atomic_path(path) as tmp:
        Path(tmp).write_text("\n".join(out) + "\n")
