"""The general solver's counts and disc proofs, on the certificate layer.

The argument-principle counter (:mod:`stability.certificate.argument`), the Rouche disc
test (:mod:`stability.certificate.rouche`) and the double/mpmath evaluation of the
determinant (:mod:`stability.certificate.determinant`) live in the layer; this module
binds them to one :class:`~stability.delay.problem.DelayProblem`.
"""
from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from ..certificate.argument import ContourCount, count_contours as _count_contours
from ..certificate.argument import default_samples as _default_samples
from ..certificate.argument import disc_params, rectangle_params
from ..certificate.determinant import Evaluator, rouche_data
from ..certificate.rouche import rouche_disc
from ..certificate.rounding import MAX_POINTS, MIN_FRACTION
from .problem import DelayProblem

__all__ = ["ContourCount", "MIN_FRACTION", "count_contours", "count_discs", "count_rectangles",
           "default_samples", "rouche_scalar"]


def default_samples(problem: DelayProblem, kind: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Initial samples per rectangle edge / per circle: enough for the delays' phase rotation.

    Parameters
    ----------
    problem : DelayProblem
        The characteristic function (its delay spread sets the phase rotation rate).
    kind : ndarray int
        0 = rectangle, 1 = circle.
    p : ndarray (nc, 4)
        Contour parameters [1/time unit of the delays].

    Returns
    -------
    ndarray int
        Samples per rectangle edge (at least 4) or per circle (at least 16) [-].
    """
    span = problem.n * float(problem.delays.max() - problem.delays.min())
    return _default_samples(span, np.asarray(kind, int), np.asarray(p, float))


def count_contours(problem: DelayProblem, kind: ArrayLike, params: ArrayLike,
                   samples: ArrayLike | None = None, max_points: int = MAX_POINTS,
                   evaluator: Evaluator | None = None) -> ContourCount:
    """Winding numbers of f for a batch of contours (rectangles and circles).

    :func:`stability.certificate.argument.count_contours` on the problem's determinant.

    Parameters
    ----------
    problem : DelayProblem
        The characteristic function f.
    kind : array_like int (nc,)
        0 = rectangle (params x0, x1, y0, y1), 1 = circle (params re c, im c, radius, 0).
    params : array_like (nc, 4)
        Contour parameters [1/time unit of the delays].
    samples : array_like int (nc,), optional
        Initial samples per rectangle edge or per circle (default :func:`default_samples`).
    max_points : int
        Evaluation budget of the whole batch; contours still refining when it is spent fail.
    evaluator : Evaluator, optional
        A shared double/mpmath evaluator (reuses its mpmath set-up across batches).

    Returns
    -------
    ContourCount
        Counts; a contour through a zero, or one whose refinement cannot finish, is
        marked failed (``ok`` False, ``count`` -1) with the place: never counted silently.
    """
    kind = np.asarray(kind, int)
    params = np.asarray(params, float)
    ev = evaluator if evaluator is not None else Evaluator(problem)
    if samples is None:
        samples = default_samples(problem, kind, params)
    return _count_contours(ev, kind, params, samples, max_points=max_points)


def count_rectangles(problem: DelayProblem, rects: ArrayLike, **kw) -> ContourCount:
    """Zeros of f in each rectangle (x0, x1, y0, y1).

    Parameters
    ----------
    problem : DelayProblem
        The characteristic function.
    rects : array_like (nr, 4)
        Rectangles ``(re_min, re_max, im_min, im_max)`` [1/time unit of the delays].
    **kw
        Passed to :func:`count_contours` (``samples``, ``max_points``, ``evaluator``).

    Returns
    -------
    ContourCount
    """
    return count_contours(problem, *rectangle_params(rects), **kw)


def count_discs(problem: DelayProblem, centres: ArrayLike, radii: ArrayLike,
                **kw) -> ContourCount:
    """Zeros of f in each disc |s - centre| < radius.

    Parameters
    ----------
    problem : DelayProblem
        The characteristic function.
    centres : array_like complex (nd,)
        Disc centres [1/time unit of the delays].
    radii : array_like float
        Radii [1/time unit], broadcast to ``centres``.
    **kw
        Passed to :func:`count_contours`.

    Returns
    -------
    ContourCount
    """
    return count_contours(problem, *disc_params(centres, radii), **kw)


def rouche_scalar(problem: DelayProblem, s0: ArrayLike, rho: ArrayLike) -> np.ndarray:
    """Rouche's theorem with the linear Taylor polynomial: True where exactly one zero is proven.

    The layer's disc test (:func:`stability.certificate.rouche.rouche_disc`) on the data of
    a scalar problem (:func:`stability.certificate.determinant.rouche_data`).

    Parameters
    ----------
    problem : DelayProblem
        A scalar (n = 1) problem.
    s0 : array_like complex
        Disc centres (the approximate roots) [1/time unit of the delays].
    rho : array_like float
        Disc radii [1/time unit], broadcast to ``s0``.

    Returns
    -------
    ndarray bool
        True where the disc is proven to hold exactly one zero.
    """
    s0 = np.atleast_1d(np.asarray(s0, complex))
    rho = np.broadcast_to(np.asarray(rho, float), s0.shape)
    return rouche_disc(*rouche_data(problem, s0, rho), rho)
