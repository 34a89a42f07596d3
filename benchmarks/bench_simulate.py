"""Simulator benchmark: 100 s at 112 km/h, 4096 samples per revolution.

Prints the time of the linear and nonlinear tyre and quarter-car runs and of a
three-run parameter study, and the ratio to a straightforward fixed-step
integration of the same equations run here: classical RK4 with step T/N and the
delayed wear looked up per step (pure Python loop; timed over 1 s of driving and
scaled to 100 s).  The baseline's mean wear after 1 s is printed beside ours.

Run:  python benchmarks/bench_simulate.py
"""
import math
import time

import numpy as np

from simulate import Initiation, simulate
from simulate.study import parameter_study
from stability import load_preset


def best_of(fn, n=3):
    best, out = np.inf, None
    for _ in range(n):
        t = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t)
    return best, out


def rk4_baseline(model, speed, duration, N=4096):
    """Fixed-step RK4 of x' = A x + B w(t), wear updated per sample, delayed wear looked up."""
    A, B, _, _ = model.state_space()          # x = [zb, ..., zb', ...]: x[0] is the belt
    B = B[:, 0]
    Om = model.Omega(speed)
    T = 2 * math.pi / Om
    h = T / N
    cells = Initiation().cell_averages(N, float(model.r))
    Cw = float(model.cwear)
    u = np.zeros(N)
    x = np.zeros(A.shape[0])
    steps = max(1, int(math.floor(duration / T + 1e-9))) * N     # whole revolutions, as simulate()
    for n in range(steps):
        j = n % N
        jn = (n + 1) % N
        w0 = u[j] + cells[j]
        w1 = u[jn] + cells[jn]            # stored wear of the previous revolution, next sample
        wm = 0.5 * (w0 + w1)
        zb = x[0]
        u[j] = u[j] + max(0.0, Cw * (zb - w0))
        k1 = A @ x + B * w0
        k2 = A @ (x + 0.5 * h * k1) + B * wm
        k3 = A @ (x + 0.5 * h * k2) + B * wm
        k4 = A @ (x + h * k3) + B * w1
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return u.mean()


def main():
    for name in ("thesis-tyre", "thesis-quarter-car"):
        m = load_preset(name)
        t_lin, r_lin = best_of(lambda: simulate(m, 112.0, 100.0))
        t_non, r_non = best_of(lambda: simulate(m, 112.0, 100.0, nonlinear=True))
        t0 = time.perf_counter()
        base_mean = rk4_baseline(m, 112.0, 1.0)
        t_base = (time.perf_counter() - t0) * 100.0
        ours_1s = simulate(m, 112.0, 1.0).mean_wear_m
        print(f"\n== {name}: 100 s at 112 km/h, 4096 samples/rev ({r_lin.revolutions} revolutions)")
        print(f"linear     {t_lin:.3f} s   mean wear {r_lin.mean_wear_m:.5e} m, {r_lin.spots} spots")
        print(f"nonlinear  {t_non:.3f} s   mean wear {r_non.mean_wear_m:.5e} m  "
              f"({t_non / t_lin:.2f}x the linear time)")
        print(f"RK4 fixed-step baseline: {t_base:.0f} s for 100 s (scaled from 1 s); "
              f"ratio {t_base / t_lin:,.0f}x; mean wear after 1 s: baseline {base_mean:.5e} m, "
              f"ours {ours_1s:.5e} m")
    t_study, st = best_of(lambda: parameter_study(load_preset("thesis-tyre"), "kb"), n=1)
    print(f"\nparameter study of kb (3 values, reference shared), tyre, 100 s each: {t_study:.3f} s")
    # several tracks (docs/theory/tracks.rst): the same 100 s, against the one-track tyre
    t_tyre, r_tyre = best_of(lambda: simulate(load_preset("thesis-tyre"), 112.0, 100.0))
    for name, speed, changes in (("two-rib-tyre", 112.0, {}), ("railway-wheelset", 300.0, {}),
                                 ("railway-wheelset", 300.0, {"dr": 0.001})):
        m = load_preset(name).replace(**changes)
        name += "".join(f" {k}={v:g}" for k, v in changes.items())
        t_m, r_m = best_of(lambda: simulate(m, speed, 100.0, initiation=Initiation(height=1e-6)))
        print(f"{name}: 100 s at {speed:g} km/h, {r_m.m} tracks, {r_m.revolutions} revolutions: "
              f"{t_m:.3f} s, {t_m / t_tyre:.2f}x the one-track tyre's {t_tyre:.3f} s "
              f"({t_m / r_m.revolutions / (t_tyre / r_tyre.revolutions):.2f}x per revolution)")


if __name__ == "__main__":
    main()
