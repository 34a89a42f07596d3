"""Exact sampled-data form of the linear mechanical block (first-order hold, modal form).

The mechanics from the contact height w(t) to the contact force dFn (and the
displacements) is linear and time invariant (eq. 3.14 tyre, eqs. 3.47-3.49 quarter
car), each model's own state space (:mod:`stability.mechanics`).  In state space
x' = A x + B w, y = C x + D w, diagonalised A = V diag(lambda) V^-1, each mode obeys
xi' = lambda*xi + b*w.  With w linear between samples (first-order hold) the
exact update over one step h is

    xi[n+1] = E*xi[n] + b*h*((phi1 - phi2)*w[n] + phi2*w[n+1]),   E = e^(lambda*h)
    phi1 = (E - 1)/(lambda*h),   phi2 = (E - 1 - lambda*h)/(lambda*h)^2

(series for small |lambda*h|).  Each mode is a first-order complex recursion, run over a whole revolution at
a time in closed form, xi[n0 + j] = E^j*(xi[n0] + sum_{m<j} E^-(m+1)*v[n0 + m]),
with precomputed powers of E and a cumulative sum (blocks short enough that
|E|^-L <= 1e3, so rounding is not amplified): no loss of accuracy from poles
clustering near z = 1, as a high-order transfer function would suffer, and no
per-sample Python loop.  Modes come in conjugate pairs for real inputs; only those with
Im lambda >= 0 are run and real outputs are 2*Re (1*Re for real modes).

A :class:`~stability.vehicle.VehicleModel` (:theory:`general-loop`) is given by its
dynamic contact stiffness K(lambda) = num/den only.  Its modal form
(:meth:`~stability.vehicle.VehicleModel.modes`) is the partial
fraction expansion of K itself,

    K(lambda) = D + sum_i r_i/(lambda - p_i),   D = K(inf),   r_i = N(p_i)/den'(p_i)

(N = num - D*den), i.e. the diagonal realisation xi_i' = p_i*xi_i + w,
dFn = sum_i r_i*xi_i + D*w, discretised with the same exact first-order hold.  It
needs distinct poles (a defective, repeated pole has no diagonal form): poles closer
than ``POLE_SEPARATION_RTOL`` are refused as numerical trouble.

A several-track model (:theory:`tracks`) gives its MIMO state space x' = A x + B w,
f = C x + D w with m inputs (the contact heights) and m outputs (the contact forces):
the same modal form with input weights b = V^-1 B (n x m) and output weights C V, the
same exact first-order hold, one recursion per mode for all m inputs together.
"""
from __future__ import annotations

from dataclasses import dataclass
import math

import numpy as np

from stability.mechanics import MODES_CONDITION_MAX, modal_form  # noqa: F401 (re-exported)
from stability.vehicle import POLE_SEPARATION_RTOL  # noqa: F401 (re-exported)

__all__ = ["state_space", "ModalFilter"]

def state_space(model):
    """Continuous state space of a one-track model's mechanics; input the contact height w [m].

    The model's own :meth:`~stability.models.ModelBase.state_space` (one definition per
    model, :mod:`stability.mechanics`): tyre x = [zb, zb'] (eq. 3.14), quarter car
    x = [zb, za, zs, zb', za', zs'] (eqs. 3.47-3.49), a vehicle a realisation of its K.

    Parameters
    ----------
    model : TyreModel, QuarterCarModel or VehicleModel
        Scalar parameters.

    Returns
    -------
    A : ndarray (n, n)
        State matrix [1/s and 1/s^2 entries].
    B : ndarray (n, 1)
        Input matrix [1/s^2 per m] (cr/mb in the belt's acceleration row).
    C : ndarray (n_outputs, n)
        Output matrix: the contact force dFn [N/m] first, then the displacements [-].
    D : ndarray (n_outputs, 1)
        Feedthrough: K(inf) [N/m] for the force, 0 for the displacements.
    names : tuple of str
        Output names: ``("dFn", "zb")``, ``("dFn", "zb", "za", "zs")`` or ``("dFn",)``.
    """
    return (*model.state_space(), model.output_names)


def _phi(x):
    """phi1, phi2 of the first-order hold for x = lambda*h (complex array)."""
    small = np.abs(x) < 1e-2
    xs = np.where(small, 0.0, x)
    with np.errstate(invalid="ignore", divide="ignore"):
        E = np.exp(xs)
        p1 = np.where(small, 0, (E - 1) / xs)
        p2 = np.where(small, 0, (E - 1 - xs) / xs ** 2)
    ser1 = 1 + x / 2 + x ** 2 / 6 + x ** 3 / 24 + x ** 4 / 120 + x ** 5 / 720
    ser2 = 0.5 + x / 6 + x ** 2 / 24 + x ** 3 / 120 + x ** 4 / 720 + x ** 5 / 5040
    return np.where(small, ser1, p1), np.where(small, ser2, p2)


@dataclass
class ModalFilter:
    """Sampled mechanics for step h [s]: per mode E, input weights, output weights."""

    h: float
    lam: np.ndarray          # continuous eigenvalues [1/s] (Im >= 0 kept)
    E: np.ndarray
    g0: np.ndarray           # (n_modes, n_inputs) weight of w[n]
    g1: np.ndarray           # (n_modes, n_inputs) weight of w[n+1]
    Cm: np.ndarray           # (n_outputs, n_modes) output weights incl. the factor 2 / 1
    names: tuple
    D: np.ndarray = None     # (n_outputs, n_inputs) feedthrough of w (K(inf)); None = 0
    _powers: dict = None     # block length -> (E^j, E^-(j+1)) per mode

    def _block_powers(self, N):
        """Block length L and the powers E^j (j = 0..L) and E^-(j+1) (j < L), per mode."""
        if self._powers is None:
            self._powers = {}
        if N not in self._powers:
            decay = np.max(-np.log(np.abs(self.E)), initial=0.0)          # per sample, >= 0 for stable modes
            L = N if decay <= 0 else int(max(1, min(N, math.log(1e3) / decay)))
            j = np.arange(L + 1)
            P = self.E[:, None] ** j[None, :]
            Q = self.E[:, None] ** (-(j[None, :L] + 1.0))
            self._powers[N] = (L, P, Q)
        return self._powers[N]

    @classmethod
    def from_model(cls, model, h: float) -> "ModalFilter":
        """Discretise the model's mechanics for step ``h``.

        Every model by its own modal form (``model.modes()``, the model protocol): the
        shipped tyre and quarter car from their state space (output dFn, then the
        displacements), a vehicle by the partial fractions of its K (output dFn), a
        several-track model (:theory:`tracks`) from its MIMO state space (inputs the m
        contact heights, outputs the m contact forces, feedthrough D).  One track is m = 1.

        Parameters
        ----------
        model : TyreModel, QuarterCarModel, VehicleModel or a several-track model
            Scalar parameters.
        h : float
            Sample step [s] (one revolution over N samples: 2*pi/(Omega*N)).

        Returns
        -------
        ModalFilter
        """
        lam, b, c, D = model.modes()
        return cls._build(lam, b, c, model.output_names, h, D=D)

    @classmethod
    def _build(cls, lam, b, c, names, h, D=None) -> "ModalFilter":
        keep = lam.imag >= -1e-12 * np.abs(lam)
        # drop one of each conjugate pair; keep real modes once
        idx = [i for i in range(lam.size) if keep[i]]
        reals = [i for i in idx if abs(lam[i].imag) <= 1e-12 * abs(lam[i])]
        pairs = [i for i in idx if i not in reals]
        sel = np.array(pairs + reals, dtype=int)
        factor = np.array([2.0] * len(pairs) + [1.0] * len(reals))
        lam_s, b_s, c_s = lam[sel], b[sel], c[:, sel]
        x = lam_s * h
        p1, p2 = _phi(x)
        E = np.exp(x)
        g0 = b_s * (h * (p1 - p2))[:, None]
        g1 = b_s * (h * p2)[:, None]
        return cls(h=h, lam=lam_s, E=E, g0=g0, g1=g1, Cm=c_s * factor, names=names, D=D)

    def run(self, xi0, w, outputs=None):
        """Outputs at samples 0..N-1 for inputs w[0..N-1] over one stretch.

        Sample n needs only w[0..n], so a whole stretch is computed before the input
        of the next sample is known; :meth:`finish` then takes the last step.

        Parameters
        ----------
        xi0 : ndarray complex (n_modes,)
            Modal state at sample 0.
        w : ndarray (n_inputs, N)
            Contact heights at the samples [m] (one row per track).
        outputs : int, optional
            Compute only the first this many outputs (the forces); default all.

        Returns
        -------
        y : ndarray (n_outputs, N)
            Outputs at the samples: the contact forces [N] (one per track), then the
            displacements [m] (tyre, quarter car).
        xi : ndarray complex (n_modes,)
            Modal state at sample N - 1.
        """
        N = w.shape[1]
        L, P, Q = self._block_powers(N)
        # steps 0..N-2, one broadcast per input: no BLAS, whose threads stall on a busy machine
        v = self.g0[:, :1] * w[0, None, :-1] + self.g1[:, :1] * w[0, None, 1:]
        for i in range(1, w.shape[0]):
            v += self.g0[:, i:i + 1] * w[i, None, :-1] + self.g1[:, i:i + 1] * w[i, None, 1:]
        xi_seq = np.empty((self.lam.size, N), dtype=complex)
        xi = xi0.astype(complex)
        xi_seq[:, 0] = xi
        for n0 in range(0, N - 1, L):
            n1 = min(n0 + L, N - 1)
            m = n1 - n0
            c = np.cumsum(Q[:, :m] * v[:, n0:n1], axis=1)
            xi_seq[:, n0 + 1:n1 + 1] = P[:, 1:m + 1] * (xi[:, None] + c)
            xi = xi_seq[:, n1]
        Cm = self.Cm if outputs is None else self.Cm[:outputs]
        if Cm.shape[0] == 1:
            # one output (tyre, vehicle): a plain sum over the few modes; a BLAS
            # matrix-vector product here is threaded and stalls on a busy machine
            y = np.einsum("om,mn->on", Cm, xi_seq).real
        else:
            # several outputs: one broadcast per mode (a BLAS product of this shape took
            # 300 times longer on the busy 2-core machine)
            y = (Cm[:, :1] * xi_seq[0]).real
            for j in range(1, xi_seq.shape[0]):
                y += (Cm[:, j:j + 1] * xi_seq[j]).real
        if self.D is not None:
            for i in range(w.shape[0]):
                y += self.D[:Cm.shape[0], i:i + 1] * w[i]
        return y, xi

    def finish(self, xi_last, w_last, w_next):
        """The step from the last sample of a stretch to the first of the next.

        Parameters
        ----------
        xi_last : ndarray complex (n_modes,)
            Modal state at the last sample.
        w_last : ndarray (n_inputs,)
            Contact heights at the last sample [m].
        w_next : ndarray (n_inputs,)
            Contact heights at the next stretch's first sample [m].

        Returns
        -------
        ndarray complex (n_modes,)
            Modal state at the next sample.
        """
        w0, w1 = np.atleast_1d(w_last), np.atleast_1d(w_next)
        return self.E * xi_last + (self.g0 * w0).sum(axis=1) + (self.g1 * w1).sum(axis=1)
