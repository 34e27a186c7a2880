"""Numerical homogenisation against Persson's theory on the same truncated spectrum (studies.compare_factors).

192 points per roll-off wavelength, the cells of homog.cell (192^2 at gamma = 1, 768 x 192 and 192 x 768 along
the ridges of gamma = 8, 1/8), 2 realizations (~60 s).  The assertions are the published statements about
where Persson's theory is right and where it is known to be off; the full table (256^2 x 4) is written by
``python -m studies.compare_factors`` and quoted in the README.
"""
import numpy as np
import pytest

from studies import compare_factors as C

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def res():
    return {g: C.compare(g, n=192, realizations=2) for g in C.TRIPP}


def test_contact_area_is_underestimated_by_persson_theory(res):
    # kappa_Persson = sqrt(8/pi) = 1.60 lies below every numerical kappa (BEM/GFMD 1.7-2.3, docs/theory.md §Area law [lit];
    # a lattice only raises it), and the theory becomes exact at full contact: A_ana < A_num at every load,
    # closer at the highest load than at the lowest
    for g, r in res.items():
        assert np.all(r["area_ratio"] < 1.0), g
        assert r["area_ratio"][-1] > r["area_ratio"][0] + 0.1, g


def test_mean_separation_against_numerics(res):
    # Persson's u(p) agrees with exact numerics to "good agreement" (Almqvist et al. 2011); measured here:
    # within 17 % wherever A/A0 < 0.35; allowed 20 %.  Near complete contact (A/A0 > 0.5) it falls short (-19 %).
    for g, r in res.items():
        sel = r["num"].area_fraction < 0.35
        assert np.all(np.abs(r["u_ratio"][sel] - 1) < 0.20), g
    # both see (nearly) no anisotropy in u(p): Persson exactly none (angular-averaged spectrum), numerics
    # within 6 % measured (Sec. 2.4: "nearly independent of the surface anisotropy"); allowed 10 %.  In units
    # of each sample's own h_rms: a cell of four roll-off wavelengths varies h_rms by ~10 % between samples
    u = np.array([res[g]["num"].u_over_h for g in C.TRIPP])
    assert np.all(u.max(0) / u.min(0) < 1.10)


def test_percolation_thresholds(res):
    # Bruggeman percolates at A/A0 = 1/2, the numerical (isotropic) threshold is ~0.42 (Dapp et al. 2012):
    # at A/A0 ~ 0.33 the numerical flow has (almost) stopped while the effective medium still conducts
    r = res[1.0]
    i = int(np.argmin(np.abs(r["num"].area_fraction - 0.33)))
    assert r["num"].phi_p_xx[i] < 0.03 and r["emt"].phi_p_xx[i] > 0.15
    # anisotropy: near the threshold the flow along the ridges outlasts the flow across them (Wang & Mueser 2021).
    # Measured in the cells of homog.cell (4 x 1 roll-off wavelengths along the ridges): at A/A0 = 0.33,
    # phi_p along the ridges 0.059 (gamma = 8) and 0.19 (1/8), across them 3e-4 and 0; at A/A0 = 0.55 neither
    # conducts.  (In the one-wavelength square cell of before, channels ran straight through the periodic cell
    # and phi_p,xx was 4.6 at A/A0 = 0.54: a finite-cell artefact.)
    for g, along, across in ((8.0, "phi_p_xx", "phi_p_yy"), (1 / 8, "phi_p_yy", "phi_p_xx")):
        t = res[g]["num"]
        i = int(np.argmin(np.abs(t.area_fraction - 0.33)))
        assert t.columns[along][i] > 0.02 and t.columns[along][i] > 50 * t.columns[across][i], g
        assert t.columns[along][-1] == 0.0 and t.area_fraction[-1] > 0.5, g


def test_tripp_number_trends_agree(res):
    # Sec. 2.4 / Figs. 5c, 6d, 8b: phi_p and phi_fp rise with gamma, phi_fs falls -- in both descriptions
    for src in ("num", "emt"):
        t = [res[g][src] for g in C.TRIPP]
        assert np.all(t[0].phi_p_xx[:4] < t[1].phi_p_xx[:4]) and np.all(t[1].phi_p_xx[:4] < t[2].phi_p_xx[:4]), src
        assert np.all(t[0].phi_fp[:4] < t[1].phi_fp[:4]) and np.all(t[1].phi_fp[:4] < t[2].phi_fp[:4]), src
        assert t[0].phi_fs[0] > t[1].phi_fs[0] > t[2].phi_fs[0], src
