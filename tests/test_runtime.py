"""homog.runtime: process-wide settings are the program's choice; a solve alone changes no process state."""
import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest

from homog import SelfAffinePSD, cell_factors, generate_surface, heap, runtime, solve_contact

glibc = heap._mallopt() is not None

_SCRIPT = r"""
import json, math, os, sys
sys.path.insert(0, sys.argv[1])
from homog import SelfAffinePSD, generate_surface, solve_contact, cell_factors, heap
psd = SelfAffinePSD(q0=2 * math.pi * 2, qr=2 * math.pi * 4, q1=2 * math.pi * 8, hurst=0.8, hrms=1e-2)
s = generate_surface(psd, (32, 32), (1.0, 1.0), seed=1)
r = solve_contact(s, E_r=1.0, pressure=0.05 * psd.rms_slope)
cell_factors(r, hrms=s.hrms())
out = dict(after_plain_solve=heap._state)
os.environ["HOMOG_RETAIN_FREED_MEMORY"] = "1"  # what configure() or a runner's environment sets
cell_factors(r, hrms=s.hrms())
out["after_opted_in_solve"] = heap._state
print(json.dumps(out))
"""


def _gap():
    psd = SelfAffinePSD(q0=2 * math.pi * 2, qr=2 * math.pi * 4, q1=2 * math.pi * 8, hurst=0.8, hrms=1e-2)
    s = generate_surface(psd, (32, 32), (1.0, 1.0), seed=1)
    return solve_contact(s, E_r=1.0, pressure=0.05 * psd.rms_slope), s.hrms()


@pytest.fixture
def clean_env():
    # configure() writes os.environ itself, which monkeypatch would not undo for a variable it found absent
    names = ("HOMOG_RETAIN_FREED_MEMORY", "HOMOG_BLAS_THREADS")
    saved = {k: os.environ.pop(k) for k in names if k in os.environ}
    yield
    for k in names:
        os.environ.pop(k, None)
    os.environ.update(saved)


@pytest.mark.skipif(not glibc, reason="glibc's mallopt thresholds only")
def test_a_cell_solve_sets_the_heap_only_where_the_program_opted_in():
    # a fresh interpreter: the pytest process may already have opted in (the CLI tests call studies.cli.main)
    env = {k: v for k, v in os.environ.items() if not k.startswith("HOMOG_")}
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    run = subprocess.run([sys.executable, "-c", _SCRIPT, root], capture_output=True, text=True, check=True, env=env)
    out = json.loads(run.stdout.strip().splitlines()[-1])
    assert out == {"after_plain_solve": None, "after_opted_in_solve": True}


def test_blas_limit_pins_one_thread_inside_a_solve_and_restores_it(clean_env):
    # DEVELOPERS.md: default to one thread and pin BLAS threads inside solvers; as a context manager the limit
    # does not outlive the solve, so it is not a process-wide side effect (issue 24)
    from threadpoolctl import threadpool_info

    assert runtime.settings() == {"retain_freed_memory": None, "blas_threads": 1}
    before = [p["num_threads"] for p in threadpool_info()]
    with runtime.blas_limit():
        assert all(p["num_threads"] == 1 for p in threadpool_info())
    assert [p["num_threads"] for p in threadpool_info()] == before  # restored after the block
    assert runtime.configure(blas_threads=2)["blas_threads"] == 2
    assert os.environ["HOMOG_BLAS_THREADS"] == "2"  # spawned workers inherit it
    assert runtime.configure(blas_threads=0)["blas_threads"] is None  # lifted: a no-op
    with runtime.blas_limit():
        assert [p["num_threads"] for p in threadpool_info()] == before


def test_results_do_not_depend_on_the_settings(clean_env):
    r, hrms = _gap()
    plain = cell_factors(r, hrms=hrms)
    runtime.configure(retain_freed_memory=True, blas_threads=1)
    opted = cell_factors(r, hrms=hrms)
    for name in ("phi_p", "phi_s", "phi_f", "phi_fs", "phi_fp"):
        assert np.array_equal(getattr(plain, name), getattr(opted, name)), name  # bit for bit


def test_bad_settings_name_the_parameter(clean_env):
    with pytest.raises(ValueError, match="blas_threads = -1"):
        runtime.configure(blas_threads=-1)
    with pytest.raises(ValueError, match="retain_freed_memory = 'yes'"):
        runtime.configure(retain_freed_memory="yes")
    os.environ["HOMOG_BLAS_THREADS"] = "two"
    with pytest.raises(ValueError, match="HOMOG_BLAS_THREADS = 'two'"):
        runtime.blas_limit()
