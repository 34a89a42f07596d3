"""Unequal radii counted on det Z directly (issue 27): the realistic wheelset against the plain one.

Prints, in one run, for the ``railway-wheelset`` preset over 301 speeds (100-400 km/h, dv 1 km/h,
orders 1..40):

* the plain map (equal radii, point contact), the point-contact unequal map (``dr = 1 mm``) and
  the patched unequal map (``dr = 1 mm``, 12 mm contact patches), each by the library
  (:func:`stability.sweep.stability_map` in this process, after a warm-up, best of
  ``--repeat``) with its ratio to the plain map (target: patched / plain <= 10), the budget's
  estimate (:func:`stability.budget.track_map_work`) and how many discs and strips the direct
  form left to the loop form;
* the same three as the commands a user types (``stability-map ...``, a fresh process each,
  without ``--force``: the patched one must be priced within the budget), wall and CPU time;
* the load average before and after (the machine is shared: ratios in one run are the figures).

Run:  python benchmarks/bench_unequal.py [--repeat N] [--no-cli]
"""
import os
import resource
import subprocess
import sys
import tempfile
import time

from stability import load_preset
from stability.budget import track_map_work
from stability.sweep import stability_map

RANGE = (100.0, 400.0, 1.0, 40)          # vmin, vmax, dv [km/h], kmax
CASES = [("plain (equal radii, point contact)", {}, []),
         ("unequal, point contact (dr 1 mm)", {"dr": 1e-3}, ["--set", "dr=0.001"]),
         ("unequal, 12 mm patches (dr 1 mm)", {"dr": 1e-3, "patch_length": 0.012},
          ["--set", "dr=0.001", "--set", "patch_length=0.012"])]


def library(repeat):
    """Library times of the three maps [s], with the engine's fallbacks per map."""
    import stability.tracks_unequal as tu
    engines = []
    init = tu._Engine.__init__

    def counted(self, *a):
        """The engine's constructor, remembering the engine (for its fallback counters)."""
        init(self, *a)
        engines.append(self)
    tu._Engine.__init__ = counted
    base = load_preset("railway-wheelset")
    vmin, vmax, dv, kmax = RANGE
    out = []
    try:
        for _, kw, _ in CASES:                                        # warm-up, a short range each
            stability_map(base.replace(**kw), 200, 210, dv=dv, kmax=kmax, progress=False)
        for name, kw, _ in CASES:
            model = base.replace(**kw)
            best = float("inf")
            for _ in range(repeat):
                del engines[:]
                t0 = time.perf_counter()
                m = stability_map(model, vmin, vmax, dv=dv, kmax=kmax, progress=False)
                best = min(best, time.perf_counter() - t0)
            fb = {k: sum(e.fallbacks[k] for e in engines) for k in ("discs", "strips")}
            out.append((name, best, m, track_map_work(model, vmin, vmax, dv, kmax).seconds, fb))
    finally:
        tu._Engine.__init__ = init
    return out


def command(extra):
    """Wall and CPU time [s] of one ``stability-map`` run as a user types it, and its exit code."""
    exe = os.path.join(os.path.dirname(sys.executable), "stability-map")
    vmin, vmax, dv, kmax = RANGE
    argv = [exe, "--preset", "railway-wheelset", "--vmin", f"{vmin:g}", "--vmax", f"{vmax:g}",
            "--dv", f"{dv:g}", "--kmax", str(kmax)] + extra
    with tempfile.TemporaryDirectory() as tmp:
        c0 = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.perf_counter()
        p = subprocess.run(argv, cwd=tmp, capture_output=True, text=True)
        wall = time.perf_counter() - t0
        c1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (c1.ru_utime - c0.ru_utime) + (c1.ru_stime - c0.ru_stime)
    return wall, cpu, p.returncode, (p.stderr.strip().splitlines() or [""])[-1]


def main():
    """Both parts (``--no-cli``: the library part only)."""
    args = sys.argv[1:]
    repeat = int(args[args.index("--repeat") + 1]) if "--repeat" in args else 1
    load0 = os.getloadavg()
    print(f"load average before: {load0[0]:.2f} {load0[1]:.2f} {load0[2]:.2f} on {os.cpu_count()} cores")
    print("library, stability_map, 301 speeds 100..400 km/h, orders 1..40 "
          f"(best of {repeat}):")
    rows = library(repeat)
    t_plain = rows[0][1]
    for name, t, m, est, fb in rows:
        print(f"  {name:36s} {t:7.2f} s  x{t / t_plain:5.2f} of plain  budget {est:6.1f} s  "
              f"{len(m.bands):3d} bands  {len(m.failed_velocities)} failed speed(s)  "
              f"fallbacks: {fb['discs']} discs, {fb['strips']} strips")
    print(f"  ratio patched / plain: {rows[2][1] / t_plain:.2f} (target <= 10); "
          f"patched / point contact: {rows[2][1] / rows[1][1]:.2f}")
    if "--no-cli" not in args:
        print("command, stability-map --preset railway-wheelset --vmin 100 --vmax 400 --dv 1 --kmax 40 "
              "[...] (no --force):")
        cli = []
        for name, _, extra in CASES:
            wall, cpu, code, last = command(extra)
            cli.append((wall, cpu))
            print(f"  {name:36s} wall {wall:7.2f} s  cpu {cpu:7.2f} s  exit {code}"
                  + ("" if code == 0 else f": {last}"))
        print(f"  ratio patched / plain: wall {cli[2][0] / cli[0][0]:.2f}, cpu {cli[2][1] / cli[0][1]:.2f} "
              "(target <= 10)")
    load1 = os.getloadavg()
    print(f"load average after: {load1[0]:.2f} {load1[1]:.2f} {load1[2]:.2f}")


if __name__ == "__main__":
    main()
