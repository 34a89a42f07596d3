"""Parameter sets: the shipped presets and users' TOML files.

A parameter file looks like::

    model = "tyre"            # or "quarter-car"; implied by base if omitted
    base = "thesis-tyre"      # any key omitted below is taken from this set
    [parameters]
    kb = 200.0                # sidewall damping [Ns/m]
    alpha = -2.5              # toe [deg]

Keys are the thesis symbols of :theory:`conventions` (SI units, angles in degrees);
Magic Formula coefficients (``pDy1``, ...) and ``mf_variant`` ("thesis" or
"pacejka2002") may be set in the same table.  A file without ``base`` takes
omitted keys from ``thesis-tyre`` or ``thesis-quarter-car``.
"""
from __future__ import annotations

import difflib
import os
import tomllib
from importlib import resources
from pathlib import Path

from .inputs import read_input
from .magic_formula import MF_KEYS, MagicFormula
from .models import MODELS
from .parameters import MODEL_KEYS, OPTIONAL_FIELDS, ParameterError, check_key, stiffness_from_load_curve

__all__ = ["DEFAULT_BASE", "TRACK_KINDS", "list_presets", "preset_kind", "model_is_receptance",
           "model_from_values", "load_preset", "load_params"]

_TOP_KEYS = {"name", "model", "source", "description", "base", "magic_formula", "parameters", "derive",
             "vehicle", "tracks", "body"}
#: Keys of a [vehicle] table: K's coefficients (descending powers of lambda) or its matrices.
_VEHICLE_FORMS = (("num", "den"), ("A", "B", "C", "D"))
_DERIVE_KEYS = ("Fn0", "fn", "speed", "qFz1", "qFz2", "qV1", "qV2")
DEFAULT_BASE = {"tyre": "thesis-tyre", "quarter-car": "thesis-quarter-car",
                "two-rib-tyre": "two-rib-tyre", "railway-wheelset": "railway-wheelset"}
#: Several-track kinds (docs/theory/tracks.rst; stability.tracks).
TRACK_KINDS = ("multi-track", "two-rib-tyre", "railway-wheelset")


def list_presets() -> list[str]:
    """Names of the shipped parameter sets.

    Returns
    -------
    list of str
        Sorted preset names, e.g. ``"thesis-tyre"`` (for :func:`load_preset`).
    """
    files = resources.files("stability").joinpath("presets").iterdir()
    return sorted(p.name[:-5] for p in files if p.name.endswith(".toml"))


def preset_kind(name: str) -> str:
    """The kind of a shipped set, without building it.

    Parameters
    ----------
    name : str
        Preset name (see :func:`list_presets`).

    Returns
    -------
    str
        Its ``model`` (or its base set's): ``"tyre"``, ``"quarter-car"``, a several-track
        kind, or ``"magic-formula"`` for a Magic Formula set.

    Raises
    ------
    ParameterError
        Unknown preset.
    """
    doc = _read_preset(name)
    return doc.get("model") or preset_kind(doc["base"])


def _read_preset(name: str) -> dict:
    names = list_presets()
    if not isinstance(name, str):
        raise ParameterError(f"a preset name must be a string, got {name!r}")
    if name not in names:
        near = difflib.get_close_matches(name, names, n=1)
        hint = f"; did you mean '{near[0]}'?" if near else ""
        raise ParameterError(f"unknown preset '{name}'{hint} (available: {', '.join(names)})")
    text = resources.files("stability").joinpath("presets", name + ".toml").read_text()
    return tomllib.loads(text)


def _resolve(doc: dict, where: str, depth: int = 0, base_dir: Path | None = None) -> tuple[str, dict, dict]:
    """Return (model kind, flat parameter dict, metadata) for a parsed set.

    ``base_dir`` is where a receptance set's body files are looked for (the file's folder).
    """
    if model_is_receptance(doc):
        return _resolve_receptance(doc, where, base_dir)
    if depth > 8:
        raise ParameterError(f"{where}: 'base' chain is too deep (circular?)")
    unknown = set(doc) - _TOP_KEYS
    if unknown:
        key = sorted(unknown)[0]
        near = difflib.get_close_matches(key, sorted(_TOP_KEYS), n=1)
        hint = f"; did you mean '{near[0]}'?" if near else ""
        raise ParameterError(f"{where}: unknown top-level key '{key}'{hint} "
                             "(parameters go in the [parameters] table)")
    model = doc.get("model")
    base = doc.get("base")
    values: dict = {}
    if base is not None:
        if not isinstance(base, str):
            raise ParameterError(f"{where}: 'base' must be a preset name")
        base_kind, values, _ = _resolve(_read_preset(base), f"preset '{base}'", depth + 1)
        if model is not None and model != base_kind:
            raise ParameterError(f"{where}: model = '{model}' but base '{base}' is a {base_kind} set")
        model = base_kind
    if model not in ("tyre", "quarter-car", "vehicle", "magic-formula") + TRACK_KINDS:
        raise ParameterError(f"{where}: model must be 'tyre', 'quarter-car', 'vehicle', 'receptance', "
                             f"{', '.join(repr(k) for k in TRACK_KINDS)} (or give a base set), "
                             f"got {model!r}")
    vehicle = doc.get("vehicle")
    if (vehicle is None) != (model not in ("vehicle", "multi-track")):
        raise ParameterError(f"{where}: a [vehicle] table (num, den or A, B, C, D) goes with "
                             "model = 'vehicle' or 'multi-track', and only with them")
    if "body" in doc:
        raise ParameterError(f"{where}: [[body]] tables go with model = 'receptance', and only with it")
    tracks = doc.get("tracks")
    if (tracks is None) != (model != "multi-track"):
        raise ParameterError(f"{where}: a [tracks] table (radius, kappa or the wear-law keys, one "
                             "value per track) goes with model = 'multi-track', and only with it")
    if tracks is not None:
        if not isinstance(tracks, dict):
            raise ParameterError(f"{where}: [tracks] must be a table")
        from .tracks import check_key as track_key
        for key, value in tracks.items():
            try:
                track_key(key, model)
            except ParameterError as exc:
                raise ParameterError(f"{where}: [tracks] {exc}") from None
            values[key] = value
    if vehicle is not None:
        if not isinstance(vehicle, dict):
            raise ParameterError(f"{where}: [vehicle] must be a table")
        form = [f for f in _VEHICLE_FORMS if set(f) == set(vehicle)]
        if not form:
            raise ParameterError(f"{where}: [vehicle] needs exactly num and den, or A, B, C and D; "
                                 f"got {', '.join(sorted(vehicle)) or 'nothing'}")
        values["_vehicle"] = dict(vehicle)
    if base is None and model in DEFAULT_BASE and depth == 0:
        _, values, _ = _resolve(_read_preset(DEFAULT_BASE[model]), DEFAULT_BASE[model], depth + 1)
    mf_name = doc.get("magic_formula")
    if mf_name is not None and not isinstance(mf_name, str):
        raise ParameterError(f"{where}: 'magic_formula' must be a preset name, got {mf_name!r}")
    if mf_name is not None:
        mf_kind, mf_values, _ = _resolve(_read_preset(mf_name), f"preset '{mf_name}'", depth + 1)
        if mf_kind != "magic-formula":
            raise ParameterError(f"{where}: magic_formula = '{mf_name}' is not a Magic Formula set")
        values.update(mf_values)
    params = doc.get("parameters", {})
    if not isinstance(params, dict):
        raise ParameterError(f"{where}: [parameters] must be a table")
    for key, value in params.items():
        if model in TRACK_KINDS:
            from .tracks import check_key as track_key
            try:
                track_key(key, model)
            except ParameterError as exc:
                raise ParameterError(f"{where}: {exc}") from None
        elif model == "magic-formula":
            if key not in MF_KEYS:
                near = difflib.get_close_matches(key, MF_KEYS, n=1)
                hint = f"; did you mean '{near[0]}'?" if near else ""
                raise ParameterError(f"{where}: unknown Magic Formula coefficient '{key}'{hint}")
        else:
            try:
                check_key(key, model)
            except ParameterError as exc:
                raise ParameterError(f"{where}: {exc}") from None
        values[key] = value
    derive = doc.get("derive")
    if derive is not None and not isinstance(derive, dict):
        raise ParameterError(f"{where}: [derive] must be a table of {', '.join(_DERIVE_KEYS)}")
    if derive is not None:
        missing = [k for k in _DERIVE_KEYS if k not in derive]
        extra = [k for k in derive if k not in _DERIVE_KEYS]
        if missing or extra or model != "tyre":
            raise ParameterError(f"{where}: [derive] needs exactly {', '.join(_DERIVE_KEYS)} "
                                 "(tyre sets only)")
        try:
            cb, cr, _ = stiffness_from_load_curve(
                values["mb"], derive["fn"], derive["Fn0"], derive["speed"], values["r"],
                derive["qFz1"], derive["qFz2"], derive["qV1"], derive["qV2"])
        except ParameterError as exc:
            raise ParameterError(f"{where}: [derive] {exc}") from None
        values.update(cb=cb, cr=cr, Fl0=derive["Fn0"] - values["mb"] * values["g"])
    meta = {k: doc[k] for k in ("name", "source", "description") if k in doc}
    return model, values, meta


def model_is_receptance(doc: dict) -> bool:
    """True for a parsed set with ``model = "receptance"`` (:theory:`receptance`).

    Parameters
    ----------
    doc : dict
        The parsed TOML.

    Returns
    -------
    bool
    """
    return doc.get("model") == "receptance"


def _resolve_receptance(doc: dict, where: str, base_dir: Path | None) -> tuple[str, dict, dict]:
    """A receptance set: [tracks] (one value or one per track) and one [[body]] table per body.

    Body files are resolved against ``base_dir`` (the parameter file's folder) here, so the
    values hold absolute paths.
    """
    from .receptance import check_track_key
    allowed = {"name", "model", "source", "description", "tracks", "body"}
    extra = sorted(set(doc) - allowed)
    if extra:
        raise ParameterError(f"{where}: '{extra[0]}' is not a key of a receptance set (it has [tracks] and "
                             "[[body]] tables, and name, source, description)")
    tracks = doc.get("tracks")
    if not isinstance(tracks, dict):
        raise ParameterError(f"{where}: a receptance set needs a [tracks] table (radius, Fn0, "
                             "contact_stiffness and the wear-law keys)")
    values = {}
    for key, value in tracks.items():
        try:
            check_track_key(key)
        except ParameterError as exc:
            raise ParameterError(f"{where}: [tracks] {exc}") from None
        values[key] = value
    bodies = doc.get("body")
    if not isinstance(bodies, list) or not bodies:
        raise ParameterError(f"{where}: a receptance set needs at least one [[body]] table (name and "
                             "modes = \"FILE.csv\" or frf = \"FILE.csv\")")
    base = base_dir if base_dir is not None else Path.cwd()
    resolved = []
    for t in bodies:
        t = dict(t) if isinstance(t, dict) else t
        if isinstance(t, dict):
            for key in ("modes", "frf"):
                if isinstance(t.get(key), str) and not Path(t[key]).is_absolute():
                    t[key] = str(base / t[key])
        resolved.append(t)
    values["_bodies"] = resolved
    meta = {k: doc[k] for k in ("name", "source", "description") if k in doc}
    return "receptance", values, meta


def model_from_values(kind: str, values: dict, name: str = "custom"):
    """Build a model of ``kind`` from a flat parameter dict
    (:theory:`conventions, tyre-models, general-loop`).

    Parameters
    ----------
    kind : str
        ``"tyre"``, ``"quarter-car"`` or ``"vehicle"``.
    values : dict
        Parameters by thesis symbol, SI units, angles in deg (:theory:`conventions`); Magic
        Formula coefficients, ``mf_variant`` and ``Cwear`` [-] may be included.  A
        vehicle's K comes in ``values["_vehicle"]``: {"num", "den"} (descending powers
        of lambda [rad/s]) or {"A", "B", "C", "D"}; its Fn0 [N] is required, the other
        keys default to the thesis tyre's (nu, n, alpha, gamma, g, the Magic Formula
        of App. E).
    name : str
        Name of the parameter set, kept in the model.

    Returns
    -------
    TyreModel or QuarterCarModel or VehicleModel
        The frozen model.

    Raises
    ------
    ParameterError
        Unknown ``kind``, a key that is not a parameter of ``kind``, a missing
        parameter, or a value outside its range.
    """
    if kind == "receptance":
        from .receptance import model_from_values as receptance_model
        return receptance_model(values, name=name)
    if kind in TRACK_KINDS:
        from .tracks import model_from_values as track_model
        return track_model(kind, values, name=name)
    if kind == "vehicle":
        from .vehicle import VehicleModel
        values = dict(values)
        form = values.pop("_vehicle")
        for key in values:
            check_key(key, kind)
        mf_kw = {k: values.pop(k) for k in list(values) if k in MF_KEYS}
        if "mf_variant" in values:
            mf_kw["variant"] = values.pop("mf_variant")
        extra = dict(mf=MagicFormula(**mf_kw), name=name,
                     **{OPTIONAL_FIELDS.get(k, k): v for k, v in values.items()})
        if "num" in form:
            return VehicleModel.from_coefficients(form["num"], form["den"], **extra)
        return VehicleModel.from_state_space(form["A"], form["B"], form["C"], form["D"], **extra)
    if kind not in MODELS:
        raise ParameterError(f"model must be 'tyre', 'quarter-car' or 'vehicle', got {kind!r}")
    for key in values:
        check_key(key, kind)
    missing = [k for k in MODEL_KEYS[kind] if k not in values]
    if missing:
        raise ParameterError(f"parameter set '{name}' lacks {', '.join(missing)}")
    mf_kw = {k: values[k] for k in MF_KEYS if k in values}
    if "mf_variant" in values:
        mf_kw["variant"] = values["mf_variant"]
    mf = MagicFormula(**mf_kw)
    own = {k: values[k] for k in MODEL_KEYS[kind]}
    own.update({field: values[key] for key, field in OPTIONAL_FIELDS.items() if key in values})
    return MODELS[kind](**own, mf=mf, Cwear=values.get("Cwear"), name=name)


def load_preset(name: str):
    """Load a shipped parameter set by name (see :func:`list_presets`).

    Parameters
    ----------
    name : str
        Preset name, e.g. ``"thesis-tyre"``.

    Returns
    -------
    TyreModel or QuarterCarModel or VehicleModel or MagicFormula
        A model for model sets; a :class:`~stability.magic_formula.MagicFormula` for the
        Magic Formula set.

    Raises
    ------
    ParameterError
        Unknown preset or an invalid set.
    """
    kind, values, meta = _resolve(_read_preset(name), f"preset '{name}'")
    if kind == "magic-formula":
        return MagicFormula(**values)
    return model_from_values(kind, values, name=meta.get("name", name))


def load_params(path: str | os.PathLike) -> object:
    """Load a user's TOML parameter file; omitted keys come from its base set.

    Parameters
    ----------
    path : str or Path
        The TOML file (tables [parameters], optionally [magic_formula], [derive],
        [vehicle]; a ``base`` preset).

    Returns
    -------
    TyreModel or QuarterCarModel or VehicleModel
        The frozen model, named by the file's ``name`` or its stem.

    Raises
    ------
    ParameterError
        Unreadable file, invalid TOML, a Magic Formula set instead of a model, or an
        invalid parameter.
    """
    path = Path(path)
    try:
        text = read_input(path, "parameter file").decode("utf-8-sig")   # a byte-order mark is fine
    except UnicodeDecodeError as exc:
        raise ParameterError(f"parameter file '{path}' is not UTF-8 text (byte {exc.start})") from None
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError(f"parameter file '{path}' is not valid TOML: {exc}") from None
    where = f"parameter file '{path}'"
    kind, values, meta = _resolve(doc, where, base_dir=path.resolve().parent)
    if kind == "magic-formula":
        raise ParameterError(f"parameter file '{path}' is a Magic Formula set, not a model")
    if kind == "receptance":
        from .receptance import model_from_values as receptance_model
        return receptance_model(values, name=meta.get("name", path.stem), where=where)
    try:                     # a value's error names the file it is in
        return model_from_values(kind, values, name=meta.get("name", path.stem))
    except ParameterError as exc:
        raise ParameterError(f"parameter file '{path}': {exc}", name=exc.name) from None
