"""Certified roots of any linear delay system (issue 14).

    from stability.delay import DelayProblem, delay_roots
    p = DelayProblem.from_quasipolynomial([[0, 1], [1, 0]], [0, 1])     # s + e^(-s)
    r = delay_roots(p, (-10, 2, -50, 50))
    r.roots, r.multiplicities, r.certified, r.radius, r.count, r.complete, r.is_stable
    r.status, r.on_boundary, r.cluster, r.check()       # the vocabulary of stability.status

Modules: :mod:`.problem` (input forms), :mod:`.evaluate` (f, f'/f, rounding bounds, the
double/mpmath :class:`~.evaluate.Evaluator`: the certificate layer's
:mod:`stability.certificate.determinant`), :mod:`.spectrum` (retarded / neutral,
asymptotes), :mod:`.certify` (argument-principle counts and Rouche discs on the layer's
:mod:`~stability.certificate.argument` and :mod:`~stability.certificate.rouche`),
:mod:`.roots` (the solver), :mod:`.result` (:class:`DelayRoots`).
"""
from .certify import count_discs, count_rectangles
from .evaluate import Evaluator, evaluate, evaluate_mp
from .problem import DelayProblem, check_region
from .result import DelayRoots
from .roots import delay_roots, estimate_work, stability_region
from .spectrum import Spectrum, analyse

__all__ = ["DelayProblem", "DelayRoots", "Evaluator", "Spectrum", "analyse", "check_region",
           "count_discs", "count_rectangles", "delay_roots", "estimate_work", "evaluate",
           "evaluate_mp", "stability_region"]
