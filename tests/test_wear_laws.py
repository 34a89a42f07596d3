"""Sueoka's global wear law (docs/theory/wear-laws.rst): kappa_s from the tread life or from
a_s, a_c; the bands lie where Veen's are and the rates scale with kappa; refusals."""
import json
import math

import numpy as np
import pytest

from stability import ParameterError, find_roots, load_preset
from stability.cli.map import main as map_main
from stability.sweep import stability_map

TYRE = load_preset("thesis-tyre")
QCAR = load_preset("thesis-quarter-car")


def test_kappa_from_the_tread_life():
    # U0 = h*1e-3*(2*pi*r)/1e6 m per revolution, kappa_s = n*U0/Fn0 (section 12)
    h = 0.16
    m = TYRE.replace(wear_law="sueoka", uniform_wear=h)
    U0 = h * 1e-3 * 2 * math.pi * 0.300 / 1e6
    Fn0 = 3955.0 + 4.6 * 9.81
    assert m.kappa == pytest.approx(U0 / Fn0, rel=1e-14)
    assert m.kappa == pytest.approx(7.54e-14, rel=1e-3)            # the spec's example
    assert m.cwear == pytest.approx(U0 / Fn0 * 0.299e6, rel=1e-14)  # Cwear = kappa*K(inf), K(inf) = cr
    m2 = TYRE.replace(wear_law="sueoka", uniform_wear=h, n=2.0)
    assert m2.kappa == pytest.approx(2 * U0 / Fn0, rel=1e-14)       # n*U0/Fn0


def test_kappa_from_a_s_and_a_c():
    # kappa_s = n*nu*beta^n*Fn0^(n-1), beta = |a_s*alpha + a_c*gamma| (alpha, gamma in rad)
    m = QCAR.replace(wear_law="sueoka", a_s=0.5, a_c=0.2, gamma=-2.0, n=1.5)
    beta = abs(0.5 * math.radians(-1.0) + 0.2 * math.radians(-2.0))
    Fn0 = (20.0 + 383.0 + 4.6) * 9.81
    assert m.kappa == pytest.approx(1.5 * 1.09e-13 * beta ** 1.5 * Fn0 ** 0.5, rel=1e-13)


def test_bands_lie_where_veens_are_and_rates_scale_with_kappa():
    veen = stability_map(TYRE, 10, 130, dv=1.0, kmax=12, progress=False)
    m = TYRE.replace(wear_law="sueoka", uniform_wear=0.16)
    sue = stability_map(m, 10, 130, dv=1.0, kmax=12, progress=False)
    assert [b.k for b in sue.bands] == [b.k for b in veen.bands]
    ratio = m.kappa / TYRE.kappa
    for a, b in zip(veen.bands, sue.bands):
        assert abs(a.v_from - b.v_from) < 1e-3 and abs(a.v_to - b.v_to) < 1e-3   # ~4e-4 km/h
        # first order: Re s_k ~ -kappa*Re K/(2*pi), so the peak growth scales with kappa
        assert b.max_growth_per_rev / a.max_growth_per_rev == pytest.approx(ratio, rel=1e-3)
    r = find_roots(m, 105.0, kmax=12)
    assert not r.failed and r.rhp_upper == 1 and r.unstable[5]


@pytest.mark.parametrize("changes, words", [
    (dict(wear_law="sueoka"), "needs uniform_wear"),
    (dict(wear_law="sueoka", uniform_wear=0.16, a_s=0.5), "not both"),
    (dict(uniform_wear=0.16), "belong to wear_law = 'sueoka'"),
    (dict(wear_law="archard"), "not allowed"),
    (dict(wear_law="sueoka", uniform_wear=-1.0), "uniform_wear"),
    (dict(wear_law="sueoka", uniform_wear=math.inf), "finite"),
])
def test_inconsistent_wear_laws_are_refused(changes, words):
    with pytest.raises(ParameterError, match=words):
        TYRE.replace(**changes)


def test_string_parameters_on_the_command_line(tmp_path, capsys):
    out = tmp_path / "m.json"
    code = map_main(["--set", "wear_law=sueoka", "--set", "uniform_wear=0.16", "--vmin", "95",
                     "--vmax", "115", "--dv", "1", "--kmax", "6", "--json", str(out),
                     "--out", str(tmp_path / "m.png"), "--quiet"])
    assert code == 0
    d = json.loads(out.read_text())
    assert d["parameters"]["wear_law"] == "sueoka" and d["parameters"]["uniform_wear"] == 0.16
    assert d["kappa"] == pytest.approx(0.16e-3 * 2 * math.pi * 0.3 / 1e6 / (3955 + 4.6 * 9.81), rel=1e-12)
    assert np.isclose(d["cwear"], d["kappa"] * 0.299e6, rtol=1e-14)
    code = map_main(["--set", "wear_law=sueoka", "--quiet", "--out", str(tmp_path / "x.png")])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and "uniform_wear" in err
    assert not (tmp_path / "x.png").exists()


def test_kappa_pin_and_parameter_files(tmp_path):
    import json
    from stability import load_params
    from stability.cli.locus import main as locus_main
    m = TYRE.replace(kappa=2.0e-11)
    assert m.cwear == pytest.approx(2.0e-11 * 0.299e6, rel=1e-15) and m.parameters()["kappa"] == 2.0e-11
    with pytest.raises(ParameterError, match="not both"):
        TYRE.replace(kappa=2.0e-11, Cwear=1e-5)
    p = tmp_path / "p.toml"
    p.write_text('base = "thesis-tyre"\n[parameters]\nwear_law = "sueoka"\nuniform_wear = 0.16\n'
                 'patch_length = 0.1\npatch_pressure = "parabolic"\n')
    f = load_params(p)                       # the optional keys of a file are not dropped
    assert (f.wear_law, f.uniform_wear, f.patch_length, f.patch_pressure) == ("sueoka", 0.16, 0.1, "parabolic")
    out = tmp_path / "l.json"
    assert locus_main(["--speed", "100", "--set", "kappa=2e-11", "--json", str(out),
                       "--out", str(tmp_path / "l.png")]) == 0
    d = json.loads(out.read_text())
    assert d["kappa"] == 2e-11 and d["cwear"] == pytest.approx(2e-11 * 0.299e6, rel=1e-15)
