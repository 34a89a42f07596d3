"""Stability analysis of polygonal tyre wear (Veen 2007; Sueoka et al. 1997)."""
from .magic_formula import MagicFormula
from .models import QuarterCarModel, TyreModel, spots_eq28
from .parameters import ParameterError, stiffness_from_load_curve
from .presets import list_presets, load_params, load_preset, model_from_values
from .wear import CwearWarning, wear_coefficient

__version__ = "0.1.0"
