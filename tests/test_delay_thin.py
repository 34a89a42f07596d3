"""Thin rectangles around close root pairs: the argument principle must not step over them.

A close pair of zeros near the middle of a long contour segment turns arg f by ~2*pi
between two samples (invisible to the wrapped phase step), and f'/f at the segment's two
ends is ~ +-2j/(half the segment), which cancels in the trapezoidal prediction.  Before
the fix the symmetric two-rib tyre's pair near s = 5j was counted as 0 zeros ("complete")
in rectangles |Re s| < 1e-4.

References: the several-track structured solver (``find_roots``'s matrix structure, an independent path:
per-strip chain roots, not the general determinant engine) and mpmath polynomial roots of
the stored coefficients.
"""
from __future__ import annotations

import mpmath
import numpy as np
import pytest

from stability.delay import DelayProblem, delay_roots
from stability.tracks import two_rib_tyre
from stability.roots import find_roots
from stability.tracks_roots import delay_problem


@pytest.fixture(scope="module")
def tyre():
    """The two-rib tyre's problem at 100 km/h and its strip-5 roots from the structured solver."""
    m = two_rib_tyre()
    ref = np.sort_complex(find_roots(m, [100.0], 5).chain[0, 5])
    return delay_problem(m, 100.0), ref


def _match(found, ref, tol):
    f = np.sort_complex(np.asarray(found))
    assert f.size == ref.size
    assert np.max(np.abs(f - np.sort_complex(ref))) <= tol


@pytest.mark.parametrize("half_width", [1e-3, 1e-4, 1e-5])
def test_two_rib_pair_in_thin_rectangles(tyre, half_width):
    """Both roots (|Re s| < 4e-6, 3.4e-6 apart) are inside |Re s| < half_width."""
    p, ref = tyre
    assert ref.size == 2 and np.all(np.abs(ref.real) < 4e-6)
    r = delay_roots(p, (-half_width, half_width, 4.5, 5.5))
    assert r.count == 2 and r.complete
    assert np.all(r.multiplicities == 1) and np.all(r.certified)
    _match(r.roots, ref, 1e-10)


def test_two_rib_rectangle_just_around_the_pair(tyre):
    """Re s within 1e-6 of the pair (5.4e-6 wide), 0.2 high (not a cluster cell: subdivided)."""
    p, ref = tyre
    x0, x1 = ref.real.min() - 1e-6, ref.real.max() + 1e-6
    r = delay_roots(p, (x0, x1, 4.9, 5.1))
    assert r.count == 2 and r.complete
    _match(r.roots, ref, 1e-10)


def test_two_rib_thin_rectangle_holding_one_of_the_pair(tyre):
    """|Re s| < 1e-6 holds only the root with Re s = 2.8e-7 (the other has Re s = -3.1e-6)."""
    p, ref = tyre
    r = delay_roots(p, (-1e-6, 1e-6, 4.5, 5.5))
    inside = ref[np.abs(ref.real) < 1e-6]
    assert inside.size == 1
    assert r.count == 1 and r.complete
    _match(r.roots, inside, 1e-10)


def test_scalar_pair_near_long_thin_rectangle_edge():
    """Q(s) (1 + e^(-s)/2), Q with the roots 0.25 + 3.3j and 0.25 + 1e-6 + 3.3j (and their
    conjugates); the rectangle is 1e-3 wide and 9.9 high, its right edge 2e-5 from the pair
    (before the fix: count 1, complete).  1 + e^(-s)/2 has no zero with Re s > -0.69."""
    zs = [0.25 + 3.3j, 0.25 + 1e-6 + 3.3j]
    Q = np.real(np.poly(zs + [z.conjugate() for z in zs]))[::-1]
    p = DelayProblem.from_quasipolynomial(np.vstack([Q, 0.5 * Q]), [0.0, 1.0])
    with mpmath.workdps(50):          # the stored (rounded) polynomial's roots
        ref = np.array([complex(z) for z in mpmath.polyroots(list(Q[::-1]), maxsteps=200,
                                                              extraprec=200)])
    ref = ref[ref.imag > 0]
    assert np.max(np.abs(np.sort_complex(ref) - np.sort_complex(zs))) < 1e-8
    r = delay_roots(p, (0.25 - 1e-3 + 2e-5, 0.25 + 2e-5, 0.1, 10.0))
    assert r.count == 2 and r.complete and np.all(r.certified)
    _match(r.roots, ref, 1e-12)
