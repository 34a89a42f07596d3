"""f(s) = det(sum_i A_i(s) e^(-tau_i s)) and f'(s)/f(s) with a rounding bound: the layer's.

The evaluation lives in the certificate layer (:mod:`stability.certificate.determinant`,
the rounding model in :mod:`stability.certificate.rounding`); the names are kept here for
the general solver's callers.
"""
from __future__ import annotations

from ..certificate.determinant import (Evaluator, MpFunction, Values, matrix_values, evaluate,
                                       evaluate_mp, residual)
from ..certificate.rounding import EPS, MP_DPS, RESOLVE, SAFETY

__all__ = ["EPS", "Evaluator", "MP_DPS", "MpFunction", "RESOLVE", "SAFETY", "Values", "evaluate",
           "evaluate_mp", "residual", "matrix_values"]
