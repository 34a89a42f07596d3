"""Wear-loop models from the engineer's own mechanics: receptances of bodies (:theory:`receptance`).

K(lambda) = (C^-1 + sum_b R_b(lambda))^-1 at m contacts, C = diag(kH_i), each body's R_b
from an FE modal table (exact) or from measured receptances (fitted, :mod:`stability.fit`).
The model is thin: data -> bodies' receptances -> coupled K -> a real state space that the
wear-loop solvers take.  m = 1 (a tyre, any one-contact vehicle) is a
:class:`~stability.vehicle.VehicleModel` (:class:`ReceptanceVehicle`); m >= 2 (a wheelset,
N axles) a several-track model (:class:`ReceptanceModel`).  Build either with
:func:`receptance_model`, or from a parameter file::

    model = "receptance"
    [tracks]                       # a number applies to every track, a list gives one per track
    radius = 0.46                  # [m]
    Fn0 = 70e3                     # [N]
    contact_stiffness = 1.4e9      # kH [N/m]
    wear_law = "sueoka"            # and the wear-law keys (uniform_wear, n, nu, alpha, ...)
    uniform_wear = 0.01
    n = 1.0
    [[body]]
    name = "wheelset"
    modes = "wheelset_modes.csv"   # an FE modal table (paths relative to this file)
    [[body]]
    name = "track"
    frf = "track_receptance.csv"   # measured receptances
    quantity = "receptance"        # or "mobility", "accelerance"
    uncertainty = 0.01             # the data's relative error (default 0)

The number of tracks m is the length of a per-track list in [tracks], else the largest body's
number of contacts; a body of p < m contacts is one axle's and repeats block-diagonally.
"""
from __future__ import annotations

import difflib
import math
import os
from dataclasses import dataclass, replace as _dc_replace
from pathlib import Path

import numpy as np

from .coupling import Body, couple, sum_state_space
from .errors import ParameterError
from .fit import FIT_RTOL, fit_receptance
from .frf import FRFData, ModalTable, read_frf, read_modal_table
from .magic_formula import MF_KEYS, MagicFormula
from .parameters import validate_value
from .tracks import MultiTrackModel
from .vehicle import VehicleModel

__all__ = ["ReceptanceModel", "ReceptanceVehicle", "receptance_model", "modes_body", "frf_body",
           "model_from_values", "check_track_key", "TRACK_KEYS", "BODY_KEYS", "check_frequency_range",
           "fit_statement"]

#: Keys of a receptance set's [tracks] table.
TRACK_KEYS = ("radius", "Fn0", "contact_stiffness", "kappa", "wear_law", "nu", "n", "alpha", "gamma",
              "uniform_wear", "a_s", "a_c", "patch_length", "patch_pressure", "mf_variant") + MF_KEYS
#: Keys of a [[body]] table.
BODY_KEYS = ("name", "modes", "frf", "quantity", "uncertainty", "residual_compliance", "tolerance",
             "max_order")


def _stiffness(name, x):
    """kH [N/m] by the one rule of :data:`stability.parameters.SPECS` (``kH``)."""
    try:
        return float(validate_value("kH", x))
    except ParameterError as exc:
        raise ParameterError(str(exc).replace("'kH'", f"'{name}'"), name=name) from None


def _contacts(bodies, m=None) -> int:
    if not bodies:
        raise ParameterError("a receptance model needs at least one body ([[body]] with modes or frf)")
    for b in bodies:
        if not isinstance(b, Body):
            raise ParameterError("bodies must be Body objects (modes_body, frf_body), got "
                                 f"{type(b).__name__}")
    sizes = [b.m for b in bodies]
    m = max(sizes) if m is None else m
    for b in bodies:
        if b.m != m:
            raise ParameterError(f"body '{b.name}' has {b.m} contacts but the model has {m} tracks: give "
                                 "every body all the contacts, or one axle's (a divisor of m)")
    return m


def _coupled(bodies, kH):
    return couple(sum_state_space([b.state_space() for b in bodies]), kH)


def _track_names(bodies, m):
    p = min(int(b.source.p) for b in bodies)
    if p == 2 and m > 2:
        return tuple(f"axle {i // 2 + 1} {'left' if i % 2 == 0 else 'right'}" for i in range(m))
    if m == 2 and p == 2:
        return ("left (1)", "right (2)")
    return tuple(f"track {i + 1}" for i in range(m))


class _Receptance:
    """What both receptance classes add: their bodies, data ranges and fit statements."""

    @property
    def fit_reports(self) -> tuple:
        """The :class:`~stability.fit.FitReport` of every fitted body (empty for exact data)."""
        return tuple(b.report for b in self.bodies if b.report is not None)

    def receptance(self, lam) -> np.ndarray:
        """sum_b R_b(lambda) [m/N], shape ``lam.shape + (m, m)``.

        Parameters
        ----------
        lam : array_like, complex
            Physical Laplace values [rad/s].

        Returns
        -------
        np.ndarray, complex
        """
        return sum(b.receptance(lam) for b in self.bodies)

    def _body_parameters(self) -> list:
        return [b.describe() for b in self.bodies]


# ---------------------------------------------------------------- m >= 2
@dataclass(frozen=True, eq=False)
class ReceptanceModel(_Receptance, MultiTrackModel):
    """m >= 2 wear tracks whose K comes from bodies' receptances (:theory:`receptance`).

    K = (diag(1/kH) + sum_b R_b)^-1; everything else (radii, wear laws, patches) is
    :class:`~stability.tracks.MultiTrackModel`'s.

    Attributes
    ----------
    bodies : tuple of Body
        The bodies at the contacts (:func:`modes_body`, :func:`frf_body`).
    kH : float or per track
        Linearised contact (Hertz) stiffness kH_i [N/m] (key ``contact_stiffness`` in a
        parameter file; ``kH`` in ``replace`` and ``--set``, as the wheelset's).
    A, B, C, D : np.ndarray
        The coupled K's state space (derived; not parameters).
    """

    bodies: tuple = ()
    kH: object = None
    name: str = "receptance"
    kind = "receptance"
    _TRACK_FIELDS = MultiTrackModel._TRACK_FIELDS + ("kH",)

    def __post_init__(self):
        bodies = tuple(self.bodies)
        m = _contacts(bodies)
        if m < 2:
            raise ParameterError("one contact is a ReceptanceVehicle (receptance_model builds it)")
        if self.kH is None:
            raise ParameterError("a receptance model needs its contact stiffness 'contact_stiffness' "
                                 "kH [N/m] (one value, or one per track)", name="kH")
        kH = np.asarray(self.kH, dtype=object)
        kH = np.full(m, kH.item(), dtype=object) if kH.ndim == 0 else kH
        if kH.ndim != 1 or kH.size != m:
            raise ParameterError(f"parameter 'kH' (contact_stiffness) has {kH.size} values; give one per "
                                 f"track ({m}) or one for all", name="kH")
        kH = np.array([_stiffness(f"kH_{i + 1}", x) for i, x in enumerate(kH)])
        kH.setflags(write=False)
        object.__setattr__(self, "bodies", bodies)
        object.__setattr__(self, "kH", kH)
        A, B, C, D = _coupled(bodies, kH)
        for k, v in (("A", A), ("B", B), ("C", C), ("D", D)):
            object.__setattr__(self, k, v)
        super().__post_init__()

    @property
    def track_names(self) -> tuple:
        """Each track's name (axle and side when the bodies are one axle's)."""
        return _track_names(self.bodies, self.m)

    def valid_keys(self) -> tuple:
        """Names ``replace`` and ``--set`` accept (K's matrices and the bodies are not parameters).

        Returns
        -------
        tuple of str
        """
        return tuple(k for k in MultiTrackModel.valid_keys(self) if k not in ("A", "B", "C", "D", "bodies"))

    def parameters(self) -> dict:
        """All parameters as a flat dict; the bodies as their descriptions (file, fit).

        Returns
        -------
        dict
        """
        out = {k: v for k, v in MultiTrackModel.parameters(self).items()
               if k not in ("A", "B", "C", "D", "bodies")}
        out["bodies"] = self._body_parameters()
        return out


# ---------------------------------------------------------------- m = 1
@dataclass(frozen=True, eq=False)
class ReceptanceVehicle(_Receptance, VehicleModel):
    """One contact whose K comes from bodies' receptances: K = (1/kH + sum_b R_b)^-1.

    A :class:`~stability.vehicle.VehicleModel` in every use (K's num/den are derived from
    the coupled state space); the bodies and contact stiffness are kept for the fit
    statement and the error analysis (:mod:`stability.uncertainty`).

    Attributes
    ----------
    bodies : tuple of Body
        One-contact bodies.
    kH : float
        Linearised contact stiffness [N/m] (key ``contact_stiffness`` in a parameter file;
        the name ``contact_stiffness`` is the one-track models' K method).
    """

    bodies: tuple = ()
    kH: float | None = None
    name: str = "receptance"

    def __post_init__(self):
        bodies = tuple(self.bodies)
        if _contacts(bodies) != 1:
            raise ParameterError("a ReceptanceVehicle has one contact; several are a ReceptanceModel")
        if self.kH is None:
            raise ParameterError("a receptance model needs its contact stiffness 'contact_stiffness' "
                                 "kH [N/m]", name="kH")
        kH = _stiffness("kH", self.kH)
        object.__setattr__(self, "bodies", bodies)
        object.__setattr__(self, "kH", kH)
        A, B, C, D = _coupled(bodies, [kH])
        den = np.poly(A) if A.size else np.ones(1)
        num = (np.poly(A - B @ C) - den if A.size else np.zeros(1)) + D[0, 0] * den
        object.__setattr__(self, "num", tuple(float(x) for x in num))
        object.__setattr__(self, "den", tuple(float(x) for x in den))
        super().__post_init__()

    def replace(self, **changes) -> ReceptanceVehicle:
        """A copy with parameters changed (``kH`` [N/m] and the vehicle's keys).

        Parameters
        ----------
        **changes
            ``kH``, ``bodies`` or any :class:`~stability.vehicle.VehicleModel` key.

        Returns
        -------
        ReceptanceVehicle
        """
        own = {k: changes.pop(k) for k in ("kH", "bodies") if k in changes}
        base = self
        if own:
            star = self.name if self.name.endswith("*") else self.name + "*"
            own.setdefault("name", changes.pop("name", star))
            base = _dc_replace(self, **own)
        return VehicleModel.replace(base, **changes) if changes else base

    def check_parameter(self, name: str) -> None:
        """Raise ParameterError unless ``name`` is a parameter (``kH`` or a vehicle key).

        Parameters
        ----------
        name : str
        """
        if name != "kH":
            VehicleModel.check_parameter(self, name)

    @property
    def track_names(self) -> tuple:
        """The one contact's name."""
        return ("contact",)

    def parameters(self) -> dict:
        """All parameters as a flat dict (K's num/den derived), the bodies as their descriptions.

        Returns
        -------
        dict
        """
        out = VehicleModel.parameters(self)
        out["kH"] = self.kH
        out["bodies"] = self._body_parameters()
        return out


# ---------------------------------------------------------------- builders
def modes_body(name: str, modes, copies: int = 1, residual=None, uncertainty: float = 0.0) -> Body:
    """A body from an FE modal table (a file or a :class:`~stability.frf.ModalTable`).

    Parameters
    ----------
    name : str
        The body's name.
    modes : str, Path or ModalTable
        The CSV file (``frequency_hz,damping_ratio,modal_mass_kg,shape_1,...``) or the table.
    copies : int
        Axles it repeats for (block-diagonally).
    residual : array_like, optional
        Residual compliance R0 [m/N] (a number times the identity, or p x p).
    uncertainty : float
        Stated relative error of the FE receptance [-] (default 0: exact).

    Returns
    -------
    Body
    """
    table = modes if isinstance(modes, ModalTable) else read_modal_table(modes, residual=residual)
    return Body(name=str(name), source=table, copies=copies, uncertainty=uncertainty, kind="modes")


def frf_body(name: str, frf, copies: int = 1, quantity: str = "receptance", uncertainty: float = 0.0,
             tol: float = FIT_RTOL, max_order: int | None = None) -> Body:
    """A body from measured receptances, fitted (:func:`stability.fit.fit_receptance`).

    Parameters
    ----------
    name : str
        The body's name.
    frf : str, Path or FRFData
        The CSV file (``frequency_hz,re_11,im_11,...``) or the data.
    copies : int
        Axles it repeats for (block-diagonally).
    quantity : str
        The file's quantity ("receptance", "mobility", "accelerance"; files only).
    uncertainty : float
        The data's relative error [-].
    tol : float
        Fit tolerance (relative RMS).
    max_order : int, optional
        Cap on the fit's order.

    Returns
    -------
    Body
    """
    data = frf if isinstance(frf, FRFData) else read_frf(frf, quantity=quantity, uncertainty=uncertainty)
    if isinstance(frf, FRFData) and uncertainty:
        data = FRFData(data.frequency_hz, data.R, uncertainty, data.quantity, data.source)
    fit = fit_receptance(data.frequency_hz, data.R, tol=tol, uncertainty=data.uncertainty,
                         max_order=max_order, source=Path(data.source).name if data.source else name)
    return Body(name=str(name), source=fit, copies=copies, kind="frf")


def receptance_model(bodies, contact_stiffness, radius, Fn0, **parameters):
    """The wear-loop model of bodies at m contacts (:theory:`receptance`).

    Parameters
    ----------
    bodies : list of Body
        From :func:`modes_body` / :func:`frf_body` (a body of p < m contacts given with
        ``copies = m/p``, or left to this function: it repeats it to the largest body's m).
    contact_stiffness : float or per track
        kH [N/m].
    radius : float or per track
        Wheel radius [m].
    Fn0 : float or per track
        Static contact force [N].
    **parameters
        The wear law's keys (``wear_law``, ``nu``, ``n``, ``alpha``, ``gamma``, ``uniform_wear``,
        ``a_s``, ``a_c``, ``kappa``, ``mf``), ``patch_length``, ``patch_pressure``, ``name``,
        and ``m`` (the number of tracks, default the largest body's).

    Returns
    -------
    ReceptanceModel or ReceptanceVehicle
        m >= 2 or m = 1.

    Raises
    ------
    ParameterError
        A body whose contacts do not divide m, a bad value.
    """
    bodies = list(bodies)
    m = parameters.pop("m", None)
    m = max(int(b.m) for b in bodies) if m is None and bodies else m
    out = []
    for b in bodies:
        if isinstance(b, Body) and b.copies == 1 and m and b.m < m:
            if m % b.m:
                raise ParameterError(f"body '{b.name}' has {b.m} contacts, which do not divide the model's "
                                     f"{m} tracks (one axle's table repeats per axle)")
            b = Body(b.name, b.source, m // b.m, b.uncertainty, b.kind)
        out.append(b)
    if "kappa" in parameters:
        parameters["kappa_pin"] = parameters.pop("kappa")
    if m == 1:
        scalars = {}
        for key, v in (("kH", contact_stiffness), ("r", radius), ("Fn0", Fn0)):
            scalars[key] = float(np.ravel(v)[0]) if np.ndim(v) and np.size(v) == 1 else v
        return ReceptanceVehicle(bodies=tuple(out), **scalars, **parameters)
    return ReceptanceModel(bodies=tuple(out), kH=contact_stiffness, radius=radius, Fn0=Fn0, **parameters)


# ---------------------------------------------------------------- parameter files
def check_track_key(key: str) -> None:
    """Refuse a key that a receptance set's [tracks] table may not hold.

    Parameters
    ----------
    key : str

    Raises
    ------
    ParameterError
        With a "did you mean" hint.
    """
    if key not in TRACK_KEYS:
        near = difflib.get_close_matches(key, TRACK_KEYS, n=1, cutoff=0.5)
        hint = f"; did you mean '{near[0]}'?" if near else ""
        raise ParameterError(f"unknown [tracks] key '{key}' for the receptance model{hint}", name=key)


def _body_from_table(t: dict, where: str, base_dir: Path) -> Body:
    if not isinstance(t, dict):
        raise ParameterError(f"{where}: each [[body]] must be a table")
    for k in t:
        if k not in BODY_KEYS:
            near = difflib.get_close_matches(k, BODY_KEYS, n=1, cutoff=0.5)
            hint = f"; did you mean '{near[0]}'?" if near else ""
            raise ParameterError(f"{where}: unknown [[body]] key '{k}'{hint}")
    name = t.get("name")
    if not isinstance(name, str) or not name:
        raise ParameterError(f"{where}: every [[body]] needs a 'name'")
    if ("modes" in t) == ("frf" in t):
        raise ParameterError(f"{where}: body '{name}' needs either modes = \"FILE.csv\" or "
                             "frf = \"FILE.csv\"")
    key = "modes" if "modes" in t else "frf"
    if not isinstance(t[key], str):
        raise ParameterError(f"{where}: body '{name}': {key} must be a file name")
    path = Path(t[key])
    path = path if path.is_absolute() else base_dir / path
    unc = t.get("uncertainty", 0.0)
    if key == "modes":
        extra = [k for k in ("quantity", "tolerance", "max_order") if k in t]
        if extra:
            raise ParameterError(f"{where}: body '{name}': '{extra[0]}' goes with frf data, not a "
                                 "modal table")
        return modes_body(name, path, residual=t.get("residual_compliance"), uncertainty=unc)
    if "residual_compliance" in t:
        raise ParameterError(f"{where}: body '{name}': 'residual_compliance' goes with a modal table")
    return frf_body(name, path, quantity=t.get("quantity", "receptance"), uncertainty=unc,
                    tol=t.get("tolerance", FIT_RTOL), max_order=t.get("max_order"))


def model_from_values(values: dict, name: str = "receptance", where: str = "receptance set",
                      base_dir: str | os.PathLike | None = None):
    """A receptance model from a parameter set's values (the [tracks] keys and ``_bodies``).

    Parameters
    ----------
    values : dict
        [tracks] keys by name and ``_bodies``: the list of [[body]] tables.
    name : str
        The set's name.
    where : str
        The file, for messages.
    base_dir : str or Path, optional
        Where relative body paths start (the parameter file's folder; default the current one).

    Returns
    -------
    ReceptanceModel or ReceptanceVehicle
    """
    values = dict(values)
    tables = values.pop("_bodies", None)
    if not tables:
        raise ParameterError(f"{where}: a receptance set needs at least one [[body]] table")
    base = Path(base_dir) if base_dir is not None else Path.cwd()
    bodies = [_body_from_table(t, where, base) for t in tables]
    for k in values:
        check_track_key(k)
    for k in ("radius", "Fn0", "contact_stiffness"):
        if k not in values:
            raise ParameterError(f"{where}: [tracks] needs '{k}'", name=k)
    lists = [len(v) for v in values.values() if isinstance(v, (list, tuple))]
    m = max(lists) if lists else None
    mf_kw = {k: values.pop(k) for k in list(values) if k in MF_KEYS}
    if "mf_variant" in values:
        mf_kw["variant"] = values.pop("mf_variant")
    if mf_kw:
        values["mf"] = MagicFormula(**mf_kw)
    kw = dict(values)
    if m is not None:
        kw["m"] = m
    return receptance_model(bodies, kw.pop("contact_stiffness"), kw.pop("radius"), kw.pop("Fn0"), name=name,
                            **kw)


# ---------------------------------------------------------------- the data's range
def check_frequency_range(model, vmin: float, vmax: float, kmax: int) -> None:
    """Refuse a map whose spot frequencies k*V/(2*pi*r) miss a body's data range entirely.

    Parameters
    ----------
    model : ReceptanceModel or ReceptanceVehicle (or any model: others pass)
    vmin, vmax : float
        Speed range [km/h].
    kmax : int
        Highest spot number.

    Raises
    ------
    ParameterError
        Naming the body, its data range and the map's spot frequencies.
    """
    r = float(np.min(getattr(model, "radii", [getattr(model, "r", 1.0)])))
    r_hi = float(np.max(getattr(model, "radii", [getattr(model, "r", 1.0)])))
    f_lo = vmin / 3.6 / (2 * math.pi * r_hi)
    f_hi = kmax * vmax / 3.6 / (2 * math.pi * r)
    for b in getattr(model, "bodies", ()):
        rng = b.frequency_range
        if rng is not None and (rng[1] < f_lo or rng[0] > f_hi):
            raise ParameterError(f"body '{b.name}': its data ({rng[0]:.4g}-{rng[1]:.4g} Hz) misses the map's "
                                 f"spot frequencies k*V/(2*pi*r) = {f_lo:.4g}-{f_hi:.4g} Hz entirely: the "
                                 "bands would come from the fit's extrapolation alone")


def fit_statement(model) -> str:
    """The model's fits in one line ("" when no body is fitted), for tables and reports.

    Parameters
    ----------
    model : object
        Any model; one with fitted bodies (``fit_reports``) gives their statements.

    Returns
    -------
    str
    """
    reps = tuple(getattr(model, "fit_reports", ()))
    return "; ".join(r.statement() for r in reps)

