"""Large parameter populations: bands and peak growth for many parameter sets.

:func:`design_sweep` evaluates e.g. 10^5 sampled tyres in chunks on any
``concurrent.futures.Executor`` (a process pool by default;
``dask.distributed``'s ``Client.get_executor()`` for a cluster).  Within a chunk
the roots of all parameter sets and speeds come from one vectorised
:func:`~stability.roots.find_roots` call; the bands of each set from the map's own
band rule, :func:`~stability.sweep.set_bands` (chain, off-chain, real and undamped
bands, checked against the counts).  With ``store=DIR`` every finished chunk is
written to disk at once (atomically); an interrupted sweep resumes where it
stopped without recomputing finished chunks.
"""
from __future__ import annotations

from concurrent.futures import Executor, ProcessPoolExecutor, as_completed
from dataclasses import dataclass
import hashlib
import json
import os
from pathlib import Path
from typing import TYPE_CHECKING, Callable

import numpy as np

from .characteristic import TWO_PI, WearLoopBatch
from .output import atomic_path
from .progress import Progress
from .roots import find_roots
from .sweep import band_mismatches, check_sweep_arguments, set_bands, speed_grid
from .budget import check_work, design_work
from .errors import ParameterError
from .tracks import TracksModel

if TYPE_CHECKING:
    from .models import QuarterCarModel, TyreModel

__all__ = ["DesignSweep", "design_sweep", "evaluate_chunk", "BAND_DTYPE"]


@dataclass
class DesignSweep:
    """Result of :func:`design_sweep` for n parameter sets.

    Attributes
    ----------
    names : tuple of str
        The varied parameters (thesis symbols).
    values : np.ndarray, shape (n, len(names))
        Their values [unit of each parameter; deg for alpha, gamma].
    speeds : np.ndarray
        The speed grid [km/h].
    max_re : np.ndarray, shape (n, kmax)
        Largest Re s_k on the speed grid and at the refined band peaks [1/rad].
    peak_growth : np.ndarray, shape (n, kmax)
        e^(2*pi*max_re) - 1, growth per revolution [-].
    bands : np.ndarray (structured, ``BAND_DTYPE``)
        One row per band: point (index of the set), k, v_from, v_to [km/h],
        open_from, open_to, max_growth_per_rev [-], v_max_growth [km/h], branch
        ("chain", "off-chain" or "real": the map's rule, :func:`stability.sweep.set_bands`).
    failed : np.ndarray of bool, shape (n,)
        Some speed failed the completeness check, or the bands disagree with the counts.
    computed_chunks, loaded_chunks : int
        How many chunks were computed now, and how many loaded from the store.
    """

    names: tuple
    values: np.ndarray
    speeds: np.ndarray
    max_re: np.ndarray
    peak_growth: np.ndarray
    bands: np.ndarray
    failed: np.ndarray
    computed_chunks: int = 0
    loaded_chunks: int = 0

    def __repr__(self) -> str:
        n = self.values.shape[0]
        unstable = int(np.sum(np.any(self.max_re > 0, axis=-1))) if self.max_re.size else 0
        return (f"DesignSweep({n} sets of {', '.join(self.names)}, {self.speeds.size} speeds "
                f"{self.speeds[0]:g}..{self.speeds[-1]:g} km/h, {unstable} with an unstable band, "
                f"{len(self.bands)} bands, {int(np.sum(self.failed))} failed)")

    def bands_of(self, i: int) -> np.ndarray:
        """The bands of parameter set ``i``.

        Parameters
        ----------
        i : int
            Index of the parameter set (row of ``values``).

        Returns
        -------
        np.ndarray (structured, ``BAND_DTYPE``)
            Its rows of ``bands`` (speeds in km/h).
        """
        return self.bands[self.bands["point"] == i]

    @property
    def unstable(self) -> np.ndarray:
        """(n,) some k has a band in the speed range."""
        return np.isin(np.arange(self.values.shape[0]), self.bands["point"])


#: The record of one unstable band of one parameter set in ``DesignSweep.bands``:
#: ``point`` (the set's index), ``k`` (spots), ``v_from``/``v_to`` [km/h], ``open_from``/
#: ``open_to`` (the band runs past the speed range), ``max_growth_per_rev`` [-] at
#: ``v_max_growth`` [km/h].
BAND_DTYPE = np.dtype([("point", "i8"), ("k", "i4"), ("v_from", "f8"), ("v_to", "f8"),
                       ("open_from", "?"), ("open_to", "?"), ("max_growth_per_rev", "f8"),
                       ("v_max_growth", "f8"), ("branch", "U9")])


def evaluate_chunk(model: TyreModel | QuarterCarModel, names: tuple, values: np.ndarray,
                   vmin: float, vmax: float, dv: float, kmax: int, check: bool = True,
                   offset: int = 0) -> dict:
    """Bands and peak growth for a block of parameter sets (runs in a worker).

    Roots for the whole block come from one vectorised :func:`find_roots` call
    (parameter arrays broadcast against the speed grid); the band edges are then
    located exactly per parameter set.

    Parameters
    ----------
    model : TyreModel or QuarterCarModel
        The reference model.
    names : tuple of str
        The varied parameters (thesis symbols).
    values : np.ndarray, shape (m, len(names))
        Their values [unit of each parameter; deg for alpha, gamma].
    vmin, vmax, dv : float
        Speed grid [km/h].
    kmax : int
        Highest spot number.
    check : bool
        Prove completeness and counts at every speed.
    offset : int
        Index of the block's first set in the whole sweep (stored in ``bands["point"]``).

    Returns
    -------
    dict
        ``max_re`` (m, kmax) [1/rad], ``bands`` (``BAND_DTYPE``), ``failed`` (m,) bool.

    Raises
    ------
    ParameterError
        For a value outside its parameter's allowed range.
    """
    values = np.asarray(values, dtype=float)
    V = speed_grid(vmin, vmax, dv)
    n = values.shape[0]
    block = model.replace(**{nm: values[:, j][:, None] for j, nm in enumerate(names)})
    rs = find_roots(block, V[None, :], kmax=kmax, check=check)
    re = rs.chain[..., 1:].real                        # (n, nV, kmax)
    max_re = re.max(axis=1)
    rows = []
    failed = rs.failed.any(axis=1) if check else np.zeros(n, bool)
    for i in range(n):
        mi = model.replace(**{nm: float(values[i, j]) for j, nm in enumerate(names)})
        rs_i = _row(rs, i)
        # the map's band rule (chain, off-chain, real, undamped): one function for both
        found = set_bands(WearLoopBatch(mi, V), rs_i, V, kmax, curve_points=2)
        for b in found.bands:
            rows.append((offset + i, b.k, b.v_from, b.v_to, b.open_from, b.open_to,
                         b.max_growth_per_rev, b.v_max_growth, b.branch))
            if 1 <= b.k <= kmax:
                max_re[i, b.k - 1] = max(max_re[i, b.k - 1], b.max_re)
        if check and (found.unresolved or band_mismatches(found.bands, V, rs_i)):
            failed[i] = True                   # as the map: never silent
    return {"max_re": max_re, "bands": np.array(rows, dtype=BAND_DTYPE), "failed": failed}


def _row(rs, i: int):
    """The RootSet of parameter set ``i`` of a (sets, speeds) block: one row per speed."""
    from dataclasses import replace
    kw = {name: getattr(rs, name)[i] for name in rs.batch_fields()}
    pick = lambda d: {(key[1],): v for key, v in d.items() if key[0] == i}
    return replace(rs, **kw, failures=pick(rs.failures), notes=pick(rs.notes))


def _job(args):
    if isinstance(args[0], TracksModel):             # several tracks: stability.tracks_sweep
        from .tracks_sweep import evaluate_track_chunk
        return evaluate_track_chunk(*args)
    return evaluate_chunk(*args)


def _fingerprint(model, names, values, vmin, vmax, dv, kmax, check, chunk_size):
    h = hashlib.sha256()
    h.update(json.dumps({"kind": model.kind, "params": model.parameters(), "names": list(names),
                         "grid": [vmin, vmax, dv, kmax], "check": check, "chunk": chunk_size},
                        sort_keys=True).encode())
    h.update(np.ascontiguousarray(values, dtype=float).tobytes())
    return h.hexdigest()


def design_sweep(model: TyreModel | QuarterCarModel, samples: dict, vmin: float, vmax: float,
                 dv: float = 1.0, kmax: int = 15, executor: Executor | str | None = None,
                 chunk_size: int = 50, store: str | os.PathLike | None = None,
                 check: bool = True, progress: bool | None = None, max_workers: int | None = None,
                 on_chunk: Callable[[int], None] | None = None, force: bool = False) -> DesignSweep:
    """Bands and peak growth for many parameter sets, in parallel, resumable.

    Parameters
    ----------
    model : TyreModel or QuarterCarModel
        The reference model (parameters not in ``samples`` come from it).
    samples : dict name -> array (n,)
        The parameter sets (thesis symbols; e.g. 10^5 sampled tyres).
    vmin, vmax, dv : float
        Speed grid [km/h]; bands are located exactly whatever the grid.
    kmax : int
        Highest spot number.
    executor : concurrent.futures.Executor, optional
        Where chunks run.  Default: a ProcessPoolExecutor on all cores.  For a
        cluster, pass ``dask.distributed.Client(...).get_executor()``.  Pass
        ``"serial"`` to run in this process.
    chunk_size : int
        Parameter sets per chunk.
    store : path, optional
        Folder for the chunk files; finished chunks are kept and reused when the
        same sweep is started again (resume).
    check : bool
        Run the argument-principle completeness check at every speed.
    progress : bool or None
        Show a progress bar (None: only on a terminal).
    max_workers : int, optional
        Processes of the default pool (default: all cores).
    on_chunk : callable(index), optional
        Called after each chunk is stored (progress hooks, tests).
    force : bool
        Go on even when the sets still to compute are estimated above the budget
        (:func:`stability.budget.design_work`: one map per set, shared by the workers;
        a user-given executor counts as its ``_max_workers`` or one process).

    Returns
    -------
    DesignSweep
        Peak growth and bands of every parameter set.

    Raises
    ------
    ParameterError
        For an unknown parameter, a value outside its range, bad speed arguments,
        empty or unequal sample arrays (``name`` ``"samples"``), ``chunk_size`` < 1, or a
        store folder that holds a different sweep (``"store"``).
    WorkBudgetError
        The sweep is estimated above the budget and not ``force`` (nothing is written).
    """
    check_sweep_arguments(vmin, vmax, dv, kmax)
    if not samples:
        raise ParameterError("samples must name at least one parameter", name="samples")
    names = tuple(samples)
    for nm in names:
        model.check_parameter(nm)
    try:
        cols = [np.asarray(samples[nm], dtype=float).ravel() for nm in names]
    except (TypeError, ValueError):
        raise ParameterError("every sample array must hold real numbers", name="samples") from None
    n = cols[0].size
    if any(c.size != n for c in cols) or n == 0:
        raise ParameterError("every sample array must have the same, non-zero length", name="samples")
    values = np.column_stack(cols)
    several = isinstance(model, TracksModel)
    if several:                             # several tracks: one set at a time
        from .tracks_sweep import check_track_values
        check_track_values(model, names, values)
    for j, nm in enumerate(names if not several else ()):   # validate before any work
        model.replace(**{nm: values[:, j]})
    if isinstance(chunk_size, bool) or not isinstance(chunk_size, (int, np.integer)):
        raise ParameterError(f"chunk_size = {chunk_size!r} is outside the allowed range: an integer >= 1",
                             name="chunk_size")
    chunk_size = int(chunk_size)
    if chunk_size < 1:
        raise ParameterError(f"chunk_size = {chunk_size} is outside the allowed range >= 1",
                             name="chunk_size")
    starts = list(range(0, n, chunk_size))
    folder = None
    fp = None
    stored = set()                           # chunks a store already holds: no work
    if store is not None:
        fp = _fingerprint(model, names, values, vmin, vmax, dv, kmax, check, chunk_size)
        manifest = Path(store) / "manifest.json"
        if manifest.exists():
            old = json.loads(manifest.read_text())
            if old.get("fingerprint") != fp:
                raise ParameterError(f"store '{store}' holds a different sweep; use another folder",
                                     name="store")
            stored = {ci for ci in range(len(starts))
                      if (Path(store) / f"chunk_{ci:06d}.npz").exists()}
    todo_sets = sum(min(chunk_size, n - starts[ci]) for ci in range(len(starts)) if ci not in stored)
    if executor == "serial" or (executor is None and len(starts) - len(stored) <= 1):
        workers = 1
    elif executor is None:
        workers = max_workers or os.cpu_count() or 1
    else:
        workers = getattr(executor, "_max_workers", None) or 1
    check_work(design_work(model, todo_sets, float(vmin), float(vmax), float(dv), int(kmax), workers),
               force)
    if store is not None:
        folder = Path(store)
        folder.mkdir(parents=True, exist_ok=True)
        manifest = folder / "manifest.json"
        if not manifest.exists():
            with atomic_path(manifest) as tmp:
                Path(tmp).write_text(json.dumps({"fingerprint": fp, "n": n, "names": list(names),
                                                 "chunk_size": chunk_size}))
    results = {}
    loaded = 0
    if folder is not None:
        for ci, s0 in enumerate(starts):
            f = folder / f"chunk_{ci:06d}.npz"
            if f.exists():
                with np.load(f) as z:
                    results[ci] = {"max_re": z["max_re"], "bands": z["bands"], "failed": z["failed"]}
                loaded += 1
    todo = [ci for ci in range(len(starts)) if ci not in results]
    bar = Progress(len(starts), "design sweep", enabled=progress)
    try:
        bar.update(loaded)

        def store_chunk(ci, res):
            """Keep a chunk's result (and write it to the store, atomically).

            Parameters
            ----------
            ci : int
                Chunk index.
            res : dict
                Output of :func:`evaluate_chunk`.
            """
            results[ci] = res
            if folder is not None:
                with atomic_path(folder / f"chunk_{ci:06d}.npz") as tmp:
                    with open(tmp, "wb") as fh:
                        np.savez(fh, **res)
            bar.update(1)
            if on_chunk is not None:
                on_chunk(ci)

        args = [(model, names, values[starts[ci]:starts[ci] + chunk_size], vmin, vmax, dv, kmax,
                 check, starts[ci]) for ci in todo]
        if executor == "serial" or (executor is None and len(todo) <= 1):
            for ci, a in zip(todo, args):
                store_chunk(ci, _job(a))
        else:
            own = executor is None
            ex = ProcessPoolExecutor(max_workers=max_workers or os.cpu_count()) if own else executor
            try:
                futures = {ex.submit(_job, a): ci for ci, a in zip(todo, args)}
                for fut in as_completed(futures):
                    store_chunk(futures[fut], fut.result())
            finally:
                if own:
                    ex.shutdown(wait=True, cancel_futures=True)
    finally:
        bar.close()
    order = range(len(starts))
    max_re = np.concatenate([results[ci]["max_re"] for ci in order])
    bands = np.concatenate([results[ci]["bands"] for ci in order])
    failed = np.concatenate([results[ci]["failed"] for ci in order])
    return DesignSweep(names=names, values=values, speeds=speed_grid(vmin, vmax, dv),
                       max_re=max_re, peak_growth=np.expm1(TWO_PI * max_re), bands=bands,
                       failed=failed, computed_chunks=len(todo), loaded_chunks=loaded)
