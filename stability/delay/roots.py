"""All roots of f(s) = det(sum_i A_i(s) e^(-tau_i s)) in a rectangle, counted and certified.

The solver (:func:`delay_roots`) never returns a silent partial list:

1. **Count.**  N = zeros in the rectangle, by the argument principle on its boundary
   (:mod:`stability.delay.certify`; adaptive phase steps, mpmath where double
   precision cannot decide).  A zero on an edge or a corner makes that count fail at
   the zero: the edge (both edges at a corner) is moved outward by EDGE_MOVES of the
   region's size and counted again; such roots are found inside and reported
   ``on_boundary`` of the requested rectangle (a note names each moved edge).
2. **Subdivide.**  A cell holding two or more zeros is cut in two across its longer
   side (off-centre, so the cut does not fall on a symmetry line such as Im s = 0);
   both halves are counted and must add up to the parent, else the cut passed
   through a zero and is moved.  Cells with no zero are dropped.
3. **Newton.**  A cell holding one zero starts Newton's method (s <- s - f/f', f'/f from
   :mod:`stability.delay.evaluate`) at the zero's position estimated from the
   boundary samples (the first power sum); the iterate must stay in the cell, else the
   cell is cut in two (and counted) again.  Where the double-precision root is limited
   by rounding (error bound relerr/|f'/f| above ROOT_TOL), it is polished: in mpmath
   for a scalar, by mixed-precision refinement for a matrix
   (:meth:`~stability.delay.evaluate.MpFunction.refine`).
4. **Clusters.**  A cell smaller than CLUSTER_SIZE that still holds k >= 2 zeros is
   solved in mpmath at 16k + 40 digits: power sums of the zeros from the trapezoidal
   rule of f'/f on a circle around the cell (doubling the nodes until they agree),
   Newton's identities, the roots of the resulting degree-k polynomial, and Newton
   (with the group's multiplicity) on each.  Only roots that coincide at that
   precision (within GROUP_FACTOR times the spread 10^(-(dps - 12)/k) that the power
   sums' digits allow a k-fold zero) are one root of that multiplicity; all others
   are reported one by one, however close (a cluster of six simple roots is six roots;
   two simple roots 1e-11 apart are two roots).
5. **Certify.**  Every root gets a disc, disjoint from the others' (radius below
   DISC_FRACTION of the distance to the nearest root), inside the region, and, when
   the root is near the imaginary axis, clear of it (radius < |Re s|/2).  For a simple
   root of a scalar problem Rouche's theorem proves one zero in the disc (linear Taylor
   part against a bound of |f''| and the rounding bounds:
   :func:`stability.delay.certify.rouche_scalar`); otherwise, or where that test is not
   conclusive, the argument principle on the disc's boundary (mpmath where double
   precision cannot decide) must count exactly the root's multiplicity.  Roots that no
   disc of their own can certify (closer than the certificates resolve, DISC_MIN) are
   merged with their neighbours into one disc that must hold their total
   multiplicity: a flagged ``cluster`` with its radius and a note.  The sum of the
   multiplicities must equal N; otherwise ``complete`` is False and ``failures`` names
   each sub-rectangle whose count and roots disagree, each with its
   :class:`~stability.status.Status`.
"""
from __future__ import annotations

import inspect
import math
import time
from collections.abc import Sequence

import mpmath
import numpy as np

from ..errors import ParameterError
from ..status import Status
from .certify import MIN_FRACTION, count_discs, count_rectangles, rouche_scalar
from ..certificate.rounding import STEP_RTOL, rounding_bound
from .evaluate import Evaluator, MpFunction, evaluate, residual
from .problem import DelayProblem, check_region
from .result import DelayRoots
from .spectrum import analyse
from .work import check_delay_work, estimate_work

__all__ = ["delay_roots", "estimate_work", "stability_region"]

#: mpmath >= 1.4 takes ascending coefficients (asc=True) and deprecates its old descending
#: default; mpmath 1.3 has no asc and takes descending ones.
_POLYROOTS_ASC = "asc" in inspect.signature(mpmath.polyroots).parameters


def _polyroots(descending, **options):
    """mpmath.polyroots of descending coefficients on mpmath 1.3 and >= 1.4 alike (no warning)."""
    if _POLYROOTS_ASC:
        return mpmath.polyroots(list(descending)[::-1], asc=True, **options)
    return mpmath.polyroots(descending, **options)


CUT = (0.5 + 0.0137, 0.5 - 0.0731, 0.5 + 0.1713, 0.5 - 0.2219)   # cut positions tried in turn
CLUSTER_SIZE = 3e-3        # cells below this diagonal (relative to 1 + |s|) go to the cluster solver
CLUSTER_ABS = 1e-2         # ... and below this diagonal in absolute terms (far from the origin)
MIN_CELL = 1e-11           # a one-zero cell below this size where Newton still fails: failure
NEWTON_STEPS = 60
ROOT_TOL = 1e-12           # relative accuracy a double-precision root must reach, else mpmath
MP_NEWTON_SIZE = 1e-7     # one-zero cells below this size (relative) where double Newton fails: mpmath
POLISH_DPS = 40            # digits of the mpmath polish of ill-conditioned simple roots
GROUP_FACTOR = 100         # cluster zeros within this times their precision-limited spread are one
DISC_FRACTION = 0.4        # disc radius at most this fraction of the distance to the nearest root
DISC_MAX = 1e-3            # and at most this (relative to 1 + |s|)
ROUCHE_SHRINK = (1.0, 1e-2, 1e-4)   # disc radii tried (times the chosen radius) for Rouche's test
DISC_MIN = 1e-15           # radii below this (relative) are not attempted
MERGE_MAX = 1e-6           # uncertified roots closer than this (relative) to a neighbour may be merged
MERGE_ROUNDS = 3           # rounds of merging (each joins every uncertified root to its nearest)
CLUSTER_MIN_RADIUS = 1e-12  # smallest disc (relative) around a merged cluster
AXIS_ROUNDING = 1e-13      # |Re s| below this (relative to 1 + |s|): on the axis within rounding
EDGE_MOVES = (1e-7, 1e-5, 1e-3)   # outward moves (relative to the region size) of an edge through a zero
EDGE_TOUCH = 4 * MIN_FRACTION     # a failed contour point this close (relative to the half diagonal)
                                  # to an edge puts the zero on that edge too (a corner: both move)
BOUNDARY_GROWTH = 1.0            # a root within this many roundings of (1 + |s|) of an edge is on it
MAX_QUAD = 1024            # trapezoidal nodes of the cluster solver at most


def stability_region(problem: DelayProblem,
                     re_min: float = -0.1) -> tuple[float, float, float, float]:
    """A rectangle that holds every root with Re s >= 0 (for a stability verdict).

    From the proven bound R of :attr:`Spectrum.root_bound` (no root with Re s >= 0 and
    |s| > R): (re_min, 1.01 R, -1.01 R, 1.01 R), or from Im s = -1e-3 R up for real
    coefficients (the roots come in conjugate pairs).

    Parameters
    ----------
    problem : DelayProblem
        The characteristic function.
    re_min : float
        Left edge [1/time unit of the delays], < 0.

    Returns
    -------
    tuple of 4 float
        (re_min, re_max, im_min, im_max) [1/time unit].

    Raises
    ------
    ParameterError
        No bound is available (advanced type, a neutral difference operator that is not
        stable, or a spectrum that could not be analysed), or ``re_min >= 0``.
    """
    sp = analyse(problem)
    if sp.root_bound is None:
        raise ParameterError(f"no right half-plane root bound for this {sp.kind} system "
                             f"(essential spectrum sup {sp.essential_sup}); see analyse(problem)")
    if not re_min < 0:
        raise ParameterError(f"re_min {re_min:g} must be < 0")
    R = max(1.01 * sp.root_bound, 1e-3)
    return (float(re_min), R, -1e-3 * R if problem.is_real else -R, R)


def delay_roots(problem: DelayProblem, region: Sequence[float], *,
                force: bool = False) -> DelayRoots:
    """All zeros of f(s) = det(sum_i A_i(s) e^(-tau_i s)) in a rectangle, certified.

    Parameters
    ----------
    problem : DelayProblem
        From :meth:`DelayProblem.from_matrices`, ``from_state_space`` or
        ``from_quasipolynomial``.
    region : sequence of 4 float
        (re_min, re_max, im_min, im_max) [1/time unit].
    force : bool
        Go on even when :func:`estimate_work` expects more than the budget
        (:data:`stability.budget.WORK_BUDGET_S`).

    Returns
    -------
    DelayRoots
        ``complete`` says whether the argument-principle count equals the roots found;
        ``certified`` per root whether its disc was proven to hold exactly its
        multiplicity of zeros; ``failures`` where anything failed.

    Raises
    ------
    ParameterError
        Empty, inverted or non-finite region; f identically zero (a singular matrix).
    WorkBudgetError
        The estimate exceeds the budget and ``force`` is False.
    """
    if not isinstance(problem, DelayProblem):
        raise ParameterError("problem must be a DelayProblem (see DelayProblem.from_matrices)")
    t0 = time.perf_counter()
    region = check_region(region)
    requested = region
    spec = analyse(problem)
    est = estimate_work(problem, region, spec)
    check_delay_work(est, force, region)             # the one budget (stability.budget, priced in .work)
    _check_not_identically_zero(problem, region)
    solver = _Solver(problem, region)
    solver.run()
    region = solver.region              # edges moved outward where one passed through a zero
    roots, mult = solver.roots_array()
    cert = _certify(problem, region, roots, mult, solver.ev)
    roots, mult = cert["roots"], cert["mult"]
    inside = _inside(roots, region)
    found = int(mult[inside].sum()) if roots.size else 0
    failures = list(solver.failures)
    complete = solver.count >= 0 and found == solver.count and not failures
    if solver.count >= 0 and found != solver.count and not failures:
        failures.append({"rectangle": list(region), "count": solver.count, "found": found,
                         "message": "the roots found do not add up to the count",
                         "status": Status.INCOMPLETE})
    res = residual(problem, roots) if roots.size else np.zeros(0)
    return DelayRoots(
        problem=problem, region=region, roots=roots, multiplicities=mult,
        certified=cert["certified"], radius=cert["radius"], sign=cert["sign"],
        certificates=cert["certificate"],
        residuals=res, count=solver.count, complete=bool(complete), failures=failures,
        method=solver.method(), spectrum=spec, notes=solver.notes + cert["notes"],
        requested_region=requested, evaluations=solver.ev_points(),
        seconds=time.perf_counter() - t0, estimate=est,
        on_boundary=_on_boundary(roots, cert["radius"], requested), cluster=mult > 1)


def _on_boundary(z, radius, region):
    """Roots whose certified disc (or rounding, where not certified) meets the rectangle's boundary."""
    if not z.size:
        return np.zeros(0, bool)
    x0, x1, y0, y1 = region
    # distance to the boundary: to the nearest edge inside, to the rectangle outside
    inside = (z.real >= x0) & (z.real <= x1) & (z.imag >= y0) & (z.imag <= y1)
    d_in = np.min(np.abs(np.c_[z.real - x0, x1 - z.real, z.imag - y0, y1 - z.imag]), axis=1)
    dx = np.maximum.reduce([x0 - z.real, z.real - x1, np.zeros(z.size)])
    dy = np.maximum.reduce([y0 - z.imag, z.imag - y1, np.zeros(z.size)])
    d = np.where(inside, d_in, np.hypot(dx, dy))
    tol = np.maximum(np.where(np.isfinite(radius), radius, 0.0),
                     rounding_bound(1 + np.abs(z), BOUNDARY_GROWTH))
    return d <= tol


def _check_not_identically_zero(problem, region):
    """f = 0 at scattered points of the region, even in mpmath: det is identically zero."""
    rng = np.random.default_rng(12345)
    z = (region[0] + (region[1] - region[0]) * rng.random(5)
         + 1j * (region[2] + (region[3] - region[2]) * rng.random(5)))
    v = evaluate(problem, z)
    if np.any(v.relerr < 1.0):
        return
    from .evaluate import evaluate_mp
    w = evaluate_mp(problem, z, 60)
    if not np.any(w.relerr < 1.0):
        raise ParameterError("f(s) = det(sum_i A_i(s) e^(-tau_i s)) is identically zero (a singular "
                             "matrix): it has no isolated roots")


def _inside(z, region):
    return (z.real > region[0]) & (z.real < region[1]) & (z.imag > region[2]) & (z.imag < region[3])


class _Solver:
    """The subdivision tree, Newton in the one-zero cells, mpmath for clusters."""

    def __init__(self, problem, region):
        self.p = problem
        self.region = region
        self.ev = Evaluator(problem)
        self.points = 0
        self.failures = []
        self.found = []            # (root, multiplicity)
        self.count = -1
        self.used_mp_polish = 0
        self.used_cluster = 0
        self.notes = []

    def method(self) -> str:
        """The method used, in words, with the mpmath work if any.

        Returns
        -------
        str
        """
        m = "argument principle + subdivision + Newton (numpy)"
        if self.ev.mp_count or self.used_mp_polish or self.used_cluster:
            m += f"; mpmath: {self.ev.mp_count} contour points, {self.used_mp_polish} polished roots, " \
                 f"{self.used_cluster} clusters"
        return m

    def ev_points(self) -> int:
        """Evaluations of f spent so far [-].

        Returns
        -------
        int
        """
        return int(self.points)

    def _count(self, rects):
        c = count_rectangles(self.p, rects, evaluator=self.ev)
        self.points += int(c.points.sum())
        return c

    def run(self):
        """Count the region, subdivide, run Newton and the cluster solver (steps 1-4 of the module).

        Results go to ``self.found``, ``self.count``, ``self.failures``, ``self.notes`` and
        ``self.region`` (edges through a zero moved outward).
        """
        region = list(self.region)
        size = max(region[1] - region[0], region[3] - region[2])
        if self.p.is_real:
            # real coefficients: real roots lie on an edge along Im s = 0; move it out now
            for e in (2, 3):
                if region[e] == 0.0:
                    region[e] = -EDGE_MOVES[0] * size if e == 2 else EDGE_MOVES[0] * size
                    self.notes.append(f"the edge Im s = 0 holds the real roots (real coefficients); "
                                      f"it was moved outward by {EDGE_MOVES[0] * size:.3g}")
        moves = [0, 0, 0, 0]              # outward moves of each edge so far
        names = ("Re s = re_min", "Re s = re_max", "Im s = im_min", "Im s = im_max")
        for _attempt in range(4 * len(EDGE_MOVES) + 1):
            top = self._count(np.array([region]))
            if top.ok[0] or not np.isfinite(top.where[0]):
                break
            # a zero on (or within rounding of) an edge or a corner: move the edge(s) it
            # lies on outward (both at a corner), say so; the root is then found inside
            # and reported ``on_boundary`` of the requested rectangle
            w = top.where[0]
            dist = np.abs([w.real - region[0], w.real - region[1], w.imag - region[2],
                           w.imag - region[3]])
            half_diag = 0.5 * math.hypot(region[1] - region[0], region[3] - region[2])
            touch = max(dist.min(), EDGE_TOUCH * half_diag)
            edges = [e for e in range(4) if dist[e] <= touch and moves[e] < len(EDGE_MOVES)]
            if not edges:
                break
            for e in edges:
                delta = EDGE_MOVES[moves[e]] * size
                region[e] += -delta if e in (0, 2) else delta
                moves[e] += 1
                self.notes.append(f"a zero lies on or within rounding of the region's "
                                  f"{'corner' if len(edges) > 1 else 'edge'} near s = "
                                  f"{w.real:.10g}{w.imag:+.10g}j; the edge {names[e]} was moved "
                                  f"outward by {delta:.3g}")
        self.region = tuple(region)
        if not top.ok[0]:
            self.failures.append({"rectangle": list(self.region), "count": None, "found": None,
                                  "message": "count on the region's boundary failed: "
                                             + top.message[0], "status": Status.COUNT_FAILED})
            return
        self.count = int(top.count[0])
        cells = np.array([self.region], float)
        counts = top.count.copy()
        moments = top.moments.copy()
        centres, scales = top.centre.copy(), top.scale.copy()
        while cells.shape[0]:
            nz = counts > 0
            cells, counts, moments, centres, scales = (cells[nz], counts[nz], moments[nz],
                                                       centres[nz], scales[nz])
            if not cells.shape[0]:
                break
            diag = np.hypot(cells[:, 1] - cells[:, 0], cells[:, 3] - cells[:, 2])
            size_rel = diag / np.minimum(1 + np.abs(centres), CLUSTER_ABS / CLUSTER_SIZE)
            one = counts == 1
            clus = (counts >= 2) & (size_rel <= CLUSTER_SIZE)
            split2 = (counts >= 2) & ~clus
            new = []
            if np.any(one):
                ok = self._newton_cells(cells[one], centres[one] + scales[one] * moments[one, 1])
                retry = cells[one][~ok]
                tiny = np.hypot(retry[:, 1] - retry[:, 0], retry[:, 3] - retry[:, 2]) <= \
                    MIN_CELL * (1 + np.abs(0.5 * (retry[:, 0] + retry[:, 1])
                                           + 0.5j * (retry[:, 2] + retry[:, 3])))
                for r in retry[tiny]:
                    self.failures.append({"rectangle": r.tolist(), "count": 1, "found": 0,
                                          "message": "Newton's method did not converge in this cell",
                                          "status": Status.NOT_CONVERGED})
                if np.any(~tiny):
                    r2 = retry[~tiny]
                    new.append((_halves(r2, CUT[0]), np.ones(r2.shape[0], int), r2))
            for i in np.flatnonzero(clus):
                mean = centres[i] + scales[i] * moments[i, 1] / counts[i]
                if not self._cluster(cells[i], int(counts[i]), mean):
                    # split further unless hopeless
                    if size_rel[i] > MIN_CELL:
                        new.append((_halves(cells[i:i + 1], CUT[0]), counts[i:i + 1], cells[i:i + 1]))
                    else:
                        self.failures.append({"rectangle": cells[i].tolist(), "count": int(counts[i]),
                                              "found": 0, "message": "cluster solver failed",
                                              "status": Status.NOT_CONVERGED})
            if np.any(split2):
                new.append((_halves(cells[split2], CUT[0]), counts[split2], cells[split2]))
            cells, counts, moments, centres, scales = self._count_children(new)

    def _count_children(self, new):
        """Count the children of this level's cuts; cuts through a zero are moved."""
        out = []
        for item in new:
            kids, pc, parents = item
            c = self._count(kids)
            npar = parents.shape[0]
            kc = c.count.reshape(npar, 2)
            kok = c.ok.reshape(npar, 2).all(axis=1)
            good = kok & (kc.sum(axis=1) == pc)
            idx = np.repeat(good, 2)
            out.append((kids[idx], c.count[idx], c.moments[idx], c.centre[idx], c.scale[idx]))
            bad = np.flatnonzero(~good)
            for b in bad:
                done = False
                for frac in CUT[1:]:
                    k2 = _halves(parents[b:b + 1], frac)
                    c2 = self._count(k2)
                    if c2.ok.all() and c2.count.sum() == pc[b]:
                        out.append((k2, c2.count, c2.moments, c2.centre, c2.scale))
                        done = True
                        break
                if not done:
                    msg = next((m for m in c.message[2 * b:2 * b + 2] if m), "")
                    self.failures.append({"rectangle": parents[b].tolist(), "count": int(pc[b]),
                                          "found": None, "message": "no cut of this rectangle could be "
                                          "counted: " + (msg or "halves do not add up"),
                                          "status": Status.COUNT_FAILED})
        if not out:
            return (np.zeros((0, 4)), np.zeros(0, int), np.zeros((0, 8), complex), np.zeros(0, complex),
                    np.zeros(0))
        return tuple(np.concatenate([o[k] for o in out]) for k in range(5))

    def _newton_cells(self, cells, start):
        """Newton in each one-zero cell; returns bool (root found inside the cell)."""
        cx = 0.5 * (cells[:, 0] + cells[:, 1]) + 0.5j * (cells[:, 2] + cells[:, 3])
        diag = np.hypot(cells[:, 1] - cells[:, 0], cells[:, 3] - cells[:, 2])
        s = np.where(np.isfinite(start), start, cx)
        s = np.clip(s.real, cells[:, 0], cells[:, 1]) + 1j * np.clip(s.imag, cells[:, 2], cells[:, 3])
        active = np.ones(s.size, bool)
        conv = np.zeros(s.size, bool)
        errb = np.full(s.size, np.inf)
        for _ in range(NEWTON_STEPS):
            idx = np.flatnonzero(active)
            if not idx.size:
                break
            v = evaluate(self.p, s[idx])
            self.points += idx.size
            with np.errstate(divide="ignore", invalid="ignore"):
                step = 1.0 / v.dlog
                eb = v.relerr / np.abs(v.dlog)        # rounding-limited accuracy of the root
            step = np.where(np.isfinite(step), step, 0.0)
            big = np.abs(step) > 0.5 * diag[idx]
            step = np.where(big, step * 0.5 * diag[idx] / np.maximum(np.abs(step), 1e-300), step)
            s[idx] = s[idx] - step
            done = (np.abs(step) <= STEP_RTOL * (1 + np.abs(s[idx]))) | \
                   ((np.abs(step) <= 1e-3 * eb) & ~big) | (v.logabs == -np.inf)
            errb[idx] = np.where(np.isfinite(eb), eb, 0.0)
            outside = ((s[idx].real < cells[idx, 0] - diag[idx]) | (s[idx].real > cells[idx, 1] + diag[idx])
                       | (s[idx].imag < cells[idx, 2] - diag[idx])
                       | (s[idx].imag > cells[idx, 3] + diag[idx]))
            conv[idx[done]] = True
            active[idx[done | outside]] = False
        # one more Newton step's worth: accept only roots in the cell
        inside = ((s.real >= cells[:, 0]) & (s.real <= cells[:, 1]) & (s.imag >= cells[:, 2])
                  & (s.imag <= cells[:, 3]))
        ok = conv & inside
        for j in np.flatnonzero(ok):
            z = s[j]
            if errb[j] > ROOT_TOL * (1 + abs(z)):
                z2 = self._polish(z, 1)
                if z2 is None or not (cells[j, 0] <= z2.real <= cells[j, 1]
                                      and cells[j, 2] <= z2.imag <= cells[j, 3]):
                    ok[j] = False
                    continue
                z = z2
            self.found.append((complex(z), 1))
        # small cells where double precision cannot settle the iterate: Newton in mpmath
        small = ~ok & (diag <= MP_NEWTON_SIZE * (1 + np.abs(cx)))
        for j in np.flatnonzero(small):
            for dps in (POLISH_DPS, 2 * POLISH_DPS):
                z2 = self._polish(cx[j], 1, dps)
                if z2 is not None and (cells[j, 0] <= z2.real <= cells[j, 1]
                                       and cells[j, 2] <= z2.imag <= cells[j, 3]):
                    self.found.append((z2, 1))
                    ok[j] = True
                    break
        return ok

    def _polish(self, z, m, dps=POLISH_DPS):
        """The root near ``z`` at ``dps`` digits (None when that fails), rounded to complex.

        Simple roots of a matrix problem by mixed-precision refinement
        (:meth:`MpFunction.refine`: residuals at ``dps`` digits, O(n^3) double solves),
        the others by Newton's method in mpmath.
        """
        self.used_mp_polish += 1
        fun = self.ev.function(dps)
        if self.p.n > 1 and m == 1:
            r, step = fun.refine(z)
            if step <= 10.0 ** (-dps // 2) * (1 + abs(complex(r))):
                return complex(r)
        r, step = fun.newton(z, m)
        if not (step <= 10.0 ** (-dps // 2) * (1 + abs(complex(r)))):
            return None
        return complex(r)

    def _cluster(self, cell, k, mean=None) -> bool:
        """Solve a small cell holding k >= 2 zeros in mpmath; True when all k were found.

        The circle is centred on the zeros' mean (from the cell's boundary samples) when
        that lies in the cell: the trapezoidal rule then converges fastest.
        """
        self.used_cluster += 1
        c = 0.5 * (cell[0] + cell[1]) + 0.5j * (cell[2] + cell[3])
        if mean is not None and np.isfinite(mean) and (cell[0] < mean.real < cell[1]
                                                       and cell[2] < mean.imag < cell[3]):
            c = complex(mean)
        R = 0.6 * math.hypot(cell[1] - cell[0], cell[3] - cell[2])
        disc = count_discs(self.p, [c], [R], evaluator=self.ev)
        self.points += int(disc.points.sum())
        if not disc.ok[0]:
            return False
        kc = int(disc.count[0])
        dps = min(16 * kc + 40, 240)
        fun = MpFunction(self.p, dps)
        with mpmath.workdps(dps):
            cm = mpmath.mpc(c)
            Rm = mpmath.mpf(R)
            prev = None
            nq = 32
            sums = None
            tol = mpmath.mpf(10) ** (-(dps - 12))
            while nq <= MAX_QUAD:
                w = [mpmath.expjpi(mpmath.mpf(2 * j) / nq) for j in range(nq)]
                vals = []
                for wj in w:
                    _, dl, _ = fun.f_dlog(cm + Rm * wj)
                    vals.append(dl)
                self.points += nq
                sums = [mpmath.fsum(Rm * vals[j] * w[j] ** (p + 1) for j in range(nq)) / nq
                        for p in range(kc + 1)]
                # geometric convergence: the error at nq is about (difference to nq/2)^2
                if prev is not None and max(abs(a - b) for a, b in zip(sums, prev)) ** 2 < tol:
                    break
                prev = sums
                nq *= 2
            else:
                return False
            if abs(sums[0] - kc) > 1e-6:
                return False
            # Newton's identities: e_1..e_k from the power sums p_1..p_k
            e = [mpmath.mpf(1)]
            for m in range(1, kc + 1):
                e.append(mpmath.fsum((-1) ** (i - 1) * e[m - i] * sums[i] for i in range(1, m + 1)) / m)
            coeffs = [(-1) ** i * e[i] for i in range(kc + 1)]      # u^k - e1 u^(k-1) + ...
            try:
                u = _polyroots(coeffs, maxsteps=400, extraprec=4 * dps)
            except mpmath.libmp.libhyper.NoConvergence:
                return False
            # group only the roots that coincide at this precision: the power sums carry
            # about dps - 12 digits, which spread a k-fold zero over ~10^(-(dps - 12)/k) in u
            # (a cluster of simple zeros that far apart is left to the certificate,
            # which merges the zeros it cannot separate, saying so)
            tol_u = GROUP_FACTOR * mpmath.mpf(10) ** (-mpmath.mpf(dps - 12) / kc)
            groups = []
            for ui in u:
                for g in groups:
                    if abs(ui - g[0]) <= tol_u:
                        g.append(ui)
                        break
                else:
                    groups.append([ui])
            out = []
            for g in groups:
                m = len(g)
                z0 = cm + Rm * mpmath.fsum(g) / m
                if m == 1 and self.p.n > 1:          # simple root of a matrix: mixed precision
                    r, step = fun.refine(complex(z0))
                else:
                    r, step = fun.newton(z0, m, steps=40)
                if not (step <= 10.0 ** (-dps // 2) * (1 + abs(complex(r)))):
                    r = z0
                out.append((r, m))
            # merge again after polishing: only iterates that reached the same zero
            final = []
            for r, m in out:
                for f in final:
                    if abs(r - f[0]) <= tol_u * Rm:
                        f[1] += m
                        break
                else:
                    final.append([r, m])
        kept = [(complex(r), m) for r, m in final
                if cell[0] <= complex(r).real <= cell[1] and cell[2] <= complex(r).imag <= cell[3]]
        if sum(m for _, m in kept) != k:
            return False
        self.found.extend(kept)
        return True

    def roots_array(self):
        """The roots found, sorted by decreasing Re s, with their multiplicities.

        Imaginary parts below 1e-20 relative (real coefficients) and real parts below
        1e-30 relative are set to zero: mpmath polishing leaves such dust.

        Returns
        -------
        roots : ndarray complex
            [1/time unit of the delays].
        multiplicities : ndarray int
        """
        if not self.found:
            return np.zeros(0, complex), np.zeros(0, int)
        z = np.array([r for r, _ in self.found])
        if self.p.is_real:      # mpmath leaves |Im| ~ 1e-30 on real roots: they are real
            z = np.where(np.abs(z.imag) <= 1e-20 * (1 + np.abs(z)), z.real + 0j, z)
        # |Re s| ~ 1e-70 from a polish at 100+ digits is Re s = 0 as far as a double can say
        z = np.where(np.abs(z.real) <= 1e-30 * (1 + np.abs(z)), 1j * z.imag, z)
        m = np.array([k for _, k in self.found])
        order = np.lexsort((z.imag, -z.real))
        return z[order], m[order]


def _halves(cells, frac):
    """Cut each cell across its longer side at ``frac`` of that side."""
    out = []
    for x0, x1, y0, y1 in cells:
        if (x1 - x0) >= (y1 - y0):
            xm = x0 + frac * (x1 - x0)
            out += [(x0, xm, y0, y1), (xm, x1, y0, y1)]
        else:
            ym = y0 + frac * (y1 - y0)
            out += [(x0, x1, y0, ym), (x0, x1, ym, y1)]
    return np.array(out, float).reshape(-1, 4)


def _certify(problem, region, roots, mult, ev):
    """Per-root discs proven to hold exactly the multiplicity; unseparable zeros merged.

    Each root first gets its own disc (Rouche for simple roots of a scalar problem, else
    the argument principle).  Roots left uncertified with a neighbour closer than
    MERGE_MAX (relative) are merged, a few at a time, into one disc around their mean
    that must hold exactly their total multiplicity: a *cluster* (reported with that
    multiplicity and radius, and a note): zeros are merged only where no certificate
    could separate them.
    """
    roots = np.asarray(roots, complex)
    mult = np.asarray(mult, int)
    notes = []
    cert = _discs(problem, region, roots, mult, ev)
    for _round in range(MERGE_ROUNDS):
        bad = np.flatnonzero(~cert["certified"])
        if not bad.size or roots.size < 2:
            break
        scale = 1 + np.abs(roots)
        parent = np.arange(roots.size)

        def find(i):
            """Union-find representative of root ``i``.

            Parameters
            ----------
            i : int
                Index of a root.

            Returns
            -------
            int
            """
            while parent[i] != i:
                parent[i] = parent[parent[i]]
                i = parent[i]
            return i
        for i in bad:
            d = np.abs(roots - roots[i])
            d[i] = np.inf
            j = int(np.argmin(d))
            if d[j] <= MERGE_MAX * scale[i]:
                parent[find(i)] = find(j)
        comps = {}
        for i in range(roots.size):
            comps.setdefault(find(i), []).append(i)
        groups = [np.array(g) for g in comps.values() if len(g) > 1]
        if not groups:
            break
        centres, radii, keep = [], [], []
        for g in groups:
            w = mult[g]
            c = complex(np.sum(w * roots[g]) / w.sum())
            spread = float(np.max(np.abs(roots[g] - c)))
            others = np.setdiff1d(np.arange(roots.size), g)
            near = float(np.min(np.abs(roots[others] - c))) if others.size else np.inf
            edge = min(c.real - region[0], region[1] - c.real, c.imag - region[2], region[3] - c.imag)
            rho = min(max(4 * spread, CLUSTER_MIN_RADIUS * (1 + abs(c))), DISC_FRACTION * near,
                      0.5 * edge)
            if rho > 1.5 * spread and rho > 0:
                centres.append(c)
                radii.append(rho)
                keep.append(g)
        if not keep:
            break
        cc = count_discs(problem, centres, radii, evaluator=ev)
        merged = [(g, c, r) for g, c, r, ok, k in zip(keep, centres, radii, cc.ok, cc.count)
                  if ok and k == mult[g].sum()]
        if not merged:
            break
        drop = np.concatenate([g for g, _, _ in merged])
        rest = np.setdiff1d(np.arange(roots.size), drop)
        for g, c, r in merged:
            notes.append(f"{int(mult[g].sum())} zeros within {r:.3g} of s = {c.real:.12g}"
                         f"{c.imag:+.12g}j could not be separated by a certificate: reported as one "
                         f"cluster of multiplicity {int(mult[g].sum())}")
        roots = np.concatenate([roots[rest], [c for _, c, _ in merged]])
        mult = np.concatenate([mult[rest], [int(mult[g].sum()) for g, _, _ in merged]])
        add = {"certified": np.ones(len(merged), bool), "radius": np.array([r for _, _, r in merged]),
               "certificate": np.array(["argument principle (cluster)"] * len(merged), dtype=object)}
        cert = {k: np.concatenate([cert[k][rest], add[k]]) for k in add}
    order = np.lexsort((roots.imag, -roots.real))
    roots, mult = roots[order], mult[order]
    cert = {k: v[order] for k, v in cert.items()}
    scale = 1 + np.abs(roots)
    on_axis = np.abs(roots.real) <= AXIS_ROUNDING * scale
    rad = np.where(cert["certified"], cert["radius"], np.inf)
    sign = np.sign(roots.real).astype(int)
    sign = np.where(on_axis | ~cert["certified"] | (np.abs(roots.real) <= rad), 0, sign)
    return {"roots": roots, "mult": mult, "certified": cert["certified"],
            "radius": np.where(cert["certified"], cert["radius"], np.nan),
            "certificate": cert["certificate"], "sign": sign, "notes": notes}


def _nearest(z):
    """Distance from each point to its nearest other point (inf for a single point)."""
    near = np.full(z.size, np.inf)
    for i in range(0, z.size, 512):             # blocks: memory 512 x size
        d = np.abs(z[i:i + 512, None] - z[None, :])
        d[np.arange(d.shape[0]), i + np.arange(d.shape[0])] = np.inf
        near[i:i + 512] = d.min(axis=1)
    return near


def _discs(problem, region, roots, mult, ev):
    """One disc per root, proven (Rouche or the argument principle) to hold its multiplicity."""
    nr = roots.size
    out = {"certified": np.zeros(nr, bool), "radius": np.full(nr, np.nan),
           "certificate": np.array([""] * nr, dtype=object)}
    if nr == 0:
        return out
    scale = 1 + np.abs(roots)
    near = _nearest(roots)
    edge = np.min(np.abs(np.c_[roots.real - region[0], region[1] - roots.real,
                               roots.imag - region[2], region[3] - roots.imag]), axis=1)
    rho = np.minimum.reduce([DISC_FRACTION * near, 0.5 * edge, DISC_MAX * scale])
    on_axis = np.abs(roots.real) <= AXIS_ROUNDING * scale
    near_axis = (np.abs(roots.real) < rho / 0.5) & ~on_axis
    rho = np.where(near_axis, np.minimum(rho, 0.5 * np.abs(roots.real)), rho)
    ok = rho > DISC_MIN * scale
    cert = np.zeros(nr, bool)
    how = np.array([""] * nr, dtype=object)
    if problem.n == 1:
        # scalar, simple roots: Rouche's theorem (a proof with rounding bounds) first
        simple = np.flatnonzero(ok & (mult == 1))
        for shrink in ROUCHE_SHRINK:         # a smaller disc makes the f'' term smaller
            if not simple.size:
                break
            r_try = rho[simple] * shrink
            proven = rouche_scalar(problem, roots[simple], r_try) & (r_try > DISC_MIN * scale[simple])
            rho[simple[proven]] = r_try[proven]
            cert[simple[proven]] = True
            how[simple[proven]] = "rouche"
            simple = simple[~proven]
    idx = np.flatnonzero(ok & ~cert)
    for attempt in range(2):
        if not idx.size:
            break
        c = count_discs(problem, roots[idx], rho[idx], evaluator=ev)
        good = c.ok & (c.count == mult[idx])
        cert[idx[good]] = True
        how[idx[good]] = "argument principle"
        idx = idx[~good]
        rho[idx] *= 0.1
        idx = idx[rho[idx] > DISC_MIN * scale[idx]]
    out["certified"] = cert
    out["certificate"] = how
    out["radius"] = rho
    return out
