"""Property-based tests (hypothesis): random physical parameter sets and hostile command lines.

Root properties, over both models, random speeds, Cwear from 1e-10 to 0.5
(log-uniform, pinned) and damping down to 1 % of the thesis value:

* no row fails; the argument-principle count equals the roots found, every root is
  certified, and the right-half-plane counts equal an independent argument-principle
  count of the tests' own det A (tests/independent.py);
* each wear-chain root satisfies e^(2*pi*s_k) = mu(s_k) (docs/theory/wear-loop.rst),
  checked with mu evaluated independently in mpmath from the matrices, and lies
  within the fixed-point bound of the first-order estimate
  j*k + Log(mu(j*k))/(2*pi) (an O(Cwear^2*|H|*|H'|) distance);
* every unstable root the count sees is in the band table of the map, no speed of the
  map fails, and the bands at its ends give the independent count.

A CLI fuzz test runs every command on random, mostly hostile, arguments: exit
0, 2 or 3 only, one line per message, no traceback, no file changed on exit 2
and no temporary file left behind.

Every property runs over the full ranges: damping down to 1 % of the thesis value,
Cwear from 1e-10 to 0.5; the command lines include Cwear = 0, tiny Cwear and kb = 0
(undamped mechanics).
"""
import contextlib
import io
import math
import os
import tempfile
from unittest import mock

import mpmath
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from reports.cli import main as report_main
from simulate.cli import sim_main, study_main
from stability import load_preset
from stability import output
from stability import budget
from stability.cli.chart import main as chart_main
from stability.cli.locus import main as locus_main
from stability.cli.map import main as map_main
from stability.roots import find_roots
from stability.sweep import stability_map

import independent as ind

TYRE = load_preset("thesis-tyre")
QCAR = load_preset("thesis-quarter-car")
KMAX = 8
#: |2*pi*Re s - ln|mu(s)|| allowed, relative to kappa*K (kappa = 1 + |d ln mu/ds|, K = kmax + 1/2)
EQUATION_TOL = 1e-10
def fuzz(examples):
    """Few examples (the fuzz files add at most ~40 s), no deadline, reproducible."""
    return settings(max_examples=examples, deadline=None, derandomize=True, database=None,
                    suppress_health_check=[HealthCheck.too_slow])


@st.composite
def models(draw, damping_min=0.01, cwear=(1e-10, 0.5)):
    """A random physical parameter set of either model with a pinned Cwear.

    Hypothesis draws a seed; the values come from numpy's generator so that they
    are spread as stated (log-uniform Cwear and damping factor, uniform scale
    factors 0.5..2 on masses and stiffnesses) rather than clustered on simple floats.
    """
    rng = np.random.default_rng(draw(st.integers(0, 2 ** 32 - 1)))
    base = TYRE if rng.random() < 0.5 else QCAR
    f = lambda: rng.uniform(0.5, 2.0)
    log_u = lambda lo, hi: 10.0 ** rng.uniform(math.log10(lo), math.log10(hi))
    ch = {"mb": base.mb * f(), "cb": base.cb * f(), "cr": base.cr * f(),
          "kb": base.kb * log_u(damping_min, 3.0), "r": base.r * rng.uniform(0.8, 1.3),
          "Cwear": log_u(*cwear)}
    if base.kind == "quarter-car":
        ch.update(ma=base.ma * f(), ms=base.ms * f(), cs=base.cs * f(),
                  ks=base.ks * log_u(damping_min, 3.0))
    return base.replace(**ch)


speeds = st.floats(10.0, 200.0)


# ------------------------------------------------------------------ independent mu(s)
_mu_mp = ind.wear_multiplier      # mu(s) = 1 - Cwear + Cwear*H(s) of the tests' oracle (section 7)


#: Examples of the two property tests below: 15 by default, 50 in the slow set (CI runs both).
PROPERTY_EXAMPLES = [15, pytest.param(50, marks=pytest.mark.slow)]


@pytest.mark.parametrize("examples", PROPERTY_EXAMPLES)
def test_count_equals_certified_roots_and_chain_equation(examples):
    fuzz(examples)(given(m=models(), v=speeds)(_count_equals_certified_roots))()


def _count_equals_certified_roots(m, v):
    rs = find_roots(m, v, kmax=KMAX)            # no exception may escape
    assert not rs.failed, rs.messages           # a failed row is a failure of the package
    # the count equals the roots found, and the RHP counts are the oracle's argument principle
    assert rs.region_count == rs.roots_found
    assert rs.rhp_total == 2 * rs.rhp_upper + rs.rhp_real
    assert (rs.rhp_upper, rs.rhp_real) == ind.rhp_counts(m, v, KMAX)
    K = KMAX + 0.5
    with mpmath.workdps(40):
        for k in range(1, KMAX + 1):
            s = mpmath.mpc(complex(rs.chain[k]))
            assert rs.chain_certified[k]                 # a row that did not fail proves every sign
            mu = _mu_mp(m, v, s)
            h = mpmath.mpf("1e-8")
            dlog = abs((mpmath.log(_mu_mp(m, v, s + h)) - mpmath.log(_mu_mp(m, v, s - h))) / (2 * h))
            kappa = 1 + float(dlog)
            # e^(2*pi*s) = mu(s): the modulus (growth) and the phase (spot number)
            assert abs(float(2 * mpmath.pi * s.real - mpmath.log(abs(mu)))) <= EQUATION_TOL * kappa * K
            phase = float(2 * mpmath.pi * s.imag - mpmath.arg(mu)) / (2 * math.pi)
            assert abs(phase - round(phase)) <= EQUATION_TOL * kappa * K
            # distance to the first-order estimate: t = F(t) = Log(mu(j*k + t))/(2*pi), so
            # |t - t1| <= L*|t1|/(1 - L), L = max |F'| on the segment = |mu'/mu|/(2*pi)
            jk = mpmath.mpc(0, k)
            t1 = mpmath.log(_mu_mp(m, v, jk)) / (2 * mpmath.pi)
            t = s - jk
            L = 0.0
            for z in (jk, s):
                d = (mpmath.log(_mu_mp(m, v, z + h)) - mpmath.log(_mu_mp(m, v, z - h))) / (2 * h)
                L = max(L, float(abs(d)) / (2 * math.pi))
            L *= 1.2                                     # margin for |F'| between the two ends
            if L < 0.5:                                  # where the first-order theory holds
                assert float(abs(t - t1)) <= L * float(abs(t1)) / (1 - L) + 1e-13 * k


@pytest.mark.parametrize("examples", PROPERTY_EXAMPLES)
def test_every_counted_unstable_root_is_in_the_bands(examples):
    fuzz(examples)(given(m=models(), v=st.floats(20.0, 150.0))(_counted_roots_in_bands))()


def _counted_roots_in_bands(m, v):
    mp = stability_map(m, v, v + 2.0, dv=0.5, kmax=KMAX, progress=False)
    assert mp.failed_velocities == [], mp.failures     # a failed speed is a failure, not a skip
    rs = mp.rootset
    for i, V in enumerate(mp.velocities):
        covering = [b for b in mp.bands if b.v_from <= V <= b.v_to]
        assert sum(b.k >= 1 for b in covering) == rs.rhp_upper[i]
        assert sum(b.k == 0 for b in covering) == rs.rhp_real[i]
        if i in (0, mp.velocities.size - 1):           # the bands against the oracle's count
            assert (sum(b.k >= 1 for b in covering), sum(b.k == 0 for b in covering)) == \
                ind.rhp_counts(m, float(V), KMAX), V
        for k in range(1, KMAX + 1):                   # each unstable chain root has its band
            if rs.chain[i, k].real > 0:                # (at a root swap: the band that holds it)
                assert any(b.k == k and b.branch in ("chain", "off-chain") for b in covering), (V, k)
        for z in rs.mechanical[i]:                     # and each unstable root off the chain:
            if np.isfinite(z) and z.real > 0 and z.imag > 0:   # its own band, or at a root swap
                assert any(b.k == max(1, round(z.imag)) and b.branch in ("off-chain", "chain")
                           for b in covering), (V, z)          # the chain band that holds it


# ------------------------------------------------------------------ CLI fuzz
NUM = ["0", "-1", "1e308", "-1e-5", "nan", "inf", "abc", "", "1e-300", "1e6"]
SETS = ["kb=30", "kb=0", "kb=1", "Cwear=0.2", "Cwear=-0.5", "Cwear=1", "Cwear=0.01", "n=3",
        "Cwear=0", "Cwear=1e-10",
        "mb=1e-300", "pKy2=0", "cb=1e300", "foo=1", "kb", "kb=abc", "alpha=20", "Fl0=10000",
        "ks=10", "ma=1e9"]
FILES = ["out.png", "out.json", "folder.json", "/proc/x.json", "missing/x.png", "x.jpeg", "",
         "-", "old.png", "old.json"]
MODEL_FLAGS = {"--set": SETS, "--preset": ["thesis-tyre", "thesis-quarter-car", "nope", "swift-205-60R15"],
               "--model": ["tyre", "quarter-car", "car"], "--params": ["p.toml", "bad.toml", "none.toml"]}
#: Values a command should accept (each flag draws from these half of the time).
BENIGN = {"95", "10", "110", "130", "0.5", "3", "112", "50", "2.5", "1.5", "100", "105",
          "16", "59", "scan.csv", "tyre", "road", "kb=30", "kb=1", "Cwear=0.01", "Cwear=0.2",
          "Cwear=0", "Cwear=1e-10", "kb=0",
          "Cwear=-0.5", "Fl0=10000", "ks=10", "out.png", "out.json", "old.png", "old.json", "-",
          "thesis-tyre", "thesis-quarter-car", "quarter-car", "p.toml", "50 60", "100 120",
          "1 2", "0.5 1", "100 112", "r.pdf", "alpha", "speed", "init_height", "2"}
COMMANDS = {
    "stability-map": (map_main, ["--vmin", "100", "--vmax", "101", "--kmax", "4", "--quiet"], {
        "--vmin": NUM + ["95", "10"], "--vmax": NUM + ["110", "99", "130"],
        "--dv": NUM + ["0.5", "1e-9", "0.001"], "--kmax": ["0", "3", "101", "-2", "x"],
        "--out": FILES, "--json": FILES}),
    "stability-locus": (locus_main, ["--speed", "100"], {
        "--speed": NUM + ["112", "50"], "--omega-max": ["2.5", "3", "1e308", "1.5", "0.5", "nan"],
        "--out": FILES, "--json": FILES}),
    "stability-chart": (chart_main, ["--vary", "kb", "--range", "100", "200", "--kmax", "2",
                                     "--slices", "2", "--vmin", "100", "--vmax", "105", "--quiet"], {
        "--vary": ["kb", "cb", "Cwear", "n", "foo", "alpha"], "--range": ["1e5 1e300", "-1e-5 1e-4",
                                                                           "200 100", "nan 1", "50 60"],
        "--slices": ["2", "1", "100000", "x"], "--kmax": ["2", "0", "50"],
        "--vmin": NUM + ["100"], "--vmax": NUM + ["105"], "--out": FILES, "--json": FILES}),
    "wear-sim": (sim_main, ["--duration", "1"], {
        "--speed": NUM + ["112", "50"], "--duration": NUM + ["0.5", "1e9"],
        "--samples-per-rev": ["16", "15", "0", "59", "2097152", "x"],
        "--init-profile": ["scan.csv", "bad.csv", "none.csv"], "--init-length": NUM,
        "--init-height": NUM, "--init-source": ["tyre", "road", "x"], "--nonlinear": None,
        "--no-clip": None, "--out": FILES, "--json": FILES}),
    "wear-study": (study_main, ["--vary", "kb", "--duration", "0.5"], {
        "--vary": ["kb", "speed", "duration", "Cwear", "foo", "init_height"],
        "--values": ["1 2", "1e308", "nan", "-5", "100 120"], "--factors": ["0.5 1", "0", "1e300"],
        "--speed": NUM + ["112"], "--duration": NUM + ["0.5"], "--json": FILES}),
    "stability-report": (report_main, ["--vmin", "100", "--vmax", "101", "--kmax", "3"], {
        "--vmin": NUM, "--vmax": NUM, "--dv": NUM, "--speeds": NUM + ["100 112"],
        "--model": ["both", "tyre"], "--study": None, "--out": ["r.pdf", "r.png", "/proc/r.pdf", ""]}),
}


def _files(folder):
    (folder / "folder.json").mkdir()
    (folder / "old.png").write_bytes(b"old png")
    (folder / "old.json").write_text("old json")
    (folder / "p.toml").write_text('base = "thesis-tyre"\n[parameters]\nkb = 100.0\n')
    (folder / "bad.toml").write_text('base = "thesis-tyre"\n[derive]\nfn = "x"\n')
    (folder / "scan.csv").write_text("0,0.001\n90,0\n180,-0.001\n")
    (folder / "bad.csv").write_text("0,0.001\n90,inf\n")


def _snapshot(folder):
    return {p.name: (p.read_bytes() if p.is_file() else None) for p in folder.iterdir()}


@st.composite
def command_lines(draw, name):
    main, base, flags = COMMANDS[name]
    names = sorted({**flags, **MODEL_FLAGS})
    chosen = draw(st.lists(st.sampled_from(names), max_size=4, unique=True))
    argv = list(base)
    for flag in chosen:
        values = {**flags, **MODEL_FLAGS}[flag]
        if values is None:
            argv.append(flag)
            continue
        good = [v for v in values if v in BENIGN]
        value = draw(st.sampled_from(good if good and draw(st.booleans()) else values))
        several = flag in ("--range", "--values", "--factors", "--speeds")
        argv += [flag] + (value.split(" ") if several else [value])
    return argv


CLI_EXAMPLES = [("stability-map", 30), ("stability-locus", 12), ("stability-chart", 12),
                ("wear-sim", 20), ("wear-study", 30), ("stability-report", 30)]


@pytest.mark.parametrize("name, examples",
                         [(name, max(2, n // 5)) for name, n in CLI_EXAMPLES]
                         + [pytest.param(name, n, marks=pytest.mark.slow) for name, n in CLI_EXAMPLES])
def test_cli_fuzz(name, examples):
    """Each command on random command lines: a fifth of the examples by default (at least 2),
    all of them in the slow set (``-m slow``, run by CI)."""
    main = COMMANDS[name][0]

    @fuzz(examples)
    @given(argv=command_lines(name))
    def check(argv):
        with tempfile.TemporaryDirectory() as d:
            folder = __import__("pathlib").Path(d)
            _files(folder)
            before = _snapshot(folder)
            out, err = io.StringIO(), io.StringIO()
            cwd = os.getcwd()
            os.chdir(folder)
            try:
                # a small budget: what is accepted runs in seconds, the rest is refused
                with mock.patch.object(budget, "WORK_BUDGET_S", 3.0), \
                        contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
                    code = main(argv)
            finally:
                os.chdir(cwd)
            text = err.getvalue()
            assert code in (0, 2, 3), (argv, code, text)
            assert "Traceback" not in text, (argv, text)
            lines = text.splitlines()
            assert len(lines) <= 3, (argv, text)
            for line in lines:
                assert line.startswith(name + ": "), (argv, line)
            after = _snapshot(folder)
            if code == 2:
                assert after == before, (argv, text)
            assert not [p for p in after if p.startswith(".")], (argv, "temporary left")

    check()


# ------------------------------------------------------------------ vehicle fuzz (issue 23)
#: Chart variables a vehicle takes (numbers only; the choice keys are refused by name).
VEHICLE_VARIABLES = [("Fn0", "3000 5000"), ("nu", "1e-13 2e-13"), ("n", "0.5 2"), ("r", "0.25 0.35"),
                     ("alpha", "-2 -0.5"), ("Cwear", "0.001 0.01"), ("kappa", "1e-11 1e-10"),
                     ("patch_length", "0 0.05"), ("pDy1", "-1.1 -0.9"), ("wear_law", "0 1")]


def _random_vehicle(rng):
    """The [vehicle] table and parameters of a random vehicle the rules may or may not accept.

    2-5 modes (a quarter of them undamped), K's size over 24 decades (1e-6 .. 1e18 N/m) and
    the coefficients' numerical scale over 24 more (num and den times 1e-12 .. 1e12), or a
    constant K of either sign, or an integrator (a pole at 0: refused by name)."""
    form = rng.choice(["modes", "modes", "modes", "constant", "integrator"])
    size = 10.0 ** rng.uniform(-6, 18)
    if form == "constant":
        num, den = np.array([size * rng.choice([-1.0, 1.0])]), np.array([1.0])
    else:
        den = np.array([1.0])
        w0 = 10.0 ** rng.uniform(0, 4)
        for _ in range(rng.integers(2, 6)):
            w = w0 * 10.0 ** rng.uniform(0, 2)
            zeta = 0.0 if rng.random() < 0.25 else 10.0 ** rng.uniform(-3, -0.3)
            den = np.polymul(den, [1.0, 2 * zeta * w, w * w])
        if form == "integrator":
            den = np.polymul(den, [1.0, 0.0])
        num = size * (den + np.concatenate([[0.0], rng.normal(size=den.size - 1) * np.abs(den[1:])]))
        scale = 10.0 ** rng.uniform(-12, 12)
        num, den = num * scale, den * scale
    params = {"Fn0": float(10.0 ** rng.uniform(2, 5))}
    if rng.random() < 0.6:
        params["Cwear"] = float(rng.choice([-1.0, 1.0]) * 10.0 ** rng.uniform(-8, -0.5))
    return num, den, params


def _vehicle_toml(num, den, params):
    fmt = lambda a: "[" + ", ".join(repr(float(x)) for x in a) + "]"
    return ("model = \"vehicle\"\n[vehicle]\n" f"num = {fmt(num)}\nden = {fmt(den)}\n[parameters]\n"
            + "".join(f"{k} = {v!r}\n" for k, v in params.items()))


def _no_figure(result, tmp, fmt, options):
    with open(tmp, "wb") as fh:            # the figure's file, without drawing it
        fh.write(b"figure")


def test_vehicle_fuzz_every_answer_is_an_exit_code_and_one_line():
    """Random vehicles (issue 23): every command ends in 0, 2 or 3 with one line, never an
    internal error, within a small budget; a refusal changes no file."""
    seen = vehicle_fuzz(23, 16)
    assert 0 in seen and 2 in seen


def vehicle_fuzz(seed, trials):
    """Run ``trials`` random vehicle command lines from ``seed``; return the exit codes seen."""
    rng = np.random.default_rng(seed)
    commands = [
        (map_main, "stability-map", lambda v: ["--vmin", f"{v:g}", "--vmax", f"{v + 1:g}", "--dv",
                                                "0.5", "--kmax", "4", "--quiet", "--out", "o.png"]),
        (locus_main, "stability-locus", lambda v: ["--speed", f"{v:g}", "--omega-max", "3.5",
                                                    "--out", "o.png"]),
        (chart_main, "stability-chart", None),
        (sim_main, "wear-sim", lambda v: ["--speed", f"{v:g}", "--duration", "0.5",
                                           "--samples-per-rev", "64", "--out", "o.png"]),
    ]
    seen = set()
    for trial in range(trials):
        num, den, params = _random_vehicle(rng)
        main, prog, args = commands[trial % len(commands)]
        v = float(rng.uniform(20, 130))
        if args is None:
            name, rng_text = VEHICLE_VARIABLES[rng.integers(len(VEHICLE_VARIABLES))]
            argv = ["--vary", name, "--range", *rng_text.split(), "--vmin", f"{v:g}", "--vmax",
                    f"{v + 2:g}", "--kmax", "2", "--slices", "2", "--quiet", "--out", "o.png"]
        else:
            argv = args(v)
        with tempfile.TemporaryDirectory() as d:
            folder = __import__("pathlib").Path(d)
            (folder / "v.toml").write_text(_vehicle_toml(num, den, params))
            (folder / "o.png").write_bytes(b"old png")
            before = _snapshot(folder)
            out, err = io.StringIO(), io.StringIO()
            cwd = os.getcwd()
            os.chdir(folder)
            try:
                # a small budget (what is accepted runs in about a second), figures not drawn
                with mock.patch.object(budget, "WORK_BUDGET_S", 3.0 if args is None else 1.0), \
                        mock.patch.object(output, "_draw", _no_figure), \
                        contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
                    code = main(["--params", "v.toml", *argv])
            finally:
                os.chdir(cwd)
            text = err.getvalue()
            case = (prog, num.tolist(), den.tolist(), params, argv, code, text)
            assert code in (0, 2, 3), case
            assert "internal error" not in text and "Traceback" not in text, case
            lines = text.splitlines()
            assert all(line.startswith(prog + ": ") for line in lines), case
            if code == 2:
                assert len(lines) == 1 and _snapshot(folder) == before, case
            if code == 3:                  # one failure line (warnings of accepted input aside)
                assert len([ln for ln in lines if ": warning: " not in ln]) <= 1, case
            seen.add(code)
    return seen
