"""
The thesis tyre at 112 km/h: from the map to the report
=======================================================

The thesis' reference case is its rigid-ring tyre (Table 3.1) at 112 km/h.  This example
follows it from the stability map to the PDF report: the map around the reference speed,
the certified roots at 112 km/h, the encirclement locus the thesis reads, a time
simulation that witnesses the roots, and the report that puts it all together.
"""
# %%
# The map
# -------
# A coarse speed grid is enough: the band edges are solved for exactly, whatever the
# grid (see the theory page on exact band edges).
import tempfile
from pathlib import Path

import matplotlib.pyplot as plt

from reports import build_report
from simulate import simulate
from stability import encirclement_locus, find_roots, load_preset, stability_map

tyre = load_preset("thesis-tyre")
smap = stability_map(tyre, 90.0, 125.0, dv=0.5, kmax=8, progress=False)
for band in smap.bands:
    print(f"k = {band.k}: {band.v_from:.6f} .. {band.v_to:.6f} km/h, "
          f"peak growth/rev {band.max_growth_per_rev:.3e} at {band.v_max_growth:.2f} km/h")
smap.plot()
plt.show()

# %%
# The roots at 112 km/h
# ---------------------
# Every root is certified: a disc of radius smaller than its distance to the imaginary
# axis is proven to hold exactly one zero.  At 112 km/h the 5-spot root is stable,
# ``Re s = -2.40e-6``: the thesis' reading "unstable" at this speed does not hold for the
# tyre model (its 5-spot band ends at 111.213 km/h).
roots = find_roots(tyre, 112.0, kmax=8)
print(roots.summary())
print("unstable roots (rhp_total):", int(roots.rhp_total))

# %%
# The encirclement locus
# ----------------------
# The thesis plots det A(j omega) and reads its encirclements by eye.  The locus shows that
# view beside a normalised one on a logarithmic radius, where every pass near the origin
# is visible; the winding is counted on a closed contour.
locus = encirclement_locus(tyre, 112.0)
print("winding:", locus.winding, " python-control's count:", locus.control_count)
locus.plot()
plt.show()

# %%
# The simulation
# --------------
# The thesis' reference simulation: a tyre initiation 1 cm long and 1 mm high, repeated
# every revolution (20 s here to keep the example short, the thesis runs 100 s).
sim = simulate(tyre, 112.0, 20.0, samples_per_rev=1024)
print("spots of the wear contour:", sim.spots)
sim.plot()
plt.show()

# %%
# The simulator is independent of the roots, which makes it their witness.  Started from
# a small wear pattern of ten harmonics, without initiation and without the thesis'
# clipping of negative increments (so the model is exactly linear), each harmonic decays
# by e^(2 pi Re s_k) - 1 per revolution.
import numpy as np  # noqa: E402

from simulate import Initiation  # noqa: E402

N = 2048
theta = 2 * np.pi * np.arange(N) / N
seed = 1e-6 * sum(np.cos(k * theta + 0.3 * k) for k in range(1, 11))
free = simulate(tyre, 112.0, 20.0, clip=False, initiation=Initiation(height=0.0),
                seed_wear=seed, samples_per_rev=N)
growth = free.harmonic_growth()
for k in (4, 5, 6):
    print(f"k = {k}: simulated growth/rev {growth[k]:.4e}, "
          f"from the root {float(roots.growth_per_rev[k]):.4e}")

# %%
# The report
# ----------
# ``build_report`` writes the PDF: map, band table, roots, loci, simulation and the
# cross-check of the three methods at each requested speed.
with tempfile.TemporaryDirectory() as folder:
    data = build_report(tyre, Path(folder) / "report.pdf", 100.0, 120.0, speeds=[112.0],
                        dv=0.5, kmax=8, progress=False)
    print("report written:", (Path(folder) / "report.pdf").stat().st_size > 0)
for check in data[0].cross:
    print(f"{check.speed} km/h: unstable spots from the roots {check.from_roots}, "
          f"winding {check.winding}, from the simulation {check.from_simulation}")
