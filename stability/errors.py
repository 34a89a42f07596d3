"""The package's exceptions: bad input versus numerical trouble.

* :class:`PolywearError` is the base of everything the package raises on purpose.
* :class:`ParameterError` (also a :class:`ValueError`) is **bad input**: a parameter,
  argument or file outside its allowed range.  The commands print one line and exit 2;
  nothing is written.
* :class:`NumericalError` is **numerical trouble** on valid input: a Newton iteration
  that did not converge (:class:`ConvergenceError`) or a root whose sign could not be
  proven (:class:`CertificationError`).  It is *not* a ValueError: the commands mark
  the result failed, write what they have, say what failed, and exit 3.
* :class:`WorkBudgetError` (a :class:`ParameterError`) refuses, before any work
  starts, a request estimated above the budget of :mod:`stability.budget`; every
  compute function raises it itself, and ``force=True`` (the commands' ``--force``)
  goes on anyway.

A ParameterError carries the name of the argument at fault (``.name``, e.g. ``"kmax"``
or a model parameter ``"kb"``; None where no single one is); the commands map it to
their flag (``--kmax``, ``--set kb``).
"""
from __future__ import annotations

__all__ = ["PolywearError", "ParameterError", "WorkBudgetError", "NumericalError",
           "ConvergenceError", "CertificationError"]


class PolywearError(Exception):
    """Base class of the exceptions raised by this package."""


class ParameterError(PolywearError, ValueError):
    """Bad input: a parameter or argument is unknown, of the wrong type, or out of range.

    Parameters
    ----------
    message : str
        One line naming the parameter, the value and the allowed range.
    name : str, optional
        The parameter's name as the library spells it (``"kmax"``, ``"vmin"``, a model
        parameter such as ``"kb"``); the commands map it to their flag (``--kmax``,
        ``--set kb=``).  None where no single parameter is at fault.

    Attributes
    ----------
    name : str or None
        As given.
    """

    def __init__(self, message: str = "", name: str | None = None):
        super().__init__(message)
        self.name = name


class WorkBudgetError(ParameterError):
    """The requested work (speeds x roots, contour points, samples) exceeds the budget.

    Raised by every compute function before any work starts (see :mod:`stability.budget`);
    ``force=True`` goes on.

    Parameters
    ----------
    message : str
        One line naming the settings and the estimate.
    names : tuple of str
        The arguments that set the size; ``name`` is the first.
    seconds : float
        The estimated run time [s].
    memory_bytes : float
        The estimated memory [bytes].

    Attributes
    ----------
    names : tuple of str
        As given.
    seconds, memory_bytes : float
        As given.
    """

    def __init__(self, message: str = "", names: tuple = (), seconds: float = 0.0,
                 memory_bytes: float = 0.0):
        super().__init__(message, name=names[0] if names else None)
        self.names = tuple(names)
        self.seconds = float(seconds)
        self.memory_bytes = float(memory_bytes)


class NumericalError(PolywearError, ArithmeticError):
    """Numerical trouble on valid input (not bad input): the result is marked failed."""


class ConvergenceError(NumericalError):
    """An iteration (Newton, mpmath.findroot, continuation) did not converge."""


class CertificationError(NumericalError):
    """A root could not be certified, or a root count does not match the roots found."""
