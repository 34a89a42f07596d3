"""The general delay engine's gaps of issue 18 item 3 and issue 23 (stability.delay, delay-roots).

References are independent of the code under test: roots chosen exactly representable in
double precision (dyadic), closed forms of difference equations, and mpmath determinants
with mpmath.findroot written here.
"""
from __future__ import annotations

import json
import math
import subprocess
import sys

import mpmath
import numpy as np
import pytest

from stability.cli.delay import main as delay_main
from stability.delay import DelayProblem, delay_roots
from stability.errors import CertificationError, ConvergenceError
from stability.status import Status


def times_lambert(Q):
    """Q(s) * (s + e^(-s)) as a quasi-polynomial (Q ascending)."""
    Q = np.asarray(Q, float)
    rows = np.zeros((2, Q.size + 1))
    rows[0, 1:] = Q
    rows[1, :Q.size] = Q
    return DelayProblem.from_quasipolynomial(rows, [0, 1])


# ----- close roots (issue 18 item 3) ------------------------------------------------------
def test_two_simple_roots_6e_11_apart_are_two_roots():
    """(s + 1/2)(s + 1/2 - 2^-34)(s + e^-s): both factors' coefficients are exact doubles,
    so the stored function has exactly these two simple roots, 5.8e-11 apart."""
    a, b = -0.5, -0.5 + 2.0 ** -34
    Q = [a * b, -(a + b), 1.0]
    assert Q[0] == 0.25 - 2.0 ** -35 and Q[1] == 1 - 2.0 ** -34        # exact in double
    r = delay_roots(times_lambert(Q), (-3, 1, -10, 10))
    near = np.abs(r.roots + 0.5) < 1e-6
    assert near.sum() == 2 and np.all(r.multiplicities[near] == 1)
    assert not r.cluster[near].any() and r.certified[near].all() and r.status is Status.OK
    got = np.sort(r.roots[near].real)
    assert abs(got[0] - a) < 1e-15 and abs(got[1] - b) < 1e-15
    assert np.all(r.radius[near] < 0.5 * (b - a))       # each disc holds one of the two


def test_roots_either_side_of_the_axis_give_a_verdict():
    """(s^2 - c)(s + e^-s) with c = fl(2.25e-22): roots +-sqrt(c) ~ +-1.5e-11, one in each
    half-plane: the certified root with Re s > 0 makes the system unstable."""
    c = 2.25e-22
    with mpmath.workdps(40):
        root = float(mpmath.sqrt(mpmath.mpf(c)))
    r = delay_roots(times_lambert([-c, 0, 1.0]), (-3, 1, -10, 10))
    near = np.abs(r.roots) < 1e-6
    assert near.sum() == 2 and np.all(r.multiplicities[near] == 1) and r.certified[near].all()
    z = r.roots[near][np.argsort(r.roots[near].real)]
    assert abs(z[0] + root) < 1e-25 and abs(z[1] - root) < 1e-25
    assert list(r.sign[near][np.argsort(r.roots[near].real)]) == [-1, 1]
    assert r.is_stable is False and "Re s > 0" in r.stability()[1]


def test_zeros_no_certificate_can_separate_are_one_flagged_cluster():
    """diag(s - 1, s - (1 + 2^-52), s + e^-s): two zeros 2.2e-16 apart (exact entries).
    No disc can hold one of them alone at the certificates' resolution (1e-15 relative):
    one entry of multiplicity 2, flagged ``cluster``, its disc holding both, and a note."""
    e = 2.0 ** -52
    mats = [[[[-1, 1], 0, 0], [0, [-(1 + e), 1], 0], [0, 0, [0, 1]]],
            [[0, 0, 0], [0, 0, 0], [0, 0, [1]]]]
    r = delay_roots(DelayProblem.from_matrices([0, 1], mats), (-3, 2, -3, 3))
    i = int(np.argmin(np.abs(r.roots - 1)))
    assert r.multiplicities[i] == 2 and r.cluster[i] and r.certified[i]
    assert abs(r.roots[i] - 1) <= r.radius[i] and abs(r.roots[i] - (1 + e)) <= r.radius[i]
    assert r.radius[i] < 1e-9 and r.sign[i] == 1
    assert any("could not be separated" in n for n in r.notes)
    others = np.delete(np.arange(r.roots.size), i)
    assert np.all(r.multiplicities[others] == 1) and not r.cluster[others].any()
    assert r.complete and r.count == r.found


# ----- roots on edges and corners (issue 18 item 3) ---------------------------------------
LN2 = math.log(2)


def corner_problem():
    """(1 + e^-s)(1 + e^-s / 2): roots j(2k+1)pi and -ln 2 + j(2k+1)pi (closed forms)."""
    return DelayProblem.from_matrices([0, 1, 2], [[[[1]]], [[[1.5]]], [[[0.5]]]])


def test_roots_on_all_four_corners_are_found_and_flagged():
    region = (-LN2, 0.0, math.pi, 3 * math.pi)
    r = delay_roots(corner_problem(), region)
    ref = np.array([1j * math.pi, 3j * math.pi, -LN2 + 1j * math.pi, -LN2 + 3j * math.pi])
    assert r.status is Status.OK and r.complete and r.certified.all()
    d = np.array([np.min(np.abs(r.roots - z)) for z in ref])
    assert d.max() < 1e-12 and r.roots.size == 4
    assert r.on_boundary.all()


def test_roots_on_an_edge_flagged_the_inner_ones_not(tmp_path):
    region = [-LN2, 1.0, 0.5, 4 * math.pi]
    f = tmp_path / "p.json"
    f.write_text(json.dumps({"delays": [0, 1, 2], "matrices": [[[[1]]], [[[1.5]]], [[[0.5]]]],
                             "region": region}))
    out = tmp_path / "r.json"
    assert delay_main([str(f), "--json", str(out)]) == 0
    d = json.loads(out.read_text())
    z = np.array([complex(*w) for w in d["roots"]])
    edge = np.abs(z.real + LN2) < 1e-12
    inner = np.abs(z.real) < 1e-12
    assert edge.sum() == 2 and inner.sum() == 2 and z.size == 4
    assert np.allclose(np.sort(z.imag[edge]), [math.pi, 3 * math.pi], atol=1e-12)
    assert [b for b, e in zip(d["on_boundary"], edge) if e] == [True, True]
    assert [b for b, i in zip(d["on_boundary"], inner) if i] == [False, False]
    assert d["status"] == "OK" and all(d["certified"])


def test_edges_through_lambert_roots_anywhere():
    """s + e^-s with the rectangle's edges through two of its roots (Lambert W, all branches):
    every root of the closed rectangle is listed, the two on its boundary flagged."""
    from scipy.special import lambertw
    p = DelayProblem.from_quasipolynomial([[0, 1], [1, 0]], [0, 1])
    W = np.array([complex(lambertw(-1, k)) for k in range(-6, 7)])
    rng = np.random.default_rng(0)
    for trial in range(6):
        za, zb = W[rng.choice(W.size, 2, replace=False)]
        x0, x1 = sorted((za.real, zb.real))
        y0, y1 = sorted((za.imag, zb.imag))
        x1, y1 = max(x1, x0 + 1), max(y1, y0 + 1)
        x0 -= trial % 3 == 1                        # corners become edges
        y1 += trial % 3 == 2
        r = delay_roots(p, (x0, x1, y0, y1))
        ins = W[(W.real >= x0) & (W.real <= x1) & (W.imag >= y0) & (W.imag <= y1)]
        listed = r.roots[r.in_requested_region]
        assert r.status is Status.OK and listed.size == ins.size
        assert all(np.min(np.abs(listed - z)) < 1e-12 for z in ins)
        assert all(r.on_boundary[np.argmin(np.abs(r.roots - z))] for z in (za, zb))


# ----- a moderately large matrix system (issue 18 item 3) ---------------------------------
@pytest.mark.slow
def test_sixteen_by_sixteen_three_delays_against_mpmath_determinant():
    n = 16
    rng = np.random.default_rng(5)
    A0 = -1.5 * np.eye(n) + rng.normal(scale=0.3, size=(n, n))
    As = [rng.normal(scale=0.3, size=(n, n)) for _ in range(3)]
    taus = [1.0, 2.3, 3.7]
    r = delay_roots(DelayProblem.from_state_space(A0, As, taus), (-2, 1, 0.5, 1.5))
    assert r.status is Status.OK and r.count >= 8

    def det_mp(s):
        e = [mpmath.exp(-t * s) for t in taus]
        M = mpmath.matrix(n, n)
        for i in range(n):
            for j in range(n):
                M[i, j] = ((s if i == j else 0) - A0[i, j]
                           - sum(A[i, j] * ei for A, ei in zip(As, e)))
        return mpmath.det(M)
    with mpmath.workdps(30):
        for z in r.roots[[0, r.roots.size // 2, -1]]:        # the rightmost, a middle and the last
            zz = complex(mpmath.findroot(det_mp, mpmath.mpc(z)))
            assert abs(zz - z) < 1e-12 * (1 + abs(z))


# ----- the command (issue 23) -------------------------------------------------------------
def test_deeply_nested_json_is_bad_input(tmp_path, capsys):
    f = tmp_path / "p.json"
    f.write_text("[" * 100000 + "]" * 100000)
    out = tmp_path / "r.json"
    assert delay_main([str(f), "--json", str(out)]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "nested" in err and not out.exists()


@pytest.mark.parametrize("where", ["coefficient", "delay", "region"])
def test_integers_beyond_the_double_range_are_bad_input(tmp_path, capsys, where):
    huge = "1" + "0" * 400
    text = {"coefficient": f'{{"delays": [0, 1], "matrices": [[[[0, 1]]], [[[{huge}]]]], '
                           '"region": [-1, 1, -1, 1]}',
            "delay": f'{{"delays": [0, {huge}], "matrices": [[[[0, 1]]], [[[1]]]], '
                     '"region": [-1, 1, -1, 1]}',
            "region": f'{{"delays": [0, 1], "matrices": [[[[0, 1]]], [[[1]]]], '
                      f'"region": [-1, {huge}, -1, 1]}}'}[where]
    f = tmp_path / "p.json"
    f.write_text(text)
    assert delay_main([str(f), "--json", str(tmp_path / "r.json")]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and ("range" in err or "finite" in err)
    assert not (tmp_path / "r.json").exists()


def test_documented_maximum_degree_200_answers(tmp_path):
    """1 + s^200: roots e^(j pi (2k + 1)/200); the rectangle around s = 1 holds six."""
    f = tmp_path / "p.json"
    f.write_text(json.dumps({"delays": [0], "matrices": [[[[1] + [0] * 199 + [1]]]],
                             "region": [0.9, 1.1, -0.1, 0.1]}))
    out = tmp_path / "r.json"
    assert delay_main([str(f), "--json", str(out)]) == 0
    d = json.loads(out.read_text())
    z = np.sort_complex(np.array([complex(*w) for w in d["roots"]]))
    k = np.arange(-3, 3)
    ref = np.sort_complex(np.exp(1j * math.pi * (2 * k + 1) / 200))
    assert z.size == 6 and np.max(np.abs(z - ref)) < 1e-13 and all(d["certified"])


def test_output_never_the_input(tmp_path, capsys):
    f = tmp_path / "p.json"
    text = json.dumps({"delays": [0, 1], "matrices": [[[[0, 1]]], [[[1]]]], "region": [-5, 1, -20, 20]})
    f.write_text(text)
    for flag in ("--json", "--out"):
        assert delay_main([str(f), flag, str(f)]) == 2
        err = capsys.readouterr().err
        assert len(err.strip().splitlines()) == 1 and "input" in err
        assert f.read_text() == text


def test_interrupted_while_writing_leaves_the_old_files(tmp_path, monkeypatch):
    """The JSON and the figure are one transaction: an interruption while the figure is
    drawn (after the JSON is ready) leaves both old files as they were."""
    f = tmp_path / "p.json"
    f.write_text(json.dumps({"delays": [0, 1], "matrices": [[[[0, 1]]], [[[1]]]],
                             "region": [-5, 1, -20, 20]}))
    out_json, out_png = tmp_path / "out.json", tmp_path / "out.png"
    out_json.write_text("old json")
    out_png.write_bytes(b"old png")
    import stability.output as output

    def interrupted(*args, **kw):
        raise KeyboardInterrupt
    monkeypatch.setattr(output, "_draw", interrupted)
    assert delay_main([str(f), "--json", str(out_json), "--out", str(out_png)]) == 130
    assert out_json.read_text() == "old json" and out_png.read_bytes() == b"old png"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.json", "out.png", "p.json"]


def test_command_module_imports_no_numerics_before_its_signal_handlers():
    code = ("import sys, stability.cli.delay; "
            "print(any(m in sys.modules for m in ('numpy', 'mpmath', 'scipy')))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


# ----- one result vocabulary (issue 18 item 1) --------------------------------------------
def test_delay_roots_status_and_check_raise_the_package_errors():
    import dataclasses
    p = DelayProblem.from_quasipolynomial([[0, 1], [1, 0]], [0, 1])
    r = delay_roots(p, (-5, 1, -20, 20))
    assert r.status is Status.OK and not r.failed and r.check() is r
    assert np.array_equal(r.radius, r.radii, equal_nan=True)
    bad = dataclasses.replace(r, count=r.count + 1, complete=False, failures=[
        {"rectangle": [-5, 1, -20, 20], "count": r.count + 1, "found": r.found, "message": "x",
         "status": Status.INCOMPLETE}])
    assert bad.status is Status.INCOMPLETE and bad.failed
    with pytest.raises(CertificationError):
        bad.check()
    stuck = dataclasses.replace(r, complete=False, failures=[
        {"rectangle": [0, 1, 0, 1], "count": 1, "found": 0, "message": "y",
         "status": Status.NOT_CONVERGED}])
    with pytest.raises(ConvergenceError):
        stuck.check()
    unc = dataclasses.replace(r, certified=np.r_[False, r.certified[1:]])
    assert unc.status is Status.UNCERTIFIED
    with pytest.raises(CertificationError):
        unc.check()
    assert json.loads(json.dumps(bad.to_dict()))["status"] == "INCOMPLETE"


def test_rootset_speaks_the_same_vocabulary(monkeypatch):
    import stability
    from failures import force_completeness_miscount
    m = stability.load_preset("thesis-tyre")
    r = stability.find_roots(m, np.array([100.0, 105.0]), kmax=6)
    assert all(s is Status.OK for s in r.status) and r.complete.all() and r.check() is r
    assert r.roots.shape == r.certified.shape == r.radius.shape
    assert np.array_equal(r.roots[..., :7], r.chain) and np.array_equal(r.certified[..., :7],
                                                                        r.chain_certified)
    force_completeness_miscount(monkeypatch)
    bad = stability.find_roots(m, np.array([100.0, 105.0]), kmax=6)
    assert all(s is Status.INCOMPLETE for s in bad.status) and not bad.complete.any()
    with pytest.raises(CertificationError, match="100 km/h"):
        bad.check()
