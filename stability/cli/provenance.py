"""Where each group of parameters of a command came from: preset, file, .tir, --set.

:func:`model_sources` is filled in by :func:`stability.cli.common.model_from_arguments`
(the base set, the .tir file's :class:`~stability.tir.TirResult`, the --set names);
:func:`provenance_lines` turns it into the command's first output lines and the report's
title page, :func:`provenance_json` into the JSON's ``provenance``, and
:func:`source_warnings` gives the one-line warnings of a .tir file (a static load far
from the file's FNOMIN, no BELT_MASS).
"""
from __future__ import annotations

from dataclasses import dataclass, field

__all__ = ["Sources", "provenance_lines", "provenance_json", "source_warnings",
           "FNOMIN_TOLERANCE"]

#: Relative difference between the static load and the file's FNOMIN above which the
#: Magic Formula is used far from the load it was fitted about [-].
FNOMIN_TOLERANCE = 0.10


@dataclass
class Sources:
    """The origin of a command's parameter set.

    Attributes
    ----------
    base : str
        The base set's name.
    base_kind : str
        "preset", "default preset" or "file".
    base_path : str or None
        The parameter file (TOML) for ``"file"``.
    tir : object or None
        The :class:`~stability.tir.TirResult` of ``--tir``.
    set_names : list of str
        Names given with ``--set``, in order.
    """

    base: str
    base_kind: str
    base_path: str | None = None
    tir: object = None
    set_names: list = field(default_factory=list)


def _tir_groups(src: Sources) -> dict:
    res = src.tir
    taken = sorted(k for k in res.from_file if k not in ("cb", "cr"))
    mf = [k for k in taken if k not in ("mb", "r", "pi")]
    own = [k for k in taken if k in ("mb", "r", "pi")]
    if "cb" in res.from_file:
        derived = f"cb, cr from the file's load curve with --tir-fn {res.fn:g} Hz (eqs. 4.4-4.5)"
    else:
        derived = ("cb, cr not derived (no --tir-fn: the belt frequency the split needs is not in "
                   "the file); they stay the base set's")
    inherited = [k for k in res.from_base if k not in src.set_names]
    return {"file": res.path, "fittyp": res.fittyp, "version": res.version,
            "taken": own + ([f"Magic Formula ({len(mf)} coefficients)"] if mf else []),
            "derived": derived, "inherited": inherited}


def provenance_lines(src: Sources) -> list:
    """The provenance as text lines: the first says where each group came from.

    Parameters
    ----------
    src : Sources

    Returns
    -------
    list of str
        One line, plus with a .tir file what was taken, derived and inherited.
    """
    if src.base_kind == "file":
        base = f"file {src.base_path} (base '{src.base}')"
    else:
        base = f"{src.base_kind} '{src.base}'"
    parts = [f"parameters: {base}"]
    if src.tir is not None:
        parts.append(f"tyre data from {src.tir.path}")
    if src.set_names:
        parts.append("--set " + ", ".join(src.set_names))
    lines = ["; ".join(parts)]
    if src.tir is not None:
        g = _tir_groups(src)
        lines += [f"  from {g['file']} (FITTYP {g['fittyp']}, {g['version']}): "
                  + ", ".join(g["taken"]),
                  f"  derived: {g['derived']}",
                  "  inherited from the base set: " + (", ".join(g["inherited"]) or "nothing")]
    return lines


def provenance_json(src: Sources | None) -> dict | None:
    """The provenance as JSON-ready data (None when unknown).

    Parameters
    ----------
    src : Sources or None

    Returns
    -------
    dict or None
        ``base``, ``base_kind``, ``base_path``, ``set`` and, with a .tir file, ``tir``
        (file, taken, derived, inherited, and each parameter's file key and line).
    """
    if src is None:
        return None
    out = {"base": src.base, "base_kind": src.base_kind, "base_path": src.base_path,
           "set": list(src.set_names), "summary": provenance_lines(src)[0]}
    if src.tir is not None:
        out["tir"] = dict(_tir_groups(src), from_file=dict(src.tir.from_file))
    return out


def source_warnings(src: Sources | None, model) -> list:
    """One-line warnings of a .tir file: static load far from FNOMIN, no BELT_MASS.

    Parameters
    ----------
    src : Sources or None
    model : TyreModel, QuarterCarModel or VehicleModel
        The final model (after --set).

    Returns
    -------
    list of str
    """
    if src is None or src.tir is None:
        return []
    out = []
    res = src.tir
    fnomin = float(res.mf.Fzn)
    fn0 = float(model.Fn0)
    if fnomin > 0 and abs(fn0 - fnomin) > FNOMIN_TOLERANCE * fnomin:
        origin = model.Fn0_origin
        out.append(f"the static load Fn0 = {fn0:.1f} N ({origin}, base set '{src.base}') differs "
                   f"by {100 * (fn0 - fnomin) / fnomin:+.0f} % from the file's FNOMIN = "
                   f"{fnomin:.1f} N; set the load (--set Fl0=...) if the tyre runs at FNOMIN")
    if "mb" not in res.from_file and "mb" not in src.set_names:
        out.append(f"{res.path} has no BELT_MASS: mb = {float(model.mb):g} kg is the base set's "
                   f"'{src.base}'; set it with --set mb=...")
    return out


def text_wanted(args) -> bool:
    """Whether a command prints its text output: not with ``--quiet`` nor ``--json -``.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed arguments (missing flags count as unset).

    Returns
    -------
    bool
    """
    return not getattr(args, "quiet", False) and getattr(args, "json", None) != "-"


def with_provenance(data: dict, args) -> dict:
    """``data`` with the ``provenance`` of the parsed arguments added (a new dict).

    Parameters
    ----------
    data : dict
        A result's JSON.
    args : argparse.Namespace
        Parsed arguments after :func:`~stability.cli.common.model_from_arguments`.

    Returns
    -------
    dict
    """
    return dict(data, provenance=provenance_json(getattr(args, "sources", None)))


def check_csv(path) -> None:
    """Check a ``--csv`` target before any work (see :func:`stability.output.check_output_path`).

    Parameters
    ----------
    path : str or None
        The target; None means no CSV.
    """
    if path is not None:
        from ..output import check_output_path
        check_output_path(path, (".csv",), "--csv")
