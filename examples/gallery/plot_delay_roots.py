"""
Roots of any delay system with delay-roots
==========================================

The package's root engine is not limited to tyres: ``delay-roots`` (and
:func:`stability.delay.delay_roots`) finds all zeros of
f(s) = det(sum_i A_i(s) e^(-tau_i s)) in a rectangle, counts them by the argument
principle, and certifies each root with a disc proven to hold exactly its multiplicity.
Here a neutral scalar equation through the command line, and a retarded system with two
delays from its state-space form through the library.
"""
# %%
# A neutral equation on the command line
# --------------------------------------
# x'(t) + 0.5 x'(t - 1) = -x(t) - 2 x(t - 1), i.e.
# f(s) = (1 + s) + (2 + 0.5 s) e^(-s).  Each matrix entry lists its coefficients in
# ascending powers of s, one matrix per delay.
import json
import subprocess
import sys
import tempfile
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from stability.delay import DelayProblem, delay_roots

folder = Path(tempfile.mkdtemp())
problem = {"delays": [0, 1], "matrices": [[[[1, 1]]], [[[2, 0.5]]]], "region": [-3, 7, -40, 40]}
(folder / "neutral.json").write_text(json.dumps(problem))
command = [sys.executable, "-m", "stability.cli.delay", "neutral.json", "--json", "roots.json"]
done = subprocess.run(command, cwd=folder, capture_output=True, text=True)
print("exit status", done.returncode)
print(done.stdout[:1500])
out = json.loads((folder / "roots.json").read_text())
roots = np.array([complex(*z) for z in out["roots"]])
print("count", out["count"], "found", out["found"], "complete", out["complete"],
      "stable", out.get("is_stable"))

# %%
# Its roots approach the chain asymptote Re s = ln(0.5) of the difference operator
# 1 + 0.5 e^(-s) (a neutral system: the chain never leaves to the left).
fig, ax = plt.subplots(figsize=(6, 5))
ax.plot(roots.real, roots.imag, "o", label="certified roots")
ax.axvline(np.log(0.5), ls="--", color="gray", label="asymptote ln 0.5")
ax.axvline(0, color="k", lw=0.6)
ax.set_xlabel("Re s [1/s]")
ax.set_ylabel("Im s [rad/s]")
ax.legend()
fig.tight_layout()
plt.show()

# %%
# A retarded system with two delays, from its state space
# -------------------------------------------------------
# x'(t) = A0 x(t) + A1 x(t - 1) + A2 x(t - 2.3).
A0 = np.array([[-1.0, 0.5], [0.0, -2.0]])
A1 = np.array([[-0.6, 0.0], [0.3, -0.4]])
A2 = np.array([[0.0, -0.2], [0.1, 0.0]])
p = DelayProblem.from_state_space(A0, [A1, A2], [1.0, 2.3])
r = delay_roots(p, (-3.0, 5.0, -20.0, 20.0))
print(r.summary())
r.plot()
plt.show()
