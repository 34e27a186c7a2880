"""Process-wide settings that solves may use, chosen by the program that runs them, never by a solve.

Two settings change state the whole process shares, so a library call must not make them on its own:

``retain_freed_memory``
    glibc's heap thresholds (:mod:`homog.heap`): freed blocks up to 2 GiB stay in the heap, so the next Reynolds
    cell of the same size reuses its pages instead of faulting them in again (1024^2: 1.67-1.88 s against
    1.97-2.31 s a cell, measured, ``homog/heap.py``).  The price is that the process keeps its peak heap.
``blas_threads``
    a limit on the BLAS/OpenMP thread pools (threadpoolctl) for the duration of each Reynolds cell's
    factorisation and solve.  The cells' dense kernels are small supernodes, where extra BLAS threads cost more
    than they give, and a pool of worker processes each running a many-threaded BLAS oversubscribes the cores.

Default: the heap is not touched; the thread pools are limited to one thread inside each solve and restored when
it returns (a context manager, so no state outlives the solve: on these 2-core machines two OpenBLAS threads made
the sparse set-up 20x slower).  The program that runs the solves opts in to the heap setting or changes the
thread limit (``blas_threads=0`` lifts it), either in the process::

    from homog import runtime
    runtime.configure(retain_freed_memory=True, blas_threads=1)

or through the environment, ``HOMOG_RETAIN_FREED_MEMORY=1`` and ``HOMOG_BLAS_THREADS=1``.  :func:`configure`
sets both variables too, so the worker processes a runner spawns (``studies.runner``'s process pool starts them
with ``spawn``) inherit the choice.  ``python -m studies``, ``homog run`` and ``python -m benchmarks`` opt in to
both; results do not depend on either setting (the factors are the same to the last bit: the tests run with and
without them).
"""
from __future__ import annotations

import contextlib
import os

from . import heap
from . import validate as V

__all__ = ["configure", "settings", "prepare_heap", "blas_limit"]

_RETAIN = "HOMOG_RETAIN_FREED_MEMORY"
_THREADS = "HOMOG_BLAS_THREADS"


def configure(*, retain_freed_memory=None, blas_threads=None) -> dict:
    """Opt this process (and the processes it starts afterwards) in to the settings; ``None`` leaves one as it is.

    ``retain_freed_memory``: True or False (applied at once, :func:`homog.heap.retain_freed_memory`);
    ``blas_threads``: an int >= 1, the thread limit inside each solve (default 1), or 0 to lift the limit.
    Returns :func:`settings`."""
    if retain_freed_memory is not None:
        if not isinstance(retain_freed_memory, bool):
            raise ValueError(f"retain_freed_memory = {retain_freed_memory!r}; allowed: True, False or None")
        os.environ[_RETAIN] = "1" if retain_freed_memory else "0"
        heap.retain_freed_memory(retain_freed_memory)
    if blas_threads is not None:
        n = V.integer("blas_threads", blas_threads, lo=0)
        os.environ[_THREADS] = str(n)  # "0": no limit (an explicit choice; unset means the default, 1)
    return settings()


def settings() -> dict:
    """What the process runs with: ``retain_freed_memory`` (True / False / None = not chosen) and
    ``blas_threads`` (1 unless chosen otherwise; None = no limit)."""
    r = os.environ.get(_RETAIN)
    t = os.environ.get(_THREADS)
    return dict(retain_freed_memory=None if r is None else r.strip() not in ("0", ""),
                blas_threads=_threads(t))


def _threads(text):
    if text is None or text.strip() == "":
        return 1  # the default: one thread inside a solve
    if text.strip() == "0":
        return None
    try:
        n = int(text)
    except ValueError:
        raise ValueError(f"{_THREADS} = {text!r} must be an integer >= 0") from None
    if n < 0:
        raise ValueError(f"{_THREADS} = {text!r} must be an integer >= 0")
    return n


def prepare_heap() -> None:
    """Called by a Reynolds cell before its first factorisation: applies the heap setting where the program
    opted in (once per process; a process that chose otherwise through :mod:`homog.heap` keeps its choice)."""
    if settings()["retain_freed_memory"]:
        heap.retain_freed_memory()


def blas_limit():
    """A context manager for a solve: the thread limit (default 1, restored on exit), or nothing if lifted."""
    n = settings()["blas_threads"]
    if n is None:
        return contextlib.nullcontext()
    return _controller().limit(limits=n)


_CONTROLLER = []


def _controller():
    """One threadpoolctl controller per process, made at the first solve: ``threadpool_limits`` inspects every
    loaded library each time (3 ms, 5 % of an adaptive Stribeck curve's 90 line-contact solves, measured).  The
    BLAS and OpenMP pools it limits are loaded with numpy and scipy, before any solve."""
    if not _CONTROLLER:
        from threadpoolctl import ThreadpoolController

        _CONTROLLER.append(ThreadpoolController())
    return _CONTROLLER[0]
