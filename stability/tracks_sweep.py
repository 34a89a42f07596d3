"""Parameter populations of several-track models (:theory:`tracks`) for :func:`design_sweep`.

:func:`stability.population.design_sweep` hands a chunk of parameter sets of a several-track
model here: each set's bands come from :func:`stability.sweep.stability_map` itself (the
same closed-form band edges per branch, peaks and completeness checks as ``stability-map``;
unequal radii through :mod:`stability.tracks_unequal`), so the sweep and the map cannot
disagree.  The rows (:func:`track_band_dtype`) are those of one track (``BAND_DTYPE``: k, edges,
peak growth, the root's kind in ``branch``: "branch j", "off-chain" or "real") plus the eigen-branch
``branch_index`` (0: off-chain), the mode at the peak (``mode`` in words, ``ratio`` and ``phase_deg``
per track, track 1 first) and, under the combined law, each law's share; real (k = 0) bands
included, as in the map.
"""
from __future__ import annotations

import math

import numpy as np

__all__ = ["evaluate_track_chunk", "check_track_values", "track_band_dtype"]


def track_band_dtype(m: int) -> np.dtype:
    """The band record of a several-track sweep: ``BAND_DTYPE`` plus branch, mode and law shares.

    Parameters
    ----------
    m : int
        Number of tracks.

    Returns
    -------
    np.dtype
        ``BAND_DTYPE``'s fields, then ``branch_index`` (i4, 0: off-chain), ``mode`` (U24, the
        words), ``ratio`` and ``phase_deg`` [deg] (f8, (m,), track 1 first), ``veen_share`` and
        ``sueoka_share`` [-] (NaN unless the combined law applies).
    """
    from .population import BAND_DTYPE
    return np.dtype(BAND_DTYPE.descr + [("branch_index", "i4"), ("mode", "U24"), ("ratio", "f8", (m,)),
                                        ("phase_deg", "f8", (m,)), ("veen_share", "f8"),
                                        ("sueoka_share", "f8")])


def check_track_values(model, names: tuple, values: np.ndarray) -> None:
    """Validate every sampled value of a several-track model before any work.

    Parameters
    ----------
    model : TracksModel
        The reference model.
    names : tuple of str
        The varied parameters (keys of ``replace``).
    values : np.ndarray (n, len(names))
        Their values [unit of each parameter].

    Raises
    ------
    ParameterError
        For a value outside its parameter's allowed range (the model's own refusal).
    """
    for i in range(values.shape[0]):
        _ = model.replace(**{nm: float(values[i, j]) for j, nm in enumerate(names)}).kappa   # its bound too


def evaluate_track_chunk(model, names: tuple, values: np.ndarray, vmin: float, vmax: float, dv: float,
                         kmax: int, check: bool = True, offset: int = 0) -> dict:
    """Bands and peak growth of a block of several-track parameter sets (runs in a worker).

    Parameters
    ----------
    model : TracksModel
        The reference model.
    names : tuple of str
        The varied parameters.
    values : np.ndarray (n, len(names))
        Their values [unit of each parameter].
    vmin, vmax, dv : float
        Speed grid [km/h].
    kmax : int
        Highest spot number.
    check : bool
        Report a set as failed where its map has failed speeds (the map always proves its
        counts; this only decides whether the failures are reported).
    offset : int
        Index of the block's first set in the whole sweep.

    Returns
    -------
    dict
        ``max_re`` (n, kmax) [1/rad], ``bands`` (``BAND_DTYPE``), ``failed`` (n,) bool.
    """
    from .sweep import stability_map
    values = np.asarray(values, dtype=float)
    n = values.shape[0]
    max_re = np.full((n, int(kmax)), -np.inf)
    failed = np.zeros(n, bool)
    rows = []
    for i in range(n):
        mi = model.replace(**{nm: float(values[i, j]) for j, nm in enumerate(names)})
        tm = stability_map(mi, vmin, vmax, dv=dv, kmax=kmax, progress=False, force=True)
        re = np.asarray(tm.roots)[:, :int(kmax)].real                      # (nV, kmax, m) every branch
        re = re.reshape(re.shape[0], re.shape[1], -1)
        max_re[i] = np.nanmax(re, axis=(0, 2))
        shares = tm.law_shares() or [None] * len(tm.bands)
        for b, sh in zip(tm.bands, shares):
            rows.append((offset + i, b.k, b.v_from, b.v_to, b.open_from, b.open_to,
                         b.max_growth_per_rev, b.v_max_growth, b.branch, b.branch_index,
                         b.mode["label"][:24], tuple(b.mode["ratio"]), tuple(b.mode["phase_deg"]),
                         math.nan if sh is None else sh["veen"], math.nan if sh is None else sh["sueoka"]))
            if b.k >= 1:
                max_re[i, b.k - 1] = max(max_re[i, b.k - 1], b.max_re)
        failed[i] = bool(check and tm.failed_velocities)
    return {"max_re": max_re, "bands": np.array(rows, dtype=track_band_dtype(model.m)), "failed": failed}

