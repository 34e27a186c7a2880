import math

import numpy as np
import pytest

from homog import SelfAffinePSD, Surface, generate_surface

from .conftest import REFERENCE, grid_for, small_psd


@pytest.mark.parametrize("gamma", [0.1, 1.0, 8.0])
@pytest.mark.parametrize("anisotropy", ["angular", "elliptic"])
def test_random_phase_is_exact_on_the_discrete_spectrum(gamma, anisotropy):
    p = small_psd(gamma, m=2, anisotropy=anisotropy)
    shape, size = grid_for(p)
    s = generate_surface(p, shape, size, seed=3)
    d = p.on_grid(shape, size)
    # random-phase amplitudes: every statistic is a sum over |a_q|^2 = C dq^2, equal up to round-off
    assert s.hrms() == pytest.approx(d.hrms, rel=1e-12)
    assert s.rms_slope() == pytest.approx(d.rms_slope, rel=1e-12)
    assert s.D() == pytest.approx(d.D, rel=1e-12)
    assert abs(s.heights.mean()) < 1e-12 * s.hrms()


@pytest.mark.parametrize("gamma", [0.1, 0.125, 1.0, 8.0, 10.0])
def test_D_converges_to_one_over_one_plus_gamma(gamma):
    # lattice sampling of the anisotropic weight: measured |D_grid/D - 1| = 2e-2, 4e-3, 1e-3, 2e-4..1.6e-3
    # for cells of 1, 2, 4, 8 roll-off wavelengths (gamma = 0.1 and 8); 8 wavelengths -> 3e-3 bound
    p = small_psd(gamma, m=8)
    shape, size = grid_for(p)
    s = generate_surface(p, shape, size, seed=1)
    assert s.D() == pytest.approx(1 / (1 + gamma), rel=3e-3)
    assert s.tripp() == pytest.approx(gamma, rel=3e-2 * max(1, gamma) / (1 + gamma) * 1.1 + 3e-3)


@pytest.mark.parametrize("gamma", [0.125, 3.0])
def test_rotation_inverts_tripp_number(gamma):
    p = small_psd(gamma, m=2)
    shape, size = grid_for(p)
    s = generate_surface(p, shape, size, seed=5)
    r = s.rotate90()
    assert r.size == (s.size[1], s.size[0])
    # D_rot = <qy^2/q^2> = 1 - D exactly (same periodogram, relabelled)
    assert r.D() == pytest.approx(1 - s.D(), rel=1e-12)
    assert r.tripp() == pytest.approx(1 / s.tripp(), rel=1e-10)


def test_seed_is_bitwise_reproducible_and_arrays_are_fresh():
    p = small_psd(2.0, m=1)
    shape, size = grid_for(p)
    a = generate_surface(p, shape, size, seed=11)
    b = generate_surface(p, shape, size, seed=11)
    c = generate_surface(p, shape, size, seed=12)
    assert np.array_equal(a.heights, b.heights)
    assert not np.array_equal(a.heights, c.heights)
    assert not np.shares_memory(a.heights, b.heights)


def test_gaussian_amplitudes_ensemble():
    p = small_psd(1.0, m=1)
    shape, size = grid_for(p)
    d = p.on_grid(shape, size)
    # each complex mode's |a|^2 is exponential: var(sum) = sum over independent modes of their mean^2
    # (self-conjugate real modes count 2 mean^2); ensemble of M maps -> std of the mean h2 known exactly
    c = d.C * d.dq2
    w = d.weights
    var_one = float(np.sum((w / 2) * (w * c) ** 2))  # w/2 independent complex pairs per stored entry
    M = 40
    h2 = np.array([generate_surface(p, shape, size, seed=k, amplitudes="gaussian").hrms() ** 2 for k in range(M)])
    sigma = math.sqrt(var_one * 2 / M)  # factor 2 bounds the real self-conjugate modes' larger variance
    assert abs(h2.mean() - d.moment(0)) < 5 * sigma  # 5 sigma: a false alarm once in ~1.7 million runs
    assert h2.std() > 0


def test_truncation_is_explicit_and_recorded(reference_psd):
    L = 2 * math.pi / reference_psd.q0
    with pytest.raises(ValueError, match="truncate=True"):
        generate_surface(reference_psd, (128, 128), (L, L), seed=0)
    s = generate_surface(reference_psd, (128, 128), (L, L), seed=0, truncate=True)
    assert s.truncated and s.psd is reference_psd
    assert s.psd_effective.q1 == pytest.approx(2 * math.pi * 64 / L, rel=1e-12)
    assert s.info["q1_eff"] == s.psd_effective.q1
    d = s.psd_effective.on_grid((128, 128), (L, L))
    assert s.hrms() == pytest.approx(d.hrms, rel=1e-12)
    assert s.psd_effective.hrms < reference_psd.hrms


def test_measured_psds_follow_the_analytic_spectrum():
    p = small_psd(4.0, m=8)
    shape, size = grid_for(p)
    s = generate_surface(p, shape, size, seed=2)
    q, C = s.psd_angular(30)
    band = (q > 2 * p.q0) & (q < 0.7 * p.q1)
    # random-phase periodogram is exact per mode; bin averages of the anisotropic weight over a log bin
    # with >= ~50 lattice points: measured deviation <= 4 %, bound 8 %
    np.testing.assert_allclose(C[band], p.angular_average(q[band]), rtol=0.08)
    for axis in (0, 1):
        qk, C1 = s.psd_1d(axis)
        sel = (qk > 2 * p.q0) & (qk < 0.5 * p.q1)
        # line-scan PSD = exact lattice sum of C over the perpendicular wavenumber: compare to the
        # continuum integral; Riemann-sum error of a smooth integrand on >= 100 points: <= 3 %
        np.testing.assert_allclose(C1[sel], p.psd_1d(qk[sel], axis), rtol=0.03)


def test_fd_slope_is_the_damped_spectral_sum():
    p = small_psd(3.0, m=2)
    shape, size = grid_for(p)
    s = generate_surface(p, shape, size, seed=7)
    # central differences multiply each mode's derivative by sin(q dx)/(q dx): exact identity (Parseval)
    d = p.on_grid(shape, size)
    dx, dy = s.spacing
    m2_fd = np.sum(d.weights * d.C * d.dq2 * (np.sin(d.qx * dx) ** 2 / dx ** 2 + np.sin(d.qy * dy) ** 2 / dy ** 2))
    assert s.rms_slope("fd") == pytest.approx(np.sqrt(m2_fd), rel=1e-12)
    assert s.rms_slope("fd") < s.rms_slope()


def test_from_array_and_bad_input():
    s = Surface.from_array(np.zeros((8, 6)), (1e-3, 2e-3))
    assert s.spacing == (1e-3 / 8, 2e-3 / 6)
    with pytest.raises(ValueError, match="heights"):
        Surface.from_array(np.full((4, 4), np.nan), (1.0, 1.0))
    with pytest.raises(ValueError, match="size"):
        Surface.from_array(np.zeros((4, 4)), (-1.0, 1.0))
    p = SelfAffinePSD(**REFERENCE)
    with pytest.raises(ValueError, match="seed"):
        generate_surface(p, (8, 8), (1.0, 1.0), seed=-1, truncate=True)
    with pytest.raises(ValueError, match="amplitudes"):
        generate_surface(p, (8, 8), (1.0, 1.0), seed=1, truncate=True, amplitudes="uniform")


def test_from_file_via_surface_topography(tmp_path):
    st = pytest.importorskip("SurfaceTopography")
    h = np.random.default_rng(0).standard_normal((16, 12)) * 1e-6
    st.Topography(h, physical_sizes=(2e-3, 1.5e-3), unit="m", periodic=True).to_netcdf(
        str(tmp_path / "t.nc"))
    s = Surface.from_file(tmp_path / "t.nc")
    assert np.array_equal(s.heights, h) and s.periodic
    # NetCDF stores the sizes in single precision: 1e-7 relative
    assert s.size == pytest.approx((2e-3, 1.5e-3), rel=1e-7)


def test_a_cell_too_small_for_the_roll_off_says_so_with_elliptic_anisotropy():
    # found by fuzzing: along the stretched axis the grid's lowest wavenumber 2 pi sqrt(gamma) / L can exceed qr,
    # and the truncated PSD's own check reported q0 = 11846 > qr = 7763, numbers the caller never gave (q0 = 7514)
    psd = SelfAffinePSD(q0=7514.34, qr=7762.73, q1=342947.7, hurst=0.72, hrms=1e-6, tripp=3.5546,
                        anisotropy="elliptic")
    with pytest.raises(ValueError, match=r"size = \(0.001, 0.0009.*too small even for the roll-off.*q0 = 7514"):
        generate_surface(psd, (171, 130), (1e-3, 9.0468e-4), seed=1, truncate=True)
