"""Diagonal wear across the tread: the two-rib tyre with rib_split = 0.3 (docs/theory/tracks.rst).

The ``two-rib-tyre`` preset is the thesis tyre with a roll degree of freedom and two ribs
(shoulders) at +-b = +-0.07 m, each on half the residual stiffness; ``rib_split`` = 0.3
gives the ribs the wear coefficients 2*kappa*(1 +- 0.3), the asymmetry camber or toe give
the two shoulders.  The ribs turn together (equal radii), so each spot number k has two
chain roots: a branch driven by the belt's vertical mode (83 Hz, the thesis tyre's) and
one driven by its roll mode (55 Hz).  With equal ribs they are exactly in phase (1, 1) and
anti phase (1, -1); the split mixes them, so their modes take other amplitude ratios and
phases.

The figure ``docs/example-diagonal.png`` shows, left, the bands of both branches
(``stability.sweep.stability_map``: exact edges, the mode at each band's peak marked)
and, right, the simulated tread unrolled at the peak of the fastest band of the
roll-driven branch: the crests of rib 2 lie half a wavelength and a little more from rib
1's, so the spots run at an angle across the tread, diagonal wear.  The simulation uses
100 times the thesis' nu to show in 120 s what takes the real tyre a hundred times longer
(to first order the bands and modes do not depend on the size of kappa, only the growth
rates scale with it), a road initiation on rib 1 alone (a stone hit on one shoulder),
and the linear law without clipping, so the free growth of the mode is what remains.

Numbers (printed by this script, the thesis' nu, 10-130 km/h, k = 1..15):

* vertical (aligned) branch: the thesis tyre's bands (k = 5: 98.6-111.1 km/h, peak
  1.72e-5 per revolution at 108.6 km/h), modes +9.1 deg with rib 2 at 0.635 of rib 1 (the
  rib with the larger kappa wears more): spots nearly aligned across the tread, rib 2's
  offset r*0.159/k along the circumference (k = 5: 9.5 mm);
* roll (staggered) branch: narrow bands where the spot frequency is just above the roll
  frequency, about 56-58 Hz (k = 4: 91.5-93.9 km/h, k = 5: 73.2-75.1 km/h, ... k = 15:
  24.4-25.0 km/h), each peaking at 1.94e-5 per revolution, faster than the aligned
  bands; modes -173.9 deg with rib 2 at 0.58: each rib's spot opposite the other's
  trough, joined across the tread by lines at an angle.  Simulated at the k = 4 peak
  (93.4 km/h): rib 2's harmonic at -173.7 deg, its crests 43.4 deg (227 mm) along the
  circumference from rib 1's.

Run from the repository root:  python examples/diagonal_wear.py
"""
from __future__ import annotations

import math
import pathlib

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402  (after selecting the off-screen backend)

from simulate import Initiation, simulate  # noqa: E402
from simulate.plotting import plot_tread  # noqa: E402
from stability.output import save_figure  # noqa: E402
from stability.tracks import two_rib_tyre  # noqa: E402
from stability.sweep import stability_map  # noqa: E402

HERE = pathlib.Path(__file__).resolve().parent
DOCS = HERE.parent / "docs"
SPLIT = 0.3
NU_SCALE = 100.0            # the simulation's nu against the thesis' (time compression)
ROLL_K = 4                  # the roll branch's band simulated (spots per revolution)


def bands(model=None):
    """The two-rib tyre's stability map, 10-130 km/h, k = 1..15 (exact bands, modes at the peaks)."""
    model = two_rib_tyre(rib_split=SPLIT) if model is None else model
    return stability_map(model, 10.0, 130.0, dv=0.5, kmax=15, progress=False)


def roll_band(tm, k=ROLL_K):
    """The k-spot band whose mode is staggered (|phase| > 90 deg): the roll-driven branch.

    All its bands grow about equally (1.94e-5 per revolution); k = 4 (at 93 km/h) keeps
    the spots large on the picture.
    """
    stag = [b for b in tm.bands if b.k == k and abs(b.mode["phase_deg"][1]) > 90.0]
    return max(stag, key=lambda b: b.max_growth_per_rev)


def tread(model, speed):
    """The simulated tread at ``speed`` [km/h]: nu x NU_SCALE, road initiation on rib 1, 120 s."""
    fast = model.replace(nu=NU_SCALE * model.nu)
    return simulate(fast, speed, 120.0, initiation=Initiation(source="road", track=1), clip=False,
                    kmax=15)


def main():
    model = two_rib_tyre(rib_split=SPLIT)
    tm = bands(model)
    print(tm.bands_table())
    band = roll_band(tm)
    res = tread(model, band.v_max_growth)
    k, _, phase = res.crests()
    r = float(model.r)
    shift = -phase[1] / k
    md = band.mode
    print(f"simulated at {band.v_max_growth:.1f} km/h (peak of the k = {band.k} band, mode "
          f"{md['label']}: rib 2 at {md['ratio'][1]:.3f}, {md['phase_deg'][1]:+.1f} deg): "
          f"dominant harmonic {k}, rib 2's phase {phase[1]:+.1f} deg, its crests {shift:+.1f} deg "
          f"({math.radians(shift) * r * 1e3:+.0f} mm) from rib 1's")
    fig = plt.figure(figsize=(15, 6.5), constrained_layout=True)
    gs = fig.add_gridspec(1, 2, width_ratios=[1.0, 1.25])
    tm.plot(ax=fig.add_subplot(gs[0, 0]))
    ax = fig.add_subplot(gs[0, 1])
    plot_tread(res, ax)
    ax.set_title(f"simulated at {band.v_max_growth:.1f} km/h ({res.revolutions} revolutions, "
                 f"nu x {NU_SCALE:g}, road initiation on rib 1):\n" + ax.get_title(), fontsize=9)
    fig.suptitle(f"two-rib tyre, rib_split = {SPLIT}: bands of both branches and the diagonal "
                 "(staggered) spots of the roll branch")
    save_figure(fig, DOCS / "example-diagonal.png")
    plt.close(fig)
    print(f"figure: {DOCS / 'example-diagonal.png'}")


if __name__ == "__main__":
    main()
