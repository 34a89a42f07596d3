"""A model's parameters listed: name, value, unit, allowed range, meaning (``--list-parameters``).

Every model kind is covered, the one-track models (:theory:`conventions`) and the
several-track ones (:theory:`tracks`), with the values of the set at hand (a preset, a
file, a .tir file, ``--set``): the names are those ``--set NAME=VALUE``, ``replace()`` and
the parameter files take.  The units and ranges are the ones the validation checks
(:data:`stability.parameters.SPECS`, :data:`stability.parameters.TRACK_SPECS`), never a
second copy of them.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import get_args

from .magic_formula import Variant
from .parameters import (EXTRA_UNITS, MODEL_KEYS, RADIUS_RANGE, SPECS, TRACK_SPECS, ParameterSpec,
                         unit_of)
from .patch import PATCH_PRESSURES
from .tracks import AXLES_MAX, TRACKS
from .wear import UNIFORM_WEAR_MAX, WEAR_LAWS

__all__ = ["ParameterRow", "parameter_rows", "parameter_table", "CHOICES"]

#: The keys that take a name, and the names each takes.
CHOICES = {"wear_law": WEAR_LAWS, "patch_pressure": PATCH_PRESSURES, "mf_variant": get_args(Variant),
           "track": TRACKS}

#: Meaning and allowed values of the keys no range rule checks (``EXTRA_KEYS`` and the
#: several-track models' structured fields).
_OTHER = {
    "wear_law": ("wear law: Veen's local law, Sueoka's global law, or both", None),
    "uniform_wear": ("Sueoka's law: the uniform wear rate h (tread life); unset: from a_s, a_c",
                     f"> 0 and <= {UNIFORM_WEAR_MAX:g} mm per 1000 km"),
    "a_s": ("Sueoka's law: slip factor of beta = |a_s*alpha + a_c*gamma|", "a finite number"),
    "a_c": ("Sueoka's law: camber factor of beta", "a finite number"),
    "kappa": ("the wear coefficient kappa, pinned (unset: from the wear law)",
              "finite, |kappa*K(inf)| < 1"),
    "Cwear": ("the thesis' wear coefficient Cwear (eq. 3.22), pinned (unset: from the Magic Formula)",
              "finite, |Cwear| < 1"),
    "patch_pressure": ("pressure over the contact patch", None),
    "mf_variant": ("Magic Formula form: the thesis' (App. E) or Pacejka 2002", None),
    "rib_split": ("asymmetry eps of the ribs' wear: kappa_i = 2*kappa*(1 +- eps)", "|rib_split| < 1"),
    "mode_shape": ("each wheelset mode's shape at the two contacts (left, right)",
                   "two finite numbers per mode, not both 0"),
    "track": ("the rail under the wheels: a lumped rail mass on pad and ballast, or a continuous "
              "Euler-Bernoulli beam on a two-layer foundation (its receptance fitted)", None),
    "axles": ("number of wheelsets on the rails, each its own modes, coupled through the rail",
              f"a whole number from 1 to {AXLES_MAX}"),
}
#: The several-track models' fields that are not parameters of ``--set`` (the set's label,
#: the Magic Formula object, a user's K: given in the file's [vehicle] table).
_NOT_LISTED = ("name", "mf", "A", "B", "C", "D", "kappa_pin")


@dataclass(frozen=True)
class ParameterRow:
    """One parameter of a model.

    Attributes
    ----------
    name : str
        The key of ``--set``, ``replace()`` and the parameter files.
    value : object
        Its value in the model (a list for per-track or per-mode values; None: not set).
    unit : str
        Its unit ("-": none; "" for a name).
    allowed : str
        The allowed values, in words (the range the validation checks).
    meaning : str
        What it is.
    group : str
        "model", "wear law and contact" or "Magic Formula".
    """

    name: str
    value: object
    unit: str
    allowed: str
    meaning: str
    group: str


def _spec_row(spec: ParameterSpec, value, group: str) -> ParameterRow:
    return ParameterRow(spec.name, value, spec.unit, spec.allowed, spec.description, group)


def _other_row(name: str, value, group: str) -> ParameterRow:
    meaning, allowed = _OTHER[name]
    if name in CHOICES:
        allowed = " | ".join(CHOICES[name])
    return ParameterRow(name, value, EXTRA_UNITS.get(name, "-") if name not in CHOICES else "", allowed,
                        meaning, group)


def _row(name: str, value, group: str, model) -> ParameterRow:
    """The row of one key of ``model`` (a spec's range, or the words of ``_OTHER``)."""
    if name in ("radius", "r") and model.m > 1:
        s = SPECS["r"]
        what = "radius of each track" if name == "radius" else "wheel radius (track 1)"
        return ParameterRow(name, value, s.unit, s.allowed, what, group)
    if name == "dr":
        lo, hi = RADIUS_RANGE[0] - float(model.r), RADIUS_RANGE[1] - float(model.r)
        return ParameterRow(name, value, "m", f">= {lo:g} and <= {hi:g} m (r + dr a radius)",
                            "radius difference r_2 - r_1 of the wheels (0: equal)", group)
    # the wheelset's uniform_wear is its required tread wear rate; elsewhere Sueoka's optional one
    if name in TRACK_SPECS and (name != "uniform_wear" or model.kind == "railway-wheelset"):
        return _spec_row(TRACK_SPECS[name], value, group)
    if name in _OTHER:
        return _other_row(name, value, group)
    if name in SPECS:
        return _spec_row(SPECS[name], value, group)
    return ParameterRow(name, value, unit_of(name), "", "", group)


def parameter_rows(model) -> list[ParameterRow]:
    """Every parameter of ``model`` with its value, unit, allowed range and meaning.

    Parameters
    ----------
    model : TyreModel, QuarterCarModel, VehicleModel or a several-track model
        Any model (:func:`stability.load_preset`, :func:`stability.load_params`).

    Returns
    -------
    list of ParameterRow
        The model's own parameters first, then the wear law's and the contact's, then the
        Magic Formula's (where the model has one).  Per-track and per-mode values are
        lists; an optional parameter that is not set has the value None.
    """
    values = model.parameters()
    values.setdefault("kappa", getattr(model, "kappa_pin", None))
    rows = []
    mf_names = list(model.mf.coefficients()) + ["mf_variant"] if hasattr(model, "mf") else []
    law_names = ["wear_law", "uniform_wear", "a_s", "a_c", "kappa", "Cwear", "patch_length",
                 "patch_pressure"]
    if getattr(model, "kind", "") in MODEL_KEYS:                # one track
        own = list(MODEL_KEYS[model.kind])
    else:                                                       # several tracks: the dataclass fields
        fields = [k for k in model.valid_keys() if k not in mf_names]
        indexed = {f"{base}_{i}" for base in fields for i in range(1, 100)}
        own = [k for k in fields if k not in indexed and k not in _NOT_LISTED and k not in law_names]
        law_names = [k for k in law_names if k in fields]
    for name in own:
        rows.append(_row(name, values.get(name), "model", model))
    for name in law_names:
        rows.append(_row(name, values.get(name, getattr(model, name, None)), "wear law and contact", model))
    for name in mf_names:
        rows.append(_row(name, values.get(name), "Magic Formula", model))
    return rows


def _shown(value) -> str:
    if value is None:
        return "(not set)"
    if isinstance(value, str):
        return value
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_shown(v) for v in value) + "]"
    try:
        return f"{float(value):.6g}"
    except (TypeError, ValueError):
        return str(value)


def parameter_table(model) -> str:
    """The parameters of ``model`` as a text table (what ``--list-parameters`` prints).

    Parameters
    ----------
    model : TyreModel, QuarterCarModel, VehicleModel or a several-track model
        Any model.

    Returns
    -------
    str
        A title line, one line per parameter (name, value, unit, allowed, meaning) under
        the headings of :func:`parameter_rows`' groups, and how to set them.
    """
    rows = parameter_rows(model)
    tracks = f", {model.m} wear tracks" if model.m > 1 else ""
    lines = [f"parameters of the {model.kind} model '{getattr(model, 'name', '')}'{tracks} "
             "(set one with --set NAME=VALUE; SI units, angles in deg):"]
    w_name = max(len(r.name) for r in rows)
    w_value = min(max(len(_shown(r.value)) for r in rows), 36)    # a longer value pushes its row
    w_unit = max(len(r.unit) for r in rows)
    w_allowed = max(len(r.allowed) for r in rows)
    group = None
    for r in rows:
        if r.group != group:
            group = r.group
            lines += ["", f"{group}:",
                      f"  {'name':<{w_name}}  {'value':<{w_value}}  {'unit':<{w_unit}}  "
                      f"{'allowed':<{w_allowed}}  meaning"]
        lines.append(f"  {r.name:<{w_name}}  {_shown(r.value):<{w_value}}  {r.unit:<{w_unit}}  "
                     f"{r.allowed:<{w_allowed}}  {r.meaning}".rstrip())
    if model.m > 1:
        lines += ["", "a list is one value per track (or mode), or one value for all; NAME_i (1-based) "
                      "sets track or mode i alone: " + ", ".join(_indexed_examples(model))]
    if getattr(model, "kind", "") == "vehicle" or getattr(model, "kind", "") == "multi-track":
        lines += ["", "K (the [vehicle] table: num/den or A, B, C, D) comes from the parameter file"]
    return "\n".join(lines)


def _indexed_examples(model) -> list[str]:
    keys = model.valid_keys()
    out = [k for k in keys if k.rsplit("_", 1)[-1].isdigit() and k.rsplit("_", 1)[0] in keys]
    return out[:4] + (["..."] if len(out) > 4 else [])
