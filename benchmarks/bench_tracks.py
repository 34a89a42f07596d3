"""Several-track maps (issue 21): the two-rib tyre against the one-track tyre, and the wheelset.

Prints:

* the two-track map with equal radii, :func:`stability.sweep.stability_map` of the
  ``two-rib-tyre`` preset (1201 speeds, 10-130 km/h, k = 1..15; certified roots of both
  branches, proven strip counts, exact band edges per branch, modes), and the one-track
  ``thesis-tyre`` map on the same grid in the same run, warm, best of 5; the ratio
  (target <= 3);
* the wheelset map with unequal radii (``railway-wheelset`` with dr = 1 mm, 301 speeds,
  100-400 km/h, orders 1..40: certified roots and counts per speed, band edges by
  bisection in speed) and, beside it, the equal-radii wheelset map on the same grid
  (target 60 s for the unequal one on the 2-core machine), their ratio, and the share of the
  unequal map spent in the general engine's proofs (discs and strips, :mod:`stability.delay`);
  the load average is printed beside it (the machine is shared).

Run:  python benchmarks/bench_tracks.py            (both parts)
      python benchmarks/bench_tracks.py --wheelset (the wheelset part only)
"""
import os
import sys
import time

from stability import load_preset
from stability.sweep import stability_map


def best_of(n, f):
    """Best wall time of n calls [s] and the last result."""
    best, out = float("inf"), None
    for _ in range(n):
        t0 = time.perf_counter()
        out = f()
        best = min(best, time.perf_counter() - t0)
    return best, out


def tyres():
    """The two-rib tyre map against the one-track tyre map."""
    tyre = load_preset("thesis-tyre")
    ribs = load_preset("two-rib-tyre")
    stability_map(tyre, 10, 130, kmax=15, progress=False)            # warm-up
    stability_map(ribs, 10, 130, kmax=15, progress=False)
    t1, m1 = best_of(5, lambda: stability_map(tyre, 10, 130, dv=0.1, kmax=15, progress=False))
    t2, m2 = best_of(5, lambda: stability_map(ribs, 10, 130, dv=0.1, kmax=15, progress=False))
    print(f"one-track tyre map    1201 speeds, k 1..15: {t1:7.3f} s, {len(m1.bands)} bands, "
          f"converged {m1.converged}")
    print(f"two-rib tyre map      1201 speeds, k 1..15: {t2:7.3f} s, {len(m2.bands)} bands, "
          f"converged {m2.converged}")
    print(f"ratio two-track / one-track: {t2 / t1:.2f} (target <= 3)")


def wheelset():
    """The wheelset map with unequal radii against the one with equal radii."""
    import stability.tracks_unequal as tu
    w = load_preset("railway-wheelset")
    t3, m3 = best_of(1, lambda: stability_map(w, 100, 400, dv=1.0, kmax=40, progress=False))
    print(f"wheelset, equal radii   301 speeds, orders 1..40: {t3:7.2f} s, {len(m3.bands)} bands, "
          f"converged {m3.converged}")
    wu = w.replace(dr=1e-3)
    spent = {"discs": 0.0, "strips": 0.0}

    def timed(name):
        """Wrap the engine's proof ``name`` of :class:`stability.tracks_unequal._Engine` with a clock."""
        f = getattr(tu._Engine, name)

        def g(*a, **k):
            """The wrapped proof."""
            t0 = time.perf_counter()
            out = f(*a, **k)
            spent[name] += time.perf_counter() - t0
            return out
        setattr(tu._Engine, name, g)
        return f
    orig = {name: timed(name) for name in spent}
    t4, m4 = best_of(1, lambda: stability_map(wu, 100, 400, dv=1.0, kmax=40, progress=False))
    for name, f in orig.items():
        setattr(tu._Engine, name, f)
    print(f"wheelset, dr = 1 mm     301 speeds, orders 1..40: {t4:7.2f} s, {len(m4.bands)} bands, "
          f"{len(m4.failed_velocities)} failed speed(s) (target 60 s); engine discs {spent['discs']:.1f} s, "
          f"strips {spent['strips']:.1f} s")
    print(f"ratio unequal / equal radii: {t4 / t3:.1f}; load average {os.getloadavg()[0]:.1f} on "
          f"{os.cpu_count()} cores")


def main():
    """Both parts, or the wheelset only with ``--wheelset``."""
    if "--wheelset" not in sys.argv[1:]:
        tyres()
    wheelset()


if __name__ == "__main__":
    main()
