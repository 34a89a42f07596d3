"""Receptance models (docs/theory/receptance.rst): the file formats, the rational fit, the coupling.

The references are written here, apart from the code they check: the lumped rail's poles from
its characteristic polynomial (np.roots), scipy's AAA for the fit's poles, the shipped
wheelset and thesis tyre for the coupled models.
"""
from __future__ import annotations

import math
import os

import numpy as np
import pytest
from scipy.interpolate import AAA

from stability.errors import ParameterError
from stability.fit import fit_receptance
from stability.frf import (FRFData, ModalTable, read_frf, read_modal_table, write_frf,
                           write_modal_table)
from stability.models import TyreModel
from stability.presets import load_params
from stability.receptance import (ReceptanceModel, ReceptanceVehicle, check_frequency_range, frf_body,
                                  modes_body, receptance_model)
from stability.sweep import stability_map
from stability.tracks import railway_wheelset
from stability.uncertainty import band_error_fields

HERE = os.path.dirname(__file__)
EXAMPLES = os.path.join(HERE, "..", "examples", "data")
F = np.geomspace(1.0, 3000.0, 400)            # the checks' band: 1-3000 Hz


def lumped_rail(f, ws):
    """The lumped rail's receptance, written from section 14's equations (down per down force)."""
    lam = 2j * np.pi * np.asarray(f)
    kp = ws.k_p + ws.c_p * lam
    kb = ws.k_b + ws.c_b * lam
    return 1.0 / (ws.m_r * lam ** 2 + kp * (ws.m_s * lam ** 2 + kb) / (ws.m_s * lam ** 2 + kp + kb))


def lumped_rail_poles(ws):
    """Roots of m_r*l^2*(m_s*l^2 + kp + kb) + kp*(m_s*l^2 + kb), kp, kb linear in l."""
    P = np.polynomial.polynomial
    kp, kb = [ws.k_p, ws.c_p], [ws.k_b, ws.c_b]
    Zs = P.polyadd(P.polyadd([0, 0, ws.m_s], kp), kb)
    den = P.polyadd(P.polymul([0, 0, ws.m_r], Zs), P.polymul(kp, P.polyadd([0, 0, ws.m_s], kb)))
    return np.roots(den[::-1])


def wheelset_as_data(noise=0.0, seed=1, uncertainty=0.0):
    """The preset's modes as a modal table and its lumped rail sampled as 2x2 receptance data."""
    ws = railway_wheelset()
    table = ModalTable(ws.mode_f, ws.mode_zeta, ws.mode_mass, np.array(ws.mode_shape))
    rr = lumped_rail(F, ws)
    if noise:
        rng = np.random.default_rng(seed)
        rr = rr[:, None] * (1 + noise * (rng.standard_normal((F.size, 2)) + 1j * rng.standard_normal((F.size, 2)))
                            / math.sqrt(2))
        R = np.zeros((F.size, 2, 2), complex)
        R[:, 0, 0], R[:, 1, 1] = rr[:, 0], rr[:, 1]
    else:
        R = rr[:, None, None] * np.eye(2)
    model = receptance_model([modes_body("wheelset", table), frf_body("rail", FRFData(F, R, uncertainty))],
                             ws.kH, ws.r, ws.Fn0, wear_law="sueoka", n=1.0, uniform_wear=ws.uniform_wear)
    return ws, model


# ---------------------------------------------------------------- readers
def test_modal_table_round_trip_and_receptance(tmp_path):
    t = ModalTable([0.0, 10.0, 80.0], [0.0, 0.05, 0.01], [100.0, 50.0, 20.0], [[1, 1], [1, -1], [0.5, 2]])
    write_modal_table(tmp_path / "m.csv", t, comment="three modes")
    u = read_modal_table(tmp_path / "m.csv", residual=1e-10)
    lam = 2j * np.pi * np.array([3.0, 40.0])
    R = u.receptance(lam)
    # by hand: the rigid mode 1/(m*lam^2), the others m*(lam^2 + 2 zeta w lam + w^2)
    w1, w2 = 2 * np.pi * 10, 2 * np.pi * 80
    ref = (np.einsum("k,ij->kij", 1 / (100 * lam ** 2), np.ones((2, 2)))
           + np.einsum("k,ij->kij", 1 / (50 * (lam ** 2 + 0.1 * w1 * lam + w1 ** 2)), np.array([[1, -1], [-1, 1]]))
           + np.einsum("k,ij->kij", 1 / (20 * (lam ** 2 + 0.02 * w2 * lam + w2 ** 2)), np.array([[.25, 1], [1, 4]]))
           + 1e-10 * np.eye(2))
    assert np.allclose(R, ref, rtol=1e-12, atol=0)
    A, B, C, D = u.state_space()
    ss = np.array([C @ np.linalg.solve(x * np.eye(A.shape[0]) - A, B) + D for x in lam])
    assert np.allclose(ss, ref, rtol=1e-10, atol=0)


@pytest.mark.parametrize("quantity, power", [("receptance", 0), ("mobility", 1), ("accelerance", 2)])
def test_frf_quantities(tmp_path, quantity, power):
    f = np.array([5.0, 10.0, 20.0, 40.0, 80.0])
    R = np.array([[[1 + 2j, 0.5], [0.5, 3 - 1j]]]) * 1e-9 / f[:, None, None]
    path = tmp_path / "r.csv"
    vals = R * (2j * np.pi * f[:, None, None]) ** power          # what the instrument recorded
    lines = ["# a comment", "frequency_hz," + ",".join(f"{ri}_{i}{j}" for i in (1, 2) for j in (1, 2)
                                                       for ri in ("re", "im"))]
    for x, v in zip(f, vals.reshape(f.size, -1)):
        lines.append(",".join([f"{x:.17g}"] + [f"{c:.17g}" for z in v for c in (z.real, z.imag)]))
    path.write_text("\n".join(lines) + "\n")
    got = read_frf(path, quantity=quantity, uncertainty=0.02)
    assert got.p == 2 and got.uncertainty == 0.02
    assert np.allclose(got.R, R, rtol=1e-14, atol=0)
    write_frf(tmp_path / "w.csv", f, R, quantity=quantity)
    assert np.allclose(read_frf(tmp_path / "w.csv", quantity=quantity).R, R, rtol=1e-11, atol=0)


def _refused(path, text, *words, reader=read_frf):
    path.write_text(text)
    with pytest.raises(ParameterError) as err:
        reader(path)
    msg = str(err.value)
    assert str(path) in msg
    for w in words:
        assert w in msg, msg
    return msg


def test_bad_data_is_refused_naming_file_line_column(tmp_path):
    p = tmp_path / "bad.csv"
    head = "frequency_hz,re_11,im_11\n"
    _refused(p, head + "1,1e-9,0\n2,nan,0\n3,1e-9,0\n4,1e-9,0\n", "line 3", "column 2", "re_11")
    _refused(p, head + "1,1e-9,0\n3,1e-9,0\n2,1e-9,0\n4,1e-9,0\n", "line 4", "column 1", "increasing")
    _refused(p, head + "1,1e-9,0\n2,1e-9\n3,1e-9,0\n4,1e-9,0\n", "line 3", "column 3", "missing")
    _refused(p, head + "1,1e-9,0\n2,1e-9,0,7\n3,1e-9,0\n4,1e-9,0\n", "line 3", "extra")
    _refused(p, "frequency_hz,re_11,im_11,re_12\n1,1,0,0\n", "line 1", "column")     # not 1 + 2 p^2
    _refused(p, "frequency_hz,re_11,im_11\n0,1e-9,0\n1,1e-9,0\n2,1e-9,0\n3,1e-9,0\n", "line 2", "> 0",
             reader=lambda q: read_frf(q, quantity="mobility"))
    mh = "frequency_hz,damping_ratio,modal_mass_kg,shape_1,shape_2\n"
    _refused(p, mh + "5,0.1,100,1,1\n8,0.1,-3,1,-1\n", "line 3", "column 3", "modal_mass_kg",
             reader=read_modal_table)
    _refused(p, mh + "5,-0.1,100,1,1\n", "line 2", "column 2", "damping_ratio", reader=read_modal_table)
    _refused(p, mh + "5,0.1,100,1\n", "line 2", "column 5", "missing", reader=read_modal_table)  # short shape
    _refused(p, mh + "8,0.1,100,1,1\n5,0.1,100,1,1\n", "line 3", "non-decreasing", reader=read_modal_table)
    _refused(p, "frequency_hz,damping,modal_mass_kg,shape_1\n5,0.1,100,1\n", "line 1", "column 2",
             reader=read_modal_table)


# ---------------------------------------------------------------- the fit
def test_fit_of_exactly_rational_data_is_exact_to_rounding():
    ws = railway_wheelset()
    R = lumped_rail(F, ws)
    fit = fit_receptance(F, R)
    assert fit.report.order == 4 and fit.report.converged
    assert fit.report.max < 1e-12
    ref = lumped_rail_poles(ws)
    assert np.allclose(np.sort_complex(fit.poles), np.sort_complex(ref), rtol=1e-9, atol=0)
    A, B, C, D = fit.state_space()                              # the real realisation
    lam = 2j * np.pi * np.array([0.5, 37.0, 4000.0])            # also outside the data
    ss = np.array([C @ np.linalg.solve(x * np.eye(A.shape[0]) - A, B) + D for x in lam])[:, 0, 0]
    assert np.all(np.isreal(A)) and np.allclose(ss, lumped_rail(lam / (2j * np.pi), ws), rtol=1e-10, atol=0)
    assert np.all(np.linalg.eigvals(A).real < 0)


def test_fit_poles_agree_with_scipy_aaa():
    """An independent rational approximant (AAA, interpolating) finds the same poles."""
    ws = railway_wheelset()
    R = lumped_rail(F, ws)
    vf = fit_receptance(F, R).poles
    aaa = AAA(2j * np.pi * F, R).poles()
    for p in vf:
        assert np.min(np.abs(aaa - p)) < 1e-6 * abs(p)


def test_fit_of_noisy_data_stops_at_the_noise_floor():
    ws = railway_wheelset()
    rng = np.random.default_rng(7)
    R = lumped_rail(F, ws) * (1 + 0.01 * (rng.standard_normal(F.size) + 1j * rng.standard_normal(F.size))
                              / math.sqrt(2))
    fit = fit_receptance(F, R)
    assert not fit.report.converged and "noise" in fit.report.message
    assert fit.report.order <= 8                  # the true order is 4; the noise is not fitted
    assert 0.008 < fit.report.rms < 0.012         # the residual is the noise (1 % RMS)
    # and the fit is nearer the truth than the data is
    truth = lumped_rail(F, ws)
    err = np.abs(fit.receptance(2j * np.pi * F)[:, 0, 0] - truth) / np.abs(truth)
    assert np.sqrt(np.mean(err ** 2)) < 0.004
    assert "order" in fit.report.statement() and "1-3000 Hz" in fit.report.statement()


def test_fit_refuses_a_bad_tolerance():
    with pytest.raises(ParameterError, match="tolerance"):
        fit_receptance(F, np.ones(F.size), tol=2.0)


# ---------------------------------------------------------------- coupled models: the checks
def test_wheelset_modes_and_sampled_lumped_rail_give_the_presets_bands():
    ws, model = wheelset_as_data()
    assert isinstance(model, ReceptanceModel) and model.m == 2
    a = stability_map(ws, 100, 400, 1.0, 40)
    b = stability_map(model, 100, 400, 1.0, 40)
    assert len(a.bands) == len(b.bands) > 50
    for x, y in zip(a.bands, b.bands):
        assert (x.k, x.branch_index) == (y.k, y.branch_index)
        assert abs(x.v_from - y.v_from) < 1e-3 and abs(x.v_to - y.v_to) < 1e-3
        assert abs(x.max_growth_per_rev - y.max_growth_per_rev) < 1e-6 * x.max_growth_per_rev


def test_noisy_data_intervals_contain_the_noise_free_edges():
    """1 % complex noise, stated as the data's uncertainty: each exact edge lies in its interval.

    (The map's table and JSON get these fields from the lead's wiring; this tests the function.)"""
    ws, model = wheelset_as_data(noise=0.01, seed=3, uncertainty=0.01)
    exact = stability_map(ws, 100, 400, 1.0, 30).bands
    noisy = stability_map(model, 100, 400, 1.0, 30).bands
    rows, statement = band_error_fields(model, noisy)
    assert "fit of rail" in statement
    widths, checked = [], 0
    for e in exact:
        for side in ("from", "to"):
            if getattr(e, f"open_{side}"):
                continue
            v = getattr(e, f"v_{side}")
            cands = [(abs(getattr(n, f"v_{side}") - v), r[f"v_{side}_range"]) for n, r in zip(noisy, rows)
                     if (n.k, n.branch_index) == (e.k, e.branch_index) and r[f"v_{side}_range"] is not None]
            assert cands, (e.k, e.branch_index, side, v)
            lo, hi = min(cands, key=lambda c: c[0])[1]
            assert lo <= v <= hi, (e.k, side, v, lo, hi)
            widths.append((hi - lo) / v)
            checked += 1
    assert checked > 40
    assert np.median(widths) < 0.05               # informative: well under 10 % of the speed
    assert all(r["growth_pm"] > 0 for r in rows)


def test_exact_data_has_point_intervals():
    ws = railway_wheelset()
    bands = stability_map(ws, 100, 300, 2.0, 10).bands
    rows, statement = band_error_fields(ws, bands)
    assert statement == ""
    for b, r in zip(bands, rows):
        if not b.open_to:
            assert r["v_to_range"] == [b.v_to, b.v_to]
        assert r["growth_pm"] == 0 and not r["undecided"] and not r["extrapolated"]


def test_extrapolated_and_out_of_range_data():
    ws = railway_wheelset()
    f = np.geomspace(20.0, 300.0, 200)
    table = ModalTable(ws.mode_f, ws.mode_zeta, ws.mode_mass, np.array(ws.mode_shape))
    rail = frf_body("rail", FRFData(f, lumped_rail(f, ws)[:, None, None] * np.eye(2)))
    model = receptance_model([modes_body("wheelset", table), rail], ws.kH, ws.r, ws.Fn0, kappa=ws.kappa)
    bands = stability_map(model, 100, 400, 2.0, 20).bands
    rows, _ = band_error_fields(model, bands)
    r = ws.r
    for b, row in zip(bands, rows):
        leaves = b.k * b.v_to / 3.6 / (2 * np.pi * r) > 300.0 or b.k * b.v_from / 3.6 / (2 * np.pi * r) < 20.0
        assert row["extrapolated"] == leaves
    assert any(row["extrapolated"] for row in rows) and not all(row["extrapolated"] for row in rows)
    check_frequency_range(model, 100, 400, 20)                   # overlaps: fine
    with pytest.raises(ParameterError, match="misses the map's spot frequencies"):
        check_frequency_range(model, 1.0, 2.0, 1)                # 0.6-1.2 Hz: below the data


def test_thesis_tyre_from_a_modal_table_of_its_belt():
    tyre = TyreModel()
    belt = ModalTable([math.sqrt(tyre.cb / tyre.mb) / (2 * math.pi)], [tyre.kb / (2 * math.sqrt(tyre.cb * tyre.mb))],
                      [tyre.mb], [[1.0]])
    model = receptance_model([modes_body("belt", belt)], tyre.cr, tyre.r, float(tyre.Fn0), alpha=tyre.alpha)
    assert isinstance(model, ReceptanceVehicle)
    assert model.cwear == pytest.approx(tyre.cwear, rel=1e-12)
    a = stability_map(tyre, 20, 130, 1.0, 15).bands
    b = stability_map(model, 20, 130, 1.0, 15).bands
    assert len(a) == len(b) > 5
    for x, y in zip(a, b):
        assert x.k == y.k and abs(x.v_from - y.v_from) < 1e-6 and abs(x.v_to - y.v_to) < 1e-6


# ---------------------------------------------------------------- parameter files
def test_example_parameter_files_load_from_any_folder(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)                          # body paths are relative to the file
    m = load_params(os.path.join(EXAMPLES, "wheelset_receptance.toml"))
    assert isinstance(m, ReceptanceModel) and m.m == 2 and m.track_names == ("left (1)", "right (2)")
    assert [b.name for b in m.bodies] == ["wheelset", "track"]
    assert m.fit_reports[0].f_min == 2.0 and m.bodies[1].source.uncertainty == 0.01
    assert np.allclose(m.kappa, railway_wheelset().kappa, rtol=1e-12)
    m2 = m.replace(kH_2=1.3e9)
    assert list(m2.kH) == [1.4e9, 1.3e9] and m2.name.endswith("*")
    t = load_params(os.path.join(EXAMPLES, "thesis_tyre_receptance.toml"))
    assert isinstance(t, ReceptanceVehicle) and t.cwear == pytest.approx(TyreModel().cwear, rel=1e-12)
    assert t.replace(kH=2.9e5).kH == 2.9e5


@pytest.mark.parametrize("text, words", [
    ('[tracks]\nradius = 0.4\nFn0 = 1e4\ncontact_stiffnes = 1e9\n[[body]]\nname = "a"\nmodes = "m.csv"\n',
     ("contact_stiffnes", "did you mean")),
    ('[tracks]\nradius = 0.4\nFn0 = 1e4\ncontact_stiffness = 1e9\n', ("[[body]]",)),
    ('[tracks]\nradius = 0.4\nFn0 = 1e4\ncontact_stiffness = 1e9\n[[body]]\nname = "a"\nmodes = "m.csv"\n'
     'frf = "m.csv"\n', ("either modes",)),
    ('[tracks]\nradius = 0.4\nFn0 = 1e4\n[[body]]\nname = "a"\nmodes = "m.csv"\n', ("contact_stiffness",)),
    ('[tracks]\nradius = 0.4\nFn0 = 1e4\ncontact_stiffness = -1\n[[body]]\nname = "a"\nmodes = "m.csv"\n',
     ("kH", "allowed range")),
    ('[tracks]\nradius = 0.4\nFn0 = 1e4\ncontact_stiffness = 1e9\n[[body]]\nname = "a"\nmodes = "none.csv"\n',
     ("none.csv",)),
])
def test_bad_parameter_files_are_refused(tmp_path, text, words):
    write_modal_table(tmp_path / "m.csv", ModalTable([10.0, 20.0], [0.1, 0.1], [5.0, 5.0], [[1, 1], [1, -1]]))
    p = tmp_path / "set.toml"
    p.write_text('model = "receptance"\n' + text)
    with pytest.raises(ParameterError) as err:
        load_params(p)
    for w in words:
        assert w in str(err.value)


def test_one_axle_table_repeats_per_axle():
    """A 2-contact table in a 4-track model is block diagonal: the two axles do not see each other."""
    t = ModalTable([10.0, 30.0], [0.05, 0.02], [500.0, 300.0], [[1, 1], [1, -1]])
    model = receptance_model([modes_body("ws", t)], 1e9, 0.45, 5e4, m=4, kappa=1e-16)
    assert model.m == 4 and model.track_names[2] == "axle 2 left"
    K = model.K(2j * np.pi * np.array([25.0]))[0]
    assert np.allclose(K[:2, 2:], 0) and np.allclose(K[:2, :2], K[2:, 2:], rtol=1e-12)
    with pytest.raises(ParameterError, match="divide"):
        receptance_model([modes_body("ws", t)], 1e9, 0.45, 5e4, m=3, kappa=1e-16)


def test_one_contact_from_noisy_data_brackets_the_thesis_tyre():
    """m = 1 through the fit: the thesis tyre's belt receptance measured with 1 % noise."""
    tyre = TyreModel()
    f = np.geomspace(1.0, 1000.0, 300)
    lam = 2j * np.pi * f
    R = 1.0 / (tyre.mb * lam ** 2 + tyre.kb * lam + tyre.cb)
    rng = np.random.default_rng(0)
    R = R * (1 + 0.01 * (rng.standard_normal(f.size) + 1j * rng.standard_normal(f.size)) / math.sqrt(2))
    model = receptance_model([frf_body("belt", FRFData(f, R, 0.01))], tyre.cr, tyre.r, float(tyre.Fn0),
                             alpha=tyre.alpha)
    assert isinstance(model, ReceptanceVehicle) and model.fit_reports[0].order == 2
    exact = stability_map(tyre, 20, 130, 1.0, 15).bands
    fitted = stability_map(model, 20, 130, 1.0, 15).bands
    rows, _ = band_error_fields(model, fitted)
    assert [b.k for b in exact] == [b.k for b in fitted]
    for e, b, r in zip(exact, fitted, rows):
        for side in ("from", "to"):
            if not getattr(b, f"open_{side}"):
                lo, hi = r[f"v_{side}_range"]
                assert lo <= getattr(e, f"v_{side}") <= hi
                assert hi - lo < 0.01 * getattr(e, f"v_{side}")
        assert r["growth_pm"] < b.max_growth_per_rev and not r["undecided"]


def test_a_band_weaker_than_the_datas_error_is_undecided():
    """With 60 % stated uncertainty the growth bound exceeds every band's peak growth."""
    tyre = TyreModel()
    f = np.geomspace(1.0, 1000.0, 200)
    lam = 2j * np.pi * f
    R = 1.0 / (tyre.mb * lam ** 2 + tyre.kb * lam + tyre.cb)
    model = receptance_model([frf_body("belt", FRFData(f, R, 0.6))], tyre.cr, tyre.r, float(tyre.Fn0),
                             alpha=tyre.alpha)
    bands = stability_map(model, 20, 130, 1.0, 15).bands
    rows, _ = band_error_fields(model, bands)
    assert rows and all(r["undecided"] and r["growth_pm"] > b.max_growth_per_rev for b, r in zip(bands, rows))
