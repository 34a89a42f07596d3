"""The C allocator while a worker computes a chunk of a design sweep.

A chunk of :func:`~stability.population.design_sweep` makes some 10^5 short-lived numpy
arrays, many of them 0.1 to 10 MB (the roots of a block of sets at every speed).  glibc's
``malloc`` serves a block above its *mmap threshold* by a fresh ``mmap`` (zero pages, one
page fault per 4 KiB touched) and gives it back by ``munmap`` when it is freed.  The threshold
starts at 128 KiB and normally rises by itself to the largest block freed (up to 32 MiB), so
after a few calls the temporaries are recycled from the heap.  But setting any of the
environment variables ``MALLOC_TRIM_THRESHOLD_``, ``MALLOC_TOP_PAD_``, ``MALLOC_MMAP_MAX_``
freezes the threshold at 128 KiB, and a Dask nanny sets ``MALLOC_TRIM_THRESHOLD_=65536`` in
every worker it starts (``distributed.nanny.pre-spawn-environ``; it wants freed memory back
in the operating system).  Measured on the thesis tyre (100 sets, 10-130 km/h, dv 0.5 km/h,
kmax 15): 3.2-3.5 s and 530,000-740,000 page faults per chunk in a Dask worker, 1.9 s and
6,000-11,000 in a plain process; 3.2-3.4 s in a plain process started with that variable
(``benchmarks/bench_dask.py``).

:func:`chunk_allocator` lifts the threshold to its ceiling while chunks run, where the
environment froze it, and afterwards puts the settings back as the environment made them and
returns the freed memory to the system (``malloc_trim``), so the worker is left as its
nanny configured it.  Elsewhere (another C library, no such variable, or a
``MALLOC_MMAP_THRESHOLD_`` chosen by the user) it does nothing.  The numbers computed do not
change: only where the memory of the temporaries comes from.
"""
from __future__ import annotations

import ctypes
import functools
import os
import threading
from contextlib import contextmanager
from typing import Iterator

__all__ = ["chunk_allocator", "threshold_frozen", "CHUNK_MMAP_THRESHOLD", "CHUNK_TRIM_THRESHOLD"]

#: glibc's ``mallopt`` parameters (malloc.h).
_M_TRIM_THRESHOLD = -1
_M_MMAP_THRESHOLD = -3
#: glibc's default of both thresholds [bytes] (what a frozen threshold stays at).
GLIBC_DEFAULT_THRESHOLD = 128 * 1024
#: The mmap threshold while chunks run [bytes]: the ceiling glibc's own rising threshold
#: reaches on a 64-bit machine (DEFAULT_MMAP_THRESHOLD_MAX).
CHUNK_MMAP_THRESHOLD = 32 * 1024 * 1024
#: The trim threshold while chunks run [bytes]: twice the mmap threshold, glibc's own rule
#: when it raises the threshold.
CHUNK_TRIM_THRESHOLD = 2 * CHUNK_MMAP_THRESHOLD
#: The environment variables that freeze glibc's mmap threshold at its default.
FREEZING_VARIABLES = ("MALLOC_TRIM_THRESHOLD_", "MALLOC_TOP_PAD_", "MALLOC_MMAP_MAX_")

_lock = threading.Lock()
_running = 0                     # chunks running in this process (a worker may have several threads)


def threshold_frozen(environ: dict | None = None) -> bool:
    """Whether glibc's mmap threshold is frozen at 128 KiB in this process.

    Parameters
    ----------
    environ : dict, optional
        The environment the process started with (default ``os.environ``).

    Returns
    -------
    bool
        True on glibc when one of :data:`FREEZING_VARIABLES` is set and
        ``MALLOC_MMAP_THRESHOLD_`` is not (a threshold the user chose is left alone).
    """
    env = os.environ if environ is None else environ
    return (_glibc() is not None and "MALLOC_MMAP_THRESHOLD_" not in env
            and any(v in env for v in FREEZING_VARIABLES))


@functools.cache
def _glibc():
    """The C library's functions if it is glibc, else None (looked up once per process)."""
    try:
        if not os.confstr("CS_GNU_LIBC_VERSION"):
            return None
    except (AttributeError, ValueError, OSError):            # not Linux/glibc
        return None
    try:
        return ctypes.CDLL(None)
    except OSError:
        return None


def _environment_trim() -> int:
    """The trim threshold the environment set [bytes] (glibc's default if none)."""
    try:
        return int(os.environ["MALLOC_TRIM_THRESHOLD_"])
    except (KeyError, ValueError):
        return GLIBC_DEFAULT_THRESHOLD


@contextmanager
def chunk_allocator() -> Iterator[bool]:
    """Run a chunk with glibc's mmap threshold lifted, where the environment froze it.

    The first chunk of the process to enter sets the mmap threshold to
    :data:`CHUNK_MMAP_THRESHOLD` and the trim threshold to :data:`CHUNK_TRIM_THRESHOLD`; the
    last to leave sets them back (128 KiB, and the environment's trim threshold) and calls
    ``malloc_trim(0)``.  Safe with several threads per worker.

    Yields
    ------
    bool
        Whether the settings were changed for this chunk (False: nothing to do here).
    """
    global _running
    if not threshold_frozen():
        yield False
        return
    libc = _glibc()
    with _lock:
        if _running == 0:
            libc.mallopt(_M_MMAP_THRESHOLD, CHUNK_MMAP_THRESHOLD)
            libc.mallopt(_M_TRIM_THRESHOLD, CHUNK_TRIM_THRESHOLD)
        _running += 1
    try:
        yield True
    finally:
        with _lock:
            _running -= 1
            if _running == 0:
                libc.mallopt(_M_MMAP_THRESHOLD, GLIBC_DEFAULT_THRESHOLD)
                libc.mallopt(_M_TRIM_THRESHOLD, _environment_trim())
                libc.malloc_trim(0)
