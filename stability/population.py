"""Large parameter populations: bands and peak growth for many parameter sets.

:func:`design_sweep` evaluates e.g. 10^5 sampled tyres in chunks on any
``concurrent.futures.Executor`` (a process pool by default; a ``dask.distributed``
``Client``, or its ``get_executor()``, for a cluster).  Within a chunk
the roots of all parameter sets and speeds come from one vectorised
:func:`~stability.roots.find_roots` call; the bands of each set from the map's own
band rule, :func:`~stability.sweep.set_bands` (chain, off-chain, real and undamped
bands, checked against the counts).  With ``store=DIR`` every finished chunk is
written to disk at once (atomically); an interrupted sweep resumes where it
stopped without recomputing finished chunks.  A chunk runs under
:func:`~stability.allocator.chunk_allocator` (a Dask worker's allocator settings would
otherwise cost 40 % of its speed).  A worker process lost mid-sweep costs only the
chunks it was computing: Dask runs them again on another worker; a chunk that loses its
worker every time (Dask's ``KilledWorker``), or a broken process pool, ends the sweep only
after every other chunk is in, with a note of the lost chunks (with a store, starting the
same sweep again computes only those).
"""
from __future__ import annotations

from concurrent.futures import BrokenExecutor, Executor, ProcessPoolExecutor, as_completed
from dataclasses import dataclass
import hashlib
import json
import math
import os
from pathlib import Path
import sys
from typing import TYPE_CHECKING, Callable

import numpy as np

from . import __version__
from .allocator import chunk_allocator
from .characteristic import TWO_PI, WearLoopBatch
from .output import atomic_path
from .progress import Progress
from .roots import find_roots
from .sweep import band_mismatches, check_sweep_arguments, set_bands, speed_grid
from .budget import check_work, design_work
from .errors import ParameterError
from .lawshares import law_shares_of_bands

if TYPE_CHECKING:
    from distributed import Client

    from .models import QuarterCarModel, TyreModel

__all__ = ["DesignSweep", "design_sweep", "evaluate_chunk", "band_dtype"]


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
    bands : np.ndarray (structured, :func:`band_dtype`)
        One row per band: point (index of the set), k, v_from, v_to [km/h],
        open_from, open_to, max_growth_per_rev [-], v_max_growth [km/h], branch
        ("chain", "off-chain" or "real": the map's rule, :func:`stability.sweep.set_bands`),
        branch_index, the mode at the peak and, under the combined law, each law's share.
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
        np.ndarray (structured, :func:`band_dtype`)
            Its rows of ``bands`` (speeds in km/h).
        """
        return self.bands[self.bands["point"] == i]

    @property
    def unstable(self) -> np.ndarray:
        """(n,) some k has a band in the speed range."""
        return np.isin(np.arange(self.values.shape[0]), self.bands["point"])


def band_dtype(m: int) -> np.dtype:
    """The record of one unstable band of one parameter set in ``DesignSweep.bands`` (m tracks).

    Fields: ``point`` (the set's index), ``k`` (spots), ``v_from``/``v_to`` [km/h],
    ``open_from``/``open_to`` (the band runs past the speed range), ``max_growth_per_rev`` [-]
    at ``v_max_growth`` [km/h], ``branch`` ("chain", "off-chain" or "real"), ``branch_index``
    (the eigen-branch, 1..m; 0 off the chain), ``mode`` (U24, the words), ``ratio`` and
    ``phase_deg`` [deg] (f8, (m,), track 1 first), ``veen_share`` and ``sueoka_share`` [-]
    (NaN unless the combined law applies): one record for every number of tracks.

    Parameters
    ----------
    m : int
        Number of tracks.

    Returns
    -------
    np.dtype
    """
    return np.dtype([("point", "i8"), ("k", "i4"), ("v_from", "f8"), ("v_to", "f8"),
                     ("open_from", "?"), ("open_to", "?"), ("max_growth_per_rev", "f8"),
                     ("v_max_growth", "f8"), ("branch", "U9"), ("branch_index", "i4"), ("mode", "U24"),
                     ("ratio", "f8", (m,)), ("phase_deg", "f8", (m,)), ("veen_share", "f8"),
                     ("sueoka_share", "f8")])


def evaluate_chunk(model, names: tuple, values: np.ndarray, vmin: float, vmax: float, dv: float,
                   kmax: int, check: bool = True, offset: int = 0) -> dict:
    """Bands and peak growth for a block of parameter sets (runs in a worker), any model.

    A model that takes array-valued parameters (``model.batches``: one track) has the roots
    of the whole block from one vectorised :func:`find_roots` call (parameter arrays
    broadcast against the speed grid); any other model set by set.  The bands of each set
    come from the map's own band rule, :func:`~stability.sweep.set_bands`, so the sweep and
    the map cannot disagree.

    Parameters
    ----------
    model : model
        The reference model (one track or several).
    names : tuple of str
        The varied parameters (thesis symbols).
    values : np.ndarray, shape (n, len(names))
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
        ``max_re`` (n, kmax) [1/rad], ``bands`` (:func:`band_dtype`), ``failed`` (n,) bool.

    Raises
    ------
    ParameterError
        For a value outside its parameter's allowed range.
    """
    values = np.asarray(values, dtype=float)
    V = speed_grid(vmin, vmax, dv)
    n = values.shape[0]
    sets = [model.replace(**{nm: float(values[i, j]) for j, nm in enumerate(names)}) for i in range(n)]
    if model.batches:                  # the whole block in one vectorised call
        block = model.replace(**{nm: values[:, j][:, None] for j, nm in enumerate(names)})
        rs = find_roots(block, V[None, :], kmax=kmax, check=check)
        roots_of = lambda i: _row(rs, i)
    else:
        roots_of = lambda i: find_roots(sets[i], V, kmax=kmax, check=check)
    max_re = np.full((n, int(kmax)), -np.inf)
    failed = np.zeros(n, bool)
    rows = []
    for i, mi in enumerate(sets):
        rs_i = roots_of(i)
        re = np.nan_to_num(rs_i.branch_roots[:, 1:int(kmax) + 1].real, nan=-np.inf)   # (nV, kmax, m)
        max_re[i] = re.max(axis=(0, 2))
        found = set_bands(WearLoopBatch(mi, V), rs_i, V, kmax, curve_points=2)
        shares = law_shares_of_bands(mi, found.bands) or [None] * len(found.bands)
        for b, sh in zip(found.bands, shares):
            rows.append((offset + i, b.k, b.v_from, b.v_to, b.open_from, b.open_to,
                         b.max_growth_per_rev, b.v_max_growth, b.branch, b.branch_index,
                         b.mode["label"][:24], tuple(b.mode["ratio"]), tuple(b.mode["phase_deg"]),
                         math.nan if sh is None else sh["veen"], math.nan if sh is None else sh["sueoka"]))
            if 1 <= b.k <= kmax:
                max_re[i, b.k - 1] = max(max_re[i, b.k - 1], b.max_re)
        failed[i] = bool(check and (rs_i.failed.any() or found.unresolved
                                    or band_mismatches(found.bands, V, rs_i)))   # as the map: never silent
    return {"max_re": max_re, "bands": np.array(rows, dtype=band_dtype(model.m)), "failed": failed}


def _validate(model, names: tuple, values: np.ndarray) -> None:
    """Every sampled value checked before any work: at once for a model that takes arrays,
    set by set (its bound on kappa too) for one that does not."""
    if model.batches:
        for j, nm in enumerate(names):
            model.replace(**{nm: values[:, j]})
        return
    for i in range(values.shape[0]):
        _ = model.replace(**{nm: float(values[i, j]) for j, nm in enumerate(names)}).kappa


def _row(rs, i: int):
    """The RootSet of parameter set ``i`` of a (sets, speeds) block: one row per speed."""
    from dataclasses import replace
    kw = {name: getattr(rs, name)[i] for name in rs.batch_fields()}
    pick = lambda d: {(key[1],): v for key, v in d.items() if key[0] == i}
    return replace(rs, **kw, failures=pick(rs.failures), notes=pick(rs.notes))


def _job(args):
    """One chunk, in a worker process (or here, serially): (the worker's polywear version, result)."""
    with chunk_allocator():
        return __version__, evaluate_chunk(*args)


def _result(out) -> dict:
    """A chunk's result, refused if its worker runs another polywear than this process."""
    version, res = out
    if version != __version__:
        raise ParameterError(f"a worker of the executor runs polywear {version}, this process "
                             f"{__version__}: install the same version on every worker", name="executor")
    return res


def _cluster_executor(executor):
    """(executor, worker threads) of a user's executor; a Dask ``Client`` gives its own executor.

    The workers are what the budget shares the work among: a Dask cluster's threads
    (``Client.nthreads()``), a pool's ``_max_workers``, else 1.
    """
    client = executor if hasattr(executor, "get_executor") else getattr(executor, "_client", None)
    if client is not None and hasattr(client, "nthreads"):
        threads = sum(client.nthreads().values())
        # pure=False: a sweep computes its chunks (the store, not the cluster's memory, is the cache)
        return (client.get_executor(pure=False) if client is executor else executor), max(threads, 1)
    return executor, getattr(executor, "_max_workers", None) or 1


def _worker_lost(exc: BaseException) -> bool:
    """The chunk's worker process died (not an error of the chunk's own computation)."""
    if isinstance(exc, BrokenExecutor):              # a process pool's worker killed
        return True
    distributed = sys.modules.get("distributed")     # imported wherever a Dask executor is used
    return distributed is not None and isinstance(exc, getattr(distributed, "KilledWorker", ()))


def _lost_note(lost: list, starts: list, n: int, store) -> str:
    """What a sweep that lost chunks with their workers says: which sets, how to finish it."""
    spans = ", ".join(f"{starts[ci]}..{(starts[ci + 1] if ci + 1 < len(starts) else n) - 1}"
                      for ci in sorted(lost)[:10]) + (", ..." if len(lost) > 10 else "")
    where = (f"the other chunks are in the store '{store}': start the same sweep again to compute "
             "only the lost ones" if store is not None else
             "pass store=DIR to keep the finished chunks across such a failure")
    return (f"design sweep: {len(lost)} of {len(starts)} chunks (sets {spans}) lost with their "
            f"worker process; {where}")


def _fingerprint(model, names, values, vmin, vmax, dv, kmax, check, chunk_size):
    h = hashlib.sha256()
    h.update(json.dumps({"kind": model.kind, "params": model.parameters(), "names": list(names),
                         "grid": [vmin, vmax, dv, kmax], "check": check, "chunk": chunk_size},
                        sort_keys=True).encode())
    h.update(np.ascontiguousarray(values, dtype=float).tobytes())
    return h.hexdigest()


def design_sweep(model: TyreModel | QuarterCarModel, samples: dict, vmin: float, vmax: float,
                 dv: float = 1.0, kmax: int = 15, executor: Executor | Client | str | None = None,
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
    executor : concurrent.futures.Executor or dask.distributed.Client, optional
        Where chunks run.  Default: a ProcessPoolExecutor on all cores.  For a
        cluster, pass ``dask.distributed.Client("tcp://scheduler:8786")`` (or its
        ``get_executor()``); workers of one thread each (the chunks hold the GIL).  Pass
        ``"serial"`` to run in this process.
    chunk_size : int
        Parameter sets per chunk.
    store : path, optional
        Folder for the chunk files; finished chunks are kept and reused when the
        same sweep is started again (resume).
    check : bool
        Run the argument-principle completeness check at every speed.
    progress : bool or None
        Show a progress bar of the chunks still to compute, with the time left (None: only
        on a terminal); the same on a cluster.
    max_workers : int, optional
        Processes of the default pool (default: all cores).
    on_chunk : callable(index), optional
        Called after each chunk is stored (progress hooks, tests).
    force : bool
        Go on even when the sets still to compute are estimated above the budget
        (:func:`stability.budget.design_work`: one map per set, shared by the workers;
        a Dask client counts its workers' threads, another executor its ``_max_workers``
        or one process).

    Returns
    -------
    DesignSweep
        Peak growth and bands of every parameter set.

    Raises
    ------
    ParameterError
        For an unknown parameter, a value outside its range, bad speed arguments,
        empty or unequal sample arrays (``name`` ``"samples"``), ``chunk_size`` < 1, a
        store folder that holds a different sweep (``"store"``), or a worker that runs
        another polywear version than this process (``"executor"``).
    WorkBudgetError
        The sweep is estimated above the budget and not ``force`` (nothing is written).
    concurrent.futures.BrokenExecutor or distributed.KilledWorker
        Chunks lost with their worker processes (a broken pool; a chunk whose Dask workers
        all died), raised once every other chunk is in (and in the store), with a note
        naming the lost sets.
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
    _validate(model, names, values)           # every value, before any work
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
        executor, workers = _cluster_executor(executor)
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
    # the chunks still to compute: the time left comes from their own pace, not the store's
    bar = Progress(len(todo), "design sweep" + (f" ({loaded} chunks stored)" if loaded else ""),
                   enabled=progress)
    try:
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
                store_chunk(ci, _result(_job(a)))
        else:
            own = executor is None
            ex = ProcessPoolExecutor(max_workers=max_workers or os.cpu_count()) if own else executor
            futures = {}
            lost = {}                          # chunk -> the error of the worker it died with
            try:
                for ci, a in zip(todo, args):
                    futures[ex.submit(_job, a)] = ci
                for fut in as_completed(futures):
                    try:
                        res = _result(fut.result())
                    except Exception as exc:
                        if not _worker_lost(exc):
                            raise
                        lost[futures[fut]] = exc       # only this chunk: the others go on
                        continue
                    store_chunk(futures[fut], res)
            finally:
                for fut in futures:            # interrupted: leave nothing running on a cluster
                    fut.cancel()
                if own:
                    ex.shutdown(wait=True, cancel_futures=True)
            if lost:
                exc = lost[min(lost)]
                exc.add_note(_lost_note(list(lost), starts, n, store))
                raise exc
    finally:
        bar.close()
    order = range(len(starts))
    max_re = np.concatenate([results[ci]["max_re"] for ci in order])
    bands = np.concatenate([results[ci]["bands"] for ci in order])
    failed = np.concatenate([results[ci]["failed"] for ci in order])
    return DesignSweep(names=names, values=values, speeds=speed_grid(vmin, vmax, dv),
                       max_re=max_re, peak_growth=np.expm1(TWO_PI * max_re), bands=bands,
                       failed=failed, computed_chunks=len(todo), loaded_chunks=loaded)
