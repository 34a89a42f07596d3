"""What the work budget costs: each compute function's estimate against the work it guards.

Every compute function estimates its work before it starts (stability.budget); this
prints the time of that estimate beside the computation of the same request (the
README's default map, a chart slice's map, a simulation), as a ratio in the same run.

Run:  python benchmarks/bench_budget.py
"""
import time

from simulate.simulator import simulate, simulation_work
from stability import budget, load_preset
from stability.sweep import stability_map


def best(f, repeat):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    return min(times)


def main():
    tyre = load_preset("thesis-tyre")
    cases = [
        ("map 10..130 km/h, dv 0.1, k 1..15",
         lambda: budget.check_work(budget.map_work(tyre, 10.0, 130.0, 0.1, 15)),
         lambda: stability_map(tyre, 10.0, 130.0, dv=0.1, kmax=15, progress=False)),
        ("map 100..110 km/h, dv 1, k 1..5 (a chart slice)",
         lambda: budget.check_work(budget.map_work(tyre, 100.0, 110.0, 1.0, 5)),
         lambda: stability_map(tyre, 100.0, 110.0, dv=1.0, kmax=5, progress=False)),
        ("simulation 112 km/h, 10 s",
         lambda: budget.check_work(simulation_work(tyre, 112.0, 10.0)),
         lambda: simulate(tyre, 112.0, 10.0)),
    ]
    for name, estimate, work in cases:
        t_est = best(estimate, 20)
        t_work = best(work, 2)
        print(f"{name}: estimate {t_est * 1e3:.2f} ms, work {t_work:.3f} s, "
              f"estimate/work = {t_est / t_work:.2%}")


if __name__ == "__main__":
    main()
