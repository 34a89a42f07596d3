"""The certificate layer under both root solvers (one copy of each idea).

Modules, one idea each:

* :mod:`.rounding`: unit roundoff, the safety factor, the rounding-bound model and the
  named tolerances of every test below;
* :mod:`.evaluator`: the protocol of a characteristic function (values with rounding
  bounds, batched over rows; mpmath values) and the double/mpmath :class:`Resolver`;
* :mod:`.determinant`: the protocol for det(sum_i A_i(s) e^(-tau_i s)) (scalar by
  Horner's rule, n x n by batched LU), with its mpmath function;
* :mod:`.matrices`: det, f'/f and the rounding bound of matrices evaluated entry by entry
  with their entries' bounds (for structured functions, e.g. :mod:`stability.unequal_eval`);
* :mod:`.rouche`: Rouche's disc test with Taylor majorants;
* :mod:`.mpproof`: mpmath Newton polish and the interval Krawczyk proof;
* :mod:`.argument`: the argument-principle counter (a batch of contours, each on its
  row), rounding-bound acceptance and mpmath fallback.

The wear-loop solver (:mod:`stability.roots`) implements the protocol with its
structured evaluation (:mod:`stability.certify`); the general solver
(:mod:`stability.delay`) uses :mod:`.determinant`.
"""
from .argument import ContourCount, count_contours
from .evaluator import CharacteristicFunction, Resolver, Values
from .mpproof import krawczyk, newton, polish
from .rouche import derivative_majorants, rouche_disc, taylor_coefficients

__all__ = ["CharacteristicFunction", "ContourCount", "Resolver", "Values", "count_contours",
           "derivative_majorants", "krawczyk", "newton", "polish", "rouche_disc",
           "taylor_coefficients"]
