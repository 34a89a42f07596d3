"""MF-Tyre property files (.tir): reading, Magic Formula versions, vertical data, writing.

The reference values here are computed independently of the package: the MF 5.2
and MF 6.1 lateral forces are written out again below from the published
equations (Pacejka 2002 / 2012, eqs. 4.E1-4.E30) in scalar ``math``, the load
curve stiffness by a finite difference of eq. 4.1, the rolling radius by the
residual of its defining equation.
"""
from __future__ import annotations

import json
import math
import warnings

import numpy as np
import pytest
from scipy.optimize import brentq

from stability import load_preset
from stability.errors import ParameterError
from stability.magic_formula import MagicFormula6, MagicFormula52
from stability.tir import TirWarning, load_tir, read_tir, write_tir

DEG = math.pi / 180.0

# ---------------------------------------------------------------- data
#: App. E of the thesis (Pacejka 2002, p. 614), MF 5.2, 205/60R15 91V at 2.2 bar.
APP_E = {"PCY1": 1.193, "PDY1": -0.990, "PDY2": 0.145, "PDY3": -11.23, "PEY1": -1.003,
         "PEY2": -0.537, "PEY3": -0.083, "PEY4": -4.787, "PKY1": -14.95, "PKY2": 2.130,
         "PKY3": -0.028, "PHY1": 0.003, "PHY2": -0.001, "PHY3": 0.075, "PVY1": 0.045,
         "PVY2": -0.024, "PVY3": -0.532, "PVY4": 0.039}

#: An MF 6.1 set with every 6.x term active (TNO sign convention).
MF61 = {"PCY1": 1.30, "PDY1": 0.90, "PDY2": -0.12, "PDY3": 4.5, "PEY1": -0.85, "PEY2": -0.40,
        "PEY3": 0.06, "PEY4": -5.5, "PEY5": -12.0, "PKY1": -15.3, "PKY2": 1.75, "PKY3": 0.35,
        "PKY4": 1.9, "PKY5": 0.8, "PKY6": -0.95, "PKY7": -0.25, "PHY1": 0.002, "PHY2": -0.0008,
        "PVY1": 0.03, "PVY2": -0.015, "PVY3": -0.35, "PVY4": 0.12, "PPY1": -0.6, "PPY2": 0.9,
        "PPY3": -0.12, "PPY4": 0.2, "PPY5": 0.4}
MF61_SCALING = {"LFZO": 1.05, "LCY": 0.98, "LMUY": 0.95, "LEY": 1.02, "LKY": 1.1, "LKYC": 0.9,
                "LHY": 1.2, "LVY": 0.8}
MF52_SCALING = {"LFZO": 0.95, "LCY": 1.03, "LMUY": 1.08, "LEY": 0.97, "LKY": 0.9, "LHY": 1.3,
                "LVY": 0.7, "LGAY": 1.15}

LOADS = (1500.0, 3200.0, 4000.0, 5600.0, 7500.0)
SLIPS = (-6.0, -1.0, 0.7, 3.0)          # deg
CAMBERS = (-3.0, 0.0, 2.5)              # deg


def tir_lines(fittyp, lateral, scaling=None, *, fnomin=4000.0, radius=0.313, longvl=16.7,
              inflpres=2.2e5, nompres=2.0e5, vertical=(), inertia=(), contact=()):
    """The lines of a clean property file (the quirk and refusal tests alter them)."""
    lines = ["[MDI_HEADER]", "FILE_TYPE = 'tir'", "FILE_VERSION = 3.0",
             "[UNITS]", "LENGTH = 'meter'", "FORCE = 'newton'", "ANGLE = 'radians'",
             "MASS = 'kg'", "TIME = 'second'",
             "[MODEL]", f"FITTYP = {fittyp}", f"LONGVL = {longvl!r}",
             "[DIMENSION]", f"UNLOADED_RADIUS = {radius!r}"]
    if fittyp in (61, 62):
        lines += ["[OPERATING_CONDITIONS]", f"INFLPRES = {inflpres!r}", f"NOMPRES = {nompres!r}"]
    if inertia:
        lines += ["[INERTIA]"] + [f"{k} = {v!r}" for k, v in inertia]
    lines += ["[VERTICAL]", f"FNOMIN = {fnomin!r}"] + [f"{k} = {v!r}" for k, v in vertical]
    if contact:
        lines += ["[CONTACT_PATCH]"] + [f"{k} = {v!r}" for k, v in contact]
    if scaling:
        lines += ["[SCALING_COEFFICIENTS]"] + [f"{k} = {v!r}" for k, v in scaling.items()]
    lines += ["[LATERAL_COEFFICIENTS]"] + [f"{k} = {v!r}" for k, v in lateral.items()]
    return lines


def write(tmp_path, lines, name="tyre.tir", newline="\n"):
    p = tmp_path / name
    p.write_bytes((newline.join(lines) + newline).encode("latin-1"))
    return p


def quiet_load(path, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", TirWarning)
        return load_tir(path, **kw)


# ---------------------------------------------------------------- independent Magic Formulas
def fy_mf52(c, s, Fz, alpha, gamma, Fz0=4000.0):
    """MF 5.2 / PAC2002 pure lateral force with scaling factors (Pacejka 2002), scalar."""
    L = {k: s.get(k, 1.0) for k in ("LFZO", "LCY", "LMUY", "LEY", "LKY", "LHY", "LVY", "LGAY")}
    gy = gamma * L["LGAY"]
    fz0 = Fz0 * L["LFZO"]
    d = (Fz - fz0) / fz0
    shy = (c["PHY1"] + c["PHY2"] * d) * L["LHY"] + c["PHY3"] * gy
    ay = alpha + shy
    cy = c["PCY1"] * L["LCY"]
    dy = (c["PDY1"] + c["PDY2"] * d) * (1 - c["PDY3"] * gy * gy) * L["LMUY"] * Fz
    sgn = 1.0 if ay > 0 else (-1.0 if ay < 0 else 0.0)
    ey = (c["PEY1"] + c["PEY2"] * d) * (1 - (c["PEY3"] + c["PEY4"] * gy) * sgn) * L["LEY"]
    ky = c["PKY1"] * fz0 * math.sin(2 * math.atan(Fz / (c["PKY2"] * fz0))) * (1 - c["PKY3"] * abs(gy)) * L["LKY"]
    by = ky / (cy * dy)
    svy = Fz * ((c["PVY1"] + c["PVY2"] * d) * L["LVY"] + (c["PVY3"] + c["PVY4"] * d) * gy) * L["LMUY"]
    return dy * math.sin(cy * math.atan(by * ay - ey * (by * ay - math.atan(by * ay)))) + svy


def fy_mf61(c, s, Fz, alpha, gamma, p, p0, Fz0=4000.0, raw_ey=None):
    """MF 6.1 pure lateral force, Pacejka (2012) 4.E19-4.E30, no turn slip, scalar."""
    L = {k: s.get(k, 1.0) for k in ("LFZO", "LCY", "LMUY", "LEY", "LKY", "LKYC", "LHY", "LVY")}
    ta, sg = math.tan(alpha), math.sin(gamma)
    fz0 = Fz0 * L["LFZO"]
    d = (Fz - fz0) / fz0
    dp = (p - p0) / p0
    kya = (c["PKY1"] * fz0 * (1 + c["PPY1"] * dp) * (1 - c["PKY3"] * abs(sg))
           * math.sin(c["PKY4"] * math.atan(Fz / fz0 / ((c["PKY2"] + c["PKY5"] * sg ** 2) * (1 + c["PPY2"] * dp))))
           * L["LKY"])
    svyg = Fz * (c["PVY3"] + c["PVY4"] * d) * sg * L["LKYC"] * L["LMUY"]
    kyg0 = Fz * (c["PKY6"] + c["PKY7"] * d) * (1 + c["PPY5"] * dp) * L["LKYC"]
    shy = (c["PHY1"] + c["PHY2"] * d) * L["LHY"] + (kyg0 * sg - svyg) / kya
    svy = Fz * (c["PVY1"] + c["PVY2"] * d) * L["LVY"] * L["LMUY"] + svyg
    ay = ta + shy
    cy = c["PCY1"] * L["LCY"]
    muy = (c["PDY1"] + c["PDY2"] * d) * (1 + c["PPY3"] * dp + c["PPY4"] * dp ** 2) * (1 - c["PDY3"] * sg ** 2) * L["LMUY"]
    dy = muy * Fz
    sgn = 1.0 if ay > 0 else (-1.0 if ay < 0 else 0.0)
    ey = (c["PEY1"] + c["PEY2"] * d) * (1 + c["PEY5"] * sg ** 2 - (c["PEY3"] + c["PEY4"] * sg) * sgn) * L["LEY"]
    if raw_ey is not None:
        raw_ey.append(ey)
    ey = min(ey, 1.0)                                   # "Ey <= 1" (4.E24)
    by = kya / (cy * dy)
    return dy * math.sin(cy * math.atan(by * ay - ey * (by * ay - math.atan(by * ay)))) + svy


# ---------------------------------------------------------------- MF 5.2
@pytest.fixture(scope="module")
def app_e_file(tmp_path_factory):
    # Re terms that make Re = UNLOADED_RADIUS = 0.3 m (Table 3.1's r): no radius warning
    vertical = [("VERTICAL_STIFFNESS", 2.0e5), ("Q_RE0", 1.0), ("BREFF", 0.0), ("DREFF", 0.0),
                ("FREFF", 0.0)]
    return write(tmp_path_factory.mktemp("appe"), tir_lines(52, APP_E, radius=0.3, vertical=vertical))


@pytest.mark.parametrize("fittyp", [6, 21, 52])
def test_mf52_file_gives_the_pacejka2002_variant(app_e_file, tmp_path, fittyp):
    path = app_e_file
    if fittyp != 52:
        path = write(tmp_path, [ln.replace("FITTYP = 52", f"FITTYP = {fittyp}")
                                for ln in app_e_file.read_text().splitlines()])
    res = load_tir(path)
    assert res.version == "MF 5.2" and res.fittyp == fittyp and isinstance(res.mf, MagicFormula52)
    ref = load_preset("swift-205-60R15").replace(variant="pacejka2002")
    Fz = np.array(LOADS)[:, None, None]
    a = np.deg2rad(SLIPS)[None, :, None]
    g = np.deg2rad(CAMBERS)[None, None, :]
    F1, d1 = res.mf.lateral_force_and_derivative(Fz, a, g)
    F0, d0 = ref.lateral_force_and_derivative(Fz, a, g)
    np.testing.assert_allclose(F1, F0, rtol=1e-12, atol=0)
    np.testing.assert_allclose(d1, d0, rtol=1e-12, atol=0)
    np.testing.assert_allclose(res.mf.lateral_force(Fz, a, g), ref.lateral_force(Fz, a, g), rtol=1e-12, atol=0)
    # Cwear (eq. 3.22) of the thesis tyre, at its toe and at a cambered operating point
    for gamma in (0.0, 1.5):
        shipped = load_preset("thesis-tyre").replace(mf_variant="pacejka2002", gamma=gamma)
        from_file = load_tir(path, base=load_preset("thesis-tyre").replace(gamma=gamma)).model
        assert from_file.r == shipped.r == 0.3
        assert from_file.cwear == pytest.approx(shipped.cwear, rel=1e-12, abs=0)


def test_mf52_scaling_factors_against_independent_equations(tmp_path):
    res = quiet_load(write(tmp_path, tir_lines(52, APP_E, MF52_SCALING)))
    assert res.defaulted == ()
    for Fz in LOADS:
        for a in SLIPS:
            for g in CAMBERS:
                ref = fy_mf52(APP_E, MF52_SCALING, Fz, a * DEG, g * DEG)
                assert res.mf.lateral_force(Fz, a * DEG, g * DEG) == pytest.approx(ref, rel=1e-12)


# ---------------------------------------------------------------- MF 6.1 / 6.2
@pytest.fixture(scope="module")
def mf61_file(tmp_path_factory):
    return write(tmp_path_factory.mktemp("mf61"), tir_lines(61, MF61, MF61_SCALING))


def test_mf61_against_independent_equations(mf61_file):
    res = quiet_load(mf61_file)
    assert res.version == "MF 6.1" and isinstance(res.mf, MagicFormula6)
    assert (res.mf.pi, res.mf.pi0) == (2.2e5, 2.0e5)        # dpi = 0.1: pressure terms act
    n = 0
    for Fz in LOADS:
        for a in SLIPS:
            for g in CAMBERS:
                ref = fy_mf61(MF61, MF61_SCALING, Fz, a * DEG, g * DEG, 2.2e5, 2.0e5)
                assert res.mf.lateral_force(Fz, a * DEG, g * DEG) == pytest.approx(ref, rel=1e-12)
                n += 1
    assert n == 60
    # vectorised call and the simulator's load curve give the same numbers
    Fz = np.array(LOADS)
    ref = [fy_mf61(MF61, MF61_SCALING, f, -1.0 * DEG, 2.5 * DEG, 2.2e5, 2.0e5) for f in Fz]
    np.testing.assert_allclose(res.mf.lateral_force(Fz, -1.0 * DEG, 2.5 * DEG), ref, rtol=1e-12)
    np.testing.assert_allclose(res.mf.load_curve(-1.0 * DEG, 2.5 * DEG)(Fz), ref, rtol=1e-12)


def test_mf61_pressure_set_and_mf62(mf61_file, tmp_path):
    res = quiet_load(mf61_file, pressure=2.6e5)
    assert res.from_file["pi"].startswith("pressure argument")
    for Fz, a, g in [(2500.0, 2.0, -2.0), (6000.0, -4.0, 1.0)]:
        ref = fy_mf61(MF61, MF61_SCALING, Fz, a * DEG, g * DEG, 2.6e5, 2.0e5)
        assert res.mf.lateral_force(Fz, a * DEG, g * DEG) == pytest.approx(ref, rel=1e-12)
    # the pressure terms matter: at INFLPRES the force is different
    assert abs(quiet_load(mf61_file).mf.lateral_force(2500.0, 2 * DEG, -2 * DEG)
               - res.mf.lateral_force(2500.0, 2 * DEG, -2 * DEG)) > 1.0
    # MF 6.2 has the same pure lateral force (only the epsilon guard of 4.E27 differs)
    p62 = write(tmp_path, tir_lines(62, MF61, MF61_SCALING))
    r62 = quiet_load(p62)
    assert r62.version == "MF 6.2" and r62.mf.variant == "mf62"
    ref = fy_mf61(MF61, MF61_SCALING, 4500.0, 1.5 * DEG, 1.0 * DEG, 2.2e5, 2.0e5)
    assert r62.mf.lateral_force(4500.0, 1.5 * DEG, 1.0 * DEG) == pytest.approx(ref, rel=1e-12)


def test_mf61_curvature_limited_to_one(tmp_path):
    c = {**MF61, "PEY1": 0.9, "PEY2": 0.5, "PEY3": -0.3}      # Ey > 1 at high load
    mf = quiet_load(write(tmp_path, tir_lines(61, c, MF61_SCALING))).mf
    raw = []
    for Fz in LOADS:
        for a in SLIPS:
            ref = fy_mf61(c, MF61_SCALING, Fz, a * DEG, 1.0 * DEG, 2.2e5, 2.0e5, raw_ey=raw)
            assert mf.lateral_force(Fz, a * DEG, 1.0 * DEG) == pytest.approx(ref, rel=1e-12)
    assert sum(e > 1 for e in raw) >= 3 and sum(e < 1 for e in raw) >= 3   # both sides exercised


@pytest.mark.parametrize("which", ["mf52", "mf61", "mf61-limited"])
def test_analytic_dFy_dFz_against_central_difference(which, tmp_path):
    if which == "mf52":
        mf = quiet_load(write(tmp_path, tir_lines(52, APP_E, MF52_SCALING))).mf
    elif which == "mf61":
        mf = quiet_load(write(tmp_path, tir_lines(61, MF61, MF61_SCALING))).mf
    else:
        c = {**MF61, "PEY1": 0.9, "PEY2": 0.5, "PEY3": -0.3}
        mf = quiet_load(write(tmp_path, tir_lines(61, c, MF61_SCALING))).mf
    for Fz in LOADS:
        for a in SLIPS:
            for g in CAMBERS:
                h = 1e-4 * Fz
                fd = (mf.lateral_force(Fz + h, a * DEG, g * DEG)
                      - mf.lateral_force(Fz - h, a * DEG, g * DEG)) / (2 * h)
                F, dF = mf.lateral_force_and_derivative(Fz, a * DEG, g * DEG)
                assert F == pytest.approx(mf.lateral_force(Fz, a * DEG, g * DEG), rel=1e-15)
                assert dF == pytest.approx(fd, rel=1e-7, abs=1e-9)


def test_model_carries_mf61_and_set_replaces_its_coefficients(mf61_file):
    model = quiet_load(mf61_file).model
    m2 = model.replace(pKy4=2.0, LKYC=1.0, pi=2.4e5)
    assert (m2.mf.pKy4, m2.mf.LKYC, m2.mf.pi) == (2.0, 1.0, 2.4e5)
    assert m2.parameters()["pKy4"] == 2.0 and m2.parameters()["mf_variant"] == "mf61"
    with pytest.raises(ParameterError, match="pHy3.*not a coefficient of the mf61"):
        model.replace(pHy3=0.1)
    with pytest.raises(ParameterError, match="mf_variant"):
        model.replace(mf_variant="thesis")
    with pytest.raises(ParameterError, match="pi0"):
        model.replace(pi0=-1.0)
    with pytest.raises(ParameterError, match="LKYC.*not a coefficient of the thesis"):
        load_preset("thesis-tyre").replace(LKYC=1.0)


# ---------------------------------------------------------------- vertical data
#: Table 4.1's load curve in the file's dimensionless form, R0 = re = 0.31 m, FNOMIN = 4000 N,
#: LONGVL = 16.7 m/s (docs/theory/tir.rst's conversion, inverted).
R0, FZ0, V0 = 0.31, 4000.0, 16.7
TABLE_41 = {"qFz1": 2.0e5, "qFz2": 5.5e5, "qV1": 1.1e-7, "qV2": 8.0e-4}
CH4_VERTICAL = [("Q_FZ1", TABLE_41["qFz1"] * R0 / FZ0), ("Q_FZ2", TABLE_41["qFz2"] * R0 ** 2 / FZ0),
                ("Q_V1", TABLE_41["qV1"] * V0 ** 2 / R0 ** 3), ("Q_V2", TABLE_41["qV2"] * V0 / R0)]


def test_chapter4_load_curve_and_fn_give_section9_cb_cr(tmp_path):
    q = dict(CH4_VERTICAL)
    assert (q["Q_FZ1"], q["Q_FZ2"]) == pytest.approx((15.5, 13.21375), rel=1e-12)   # "typical TNO numbers"
    path = write(tmp_path, tir_lines(52, APP_E, radius=R0, longvl=V0, vertical=CH4_VERTICAL,
                                     inertia=[("BELT_MASS", 8.85)]))
    test_tyre = load_preset("test-tyre")
    base = test_tyre.replace(mb=4.6, cb=1e6, cr=3e5)          # the file must set these
    with pytest.warns(TirWarning, match="UNLOADED_RADIUS"):
        res = load_tir(path, base=base, fn=71.0, speed=125.0)
    for k, v in TABLE_41.items():
        assert res.load_curve[k] == pytest.approx(v, rel=1e-12)
    m = res.model
    assert m.mb == 8.85 and m.r == R0 and res.Fn0 == pytest.approx(3500.0, rel=1e-12)
    # the shipped test-tyre set (stiffness_from_load_curve with Table 4.1) ...
    assert m.cb == pytest.approx(test_tyre.cb, rel=1e-10)
    assert m.cr == pytest.approx(test_tyre.cr, rel=1e-10)
    assert (m.cb, m.cr, res.ctot) == pytest.approx((1.480e6, 2.81e5, 2.364e5), rel=2e-3)
    # ... and independently: ctot = dFz/drho of eq. 4.1 by a central difference at the static load
    Om = 125.0 / 3.6 / R0

    def Fz(rho):
        x = rho + 1.1e-7 * Om ** 2
        return (1 + 8e-4 * Om) * (5.5e5 * x ** 2 + 2e5 * x)

    rho0 = brentq(lambda x: Fz(x) - 3500.0, 0.0, 0.1, xtol=1e-15)
    ctot = (Fz(rho0 + 1e-7) - Fz(rho0 - 1e-7)) / 2e-7
    assert res.ctot == pytest.approx(ctot, rel=1e-9)
    assert m.cb + m.cr == pytest.approx(8.85 * (2 * math.pi * 71.0) ** 2, rel=1e-12)   # eq. 4.4
    assert m.cb * m.cr / (m.cb + m.cr) == pytest.approx(ctot, rel=1e-9)               # eq. 4.5
    assert m.fn == pytest.approx(71.0, rel=1e-12)
    assert set(res.from_file) >= {"mb", "r", "cb", "cr"} and "kb" in res.from_base
    # without fn, cb and cr stay the base set's
    res2 = quiet_load(path, base=base, speed=125.0)
    assert (res2.model.cb, res2.model.cr) == (1e6, 3e5) and "cb" in res2.from_base
    assert res2.ctot == pytest.approx(ctot, rel=1e-9)


def test_q_fz1_from_vertical_stiffness(tmp_path):
    Cz, qfz2 = 2.1e5, 12.0
    path = write(tmp_path, tir_lines(61, MF61, vertical=[("VERTICAL_STIFFNESS", Cz), ("Q_FZ2", qfz2)],
                                     inertia=[("BELT_MASS", 7.0)], inflpres=2.0e5))
    # at Fn0 = FNOMIN and no speed terms, the load curve's slope is Cz by construction
    base = load_preset("thesis-tyre").replace(Fl0=4000.0 - 7.0 * 9.81)
    res = quiet_load(path, base=base, speed=50.0)
    assert res.load_curve["qFz1"] == pytest.approx(math.sqrt((Cz * 0.313 / 4000) ** 2 - 4 * qfz2) * 4000 / 0.313, rel=1e-12)
    assert res.ctot == pytest.approx(Cz, rel=1e-12)
    # linear spring (no Q_FZ2): cb, cr with fn satisfy eqs. 4.4 and 4.5
    path = write(tmp_path, tir_lines(52, APP_E, vertical=[("VERTICAL_STIFFNESS", Cz)],
                                     inertia=[("BELT_MASS", 7.0)]), name="lin.tir")
    m = quiet_load(path, base=base, fn=90.0).model
    assert m.cb * m.cr / (m.cb + m.cr) == pytest.approx(Cz, rel=1e-12)
    assert m.cb + m.cr == pytest.approx(7.0 * (2 * math.pi * 90.0) ** 2, rel=1e-12) and m.cb > m.cr


def test_effective_rolling_radius(tmp_path):
    terms = {"VERTICAL_STIFFNESS": 2.2e5, "PFZ1": 0.7, "BREFF": 8.4, "DREFF": 0.27,
             "FREFF": 0.07, "Q_RE0": 0.9974, "Q_V1": 7.7e-4}
    path = write(tmp_path, tir_lines(61, MF61, vertical=list(terms.items())))
    base = load_preset("thesis-tyre")
    with warnings.catch_warnings():
        warnings.simplefilter("error", TirWarning)             # no radius warning
        res = load_tir(path, base=base, speed=120.0)
    Re, Fn0, v = res.model.r, base.Fn0, 120.0 / 3.6
    Cz = 2.2e5 * (1 + 0.7 * 0.1)                                # dpi = 0.1
    rhs = (0.313 * (0.9974 + 7.7e-4 * (v / Re * 0.313 / 16.7) ** 2)
           - 4000.0 / Cz * (0.27 * math.atan(8.4 * Fn0 / 4000.0) + 0.07 * Fn0 / 4000.0))
    assert Re == pytest.approx(rhs, rel=1e-13)
    assert 0.29 < Re < 0.313 and "effective rolling radius" in res.radius_method


def test_contact_length_reported(tmp_path):
    p6 = write(tmp_path, tir_lines(61, MF61, vertical=[("VERTICAL_STIFFNESS", 2.0e5)],
                                   contact=[("Q_RA1", 0.55), ("Q_RA2", 0.65)]), name="c6.tir")
    res = quiet_load(p6)
    Fn0 = load_preset("thesis-tyre").Fn0
    x = Fn0 / (2.0e5 * 0.313)
    assert res.contact_length == pytest.approx(2 * 0.313 * (0.65 * x + 0.55 * math.sqrt(x)), rel=1e-13)
    p5 = write(tmp_path, tir_lines(52, APP_E, vertical=[("Q_A1", 0.49), ("Q_A2", 1.6)]), name="c5.tir")
    res = quiet_load(p5)
    y = Fn0 / 4000.0
    assert res.contact_length == pytest.approx(2 * 0.313 * (1.6 * y + 0.49 * math.sqrt(y)), rel=1e-13)
    assert "contact length" in res.summary()
    assert quiet_load(write(tmp_path, tir_lines(52, APP_E), name="n.tir")).contact_length is None


# ---------------------------------------------------------------- writer
def test_writer_round_trip_thesis_tyre(tmp_path):
    tyre = load_preset("thesis-tyre")
    path = tmp_path / "thesis.tir"
    with pytest.warns(TirWarning, match="camber"):
        write_tir(tyre, path)
    with warnings.catch_warnings():
        warnings.simplefilter("error", TirWarning)
        res = load_tir(path, base=load_preset("test-tyre"), fn=float(tyre.fn))
    m = res.model
    for k in ("mb", "r", "cb", "cr"):
        assert getattr(m, k) == pytest.approx(getattr(tyre, k), rel=1e-12), k
    assert {k: v for k, v in m.mf.coefficients().items() if k in tyre.mf.coefficients()} == tyre.mf.coefficients()
    # written as MF 5.2: the same force at zero camber (the thesis' operating point) ...
    a = np.deg2rad([-1.0, 2.0])
    np.testing.assert_allclose(m.mf.lateral_force(np.array([[3000.0], [4000.0]]), a, 0.0),
                               tyre.mf.lateral_force(np.array([[3000.0], [4000.0]]), a, 0.0), rtol=1e-12)
    # ... and the same Cwear on the same base
    back = load_tir(path, base=tyre, fn=float(tyre.fn)).model
    assert back.cwear == pytest.approx(tyre.cwear, rel=1e-12)


def test_writer_round_trip_mf61_quarter_car(mf61_file, tmp_path):
    qc = quiet_load(mf61_file, base=load_preset("thesis-quarter-car")).model
    path = tmp_path / "qc.tir"
    write_tir(qc.replace(mf_variant="mf62"), path)
    back = quiet_load(path, base=load_preset("thesis-quarter-car"), fn=float(qc.fn))
    assert back.fittyp == 62 and back.mf.variant == "mf62"
    assert back.mf.coefficients() == qc.mf.coefficients()            # exact: repr round trip
    for k in ("mb", "r", "cb", "cr"):
        assert getattr(back.model, k) == pytest.approx(getattr(qc, k), rel=1e-12)
    # a bare Magic Formula set needs a radius
    with pytest.raises(ParameterError, match="radius"):
        write_tir(qc.mf, tmp_path / "bare.tir")
    write_tir(qc.mf, tmp_path / "bare.tir", radius=0.3)
    assert quiet_load(tmp_path / "bare.tir").mf.coefficients() == qc.mf.coefficients()
    with pytest.warns(TirWarning, match="swapped"):
        write_tir(qc.replace(cb=2e5, cr=3e5), tmp_path / "swap.tir")
    # one tyre per file; nothing written on refusal
    with pytest.raises(ParameterError, match="array"):
        write_tir(load_preset("thesis-tyre").replace(kb=np.array([100.0, 200.0])), tmp_path / "arr.tir")
    assert not (tmp_path / "arr.tir").exists()


# ---------------------------------------------------------------- files as writers produce them
def _fortran(line):
    k, _, v = line.partition("=")
    try:
        x = float(v)
    except ValueError:
        return line
    return f"{k}= " + f"{x:.16E}".replace("E", "D")


QUIRKS = {
    "header lines": lambda L: ["!:FILE_TYPE: TIR", "!: a comment = with [brackets]", "!"] + L,
    "dollar comments": lambda L: [("$------ section " + ln) if ln.startswith("[") else "" for ln in L[:1]]
    + [ln + ("  $ comment = 1.0 [x]" if "=" in ln else "  $ section") for ln in L],
    "quoted strings": lambda L: L[:3] + ["PROPERTY_FILE_FORMAT = 'MF $ 61'", 'TYRESIDE = "LEFT"',
                                         "FILE_FORMAT = ASCII"] + L[3:],
    "keys and sections in any case": lambda L: [ln.lower() if i % 2 else ln.title() for i, ln in enumerate(L)],
    "sections in any order": lambda L: _reorder(L),
    "Fortran exponents": lambda L: [_fortran(ln) for ln in L],
    "Windows line ends": lambda L: L,                     # written with \r\n below
    "tables and tabs": lambda L: L + ["[SHAPE]", "{radial width}", " 1.0    0.0", " 1.0\t0.4",
                                      " 0.9D+00 9.0e-1"] + ["[TAB]", "KEY\t=\t1.5"],
}


def _reorder(lines):
    blocks, cur = [], []
    for ln in lines:
        if ln.startswith("[") and cur:
            blocks.append(cur)
            cur = []
        cur.append(ln)
    blocks.append(cur)
    return [ln for b in reversed(blocks) for ln in b]


@pytest.mark.parametrize("quirk", sorted(QUIRKS))
def test_files_as_writers_produce_them(quirk, tmp_path):
    clean = tir_lines(61, MF61, MF61_SCALING, vertical=[("VERTICAL_STIFFNESS", 2.0e5)],
                      inertia=[("BELT_MASS", 7.1)])
    ref = quiet_load(write(tmp_path, clean, name="clean.tir"))
    lines = QUIRKS[quirk](list(clean))
    path = write(tmp_path, lines, newline="\r\n" if quirk == "Windows line ends" else "\n")
    if quirk == "Windows line ends":
        assert b"\r\n" in path.read_bytes()
    res = quiet_load(path)
    assert res.mf.coefficients() == ref.mf.coefficients()
    assert (res.model.mb, res.model.r, res.fittyp, res.defaulted) == (7.1, ref.model.r, 61, ())
    if quirk == "quoted strings":
        entries = read_tir(path).entries
        assert entries[("MDI_HEADER", "PROPERTY_FILE_FORMAT")].value == "MF $ 61"
        assert entries[("MDI_HEADER", "TYRESIDE")].value == "LEFT"


def test_missing_scaling_factors_default_to_one(tmp_path):
    scaling = {k: v for k, v in MF61_SCALING.items() if k not in ("LKYC", "LMUY")}
    res = quiet_load(write(tmp_path, tir_lines(61, MF61, scaling)))
    assert res.defaulted == ("LMUY", "LKYC") and res.mf.LMUY == res.mf.LKYC == 1.0
    ref = fy_mf61(MF61, scaling, 3000.0, 2 * DEG, 1 * DEG, 2.2e5, 2.0e5)
    assert res.mf.lateral_force(3000.0, 2 * DEG, 1 * DEG) == pytest.approx(ref, rel=1e-12)
    res = quiet_load(write(tmp_path, tir_lines(52, APP_E), name="none.tir"))
    assert res.defaulted == ("LFZO", "LCY", "LMUY", "LEY", "LKY", "LHY", "LVY", "LGAY")


# ---------------------------------------------------------------- refusals
def _index(lines, prefix):
    return next(i for i, ln in enumerate(lines) if ln.startswith(prefix))


def _replace(prefix, new):
    def f(L):
        i = _index(L, prefix)
        return L[:i] + [new] + L[i + 1:], i + 1, new.split("=")[0].split()[0] if new.split() else prefix
    return f


def _delete(prefix, section):
    def f(L):
        L = [ln for ln in L if not ln.startswith(prefix)]
        return L, _index(L, section) + 1, prefix.split()[0]
    return f


REFUSALS = {
    "malformed: no '='": (_replace("PKY4", "PKY4 1.9"), "malformed"),
    "malformed: two values": (_replace("PKY5", "PKY5 = 0.8 0.9"), "malformed"),
    "malformed: unterminated string": (_replace("FILE_TYPE", "FILE_TYPE = 'tir"), "unterminated"),
    "malformed: no value": (_replace("PEY5", "PEY5 ="), "no value"),
    "malformed: bad key": (_replace("PHY1", "1PHY = 0.002"), "malformed"),
    "missing PKY4 (6.1)": (_delete("PKY4 ", "[LATERAL_COEFFICIENTS]"), "required by the MF 6.1"),
    "missing PPY3 (6.1)": (_delete("PPY3 ", "[LATERAL_COEFFICIENTS]"), "required"),
    "missing FNOMIN": (_delete("FNOMIN ", "[VERTICAL]"), "required"),
    "missing NOMPRES": (_delete("NOMPRES ", "[OPERATING_CONDITIONS]"), "required"),
    "missing INFLPRES": (_delete("INFLPRES ", "[OPERATING_CONDITIONS]"), "give a pressure"),
    "missing UNLOADED_RADIUS": (_delete("UNLOADED_RADIUS ", "[DIMENSION]"), "required"),
    "missing FITTYP": (_delete("FITTYP ", "[MODEL]"), "required"),
    "non-finite nan": (_replace("PDY2", "PDY2 = nan"), "not finite"),
    "non-finite inf": (_replace("PKY6", "PKY6 = -Inf"), "not finite"),
    "non-finite overflow": (_replace("PVY1", "PVY1 = 1.0D+999"), "not finite"),
    "string for a number": (_replace("PCY1", "PCY1 = 'one'"), "must be a number"),
    "duplicate key": (lambda L: (L + ["PCY1 = 1.4"], len(L) + 1, "PCY1"), "given twice"),
    "units: length mm": (_replace("LENGTH", "LENGTH = 'mm'"), "not SI"),
    "units: angle deg": (_replace("ANGLE", "ANGLE = 'deg'"), "not SI"),
    "units: force lbf": (_replace("FORCE", "FORCE = 'pound_force'"), "not SI"),
    "FITTYP 5": (_replace("FITTYP", "FITTYP = 5"), "FITTYP = 5 is not supported"),
    "FITTYP 60": (_replace("FITTYP", "FITTYP = 60"), "FITTYP = 60 is not supported"),
    "FITTYP 61.5": (_replace("FITTYP", "FITTYP = 61.5"), "FITTYP = 61.5 is not supported"),
    "FNOMIN <= 0": (_replace("FNOMIN", "FNOMIN = -4000"), "must be > 0"),
    "LFZO <= 0": (_replace("LFZO", "LFZO = 0.0"), "must be > 0"),
}


@pytest.mark.parametrize("case", sorted(REFUSALS))
def test_refusals_name_file_line_and_key(case, tmp_path):
    change, words = REFUSALS[case]
    lines, line, key = change(tir_lines(61, MF61, MF61_SCALING))
    path = write(tmp_path, lines, name="bad.tir")
    with pytest.raises(ParameterError) as err:
        quiet_load(path)
    msg = str(err.value)
    assert "\n" not in msg
    assert msg.startswith(f"{path}:{line}: {key}: "), msg
    assert words in msg


def test_mf52_requires_phy3_and_refuses_a_pressure(tmp_path):
    lateral = {k: v for k, v in APP_E.items() if k != "PHY3"}
    lines = tir_lines(52, lateral)
    path = write(tmp_path, lines)
    with pytest.raises(ParameterError, match=rf"{path}:{_index(lines, '[LATERAL') + 1}: PHY3: required by the MF 5.2"):
        quiet_load(path)
    with pytest.raises(ParameterError, match="pressure"):
        quiet_load(write(tmp_path, tir_lines(52, APP_E), name="ok.tir"), pressure=2e5)


def test_phy3_in_an_mf61_file_is_ignored_with_a_warning(tmp_path):
    path = write(tmp_path, tir_lines(61, {**MF61, "PHY3": 0.05}, MF61_SCALING))
    with pytest.warns(TirWarning) as record:
        res = load_tir(path)
    assert any("PHY3 = 0.05 is not part of the MF 6.1" in str(w.message) for w in record)
    ref = fy_mf61(MF61, MF61_SCALING, 3000.0, 2 * DEG, 1 * DEG, 2.2e5, 2.0e5)
    assert res.mf.lateral_force(3000.0, 2 * DEG, 1 * DEG) == pytest.approx(ref, rel=1e-12)


def test_bad_arguments(mf61_file, tmp_path):
    with pytest.raises(ParameterError, match="cannot read"):
        load_tir(tmp_path / "absent.tir")
    with pytest.raises(ParameterError, match="fn = -1"):
        load_tir(mf61_file, fn=-1.0)
    with pytest.raises(ParameterError, match="no load curve"):
        quiet_load(mf61_file, fn=70.0)                 # the file has no vertical data


# ---------------------------------------------------------------- commands and report
def test_cli_bad_file_exit_2_one_line(tmp_path, capsys, monkeypatch):
    from stability.cli.map import main
    monkeypatch.chdir(tmp_path)
    lines = tir_lines(61, MF61)
    lines[_index(lines, "PKY4")] = "PKY4 1.9"
    bad = write(tmp_path, lines, name="bad.tir")
    code = main(["--tir", str(bad), "--vmin", "100", "--vmax", "110", "--dv", "5", "--kmax", "3",
                 "--out", "m.png", "--quiet"])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and "Traceback" not in err
    assert f"bad.tir:{_index(lines, 'PKY4') + 1}: PKY4: malformed" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.tir"]      # nothing written
    assert main(["--tir-fn", "70", "--quiet"]) == 2
    assert "need --tir" in capsys.readouterr().err


def test_cli_stability_map_with_tir_and_precedence(tmp_path, capsys):
    from stability.cli.common import model_from_arguments
    from stability.cli.map import build_parser, main
    path = write(tmp_path, tir_lines(52, APP_E, radius=R0, longvl=V0, vertical=CH4_VERTICAL,
                                     inertia=[("BELT_MASS", 8.85)]))
    out = tmp_path / "m.json"
    code = main(["--preset", "test-tyre", "--tir", str(path), "--tir-fn", "71", "--tir-speed", "125",
                 "--set", "pDy1=-1.05", "--vmin", "100", "--vmax", "110", "--dv", "5", "--kmax", "3",
                 "--out", str(tmp_path / "m.png"), "--json", str(out), "--quiet"])
    err = capsys.readouterr().err
    assert code == 0
    # one line (besides the wear-rate line: the thesis' nu means ~100 mm per 1000 km, and the
    # static load 3500 N against the file's FNOMIN 4000 N)
    assert "differs by -12 % from the file's FNOMIN = 4000.0 N" in err
    err = "".join(line + "\n" for line in err.splitlines()
                  if "tread per 1000 km" not in line and "FNOMIN" not in line)
    assert err.count("\n") == 1 and "warning:" in err and "UNLOADED_RADIUS" in err   # one line
    data = json.loads(out.read_text())
    test_tyre = load_preset("test-tyre")
    p = data["parameters"]
    assert p["mf_variant"] == "mf52" and p["pDy1"] == -1.05              # --set over the .tir
    assert p["cb"] == pytest.approx(test_tyre.cb, rel=1e-10) and p["Fl0"] == test_tyre.Fl0
    expect = quiet_load(path, base=test_tyre, fn=71.0, speed=125.0).model.replace(pDy1=-1.05)
    assert data["cwear"] == pytest.approx(expect.cwear, rel=1e-12)
    # precedence: preset, then .tir, then --set
    args = build_parser().parse_args(["--preset", "test-tyre", "--tir", str(path), "--set", "mb=9.0"])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", TirWarning)
        m = model_from_arguments(args)
    assert m.mb == 9.0 and m.alpha == test_tyre.alpha and m.mf.source == "tyre.tir"


def test_report_title_page_lists_the_file(mf61_file):
    from matplotlib.figure import Figure

    from reports.pdf import ReportData, _title_page
    from stability import stability_map
    model = quiet_load(mf61_file).model
    mp = stability_map(model, 100.0, 110.0, dv=5.0, kmax=3, progress=False)
    fig = Figure()
    _title_page(fig, ReportData(model, mp, [], {}, {}, {}, [], None))
    text = "\n".join(t.get_text() for t in fig.texts)
    assert "property file 'tyre.tir', FITTYP 61" in text
    assert "pKy4 1.9" in text and "pPy5 0.4" in text and "LKYC 0.9" in text


def test_result_plot_draws_the_force_of_the_file(mf61_file):
    import matplotlib
    matplotlib.use("Agg")
    res = quiet_load(mf61_file)
    ax = res.plot()
    assert "[deg]" in ax.get_xlabel() and "[N]" in ax.get_ylabel()
    line = next(ln for ln in ax.get_lines() if ln.get_label().startswith("Fn0"))
    a, F = line.get_xdata(), line.get_ydata()
    for i in (10, 120, 200):
        assert F[i] == pytest.approx(fy_mf61(MF61, MF61_SCALING, res.Fn0, a[i] * DEG, 0.0, 2.2e5, 2.0e5), rel=1e-12)


# ---------------------------------------------------------------- issue 23
@pytest.mark.parametrize("case", sorted(REFUSALS))
def test_cli_refusals_are_one_line_without_warnings(case, tmp_path, capsys):
    """13 refusals printed a warning (r = UNLOADED_RADIUS, PHY3 ignored) before the error:
    a refused file now gives its one line and nothing else."""
    from stability.cli.map import main
    change, words = REFUSALS[case]
    lines, _, key = change(tir_lines(61, {**MF61, "PHY3": 0.05}, MF61_SCALING))
    path = write(tmp_path, lines, name="bad.tir")
    code = main(["--tir", str(path), "--vmin", "100", "--vmax", "101", "--kmax", "3",
                 "--out", str(tmp_path / "m.png"), "--quiet"])
    err = capsys.readouterr().err
    assert code == 2 and len(err.splitlines()) == 1 and "warning" not in err, err
    assert words in err and key in err
    assert not (tmp_path / "m.png").exists()


def test_byte_order_mark_is_accepted(tmp_path):
    plain = write(tmp_path, tir_lines(61, MF61, MF61_SCALING), name="plain.tir")
    bom = tmp_path / "bom.tir"
    bom.write_bytes(b"\xef\xbb\xbf" + plain.read_bytes())
    a, b = quiet_load(plain), quiet_load(bom)
    assert a.mf.coefficients() == b.mf.coefficients() and a.model.r == b.model.r
    ref = fy_mf61(MF61, MF61_SCALING, 3000.0, 2 * DEG, 1 * DEG, 2.2e5, 2.0e5)
    assert b.mf.lateral_force(3000.0, 2 * DEG, 1 * DEG) == pytest.approx(ref, rel=1e-12)


@pytest.mark.parametrize("longvl, speed, words", [
    (0.0, None, "LONGVL = 0 m/s is outside"), (1e6, None, "LONGVL = 1e+06 m/s is outside"),
    (16.7, 1e6, "speed = 1000000.0 km/h"), (16.7, 0.0, "speed = 0.0 km/h"),
])
def test_reference_speed_and_evaluation_speed_are_checked(longvl, speed, words, tmp_path, capsys):
    """LONGVL = 0 (a ZeroDivisionError) and --tir-speed 1e6 exited 3; they are bad input."""
    vertical = [("VERTICAL_STIFFNESS", 2.0e5), ("Q_RE0", 1.0), ("BREFF", 0.0), ("DREFF", 0.0),
                ("FREFF", 0.0), ("Q_V1", 1e-4)]
    lines = tir_lines(52, APP_E, radius=0.3, vertical=vertical, longvl=longvl)
    path = write(tmp_path, lines)
    with pytest.raises(ParameterError) as err:
        quiet_load(path, speed=speed)
    assert words in str(err.value)
    from stability.cli.map import main
    argv = ["--tir", str(path), "--vmin", "100", "--vmax", "101", "--kmax", "3", "--quiet",
            "--out", str(tmp_path / "m.png")] + ([] if speed is None else ["--tir-speed", f"{speed:g}"])
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1 and words.split(" is")[0] in err


@pytest.mark.parametrize("extra", [["--set", "pKy2=0"], ["--set", "kappa=abc"], ["--tir-fn", "70"],
                                   ["--kmax", "500"], ["--json", ""]])
def test_a_warned_file_then_a_refusal_is_one_line(extra, tmp_path, capsys):
    """The file's own warning (r = UNLOADED_RADIUS) came before a later refusal: two lines."""
    from stability.cli.map import main
    path = write(tmp_path, tir_lines(61, MF61, MF61_SCALING))       # no rolling-radius terms
    code = main(["--tir", str(path), "--vmin", "100", "--vmax", "101", "--kmax", "3", "--quiet",
                 "--out", str(tmp_path / "m.png"), *extra])
    err = capsys.readouterr().err
    assert code == 2 and len(err.splitlines()) == 1 and "warning" not in err, err
