"""General wear loop benchmark: the map of a four-mass vehicle and of a contact patch.

Prints the library map time (10-130 km/h, dv 0.1, k = 1..15, certified roots, proven
counts, exact bands) of

* the shipped thesis tyre (the baseline, in this run),
* the thesis tyre with a 0.12 m contact patch (uniform pressure),
* a quarter car with a cab on a mount (four masses) entered as a python-control system,

and each one's ratio to the tyre's time (target: within 2x).

Run:  python benchmarks/bench_general.py
"""
import pathlib
import runpy
import time

from stability import load_preset, stability_map

HERE = pathlib.Path(__file__).resolve().parent


def timed(model, reps=3):
    stability_map(model, 10, 130, progress=False)          # warm-up
    t0 = time.perf_counter()
    for _ in range(reps):
        mp = stability_map(model, 10, 130, progress=False)
    return (time.perf_counter() - t0) / reps, mp


def main():
    example = runpy.run_path(str(HERE.parent / "examples" / "general_wear_loop.py"))
    tyre = load_preset("thesis-tyre")
    cab = example["cab_vehicle_from_control"](load_preset("thesis-quarter-car"), **example["CAB"])
    t_tyre, m_tyre = timed(tyre)
    print(f"thesis tyre               {t_tyre:.3f} s, {len(m_tyre.bands)} bands (baseline)")
    for name, model in (("tyre, 0.12 m patch", tyre.replace(patch_length=0.12)),
                        ("4-mass vehicle (cab)", cab)):
        t, mp = timed(model)
        print(f"{name:25s} {t:.3f} s, {len(mp.bands)} bands, failed {len(mp.failed_velocities)}: "
              f"{t / t_tyre:.2f}x the tyre's time")


if __name__ == "__main__":
    main()
