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
from .characteristic import characteristic_matrix, det_A, wear_multiplier
from .roots import RootSet, chain_root, find_roots
from .sweep import StabilityMap, stability_map
from .locus import Locus, encirclement_locus

__version__ = "0.1.0"
