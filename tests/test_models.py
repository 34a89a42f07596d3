"""Foundation: Magic Formula, Cwear, equilibrium, frequencies, parameter sets (docs/theory/magic-formula.rst,
docs/theory/wear-laws.rst, docs/theory/tyre-models.rst)."""
import math

import numpy as np
import pytest

from stability import (CwearWarning, MagicFormula, ParameterError, QuarterCarModel, TyreModel,
                       list_presets, load_params, load_preset)

import independent as ind

DEG = math.pi / 180
# package (float, Fz-polynomial form with the App. F chain rule) against the test's own
# mpmath Magic Formula written from docs/theory/magic-formula.rst: measured worst relative
# differences 1.1e-15 (Fy0, 96 points, both forms) and 6.7e-16 (Cwear, 12 cases); the
# tolerances allow a few ulps more for other libm implementations of sin/atan
FY_AGREEMENT = 1e-14
CWEAR_AGREEMENT = 1e-14


def test_fy0_reference_value():
    # docs/theory/magic-formula.rst: Fy0(4000 N, -1 deg, 0) is about 841 N
    assert MagicFormula().lateral_force(4000.0, -1 * DEG, 0.0) == pytest.approx(841.4, abs=0.5)


def test_shipped_coefficients_are_the_swift_set_of_model_md():
    coeffs = MagicFormula().coefficients()
    assert coeffs == {k: float(v) for k, v in ind.SWIFT.items()}
    assert load_preset("thesis-tyre").mf.coefficients() == coeffs


@pytest.mark.parametrize("variant", ["thesis", "pacejka2002"])
def test_fy0_against_independent_mpmath_magic_formula(variant):
    mf = MagicFormula(variant=variant)
    for Fz in (2000.0, 4000.0, 6000.0):
        for a in (-5.0, -1.0, 1.0, 5.0):
            for g in (-5.0, -2.5, 0.0, 2.5):
                ref = float(ind.fy0(Fz, a * DEG, g * DEG, variant))
                assert mf.lateral_force(Fz, a * DEG, g * DEG) == pytest.approx(ref, rel=FY_AGREEMENT)


def test_pacejka2002_reference_values():
    """The 2002 form at camber: (1 - pKy3*|gamma|) in Ky, the whole SVy bracket times Fz."""
    a = -1 * DEG
    p2002 = MagicFormula(variant="pacejka2002")
    thesis = MagicFormula()
    for g in (-2.5, 2.5):
        ref = float(ind.fy0(4000.0, a, g * DEG, "pacejka2002"))
        assert p2002.lateral_force(4000.0, a, g * DEG) == pytest.approx(ref, rel=FY_AGREEMENT)
    # the values themselves (mpmath, docs/theory/magic-formula.rst), and how far they are from the thesis form
    assert float(ind.fy0(4000.0, a, -2.5 * DEG, "pacejka2002")) == pytest.approx(1084.5926, abs=1e-4)
    assert float(ind.fy0(4000.0, a, +2.5 * DEG, "pacejka2002")) == pytest.approx(600.2313, abs=1e-4)
    assert thesis.lateral_force(4000.0, a, -2.5 * DEG) == pytest.approx(990.8288, abs=1e-4)
    # at gamma = 0 both forms are the same function
    assert p2002.lateral_force(4000.0, a, 0.0) == thesis.lateral_force(4000.0, a, 0.0)
    # Cwear at camber -2.5 deg: the 2002 form on the thesis tyre and on the test tyre
    for m in (load_preset("thesis-tyre").replace(gamma=-2.5, mf_variant="pacejka2002"),
              load_preset("test-tyre").replace(mf_variant="pacejka2002")):
        assert m.mf.variant == "pacejka2002" and m.gamma == -2.5
        assert m.cwear == pytest.approx(float(ind.cwear(m)), rel=CWEAR_AGREEMENT)
    two = load_preset("thesis-tyre").replace(gamma=-2.5, mf_variant="pacejka2002").cwear
    one = load_preset("thesis-tyre").replace(gamma=-2.5).cwear
    assert two == pytest.approx(2.41296e-5, rel=1e-5) and one == pytest.approx(2.13033e-5, rel=1e-5)


def test_cwear_at_positive_toe_uses_the_magnitude():
    """alpha = +1 deg: Fy < 0, and Cwear = nu*cr*d|Fy|/dFz*Fn0^n = -nu*cr*dFy/dFz*Fn0^n (eq. 3.22)."""
    m = load_preset("thesis-tyre").replace(alpha=1.0)
    Fn0 = 3955.0 + 4.6 * 9.81
    fy = lambda Fz: float(ind.fy0(Fz, 1 * DEG, 0.0))
    assert fy(Fn0) == pytest.approx(-752.744, abs=1e-3)        # Fy < 0 at positive toe
    h = 0.01                                       # [N]
    dfy = (fy(Fn0 + h) - fy(Fn0 - h)) / (2 * h)    # central difference of the signed force
    fd = m.nu * m.cr * (-dfy) * Fn0 ** m.n
    assert m.cwear == pytest.approx(fd, rel=1e-9)  # central difference: measured 8e-11 (h^2, rounding)
    assert m.cwear == pytest.approx(float(ind.cwear(m)), rel=CWEAR_AGREEMENT)
    assert m.cwear == pytest.approx(1.55605e-5, rel=1e-5)      # > 0: wear where force is low
    # not the mirror image of -1 deg: the shifts SHy, SVy break the symmetry
    assert m.cwear < load_preset("thesis-tyre").cwear


@pytest.mark.parametrize("variant", ["thesis", "pacejka2002"])
def test_dfy_dfz_matches_central_difference(variant):
    mf = MagicFormula(variant=variant)
    Fz = np.linspace(2000, 6000, 21)[:, None, None]
    alpha = np.linspace(-5, 5, 11)[None, :, None] * DEG
    gamma = np.linspace(-5, 5, 7)[None, None, :] * DEG
    alpha = np.where(np.abs(alpha) < 1e-9, 0.3 * DEG, alpha)   # sign() kink only at alpha_y = 0
    _, d = mf.lateral_force_and_derivative(Fz, alpha, gamma)
    h = 0.1   # [N]; smaller steps are dominated by rounding
    fd = (mf.lateral_force(Fz + h, alpha, gamma) - mf.lateral_force(Fz - h, alpha, gamma)) / (2 * h)
    scale = np.maximum(np.abs(d), 1e-3)
    assert np.max(np.abs(d - fd) / scale) < 1e-7


def test_variants_differ_only_with_camber():
    a = MagicFormula(variant="thesis")
    b = MagicFormula(variant="pacejka2002")
    assert a.lateral_force(4000, -DEG, 0.0) == b.lateral_force(4000, -DEG, 0.0)
    assert abs(a.lateral_force(4000, -DEG, -2.5 * DEG) - b.lateral_force(4000, -DEG, -2.5 * DEG)) > 1.0


@pytest.mark.parametrize("name", ["thesis-tyre", "thesis-quarter-car"])
def test_cwear_two_ways(name):
    m = load_preset(name)
    h = 0.01
    a, gm = m.alpha * DEG, m.gamma * DEG
    f = lambda Fz: abs(m.mf.lateral_force(Fz, a, gm))
    dabs = (f(m.Fn0 + h) - f(m.Fn0 - h)) / (2 * h)
    fd = m.nu * m.cr * dabs * m.Fn0 ** m.n
    assert m.cwear == pytest.approx(fd, rel=1e-7)
    assert m.cwear == pytest.approx(1.81e-5, rel=0.01)   # docs/theory/wear-loop.rst: "about 1.8e-5"
    # the test's own mpmath Magic Formula and eq. 3.22 (mpmath.diff of |Fy|)
    assert m.cwear == pytest.approx(float(ind.cwear(m)), rel=CWEAR_AGREEMENT)


def test_static_loads():
    t = load_preset("thesis-tyre")
    assert t.Fn0 == pytest.approx(4000.126)
    eq = t.equilibrium()
    assert eq["Zb0"] == pytest.approx(-4000.126 / 0.299e6)
    assert eq["Za0"] == pytest.approx(-3955 / 0.941e6 - 4000.126 / 0.299e6)
    q = load_preset("thesis-quarter-car")
    assert q.Fn0 == pytest.approx((383 + 20 + 4.6) * 9.81)
    e = q.equilibrium()
    assert e["Zs0"] == pytest.approx(e["Za0"] - 383 * 9.81 / 19.6e3)
    # Fl0 stays fixed when mb changes
    assert t.replace(mb=5.0).Fn0 == pytest.approx(3955 + 5.0 * 9.81)


def test_belt_frequency_and_spots_eq28():
    t = load_preset("thesis-tyre")
    assert t.fn == pytest.approx(math.sqrt(1.24e6 / 4.6) / (2 * math.pi))
    assert t.spots_eq28(112.0) == pytest.approx(5.007, abs=0.001)


def test_test_tyre_set():
    t = load_preset("test-tyre")
    assert t.fn == pytest.approx(71.0, rel=1e-9)
    assert t.spots_eq28(124.6) == pytest.approx(4.0, abs=0.01)
    assert t.cb == pytest.approx(1.480e6, rel=1e-3)
    assert t.cr == pytest.approx(2.81e5, rel=2e-3)
    ctot = t.cb * t.cr / (t.cb + t.cr)
    assert ctot == pytest.approx(2.364e5, rel=1e-3)
    assert t.Fn0 == pytest.approx(3500.0)
    assert (t.alpha, t.gamma, t.mb, t.r) == (-0.5, -2.5, 8.85, 0.31)
    assert t.kb == 147.0 and t.nu == 1.09e-13


def test_tuned_quarter_car_single_mass_estimates():
    q = load_preset("tuned-quarter-car")
    p = q.periods_per_revolution(112.0)
    assert p["mb"] == pytest.approx(5.007, rel=0.01)
    assert p["ma"] == pytest.approx(1.009, rel=0.01)
    assert p["ms"] == pytest.approx(0.0673, rel=0.01)


def test_modal_frequencies_are_eigenfrequencies():
    q = load_preset("thesis-quarter-car")
    f = q.modal_frequencies()
    M, K = q.mass_stiffness()
    for fi in f:
        w2 = (2 * math.pi * fi) ** 2
        assert abs(np.linalg.det(K - w2 * M)) < 1e-9 * np.linalg.norm(K) ** 3
    assert f[0] < f[1] < f[2]


def test_array_parameters_broadcast():
    t = load_preset("thesis-tyre").replace(kb=np.array([100.0, 147.0, 200.0]))
    assert t.shape == (3,)
    np.testing.assert_allclose(t.cwear, load_preset("thesis-tyre").cwear)
    assert np.shape(t.spots_eq28(np.array([[100.0], [112.0]]))) == (2, 1)


def test_presets_name_their_model():
    kinds = {n: getattr(load_preset(n), "kind", "magic-formula") for n in list_presets()}
    assert kinds == {"swift-205-60R15": "magic-formula", "test-tyre": "tyre",
                     "thesis-quarter-car": "quarter-car", "thesis-tyre": "tyre",
                     "tuned-quarter-car": "quarter-car", "two-rib-tyre": "two-rib-tyre",
                     "railway-wheelset": "railway-wheelset"}


def test_user_file_takes_omitted_keys_from_base(tmp_path):
    p = tmp_path / "mine.toml"
    p.write_text('base = "thesis-quarter-car"\n[parameters]\nks = 600.0\nalpha = -2.5\n')
    m = load_params(p)
    assert isinstance(m, QuarterCarModel)
    assert (m.ks, m.alpha, m.ms, m.cs) == (600.0, -2.5, 383.0, 19.6e3)


def test_cwear_nonpositive_warns():
    # far past the peak of the load curve (Fn0 ~ 10 kN) capacity falls with load
    with pytest.warns(CwearWarning):
        c = load_preset("thesis-tyre").replace(Fl0=10000.0).cwear
    assert c < 0


# ----------------------------------------------------------------- validation
@pytest.mark.parametrize("changes, words", [
    ({"mb": 0.0}, ["mb", "0", ">= 0.001 and <= 100000 kg"]),
    ({"mb": 1e-300}, ["mb", "1e-300", ">= 0.001"]),
    ({"cb": 1e300}, ["cb", "1e+300", "<= 1e+10 N/m"]),
    ({"pKy2": 0.0}, ["pKy2", "non-zero"]),
    ({"cr": -1.0}, ["cr", "-1", "> 0"]),
    ({"r": 0.0}, ["r", ">= 0.01 and <= 5 m"]),
    ({"nu": -1e-13}, ["nu", "> 0"]),
    ({"kb": -1.0}, ["kb", ">= 0"]),
    ({"alpha": 20.0}, ["alpha", "20", "-15 .. 15"]),
    ({"gamma": -16.0}, ["gamma", "-16", "-15 .. 15"]),
    ({"n": 0.0}, ["n", "0 < n <= 5"]),
    ({"n": 5.5}, ["n", "5.5", "0 < n <= 5"]),
    ({"Fl0": -1.0}, ["Fl0", ">= 0"]),
    ({"cb": float("nan")}, ["cb", "not finite"]),
    ({"cb": float("inf")}, ["cb", "not finite"]),
    ({"mb": "heavy"}, ["mb", "number"]),
    ({"kb": True}, ["kb", "number"]),
    ({"kb": np.array([100.0, -5.0])}, ["kb", "-5", ">= 0"]),
])
def test_validation_messages(changes, words):
    with pytest.raises(ParameterError) as exc:
        load_preset("thesis-tyre").replace(**changes)
    for w in words:
        assert w in str(exc.value)


def test_unknown_key_suggests_nearest():
    with pytest.raises(ParameterError, match="did you mean 'kb'"):
        load_preset("thesis-tyre").replace(kbb=100.0)
    with pytest.raises(ParameterError, match="not a parameter of the tyre model"):
        load_preset("thesis-tyre").replace(ms=300.0)


def test_bad_files(tmp_path):
    p = tmp_path / "bad.toml"
    p.write_text("[parameters\nmb = 1")
    with pytest.raises(ParameterError, match="not valid TOML"):
        load_params(p)
    with pytest.raises(ParameterError, match="cannot read"):
        load_params(tmp_path / "missing.toml")
    p.write_text('base = "thesis-tyre"\n[parameters]\ncbb = 1.0\n')
    with pytest.raises(ParameterError, match="did you mean 'cb'"):
        load_params(p)
    p.write_text('model = "tyre"\nbase = "thesis-quarter-car"\n')
    with pytest.raises(ParameterError, match="quarter-car set"):
        load_params(p)
    with pytest.raises(ParameterError, match="unknown preset 'thesis-tyres'; did you mean 'thesis-tyre'"):
        load_preset("thesis-tyres")


def test_models_are_immutable():
    t = TyreModel()
    with pytest.raises(Exception):
        t.mb = 5.0
    assert t.replace(mb=5.0).mb == 5.0 and t.mb == 4.6
