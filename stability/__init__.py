"""Stability analysis of polygonal tyre wear (Veen 2007; Sueoka et al. 1997).

Main entry points (``import stability``; the distribution is called polywear)::

    from stability import load_preset, find_roots, stability_map, encirclement_locus

The names below are imported on first use (PEP 562), so that the commands can
install their signal handling before numpy, scipy and matplotlib load.
"""
import sys as _sys

#: The console scripts (pyproject.toml [project.scripts]).  When this process is one of
#: them, the commands' signal rules start here, the first of the package's code any of
#: them runs (:mod:`stability.signals`, only the standard library): a Ctrl-C while the
#: command's modules load is then one line and exit 130, not a KeyboardInterrupt traceback.
COMMANDS = ("stability-map", "stability-locus", "stability-chart", "stability-report", "wear-sim",
            "wear-study", "delay-roots")
_command = (_sys.argv[0].replace("\\", "/").rsplit("/", 1)[-1] if _sys.argv and _sys.argv[0] else "")
if _command in COMMANDS:
    try:
        from .signals import install_early_handlers as _install
        _install()
    except KeyboardInterrupt:                # before its handlers were in place
        _sys.stderr.write(f"{_command}: interrupted; no file was changed\n")
        raise SystemExit(130) from None

from importlib import import_module  # noqa: E402

__version__ = "0.1.0"

_EXPORTS = {
    # the models (every one the same protocol: m, K, kappa per track, radii, patches)
    "MagicFormula": "magic_formula",
    "QuarterCarModel": "models", "TyreModel": "models", "spots_eq28": "models",
    "VehicleModel": "vehicle",
    "MultiTrackModel": "tracks", "TwoRibTyreModel": "tracks", "WheelsetModel": "tracks",
    "two_rib_tyre": "tracks", "railway_wheelset": "tracks",
    "ReceptanceModel": "receptance", "ReceptanceVehicle": "receptance", "receptance_model": "receptance",
    "modes_body": "receptance", "frf_body": "receptance",
    "read_modal_table": "frf", "read_frf": "frf", "fit_receptance": "fit", "BeamRail": "rail",
    "stiffness_from_load_curve": "parameters", "parameter_table": "parameter_list",
    "list_presets": "presets", "load_params": "presets", "load_preset": "presets",
    "model_from_values": "presets", "load_tir": "tir", "write_tir": "tir",
    "CwearWarning": "wear", "wear_coefficient": "wear",
    # errors and outcomes
    "CertificationError": "errors", "ConvergenceError": "errors", "NumericalError": "errors",
    "ParameterError": "errors", "PolywearError": "errors", "WorkBudgetError": "errors",
    "Status": "status", "Reason": "status", "Failure": "status",
    # the solvers
    "WearLoopBatch": "characteristic", "characteristic_matrix": "characteristic",
    "det_A": "characteristic", "wear_multiplier": "characteristic",
    "RootSet": "rootset", "chain_root": "roots", "find_roots": "roots",
    "DelayProblem": "delay", "DelayRoots": "delay", "delay_roots": "delay",
    # the uses
    "Band": "bands", "StabilityMap": "sweep", "stability_map": "sweep",
    "StabilityChart": "chart", "stability_chart": "chart", "BoundaryCurve": "chart",
    "Locus": "locus", "encirclement_locus": "locus",
    "DesignSweep": "population", "design_sweep": "population",
    "root_sensitivity": "sensitivity", "root_sensitivities": "sensitivity",
    "band_sensitivities": "sensitivity", "BandSensitivity": "sensitivity",
}
__all__ = sorted(_EXPORTS)


def __getattr__(name):
    if name in _EXPORTS:
        value = getattr(import_module(f".{_EXPORTS[name]}", __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'stability' has no attribute {name!r}")


def __dir__():
    return sorted(list(globals()) + __all__)
