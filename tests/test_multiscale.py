"""Band-by-band contact (homog.multiscale): the convex interface-law solver against closed forms, the two-band
result against the direct solve of the same surface, bad input and non-convergence."""
import math

import numpy as np
import pytest

from homog import NoConvergence, SelfAffinePSD, Surface, generate_surface, solve_contact
from homog.multiscale import (InterfaceContactSolver, InterfaceLaw, interface_law, multiband_contact, split_surface,
                              two_band_contact)

L = 1e-3
K = 2 * math.pi / L
E_R = 1e7


@pytest.fixture(scope="module")
def surface():
    # 128^2, q0/qr/q1 = 2/4/16 2pi/L, H = 0.8: 8 points per shortest wavelength, two octaves on each side of the
    # split at 8 2pi/L (the 512^2 configuration scaled down to run in seconds)
    psd = SelfAffinePSD(q0=2 * K, qr=4 * K, q1=16 * K, hurst=0.8, hrms=1e-6)
    return generate_surface(psd, (128, 128), (L, L), seed=0)


def test_band_psd_is_the_spectrum_above_the_cut():
    from homog.multiscale import band_psd

    psd = SelfAffinePSD(q0=2 * K, qr=4 * K, q1=64 * K, hurst=0.8, hrms=1e-6)
    q = np.geomspace(2.1 * K, 63 * K, 50)
    for cut in (3 * K, 16 * K):  # below and above the roll-off
        b = band_psd(psd, q_lo=cut)
        ref = np.where(q >= cut, psd.C_iso(q), 0.0)
        # the same C(q) above the cut, zero below: round-off of the rescaled C0 (relative)
        assert np.allclose(b.C_iso(q), ref, rtol=1e-9, atol=0)
    with pytest.raises(ValueError, match="q_lo"):
        band_psd(psd, q_lo=100 * K)


def exponential_law(*, p0=1e5, ell=1e-7, n=30):
    """p_f = p0 exp(-g / ell): log p is linear in g, which the law's PCHIP reproduces exactly (and its
    extrapolation continues), so the law itself adds no error; A_f = 0.5 p_f / p0, clipped below 1."""
    g = np.linspace(0.5 * ell, 20 * ell, n)
    p = p0 * np.exp(-g / ell)
    return InterfaceLaw(mean_gap=g, pressure=p, area_fraction=0.5 * p / p0)


def test_split_is_exact_and_bands_are_disjoint(surface):
    c, f = split_surface(surface, split_q=8 * K, fine_shape=surface.shape)
    # the coarse band resampled back to the full grid plus the fine band is the surface: round-off only
    # (two FFT round trips of heights of 1e-6 m: measured 3e-22 m)
    c_full, _ = split_surface(surface, split_q=8 * K, coarse_shape=surface.shape)
    assert np.max(np.abs(c_full.heights + f.heights - (surface.heights - surface.heights.mean()))) < 1e-12 * 1e-6 * 1e3
    assert c.shape == (64, 64)  # 8 points per shortest coarse wavelength (|q| < 8 2pi/L), power of two
    # disjoint bands: the mean-square heights add (cross terms vanish exactly; round-off, relative)
    assert abs(c.hrms() ** 2 + f.hrms() ** 2 - surface.hrms() ** 2) < 1e-12 * surface.hrms() ** 2


def test_law_evaluation_kernel_is_the_pchip_definition_inside_and_outside_the_table():
    g = np.linspace(1e-8, 1e-6, 25)
    p = 1e5 * np.exp(-g / 1e-7) * (1 + 0.3 * np.sin(g / 1e-7))  # monotone (d/dg < 0), not log-linear
    law = InterfaceLaw(mean_gap=g, pressure=p, area_fraction=np.minimum(p / 2e5, 1.0))
    x = np.concatenate([np.linspace(-5e-7, 3e-6, 997), g])  # below, inside, above the table and on its rows
    pk, dk = law.pressure_at(x)
    pr, dr = law._pressure_at_reference(x)
    # the numba pass and scipy's evaluation of the same cubic: round-off (relative, measured 2e-15)
    assert np.allclose(pk, pr, rtol=1e-12, atol=0) and np.allclose(dk, dr, rtol=1e-12, atol=0)
    assert np.allclose(law.pressure_at(g, derivative=False), p, rtol=1e-12, atol=0)  # the rows themselves
    assert np.all(dk < 0)  # monotone everywhere: the Hessian's diagonal -dp/dg is positive


def test_a_law_from_a_factor_table_reads_its_contact_columns():
    from homog import FactorTable

    g = np.array([3e-7, 2e-7, 1e-7, 5e-8])
    cols = dict(p_cont=np.array([1e3, 3e3, 9e3, 2e4]), area_fraction=np.array([0.01, 0.03, 0.09, 1.0]))
    t = FactorTable(mean_gap=g, hrms=1e-7, columns=cols, errors={}, D=0.5)
    law = InterfaceLaw.from_table(t)
    # the complete-contact row is dropped, the others sorted by gap; the rows are reproduced exactly
    assert np.array_equal(law.mean_gap, g[:3][::-1]) and np.array_equal(law.pressure, cols["p_cont"][:3][::-1])
    assert np.allclose(law.area_at(g[:3]), cols["area_fraction"][:3], rtol=1e-12, atol=0)
    rigid = FactorTable(mean_gap=g, hrms=1e-7, columns=dict(cols, p_cont=np.full(4, np.nan)), errors={}, D=0.5)
    with pytest.raises(ValueError, match="p_cont"):
        InterfaceLaw.from_table(rigid)


def test_small_sinusoid_on_an_exponential_law_matches_the_series_stiffness_closed_form():
    # h = a cos(q x) of small amplitude on p_f = p0 exp(-g/ell): linearised, the half-space (stiffness E_r q / 2
    # per unit gap, one mode) and the interface (k_s = -dp_f/dg = P / ell at the mean gap) act in series:
    #   g = u + dg cos(q x),  dg = -a (E_r q / 2) / (E_r q / 2 + k_s),   <p_f(g)> = P  ->  u = ell ln(p0 I0(dg/ell) / P)
    n, ell, p0, P = 32, 1e-7, 1e5, 2e3
    q = 2 * K
    a = 1e-3 * ell  # dg / ell ~ 1e-3: the neglected nonlinear terms are O((dg / ell)^2) ~ 1e-6, relative
    x = np.arange(n) * L / n
    h = np.repeat((a * np.cos(q * x))[:, None], n, axis=1)
    law = exponential_law(p0=p0, ell=ell)
    r = InterfaceContactSolver(h, (L, L), E_r=E_R, law=law).solve(pressure=P)
    ks = P / ell
    dg = -a * (E_R * q / 2) / (E_R * q / 2 + ks)
    amp = 2 * np.mean((r.gap - r.mean_gap)[:, 0] * np.cos(q * x))  # the cos(q x) amplitude of the gap
    # 1e-5 relative: the O((dg/ell)^2) = 1e-6 nonlinearity and the residual (tol 1e-9 of P) with margin
    assert abs(amp / dg - 1) < 1e-5
    from scipy.special import i0

    u = ell * math.log(p0 * i0(dg / ell) / P)
    assert abs(r.mean_gap / u - 1) < 1e-9  # the load balance <p_f> = P is solved to 1e-9 (tol), relative
    assert r.residual <= 1e-9 and r.iterations >= 1


def test_solver_residual_is_the_force_balance_recomputed_independently(surface):
    c, _ = split_surface(surface, split_q=8 * K)
    law = exponential_law(p0=1e6, ell=5e-8)
    P = 0.02 * E_R * surface.rms_slope()
    solver = InterfaceContactSolver(c.heights, c.size, E_r=E_R, law=law, tol=1e-10)
    r = solver.solve(pressure=P)
    assert r.residual <= 1e-10
    # recompute K^-1 (g + h) with numpy's FFT, not the solver's plans: E_r |q| / 2 times the spectrum
    n = c.shape[0]
    qx = 2 * np.pi * np.fft.fftfreq(n, d=L / n)[:, None]
    qy = 2 * np.pi * np.fft.rfftfreq(n, d=L / n)[None, :]
    kg = np.fft.irfft2(np.fft.rfft2(r.gap + solver.h) * (E_R * np.hypot(qx, qy) / 2), s=(n, n))
    pf = law.pressure_at(r.gap, derivative=False)
    res = np.sqrt(np.mean((kg - pf + P) ** 2)) / P
    # the same measure from outside the solver: equal up to FFT round-off (the field is O(P), the residual 1e-10)
    assert res < 2e-10
    assert abs(np.mean(pf) / P - 1) < 1e-10  # the load: the mean of the residual, bounded by its rms
    assert abs(r.mean_pressure - P) == 0.0 and np.allclose(r.pressure, pf, rtol=0, atol=1e-12 * P)
    # the Jacobi and Fourier preconditioners and none solve the same problem (to the tolerance, relative gap)
    for pre in ("fourier", "none"):
        r2 = InterfaceContactSolver(c.heights, c.size, E_r=E_R, law=law, tol=1e-10, precondition=pre).solve(
            pressure=P)
        assert abs(r2.mean_gap / r.mean_gap - 1) < 1e-9


def test_two_band_mean_gap_matches_the_direct_solve(surface):
    P = [f * E_R * surface.rms_slope() for f in (0.01, 0.04)]
    res = two_band_contact(surface, split_q=8 * K, E_r=E_R, pressures=P, fine_n=20)
    assert [r.pressure for r in res.rows] == P
    for r in res.rows:
        assert r.residual <= 1e-9
        # 4 %: measured |u error| <= 3.1 % over 6 seeds x these 2 loads at this 128^2 configuration (seed 0:
        # -2.5 %, both loads); the 512^2 configuration gives <= 0.9 % (docs/multiscale.md).  A hard wall
        # in the coarse band (the fine band ignored) misses by -16.8 / -21.8 % at these loads (measured)
        assert abs(r.gap_error) < 0.04
        # the area: the two-band bias measured at this configuration lies in -2.5 .. +9.7 % (6 seeds x 2 loads);
        # 15 % bounds it with margin, far below the +52 / +50 % of a hard-wall coarse band (measured: its A
        # misses the fine band's roughness entirely)
        assert abs(r.area_error) < 0.15
        # the law covered the coarse solve: no cell above the tabulated loads
        assert r.beyond["area_below"] == 0.0
    # a hard-wall coarse band is what the interface law corrects: its mean gap misses the fine band's separation
    # (measured -16.8 %; the 10 % threshold shows the 4 % tolerance above discriminates)
    hw = solve_contact(res.coarse, E_r=E_R, pressure=P[0])
    assert hw.mean_gap / res.rows[0].direct_mean_gap - 1 < -0.1


def test_three_bands_agree_with_the_direct_solve():
    # 128^2, q0/qr/q1 = 1/2/16 2pi/L split at 4 and 8: three bands of one octave or more each
    psd = SelfAffinePSD(q0=1 * K, qr=2 * K, q1=16 * K, hurst=0.8, hrms=1e-6)
    s = generate_surface(psd, (128, 128), (L, L), seed=1)
    P = [0.03 * E_R * s.rms_slope()]
    m = multiband_contact(s, splits=[4 * K, 8 * K], E_r=E_R, pressures=P, band_n=16)
    d = solve_contact(s, E_r=E_R, pressure=P[0])
    assert len(m.laws) == 2 and len(m.bands) == 3
    (r,) = m.results
    # 6 %: measured |u error| <= 5.2 % over 4 seeds x 2 loads (0.01, 0.03 E_r slope) of this configuration,
    # dominated by the coarsest boundary (the two-band split at 4 2pi/L alone: <= 5.0 %); this seed and load:
    # +1.1 %.  The coarsest band alone on a hard wall misses by -10 .. -32 % (measured; this seed and load -23.7 %)
    assert abs(r.mean_gap / d.mean_gap - 1) < 0.06
    hw = solve_contact(m.bands[-1], E_r=E_R, pressure=P[0])
    assert hw.mean_gap / d.mean_gap - 1 < -0.15
    assert r.residual <= 1e-9


@pytest.mark.parametrize("kw, name", [
    (dict(split_q=-1.0), "split_q"),
    (dict(split_q=1e9), "split_q"),
    (dict(E_r=0.0), "E_r"),
    (dict(pressures=[1e3, -1.0]), "pressures[1]"),
    (dict(pressures=5.0), "pressures"),
    (dict(coarse_shape=(8, 8)), "coarse_shape"),
    (dict(precondition="ilu"), "precondition"),
])
def test_bad_input_raises_value_error_naming_the_parameter(surface, kw, name):
    args = dict(split_q=8 * K, E_r=E_R, pressures=[1e3], compare=False, law=exponential_law())
    args.update(kw)
    with pytest.raises(ValueError, match=re_escape(name)):
        two_band_contact(surface, **args)


def re_escape(s):
    import re

    return re.escape(s)


def test_a_law_that_is_not_monotone_is_refused():
    g = np.array([1e-7, 2e-7, 3e-7])
    with pytest.raises(ValueError, match="pressure must fall"):
        InterfaceLaw(mean_gap=g, pressure=np.array([3e3, 1e3, 2e3]), area_fraction=np.array([0.3, 0.1, 0.2]))
    with pytest.raises(ValueError, match="area_fraction"):
        InterfaceLaw(mean_gap=g, pressure=np.array([3e3, 2e3, 1e3]), area_fraction=np.array([1.3, 0.1, 0.2]))
    with pytest.raises(ValueError, match="surface"):
        interface_law(np.zeros((4, 4)), E_r=E_R)


def test_non_convergence_raises_with_residual_and_iterations(surface):
    c, _ = split_surface(surface, split_q=8 * K)
    solver = InterfaceContactSolver(c.heights, c.size, E_r=E_R, law=exponential_law(), max_iter=2, tol=1e-14)
    with pytest.raises(NoConvergence) as e:
        solver.solve(pressure=0.01 * E_R * surface.rms_slope())
    assert e.value.iterations == 2 and e.value.residual > 1e-14 and len(e.value.history) == 3


def test_multiscale_benchmark_runs_on_a_small_grid(tmp_path, monkeypatch):
    import json

    monkeypatch.chdir(tmp_path)  # results go to ./benchmarks/results
    # the machine facts import every peer library (12 s here): not what this test checks
    monkeypatch.setattr("benchmarks._record.environment", lambda: {})
    from benchmarks import multiscale

    (out,) = multiscale.run(sizes=128, seeds=[0], rows=8, fine_cell=2)
    assert out["n"] == 128 and len(out["two-band"]["gap_err"]) == 4
    # the exact split's u against the direct solve: the 4 % of test_two_band_mean_gap_matches_the_direct_solve
    # (same kind of configuration, 128^2; the fine band here is two octaves on the roll-off's edge); the own-cell
    # variant is another realization of the fine band and is only recorded
    assert max(abs(e) for e in out["two-band"]["gap_err"]) < 0.04
    saved = json.loads((tmp_path / "benchmarks" / "results" / "multiscale.json").read_text())["results"]
    assert saved["rows"][0]["seed"] == 0


def test_spectrum_bands_tile_the_spectrum_each_resolved_on_its_own_cell():
    from homog.multiscale import spectrum_bands

    psd = SelfAffinePSD(q0=2e3, qr=2e5, q1=7.8e9, hurst=0.8, hrms=1e-6)  # the paper's reference spectrum
    bands = spectrum_bands(psd, cell=256, points_per_wavelength=8, wavelengths=4)
    assert bands[0]["q_hi"] == psd.q1 and bands[-1]["q_lo"] == psd.q0
    assert all(a["q_lo"] == b["q_hi"] for a, b in zip(bands, bands[1:]))  # contiguous, finest first
    for b in bands:
        n, L = b["shape"][0], b["size"][0]
        assert b["q_hi"] * L / (2 * math.pi) <= n / 8 * (1 + 1e-9)  # >= 8 points per shortest wavelength
        assert b["q_lo"] * L / (2 * math.pi) >= 4 * (1 - 1e-9)  # the cell holds 4 of the longest wavelengths
    assert len(bands) == 8  # 6.6 decades at q_hi / q_lo = 256 / (8 * 4) = 8 per band
    with pytest.raises(ValueError, match="cell"):
        spectrum_bands(psd, cell=32, points_per_wavelength=8, wavelengths=4)


def test_bands_of_a_spectrum_on_their_own_cells_agree_with_a_direct_solve():
    from homog.multiscale import multiband_psd_contact

    psd = SelfAffinePSD(q0=2 * K, qr=4 * K, q1=32 * K, hurst=0.8, hrms=1e-6)
    P = 0.02 * E_R * psd.rms_slope
    r = multiband_psd_contact(psd, E_r=E_R, pressures=[P], cell=128, wavelengths=4, seed=0, band_n=16)
    assert [(b["q_lo"] / K, b["q_hi"] / K) for b in r.bands] == [(8.0, 32.0), (2.0, 8.0)]
    (x,) = r.results
    assert x.residual <= 1e-9
    d = solve_contact(generate_surface(psd, (256, 256), (L, L), seed=0), E_r=E_R, pressure=P)
    # other realizations than the direct solve's: over 6 seeds the u ratio was +0.2 % on average with a spread
    # (sd) of 2.3 % between the two routes (max 3.2 %; this seed +0.9 %), so 8 % is 3.5 sd.  A cell of 2 instead
    # of 4 longest wavelengths per band measured +6 % (a real bias of too small a cell)
    assert abs(x.mean_gap / d.mean_gap - 1) < 0.08


# ----------------------------------------------------------------------------- anisotropic spectra
ANISO = [(3.0, "angular"), (1 / 3, "angular"), (3.0, "elliptic"), (0.1, "elliptic")]


@pytest.mark.parametrize("tripp, kind", ANISO)
def test_band_psd_of_an_anisotropic_spectrum_and_its_rest_partition_the_exact_moments(tripp, kind):
    from homog.multiscale import band_psd

    psd = SelfAffinePSD(q0=2 * K, qr=4 * K, q1=64 * K, hurst=0.8, hrms=1e-6, tripp=tripp, anisotropy=kind)
    whole = [psd.moment(0), *psd.m2_directional]
    for cut in (3 * K, 16 * K):  # below and above the roll-off
        band, rest = band_psd(psd, q_lo=cut), psd.truncated(q1=cut)
        assert band.tripp == tripp and band.anisotropy == kind
        parts = [band.moment(0) + rest.moment(0),
                 *(a + b for a, b in zip(band.m2_directional, rest.m2_directional))]
        # m0, m2x, m2y of band + rest = whole: exact integrals, so round-off (relative; the rescaled C0 and the
        # 1e-12 plateau the band keeps above qr contribute ~1e-24).  A band that lost its tripp would miss m2x by
        # (1 - 2 / (1 + tripp)) ~ 50 % (angular) or more (elliptic)
        assert np.allclose(parts, whole, rtol=1e-12, atol=0)
        # independently, on a grid: the band's sampled C is the whole spectrum's where the construction's radial
        # variable (|q| angular, the ellipse radius elliptic) is >= the cut, zero elsewhere
        # a grid that resolves the whole spectrum (homog.psd's own required size and shape for it)
        size = psd.resolution((16, 16), (L, L))["required_size"]
        shape = psd.resolution((16, 16), size)["required_shape"]
        gb, gw = band.on_grid(shape, size).C, psd.on_grid(shape, size).C
        from homog.fft import wavevectors

        qx, qy = wavevectors(shape, size)
        rho = np.sqrt(qx ** 2 + qy ** 2) if kind == "angular" else np.sqrt(tripp * qx ** 2 + qy ** 2 / tripp)
        rho = np.broadcast_to(rho, gw.shape)
        inside = (rho > cut * (1 + 1e-9))  # strictly above (the edge itself is a set of measure zero)
        assert np.allclose(gb[inside], gw[inside], rtol=1e-9, atol=0)  # relative round-off of C0's rescale
        assert np.all(gb[rho < cut * (1 - 1e-9)] == 0.0)


@pytest.mark.parametrize("tripp, kind", ANISO + [(10.0, "angular"), (1.0, "angular")])
def test_spectrum_bands_of_an_anisotropic_spectrum_resolve_each_axis(tripp, kind):
    from homog.cell import extent
    from homog.multiscale import band_psd, spectrum_bands

    psd = SelfAffinePSD(q0=2e3, qr=2e5, q1=7.8e9, hurst=0.8, hrms=1e-6, tripp=tripp, anisotropy=kind)
    bands = spectrum_bands(psd, cell=256)
    iso = spectrum_bands(psd.with_(tripp=1.0), cell=256)
    assert [(b["q_lo"], b["q_hi"]) for b in bands] == [(b["q_lo"], b["q_hi"]) for b in iso]  # same band ratio
    kx, ky = extent(tripp)
    for b, bi in zip(bands, iso):
        nx, ny = b["shape"]
        assert (nx, ny) == (256 * kx, 256 * ky) and bi["shape"] == (256, 256)  # cost kx * ky the isotropic band
        bp = band_psd(psd.truncated(q1=b["q_hi"]), q_lo=b["q_lo"]) if b["q_lo"] > psd.q0 else \
            psd.truncated(q1=b["q_hi"])
        ex, ey, lx, ly = bp._extent()  # largest |qx|, |qy| and smallest qx, qy with power (homog.psd)
        (Lx, Ly) = b["size"]
        # >= 8 points per shortest wavelength along each axis, >= 4 extent-rule longest wavelengths per side
        # (1e-9: the ratio's round-off)
        assert ex * Lx / (2 * math.pi) <= nx / 8 * (1 + 1e-9) and ey * Ly / (2 * math.pi) <= ny / 8 * (1 + 1e-9)
        assert lx * Lx / (2 * math.pi) >= 4 * kx * (1 - 1e-9) and ly * Ly / (2 * math.pi) >= 4 * ky * (1 - 1e-9)
        assert bp.resolution(b["shape"], b["size"])["resolved"]  # homog.psd's own check of the grid
    with pytest.raises(ValueError, match="max_points"):
        spectrum_bands(psd.with_(tripp=10.0), cell=256, max_points=256 * 256 * 4)  # needs 5 x 256^2


@pytest.mark.parametrize("axis", [0, 1])
def test_interface_solver_on_a_rectangular_cell_matches_the_series_stiffness_closed_form(axis):
    # the closed form of test_small_sinusoid_on_an_exponential_law_... on a rectangular grid and cell
    # (48 x 16 points over 1.5 L x 0.5 L), the wave along x or along y: the operator's |q| must be the physical one
    shape, size = (48, 16), (1.5 * L, 0.5 * L)
    ell, p0, P = 1e-7, 1e5, 2e3
    q = 2 * math.pi * 2 / size[axis]  # the second harmonic of that side
    a = 1e-3 * ell
    x = np.arange(shape[axis]) * size[axis] / shape[axis]
    wave = a * np.cos(q * x)
    h = np.repeat(wave[:, None], shape[1], axis=1) if axis == 0 else np.repeat(wave[None, :], shape[0], axis=0)
    r = InterfaceContactSolver(h, size, E_r=E_R, law=exponential_law(p0=p0, ell=ell)).solve(pressure=P)
    dg = -a * (E_R * q / 2) / (E_R * q / 2 + P / ell)
    line = (r.gap - r.mean_gap)[:, 0] if axis == 0 else (r.gap - r.mean_gap)[0, :]
    amp = 2 * np.mean(line * np.cos(q * x))
    assert abs(amp / dg - 1) < 1e-5  # as in the square test: O((dg/ell)^2) = 1e-6 nonlinearity, with margin
    from scipy.special import i0

    assert abs(r.mean_gap / (ell * math.log(p0 * i0(dg / ell) / P)) - 1) < 1e-9  # tol 1e-9 of P, relative


def test_split_of_a_rectangular_anisotropic_surface_is_exact():
    psd = SelfAffinePSD(q0=2 * K, qr=4 * K, q1=16 * K, hurst=0.8, hrms=1e-6, tripp=3.0)
    s = generate_surface(psd, (128, 64), (L, L / 2), seed=2)  # 8 points per shortest wavelength on both axes
    c, f = split_surface(s, split_q=8 * K)
    assert c.shape == (64, 32) and f.shape == s.shape  # 8 points per shortest coarse wavelength along each side
    c_full, _ = split_surface(s, split_q=8 * K, coarse_shape=s.shape)
    # round-off, as in the square test
    assert np.max(np.abs(c_full.heights + f.heights - (s.heights - s.heights.mean()))) < 1e-12 * 1e-6 * 1e3
    assert abs(c.hrms() ** 2 + f.hrms() ** 2 - s.hrms() ** 2) < 1e-12 * s.hrms() ** 2
    # the directional slopes add too (disjoint modes): the anisotropy is split, not mixed
    for a, b, w in zip(c.slope_directional(), f.slope_directional(), s.slope_directional()):
        assert abs(a + b - w) < 1e-10 * w


def test_bands_of_an_anisotropic_spectrum_on_rectangular_cells_agree_with_a_direct_solve():
    from homog.multiscale import multiband_psd_contact

    # tripp = 3 (ridges along x): bands [8, 32) on (L, L/2) and [2, 8) on (4L, 2L), both 256 x 128; the direct
    # 256^2 cell (L, L) holds 2 roll-off wavelengths per side, homog.cell.extent's rule at tripp 3
    psd = SelfAffinePSD(q0=2 * K, qr=4 * K, q1=32 * K, hurst=0.8, hrms=1e-6, tripp=3.0)
    P = 0.02 * E_R * psd.rms_slope
    r = multiband_psd_contact(psd, E_r=E_R, pressures=[P], cell=128, wavelengths=4, seed=0, band_n=30)
    assert [b["shape"] for b in r.bands] == [(256, 128), (256, 128)]
    assert np.allclose([b["size"] for b in r.bands], [(L, L / 2), (4 * L, 2 * L)], rtol=1e-12, atol=0)
    (x,) = r.results
    assert x.residual <= 1e-9
    d = solve_contact(generate_surface(psd, (256, 256), (L, L), seed=0), E_r=E_R, pressure=P)
    # other realizations than the direct solve's: at this load over seeds 0-5 the u ratio scattered with sd 3.5 %
    # (max |.| 4.9 %; this seed +2.1 %, docs/multiscale.md 'Anisotropic spectra'), so 11 % is 3 sd; the coarsest
    # band alone on a hard wall misses by > 15 % (checked below)
    assert abs(x.mean_gap / d.mean_gap - 1) < 0.11
    # A/A0: sd 3.4 % over the same seeds (max |.| 5.7 %, this seed -3.7 %): 12 % is 3.5 sd
    assert abs(x.area_fraction / d.area_fraction - 1) < 0.12
    b = r.bands[-1]  # the coarse band alone, the route's own draw (seed 1000 * 0 + 1)
    coarse = generate_surface(psd.truncated(q1=b["q_hi"]), b["shape"], b["size"], seed=1)
    hw = solve_contact(coarse, E_r=E_R, pressure=P)
    assert hw.mean_gap / d.mean_gap - 1 < -0.15


def test_two_band_flow_of_an_anisotropic_surface_keeps_its_flow_anisotropy():
    from homog.multiscale_flow import two_band_flow

    # 128^2, q0/qr/q1 = 2/4/16 2pi/L, tripp 3 (easy flow along x), the exact split at 8 2pi/L (coarse 64^2)
    psd = SelfAffinePSD(q0=2 * K, qr=4 * K, q1=16 * K, hurst=0.8, hrms=1e-6, tripp=3.0)
    s = generate_surface(psd, (128, 128), (L, L), seed=0)
    P = [0.01 * E_R * s.rms_slope()]
    (r,) = two_band_flow(s, split_q=8 * K, E_r=E_R, pressures=P, fine_n=20).rows
    d, t = r.direct_phi_p, r.phi_p
    assert d[0, 0] / d[1, 1] > 2  # the direct solve's flow anisotropy (measured 2.50 on this seed)
    # per axis against the direct solve of the same surface: measured over seeds 0-5 at this load, xx (easy)
    # -0.3 .. -5.6 %, yy (hard, nearer its percolation) -6.4 .. -11.9 % (this seed -11.7 %), the xx/yy ratio
    # +2.9 .. +12.9 % (docs/multiscale.md, 'Anisotropic spectra': the local law's bias grows towards each
    # direction's percolation, so the route over-states the anisotropy); 8 / 16 / 20 % bound them with margin,
    # far below the O(1) error of axes mixed up (ratio 1 / 2.5)
    assert abs(t[0, 0] / d[0, 0] - 1) < 0.08 and abs(t[1, 1] / d[1, 1] - 1) < 0.16
    assert abs((t[0, 0] / t[1, 1]) / (d[0, 0] / d[1, 1]) - 1) < 0.20
    # the surface turned by 90 degrees: the flow tensor turns with it (xx <-> yy, xy -> -xy), a symmetry of the
    # physics the grids keep exactly; measured to 2e-5 relative (the contact solves' tolerances carried into the
    # fine table), 1e-4 with margin
    (q,) = two_band_flow(s.rotate90(), split_q=8 * K, E_r=E_R, pressures=P, fine_n=20, compare=False).rows
    rot = np.array([[t[1, 1], -t[1, 0]], [-t[0, 1], t[0, 0]]])
    assert np.allclose(q.phi_p, rot, rtol=0, atol=1e-4 * t[0, 0])
