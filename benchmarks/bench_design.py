"""Design-sweep benchmark: roots k = 1..30 over 1201 speeds for 100 parameter sets.

Prints roots per second serially and on a 2-process pool (the parallel speed-up),
then the time of a full design sweep (bands and peak growth) of the same 100 sets.

Run:  python benchmarks/bench_design.py
"""
import time
from concurrent.futures import ProcessPoolExecutor

import numpy as np

from stability import load_preset
from stability import design_sweep
from stability.roots import find_roots

V = np.round(np.arange(10, 130.0001, 0.1), 10)
KMAX = 30
N_SETS = 100
CHUNK = 10


def roots_chunk(kb_values):
    m = load_preset("thesis-tyre").replace(kb=np.asarray(kb_values)[:, None])
    r = find_roots(m, V[None, :], kmax=KMAX)
    return int(r.failed.sum()), r.chain.shape


def main():
    kb = np.linspace(100, 300, N_SETS)
    chunks = [kb[i:i + CHUNK] for i in range(0, N_SETS, CHUNK)]
    nroots = N_SETS * V.size * KMAX
    t0 = time.perf_counter()
    serial = [roots_chunk(c) for c in chunks]
    t_serial = time.perf_counter() - t0
    with ProcessPoolExecutor(max_workers=2) as ex:
        list(ex.map(roots_chunk, chunks[:2]))          # warm the workers
        t0 = time.perf_counter()
        par = list(ex.map(roots_chunk, chunks))
        t_par = time.perf_counter() - t0
    assert serial == par
    print(f"roots k = 1..{KMAX} x {V.size} speeds x {N_SETS} parameter sets = {nroots:,} roots "
          f"(with completeness check and certification)")
    print(f"serial:           {t_serial:.2f} s, {nroots / t_serial:,.0f} roots/s; "
          f"failed speeds {sum(f for f, _ in serial)}")
    print(f"2-process pool:   {t_par:.2f} s, {nroots / t_par:,.0f} roots/s; "
          f"parallel speed-up {t_serial / t_par:.2f}x")
    t0 = time.perf_counter()
    res = design_sweep(load_preset("thesis-tyre"), {"kb": kb}, 10, 130, dv=1.0, kmax=15,
                       max_workers=2, chunk_size=10)
    t_sweep = time.perf_counter() - t0
    print(f"design sweep (exact bands and peaks, k = 1..15, dv = 1 km/h), {N_SETS} sets on 2 "
          f"processes: {t_sweep:.2f} s; {res.bands.size} bands, sets with no band in 10-130 km/h: "
          f"{int((~res.unstable).sum())}")


if __name__ == "__main__":
    main()
