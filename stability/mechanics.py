"""Point-contact mechanics: the one definition of a mechanical model's K and state space.

A vehicle of n degrees of freedom q [m] on m contacts (springs kc [N/m] between the
contact points G q and the road heights w [m], :theory:`tyre-models, general-loop, tracks`)::

    M q'' + Cd q' + Ks q = G^T f,    f = kc*(w - G q)

(M masses [kg], Cd dampings [Ns/m], Ks the stiffnesses of the free vehicle [N/m],
without the contact springs).  With one contact on the first degree of freedom (the
belt, G = e_1) this is the tyre (eq. 3.14) and the quarter car (eqs. 3.47-3.49); in
physical frequency lambda [rad/s] the mechanical block of the characteristic matrix is

    M(lambda) = M*lambda^2 + Cd*lambda + Ks + kc*e_1 e_1^T,

its determinant D = det M(lambda) holds the mechanical poles, the cofactor adj11 the
belt's response H = kc*adj11/D (:theory:`wear-loop`), and the dynamic contact stiffness
is (:theory:`general-loop`)

    K(lambda) = kc*(1 - H) = kc*(D - kc*adj11)/D.

:class:`Mechanics` holds the matrices (array-valued parameters give a batch) and derives
from them the polynomials D and adj11, K's numerator and denominator, the matrix
M(lambda) at given points and the first-order state space with output f (and the
displacements).  :func:`contact_state_space` is the state space of any number of contacts
(the several-track models use it too).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from .certificate.rounding import rounding_bound
from .errors import ConvergenceError, ParameterError
from .polynomials import pad, polymul, polyval

__all__ = ["Mechanics", "contact_state_space", "modal_form", "STRUCTURAL_ZERO_RTOL",
           "MODES_CONDITION_MAX"]

#: |K(0)| within the layer's rounding bound of its terms is the structural zero K(0) = 0
#: (a vehicle floating on the road: its free stiffness matrix is singular); K(0) = kc*(D(0) -
#: kc*adj(0)) is a difference of two products: two roundings, 64 eps relative.
STRUCTURAL_ZERO_GROWTH = 2.0
STRUCTURAL_ZERO_RTOL = float(rounding_bound(1.0, STRUCTURAL_ZERO_GROWTH))


def contact_state_space(M: np.ndarray, Cd: np.ndarray, Ks: np.ndarray, G: np.ndarray,
                        kc: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """A, B, C, D of M x'' + Cd x' + Ks x = G^T f, f = kc*(w - G x) (contacts on springs kc).

    The first-order form in X = [x, x'] with input w (m,) [m] and output f (m,) [N]:
    M x'' + Cd x' + (Ks + G^T kc G) x = G^T kc w.

    Parameters
    ----------
    M, Cd, Ks : np.ndarray, shape (n, n)
        Mass [kg], damping [Ns/m] and free stiffness [N/m] matrices.
    G : np.ndarray, shape (m, n)
        Contact map [-]: contact i sits at G[i] @ x.
    kc : array_like, shape () or (m,)
        Contact stiffnesses [N/m].

    Returns
    -------
    A : np.ndarray, shape (2n, 2n)
        State matrix [1/s, 1/s^2 entries].
    B : np.ndarray, shape (2n, m)
        Input matrix [1/s^2].
    C : np.ndarray, shape (m, 2n)
        Output matrix of the contact forces [N/m].
    D : np.ndarray, shape (m, m)
        Feedthrough diag(kc) [N/m] (K at infinite frequency).
    """
    kc = np.diag(np.broadcast_to(np.asarray(kc, dtype=float), (G.shape[0],)))
    n = M.shape[0]
    Minv = np.linalg.inv(M)
    Kt = Ks + G.T @ kc @ G
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ Kt, -Minv @ Cd]])
    B = np.vstack([np.zeros((n, G.shape[0])), Minv @ G.T @ kc])
    C = np.hstack([-kc @ G, np.zeros((G.shape[0], n))])
    D = kc.copy()
    return A, B, C, D


def _det(P: list) -> np.ndarray:
    """Determinant of a square matrix of polynomials (list of rows of ascending coefficient
    arrays, all of one length along the last axis), by cofactors along the first row."""
    n = len(P)
    if n == 1:
        return P[0][0]
    out = None
    for j in range(n):
        if not np.any(P[0][j]):
            continue                       # the many zeros of a chain of masses
        minor = [row[:j] + row[j + 1:] for row in P[1:]]
        term = polymul(P[0][j], _det(minor))
        if out is None:
            out = -term if j % 2 else term
        else:
            out = _sub(out, term) if j % 2 else _add(out, term)
    if out is None:
        return np.zeros(P[0][0].shape[:-1] + (2 * n + 1,))
    return out


def _add(a, b):
    n = max(a.shape[-1], b.shape[-1])
    return pad(a, n) + pad(b, n)


def _sub(a, b):
    n = max(a.shape[-1], b.shape[-1])
    return pad(a, n) - pad(b, n)


@dataclass(frozen=True, eq=False)
class Mechanics:
    """M q'' + Cd q' + Ks q = e_1 f, f = kc*(w - q_1): one contact on the first mass.

    Attributes
    ----------
    mass, damping, stiffness : np.ndarray, shape ``shape + (n, n)``
        Mass [kg], damping [Ns/m] and free stiffness [N/m] matrices (the stiffness
        without the contact spring).
    kc : np.ndarray, shape ``shape``
        Contact (residual) stiffness [N/m] between the first mass and the road.
    names : tuple of str
        The displacements q [m], the contact's first (e.g. ``("zb", "za", "zs")``).
    """

    mass: np.ndarray
    damping: np.ndarray
    stiffness: np.ndarray
    kc: np.ndarray
    names: tuple

    @classmethod
    def from_matrices(cls, mass: list, damping: list, stiffness: list, kc: ArrayLike,
                      names: tuple) -> Mechanics:
        """Mechanics from nested lists of (array-valued) entries, broadcast together.

        Parameters
        ----------
        mass, damping, stiffness : list of list of array_like
            n x n entries [kg], [Ns/m], [N/m] (scalars or arrays of one batch shape).
        kc : array_like
            Contact stiffness [N/m].
        names : tuple of str
            Names of the n displacements [m].

        Returns
        -------
        Mechanics
        """
        entries = [e for mat in (mass, damping, stiffness) for row in mat for e in row]
        shape = np.broadcast_shapes(*(np.shape(e) for e in entries), np.shape(kc))
        b = lambda mat: np.stack([np.stack([np.broadcast_to(np.asarray(e, dtype=float), shape)
                                            for e in row], -1) for row in mat], -2)
        return cls(b(mass), b(damping), b(stiffness),
                   np.broadcast_to(np.asarray(kc, dtype=float), shape), tuple(names))

    @property
    def n(self) -> int:
        """Number of degrees of freedom [-]."""
        return int(self.mass.shape[-1])

    @property
    def shape(self) -> tuple:
        """Batch shape of the parameters (() for scalars)."""
        return self.kc.shape

    def polynomial_matrix(self) -> list:
        """M(lambda) = M*lambda^2 + Cd*lambda + Ks + kc*e_1 e_1^T as polynomials.

        Returns
        -------
        list of list of np.ndarray
            Entry [i][j]: ascending coefficients in lambda [rad/s] along the last axis
            (length 3; [N/m], [Ns/m], [kg]), shape ``shape + (3,)``.
        """
        K = self.stiffness.copy()
        K[..., 0, 0] = K[..., 0, 0] + self.kc
        return [[np.stack([K[..., i, j], self.damping[..., i, j], self.mass[..., i, j]], -1)
                 for j in range(self.n)] for i in range(self.n)]

    def polynomials(self) -> tuple[np.ndarray, np.ndarray]:
        """det M(lambda) and the cofactor adj11(lambda) (:theory:`wear-loop`).

        Returns
        -------
        D : np.ndarray
            Ascending coefficients in lambda [rad/s] of det M, shape ``shape + (2n + 1,)``;
            coefficient i in [(N/m)^n (s/rad)^i].
        adj11 : np.ndarray
            Ascending coefficients of [adj M]_11 (1 for one degree of freedom),
            [(N/m)^(n-1) (s/rad)^i].
        """
        P = self.polynomial_matrix()
        D = _det(P)
        adj = _det([row[1:] for row in P[1:]]) if self.n > 1 else np.ones(self.shape + (1,))
        return D, adj

    def contact_stiffness(self) -> tuple[np.ndarray, np.ndarray]:
        """K = num/den = kc*(D - kc*adj11)/D in ascending powers of lambda (:theory:`general-loop`).

        A K(0) below ``STRUCTURAL_ZERO_RTOL`` of the rounding scale of its terms is set
        to exactly 0: the structural zero of a vehicle floating on the road.

        Returns
        -------
        num : np.ndarray
            Ascending coefficients of K's numerator [N/m times den's units], shape
            ``shape + (2n + 1,)``.
        den : np.ndarray
            det M (see :meth:`polynomials`).
        """
        D, adj = self.polynomials()
        kc = self.kc[..., None]
        kadj = kc * pad(adj, D.shape[-1])
        free = D - kadj                               # det of the mechanics lifted off the road
        tiny = np.abs(free[..., 0]) <= rounding_bound(np.abs(D[..., 0]) + np.abs(kadj[..., 0]),
                                                      STRUCTURAL_ZERO_GROWTH)
        free[..., 0] = np.where(tiny, 0.0, free[..., 0])
        return kc * free, D

    def matrix(self, lam: ArrayLike) -> np.ndarray:
        """M(lambda) at physical Laplace values.

        Parameters
        ----------
        lam : array_like, complex
            Physical Laplace variable [rad/s]; broadcasts against ``shape``.

        Returns
        -------
        np.ndarray, complex, shape ``broadcast(lam, shape) + (n, n)``
            M(lambda) [N/m].
        """
        lam = np.asarray(lam, dtype=complex)
        P = self.polynomial_matrix()
        return np.stack([np.stack([polyval(e, lam) for e in row], -1) for row in P], -2)

    def belt_response(self, lam: ArrayLike) -> np.ndarray:
        """H(lambda) = kc*adj11/D: contact-mass displacement per unit contact height.

        Parameters
        ----------
        lam : array_like, complex
            Physical Laplace variable [rad/s]; broadcasts against ``shape``.

        Returns
        -------
        np.ndarray, complex
            H [-] (m of displacement per m of contact height).
        """
        lam = np.asarray(lam, dtype=complex)
        D, adj = self.polynomials()
        sh = np.broadcast_shapes(lam.shape, D.shape[:-1])
        D = np.broadcast_to(D, sh + D.shape[-1:])
        adj = np.broadcast_to(adj, sh + adj.shape[-1:])
        return self.kc * polyval(adj, lam) / polyval(D, lam)

    def state_space(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """x' = A x + B w, y = C x + D w with x = [q, q'] (scalar parameters only).

        Outputs: the contact force f = kc*(w - q_1) [N] first, then the displacements
        q [m] (``names``).

        Returns
        -------
        A : np.ndarray, shape (2n, 2n)
            State matrix [1/s, 1/s^2 entries].
        B : np.ndarray, shape (2n, 1)
            Input matrix [1/s^2 per m of height].
        C : np.ndarray, shape (1 + n, 2n)
            Output matrix: the force row [N/m], then the displacements [-].
        D : np.ndarray, shape (1 + n, 1)
            Feedthrough: kc [N/m] for the force, 0 for the displacements.

        Raises
        ------
        ParameterError
            For array-valued (batch) parameters.
        """
        if self.shape != ():
            raise ParameterError(f"the state space needs scalar parameters, got a batch of shape "
                                 f"{self.shape}")
        n = self.n
        G = np.zeros((1, n))
        G[0, 0] = 1.0
        A, B, Cf, Df = contact_state_space(self.mass, self.damping, self.stiffness, G, self.kc)
        C = np.vstack([Cf, np.hstack([np.eye(n), np.zeros((n, n))])])
        D = np.vstack([Df, np.zeros((n, 1))])
        return A, B, C, D


#: A state matrix whose eigenvector matrix is worse conditioned than this is treated as
#: defective (no diagonal, modal form).
MODES_CONDITION_MAX = 1e8


def modal_form(A: ArrayLike, B: ArrayLike, C: ArrayLike,
               D: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Modal form of x' = A x + B w, y = C x + D w: A = V diag(lam) V^-1.

    Each mode obeys xi' = lam*xi + (V^-1 B) w and y = (C V) xi + D w.

    Parameters
    ----------
    A, B, C, D : array_like
        State-space matrices (n x n, n x m, p x n, p x m), SI units.

    Returns
    -------
    lam : np.ndarray, complex, shape (n,)
        Eigenvalues of A [1/s].
    b : np.ndarray, complex, shape (n, m)
        Input weights of the modes.
    c : np.ndarray, complex, shape (p, n)
        Output weights.
    D : np.ndarray, shape (p, m)
        Feedthrough.

    Raises
    ------
    ConvergenceError
        If A is defective (its eigenvector matrix has condition above
        ``MODES_CONDITION_MAX``: repeated modes without a diagonal form).
    """
    A, B, C, D = (np.atleast_2d(np.asarray(a, dtype=float)) for a in (A, B, C, D))
    lam, V = np.linalg.eig(A)
    cond = np.linalg.cond(V) if lam.size else 1.0
    if not np.isfinite(cond) or cond > MODES_CONDITION_MAX:
        raise ConvergenceError(
            f"the state matrix of the mechanics is defective (eigenvector condition "
            f"{cond:.3g}): the modal simulator needs distinct modes; separate them slightly")
    b = np.linalg.solve(V, B.astype(complex))
    return lam, b, C @ V, D
