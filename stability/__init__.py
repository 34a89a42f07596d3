"""Stability analysis of polygonal tyre wear (Veen 2007; Sueoka et al. 1997).

Main entry points::

    from stability import load_preset, find_roots, stability_map, encirclement_locus

The names below are imported on first use (PEP 562), so that the commands can
install their signal handling before numpy, scipy and matplotlib load.
"""
from importlib import import_module

__version__ = "0.1.0"

_EXPORTS = {
    "MagicFormula": "magic_formula",
    "QuarterCarModel": "models", "TyreModel": "models", "spots_eq28": "models",
    "CertificationError": "errors", "ConvergenceError": "errors", "NumericalError": "errors",
    "ParameterError": "errors", "PolywearError": "errors", "WorkBudgetError": "errors",
    "stiffness_from_load_curve": "parameters",
    "list_presets": "presets", "load_params": "presets", "load_preset": "presets",
    "model_from_values": "presets",
    "CwearWarning": "wear", "wear_coefficient": "wear",
    "WearLoopBatch": "characteristic", "characteristic_matrix": "characteristic",
    "det_A": "characteristic", "wear_multiplier": "characteristic",
    "RootSet": "rootset", "chain_root": "roots", "find_roots": "roots",
    "StabilityMap": "sweep", "stability_map": "sweep", "VehicleModel": "vehicle",
    "Locus": "locus", "encirclement_locus": "locus",
    "parameter_table": "parameter_list",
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
