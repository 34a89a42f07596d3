"""Any linear vehicle in the wear loop (docs/theory/general-loop.rst): K from python-control,
coefficients or matrices gives the shipped models' roots, a four-mass vehicle against an
mpmath determinant written here, and the refusals."""
import math

import control
import mpmath
import numpy as np
import pytest

from stability import ParameterError, find_roots, load_preset
from stability.sweep import stability_map
from stability.vehicle import VehicleModel

import independent as ind

TYRE = load_preset("thesis-tyre")
QCAR = load_preset("thesis-quarter-car")


def quarter_car_ss(m, cab=None):
    """State space of the quarter car (optionally with a cab on a mount), input w, output dFn.

    Written from docs/theory/tyre-models.rst: M z'' + Kd z' + Ks z = [cr*w, 0, ...], dFn = cr*(w - zb).
    ``cab`` = (mc, cc, kc): a fourth mass on the sprung mass through a spring cc and damper kc.
    """
    mb, ma, ms, cb, cr, cs, kb, ks = (float(getattr(m, k)) for k in ("mb", "ma", "ms", "cb", "cr", "cs", "kb", "ks"))
    masses = [mb, ma, ms]
    Ks = np.array([[cb + cr, -cb, 0], [-cb, cb + cs, -cs], [0, -cs, cs]], float)
    Kd = np.array([[kb, -kb, 0], [-kb, kb + ks, -ks], [0, -ks, ks]], float)
    if cab is not None:
        mc, cc, kc = cab
        masses.append(mc)
        Ks = np.pad(Ks, (0, 1))
        Kd = np.pad(Kd, (0, 1))
        Ks[2, 2] += cc
        Ks[2, 3] = Ks[3, 2] = -cc
        Ks[3, 3] = cc
        Kd[2, 2] += kc
        Kd[2, 3] = Kd[3, 2] = -kc
        Kd[3, 3] = kc
    n = len(masses)
    Mi = np.diag(1.0 / np.array(masses))
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Mi @ Ks, -Mi @ Kd]])
    B = np.zeros((2 * n, 1))
    B[n, 0] = cr / mb
    C = np.zeros((1, 2 * n))
    C[0, 0] = -cr
    return control.ss(A, B, C, [[cr]])


def vehicle_like(m, system, **extra):
    return VehicleModel.from_control(system, Fn0=float(m.Fn0), r=m.r, nu=m.nu, n=m.n,
                                     alpha=m.alpha, gamma=m.gamma, **extra)


def test_quarter_car_entered_as_K_gives_the_shipped_roots_and_bands():
    v = vehicle_like(QCAR, quarter_car_ss(QCAR))
    assert v.cwear == pytest.approx(QCAR.cwear, rel=1e-13)      # Cwear = kappa*K(inf), K(inf) = cr
    assert v.kappa == pytest.approx(QCAR.cwear / QCAR.cr, rel=1e-13)
    tf = control.ss2tf(quarter_car_ss(QCAR))
    v_tf = vehicle_like(QCAR, tf)
    v_coef = VehicleModel.from_coefficients(tf.num[0][0], tf.den[0][0], Fn0=float(QCAR.Fn0), r=QCAR.r)
    V = np.array([30.0, 75.0, 112.0, 129.0])
    ref = find_roots(QCAR, V, kmax=20)
    for model in (v, v_tf, v_coef):
        got = find_roots(model, V, kmax=20)
        assert got.structural_zero and not got.failed.any()       # K(0) = 0: s = 0 exact, neutral
        np.testing.assert_allclose(got.chain, ref.chain, rtol=0, atol=1e-12)
        np.testing.assert_array_equal(got.rhp_total, ref.rhp_total)
    a = stability_map(QCAR, 10, 130, dv=1.0, kmax=15, progress=False)
    b = stability_map(v, 10, 130, dv=1.0, kmax=15, progress=False)
    assert [x.k for x in a.bands] == [x.k for x in b.bands]
    for x, y in zip(a.bands, b.bands):
        assert abs(x.v_from - y.v_from) < 1e-7 and abs(x.v_to - y.v_to) < 1e-7


def test_tyre_entered_as_K():
    # K = cr*(mb l^2 + kb l + cb)/(mb l^2 + kb l + cb + cr)  (docs/theory/general-loop.rst)
    mb, kb, cb, cr = (float(getattr(TYRE, k)) for k in ("mb", "kb", "cb", "cr"))
    v = VehicleModel.from_coefficients([cr * mb, cr * kb, cr * cb], [mb, kb, cb + cr],
                                       Fn0=float(TYRE.Fn0), r=TYRE.r)
    assert not v.polynomials()[0][0] == 0                      # K(0) = cr*cb/(cb + cr) != 0
    ref = find_roots(TYRE, [60.0, 105.0], kmax=15)
    got = find_roots(v, [60.0, 105.0], kmax=15)
    np.testing.assert_allclose(got.chain, ref.chain, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(got.rhp_total, ref.rhp_total)
    a = stability_map(TYRE, 10, 130, dv=1.0, kmax=15, progress=False)
    b = stability_map(v, 10, 130, dv=1.0, kmax=15, progress=False)
    assert [x.k for x in a.bands] == [x.k for x in b.bands]
    for x, y in zip(a.bands, b.bands):
        assert abs(x.v_from - y.v_from) < 1e-7 and abs(x.v_to - y.v_to) < 1e-7


CAB = (30.0, 8.0e3, 400.0)      # cab mass [kg], mount stiffness [N/m], mount damping [Ns/m]


def det_A_four_mass(m, cab, Cwear, speed, s, ctx=mpmath.mp):
    """det A(s) of the quarter car with a cab, 5 x 5 (X = [zb, za, zs, zc, U]).

    Rows: the quarter car's mechanics of the tests' oracle (``ind.Mechanics``, section 6)
    with the cab mass on its mount (a33 gains the mount, a fourth row and column), and the
    wear equation Cwear*zb + (-1 + e^(-2 pi s)*(1 - Cwear))*U = 0 (eq. 3.31 / 3.58).
    ``ctx=mpmath.mp``: ``mpmath.det``; ``mpmath.fp``: numpy's determinant in double
    precision, returned with the Hadamard bound of the rows (the size its rounding is
    relative to; the wear row counted at the size of its terms, 1 + |E| + |Cwear|).
    """
    mech = ind.Mechanics(m, ctx)
    num = (lambda x: x) if ctx is mpmath.fp else mpmath.mpf
    mc, cc, kc = (num(float(x)) for x in cab)
    x = s * num(float(speed) / 3.6 / float(m.r)) if ctx is mpmath.fp else \
        s * mpmath.mpf(speed) / mpmath.mpf("3.6") / mpmath.mpf(float(m.r))
    E = ctx.exp(-2 * ctx.pi * s)
    C = num(float(Cwear))
    a11, a12, a22, a23, a33 = mech.entries(x)
    z = num(0)
    rows = [
        [a11, a12, z, z, -mech.cr * E],
        [a12, a22, a23, z, z],
        [z, a23, a33 + kc * x + cc, -(kc * x + cc), z],
        [z, z, -(kc * x + cc), mc * x ** 2 + kc * x + cc, z],
        [C, z, z, z, -1 + E * (1 - C)],
    ]
    if ctx is not mpmath.fp:
        return mpmath.det(mpmath.matrix(rows))
    A = np.array(rows, complex)
    norms = np.linalg.norm(A, axis=1)
    norms[-1] = 1 + abs(E) + abs(C)
    return complex(np.linalg.det(A)), float(np.prod(norms))


@pytest.mark.parametrize("V", [40.0, 112.0])
def test_four_mass_vehicle_against_an_independent_determinant(V):
    v = vehicle_like(QCAR, quarter_car_ss(QCAR, CAB), name="cab")
    r = find_roots(v, V, kmax=12)
    assert not r.failed, r.messages
    assert r.region_count == r.roots_found                      # the count equals the roots
    # the counts: the argument principle on the 5 x 5 determinant (s = 0 structural, K(0) = 0)
    assert r.structural_zero
    f = lambda s: det_A_four_mass(QCAR, CAB, v.cwear, V, s)
    fast = lambda s: det_A_four_mass(QCAR, CAB, v.cwear, V, s, ctx=mpmath.fp)
    total, real, _ = ind.count_zeros(f, 12.5, structural=True, fast=fast)
    assert (r.rhp_upper, r.rhp_real) == ((total - real) // 2, real)
    with mpmath.workdps(60):
        for k in range(1, 13):
            s0 = complex(r.chain[k])
            ref = mpmath.findroot(f, mpmath.mpc(s0), solver="newton", df=lambda s: mpmath.diff(f, s))
            assert abs(f(ref)) < mpmath.mpf(10) ** -30 * abs(f(ref + mpmath.mpf("1e-3")))
            assert abs(complex(ref) - s0) < 1e-12
            assert np.sign(float(ref.real)) == np.sign(s0.real)


def test_undamped_modes_are_legal():
    mb, cb, cr = (float(getattr(TYRE, k)) for k in ("mb", "cb", "cr"))
    v = VehicleModel.from_coefficients([cr * mb, 0.0, cr * cb], [mb, 0.0, cb + cr], Fn0=4000.0)
    r = find_roots(v, 80.0, kmax=10)
    assert not r.failed, r.messages
    # the undamped belt pole +-j*sqrt((cb+cr)/mb) sits on the axis; its root is certified
    assert r.mechanical_certified[np.isfinite(r.mechanical)].all()


@pytest.mark.parametrize("make, words", [
    (lambda: VehicleModel.from_coefficients([1.0, 0, 0], [1.0, 1.0], Fn0=4000.0), "improper"),
    (lambda: VehicleModel.from_coefficients([1.0], [1.0, -2.0], Fn0=4000.0), "unstable"),
    (lambda: VehicleModel.from_coefficients([1.0, math.nan], [1.0, 1.0], Fn0=4000.0), "non-finite"),
    (lambda: VehicleModel.from_coefficients([1.0], [1.0, 1.0]), "Fn0"),
    (lambda: VehicleModel.from_coefficients([1.0], [1.0, 1.0], Fn0=-5.0), "Fn0"),
    (lambda: VehicleModel.from_control(control.tf([1.0], [1.0, 1.0], 0.01), Fn0=4000.0), "discrete"),
    (lambda: VehicleModel.from_control(control.ss(-np.eye(2), np.eye(2), np.eye(2), np.zeros((2, 2))),
                                       Fn0=4000.0), "SISO"),
    (lambda: VehicleModel.from_state_space([[-1.0, 0], [0, -2]], [[1.0], [1.0]], [[1.0, 1.0, 1.0]], [[0.0]],
                                           Fn0=4000.0), "SISO"),
])
def test_bad_vehicles_are_refused_by_name(make, words):
    with pytest.raises(ParameterError, match=words):
        make()


def test_vehicle_parameter_file_and_command(tmp_path):
    import json
    from stability.cli.map import main as map_main
    tf = control.ss2tf(quarter_car_ss(QCAR))
    num = ", ".join(repr(float(x)) for x in tf.num[0][0])
    den = ", ".join(repr(float(x)) for x in tf.den[0][0])
    p = tmp_path / "v.toml"
    p.write_text(f'model = "vehicle"\nname = "qcar-K"\n[vehicle]\nnum = [{num}]\nden = [{den}]\n'
                 f'[parameters]\nFn0 = {float(QCAR.Fn0)!r}\n')
    out = tmp_path / "m.json"
    assert map_main(["--params", str(p), "--vmin", "100", "--vmax", "120", "--dv", "1", "--kmax", "6",
                     "--json", str(out), "--out", str(tmp_path / "m.png"), "--quiet"]) == 0
    d = json.loads(out.read_text())
    assert d["model"] == "vehicle"
    assert d["kappa"] == pytest.approx(QCAR.cwear / QCAR.cr, rel=1e-12)
    assert d["cwear"] == pytest.approx(QCAR.cwear, rel=1e-12)
    ref = stability_map(QCAR, 100, 120, dv=1.0, kmax=6, progress=False)
    assert [(b["k"], round(b["v_from"], 6), round(b["v_to"], 6)) for b in d["bands"]] == \
        [(b.k, round(b.v_from, 6), round(b.v_to, 6)) for b in ref.bands]


@pytest.mark.parametrize("body, words", [
    ('model = "vehicle"\n[vehicle]\nnum = [1.0, 2.0, 3.0]\nden = [1.0, 1.0]\n[parameters]\nFn0 = 4000.0\n',
     "improper"),
    ('model = "vehicle"\n[vehicle]\nnum = [1.0]\nden = [1.0, 1.0]\n', "Fn0"),
    ('model = "vehicle"\n[vehicle]\nnum = [1.0]\n[parameters]\nFn0 = 4000.0\n', "num and den"),
    ('model = "tyre"\n[vehicle]\nnum = [1.0]\nden = [1.0, 1.0]\n', "vehicle"),
])
def test_bad_vehicle_files_exit_2(tmp_path, capsys, body, words):
    from stability.cli.map import main as map_main
    p = tmp_path / "v.toml"
    p.write_text(body)
    code = map_main(["--params", str(p), "--quiet", "--out", str(tmp_path / "m.png")])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and words in err
    assert not (tmp_path / "m.png").exists()


@pytest.mark.slow                    # a whole report (map, loci, simulations); test_reports has the rest
def test_report_of_a_vehicle(tmp_path):
    from pypdf import PdfReader
    from reports import build_report
    v = vehicle_like(QCAR, quarter_car_ss(QCAR, CAB), name="cab")
    path = tmp_path / "r.pdf"
    data = build_report([v], path, 100, 130, speeds=[112.0], dv=5.0, kmax=6, progress=False)
    text = PdfReader(str(path)).pages[0].extract_text()
    assert "vehicle: K(lambda)" in text and f"kappa = {v.kappa:.6g} m/N" in text
    cross = data[0].cross[0]
    assert cross.agree, cross.verdict          # roots, winding and simulation agree for the vehicle


@pytest.mark.slow                    # kb = 0 is also in the default set: test_robustness (chart, locus)
def test_undamped_tyre_map_has_its_bands_from_the_certified_roots():
    # kb = 0: the belt mode is undamped; at resonance the chain root leaves its branch, so the
    # closed-form edges do not apply and every band comes from the certified roots
    m = TYRE.replace(kb=0.0)
    mp = stability_map(m, 30, 45, dv=0.5, kmax=15, progress=False)
    assert not mp.failed_velocities and mp.band_mismatches() == []
    assert {b.branch for b in mp.bands} == {"chain", "off-chain"}
    for b in mp.bands:              # each edge is a sign change of a certified root
        if b.open_from or b.branch != "chain":
            continue
        lo = find_roots(m, b.v_from - 1e-5, kmax=15)
        hi = find_roots(m, b.v_from + 1e-5, kmax=15)
        assert not lo.unstable[b.k] and hi.unstable[b.k]


# ------------------------------------------------------------------ issue 23: constant K, integrators
@pytest.mark.parametrize("num", [[3e5], [-3e5], 3e5], ids=["spring", "negative", "scalar num"])
def test_constant_K_has_exact_chain_roots_and_no_mechanical_roots(num, tmp_path):
    """K = c (a pure spring): mu = 1 - Cwear is a constant, so every chain root is exactly
    s_k = ln(1 - Cwear)/(2*pi) + j*k, there are no mechanical roots, and every k is unstable
    everywhere or nowhere (the map's bands cover the whole range or nothing)."""
    car = VehicleModel.from_coefficients(num, [1.0], Fn0=4000.1)
    C = car.cwear
    assert C == pytest.approx(car.kappa * float(np.ravel(num)[0]), rel=1e-15)
    exact = math.log1p(-C) / (2 * math.pi)
    rs = find_roots(car, 100.0, kmax=6)
    assert not rs.failed and rs.chain_certified.all()
    assert np.allclose(rs.chain.imag, np.arange(7), atol=1e-12)
    assert np.allclose(rs.chain.real, exact, rtol=1e-9, atol=0)
    assert not np.any(np.isfinite(rs.mechanical))
    mp = stability_map(car, 100.0, 104.0, dv=1.0, kmax=4, progress=False)
    assert mp.converged
    if C < 0:                                     # growth e^(2*pi*Re s) - 1 = -Cwear at every k
        assert sorted(b.k for b in mp.bands) == [0, 1, 2, 3, 4]
        for b in mp.bands:
            assert (b.v_from, b.v_to, b.open_from, b.open_to) == (100.0, 104.0, True, True)
            assert b.max_growth_per_rev == pytest.approx(-C, rel=1e-9)
    else:
        assert mp.bands == []
    # the simulator: a seeded harmonic grows by exactly (1 - Cwear) per revolution
    from simulate.simulator import Initiation, simulate
    N = 256
    th = 2 * np.pi * np.arange(N) / N
    sim = simulate(car, 100.0, 5.0, clip=False, initiation=Initiation(height=0.0),
                   seed_wear=1e-6 * np.cos(3 * th), samples_per_rev=N)
    assert sim.harmonic_growth()[3] == pytest.approx(-C, rel=1e-6)


@pytest.mark.slow
def test_constant_K_on_the_commands(tmp_path, capsys, monkeypatch):
    from simulate.cli import sim_main
    from stability.cli.locus import main as locus_main
    from stability.cli.map import main as map_main
    monkeypatch.chdir(tmp_path)
    (tmp_path / "k.toml").write_text('model = "vehicle"\n[vehicle]\nnum = [3e5]\nden = [1.0]\n'
                                     '[parameters]\nFn0 = 4000.0\n')
    for main, argv in ((map_main, ["--vmin", "100", "--vmax", "110", "--kmax", "5", "--quiet"]),
                       (locus_main, ["--speed", "112", "--json", "l.json"]),
                       (sim_main, ["--speed", "112", "--duration", "2", "--json", "s.json"])):
        assert main(["--params", "k.toml", *argv]) == 0, capsys.readouterr().err
    import json
    assert json.loads((tmp_path / "l.json").read_text())["rhp_total"] == 0


def test_integrator_in_K_is_refused_by_name_and_a_common_factor_cancels(tmp_path, capsys):
    """A pole at lambda = 0 (den = [1, 10, 0]) means an unbounded force under a constant
    height: no static Fn0 to linearise about, refused by name; num = [1e5, 0] over the same
    den is K = 1e5/(lambda + 10) and gives that vehicle's roots exactly."""
    with pytest.raises(ParameterError, match="pole at lambda = 0"):
        VehicleModel.from_coefficients([1e5, 3e6], [1.0, 10.0, 0.0], Fn0=4000.0)
    with pytest.raises(ParameterError, match="pole at lambda = 0"):
        VehicleModel.from_state_space([[0.0]], [[1.0]], [[1e5]], [[3e5]], Fn0=4000.0)
    cancelled = VehicleModel.from_coefficients([1e5, 0.0], [1.0, 10.0, 0.0], Fn0=4000.0, Cwear=None)
    plain = VehicleModel.from_coefficients([1e5], [1.0, 10.0], Fn0=4000.0)
    assert cancelled.num == plain.num and cancelled.den == plain.den
    from stability.cli.map import main as map_main
    (tmp_path / "i.toml").write_text('model = "vehicle"\n[vehicle]\nnum = [1e5, 3e6]\n'
                                     'den = [1.0, 10.0, 0.0]\n[parameters]\nFn0 = 4000.0\n')
    code = map_main(["--params", str(tmp_path / "i.toml"), "--out", str(tmp_path / "m.png")])
    err = capsys.readouterr().err
    assert code == 2 and len(err.splitlines()) == 1 and "pole at lambda = 0" in err
    assert not (tmp_path / "m.png").exists()


def test_computed_vehicle_cwear_obeys_the_limit():
    """Fn0 = 1e7 makes kappa*K(inf) = 39 (issue 23): refused like a pinned Cwear >= 1.  The
    number is checked against eq. 3.22 written out with a central difference of |Fy|."""
    num = [1375400.0, 43953000.0, 281359000000.0]
    den = [4.6, 147.0, 1240000.0]
    car = VehicleModel.from_coefficients(num, den, Fn0=1e7)
    mf, Fn0, h = car.mf, 1e7, 1.0
    a = math.radians(car.alpha)
    dFy = (abs(mf.lateral_force(Fn0 + h, a, 0.0)) - abs(mf.lateral_force(Fn0 - h, a, 0.0))) / (2 * h)
    expected = car.nu * dFy * Fn0 * (num[0] / den[0])
    assert expected > 1
    with pytest.raises(ParameterError, match=rf"Cwear = {expected:.4g} .*\|Cwear\| < 1"):
        _ = car.cwear
    with pytest.raises(ParameterError, match=r"\|Cwear\| < 1"):
        find_roots(car, 100.0, kmax=3)
