"""Simulator of the general wear loop (issue 12): any vehicle, a contact patch, Sueoka's law.

References are independent of the simulator: the root engine (itself checked against
mpmath elsewhere), the closed forms of docs/theory/general-loop.rst, docs/theory/patch.rst,
docs/theory/wear-laws.rst evaluated here, the
shipped models' own simulation path, and exact identities of the linear equations.
"""
import json
import math

import control
import mpmath
import numpy as np
import pytest

from simulate import Initiation, simulate
from simulate.cli import sim_main
from simulate.simulator import patch_weights
from stability import load_preset
from stability.errors import ConvergenceError, ParameterError
from stability.roots import find_roots
from stability.vehicle import VehicleModel

TYRE = load_preset("thesis-tyre")
QCAR = load_preset("thesis-quarter-car")
CAB = (30.0, 8e3, 400.0)         # cab mass [kg], mount stiffness [N/m], damping [Ns/m]
G = 9.81
N = 4096
THETA = 2 * np.pi * np.arange(N) / N


def chain_ss(m, cab=None):
    """python-control state space of the mass chain (belt, axle, body[, cab]) on the tyre.

    Built from the mass, stiffness and damping matrices (docs/theory/tyre-models.rst plus a cab
    on a mount to the body); input the contact height w [m], output dFn = cr*(w - zb) [N].
    Returns the system and the total mass [kg].
    """
    masses = [m.mb, m.ma, m.ms] + ([cab[0]] if cab else [])
    springs = [m.cb, m.cs] + ([cab[1]] if cab else [])       # between consecutive masses
    dampers = [m.kb, m.ks] + ([cab[2]] if cab else [])
    n = len(masses)
    M = np.diag(masses)
    K = np.zeros((n, n))
    Kd = np.zeros((n, n))
    for j, (c, d) in enumerate(zip(springs, dampers)):
        for A, v in ((K, c), (Kd, d)):
            A[j, j] += v
            A[j + 1, j + 1] += v
            A[j, j + 1] -= v
            A[j + 1, j] -= v
    K[0, 0] += m.cr                                          # the road spring
    Mi = np.linalg.inv(M)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Mi @ K, -Mi @ Kd]])
    f = np.zeros(n)
    f[0] = m.cr
    B = np.concatenate([np.zeros(n), Mi @ f])[:, None]
    C = np.zeros((1, 2 * n))
    C[0, 0] = -m.cr
    return control.ss(A, B, C, [[m.cr]]), sum(masses)


def vehicle_of(m, system, total_mass, **extra):
    """The VehicleModel of a python-control system with the shipped model's wear data."""
    return VehicleModel.from_control(system, Fn0=total_mass * G, r=m.r, nu=m.nu, n=m.n,
                                     alpha=m.alpha, gamma=m.gamma, **extra)


def eigen_run(model, speed, kmax, duration=30.0):
    """The exactly linear model from a seed in every harmonic 1..kmax (as cross_check)."""
    seed = 1e-6 * sum(np.cos(k * THETA + 0.3 * k) for k in range(1, kmax + 1))
    return simulate(model, speed, duration, clip=False, initiation=Initiation(height=0.0),
                    seed_wear=seed, kmax=kmax, samples_per_rev=N)


# ------------------------------------------------------------------ (a) a four-mass vehicle
# measured at 80 km/h, 4096 samples per revolution, 30 s: relative differences 8.7e-4
# (k = 1, unstable), 3.2e-4 (k = 3), 3.8e-4 (k = 5), 3.2e-4 (k = 8); the brief's 0.3 %
FOUR_MASS_AGREEMENT = 3e-3


def test_four_mass_vehicle_growth_matches_its_roots():
    system, total = chain_ss(QCAR, CAB)
    v = vehicle_of(QCAR, system, total).replace(nu=100 * QCAR.nu)   # growth ~1e-3 per rev
    V = 80.0
    r = find_roots(v, V, kmax=10)
    g = eigen_run(v, V, 10).harmonic_growth()
    assert r.growth_per_rev[1] > 0                            # an unstable harmonic among them
    for k in (1, 3, 5, 8):
        assert abs(r.growth_per_rev[k]) > 1e-4                # far above the fit's resolution
        assert g[k] == pytest.approx(r.growth_per_rev[k], rel=FOUR_MASS_AGREEMENT)
    # the cab matters: the same chain without it grows 2.2 % differently at k = 1, seven
    # times the tolerance, so a simulator that lost the cab would fail
    system3, total3 = chain_ss(QCAR)
    r3 = find_roots(vehicle_of(QCAR, system3, total3).replace(nu=100 * QCAR.nu), V, kmax=10)
    assert abs(r3.growth_per_rev[1] - r.growth_per_rev[1]) > 5 * FOUR_MASS_AGREEMENT * abs(g[1])


# ------------------------------------------------------------------ (b) shipped models as vehicles
# measured: 5.9e-15 (clipped linear), 1.7e-14 (nonlinear), 1.0e-15 (unclipped) relative
AS_VEHICLE_AGREEMENT = 1e-12


@pytest.mark.parametrize("options", [{}, {"nonlinear": True}, {"clip": False}],
                         ids=["linear", "nonlinear", "unclipped"])
def test_quarter_car_entered_as_a_vehicle_simulates_like_the_shipped_one(options):
    system, total = chain_ss(QCAR)
    v = vehicle_of(QCAR, system, total)
    assert float(v.Fn0) == pytest.approx(float(QCAR.Fn0), rel=1e-15)
    a = simulate(QCAR, 112.0, 5.0, **options)
    b = simulate(v, 112.0, 5.0, **options)
    scale = np.max(np.abs(a.wear_m))
    assert np.max(np.abs(a.wear_m - b.wear_m)) <= AS_VEHICLE_AGREEMENT * scale
    assert np.max(np.abs(a.force_N - b.force_N)) <= AS_VEHICLE_AGREEMENT * float(QCAR.Fn0)
    assert b.displacements_m == {}                            # a vehicle has no named masses


def test_tyre_as_a_transfer_function_with_patch_and_sueoka_matches_the_shipped_path():
    mb, kb, cb, cr = (float(getattr(TYRE, k)) for k in ("mb", "kb", "cb", "cr"))
    K = control.tf([cr * mb, cr * kb, cr * cb], [mb, kb, cb + cr])   # docs/theory/general-loop.rst
    extra = dict(patch_length=0.12, patch_pressure="parabolic", wear_law="sueoka",
                 uniform_wear=0.16)
    v = VehicleModel.from_control(K, Fn0=float(TYRE.Fn0), r=TYRE.r, nu=TYRE.nu, n=TYRE.n,
                                  alpha=TYRE.alpha, gamma=TYRE.gamma, **extra)
    t = TYRE.replace(**extra)
    for nonlinear in (False, True):
        a = simulate(t, 112.0, 2.0, nonlinear=nonlinear)
        b = simulate(v, 112.0, 2.0, nonlinear=nonlinear)
        assert np.max(np.abs(a.wear_m - b.wear_m)) <= AS_VEHICLE_AGREEMENT * np.max(np.abs(a.wear_m))
        assert b.uniform_wear_m == pytest.approx(a.uniform_wear_m, rel=1e-14)


def test_undamped_vehicle_simulates_like_the_undamped_tyre():
    """Poles on the imaginary axis are legal (docs/theory/general-loop.rst): kb = 0, |E| = 1."""
    t = TYRE.replace(kb=0.0)
    mb, cb, cr = (float(getattr(t, k)) for k in ("mb", "cb", "cr"))
    v = VehicleModel.from_control(control.tf([cr * mb, 0.0, cr * cb], [mb, 0.0, cb + cr]),
                                  Fn0=float(t.Fn0), r=t.r)
    assert np.all(v.poles().real == 0)
    a = simulate(t, 112.0, 2.0)
    b = simulate(v, 112.0, 2.0)
    # measured 1.2e-15
    assert np.max(np.abs(a.wear_m - b.wear_m)) <= AS_VEHICLE_AGREEMENT * np.max(np.abs(a.wear_m))


def test_repeated_poles_are_numerical_trouble_not_bad_input():
    v = VehicleModel.from_coefficients([1e5, 0.0], [1.0, 20.0, 100.0], Fn0=4000.0)  # (l + 10)^2
    with pytest.raises(ConvergenceError, match="repeated pole"):
        simulate(v, 100.0, 1.0)


# ------------------------------------------------------------------ (c) Sueoka's law
SUEOKA = TYRE.replace(wear_law="sueoka", uniform_wear=0.16)
SMALL = Initiation(height=1e-4)       # 0.1 mm: force variations ~30 N against Fn0 = 4000 N


def test_sueoka_uniform_wear_is_the_tread_life():
    res = simulate(SUEOKA, 112.0, 1.0)
    U0 = 0.16e-3 * 2 * math.pi * 0.300 / 1e6              # h mm per 1000 km -> m per revolution
    assert res.uniform_wear_m == pytest.approx(U0 * res.revolutions, rel=1e-14)
    # the variation is small against the uniform part and carries the initiation's imprint
    assert 0 < res.max_wear_m < 0.1 * res.uniform_wear_m


@pytest.mark.parametrize("n, tol", [(1.0, 1e-12), (1.5, 1e-2)])
def test_sueoka_linear_and_nonlinear_agree_for_a_small_initiation(n, tol):
    m = SUEOKA.replace(n=n)
    lin = simulate(m, 112.0, 5.0, initiation=SMALL)
    non = simulate(m, 112.0, 5.0, initiation=SMALL, nonlinear=True)
    rel = np.max(np.abs(non.wear_m - lin.wear_m)) / np.max(np.abs(lin.wear_m))
    # n = 1: U0*(Fn/Fn0) is linear in Fn, the two laws are the same; n = 1.5: the second
    # order term (n - 1)/2*dFn/Fn0 ~ 4e-3 at ~30 N (measured 1.9e-3)
    assert rel < tol
    if n != 1.0:
        assert rel > 1e-4                                     # the nonlinear law really differs
        dF = np.max(np.abs(lin.force_N - float(m.Fn0)))
        assert rel < 2 * (n - 1) / 2 * dF / float(m.Fn0)


def test_sueoka_contour_is_veens_times_minus_kappa_ratio():
    ratio = -SUEOKA.kappa / TYRE.kappa
    assert ratio == pytest.approx(-7.54e-14 / 6.05e-11, rel=2e-3)   # docs/theory/wear-laws.rst example
    one = 2 * math.pi * float(TYRE.r) / (112.0 / 3.6)            # one revolution [s]
    for revs in (1, 16):
        ve = simulate(TYRE, 112.0, revs * one * (1 + 1e-9), clip=False)
        su = simulate(SUEOKA, 112.0, revs * one * (1 + 1e-9), clip=False)
        assert su.revolutions == ve.revolutions == revs
        scale = np.max(np.abs(ratio * ve.wear_m))
        dev = np.max(np.abs(su.wear_m - ratio * ve.wear_m)) / scale
        if revs == 1:       # one passage: both are -kappa*dFn of the same height input
            assert dev < 1e-12
        else:               # later passages feed back with different kappa: second order,
            # about (revs - 1)*Cwear (measured 1.2e-4 after 16 revolutions)
            assert dev < 2 * (revs - 1) * float(TYRE.cwear)
        # spots opposite: where Veen's u is highest, Sueoka's material removed is lowest
        assert np.argmax(su.wear_m) == np.argmin(ve.wear_m)
    # exact for every revolution against Veen's law with the same coefficient, mirrored
    pinned = TYRE.replace(Cwear=float(SUEOKA.cwear))
    ve = simulate(pinned, 112.0, 1.0, clip=False)
    su = simulate(SUEOKA, 112.0, 1.0, clip=False)
    assert np.max(np.abs(su.wear_m + ve.wear_m)) < 1e-12 * np.max(np.abs(ve.wear_m))


def test_sueoka_json_and_figure_say_material_removed(tmp_path):
    import matplotlib
    matplotlib.use("Agg")
    res = simulate(SUEOKA, 112.0, 0.5)
    d = res.to_dict()
    assert d["wear_law"] == "sueoka" and "material removed" in d["wear_quantity"]
    assert d["kappa"] == pytest.approx(7.5396e-14, rel=1e-4)
    assert d["uniform_wear_m"] == res.uniform_wear_m > 0
    fig = res.plot()
    assert "material removed" in fig._suptitle.get_text()
    assert simulate(TYRE, 112.0, 0.5).to_dict()["uniform_wear_m"] == 0.0


# ------------------------------------------------------------------ (d) the contact patch
def patch_F(phi, k, pressure):
    """F(j*k) in closed form (docs/theory/patch.rst), written out here."""
    x = phi * k
    if pressure == "uniform":
        return math.sin(x) / x
    return 3 * (math.sin(x) - x * math.cos(x)) / x ** 3     # 3(z cosh z - sinh z)/z^3 at z = jx


def tyre_K(m, lam):
    mb, kb, cb, cr = (float(getattr(m, k)) for k in ("mb", "kb", "cb", "cr"))
    P = mb * lam ** 2 + kb * lam + cb
    return cr * P / (P + cr)


@pytest.mark.parametrize("pressure", ["uniform", "parabolic"])
def test_patch_kernel_transforms_to_the_closed_form(pressure):
    phi = 0.2
    w = patch_weights(N, phi, pressure)
    assert w.sum() == pytest.approx(1.0, abs=1e-15) and np.all(w >= 0)
    Fd = np.fft.rfft(w)[1:31]
    k = np.arange(1, 31)
    Fc = np.array([patch_F(phi, kk, pressure) for kk in k])
    h = 2 * math.pi / N
    # the exact mean of the cell-average signal: F(j*k)*sinc(k*h/2) plus its aliases
    # F(j*(k +- N))*sinc((k +- N)*h/2), each below k/(phi*N^2) (measured 8.5e-6 at k = 25)
    assert np.max(np.abs(Fd.imag)) < 1e-15
    alias = 2 * k / (phi * N ** 2)
    assert np.all(np.abs(Fd.real - Fc * np.sinc(k * h / 2 / math.pi)) < 1.5 * alias)
    assert np.max(np.abs(Fd.real - Fc)) < 2e-5


# measured at 105 km/h, 30 s, 4096 samples: |sim/first-order - 1| <= 7.3e-4 (uniform),
# 8.8e-4 (parabolic) over k = 3, 5, 6, 9; the brief's 0.5 %
PATCH_AGREEMENT = 5e-3


@pytest.mark.parametrize("pressure", ["uniform", "parabolic"])
def test_patch_growth_matches_the_first_order_closed_form(pressure):
    m = TYRE.replace(nu=100 * TYRE.nu, patch_length=0.12, patch_pressure=pressure)
    V = 105.0
    phi = 0.12 / 2 / float(m.r)
    Om = V / 3.6 / float(m.r)
    g = eigen_run(m, V, 10).harmonic_growth()
    kappa = float(m.cwear) / float(m.cr)
    for k in (3, 5, 6, 9):
        mu = 1 - kappa * patch_F(phi, k, pressure) ** 2 * tyre_K(m, 1j * Om * k)
        expected = abs(mu) - 1                      # e^(2 pi sigma_k) - 1
        assert abs(expected) > 5e-4
        assert g[k] == pytest.approx(expected, rel=PATCH_AGREEMENT)
        point = abs(1 - kappa * tyre_K(m, 1j * Om * k)) - 1
        assert abs(point - expected) > 4 * PATCH_AGREEMENT * abs(expected)   # the patch is seen
    # beyond first order: the exact root of e^(2 pi s) = 1 - kappa*F(s)^2*K(Omega*s) near
    # j*5 (the growing harmonic), by mpmath from the closed forms (measured 6.7e-4, 7.5e-4)

    def F(z):
        x = phi * z
        if pressure == "uniform":
            return mpmath.sinh(x) / x
        return 3 * (x * mpmath.cosh(x) - mpmath.sinh(x)) / x ** 3

    char = lambda z: mpmath.exp(2 * mpmath.pi * z) - 1 + kappa * F(z) ** 2 * tyre_K(m, Om * z)
    root = mpmath.findroot(char, mpmath.mpc(0.0001, 5.0))
    assert abs(root.imag - 5) < 0.1
    exact = float(mpmath.expm1(2 * mpmath.pi * root.real))
    assert exact > 5e-4
    assert g[5] == pytest.approx(exact, rel=FOUR_MASS_AGREEMENT)


def test_zero_patch_is_the_point_contact_exactly():
    a = simulate(TYRE, 112.0, 2.0)
    b = simulate(TYRE.replace(patch_length=0.0, patch_pressure="parabolic"), 112.0, 2.0)
    assert np.array_equal(a.wear_m, b.wear_m)


def test_patch_notch_silences_its_spot_number():
    """2a = 2*pi*r/15 (uniform): F(j*15) = 0, the 15th harmonic neither grows nor decays."""
    m = TYRE.replace(nu=100 * TYRE.nu, patch_length=2 * math.pi * 0.300 / 15)
    g = eigen_run(m, 112.0, 15, duration=10.0).harmonic_growth()
    g_point = eigen_run(TYRE.replace(nu=100 * TYRE.nu), 112.0, 15, duration=10.0).harmonic_growth()
    assert abs(g_point[15]) > 1e-3
    # the sampled kernel's F(j*15) is an alias of order 2k/(phi*N^2) ~ 1e-5, its square
    # times Cwear ~ 1e-13 (measured 8.8e-15 against -1.9e-3 for the point contact)
    assert abs(g[15]) < 1e-10


# ------------------------------------------------------------------ (e) bad input
def test_patch_too_large_is_refused_by_the_model():
    with pytest.raises(ParameterError, match="patch_length"):
        TYRE.replace(patch_length=0.5)


def test_patch_below_the_sampling_is_refused_by_the_simulator(tmp_path, capsys):
    m = TYRE.replace(patch_length=0.001)         # 1 mm: 0.54 samples at 1024 per revolution
    with pytest.raises(ParameterError, match=r"patch_length = 0\.001 m .*samples_per_rev >= 7540"):
        simulate(m, 112.0, 1.0, samples_per_rev=1024)
    simulate(m, 112.0, 0.1, samples_per_rev=7540)  # the advised sampling is accepted
    out, js = tmp_path / "s.png", tmp_path / "s.json"
    code = sim_main(["--set", "patch_length=0.001", "--samples-per-rev", "1024", "--duration", "1",
                     "--out", str(out), "--json", str(js)])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and "patch_length" in err
    assert not out.exists() and not js.exists()


def test_command_runs_a_sueoka_patch_model(tmp_path):
    js = tmp_path / "s.json"
    assert sim_main(["--set", "wear_law=sueoka", "--set", "uniform_wear=0.16",
                     "--set", "patch_length=0.12", "--set", "patch_pressure=parabolic",
                     "--duration", "1", "--samples-per-rev", "1024",
                     "--out", str(tmp_path / "s.png"), "--json", str(js)]) == 0
    d = json.loads(js.read_text())
    ref = simulate(TYRE.replace(wear_law="sueoka", uniform_wear=0.16, patch_length=0.12,
                                patch_pressure="parabolic"), 112.0, 1.0, samples_per_rev=1024)
    assert d["wear_law"] == "sueoka" and d["patch_length_m"] == 0.12
    assert np.allclose(d["wear_m"], ref.wear_m, rtol=0, atol=1e-15 * ref.max_wear_m + 1e-30)
