"""design_sweep on a Dask cluster of worker processes (issue 31): a worker killed mid-sweep.

The cluster is local (127.0.0.1), two worker processes of one thread each, as the guide
advises.  A worker is killed while it computes a chunk (from inside the worker, in its event
loop, so the chunk is certainly running: the loop is the only thread that could report it
finished); the sweep must give exactly the serial result:

* with Dask's own retries, the lost chunk runs again on another worker and the sweep goes on
  (and the scheduler's log shows that chunk started twice);
* with no retries allowed (``allowed_failures = 0``), the sweep raises ``KilledWorker`` only
  after every other chunk is in the store, and the same sweep started again computes only
  the lost chunk;
* a process pool whose worker is killed (``BrokenProcessPool``) keeps the chunks finished
  before, and the sweep resumes from the store.

The budget counts the cluster's threads, and a worker of another polywear version is refused.

No timing is asserted; the kill polls the workers until one is computing.

And the cause of the slow Dask chunks (:mod:`stability.allocator`): a process started with a
nanny's ``MALLOC_TRIM_THRESHOLD_`` pays a page fault per 4 KiB of every 2 MB array it makes,
except under ``chunk_allocator``, and pays them again once it is left (settings restored).
"""
import json
import os
import signal
import subprocess
import sys
import textwrap

import numpy as np
import pytest

from stability import load_preset
from stability import design_sweep
from tables import assert_same_table

distributed = pytest.importorskip("distributed")

TYRE = load_preset("thesis-tyre")
SAMPLES = {"kb": np.linspace(100, 300, 20), "cb": np.linspace(0.85e6, 1.05e6, 20)}
GRID = dict(vmin=40.0, vmax=130.0, dv=2.0, kmax=8, chunk_size=2)
CHUNKS = 10
#: Attempts to find a worker in the middle of a chunk (each a round trip to the workers).
KILL_ATTEMPTS = 200


def _kill_if_computing(dask_worker):
    """In a worker's event loop: the keys it is computing, and SIGKILL itself if there are any."""
    keys = [ts.key for ts in dask_worker.state.executing]
    if keys:
        os.kill(os.getpid(), signal.SIGKILL)
    return keys


class KillOne:
    """An ``on_chunk`` hook: after the first stored chunk, kill one worker that is computing."""

    def __init__(self, client):
        self.client = client
        self.killed = None                   # (worker address, keys it was computing)
        self.chunks = []

    def __call__(self, ci):
        self.chunks.append(ci)
        for _ in range(KILL_ATTEMPTS if self.killed is None else 0):
            for addr in sorted(self.client.nthreads()):
                try:
                    keys = self.client.run(_kill_if_computing, workers=[addr])[addr]
                except (OSError, distributed.comm.CommClosedError):   # it died answering
                    self.killed = (addr, None)
                    return
                if keys:                                   # pragma: no cover (it dies first)
                    self.killed = (addr, keys)
                    return


def _starts_of(client):
    """How often the scheduler sent each key to a worker ('processing')."""
    def count(dask_scheduler):
        n = {}
        for key, _start, finish, *_ in dask_scheduler.transition_log:
            if finish == "processing":
                n[key] = n.get(key, 0) + 1
        return n
    return client.run_on_scheduler(count)


@pytest.fixture(scope="module")
def serial():
    return design_sweep(TYRE, SAMPLES, executor="serial", progress=False, **GRID)


@pytest.fixture(scope="module")
def client():
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  dashboard_address="127.0.0.1:0") as cluster, \
            distributed.Client(cluster) as c:
        yield c


def _same(a, b):
    for f in ("max_re", "peak_growth", "bands", "failed"):
        assert_same_table(getattr(a, f), getattr(b, f))


def test_budget_counts_the_clusters_threads(client):
    from stability.errors import WorkBudgetError
    client.wait_for_workers(2, timeout=60)               # a worker killed before is back (its nanny)
    many = {"kb": np.full(2000, 147.0)}                 # about 190 s of CPU: refused on 2 threads
    with pytest.raises(WorkBudgetError, match="on 2 process"):
        design_sweep(TYRE, many, 10, 130, dv=0.5, kmax=15, executor=client)
    with pytest.raises(WorkBudgetError, match="on 2 process"):
        design_sweep(TYRE, many, 10, 130, dv=0.5, kmax=15, executor=client.get_executor())


def test_worker_of_another_version_is_refused(client, monkeypatch):
    import stability.population as population
    monkeypatch.setattr(population, "__version__", "0.0.0+other")   # this process only
    with pytest.raises(ValueError, match="runs polywear") as err:
        design_sweep(TYRE, {"kb": [120.0, 200.0]}, 90, 120, dv=5.0, kmax=5, chunk_size=1,
                     executor=client, progress=False)
    assert err.value.name == "executor"


def test_worker_killed_mid_sweep_costs_one_chunk(serial, client, capsys):
    hook = KillOne(client)
    got = design_sweep(TYRE, SAMPLES, executor=client, on_chunk=hook, progress=True, **GRID)
    assert hook.killed is not None                       # a worker died in the middle of a chunk
    _same(got, serial)
    assert sorted(hook.chunks) == list(range(CHUNKS)) and got.computed_chunks == CHUNKS
    starts = _starts_of(client)
    assert max(starts.values()) >= 2                     # the lost chunk was started again
    bar = capsys.readouterr().err                        # the progress bar, as in a local sweep
    assert "design sweep [" in bar and "100.0%" in bar


def test_chunk_without_retries_resumes_from_the_store(serial, client, tmp_path):
    before = client.run_on_scheduler(lambda dask_scheduler: dask_scheduler.allowed_failures)
    client.run_on_scheduler(lambda dask_scheduler: setattr(dask_scheduler, "allowed_failures", 0))
    store = tmp_path / "sweep"
    hook = KillOne(client)
    try:
        with pytest.raises(distributed.KilledWorker) as err:
            design_sweep(TYRE, SAMPLES, executor=client.get_executor(), store=store, on_chunk=hook,
                         progress=False, **GRID)
    finally:
        client.run_on_scheduler(lambda dask_scheduler: setattr(dask_scheduler, "allowed_failures", before))
    assert hook.killed is not None
    lost = CHUNKS - len(hook.chunks)
    assert lost >= 1 and "lost with their worker process" in " ".join(err.value.__notes__)
    assert len(list(store.glob("chunk_*.npz"))) == len(hook.chunks)   # every other chunk is kept
    resumed = design_sweep(TYRE, SAMPLES, executor="serial", store=store, progress=False, **GRID)
    assert resumed.computed_chunks == lost and resumed.loaded_chunks == len(hook.chunks)
    _same(resumed, serial)


ALLOCATIONS = textwrap.dedent("""
    import json, resource
    import numpy as np
    from stability.allocator import chunk_allocator, threshold_frozen
    def faults():
        f0 = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
        for _ in range(200):
            a = np.ones(2 ** 18)           # 2 MiB, above the frozen 128 KiB threshold
            del a
        return resource.getrusage(resource.RUSAGE_SELF).ru_minflt - f0
    out = {"frozen": threshold_frozen(), "before": faults()}
    with chunk_allocator() as lifted:
        out["lifted"] = lifted
        out["inside"] = faults()
        with chunk_allocator():            # a second chunk (thread) leaving first changes nothing
            pass
        out["inner_left"] = faults()
    out["after"] = faults()
    print(json.dumps(out))
""")


def _allocations(**env):
    base = {k: v for k, v in os.environ.items() if not k.startswith("MALLOC_")}
    r = subprocess.run([sys.executable, "-c", ALLOCATIONS], env={**base, **env}, capture_output=True,
                       text=True, check=True)
    return json.loads(r.stdout)


@pytest.mark.skipif(not hasattr(os, "confstr") or "glibc" not in (os.confstr("CS_GNU_LIBC_VERSION") or ""),
                    reason="glibc's allocator")
def test_chunk_allocator_lifts_the_frozen_threshold_and_restores_it():
    from stability.allocator import threshold_frozen
    pages = 200 * 2 ** 21 // 4096                          # one fault per page of every array
    nanny = _allocations(MALLOC_TRIM_THRESHOLD_="65536")    # as a Dask nanny starts a worker
    assert nanny["frozen"] and nanny["lifted"]
    assert nanny["before"] > pages / 2 and nanny["after"] > pages / 2
    assert nanny["inside"] < pages / 20 and nanny["inner_left"] < pages / 20
    assert not threshold_frozen({})                         # glibc's own rising threshold
    assert threshold_frozen({"MALLOC_TOP_PAD_": "0"})
    assert not threshold_frozen({"MALLOC_TRIM_THRESHOLD_": "65536", "MALLOC_MMAP_THRESHOLD_": "131072"})


def test_broken_process_pool_keeps_the_finished_chunks(serial, tmp_path):
    from concurrent.futures import ProcessPoolExecutor
    from concurrent.futures.process import BrokenProcessPool
    store = tmp_path / "sweep"
    done = []
    with ProcessPoolExecutor(max_workers=2) as pool:
        victim = pool.submit(os.getpid).result()         # one of the pool's processes

        def kill(ci):
            done.append(ci)
            if len(done) == 1:
                os.kill(victim, signal.SIGKILL)
        with pytest.raises(BrokenProcessPool) as err:
            design_sweep(TYRE, SAMPLES, executor=pool, store=store, on_chunk=kill, progress=False, **GRID)
    assert "lost with their worker process" in " ".join(err.value.__notes__)
    assert len(list(store.glob("chunk_*.npz"))) == len(done) >= 1
    resumed = design_sweep(TYRE, SAMPLES, executor="serial", store=store, progress=False, **GRID)
    assert resumed.computed_chunks == CHUNKS - len(done) and resumed.loaded_chunks == len(done)
    _same(resumed, serial)
