"""Machine, library and thread facts recorded with every benchmark result."""
from __future__ import annotations

import json
import os
import platform
import time
from pathlib import Path


def environment() -> dict:
    import numpy
    import scipy

    env = dict(time=time.strftime("%Y-%m-%dT%H:%M:%S"), python=platform.python_version(),
               machine=platform.machine(), processor=platform.processor(), cpus=os.cpu_count(),
               numpy=numpy.__version__, scipy=scipy.__version__,
               OMP_NUM_THREADS=os.environ.get("OMP_NUM_THREADS"),
               OPENBLAS_NUM_THREADS=os.environ.get("OPENBLAS_NUM_THREADS"))
    # import names (ReynoldsFlow's is lower case: under its project name it was recorded as absent)
    for mod in ("pyfftw", "numba", "tamaas", "ContactMechanics", "SurfaceTopography", "reynoldsflow", "pyamg", "cvxopt",
                "cholespy"):
        try:
            m = __import__(mod)
            env[mod] = getattr(m, "__version__", "installed")
        except Exception:
            env[mod] = None
    from homog import heap

    env["homog_heap_retained"] = heap._state  # freed memory kept between cells (homog.heap); None: no cell ran
    try:
        from threadpoolctl import threadpool_info

        env["blas"] = [dict(api=i.get("internal_api"), threads=i.get("num_threads")) for i in threadpool_info()]
    except Exception:
        pass
    return env


def best_of(fn, repeat: int = 3):
    """Minimum wall time of ``repeat`` calls (the machine is shared: the minimum is the least noisy)."""
    best = float("inf")
    out = None
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t)
    return best, out


def warm_best(fn, repeat: int):
    """The same treatment for every code a benchmark compares: one untimed warm-up call (JIT compilation, FFT
    planning, first touch of fresh memory), then the least time of ``repeat`` calls.  ``fn()`` returns
    ``(seconds, result)`` with the seconds it timed itself (so set-up that is not part of the solve, such as
    building a peer's model, stays outside); returns ``(best seconds, result of the last call)``."""
    if not (isinstance(repeat, int) and repeat >= 1):
        raise ValueError(f"repeat = {repeat!r} must be an integer >= 1")
    fn()
    best, out = float("inf"), None
    for _ in range(repeat):
        t, out = fn()
        best = min(best, t)
    return best, out


def save(name: str, results, out_dir="benchmarks/results") -> Path:
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    path = out / f"{name}.json"
    path.write_text(json.dumps(dict(environment=environment(), results=results), indent=2, default=float))
    return path
