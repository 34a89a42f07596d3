"""Forcing numerical failures in tests, at one clearly named place each.

The failure paths (an uncertifiable root, a completeness count that disagrees) cannot
be reached with honest input on demand, so the tests replace one function of the
package for the duration of one test.  ``replace_everywhere`` rebinds every
module-level name in the ``stability`` package that refers to the function, so that
the forcing holds wherever the internals import it from.
"""
from __future__ import annotations

import sys


def replace_everywhere(monkeypatch, original, replacement) -> int:
    """Rebind every ``stability.*`` module attribute that is ``original``; return how many."""
    n = 0
    for name, mod in list(sys.modules.items()):
        if mod is None or not (name == "stability" or name.startswith("stability.")):
            continue
        for attr, value in list(vars(mod).items()):
            if value is original:
                monkeypatch.setattr(mod, attr, replacement)
                n += 1
    assert n, f"{original!r} is bound nowhere in the stability package"
    return n


def force_krawczyk_failure(monkeypatch) -> None:
    """FORCES THE FAILURE: the interval Krawczyk test (stability.certify.krawczyk_mp)
    answers 'not proven' (False, radius 0.0) for every root it is asked about."""
    from stability import certify

    replace_everywhere(monkeypatch, certify.krawczyk_mp, lambda *args, **kw: (False, 0.0))


def force_completeness_miscount(monkeypatch, extra: int = 2) -> None:
    """FORCES THE FAILURE: both completeness proofs claim more zeros than there are roots.

    The strip proof (stability.wearloop.strips.strip_counts) reports one extra zero in the
    strip around Im s = 1, every argument-principle count (its contour fallback,
    stability.wearloop.contour.count_zeros) ``extra`` more zeros, and the general solver that the
    wear-loop solver falls back on (stability.delay.delay_roots) ``extra`` more zeros than
    it found, so that none can equal the number of roots listed.
    """
    import dataclasses

    from stability import delay
    from stability.wearloop import contour, strips

    original_general = delay.delay_roots

    def general_miscount(*args, **kw):
        res = original_general(*args, **kw)
        return dataclasses.replace(res, count=res.count + extra, complete=False)

    replace_everywhere(monkeypatch, original_general, general_miscount)

    original_contour = contour.count_zeros

    def contour_miscount(*args, **kw):
        res = original_contour(*args, **kw)
        res.count = res.count + extra
        return res

    replace_everywhere(monkeypatch, original_contour, contour_miscount)
    original_strips = strips.strip_counts

    def strip_miscount(*args, **kw):
        res = original_strips(*args, **kw)
        res.count = res.count.copy()
        res.count[:, 1] += 1
        return res

    replace_everywhere(monkeypatch, original_strips, strip_miscount)
