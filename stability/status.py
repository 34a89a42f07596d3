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

Why a row failed is a structured record, :class:`Failure`: a :class:`Reason` (which maps to
its status) and the message a person reads.  Code decides on the reason, never on the
message's text.
"""
from __future__ import annotations

import enum
from collections.abc import Iterable
from dataclasses import dataclass

from .errors import CertificationError, ConvergenceError, NumericalError

__all__ = ["Status", "worst", "Reason", "Failure", "row_status"]


class Status(enum.Enum):
    """Outcome of a root computation, with its message and the error
    :meth:`~stability.status.Status.raise_for` raises.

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
        """The exception class :meth:`~stability.status.Status.raise_for` raises (None for OK)."""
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


class Reason(enum.Enum):
    """Why a row of a root computation (or a speed of a map) failed, with its :class:`Status`.

    Attributes
    ----------
    status : Status
        The status a failure of this reason gives its row.
    """

    NEWTON = ("a root's Newton iteration did not converge", Status.NOT_CONVERGED)
    DUPLICATE = ("two starts converged to one root (a root may be missing)", Status.NOT_CONVERGED)
    POLISH = ("the mpmath polish of a root did not converge", Status.NOT_CONVERGED)
    UNCERTIFIED = ("a root's disc (the sign of its real part) could not be proven", Status.UNCERTIFIED)
    COUNT_UNPROVEN = ("the root count of a region could not be proven", Status.COUNT_FAILED)
    COUNT_MISMATCH = ("the proven count and the roots found disagree", Status.INCOMPLETE)
    POLE_ON_AXIS = ("a pole of K lies on the counting contour", Status.COUNT_FAILED)
    NO_BOUND = ("no bound on Re s of the roots could be proven", Status.COUNT_FAILED)
    FALLBACK = ("the general solver could not prove the row either", Status.FAILED)
    BAND_LOST = ("the band search lost a root between band edges", Status.NOT_CONVERGED)
    BAND_MISMATCH = ("the bands and the proven root counts disagree", Status.INCOMPLETE)

    def __init__(self, text: str, status: Status):
        self.text = text
        self.status = status

    def __str__(self) -> str:
        return self.name.lower()


@dataclass(frozen=True)
class Failure:
    """One reason a row failed: what happened, in a structured form and in words.

    Attributes
    ----------
    reason : Reason
        The kind of failure (code decides on this, never on ``message``).
    message : str
        What failed and where, for a person.
    k : int or None
        The spot number (strip) concerned, where there is one.
    """

    reason: Reason
    message: str
    k: int | None = None

    @property
    def status(self) -> Status:
        """The :class:`Status` this failure gives its row."""
        return self.reason.status

    def as_dict(self) -> dict:
        """The failure as JSON-ready values (``reason``, ``status``, ``message``, ``k``)."""
        return {"reason": str(self.reason), "status": str(self.status), "message": self.message,
                "k": self.k}

    def __str__(self) -> str:
        return self.message


def row_status(failures: Iterable[Failure]) -> Status:
    """The status of one row from its failures: the worst of theirs (OK for none).

    Parameters
    ----------
    failures : iterable of Failure
        The row's failures.

    Returns
    -------
    Status
    """
    return worst(f.status for f in failures)
