"""Every model is its K: the contact stiffness, the state space and the discretisation
of each model against closed forms and independent computations written here."""
import math

import control
import mpmath as mp
import numpy as np
import pytest

from simulate.discretise import ModalFilter
from stability import load_preset
from stability.characteristic import (WearLoopBatch, belt_response, characteristic_matrix,
                                      wear_loop_polynomials)
from stability.errors import ParameterError
from stability.vehicle import VehicleModel

TYRE = load_preset("thesis-tyre")
QCAR = load_preset("thesis-quarter-car")
LAMS = [0.0, 3.7j, 50j, 180j, 2.5 + 410j, 2e3j, -15 + 8e3j]      # physical lambda [rad/s]


def k_tyre_mp(m, lam):
    """docs/theory/general-loop: K = cr*(mb l^2 + kb l + cb)/(mb l^2 + kb l + cb + cr)."""
    mp.mp.dps = 40
    x = mp.mpc(lam)
    p = m.mb * x ** 2 + m.kb * x + m.cb
    return complex(m.cr * p / (p + m.cr))


def k_qcar_mp(m, lam):
    """The quarter car (eqs. 3.47-3.49) on a unit height w = 1: solve M(lambda) z = [cr, 0, 0]
    for the three displacements and K = dFn/w = cr*(1 - zb)."""
    mp.mp.dps = 40
    x = mp.mpc(lam)
    sb = m.kb * x + m.cb                   # sidewall between belt and unsprung mass
    ss = m.ks * x + m.cs                   # suspension between unsprung and sprung mass
    M = mp.matrix([[m.mb * x ** 2 + sb + m.cr, -sb, 0],
                   [-sb, m.ma * x ** 2 + sb + ss, -ss],
                   [0, -ss, m.ms * x ** 2 + ss]])
    z = mp.lu_solve(M, mp.matrix([m.cr, 0, 0]))
    return complex(m.cr * (1 - z[0]))


@pytest.mark.parametrize("model, ref", [(TYRE, k_tyre_mp), (QCAR, k_qcar_mp),
                                        (TYRE.replace(kb=30.0, cb=2e6), k_tyre_mp),
                                        (QCAR.replace(ks=2000.0, ma=35.0), k_qcar_mp)])
def test_K_against_the_equations(model, ref):
    got = model.K(np.array(LAMS))
    want = np.array([ref(model, lam) for lam in LAMS])
    scale = np.maximum(np.abs(want), 1e-9 * float(model.cr))
    assert np.all(np.abs(got - want) <= 1e-12 * scale), (got, want)
    assert model.K_inf == model.cr
    assert abs(model.K(1e9j) - model.cr) < 1e-5 * model.cr       # the contact is stiff


def test_structural_zero_is_exact_for_the_quarter_car_only():
    num_q, _ = QCAR.contact_stiffness()
    num_t, _ = TYRE.contact_stiffness()
    assert num_q[0] == 0.0                                         # floats on the road: K(0) = 0
    assert num_t[0] == pytest.approx(TYRE.cr * TYRE.cb, rel=1e-14)  # K(0) = cr*cb/(cb + cr)


def test_batch_K_equals_row_by_row():
    kb = np.array([50.0, 147.0, 900.0])
    qb = QCAR.replace(kb=kb, ms=np.array([[300.0], [383.0]]))
    got = qb.K(180j)
    assert got.shape == (2, 3)
    for i, ms in enumerate((300.0, 383.0)):
        for j, k in enumerate(kb):
            want = k_qcar_mp(QCAR.replace(kb=k, ms=ms), 180j)
            assert abs(got[i, j] - want) <= 1e-12 * abs(want)


@pytest.mark.parametrize("model", [TYRE, QCAR, QCAR.replace(cs=4e4, ks=900.0)])
def test_state_space_transfer_function_is_K(model):
    A, B, C, D = model.state_space()
    sys = control.ss(A, B, C, D)
    names = model.output_names
    assert names[0] == "dFn" and len(names) == C.shape[0]
    for lam in LAMS[1:]:
        y = np.asarray(sys(lam)).ravel()
        want = k_tyre_mp(model, lam) if model.kind == "tyre" else k_qcar_mp(model, lam)
        assert abs(y[0] - want) <= 1e-10 * max(abs(want), 1.0)
        # the belt's displacement per unit height is H = 1 - K/cr (docs/theory/general-loop)
        assert abs(y[1] - (1 - want / model.cr)) <= 1e-10


def test_vehicle_state_space_and_modes_give_its_K():
    v = VehicleModel.from_coefficients([2e5, 3e7, 4e9], [1.0, 90.0, 4e4], Fn0=4000.0)
    sys = control.ss(*v.state_space())
    p, b, r, D = v.modes()
    for lam in (3j, 150j, 1 + 900j):
        want = (2e5 * lam ** 2 + 3e7 * lam + 4e9) / (lam ** 2 + 90 * lam + 4e4)
        assert abs(complex(sys(lam)) - want) <= 1e-12 * abs(want)
        fr = D[0, 0] + np.sum(r[0] * b[:, 0] / (lam - p))
        assert abs(fr - want) <= 1e-12 * abs(want)
        assert abs(v.K(lam) - want) <= 1e-13 * abs(want)


def test_quarter_car_entered_as_its_K_gives_the_same_wear_loop():
    num, den = QCAR.contact_stiffness()
    v = VehicleModel.from_coefficients(num[::-1], den[::-1], Fn0=float(QCAR.Fn0), Cwear=0.02)
    Dv, Qv, _ = wear_loop_polynomials(v)
    Dq, Qq, _ = wear_loop_polynomials(QCAR, cwear=0.02)
    np.testing.assert_allclose(Dv, Dq, rtol=1e-15)
    np.testing.assert_allclose(Qv, Qq, rtol=1e-14, atol=1e-14 * np.abs(Qq).max())


def old_state_space(m):
    """The displacement state space the simulator used before (written out again here)."""
    if m.kind == "tyre":
        A = np.array([[0.0, 1.0], [-(m.cb + m.cr) / m.mb, -m.kb / m.mb]])
        return A, np.array([0.0, m.cr / m.mb]), np.array([[1.0, 0.0]])
    M = np.diag([m.mb, m.ma, m.ms])
    K = np.array([[m.cb + m.cr, -m.cb, 0], [-m.cb, m.cb + m.cs, -m.cs], [0, -m.cs, m.cs]])
    Kd = np.array([[m.kb, -m.kb, 0], [-m.kb, m.kb + m.ks, -m.ks], [0, -m.ks, m.ks]])
    Mi = np.linalg.inv(M)
    A = np.block([[np.zeros((3, 3)), np.eye(3)], [-Mi @ K, -Mi @ Kd]])
    B = np.concatenate([np.zeros(3), Mi @ np.array([m.cr, 0, 0])])
    return A, B, np.hstack([np.eye(3), np.zeros((3, 3))])


@pytest.mark.parametrize("model", [TYRE, QCAR])
@pytest.mark.parametrize("speed", [40.0, 112.0, 130.0])
def test_discretisation_equals_the_old_one(model, speed):
    N = 512
    h = 2 * math.pi / float(model.Omega(speed)) / N
    new = ModalFilter.from_model(model, h)
    A, B, C = old_state_space(model)
    lam, V = np.linalg.eig(A)
    old = ModalFilter._build(lam, np.linalg.solve(V, B.astype(complex))[:, None], C @ V,
                             ("zb", "za", "zs")[:C.shape[0]], h)
    np.testing.assert_allclose(np.sort_complex(new.E), np.sort_complex(old.E), rtol=1e-13)
    rng = np.random.default_rng(3)
    w = np.cumsum(rng.normal(size=(1, N)), axis=1) * 1e-5       # a rough road [m]
    y_new, _ = new.run(np.zeros(new.lam.size, complex), w)
    y_old, _ = old.run(np.zeros(old.lam.size, complex), w)
    zb = y_old[0]
    force = model.cr * (w[0] - zb)                               # eq. 3.1
    assert new.names == ("dFn",) + old.names
    np.testing.assert_allclose(y_new[1:], y_old, rtol=0, atol=1e-10 * np.abs(y_old).max())
    np.testing.assert_allclose(y_new[0], force, rtol=0, atol=1e-9 * np.abs(force).max())


def test_characteristic_matrix_block_is_the_mechanics():
    s = np.array([0.002 + 3.1j, -0.01 + 11.6j])
    V = 95.0
    x = s * float(QCAR.Omega(V))
    A = characteristic_matrix(QCAR, s, V)
    for i, xi in enumerate(x):
        lam = complex(xi)
        E = np.exp(-2 * np.pi * s[i])
        ref = k_qcar_mp(QCAR, lam)             # K = cr*(1 - cr*[M^-1]_11): the block's inverse
        Minv11 = np.linalg.inv(A[i, :3, :3])[0, 0]
        assert abs(QCAR.cr * (1 - QCAR.cr * Minv11) - ref) <= 1e-9 * abs(ref)
        assert A[i, 0, 3] == pytest.approx(-QCAR.cr * E, rel=1e-15)
        assert A[i, 3, 3] == pytest.approx(-1 + E * (1 - QCAR.cwear), rel=1e-15)
    H = belt_response(QCAR, s, V)
    np.testing.assert_allclose(H, 1 - np.array([k_qcar_mp(QCAR, complex(z)) for z in x]) / QCAR.cr,
                               rtol=1e-10)


def test_a_vehicle_has_no_matrix_or_belt():
    v = VehicleModel.from_coefficients([2e5, 3e7, 4e9], [1.0, 90.0, 4e4], Fn0=4000.0)
    with pytest.raises(ParameterError, match="contact stiffness K only"):
        characteristic_matrix(v, 1j, 100.0)
    with pytest.raises(ParameterError, match="contact stiffness K only"):
        belt_response(v, 1j, 100.0)


def test_at_speeds_and_replace_unchecked_build_fresh_objects():
    sysm = WearLoopBatch(QCAR, np.array([60.0, 90.0]))
    sysm.physical_poles()
    other = sysm.at_speeds(np.array([75.0, 120.0, 130.0]))
    direct = WearLoopBatch(QCAR, np.array([75.0, 120.0, 130.0]))
    for name in ("D", "Q", "dD", "dQ", "Omega", "C"):
        np.testing.assert_array_equal(getattr(other, name), getattr(direct, name))
    np.testing.assert_allclose(np.sort_complex(other.mechanical_poles()[1]),
                               np.sort_complex(direct.mechanical_poles()[1]), rtol=1e-12)
    sub = other.subset([2, 0])
    np.testing.assert_array_equal(sub.speed, [130.0, 75.0])
    with pytest.raises(ValueError):
        sub.at_speeds(80.0)
    m = TYRE
    _ = m.cwear                                   # fill the cache: the copy must not reuse it
    fast = m.replace_unchecked(nu=2 * m.nu, cb=1.1e6)
    slow = m.replace(nu=2 * m.nu, cb=1.1e6)
    assert fast.cwear == pytest.approx(slow.cwear, rel=1e-15)
    assert fast.cwear == pytest.approx(2 * m.cwear, rel=1e-12)
    assert fast.K(50j) == pytest.approx(slow.K(50j), rel=1e-15)
