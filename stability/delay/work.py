"""The work of a delay-root request, priced before it starts (the budget of :mod:`stability.budget`).

:func:`estimate_work` counts the roots expected in the rectangle, the evaluations of the
characteristic function and their seconds (measured per-point costs); :func:`check_delay_work`
refuses a request above :data:`stability.budget.WORK_BUDGET_S` with the budget's one message.
"""
from __future__ import annotations

import math

import numpy as np

from ..budget import DELAY_BYTES_PER_POINT, DELAY_FIXED_POINTS, DELAY_POINTS_PER_ROOT, Work, check_work
from ..certificate.argument import default_samples
from .problem import check_region
from .spectrum import analyse

__all__ = ["estimate_work", "check_delay_work"]


def estimate_work(problem, region, spectrum=None) -> dict:
    """Expected roots in the rectangle, evaluations and seconds of :func:`~stability.delay.delay_roots`.

    The vertical density of the roots of a quasi-polynomial with exponent span L is
    about L / (2*pi) per unit of Im s (over all chains), plus at most ``degree`` roots
    of the polynomial part: roots ~ L * (im_max - im_min) / (2*pi) + degree.

    Parameters
    ----------
    problem : DelayProblem
        The characteristic function.
    region : sequence of 4 float
        (re_min, re_max, im_min, im_max) [1/time unit of the delays].
    spectrum : Spectrum, optional
        :func:`~stability.delay.analyse` of ``problem`` if already computed.

    Returns
    -------
    dict
        ``roots`` [-], ``points`` (evaluations of f) [-], ``seconds`` [s] (measured
        per-point costs on a 2-core machine) and ``memory_bytes`` of the first contour [bytes].

    Raises
    ------
    ParameterError
        An invalid region (see :func:`~stability.delay.check_region`).
    """
    re0, re1, im0, im1 = check_region(region)
    sp = spectrum if spectrum is not None else analyse(problem)
    span = sp.exponent_span if sp.kind != "unknown" else problem.n * problem.tau_max
    roots = span * (im1 - im0) / (2 * math.pi) + max(sp.degree, problem.degree_bound())
    # the first contour: default_samples per edge of the rectangle (a wide Re range costs too)
    contour = 4.0 * float(default_samples(span, np.zeros(1, int), np.array([[re0, re1, im0, im1]]))[0])
    pts = DELAY_FIXED_POINTS + DELAY_POINTS_PER_ROOT * roots + contour
    n = problem.n
    per_point = (1.5e-6 * (1 + problem.delays.size * (problem.degree + 1) / 8) if n == 1
                 else 3e-6 + 1.2e-8 * n ** 3 * (1 + problem.delays.size / 4))
    return {"roots": float(roots), "points": float(pts), "seconds": float(pts * per_point),
            "memory_bytes": contour * DELAY_BYTES_PER_POINT}


def check_delay_work(estimate: dict, force: bool = False, region=None) -> None:
    """Refuse a delay-root request above the budget (:func:`estimate_work`'s estimate).

    Parameters
    ----------
    estimate : dict
        :func:`estimate_work`'s ``roots``, ``points`` and ``seconds``.
    force : bool
        Go on anyway.
    region : sequence of 4 float, optional
        (re_min, re_max, im_min, im_max) [1/time unit], named in the message.

    Raises
    ------
    WorkBudgetError
        Named ``region``: the estimate exceeds :data:`WORK_BUDGET_S` and not ``force``.
    """
    shown = "" if region is None else " = " + " ".join(f"{float(x):g}" for x in region)
    check_work(Work(seconds=estimate["seconds"], names=("region",),
                    memory_bytes=estimate.get("memory_bytes", 0.0),
                    what=f"region{shown}: about {estimate['roots']:.3g} roots and "
                         f"{estimate['points']:.2g} evaluations"), force)
