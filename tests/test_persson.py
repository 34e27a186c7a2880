import math

import numpy as np
import pytest

from homog import SelfAffinePSD
from meanfield.persson import PerssonContact

E_R = 6.67e6  # the paper's reduced modulus (Sec. 2.4)


@pytest.fixture(scope="module")
def ref():
    psd = SelfAffinePSD(q0=2e3, qr=2e5, q1=7.8e9, hurst=0.8, hrms=1e-6)
    return psd, PerssonContact(psd=psd, E_r=E_R)


def test_full_area_at_unit_magnification_and_small_load_law(ref):
    psd, pc = ref
    assert pc.area_fraction(1e4, q=psd.q0) == 1.0  # G(q0) = 0: erf(inf)
    p = np.array([1e-3, 1e-1]) * E_R * psd.rms_slope * 1e-4
    kappa = pc.area_fraction(p) * E_R * psd.rms_slope / p
    # erf(x) = 2x/sqrt(pi) (1 - x^2/3 ...): kappa = sqrt(8/pi) up to O(x^2) ~ 1e-10 here
    np.testing.assert_allclose(kappa, math.sqrt(8 / math.pi), rtol=1e-8)
    assert np.all(np.diff(pc.area_fraction(np.geomspace(1e3, 1e8, 20))) > 0)


def test_exponential_tail_matches_theory_md(ref):
    # docs/theory.md §Separation (lit): p = beta E_r exp(-alpha u/h_rms) at large u, alpha = 1.74, beta ~ 0.095 (gamma_P = 0.45)
    psd, pc = ref
    p = np.geomspace(1e-2, 1e5, 200)
    uh = pc.mean_separation(p) / psd.hrms
    sel = (uh > 5) & (uh < 8)
    slope, icpt = np.polyfit(uh[sel], np.log(p[sel] / E_R), 1)
    assert -slope == pytest.approx(1.74, abs=0.005)  # quoted to 3 digits
    assert math.exp(icpt) == pytest.approx(0.095, abs=0.0015)  # quoted "~0.095"


def test_separation_is_monotone_and_inverse_round_trips(ref):
    psd, pc = ref
    p = np.geomspace(1e-3, 1e7, 100)
    u = pc.mean_separation(p)
    assert np.all(np.diff(u) < 0) and np.all(u > 0)
    uu = np.array([0.3e-6, 1e-6, 3e-6, 8e-6])
    # log-pressure table of 600 points, monotone cubic: measured round-trip error <= 3e-6
    np.testing.assert_allclose(pc.mean_separation(pc.pressure(uu)), uu, rtol=1e-5)
    assert pc.pressure(np.array([1e-9]))[0] > pc.pressure(np.array([1e-8]))[0]  # p grows as u -> 0


def test_quadrature_converges(ref):
    psd, pc = ref
    p = np.geomspace(1e-3, 1e7, 50)
    fine = PerssonContact(psd=psd, E_r=E_R, panels_per_decade=60).mean_separation(p)
    # measured 4e-6 at the default 6 panels per decade (sqrt-mapped first panel)
    np.testing.assert_allclose(pc.mean_separation(p), fine, rtol=2e-5)


def test_angular_construction_gives_gamma_independent_contact(ref):
    psd, pc = ref
    p = np.geomspace(1e2, 1e6, 10)
    for g in (0.1, 8.0):
        other = PerssonContact(psd=psd.with_(tripp=g), E_r=E_R)
        np.testing.assert_array_equal(other.mean_separation(p), pc.mean_separation(p))


def test_bad_input(ref):
    psd, pc = ref
    with pytest.raises(ValueError, match="E_r"):
        PerssonContact(psd=psd, E_r=0.0)
    with pytest.raises(ValueError, match="gamma_p"):
        PerssonContact(psd=psd, E_r=E_R, gamma_p=1.5)
    with pytest.raises(ValueError, match="pressure"):
        pc.mean_separation([-1.0])
    with pytest.raises(ValueError, match="mean_gap"):
        pc.pressure([0.0])
