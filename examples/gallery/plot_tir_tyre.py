"""
Your own tyre from an MF-Tyre property file (.tir)
==================================================

Tyre data usually arrive as an MF-Tyre property file.  Here we write one with
:func:`stability.tir.write_tir` (from the thesis' chapter-4 test tyre), edit it as a tyre
engineer would for another tyre (a heavier belt and a stiffer cornering response), read it
back onto a base set with :func:`stability.tir.load_tir`, and compare the two tyres'
stability maps.
"""
# %%
# Write a property file
# ---------------------
import tempfile
import warnings
from pathlib import Path

import matplotlib.pyplot as plt

from stability import load_preset, stability_map
from stability.tir import TirWarning, load_tir, write_tir

base = load_preset("test-tyre")
folder = Path(tempfile.mkdtemp())
path = folder / "my-tyre.tir"
with warnings.catch_warnings():
    # the thesis' Magic Formula form and MF 5.2 differ only in camber terms: say so once
    warnings.simplefilter("ignore", TirWarning)
    write_tir(base, path)
print("\n".join(path.read_text().splitlines()[:30]))

# %%
# Edit it: another tyre
# ---------------------
# A heavier belt (BELT_MASS) and a larger cornering stiffness coefficient (PKY1).
text = path.read_text()
lines = []
for line in text.splitlines():
    key = line.split("=")[0].strip()
    if key == "BELT_MASS":
        line = "BELT_MASS                = 9.6                      $ belt mass [kg]"
    elif key == "PKY1":
        line = "PKY1                     = -17.0"
    lines.append(line)
path.write_text("\n".join(lines) + "\n")

# %%
# Read it onto a base set
# -----------------------
# The file goes on top of the base set.  With the measured belt frequency ``fn`` [Hz] the
# sidewall and residual stiffnesses follow from the file's vertical stiffness (eqs.
# 4.4-4.5); ``speed`` [km/h] is where the effective rolling radius is evaluated.
res = load_tir(path, base=base, fn=71.0, speed=125.0)
print(res.summary())
mine = res.model
print(f"belt mass {mine.mb} kg, cb = {float(mine.cb):.4g} N/m, cr = {float(mine.cr):.4g} N/m, "
      f"Cwear = {float(mine.cwear):.4g}")

# %%
# Compare the maps
# ----------------
fig, axes = plt.subplots(1, 2, figsize=(11, 4.5), sharey=True)
for ax, model, title in ((axes[0], base, "test tyre (thesis ch. 4)"),
                         (axes[1], mine, "my tyre (.tir)")):
    smap = stability_map(model, 60.0, 140.0, dv=1.0, kmax=8, progress=False)
    smap.plot(ax=ax)
    ax.set_title(title)
    print(title, [(b.k, round(b.v_from, 3), round(b.v_to, 3)) for b in smap.bands])
fig.tight_layout()
plt.show()
