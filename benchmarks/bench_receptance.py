"""Receptance models (issue 28, docs/theory/receptance.rst): loading and fitting data, and the map.

Prints:

* loading and fitting a 4 x 4 receptance file of 1,000 frequencies (two axles on the
  continuous rail with their wheelsets, 1-2000 Hz, written by the package): the wall time
  of :func:`stability.frf.read_frf` plus :func:`stability.fit.fit_receptance` (target < 2 s),
  beside the time numpy's ``loadtxt`` takes to read the same file in the same run (the I/O
  floor) and their ratio;
* the map of a fitted model against the map of a hand-built model of the same order: the
  railway-wheelset preset (16 states) and the same wheelset from its modes as an FE modal
  table plus its lumped rail sampled 1-3000 Hz and fitted (16 states), 301 speeds
  100-400 km/h, orders 1..40, best of 3 (target ratio <= 2).

Run:  python benchmarks/bench_receptance.py

OpenBLAS runs single-threaded here (OPENBLAS_NUM_THREADS=1 unless set): on the shared 2-core
machine its threads made the same fit 10-40x slower (0.6 s against 7-27 s, measured), which
times the machine's load, not the fit.
"""
import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")     # before numpy is imported

import tempfile  # noqa: E402

import numpy as np  # noqa: E402

from bench_tracks import best_of  # noqa: E402  (the benchmarks' one timing helper)
from stability.fit import fit_receptance  # noqa: E402
from stability.frf import FRFData, ModalTable, read_frf, write_frf  # noqa: E402
from stability.receptance import frf_body, modes_body, receptance_model  # noqa: E402
from stability.sweep import stability_map  # noqa: E402
from stability.tracks import railway_wheelset  # noqa: E402


def fitting():
    """Load and fit a 4 x 4 file of 1,000 frequencies: exact, and with noise on all 16 entries."""
    ws = railway_wheelset(track="beam", axles=2)
    f = np.geomspace(1.0, 2000.0, 1000)
    Rw, Rr = ws.receptances(2j * np.pi * f)
    R = Rw + Rr
    rng = np.random.default_rng(1)
    scale = np.linalg.norm(R, axis=(1, 2))[:, None, None] / 4
    noisy = R + 0.005 * scale * (rng.standard_normal(R.shape) + 1j * rng.standard_normal(R.shape))
    with tempfile.TemporaryDirectory() as tmp:
        for label, data_R in (("exact", R), ("0.5 % noise on every entry", noisy)):
            path = os.path.join(tmp, "receptance_4x4.csv")
            write_frf(path, f, data_R, comment="two axles on the continuous rail, wheelsets included")

            def load_and_fit():
                data = read_frf(path)
                return fit_receptance(data.frequency_hz, data.R)

            load_and_fit()                                   # warm-up
            t, fit = best_of(3, load_and_fit)
            t0, _ = best_of(3, lambda: np.loadtxt(path, delimiter=",", comments="#", skiprows=3))
            print(f"load + fit 4 x 4, 1000 frequencies, {label}: {t:6.3f} s (target < 2 s)")
            print(f"    {fit.report.statement()}")
            print(f"    numpy.loadtxt of the same file: {t0:6.3f} s; ratio {t / t0:.0f}")


def maps():
    """The map of a fitted model against the hand-built model of the same order."""
    ws = railway_wheelset()
    f = np.geomspace(1.0, 3000.0, 400)
    _, Rr = ws.receptances(2j * np.pi * f)
    table = ModalTable(ws.mode_f, ws.mode_zeta, ws.mode_mass, np.array(ws.mode_shape))
    fitted = receptance_model([modes_body("wheelset", table), frf_body("rail", FRFData(f, Rr))], ws.kH, ws.r,
                              ws.Fn0, wear_law="sueoka", n=1.0, uniform_wear=ws.uniform_wear)
    n1, n2 = ws.state_space()[0].shape[0], fitted.state_space()[0].shape[0]
    run = lambda m: stability_map(m, 100, 400, dv=1.0, kmax=40, progress=False)
    run(ws)
    run(fitted)
    t1, m1 = best_of(3, lambda: run(ws))
    t2, m2 = best_of(3, lambda: run(fitted))
    print(f"hand-built wheelset map ({n1} states), 301 speeds: {t1:6.2f} s, {len(m1.bands)} bands")
    print(f"fitted wheelset map     ({n2} states), 301 speeds: {t2:6.2f} s, {len(m2.bands)} bands")
    print(f"ratio fitted / hand-built: {t2 / t1:.2f} (target <= 2); load average {os.getloadavg()[0]:.1f}, "
          f"OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS')}")


if __name__ == "__main__":
    fitting()
    maps()
