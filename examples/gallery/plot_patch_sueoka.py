"""
A contact patch, and Sueoka's wear law
======================================

Two refinements of the thesis tyre's wear loop.  A contact patch of length 2a replaces
the point contact by a weighted mean over the patch, the filter F(s): to first order the
band edges stay, and each band's growth is scaled by F(jk)^2.  Sueoka's global wear law
(more force, more wear) replaces Veen's local law: the bands stay where Veen's are and all
growth rates scale with the ratio of the two wear coefficients.
"""
# %%
# The filter of a 0.12 m patch
# ----------------------------
import matplotlib.pyplot as plt
import numpy as np

from stability import find_roots, load_preset, stability_map
from stability.patch import patch_angle, patch_filter

tyre = load_preset("thesis-tyre")
phi = float(patch_angle(0.12, tyre.r))          # half-angle a/r [rad]
k = np.arange(1, 31)
fig, ax = plt.subplots(figsize=(7, 3.5))
for pressure in ("uniform", "parabolic"):
    F = patch_filter(1j * k, phi, pressure)[0].real
    ax.semilogy(k, F**2, "o-", ms=3, label=f"{pressure} pressure")
ax.set_xlabel("spot number k [-]")
ax.set_ylabel("F(jk)$^2$ [-]")
ax.set_title("growth factor of a 0.12 m contact patch, r = 0.3 m")
ax.legend()
fig.tight_layout()
plt.show()

# %%
# Maps with and without the patch
# -------------------------------
point = stability_map(tyre, 30.0, 130.0, dv=1.0, kmax=15, progress=False)
patch = stability_map(tyre.replace(patch_length=0.12), 30.0, 130.0, dv=1.0, kmax=15,
                      progress=False)
print(" k   edge shift [km/h]   peak growth ratio   F(jk)^2")
for a, b in zip(point.bands, patch.bands):
    F2 = patch_filter(1j * a.k, phi)[0].real ** 2
    shift = max(abs(a.v_from - b.v_from), abs(a.v_to - b.v_to))
    print(f"{a.k:2d}   {shift:17.2e}   {b.max_growth_per_rev / a.max_growth_per_rev:17.4f}"
          f"   {F2:7.4f}")
fig, axes = plt.subplots(1, 2, figsize=(11, 4.5), sharey=True)
point.plot(ax=axes[0])
axes[0].set_title("point contact")
patch.plot(ax=axes[1])
axes[1].set_title("0.12 m contact patch")
fig.tight_layout()
plt.show()

# %%
# The chain's asymptote moves onto the imaginary axis
# ---------------------------------------------------
# With the patch F(jk) -> 0 as k grows, so Re s_k -> 0 from below: the loop is only
# marginally stable at high spot numbers.
for label, model in (("point contact", tyre), ("patch", tyre.replace(patch_length=0.12))):
    roots = find_roots(model, 112.0, kmax=80)
    print(f"{label:14s} Re s_80 = {roots.chain[80].real:.3e}")

# %%
# Sueoka's global law
# -------------------
# Set by the tread life: a uniform wear of 0.16 mm per 1000 km.  The wear coefficient is
# kappa_s = n*U0/Fn0.
sueoka = tyre.replace(wear_law="sueoka", uniform_wear=0.16)
print(f"kappa: Veen {float(tyre.kappa):.3e} m/N, Sueoka {float(sueoka.kappa):.3e} m/N, "
      f"ratio {float(sueoka.kappa / tyre.kappa):.3e}")
s_map = stability_map(sueoka, 30.0, 130.0, dv=1.0, kmax=15, progress=False)
for a, b in zip(point.bands, s_map.bands):
    print(f"k = {a.k:2d}: edges move {max(abs(a.v_from - b.v_from), abs(a.v_to - b.v_to)):.1e} "
          f"km/h, growth ratio {b.max_growth_per_rev / a.max_growth_per_rev:.3e}")
