"""Wheel polygonisation of a railway wheelset (docs/theory/tracks.rst, issue 21 item 7a).

The ``railway-wheelset`` preset: a high-speed wheelset by its modes at the two contacts
(bounce and roll on the primary suspension, two bending modes), each rail a mass on a pad
on a sleeper on ballast, the linearised Hertz spring at each wheel, Archard wear from a
tread wear rate of 0.01 mm per 1000 km (Sueoka's law with n = 1).  The two wheels turn
together (equal radii), so every strip k (polygon order) holds two chain roots: the
in-phase branch (left and right wheel polygons aligned, mode (1, 1)) and the anti-phase
branch (staggered by half a wavelength, (1, -1)); the wheelset is symmetric, so these are
exact.

The figure ``docs/example-wheelset.png`` shows, left, the polygon order k = 1..40 against
speed 100-400 km/h from the certified roots (``stability.roots.find_roots``),
coloured by how fast the faster branch doubles where it grows (red: in phase, blue:
anti phase), the dominant order at each speed (black dots) and the lines of constant frequency
f = k*v/(2*pi*r) of the driving resonances (dashed); right, the growth of both branches
against the frequency k*v/(2*pi*r): the points of all speeds and orders fall on one curve
per branch, because to first order the growth depends on frequency only,
Re s ~ -kappa*Re(lambda_j(K(j*2*pi*f)))/(2*pi).

What drives which orders (numbers printed by this script; growth as the package states it
everywhere (docs/theory/delay-equation.rst, "How fast a spot pattern grows"): the amplitude
factor per 1000 km, x = e^(2*pi*Re s * 1e6/(2*pi*r)), and the distance over which the
polygon doubles):

* Orders 17-40 are driven by the in-phase P1 resonance, both wheels bouncing on the Hertz
  springs against the rails at about 643 Hz (K's pole; 2.9 % damping): the in-phase branch
  peaks at 635 Hz, x4.969 per 1000 km (it doubles in 432.4 km), the anti-phase branch at
  624 Hz, x4.408.  It dominates at every speed: the dominant order follows the 635 Hz
  line, k = 2*pi*r*635 Hz/v, from 40 at 165 km/h to 22 at 300 km/h and 16 at 400 km/h
  (there order 17 would be 654 Hz, past the peak, and order 16, at 615 Hz, is anti phase:
  x3.938); below 165 km/h that line lies beyond order 40, and the dominant order is the
  highest shown (100 km/h: order 40, 384 Hz, anti phase, x1.0996).
* The low orders k = 1-3 are driven by the wheelset's bounce and roll on the track (K's
  poles at 28.7 and 35.1 Hz): the in-phase branch peaks at 27 Hz (x1.0118 per 1000 km),
  the anti-phase branch at 32 Hz (x1.0122): a first-order polygon at 280 km/h (in phase)
  or a staggered one at 335 km/h; both are a hundred times slower than the P1 orders.
  The anti-phase branch has one more small peak at 117 Hz (x1.0067), below the second
  bending mode (K's pole at 130 Hz).
* Which branch is faster alternates with frequency: in phase at 6-28, 82-95, 121-358 and
  626-652 Hz, anti phase at 28-35, 95-121 and 358-626 Hz; both decay below 6 Hz, between
  35 and 82 Hz (around the first bending mode, 82.8 Hz) and above 652 Hz, where K is
  stiffness-like again (Re K > 0).

Run from the repository root:  python examples/railway_wheelset.py
"""
from __future__ import annotations

import math
import pathlib

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402  (after selecting the off-screen backend)
import numpy as np  # noqa: E402
from matplotlib.colors import LogNorm  # noqa: E402
from matplotlib.ticker import FixedLocator, FuncFormatter, NullLocator  # noqa: E402

from stability.calibration import amplitude_text, doubling_km  # noqa: E402
from stability.output import save_figure  # noqa: E402
from stability.tracks import railway_wheelset  # noqa: E402
from stability.roots import find_roots  # noqa: E402

HERE = pathlib.Path(__file__).resolve().parent
DOCS = HERE.parent / "docs"
SPEEDS = np.linspace(100.0, 400.0, 301)       # km/h
KMAX = 40


def wheelset_map(model=None):
    """The certified roots over 100-400 km/h, orders 1..40, with each cell's faster branch.

    Returns
    -------
    dict
        ``speeds`` [km/h], ``k``, ``efold`` (nV, kmax): ln of the amplitude factor per
        1000 km of the faster branch [-] (the factor is e^efold), ``growth`` (nV, kmax) its
        growth per revolution [-], ``in_phase`` (nV, kmax) bool (its mode has
        |phase| < 90 deg), ``freq`` (nV, kmax, 2) [Hz], ``branch_efold`` and
        ``branch_growth`` (nV, kmax, 2) per branch, ``branch_phase`` (nV, kmax, 2) [deg],
        ``model`` and the roots.
    """
    model = railway_wheelset() if model is None else model
    roots = find_roots(model, SPEEDS, kmax=KMAX)
    if roots.failed.any():
        raise RuntimeError(f"roots failed at {[float(SPEEDS[i]) for (i,) in sorted(roots.failures)]} km/h")
    r = float(model.radii[0])
    per_1000km = 1e6 / (2 * math.pi * r)                       # revolutions per 1000 km
    s = roots.branch_roots[:, 1:, :]                           # (nV, kmax, 2): strips 1..kmax
    efold = 2 * math.pi * s.real * per_1000km                  # ln(amplitude factor per 1000 km)
    growth = np.expm1(2 * math.pi * s.real)                    # growth per revolution
    phase = np.degrees(np.angle(roots.branch_modes[:, 1:, :, 1]))  # track 2 against track 1
    Om = SPEEDS / 3.6 / r
    freq = s.imag * Om[:, None, None] / (2 * math.pi)          # physical frequency [Hz]
    fast = np.argmax(efold, axis=2)
    pick = lambda a: np.take_along_axis(a, fast[..., None], axis=2)[..., 0]
    return {"model": model, "roots": roots, "speeds": SPEEDS, "k": np.arange(1, KMAX + 1),
            "efold": pick(efold), "growth": pick(growth), "in_phase": np.abs(pick(phase)) < 90.0,
            "freq": freq, "branch_efold": efold, "branch_growth": growth, "branch_phase": phase}


def driving_peaks(data):
    """Each branch's growth peaks (local maxima over frequency): (frequency [Hz], growth/rev [-])."""
    out = {}
    for name, inph in (("in phase", True), ("anti phase", False)):
        sel = (np.abs(data["branch_phase"]) < 90.0) == inph
        f, e = data["freq"][sel], data["branch_growth"][sel]
        order = np.argsort(f)
        f, e = f[order], e[order]
        # a peak of the collapsed curve: the largest growth within +-8 % in frequency
        peaks = []
        for i in np.argsort(-e):
            if e[i] <= 0 or any(abs(f[i] - p) < 0.08 * p for p, _ in peaks):
                continue
            near = (np.abs(f - f[i]) < 0.08 * f[i])
            if e[i] >= e[near].max():
                peaks.append((float(f[i]), float(e[i])))
            if len(peaks) == 4:
                break
        out[name] = sorted(peaks)
    return out


def plot(data, path):
    """The order-speed chart and the growth against frequency (``docs/example-wheelset.png``)."""
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(14, 6.5), constrained_layout=True,
                                 gridspec_kw={"width_ratios": [1.5, 1.0]})
    V, e = data["speeds"], data["efold"]
    r = float(data["model"].radii[0])
    dv = V[1] - V[0]
    ve = np.append(V - dv / 2, V[-1] + dv / 2)
    ke = np.arange(0.5, KMAX + 1.0)
    d = np.where(e > 0, 1000.0 * math.log(2.0) / np.where(e > 0, e, 1.0), np.nan)   # doubles in [km]
    pos = d[np.isfinite(d)]
    norm = LogNorm(vmin=pos.min(), vmax=min(pos.max(), pos.min() * 1e4))
    ax.set_facecolor("0.82")                    # stable cells (both branches decay) stay grey
    for inph, cmap, label in ((True, "Reds_r", "in phase (1, 1)"), (False, "Blues_r", "anti phase (1, -1)")):
        z = np.where(np.isfinite(d) & (data["in_phase"] == inph), d, np.nan)
        mesh = ax.pcolormesh(ve, ke, z.T, cmap=cmap, norm=norm, shading="flat", rasterized=True)
        cb = fig.colorbar(mesh, ax=ax, pad=0.01, fraction=0.04, extend="max")
        cb.set_label(f"faster branch {label}: doubles in [km]")
    dom = np.argmax(e, axis=1) + 1
    ax.plot(V, dom, "k.", ms=3, label="dominant order at each speed")
    styles = {"in phase": ("tab:red", "--"), "anti phase": ("navy", ":")}
    for name, pk in driving_peaks(data).items():
        for f, _ in pk:
            c, ls = styles[name]
            ax.plot(V, 2 * math.pi * r * f / (V / 3.6), ls, color=c, lw=1.4,
                    label=f"{f:.0f} Hz: peak of the {name} branch")
    ax.set_xlim(V[0] - dv / 2, V[-1] + dv / 2)
    ax.set_ylim(0.5, KMAX + 0.5)
    ax.set_xlabel("speed [km/h]")
    ax.set_ylabel("polygon order k (spots per revolution) [-]")
    ax.set_title(f"{data['model'].name}: unstable polygon orders (grey: both branches decay);\n"
                 "lines: constant frequency k*v/(2*pi*r) of the growth peaks")
    ax.legend(loc="upper right", fontsize=7, framealpha=0.9)
    for inph, c, label in ((True, "tab:red", "in phase (1, 1)"), (False, "tab:blue", "anti phase (1, -1)")):
        sel = (np.abs(data["branch_phase"]) < 90.0) == inph
        bx.plot(data["freq"][sel], data["branch_efold"][sel], ".", ms=2, color=c, label=label)
    bx.axhline(0.0, color="k", lw=0.8)
    bx.set_xscale("log")
    bx.set_yscale("symlog", linthresh=1e-3)     # y = ln(x/1000 km), labelled with x itself
    factors = (0.5, 0.9, 0.99, 0.999, 1.0, 1.001, 1.01, 1.1, 2.0, 5.0)
    bx.yaxis.set_major_locator(FixedLocator([math.log(x) for x in factors]))
    bx.yaxis.set_minor_locator(NullLocator())
    bx.yaxis.set_major_formatter(FuncFormatter(lambda y, _: f"{math.exp(y):.4g}"))
    bx.set_xlabel("frequency k*v/(2*pi*r) [Hz]")
    bx.set_ylabel("amplitude factor per 1000 km, x/1000 km [-] (1: neither grows nor decays)")
    bx.grid(alpha=0.3, which="both")
    bx.legend(fontsize=8, markerscale=4)
    bx.set_title("every (speed, order) of the map:\nthe growth depends on frequency only")
    save_figure(fig, path)
    plt.close(fig)


def main():
    data = wheelset_map()
    m = data["model"]
    r = float(m.radii[0])
    poles = m.poles()
    poles = sorted(poles[poles.imag > 0], key=abs)
    print("K's poles: " + ", ".join(f"{abs(p) / 2 / math.pi:.1f} Hz ({-p.real / abs(p) * 100:.1f} %)"
                                    for p in poles))
    for name, pk in driving_peaks(data).items():
        print(f"{name} branch peaks: " + ", ".join(
            f"{f:.0f} Hz (x{amplitude_text(g, r)} per 1000 km, doubles in {doubling_km(g, r):.4g} km)"
            for f, g in pk))
    dom = np.argmax(data["efold"], axis=1) + 1
    for v in (100, 165, 200, 300, 400):
        i = int(np.argmin(np.abs(data["speeds"] - v)))
        j = dom[i] - 1
        f = dom[i] * (v / 3.6) / (2 * math.pi * r)
        print(f"{v} km/h: dominant order {dom[i]} ({f:.0f} Hz, "
              f"{'in' if data['in_phase'][i, j] else 'anti'} phase, "
              f"x{amplitude_text(data['growth'][i, j], r)} per 1000 km)")
    plot(data, DOCS / "example-wheelset.png")
    print(f"figure: {DOCS / 'example-wheelset.png'}")


if __name__ == "__main__":
    main()
