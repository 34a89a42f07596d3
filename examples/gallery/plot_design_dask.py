"""
A parameter chart, and a design sweep on a Dask cluster
=======================================================

Two design tools.  :func:`stability.chart.stability_chart` traces the exact boundaries of
every unstable region in the (parameter, speed) plane.  :func:`stability.population.design_sweep`
evaluates many sampled parameter sets (a tolerance study, a population of tyres) in chunks on
any ``concurrent.futures.Executor`` or a ``dask.distributed`` client; here a local cluster of
two workers, the same code that runs on a real cluster with ``Client("tcp://scheduler:8786")``
(:doc:`/guide/cluster`).
"""
# %%
# Unstable regions against the sidewall damping
# ---------------------------------------------
import matplotlib.pyplot as plt
import numpy as np
from dask.distributed import Client, LocalCluster

from stability import load_preset
from stability import design_sweep, stability_chart

tyre = load_preset("thesis-tyre")
chart = stability_chart(tyre, "kb", (50.0, 400.0), 60.0, 130.0, kmax=8, slices=7, dv=2.0,
                        progress=False)
chart.plot()
plt.show()

# %%
# A sweep of 48 tyres on a local Dask cluster
# -------------------------------------------
# Sidewall damping and stiffness scattered about the thesis values (a manufacturing
# tolerance study); each parameter set gets its exact bands and peak growth.
rng = np.random.default_rng(0)
samples = {"kb": rng.normal(147.0, 30.0, 48), "cb": rng.normal(0.941e6, 0.05e6, 48)}
# The workers are threads of this process here (processes=False), so that the page also runs
# as a plain script: worker processes would import the script again.  For speed, run one
# worker process per core with one thread each (processes=True below an
# ``if __name__ == "__main__":`` guard, or ``dask worker --nthreads 1`` on a real cluster): a
# chunk is many small numpy calls that hold the GIL, so threads of one process share one core.
with LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                  dashboard_address="127.0.0.1:0") as cluster, Client(cluster) as client:
    result = design_sweep(tyre, samples, 90.0, 125.0, dv=1.0, kmax=8, chunk_size=12,
                          executor=client, progress=False)
print(f"{result.unstable.sum()} of {len(result.unstable)} tyres have an unstable band "
      f"between 90 and 125 km/h; failed: {int(result.failed.sum())}")
five = result.bands[result.bands["k"] == 5]
print(f"5-spot band: starts between {five['v_from'].min():.2f} and {five['v_from'].max():.2f} "
      f"km/h over the sample")

# %%
# The peak growth of the 5-spot band over the sample
# --------------------------------------------------
fig, ax = plt.subplots(figsize=(6.5, 4.5))
sc = ax.scatter(result.values[:, 0], result.values[:, 1] / 1e6, c=result.peak_growth[:, 4] * 1e6,
                cmap="plasma")
fig.colorbar(sc, ax=ax, label="peak growth per revolution, k = 5 [$10^{-6}$]")
ax.set_xlabel("sidewall damping kb [Ns/m]")
ax.set_ylabel("sidewall stiffness cb [$10^6$ N/m]")
fig.tight_layout()
plt.show()
