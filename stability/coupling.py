"""Receptance coupling at the contacts: bodies' receptances -> K (:theory:`receptance`).

At m contacts, with C = diag(kH_i) the linearised contact (Hertz) springs [N/m] and R_b the
receptance of body b [m/N] (displacement at contact i, along the contact force acting on
that body, per unit force at contact j: the wheel is pushed up, the rail down, so every
static receptance is positive),

    K(lambda) = (C^-1 + sum_b R_b(lambda))^-1.

Each body's receptance is a real state space x' = A x + B f, y = C x + D f; the sum is
block-diagonal and the inverse exact: with G = C^-1 + D,
K = G^-1 - G^-1 C_R (lambda I - (A - B G^-1 C_R))^-1 B G^-1.
A :class:`Body` is one body's receptance (an FE modal table, a rational fit of data, the
continuous rail), repeated block-diagonally for each axle when it holds one axle's p < m
contacts.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from .errors import ParameterError
from .frf import block_diagonal

__all__ = ["Body", "sum_state_space", "couple", "block_state_space"]


def block_state_space(ss: tuple, copies: int) -> tuple:
    """A state space repeated block-diagonally ``copies`` times (one per axle).

    Parameters
    ----------
    ss : tuple of np.ndarray
        A, B, C, D of one copy (p inputs and outputs).
    copies : int
        Number of copies.

    Returns
    -------
    A, B, C, D : np.ndarray
    """
    if copies == 1:
        return tuple(np.asarray(x, dtype=float) for x in ss)
    A, B, C, D = (np.asarray(x, dtype=float) for x in ss)
    eye = np.eye(copies)
    return np.kron(eye, A), np.kron(eye, B), np.kron(eye, C), np.kron(eye, D)


def sum_state_space(parts: list) -> tuple:
    """The state space of the sum of several m x m systems (parallel connection).

    Parameters
    ----------
    parts : list of tuple
        Each (A, B, C, D) with m inputs and m outputs.

    Returns
    -------
    A, B, C, D : np.ndarray
    """
    m = parts[0][3].shape[0]
    ns = [p[0].shape[0] for p in parts]
    A = np.zeros((sum(ns), sum(ns)))
    B = np.zeros((sum(ns), m))
    C = np.zeros((m, sum(ns)))
    D = np.zeros((m, m))
    k = 0
    for (a, b, c, d), n in zip(parts, ns):
        A[k:k + n, k:k + n] = a
        B[k:k + n] = b
        C[:, k:k + n] = c
        D += d
        k += n
    return A, B, C, D


def couple(receptance_ss: tuple, kH: ArrayLike) -> tuple:
    """K = (diag(1/kH) + R)^-1 as a state space, from R's (:theory:`receptance`).

    Parameters
    ----------
    receptance_ss : tuple of np.ndarray
        A, B, C, D of the summed receptance R (force [N] in, displacement [m] out).
    kH : array_like
        Contact stiffness per contact [N/m] (m,).

    Returns
    -------
    A, B, C, D : np.ndarray
        K: height w [m] in, contact force f [N] out; D = K(inf) = (C^-1 + R(inf))^-1.
    """
    A, B, C, D = receptance_ss
    G = np.diag(1.0 / np.asarray(kH, dtype=float)) + D
    Gi = np.linalg.inv(G)
    return A - B @ Gi @ C, B @ Gi, -Gi @ C, Gi


@dataclass(frozen=True, eq=False)
class Body:
    """One body's receptance at the contacts (:theory:`receptance`).

    Attributes
    ----------
    name : str
        The body's name ("wheelset", "track", ...).
    source : object
        An FE modal table (:class:`stability.frf.ModalTable`), a rational fit of data
        (:class:`stability.fit.RationalFit`) or the continuous rail's fit: anything with
        ``receptance(lam)``, ``state_space()`` and ``p``.
    copies : int
        How often its p x p block repeats along the diagonal (one per axle).
    uncertainty : float
        Stated relative error of a source without its own (a modal table) [-].
    kind : str
        "modes", "frf" or "beam" (for the report).
    """

    name: str
    source: object
    copies: int = 1
    uncertainty: float = 0.0
    kind: str = "modes"

    def __post_init__(self):
        if not isinstance(self.copies, (int, np.integer)) or self.copies < 1:
            raise ParameterError(f"body '{self.name}': copies = {self.copies!r} must be a positive integer")
        u = self.uncertainty
        if isinstance(u, (bool, str)) or not (isinstance(u, (int, float)) and 0 <= u < 1):
            raise ParameterError(f"body '{self.name}': uncertainty = {u!r} must be a relative error >= 0 "
                                 "and < 1", name="uncertainty")

    @property
    def m(self) -> int:
        """Number of contacts this body covers [-]."""
        return int(self.source.p) * int(self.copies)

    def receptance(self, lam: ArrayLike) -> np.ndarray:
        """R_b(lambda) [m/N], shape ``lam.shape + (m, m)``.

        Parameters
        ----------
        lam : array_like, complex
            Physical Laplace values [rad/s].

        Returns
        -------
        np.ndarray, complex
        """
        R = self.source.receptance(lam)
        return block_diagonal(R, self.copies) if self.copies > 1 else R

    def state_space(self) -> tuple:
        """R_b as a real state space (m inputs, m outputs).

        Returns
        -------
        A, B, C, D : np.ndarray
        """
        return block_state_space(self.source.state_space(), self.copies)

    def error_bound(self, omega: ArrayLike) -> np.ndarray:
        """Bound on ||R_true - R_b||_2 [m/N] at W [rad/s] (a block's norm is that of its blocks).

        A fit's own bound (residual plus stated uncertainty, :meth:`stability.fit.RationalFit.error_bound`),
        else the stated uncertainty times ||R_b(jW)||_2.

        Parameters
        ----------
        omega : array_like
            Angular frequencies [rad/s].

        Returns
        -------
        np.ndarray
        """
        omega = np.asarray(omega, dtype=float)
        own = getattr(self.source, "error_bound", None)
        if own is not None:
            return own(omega)
        if self.uncertainty == 0:
            return np.zeros(omega.shape)
        return self.uncertainty * np.linalg.norm(self.source.receptance(1j * omega), ord=2, axis=(-2, -1))

    @property
    def report(self):
        """The fit's :class:`~stability.fit.FitReport`, or None (exact modal data)."""
        return getattr(self.source, "report", None)

    @property
    def frequency_range(self) -> tuple | None:
        """The data's frequency range (f_min, f_max) [Hz], or None (valid at every frequency)."""
        rep = self.report
        return None if rep is None else (rep.f_min, rep.f_max)

    def describe(self) -> dict:
        """The body as JSON: name, kind, contacts, copies, source file, fit report.

        Returns
        -------
        dict
        """
        out = {"name": self.name, "kind": self.kind, "contacts": self.m, "copies": self.copies,
               "source": getattr(self.source, "source", "") or (self.report.source if self.report else "")}
        if self.report is not None:
            out["fit"] = self.report.as_dict()
        if self.uncertainty:
            out["uncertainty"] = self.uncertainty
        return out
