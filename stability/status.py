"""One vocabulary for the outcome of a root computation: :class:`Status`.

Both root solvers report the same things under the same names (issue 18): per root
``certified`` and ``radius`` (the proven disc), per row or result ``complete`` (the
count equals the roots found), ``failed`` and a ``status`` from this enumeration, and
``check()`` raising the package's error for that status:

======================  ===============================================  ======================
status                  meaning                                          ``check()`` raises
======================  ===============================================  ======================
``OK``                  complete, every root converged and certified     (nothing)
``NOT_CONVERGED``       an iteration (Newton) did not converge           ConvergenceError
``UNCERTIFIED``         a root's disc (or sign) could not be proven      CertificationError
``INCOMPLETE``          the proven count differs from the roots found    CertificationError
``COUNT_FAILED``        the count itself could not be proven             CertificationError
``FAILED``              another check failed (the messages say which)    NumericalError
======================  ===============================================  ======================

The statuses are ordered by severity; :func:`worst` picks the one a batch reports.
"""
from __future__ import annotations

import enum
from collections.abc import Iterable

from .errors import CertificationError, ConvergenceError, NumericalError

__all__ = ["Status", "worst"]


class Status(enum.Enum):
    """Outcome of a root computation, with its message and the error :meth:`raise_for` raises.

    Attributes
    ----------
    message : str
        The status in words.
    severity : int
        0 for OK, larger is worse (for :func:`worst`).
    """

    OK = ("complete: every root converged and is certified", 0, None)
    UNCERTIFIED = ("a root's disc (or the sign of its real part) could not be proven", 1,
                   CertificationError)
    INCOMPLETE = ("the proven count and the roots found disagree", 2, CertificationError)
    COUNT_FAILED = ("the root count could not be proven", 3, CertificationError)
    NOT_CONVERGED = ("an iteration did not converge", 4, ConvergenceError)
    FAILED = ("a check failed", 5, NumericalError)

    def __init__(self, message: str, severity: int, error: type | None):
        self.message = message
        self.severity = severity
        self._error = error

    @property
    def ok(self) -> bool:
        """True for :attr:`OK`."""
        return self is Status.OK

    @property
    def error(self) -> type | None:
        """The exception class :meth:`raise_for` raises (None for OK)."""
        return self._error

    def raise_for(self, detail: str = "") -> None:
        """Raise this status' error (nothing for OK).

        Parameters
        ----------
        detail : str
            What failed and where, appended to the status' message.

        Raises
        ------
        ConvergenceError, CertificationError, NumericalError
            As the table of :mod:`stability.status` says.
        """
        if self._error is not None:
            raise self._error(self.message + (f": {detail}" if detail else ""))

    def __str__(self) -> str:
        return self.name.lower()


def worst(statuses: Iterable[Status]) -> Status:
    """The most severe of some statuses (OK for none).

    Parameters
    ----------
    statuses : iterable of Status
        E.g. the per-row statuses of a batch.

    Returns
    -------
    Status
    """
    out = Status.OK
    for s in statuses:
        if s.severity > out.severity:
            out = s
    return out
