"""
A wheelset from an FE modal table and a measured track receptance
=================================================================

An engineer's own mechanics in the wear loop (docs/theory/receptance.rst): the wheelset's
modes at its two contacts as an FE modal table, the track as a measured receptance with 1 %
noise (both made by ``examples/data/make_receptance_data.py`` from the package's own
builders), coupled through the Hertz springs into K = (C^-1 + R_wheelset + R_track)^-1.
The measured receptance is fitted by a stable rational model; the fit's residual and the
data's stated uncertainty give each band edge a speed interval in which the true edge lies.
"""
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from stability.presets import load_params
from stability.sweep import stability_map
from stability.uncertainty import band_error_fields

# the example data beside the gallery (run from examples/gallery, the repository, or as a file)
here = Path(globals().get("__file__", "plot_receptance_data.py")).resolve().parent
DATA = next(p for p in (here.parent / "data", Path.cwd().parent / "data", Path.cwd() / "examples" / "data")
            if (p / "wheelset_receptance.toml").exists())

model = load_params(DATA / "wheelset_receptance.toml")
print(model.bodies[0].source.frequency_hz, "Hz: the wheelset's modes")

# %%
# The measured track receptance against its fit (magnitude and phase of each rail's entry;
# the two rails are not coupled, so the off-diagonal entries are zero and not drawn).
track = model.bodies[1].source
fig = track.plot()

# %%
# The bands of polygon orders 1-30 between 100 and 400 km/h, with the speed interval of every
# edge (the shaded ends) from the fit residual plus the data's 1 % uncertainty.
tm = stability_map(model, 100, 400, dv=2.0, kmax=30)
rows, statement = band_error_fields(model, tm.bands)
print(statement)

fig, ax = plt.subplots(figsize=(8, 6), constrained_layout=True)
colours = {1: "C0", 2: "C3"}
for b, r in zip(tm.bands, rows):
    if b.branch != "chain":                   # the chain bands (branch_index: which branch)
        continue
    y = b.k + (0.15 if b.branch_index == 2 else -0.15)
    ax.plot([b.v_from, b.v_to], [y, y], color=colours.get(b.branch_index, "k"), lw=1.5)
    for side in ("v_from_range", "v_to_range"):
        if r[side] is not None:
            lo, hi = r[side]
            ax.plot([lo, hi], [y, y], color=colours.get(b.branch_index, "k"), lw=6, alpha=0.35,
                    solid_capstyle="butt")
for j, label in ((1, "branch 1 (wheels staggered)"), (2, "branch 2 (wheels aligned)")):
    ax.plot([], [], color=colours[j], lw=1.5, label=label)
ax.plot([], [], color="0.5", lw=6, alpha=0.35, label="edge interval (data error)")
ax.set_xlabel("speed [km/h]")
ax.set_ylabel("polygon order k [-]")
ax.set_xlim(100, 400)
ax.set_ylim(0, 31)
ax.grid(True, alpha=0.3)
fig.legend(loc="outside lower center", ncols=3, fontsize=8)
ax.set_title("Unstable bands of the wheelset from data, with edge intervals")

widths = [(r[s][1] - r[s][0]) / (0.5 * (r[s][0] + r[s][1])) for r in rows
          for s in ("v_from_range", "v_to_range") if r[s] is not None]
print(f"{len(widths)} edges; median interval width {100 * np.median(widths):.2f} % of the speed; "
      f"{sum(r['undecided'] for r in rows)} bands undecided by the data, "
      f"{sum(r['extrapolated'] for r in rows)} extrapolated")
