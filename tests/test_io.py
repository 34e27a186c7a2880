import json

import h5py
import numpy as np

from homog import generate_surface
from homog.io import atomic_h5, read_surface, write_surface

from .conftest import grid_for, small_psd


def test_surface_round_trip(tmp_path):
    p = small_psd(3.0, m=1)
    shape, size = grid_for(p)
    s = generate_surface(p, shape, size, seed=4)
    with atomic_h5(tmp_path / "s.h5") as f:
        write_surface(f, s)
    with h5py.File(tmp_path / "s.h5") as f:
        ds = f["heights"]
        assert ds.attrs["units"] == "m"
        assert "git_commit" in f.attrs and "version" in f.attrs
        assert json.loads(ds.attrs["analytic_statistics"])["D"] == p.D
        r = read_surface(ds)
    assert np.array_equal(r.heights, s.heights) and r.size == s.size and r.psd == p and r.seed == 4


def test_atomic_write_leaves_nothing_on_failure(tmp_path):
    try:
        with atomic_h5(tmp_path / "x.h5") as f:
            f["a"] = 1
            raise RuntimeError("killed")
    except RuntimeError:
        pass
    assert list(tmp_path.iterdir()) == []


def test_atomic_write_gives_the_file_the_processes_default_permissions(tmp_path):
    # the temporary name is created owner-only (0o600); the store must end with the mode a plain open() gives,
    # so that results on a shared disk stay readable by the group
    import os
    import stat

    plain = tmp_path / "plain.txt"
    plain.write_text("x")
    with atomic_h5(tmp_path / "x.h5") as f:
        f["a"] = 1
    assert stat.S_IMODE(os.stat(tmp_path / "x.h5").st_mode) == stat.S_IMODE(os.stat(plain).st_mode)


def test_typed_errors_survive_pickling():
    # a worker of a process pool sends its exception to the parent by pickle; one that fails to unpickle there
    # surfaces as BrokenProcessPool instead of itself (a SealedTransition did, before NoConvergence.__reduce__)
    import pickle

    from homog.errors import NoConvergence
    from meanfield.adaptive import AccuracyNotReached
    from meanfield.linecontact import SealedTransition

    errs = [NoConvergence("m", residual=1.5, iterations=3),
            SealedTransition("s", residual=2.0, iterations=4, speed=1e-3, gap_min=2e-7, threshold=2.3e-7)]
    for e in errs:
        back = pickle.loads(pickle.dumps(e))
        assert type(back) is type(e) and str(back) == str(e) and back.__dict__.keys() == e.__dict__.keys()
        assert back.residual == e.residual and back.iterations == e.iterations
    assert pickle.loads(pickle.dumps(errs[1])).threshold == 2.3e-7
    assert issubclass(AccuracyNotReached, NoConvergence)  # it inherits the same reduction
