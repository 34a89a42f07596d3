"""The continuous rail: an Euler-Bernoulli beam on a two-layer foundation (:theory:`receptance`).

An infinite rail (bending stiffness EI, mass m' per metre) on a continuous foundation of
pads (k_p', c_p'), sleeper mass m_s' and ballast (k_b', c_b'), all per metre of track::

    EI*w'''' + (m'*lambda^2 + k_f(lambda))*w = F*delta(x),   k_f = z_p - z_p^2/Z_s,
    z_p = k_p' + c_p'*lambda,   Z_s = m_s'*lambda^2 + z_p + k_b' + c_b'*lambda,

has the receptance between points a distance x apart

    alpha(x, lambda) = exp(-b|x|)*(cos(b|x|) + sin(b|x|))/(8*EI*b^3),   b^4 = (m'*lambda^2 + k_f)/(4*EI),

b the principal fourth root (Re b > 0: the waves decay away from the load).  alpha is not
rational in lambda; :meth:`BeamRail.fit` samples it over a frequency band and fits it by
:func:`stability.fit.fit_receptance` (one set of poles for alpha(0), alpha(L), ... : the
distances between the contacts on one rail), and :class:`RailFit` knows its error exactly
at every frequency (the exact alpha is at hand).

Limits (:theory:`receptance`): no discrete supports (no pinned-pinned resonance near 1 kHz),
no shear or rotary inertia (Timoshenko matters above about 500 Hz), the load's motion
neglected, the two rails not coupled through the sleepers.

Parameter names (per metre of track): ``EI`` [N m^2], ``m_rail`` = m' [kg/m], ``k_pad`` =
k_p' [N/m^2], ``c_pad`` = c_p' [N s/m^2], ``m_sleeper`` = m_s' [kg/m], ``k_ballast`` = k_b'
[N/m^2], ``c_ballast`` = c_b' [N s/m^2].  Defaults: a UIC60 rail on ballast, sleepers 0.6 m
apart (assumptions).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from numpy.typing import ArrayLike

from .fit import FIT_RTOL, FitReport, fit_receptance, realise

__all__ = ["BeamRail", "RailFit", "BEAM_DEFAULTS", "BEAM_KEYS", "FIT_FMIN", "FIT_FMAX", "FIT_SAMPLES"]

#: Section 15's UIC60 rail on ballast (assumptions).
BEAM_DEFAULTS = {"EI": 6.42e6, "m_rail": 60.2, "k_pad": 2.5e8, "c_pad": 8.3e4, "m_sleeper": 267.0,
                 "k_ballast": 1.67e8, "c_ballast": 1.33e5}
BEAM_KEYS = tuple(BEAM_DEFAULTS)
#: Default fit band [Hz]: railway maps read up to 400 km/h and order 40 on r = 0.46 m
#: wheels, spot frequencies up to 40*111/(2*pi*0.46) = 1540 Hz; 2000 Hz leaves 30 % margin.
FIT_FMIN = 1.0
FIT_FMAX = 2000.0
FIT_SAMPLES = 600          # log-spaced samples of alpha in the band


@dataclass(frozen=True)
class BeamRail:
    """The continuous rail's parameters (per metre of track) and its exact receptance.

    Attributes
    ----------
    EI : float
        Bending stiffness [N m^2].
    m_rail : float
        Rail mass m' [kg/m].
    k_pad, c_pad : float
        Pad stiffness k_p' [N/m^2] and damping c_p' [N s/m^2].
    m_sleeper : float
        Sleeper mass m_s' [kg/m].
    k_ballast, c_ballast : float
        Ballast stiffness k_b' [N/m^2] and damping c_b' [N s/m^2].
    """

    EI: float = BEAM_DEFAULTS["EI"]
    m_rail: float = BEAM_DEFAULTS["m_rail"]
    k_pad: float = BEAM_DEFAULTS["k_pad"]
    c_pad: float = BEAM_DEFAULTS["c_pad"]
    m_sleeper: float = BEAM_DEFAULTS["m_sleeper"]
    k_ballast: float = BEAM_DEFAULTS["k_ballast"]
    c_ballast: float = BEAM_DEFAULTS["c_ballast"]

    def foundation(self, lam: ArrayLike) -> np.ndarray:
        """k_f(lambda) = z_p - z_p^2/Z_s [N/m^2], the foundation's dynamic stiffness per metre.

        Parameters
        ----------
        lam : array_like, complex
            Physical Laplace values [rad/s].

        Returns
        -------
        np.ndarray, complex
        """
        lam = np.asarray(lam, dtype=complex)
        zp = self.k_pad + self.c_pad * lam
        Zs = self.m_sleeper * lam ** 2 + zp + self.k_ballast + self.c_ballast * lam
        return zp - zp ** 2 / Zs

    def wavenumber(self, lam: ArrayLike) -> np.ndarray:
        """b(lambda) [1/m]: the principal fourth root of ``(m' lambda^2 + k_f)/(4 EI)``, Re b > 0.

        Parameters
        ----------
        lam : array_like, complex
            Physical Laplace values [rad/s].

        Returns
        -------
        np.ndarray, complex
        """
        lam = np.asarray(lam, dtype=complex)
        return np.power((self.m_rail * lam ** 2 + self.foundation(lam)) / (4.0 * self.EI), 0.25)

    def alpha(self, x: ArrayLike, lam: ArrayLike) -> np.ndarray:
        """The rail receptance alpha(x, lambda) [m/N] between points |x| [m] apart.

        Parameters
        ----------
        x : array_like
            Distance [m] (broadcasts against lam).
        lam : array_like, complex
            Physical Laplace values [rad/s].

        Returns
        -------
        np.ndarray, complex
        """
        b = self.wavenumber(lam)
        bx = b * np.abs(np.asarray(x, dtype=float))
        return np.exp(-bx) * (np.cos(bx) + np.sin(bx)) / (8.0 * self.EI * b ** 3)

    def receptance(self, lam: ArrayLike, axles: int = 1, wheelbase: float = 2.5) -> np.ndarray:
        """The exact rail receptance at the 2N contacts [m/N], ``lam.shape + (2N, 2N)``.

        Tracks ordered axle 1 left, axle 1 right, axle 2 left, ...; alpha(x_i - x_j) between
        contacts on one rail, 0 between the rails.

        Parameters
        ----------
        lam : array_like, complex
            Physical Laplace values [rad/s].
        axles : int
            Number of axles N.
        wheelbase : float
            Distance between neighbouring axles [m].

        Returns
        -------
        np.ndarray, complex
        """
        lam = np.asarray(lam, dtype=complex)
        a = self.alpha(wheelbase * np.arange(axles)[:, None], lam[None])        # (N, ...)
        return _assemble(np.moveaxis(a, 0, -1), axles)

    def fit(self, axles: int = 1, wheelbase: float = 2.5, f_min: float = FIT_FMIN, f_max: float = FIT_FMAX,
            tol: float = FIT_RTOL) -> RailFit:
        """The rail's receptance at 2N contacts, fitted over [f_min, f_max] (cached).

        Parameters
        ----------
        axles : int
            Number of axles N.
        wheelbase : float
            Distance between neighbouring axles [m].
        f_min, f_max : float
            The fit band [Hz].
        tol : float
            Relative RMS tolerance.

        Returns
        -------
        RailFit
        """
        return _rail_fit(self, int(axles), float(wheelbase), float(f_min), float(f_max), float(tol))


def _assemble(a: np.ndarray, axles: int) -> np.ndarray:
    """(..., N) values alpha(k*L) -> (..., 2N, 2N): same side alpha(|i-j|*L), other side 0."""
    m = 2 * axles
    out = np.zeros(a.shape[:-1] + (m, m), dtype=a.dtype)
    for i in range(m):
        for j in range(m):
            if i % 2 == j % 2:
                out[..., i, j] = a[..., abs(i // 2 - j // 2)]
    return out


@dataclass(frozen=True, eq=False)
class RailFit:
    """The continuous rail's fitted receptance at 2N contacts, with its exact error.

    Attributes
    ----------
    rail : BeamRail
        The rail.
    axles : int
        Number of axles N.
    wheelbase : float
        Distance between neighbouring axles [m].
    poles : np.ndarray, complex
        Common poles [rad/s].
    residues : np.ndarray, complex (n, N)
        Residues of alpha(0), alpha(L), ..., alpha((N-1)L).
    d : np.ndarray (N,)
        Their constants [m/N].
    report : FitReport
    """

    rail: BeamRail
    axles: int
    wheelbase: float
    poles: np.ndarray
    residues: np.ndarray
    d: np.ndarray
    report: FitReport

    @property
    def p(self) -> int:
        """Number of contacts 2N [-]."""
        return 2 * self.axles

    def receptance(self, lam: ArrayLike) -> np.ndarray:
        """The fitted rail receptance [m/N], ``lam.shape + (2N, 2N)``.

        Parameters
        ----------
        lam : array_like, complex
            Physical Laplace values [rad/s].

        Returns
        -------
        np.ndarray, complex
        """
        lam = np.asarray(lam, dtype=complex)
        a = (1.0 / (lam[..., None] - self.poles)) @ self.residues + self.d
        return _assemble(a, self.axles)

    def state_space(self) -> tuple:
        """The fitted receptance as a real state space (2N inputs and outputs).

        Returns
        -------
        A, B, C, D : np.ndarray
        """
        res = _assemble(self.residues, self.axles)
        return realise(self.poles, res, _assemble(self.d, self.axles).real)

    def error_bound(self, omega: ArrayLike) -> np.ndarray:
        """||R_exact - R_fit||_F >= the spectral norm [m/N] at W [rad/s] (exact, not sampled).

        Parameters
        ----------
        omega : array_like
            Angular frequencies [rad/s].

        Returns
        -------
        np.ndarray
        """
        lam = 1j * np.asarray(omega, dtype=float)
        return np.linalg.norm(self.rail.receptance(lam, self.axles, self.wheelbase) - self.receptance(lam),
                              axis=(-2, -1))

    def plot(self, ax=None):
        """Exact receptance against the fit, magnitude and phase (:func:`stability.fitplot.plot_fit`).

        Parameters
        ----------
        ax : array of matplotlib Axes, optional

        Returns
        -------
        matplotlib.figure.Figure
        """
        from .fitplot import plot_fit
        return plot_fit(self, ax)

    @property
    def frequency_hz(self) -> np.ndarray:
        """The fit's sample frequencies [Hz]."""
        return np.geomspace(self.report.f_min, self.report.f_max, self.report.n_freq)

    @property
    def data(self) -> np.ndarray:
        """The exact receptance at the sample frequencies [m/N]."""
        return self.rail.receptance(2j * math.pi * self.frequency_hz, self.axles, self.wheelbase)


@lru_cache(maxsize=64)
def _rail_fit(rail: BeamRail, axles: int, wheelbase: float, f_min: float, f_max: float,
              tol: float) -> RailFit:
    f = np.geomspace(f_min, f_max, FIT_SAMPLES)
    a = rail.alpha(wheelbase * np.arange(axles)[None, :], 2j * math.pi * f[:, None])     # (nf, N)
    fit = fit_receptance(f, a[:, None, :], tol=tol, source="rail") if axles > 1 else \
        fit_receptance(f, a[:, :, None], tol=tol, source="rail")
    res = fit.residues.reshape(fit.poles.size, -1)
    d = fit.D.reshape(-1)
    return RailFit(rail=rail, axles=axles, wheelbase=wheelbase, poles=fit.poles, residues=res, d=d,
                   report=fit.report)
