"""The general wear loop (docs/theory/general-loop.rst, docs/theory/patch.rst, docs/theory/wear-laws.rst): a
fourth mass, a contact patch.

1. A quarter car with a cab on a mount (a fourth mass), entered twice: as the TOML
   vehicle ``examples/cab_vehicle.toml`` (state-space matrices) and as a python-control
   system built here from the mass, spring and damper matrices.  Both give the same
   roots; its stability map is drawn beside the thesis quarter car's
   (``docs/example-cab.png``).
2. The thesis tyre's map with a point contact and with a 0.12 m contact patch (uniform
   pressure): the band edges stay, the growth colours show the high spot numbers fade
   by F(j*k)^2 (``docs/example-patch.png``).

Run from the repository root:  python examples/general_wear_loop.py
"""
from __future__ import annotations

import pathlib

import matplotlib

matplotlib.use("Agg")

import control  # noqa: E402  (after selecting the off-screen backend)
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from stability import VehicleModel, find_roots, load_params, load_preset, stability_map  # noqa: E402
from stability.output import save_figure  # noqa: E402

HERE = pathlib.Path(__file__).resolve().parent
DOCS = HERE.parent / "docs"
CAB = dict(mc=30.0, cc=8.0e3, kc=400.0)      # cab mass [kg], mount stiffness [N/m], damping [Ns/m]


def cab_vehicle_from_control(qcar, mc, cc, kc):
    """The quarter car with a cab as a python-control state space, input w, output dFn."""
    mb, ma, ms, cb, cr, cs, kb, ks = (float(getattr(qcar, k)) for k in
                                      ("mb", "ma", "ms", "cb", "cr", "cs", "kb", "ks"))
    M = np.diag([mb, ma, ms, mc])
    K = np.array([[cb + cr, -cb, 0, 0], [-cb, cb + cs, -cs, 0], [0, -cs, cs + cc, -cc], [0, 0, -cc, cc]])
    C = np.array([[kb, -kb, 0, 0], [-kb, kb + ks, -ks, 0], [0, -ks, ks + kc, -kc], [0, 0, -kc, kc]])
    Mi = np.linalg.inv(M)
    A = np.block([[np.zeros((4, 4)), np.eye(4)], [-Mi @ K, -Mi @ C]])
    B = np.zeros((8, 1))
    B[4, 0] = cr / mb
    Cout = np.zeros((1, 8))
    Cout[0, 0] = -cr
    system = control.ss(A, B, Cout, [[cr]])
    Fn0 = (mb + ma + ms + mc) * float(qcar.g)
    return VehicleModel.from_control(system, Fn0=Fn0, r=float(qcar.r), name="quarter car with cab")


def main() -> None:
    qcar = load_preset("thesis-quarter-car")
    cab_ctrl = cab_vehicle_from_control(qcar, **CAB)
    cab_toml = load_params(HERE / "cab_vehicle.toml")
    V = np.array([40.0, 80.0, 112.0])
    a, b = find_roots(cab_ctrl, V, kmax=15), find_roots(cab_toml, V, kmax=15)
    print(f"cab vehicle, TOML against python-control: max |s difference| = "
          f"{np.max(np.abs(a.chain - b.chain)):.2e}; unstable roots {a.rhp_upper.tolist()}")

    maps = [stability_map(qcar, 10, 130, progress=False), stability_map(cab_toml, 10, 130, progress=False)]
    fig = plt.figure(figsize=(15, 6), constrained_layout=True)
    for i, (mp, title) in enumerate(zip(maps, ["thesis quarter car (3 masses)",
                                               "quarter car with a cab on a mount (4 masses)"])):
        ax = fig.add_subplot(1, 2, i + 1)
        mp.plot(ax=ax)
        ax.set_title(f"{title}: {len(mp.bands)} unstable bands", fontsize=11)
    save_figure(fig, DOCS / "example-cab.png")
    plt.close(fig)
    for mp in maps:
        print(f"{mp.model.name}: {len(mp.bands)} bands; k = 1 band "
              + ", ".join(f"{b.v_from:.2f}-{b.v_to:.2f} km/h" for b in mp.bands if b.k == 1))

    tyre = load_preset("thesis-tyre")
    point = stability_map(tyre, 10, 130, progress=False)
    patch = stability_map(tyre.replace(patch_length=0.12), 10, 130, progress=False)
    top = max(b.max_growth_per_rev for b in point.bands)          # one colour scale for both
    fig = plt.figure(figsize=(15, 6), constrained_layout=True)
    titles = ["point contact", "contact patch 2a = 0.12 m (uniform)"]
    for i, (mp, title) in enumerate(zip([point, patch], titles)):
        ax = fig.add_subplot(1, 2, i + 1)
        mp.plot(ax=ax, growth_max=top)
        ax.set_title(f"thesis tyre, {title}", fontsize=11)
    save_figure(fig, DOCS / "example-patch.png")
    plt.close(fig)
    for a, b in zip(point.bands, patch.bands):
        print(f"k = {a.k:2d}: edges moved {max(abs(a.v_from - b.v_from), abs(a.v_to - b.v_to)):.1e} km/h, "
              f"peak growth {a.max_growth_per_rev:.3e} -> {b.max_growth_per_rev:.3e} per revolution "
              f"(x{b.max_growth_per_rev / a.max_growth_per_rev:.4f})")


if __name__ == "__main__":
    main()
