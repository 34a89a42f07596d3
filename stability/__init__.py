"""Stability analysis of polygonal tyre wear (Veen 2007; Sueoka et al. 1997).

Main entry points::

    from stability import load_preset, find_roots, stability_map, encirclement_locus
"""
from .magic_formula import MagicFormula
from .models import QuarterCarModel, TyreModel, spots_eq28
from .errors import (CertificationError, ConvergenceError, NumericalError, ParameterError,
                     PolywearError, WorkBudgetError)
from .parameters import stiffness_from_load_curve
from .presets import list_presets, load_params, load_preset, model_from_values
from .wear import CwearWarning, wear_coefficient
from .characteristic import DelaySystem, characteristic_matrix, det_A, wear_multiplier
from .rootset import RootSet
from .roots import chain_root, find_roots
from .sweep import StabilityMap, stability_map
from .locus import Locus, encirclement_locus

__version__ = "0.1.0"

__all__ = [
    "MagicFormula", "QuarterCarModel", "TyreModel", "spots_eq28",
    "PolywearError", "ParameterError", "WorkBudgetError", "NumericalError", "ConvergenceError",
    "CertificationError", "stiffness_from_load_curve", "list_presets", "load_params", "load_preset",
    "model_from_values", "CwearWarning", "wear_coefficient", "characteristic_matrix", "det_A",
    "wear_multiplier", "DelaySystem", "RootSet", "chain_root", "find_roots", "StabilityMap",
    "stability_map", "Locus", "encirclement_locus", "__version__",
]
