"""Regenerate every picture the README and the user guide show, from the public library API.

Each figure is computed first (the result object holds the numbers) and drawn by
its ``.plot()``; files are written atomically.  Run from the repository root:

    python docs/make_figures.py            # all figures
    python docs/make_figures.py map chart  # some of them

Figures (docs/):

* ``stability-map.png`` - Sueoka's chart of the thesis tyre, 10-130 km/h, k = 1..15;
* ``stability-map-quarter-car.png`` - the same for the thesis quarter car;
* ``stability-chart-kb.png`` - unstable regions against sidewall damping kb;
* ``wear-sim-tyre-112.png`` - simulated wear of the thesis tyre at 112 km/h, 100 s;
* ``locus-quarter-car-112.png`` - the encirclement locus of the quarter car at 112 km/h;
* ``example-cab.png``, ``example-patch.png`` - the general wear loop of
  ``examples/general_wear_loop.py``: a four-mass vehicle, a contact patch;
* ``example-wheelset.png`` - wheel polygonisation, ``examples/railway_wheelset.py``:
  polygon order against speed, 100-400 km/h, with the left/right phase;
* ``example-diagonal.png`` - diagonal wear, ``examples/diagonal_wear.py``: the two-rib
  tyre's bands with their modes and the simulated tread unrolled.
"""
from __future__ import annotations

import pathlib
import sys

import matplotlib

matplotlib.use("Agg")

from simulate import simulate  # noqa: E402  (after selecting the off-screen backend)
from stability import encirclement_locus, load_preset, stability_map  # noqa: E402
from stability import stability_chart  # noqa: E402
from stability.output import write_plot  # noqa: E402

DOCS = pathlib.Path(__file__).resolve().parent


def figure_map():
    write_plot(stability_map(load_preset("thesis-tyre"), 10, 130, progress=False),
               DOCS / "stability-map.png")


def figure_map_quarter_car():
    write_plot(stability_map(load_preset("thesis-quarter-car"), 10, 130, progress=False),
               DOCS / "stability-map-quarter-car.png")


def figure_chart():
    write_plot(stability_chart(load_preset("thesis-tyre"), "kb", (50, 400), 10, 130, progress=False),
               DOCS / "stability-chart-kb.png")


def figure_sim():
    write_plot(simulate(load_preset("thesis-tyre"), 112.0, 100.0), DOCS / "wear-sim-tyre-112.png")


def figure_locus():
    write_plot(encirclement_locus(load_preset("thesis-quarter-car"), 112.0),
               DOCS / "locus-quarter-car-112.png")


def figure_examples():
    import runpy
    runpy.run_path(str(DOCS.parent / "examples" / "general_wear_loop.py"), run_name="__main__")


def figure_wheelset():
    import runpy
    runpy.run_path(str(DOCS.parent / "examples" / "railway_wheelset.py"), run_name="__main__")


def figure_diagonal():
    import runpy
    runpy.run_path(str(DOCS.parent / "examples" / "diagonal_wear.py"), run_name="__main__")


FIGURES = {"map": figure_map, "map-quarter-car": figure_map_quarter_car, "chart": figure_chart,
           "sim": figure_sim, "locus": figure_locus, "examples": figure_examples,
           "wheelset": figure_wheelset, "diagonal": figure_diagonal}


def main(names) -> int:
    unknown = [n for n in names if n not in FIGURES]
    if unknown:
        print(f"unknown figure(s) {', '.join(unknown)}; choose from {', '.join(FIGURES)}",
              file=sys.stderr)
        return 2
    for name in names or FIGURES:
        FIGURES[name]()
        print(f"{name}: written")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
