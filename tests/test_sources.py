"""homog.sources.FactorSource: the contract a macroscale solver relies on, checked for every source we ship."""
import math

import numpy as np
import pytest

from homog import SelfAffinePSD, factor_table
from homog.factors import SCALARS, FactorTable
from homog.sources import NAMES, FactorSource
from meanfield import persson_table

PSD = SelfAffinePSD(q0=2 * math.pi * 2, qr=2 * math.pi * 4, q1=2 * math.pi * 16, hurst=0.8, hrms=1e-2)


@pytest.fixture(scope="module", params=["numerical", "persson"])
def source(request):
    if request.param == "numerical":
        return factor_table(PSD, E_r=1.0, pressures=np.array([0.01, 0.03, 0.1]) * PSD.rms_slope, shape=(64, 64),
                            size=(1.0, 1.0), seed=2)
    return persson_table(PSD, E_r=1.0, separations=np.geomspace(0.05, 5.0, 40) * PSD.hrms)


def test_the_names_are_the_tables_columns():
    assert set(NAMES) == set(SCALARS)


def test_shipped_sources_satisfy_the_protocol(source):
    assert isinstance(source, FactorTable) and isinstance(source, FactorSource)
    assert source.hrms > 0 and source.case in ("A", "B")
    assert np.all(source.mean_gap > 0) and np.unique(source.mean_gap).size == source.mean_gap.size
    perc = np.asarray(source.columns["perc_x"], dtype=float)
    assert perc.shape == source.mean_gap.shape and np.all((perc >= 0) & (perc <= 1))


def test_an_object_without_the_members_is_not_a_source():
    class Half:
        hrms, case = 1e-6, "A"

        def interpolate(self, mean_gap, *, names=None, derivative=False):
            return {}
    assert not isinstance(Half(), FactorSource)  # no mean_gap, no columns


def test_interpolate_keeps_its_contract_below_inside_and_above_the_rows(source):
    rows = np.sort(source.mean_gap)
    lo, hi = rows[0], rows[-1]
    u = np.concatenate([np.geomspace(lo / 100, lo, 5, endpoint=False), np.linspace(lo, hi, 17),
                        np.geomspace(hi, 100 * hi, 6)[1:]])
    names = ("p_cont", "phi_p_xx", "phi_s", "area_fraction", "phi_f", "phi_fs", "phi_fp")
    out = source.interpolate(u, names=names, derivative=True)
    assert set(out) == set(names) | {f"d_{n}" for n in names}
    for k, v in out.items():
        assert v.shape == u.shape and np.all(np.isfinite(v)), k  # never NaN: an iterate may leave the rows
    assert set(source.interpolate(u)) == set(NAMES)  # default: every column, no derivatives
    # d_<name> is the derivative of the same piecewise function (Newton's Jacobian relies on it): against a
    # central difference inside the rows, away from the rows themselves (the pieces are C1, so at a row the
    # difference quotient is still right to O(step)); step 1e-6 relative -> agreement to ~1e-5 of the scale
    mid = 0.5 * (rows[1:] + rows[:-1])
    e = 1e-6
    fp, fm = (source.interpolate(mid * (1 + s * e), names=names) for s in (1, -1))
    d = source.interpolate(mid, names=names, derivative=True)
    for n in names:
        fd = (fp[n] - fm[n]) / (2 * e * mid)
        scale = np.max(np.abs(d[f"d_{n}"])) + 1e-300
        assert np.max(np.abs(fd - d[f"d_{n}"])) <= 1e-4 * scale, n


def test_bad_requests_name_the_parameter(source):
    with pytest.raises(ValueError, match="names"):
        source.interpolate(source.mean_gap[:1], names=("phi_q",))
    with pytest.raises(ValueError, match="mean_gap"):
        source.interpolate([0.0])
