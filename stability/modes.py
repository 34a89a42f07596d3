"""The mode of a root in numbers and in words (:theory:`tracks`).

At a root s of several tracks, v with M(s) v = e^(2*pi*s) v, normalised v_1 = 1: |v_i| is the
amplitude of track i's polygon against track 1's, arg v_i [deg] its circumferential shift.  0 is
one radial polygon across the tread (or the axle), 180 staggered by half a wavelength, and
anything between puts the spots at an angle across the tread: diagonal wear.  One track has no
other to compare with: its mode is "one track".
"""
from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["mode_of", "mode_label", "mode_text", "round_phase", "spot_words", "MODE_ALIGNED_DEG",
           "MODE_ALONE", "PHASE_ROUND_DEG"]


def mode_of(v: ArrayLike) -> dict:
    """Amplitude ratios and phases [deg] of a mode v (v_1 = 1), track 1 first.

    Parameters
    ----------
    v : array_like complex (m,)
        The mode, normalised v_1 = 1.

    Returns
    -------
    dict
        ``ratio`` (|v_i|), ``phase_deg`` (arg v_i in (-180, 180]) and ``label`` (words).
    """
    v = np.asarray(v, dtype=complex)
    if v.size == 1:
        return {"ratio": [1.0], "phase_deg": [0.0], "label": "one track"}
    ratio = [float(x) for x in np.abs(v)]
    phase = [_clean_phase(x) for x in np.degrees(np.angle(v))]
    return {"ratio": ratio, "phase_deg": phase, "label": mode_label(phase, ratio)}


PHASE_ROUND_DEG = 1e-6       # phases this close to 0 or 180 deg are that (rounding of the mode)


def _clean_phase(p: float) -> float:
    """A phase [deg] in (-180, 180], rounding noise at 0 and 180 removed (no -0.0, no -180.0)."""
    p = float(p)
    if abs(p) < PHASE_ROUND_DEG:
        return 0.0
    if abs(abs(p) - 180.0) < PHASE_ROUND_DEG:
        return 180.0
    return p


MODE_ALIGNED_DEG = 10.0      # |phase| below this: one radial polygon across the tread (aligned)
MODE_ALONE = 1e-2            # amplitudes below this fraction of the largest: that track barely moves


def mode_label(phase_deg, ratio=None) -> str:
    """The mode in words: aligned (~0 deg), staggered (~180 deg) or diagonal at an angle.

    Parameters
    ----------
    phase_deg : sequence of float
        Phase of each track against track 1 [deg] (track 1 first, 0).
    ratio : sequence of float, optional
        Amplitude of each track against track 1; where only one track's amplitude is
        above MODE_ALONE of the largest, the mode is "track i alone" (decoupled tracks).

    Returns
    -------
    str
        "aligned", "staggered" or "diagonal (x deg)" with the largest phase of the
        other tracks (those moving at least MODE_ALONE of the largest), each judged within
        MODE_ALIGNED_DEG (10 deg); or "track i alone".
    """
    ph = [((p + 180.0) % 360.0) - 180.0 for p in list(phase_deg)[1:]]
    if ratio is not None:
        big = [i for i, q in enumerate(ratio) if q >= MODE_ALONE * max(ratio)]
        if len(big) == 1:                # one track carries the mode, the others barely move
            return f"track {big[0] + 1} alone"
        if 0 in big:                     # tracks that barely move have no phase to speak of
            ph = [p for i, p in enumerate(ph, start=1) if i in big] or ph
    if all(abs(p) < MODE_ALIGNED_DEG for p in ph):
        return "aligned"
    if all(abs(abs(p) - 180.0) < MODE_ALIGNED_DEG for p in ph):
        return "staggered"
    worst = max(ph, key=abs)
    return f"diagonal ({worst:+.0f} deg)"


def mode_text(mode: dict) -> str:
    """A mode in words and numbers, for tables: "staggered: 1 at 180.0" (tracks 2..m).

    Phases are shown to 0.1 deg in (-180, 180]: a phase that rounds to 180.0 is +180.0 (never
    -180.0), one that rounds to 0.0 is 0.0 (never -0.0).

    Parameters
    ----------
    mode : dict
        ``ratio``, ``phase_deg`` (track 1 first) and ``label``, as :func:`mode_of` gives.

    Returns
    -------
    str
    """
    def phase(p):
        q = round_phase(p, 1)
        return f"{q:+.1f}" if q not in (0.0, 180.0) else f"{q:.1f}"

    rest = ", ".join(f"{q:.3g} at {phase(p)}" for q, p in zip(mode["ratio"][1:], mode["phase_deg"][1:]))
    return f"{mode['label']}: {rest}" if rest else mode["label"]


def round_phase(p: float, ndigits: int) -> float:
    """A phase [deg] rounded for a table: to ``ndigits`` decimals, in (-180, 180], no -0.0.

    A phase that rounds to -180 is +180, so a branch's phase does not flip sign from row to
    row on rounding.

    Parameters
    ----------
    p : float
        Phase [deg], any value.
    ndigits : int
        Decimals kept.

    Returns
    -------
    float
        The rounded phase [deg].
    """
    q = round(float(p), ndigits)
    q -= 360.0 * math.ceil((q - 180.0) / 360.0)
    return q + 0.0


def spot_words(k: int) -> str:
    """"1 spot", "5 spots": a spot number in words.

    Parameters
    ----------
    k : int
        Spot number [-].

    Returns
    -------
    str
    """
    return f"{k} spot" if k == 1 else f"{k} spots"
