"""Design sweeps on a Dask cluster against the built-in process pool (issue 31).

The sweep of the issue: 400 thesis-tyre parameter sets (sidewall damping kb and stiffness cb
scattered about the thesis values), 10-130 km/h, dv = 0.5 km/h, kmax = 15, chunks of 50 sets,
on the same 2 cores

* by :func:`stability.population.design_sweep`'s built-in pool (``max_workers=2``), and
* on ``LocalCluster(n_workers=2, threads_per_worker=1, processes=True)`` (the cluster is
  started, and its workers import polywear, before the clock starts: a real cluster pays that
  once, not per sweep);

alternately, best of ``--repeat`` (2) each, since the machine is shared.  Prints both
throughputs [tyres/s], their ratio (target >= 0.9) and whether the results are identical;
beside them the CPU time per tyre of all the processes involved (this one, and the pool's
processes or the Dask workers with their event loops; the least of the runs), which other
programs on the machine do not disturb, and its ratio.

Before that, one chunk of 100 sets timed inside a fresh Dask worker (``time.perf_counter``,
the CPU time of its thread, the process's minor page faults): by calling
:func:`~stability.population.evaluate_chunk` directly (the path before the fix), then through
the sweep's own task (which lifts glibc's frozen mmap threshold, :mod:`stability.allocator`);
beside the same chunk in this process; and the bytes pickled per task and per result.

Run:  python benchmarks/bench_dask.py [--repeat N]     (about 1.5 minutes on 2 cores)
"""
import argparse
import os
import pickle
import resource
import time

import numpy as np

from stability import load_preset
from stability import design_sweep

N_SETS = 400
GRID = dict(vmin=10.0, vmax=130.0, dv=0.5, kmax=15, chunk_size=50)
WORKERS = 2
CHUNK_SETS = 100


def samples(n=N_SETS):
    """kb [N s/m] and cb [N/m] scattered about the thesis tyre's values (a tolerance study)."""
    rng = np.random.default_rng(0)
    return {"kb": rng.normal(147.0, 15.0, n), "cb": rng.normal(0.941e6, 0.05e6, n)}


def load():
    """The 1-minute load average (the machine is shared)."""
    return os.getloadavg()[0]


def timed_chunk(direct):
    """One chunk of CHUNK_SETS sets in this process: wall time [s], CPU time of this thread [s],
    minor page faults.

    ``direct``: :func:`evaluate_chunk` itself, else the sweep's own task (a serial sweep of
    one chunk).
    """
    from stability.population import evaluate_chunk
    tyre = load_preset("thesis-tyre")
    s = samples(CHUNK_SETS)
    grid = {k: v for k, v in GRID.items() if k != "chunk_size"}
    f0 = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
    t0, c0 = time.perf_counter(), time.thread_time()
    if direct:
        evaluate_chunk(tyre, ("kb", "cb"), np.column_stack([s["kb"], s["cb"]]), **grid)
    else:
        design_sweep(tyre, s, executor="serial", chunk_size=CHUNK_SETS, progress=False, **grid)
    return (time.perf_counter() - t0, time.thread_time() - c0,
            resource.getrusage(resource.RUSAGE_SELF).ru_minflt - f0)


def cpu_here():
    """CPU time of this process and of its finished children (the pool's processes) [s]."""
    me, kids = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return me.ru_utime + me.ru_stime + kids.ru_utime + kids.ru_stime


def cpu_workers(client):
    """CPU time of every Dask worker process, all its threads [s]."""
    return sum(client.run(time.process_time).values())


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=2, help="runs of each executor (best is kept)")
    opts = ap.parse_args()
    from dask.distributed import Client, LocalCluster

    tyre = load_preset("thesis-tyre")
    sets = samples()
    t_pool = t_dask = c_pool = c_dask = float("inf")
    t0 = time.perf_counter()
    with LocalCluster(n_workers=WORKERS, threads_per_worker=1, processes=True, host="127.0.0.1",
                      dashboard_address="127.0.0.1:0") as cluster, Client(cluster) as client:
        client.run(lambda: __import__("stability.population"))        # the workers import once
        t_start = time.perf_counter() - t0
        # one chunk inside a fresh worker: evaluate_chunk called directly (the path before the
        # fix), then the sweep's own task
        worker = sorted(client.nthreads())[:1]
        w_direct = client.submit(timed_chunk, True, pure=False, workers=worker).result()
        w_job = client.submit(timed_chunk, False, pure=False, workers=worker).result()
        for _ in range(opts.repeat):
            c0, t0 = cpu_here(), time.perf_counter()
            pool = design_sweep(tyre, sets, max_workers=WORKERS, progress=False, **GRID)
            t_pool = min(t_pool, time.perf_counter() - t0)
            c_pool = min(c_pool, cpu_here() - c0)
            c0, w0, t0 = cpu_here(), cpu_workers(client), time.perf_counter()
            dk = design_sweep(tyre, sets, executor=client, progress=False, **GRID)
            t_dask = min(t_dask, time.perf_counter() - t0)
            c_dask = min(c_dask, cpu_here() - c0 + cpu_workers(client) - w0)
        same = all(np.array_equal(getattr(pool, f), getattr(dk, f))
                   for f in ("max_re", "peak_growth", "bands", "failed"))
    here = timed_chunk(False)

    print(f"design sweep: {N_SETS} thesis-tyre sets (kb, cb scattered), 10-130 km/h, dv = 0.5 km/h, "
          f"kmax = 15, chunks of {GRID['chunk_size']}, {WORKERS} cores; best of {opts.repeat}, "
          f"load average {load():.1f}")
    print("                                        wall      throughput    CPU per tyre")
    print(f"  built-in pool ({WORKERS} processes):        {t_pool:6.2f} s  {N_SETS / t_pool:6.1f} tyres/s"
          f"  {1e3 * c_pool / N_SETS:6.1f} ms")
    print(f"  LocalCluster ({WORKERS} workers x 1 thread): {t_dask:6.2f} s  {N_SETS / t_dask:6.1f} tyres/s"
          f"  {1e3 * c_dask / N_SETS:6.1f} ms   (cluster start and imports {t_start:.1f} s, not counted)")
    print(f"  ratio Dask / pool: throughput {t_pool / t_dask:.2f} (target >= 0.9), per CPU second "
          f"{c_pool / c_dask:.2f}; results identical: {same}")
    print(f"one chunk of {CHUNK_SETS} sets: wall [s], CPU of its thread [s], minor page faults:")
    for what, (wall, cpu, faults) in (("this process (the sweep's task)", here),
                                      ("Dask worker, evaluate_chunk directly", w_direct),
                                      ("Dask worker, the sweep's task", w_job)):
        print(f"  {what:38s} {wall:5.2f} s  {cpu:5.2f} s  {faults:9,d}")
    print("  (directly: glibc's mmap threshold frozen at 128 KiB by the nanny's MALLOC_TRIM_THRESHOLD_; "
          "the task lifts it, stability.allocator)")
    chunks = N_SETS // GRID["chunk_size"]
    task = (tyre, ("kb", "cb"), np.column_stack([sets["kb"], sets["cb"]])[:GRID["chunk_size"]],
            10.0, 130.0, 0.5, 15, True, 0)
    result = len(pickle.dumps((dk.max_re, dk.failed, dk.bands))) // chunks
    print(f"pickled per task: {len(pickle.dumps(task)):,d} bytes (the model {len(pickle.dumps(tyre))}); "
          f"per result: about {result:,d} bytes")
    if not same:
        raise SystemExit("the Dask sweep differs from the pool's")


if __name__ == "__main__":
    main()
