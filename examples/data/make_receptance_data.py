"""Write the example receptance data of docs/guide/receptance.rst (run from anywhere).

Made by the package's own builders, so the numbers behind them are known:

* ``wheelset_modes.csv``: the railway-wheelset preset's four modes at its two contacts as an
  FE modal table (``frequency_hz,damping_ratio,modal_mass_kg,shape_1,shape_2``);
* ``track_receptance.csv``: the continuous rail of ``railway_wheelset(track="beam")`` (a UIC60
  rail on ballast, section 15's defaults) at the two wheels of one axle, 2-2000 Hz, with 1 %
  complex noise (seeded): a "measured" track receptance;
* ``thesis_tyre_belt.csv``: the thesis tyre's belt on its sidewall (Table 3.1: mb, cb, kb) as a
  one-contact modal table;
* ``wheelset_receptance.toml`` and ``thesis_tyre_receptance.toml``: parameter files that load them.
"""
from pathlib import Path

import numpy as np

from stability.frf import ModalTable, write_frf, write_modal_table
from stability.models import TyreModel
from stability.tracks import railway_wheelset

HERE = Path(__file__).resolve().parent
NOISE = 0.01                 # relative complex noise of the "measurement"
SEED = 2026


def main(folder: Path = HERE) -> None:
    """Write the CSV and TOML files into ``folder``."""
    folder = Path(folder)
    ws = railway_wheelset()
    write_modal_table(folder / "wheelset_modes.csv", ws.modal_table,
                      comment="The railway-wheelset preset's modes (bounce, roll, 1st and 2nd bending)\n"
                              "at the left and right contacts; made by examples/data/make_receptance_data.py")
    beam = railway_wheelset(track="beam")
    f = np.geomspace(2.0, 2000.0, 300)
    R = beam.rail.receptance(2j * np.pi * f)                       # (nf, 2, 2), zero between the rails
    rng = np.random.default_rng(SEED)
    noise = (rng.standard_normal(R.shape) + 1j * rng.standard_normal(R.shape)) / np.sqrt(2)
    R = R + NOISE * np.abs(R[:, :1, :1]) * noise * (np.abs(R) > 0)
    write_frf(folder / "track_receptance.csv", f, R,
              comment="Track receptance at the two wheels of one axle [m/N] (down per down force):\n"
                      "the continuous UIC60 rail on ballast of docs/theory/receptance.rst with 1 % complex\n"
                      f"noise (seed {SEED}); made by examples/data/make_receptance_data.py")
    tyre = TyreModel()
    fb = np.sqrt(tyre.cb / tyre.mb) / (2 * np.pi)                 # the belt on its sidewall [Hz]
    zeta = tyre.kb / (2 * np.sqrt(tyre.cb * tyre.mb))
    belt = ModalTable([fb], [zeta], [tyre.mb], [[1.0]])
    write_modal_table(folder / "thesis_tyre_belt.csv", belt,
                      comment="The thesis tyre's belt (Table 3.1: mb, cb, kb) on its sidewall, one contact")
    (folder / "wheelset_receptance.toml").write_text(f'''# The railway wheelset from an FE modal table and
# a measured track receptance
# (docs/guide/receptance.rst); the files beside this one come from make_receptance_data.py.
name = "wheelset-receptance"
model = "receptance"
source = "examples/data (made by the package's builders, with noise)"

[tracks]
radius = {ws.r}              # wheel radius [m]
Fn0 = {float(ws.Fn0[0])}             # static wheel load [N]
contact_stiffness = {ws.kH}  # linearised Hertz stiffness kH [N/m]
wear_law = "sueoka"         # Archard's law: Sueoka's global law with n = 1
n = 1.0
uniform_wear = {ws.uniform_wear}        # tread wear rate [mm per 1000 km]

[[body]]
name = "wheelset"
modes = "wheelset_modes.csv"

[[body]]
name = "track"
frf = "track_receptance.csv"
quantity = "receptance"
uncertainty = {NOISE}          # the measurement's relative error
''')
    (folder / "thesis_tyre_receptance.toml").write_text(f'''# The thesis tyre as one contact:
# its belt as an FE modal table on the residual spring cr.
name = "thesis-tyre-receptance"
model = "receptance"

[tracks]
radius = {tyre.r}
Fn0 = {float(tyre.Fn0)}          # Fl0 + mb*g [N]
contact_stiffness = {tyre.cr}   # cr [N/m]
alpha = {tyre.alpha}

[[body]]
name = "belt"
modes = "thesis_tyre_belt.csv"
''')


if __name__ == "__main__":
    main()
