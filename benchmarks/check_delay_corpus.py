"""Score the ``delay-roots`` command (and QPmR) on the delay-system corpus.

    python benchmarks/check_delay_corpus.py [--command delay-roots] [--only SUBSTR ...]
                                            [--timeout 120] [--force] [--no-qpmr] [-v]
                                            [--summary OUT.json]

For each ``benchmarks/delay_corpus/*.json`` (problem in the command's input format with a
complete reference list) this runs ``delay-roots FILE --json OUT`` in a subprocess and QPmR
(``qpmr.qpmr``, v3) on the same quasi-polynomial (matrix problems expanded into a
quasi-polynomial by permutation expansion when n <= 4, else QPmR is skipped), and prints:

* matched roots (a reference root is matched when found roots within ``REL`` relative
  supply its multiplicity), roots with a wrong multiplicity, missed and spurious roots
  (listed), the worst relative error of the matched ones;
* the command's count against the reference count, ``complete``, the exit status and time;
* the same for QPmR (its repeated roots, within ``REL`` of each other, are merged into one
  root with that multiplicity), and the time ratio.

Needs numpy, mpmath and qpmr in the running interpreter; the command may live in another
venv, e.g. ``--command /work/venv-corpus-engine/bin/delay-roots``.  About 7 minutes in all, most
of it QPmR (each QPmR run is stopped at ``--timeout`` too).

A problem passes when every reference root is matched with its multiplicity, nothing is
spurious, the count is right and the command exited 0.  The total line sums root units
(roots counted with multiplicity) and passed problems.
"""
from __future__ import annotations

import argparse
import json
import logging
import math
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
CORPUS = HERE / "delay_corpus"
sys.path.insert(0, str(CORPUS))
import refsolve  # noqa: E402  (expand_scalar for QPmR's input)

REL = 1e-8            # a found root matches a reference root within REL * |root|
ABS_FLOOR = 1e-12     # absolute floor of the tolerance for roots at s ~ 0
LIST_MAX = 8          # roots listed per category and problem


def tol(z):
    return max(REL * abs(z), ABS_FLOOR)


def match(ref, ref_mult, found, found_mult):
    """Assign found multiplicity units to reference roots within tol.

    Returns dict with per-reference units received, found units left over (spurious
    multiplicity), and the worst relative error of a matched root.
    """
    ref = np.asarray(ref, complex)
    found = np.asarray(found, complex)
    left = np.array(found_mult, int).copy()
    got = np.zeros(len(ref), int)
    worst = 0.0
    used = np.zeros(len(found), bool)
    for i in np.argsort(-np.asarray(ref_mult)):          # multiple roots first
        if found.size == 0:
            break
        d = np.abs(found - ref[i])
        for j in np.argsort(d):
            if d[j] > tol(ref[i]):
                break
            if left[j] == 0:
                continue
            take = min(left[j], ref_mult[i] - got[i])
            left[j] -= take
            got[i] += take
            used[j] = True
            worst = max(worst, d[j] / max(abs(ref[i]), ABS_FLOOR))
            if got[i] == ref_mult[i]:
                break
    return got, left, used, worst


def score(ref, ref_mult, found, found_mult, region):
    got, left, used, worst = match(ref, ref_mult, found, found_mult)
    ref_mult = np.asarray(ref_mult, int)
    full = got == ref_mult
    missed = got == 0
    wrong_mult = (~full) & (~missed)
    spurious = [(z, m) for z, m, u in zip(found, found_mult, used) if not u]
    extra_mult = [(z, int(k)) for z, k, u in zip(found, left, used) if u and k > 0]
    a, b, c, d = region
    outside = [z for z in found if not (a <= z.real <= b and c <= z.imag <= d)]
    return dict(units_ref=int(ref_mult.sum()), units_ok=int(np.minimum(got, ref_mult).sum()),
                n_full=int(full.sum()), n_ref=len(ref), missed=[ref[i] for i in np.nonzero(missed)[0]],
                wrong_mult=[(ref[i], int(ref_mult[i]), int(got[i])) for i in np.nonzero(wrong_mult)[0]],
                spurious=spurious, extra_mult=extra_mult, outside=outside, worst=worst)


def merge_repeats(z):
    """QPmR returns a multiple root repeated (or nearly): merge within tol into (root, mult)."""
    roots, mult = [], []
    for w in z:
        for i, r in enumerate(roots):
            if abs(w - r) <= tol(r):
                mult[i] += 1
                break
        else:
            roots.append(w)
            mult.append(1)
    return roots, mult


def run_command(cmd, path, timeout, force):
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "out.json"
        argv = cmd.split() + [str(path), "--json", str(out)] + (["--force"] if force else [])
        t = time.perf_counter()
        try:
            pr = subprocess.run(argv, capture_output=True, text=True, timeout=timeout)
        except subprocess.TimeoutExpired:
            return dict(status="timeout", time=time.perf_counter() - t, stderr="")
        dt = time.perf_counter() - t
        res = dict(status=pr.returncode, time=dt, stderr=pr.stderr.strip().splitlines()[-1:] or [""])
        if out.exists():
            try:
                res["json"] = json.loads(out.read_text())
            except json.JSONDecodeError as e:
                res["json_error"] = str(e)
        return res


def _qpmr_worker(co, de, region, conn):
    import qpmr
    logging.getLogger("qpmr").setLevel(logging.ERROR)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        t = time.perf_counter()
        try:
            z, _ = qpmr.qpmr(co, de, region=list(region))
            err = None
        except Exception as e:        # noqa: BLE001 -- a baseline failure is reported, not fatal
            z, err = None, f"{type(e).__name__}: {e}"
        dt = time.perf_counter() - t
    z = [] if z is None else [complex(w) for w in np.atleast_1d(z)]
    conn.send((z, err, dt))


def run_qpmr(prob, region, timeout):
    """QPmR (v3) in a child process (so a slow run can be stopped at the time limit)."""
    import multiprocessing as mp
    p = refsolve.Problem(prob["delays"], prob["matrices"])
    co, de = refsolve.expand_scalar(p)
    if co is None:
        return None
    a, b = mp.Pipe(duplex=False)
    proc = mp.Process(target=_qpmr_worker, args=(co, de, region, b))
    t = time.perf_counter()
    proc.start()
    if a.poll(timeout):
        z, err, dt = a.recv()
    else:
        z, err, dt = [], f"timeout after {timeout:.0f} s", time.perf_counter() - t
    proc.join(1.0)
    if proc.is_alive():
        proc.terminate()
        proc.join()
    roots, mult = merge_repeats(z)
    return dict(time=dt, roots=roots, mult=mult, error=err)


def fmt(z):
    return f"{z.real:+.12g}{z.imag:+.12g}j"


def report_lists(s, prefix):
    lines = []
    for key, label in (("missed", "missed"), ("wrong_mult", "wrong mult (root, ref, got)"),
                       ("spurious", "spurious (root, mult)"), ("extra_mult", "extra mult (root, units)"),
                       ("outside", "outside region")):
        items = s[key]
        if not items:
            continue
        shown = []
        for it in items[:LIST_MAX]:
            if isinstance(it, tuple):
                shown.append("(" + ", ".join(fmt(v) if isinstance(v, complex) else str(v) for v in it) + ")")
            else:
                shown.append(fmt(complex(it)))
        more = f" ... (+{len(items) - LIST_MAX})" if len(items) > LIST_MAX else ""
        lines.append(f"{prefix}{label} [{len(items)}]: " + ", ".join(shown) + more)
    return lines


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--command", default="delay-roots", help="the delay-roots command (may include args)")
    ap.add_argument("--only", nargs="*", default=None, help="problems whose file name contains one of these")
    ap.add_argument("--timeout", type=float, default=120.0)
    ap.add_argument("--force", action="store_true", help="pass --force to delay-roots")
    ap.add_argument("--no-qpmr", action="store_true")
    ap.add_argument("-v", "--verbose", action="store_true", help="print every reference root")
    ap.add_argument("--summary", help="write per-problem results as JSON")
    args = ap.parse_args(argv)

    files = sorted(CORPUS.glob("*.json"))
    if args.only:
        files = [f for f in files if any(o in f.stem for o in args.only)]
    tot = dict(units=0, ok=0, q_ok=0, q_units=0, passed=0, q_passed=0, n=0, t=0.0, tq=0.0, spur=0, q_spur=0)
    summary = []
    for f in files:
        prob = json.loads(f.read_text())
        ref = prob["reference"]
        R = [complex(a, b) for a, b in ref["roots"]]
        M = list(ref["multiplicities"])
        region = prob["region"]
        print(f"=== {f.stem}: {prob['name']}")
        print(f"    region {region}; reference: {len(R)} distinct roots, count {ref['count']}"
              f" (max multiplicity {max(M) if M else 0})")
        if args.verbose:
            for z, m in zip(R, M):
                print(f"      ref {fmt(z)}  x{m}")
        r = run_command(args.command, f, args.timeout, args.force)
        entry = dict(problem=f.stem, status=r["status"], time=r["time"], ref_count=ref["count"])
        passed = False
        if "json" in r:
            js = r["json"]
            F = [complex(a, b) for a, b in js.get("roots", [])]
            FM = list(js.get("multiplicities", [1] * len(F)))
            s = score(R, M, F, FM, region)
            cnt = js.get("count")
            cert = js.get("certified", [])
            ncert = sum(bool(c) for c in cert) if isinstance(cert, list) else cert
            passed = (s["units_ok"] == s["units_ref"] and not s["spurious"] and not s["extra_mult"]
                      and cnt == ref["count"] and r["status"] == 0)
            print(f"    delay-roots: exit {r['status']}, {r['time']:.2f} s, kind {js.get('kind')}, "
                  f"found {len(F)} distinct ({sum(FM)} with mult), count {cnt} "
                  f"({'right' if cnt == ref['count'] else 'WRONG'}), complete {js.get('complete')}, "
                  f"certified {ncert}/{len(F)}")
            print(f"    matched {s['n_full']}/{s['n_ref']} roots, {s['units_ok']}/{s['units_ref']} units, "
                  f"worst rel. error {s['worst']:.1e}; missed {len(s['missed'])}, wrong mult "
                  f"{len(s['wrong_mult'])}, spurious {len(s['spurious'])} -> {'PASS' if passed else 'FAIL'}")
            for line in report_lists(s, "      "):
                print(line)
            tot["ok"] += s["units_ok"]
            tot["spur"] += len(s["spurious"])
            entry.update(found=len(F), count=cnt, complete=js.get("complete"), units_ok=s["units_ok"],
                         units_ref=s["units_ref"], missed=len(s["missed"]), wrong_mult=len(s["wrong_mult"]),
                         spurious=len(s["spurious"]), passed=passed)
        else:
            print(f"    delay-roots: exit {r['status']}, {r['time']:.2f} s, NO JSON "
                  f"{r.get('json_error', '')} stderr: {r.get('stderr')}  -> FAIL")
            entry.update(passed=False, stderr=r.get("stderr"))
        if r["status"] not in (0,) and "json" in r:
            print(f"      stderr: {r.get('stderr')}")
        tot["units"] += int(np.sum(M))
        tot["n"] += 1
        tot["passed"] += passed
        tot["t"] += r["time"]
        if not args.no_qpmr:
            q = run_qpmr(prob, region, args.timeout)
            if q is None:
                print("    QPmR: skipped (matrix too large to expand)")
            else:
                s = score(R, M, q["roots"], q["mult"], region)
                qpass = s["units_ok"] == s["units_ref"] and not s["spurious"] and not s["extra_mult"]
                ratio = r["time"] / q["time"] if q["time"] > 0 else math.inf
                print(f"    QPmR: {q['time']:.2f} s (delay-roots/QPmR time {ratio:.1f}), found "
                      f"{len(q['roots'])} distinct; matched {s['n_full']}/{s['n_ref']}, {s['units_ok']}/"
                      f"{s['units_ref']} units, missed {len(s['missed'])}, "
                      f"wrong mult {len(s['wrong_mult'])}, "
                      f"spurious {len(s['spurious'])}{' error ' + q['error'] if q['error'] else ''}"
                      f" -> {'PASS' if qpass else 'FAIL'}")
                tot["q_ok"] += s["units_ok"]
                tot["q_units"] += s["units_ref"]
                tot["q_passed"] += qpass
                tot["q_spur"] += len(s["spurious"])
                tot["tq"] += q["time"]
                entry.update(qpmr_time=q["time"], qpmr_units_ok=s["units_ok"], qpmr_passed=qpass)
        summary.append(entry)
        sys.stdout.flush()
    print("=" * 100)
    print(f"TOTAL delay-roots: {tot['passed']}/{tot['n']} problems pass; roots {tot['ok']}/{tot['units']} "
          f"units ({100 * tot['ok'] / max(tot['units'], 1):.1f} %), spurious {tot['spur']}, "
          f"time {tot['t']:.1f} s")
    if not args.no_qpmr:
        print(f"TOTAL QPmR (on the {tot['q_units']} units it could be run on): "
              f"{tot['q_passed']} problems pass; "
              f"roots {tot['q_ok']}/{tot['q_units']} units, spurious {tot['q_spur']}, time {tot['tq']:.1f} s")
    if args.summary:
        Path(args.summary).write_text(json.dumps(summary, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
