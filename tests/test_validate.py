"""homog.validate: the public input checks every package uses (messages name parameter, value, allowed range)."""
import re
from pathlib import Path

import numpy as np
import pytest

from homog import validate as V

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("call, message", [
    (lambda: V.real("hurst", 1.5, lo=0.0, hi=1.0, lo_open=True), "hurst = 1.5 is outside the allowed range (0, 1]"),
    (lambda: V.positive("E_r", 0.0), "E_r = 0.0 is outside the allowed range (0, inf)"),
    (lambda: V.positive("E_r", float("nan")), "E_r = nan must be finite"),
    (lambda: V.real("eta", True), "eta = True must be a real number"),
    (lambda: V.integer("nodes", 5, lo=11), "nodes = 5 is outside the allowed range [11, inf]"),
    (lambda: V.integer("nodes", 5.0), "nodes = 5.0 must be an integer"),
    (lambda: V.pair("size", 1.0), "size = 1.0 must be a pair (x, y)"),
    (lambda: V.pair("size", (1.0, -1.0)), "size[1] = -1.0 is outside the allowed range (0, inf)"),
    (lambda: V.finite_array("heights", [[1.0, np.inf]]), "heights contains 1 non-finite value(s)"),
    (lambda: V.finite_array("heights", [1.0], ndim=2), "heights must be a 2-dimensional array"),
    (lambda: V.choice("case", "C", ("A", "B")), "case = 'C' is not one of ['A', 'B']"),
    (lambda: V.sequence("speeds", 1e-3), "speeds = 0.001 must be a non-empty 1-D sequence"),
])
def test_messages_name_parameter_value_and_range(call, message):
    with pytest.raises(ValueError, match=re.escape(message)):
        call()


def test_accepted_values_come_back_converted():
    assert V.real("x", np.float32(0.5), lo=0.0, hi=1.0) == 0.5 and type(V.real("x", 1)) is float
    assert V.integer("n", np.int64(3), lo=0) == 3 and type(V.integer("n", np.int64(3))) is int
    a = np.ones(3)
    b = V.finite_array("a", a)
    assert b.dtype == np.float64 and not np.shares_memory(a, b)  # a copy: the caller's array is never changed
    assert V.real("x", 1.0, lo=1.0) == 1.0  # closed bounds include the bound


def test_no_module_imports_the_private_alias():
    # homog._validate is kept one release for code outside this repository; nothing inside may use it
    hits = [str(p.relative_to(ROOT)) for sub in ("homog", "meanfield", "studies", "benchmarks")
            for p in (ROOT / sub).rglob("*.py") if "_validate" in p.read_text(encoding="utf-8")
            and p.name != "_validate.py"]
    assert not hits, hits
    from homog import _validate

    assert _validate.positive is V.positive
