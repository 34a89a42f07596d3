"""Parameter populations of several-track models (:theory:`tracks`) for :func:`design_sweep`.

:func:`stability.population.design_sweep` hands a chunk of parameter sets of a several-track
model here: each set's bands come from :func:`stability.tracks_bands.track_map` itself (the
same closed-form band edges per branch, peaks and completeness checks as ``stability-map``;
unequal radii through :mod:`stability.tracks_unequal`), so the sweep and the map cannot
disagree.  The rows are those of one track (``BAND_DTYPE``: k, edges, peak growth) over every
branch; the real (k = 0) bands and the branch and mode of each band stay with the map.
"""
from __future__ import annotations

import numpy as np

__all__ = ["evaluate_track_chunk", "check_track_values"]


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
    from .population import BAND_DTYPE
    from .tracks_bands import track_map
    values = np.asarray(values, dtype=float)
    n = values.shape[0]
    max_re = np.full((n, int(kmax)), -np.inf)
    failed = np.zeros(n, bool)
    rows = []
    for i in range(n):
        mi = model.replace(**{nm: float(values[i, j]) for j, nm in enumerate(names)})
        tm = track_map(mi, vmin, vmax, dv=dv, kmax=kmax, progress=False)
        re = np.asarray(tm.roots)[:, 1:int(kmax) + 1].real               # (nV, kmax, ...) every branch
        re = re.reshape(re.shape[0], re.shape[1], -1)
        max_re[i] = np.nanmax(re, axis=(0, 2))
        for b in tm.bands:
            if b.k < 1:
                continue
            rows.append((offset + i, b.k, b.v_from, b.v_to, b.open_from, b.open_to,
                         b.max_growth_per_rev, b.v_max_growth, getattr(b, "branch", "chain")))
            max_re[i, b.k - 1] = max(max_re[i, b.k - 1], b.max_re)
        failed[i] = bool(check and tm.failed_velocities)
    return {"max_re": max_re, "bands": np.array(rows, dtype=BAND_DTYPE), "failed": failed}

