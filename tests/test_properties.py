"""Property-based and stress tests on the public API (hypothesis; bounded example counts for CI)."""
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from homog import SelfAffinePSD, cell_factors, generate_surface, solve_contact

# the corners of the spectrum space the issue names: H in [0.3, 1], gamma in [1/16, 16]
EDGES = [(0.3, 1 / 16), (1.0, 16.0)]

# derandomized: CI must be reproducible (every random thing seeded); widen max_examples locally to hunt
FAST = settings(max_examples=15, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])


@FAST
@given(hurst=st.floats(0.3, 1.0), tripp=st.floats(1 / 16, 16), log_ratio=st.floats(0.3, 2.0),
       anisotropy=st.sampled_from(["angular", "elliptic"]))
def test_psd_statistics_are_consistent(hurst, tripp, log_ratio, anisotropy):
    p = SelfAffinePSD(q0=1e3, qr=1e3 * 10 ** log_ratio, q1=1e3 * 10 ** (log_ratio + 1.5), hurst=hurst, hrms=1e-6,
                      tripp=tripp, anisotropy=anisotropy)
    assert p.hrms == pytest.approx(1e-6, rel=1e-12)
    assert p.D == pytest.approx(1 / (1 + tripp), rel=1e-15)
    m2x, m2y = p.m2_directional
    assert m2x + m2y == pytest.approx(p.m2, rel=1e-12) and m2x > 0 and m2y > 0
    assert p.m4 > 0 and p.nayak_alpha >= 1.5  # alpha >= 3/2 for any spectrum (Cauchy-Schwarz bound)


@FAST
@given(name=st.sampled_from(["q0", "qr", "q1", "hurst", "hrms", "tripp"]),
       bad=st.sampled_from([-1.0, 0.0, float("nan"), float("inf")]))
def test_invalid_psd_input_names_the_parameter(name, bad):
    kw = dict(q0=1e3, qr=1e4, q1=1e5, hurst=0.8, hrms=1e-6, tripp=1.0)
    kw[name] = bad
    with pytest.raises(ValueError, match=name):
        SelfAffinePSD(**kw)


@FAST
@given(seed=st.integers(0, 10_000), tripp=st.floats(0.2, 5.0), load=st.floats(-3.0, -0.5))
def test_contact_invariants(seed, tripp, load):
    psd = SelfAffinePSD(q0=2 * math.pi * 2, qr=2 * math.pi * 4, q1=2 * math.pi * 12, hurst=0.8, hrms=1e-2,
                        tripp=tripp)
    s = generate_surface(psd, (48, 40), (1.0, 0.8), seed=seed)
    r = solve_contact(s, E_r=1.0, pressure=10 ** load * psd.rms_slope)
    assert 0 <= r.area_fraction <= 1 and np.all(r.pressure >= 0) and np.all(r.gap >= 0)
    assert r.mean_pressure == pytest.approx(10 ** load * psd.rms_slope, rel=1e-12)
    assert np.all(r.gap[r.pressure > 0] == 0)
    f = cell_factors(r, hrms=s.hrms())
    # conductance tensor symmetric positive semi-definite (Onsager, discrete operator symmetric)
    assert f.phi_p[0, 1] == pytest.approx(f.phi_p[1, 0], rel=1e-7, abs=1e-10)
    assert np.all(np.linalg.eigvalsh(0.5 * (f.phi_p + f.phi_p.T)) >= -1e-10)
    assert f.phi_f >= 0 and f.mass_residual < 1e-7


@FAST
@given(seed=st.integers(0, 1000))
def test_mean_gap_decreases_with_load(seed):
    psd = SelfAffinePSD(q0=2 * math.pi * 2, qr=2 * math.pi * 4, q1=2 * math.pi * 12, hurst=0.7, hrms=1e-2)
    s = generate_surface(psd, (40, 40), (1.0, 1.0), seed=seed)
    u = [solve_contact(s, E_r=1.0, pressure=p).mean_gap for p in (1e-4, 1e-3, 1e-2)]
    assert u[0] > u[1] > u[2] > 0


@pytest.mark.stress
@pytest.mark.parametrize("E_r", [1e6, 6.67e6, 2.3e11])  # soft rubber ... steel on steel
def test_contact_across_moduli(E_r):
    psd = SelfAffinePSD(q0=2e3, qr=2e4, q1=1.28e5, hurst=0.8, hrms=1e-6)
    L = 2 * math.pi / psd.q0
    s = generate_surface(psd, (128, 128), (L, L), seed=1)
    # the same dimensionless load p / (E_r sqrt(m2)) must give the same contact at every modulus (linearity)
    r = solve_contact(s, E_r=E_r, pressure=0.05 * E_r * psd.rms_slope)
    ref = solve_contact(s, E_r=1.0, pressure=0.05 * psd.rms_slope)
    assert np.array_equal(r.contact, ref.contact)
    assert r.mean_gap == pytest.approx(ref.mean_gap, rel=1e-8)


@pytest.mark.stress
@pytest.mark.parametrize("hurst, tripp", EDGES + [(0.5, 1.0)])
def test_surfaces_at_parameter_edges(hurst, tripp):
    psd = SelfAffinePSD(q0=2 * math.pi * 4, qr=2 * math.pi * 8, q1=2 * math.pi * 32, hurst=hurst, hrms=1e-6,
                        tripp=tripp)
    s = generate_surface(psd, (256, 256), (1.0, 1.0), seed=3)
    d = psd.on_grid((256, 256), (1.0, 1.0))
    assert s.hrms() == pytest.approx(d.hrms, rel=1e-12) and np.all(np.isfinite(s.heights))


# ---------------------------------------------------------------------- mean field at the parameter edges
@FAST
@given(hurst=st.floats(0.3, 1.0), tripp=st.floats(1 / 16, 16), decades=st.floats(1.0, 6.6),
       log_E=st.floats(6.0, 11.3), shear=st.sampled_from(["paper", "emt"]))
def test_persson_table_invariants(hurst, tripp, decades, log_E, shear):
    # E_r from 1 MPa to 200 GPa, H from 0.3 to 1, gamma 1/16..16, 1 to 6.6 decades of roughness;
    # separations from deep in contact to 20 h_rms.  Every row finite, in range, monotone in p.
    from meanfield import persson_table

    psd = SelfAffinePSD(q0=2e3, qr=2e4, q1=2e3 * 10 ** decades if decades > 1.0 else 2e4, hurst=hurst, hrms=1e-6,
                        tripp=tripp)
    t = persson_table(psd, E_r=10 ** log_E, separations=np.geomspace(0.02, 20.0, 25) * 1e-6, shear=shear)
    for k in ("p_cont", "area_fraction", "phi_p_xx", "phi_p_yy", "phi_s", "phi_f", "phi_fs", "phi_fp"):
        assert np.all(np.isfinite(t.columns[k])), k
    assert np.all((t.area_fraction >= 0) & (t.area_fraction <= 1))
    assert np.all(np.diff(t.p_cont) < 0)  # more separation, less pressure
    assert np.all(t.phi_p_xx >= 0) and np.all(t.phi_p_yy >= 0)
    assert np.all(t.phi_f >= 0) and np.all(t.phi_fs >= 0)  # case A: <u dp/dx> of the shear flow >= 0
    assert np.all((t.phi_fp >= 0) & (t.phi_fp <= 1 + 1e-12))  # eq 20 and the medium both stay in [0, 1]
    # at 20 h_rms every factor is within 3 % of its exact O(s^2) asymptote (s^4 terms ~ 30 s^4 = 2e-4, plus the
    # rim of the contacts for steep spectra)
    from homog.reference import flow_factor_asymptotes

    a = flow_factor_asymptotes(t.u_over_h[-1:], D=t.D)
    assert t.phi_p_xx[-1] == pytest.approx(a["phi_p"][0], rel=0.03)
    assert t.phi_f[-1] == pytest.approx(a["phi_f"][0], rel=0.03)


# ---------------------------------------------------------------------- line contact at the parameter edges
@pytest.mark.stress
@pytest.mark.parametrize("E_r", [1e6, 6.67e6, 2.3e11])  # soft rubber ... steel on steel
@pytest.mark.parametrize("eta", [1e-3, 0.1, 10.0])  # water ... heavy oil (Pa s)
def test_smooth_line_contact_from_1e_7_to_10_m_per_s(E_r, eta):
    from homog.errors import NoConvergence
    from meanfield import LineContact

    lc = LineContact(radius=2.5e-3, load=100.0, E_r=E_r, eta=eta, nodes=151)
    speeds = np.geomspace(1e-7, 10.0, 9)
    try:
        c = lc.stribeck(speeds)
    except NoConvergence as e:
        # measured: only the softest, least viscous pair (1 MPa, 1 mPa s; M ~ 1e5 at 1e-7 m/s) gives up, with
        # its residual; every other pair must converge
        assert (E_r, eta) == (1e6, 1e-3) and np.isfinite(e.residual)
        return
    assert np.all(np.isfinite(c["mu"])) and np.all(c["mu"] > 0)
    assert np.all(c["balance"] < 1e-8)  # eq 31
    # Reynolds flux defects: measured <= 8.6e-5, where the film is < 1e-10 m and Newton stops at the round-off
    # floor of the residual (step criterion); <= 4e-7 elsewhere
    assert np.all(c["mass_balance"] < 1e-3)
    assert np.all(np.diff(c["h_min"]) > 0)  # the film grows with speed


@pytest.mark.stress
@pytest.mark.parametrize("shape, size", [((63, 40), (1.3, 0.8)), ((97, 97), (1.0, 1.0)), ((40, 121), (0.5, 1.5))])
def test_contact_and_cells_on_odd_rectangular_grids(shape, size):
    psd = SelfAffinePSD(q0=2 * math.pi * 2, qr=2 * math.pi * 4, q1=2 * math.pi * 16, hurst=0.8, hrms=1e-2)
    s = generate_surface(psd, shape, size, seed=5)
    r = solve_contact(s, E_r=1.0, pressure=0.02)
    assert 0 < r.contact.mean() < 1 and np.isfinite(r.mean_gap)
    f = cell_factors(r, hrms=s.hrms())
    P = np.asarray(f.phi_p)
    # symmetric positive semi-definite tensor (to the cell solver's tolerance)
    assert abs(P[0, 1] - P[1, 0]) < 1e-9 * abs(P).max() and np.all(np.linalg.eigvalsh(0.5 * (P + P.T)) > -1e-12)
    # reciprocity phi_s = (u_mean / h_rms)(phi_fp - 1): exact in the discrete problem, to solver tolerance
    assert f.phi_s == pytest.approx(r.mean_gap / s.hrms() * (f.phi_fp - 1), rel=1e-7, abs=1e-9)
    assert f.mass_residual < 1e-8


@pytest.mark.stress
@pytest.mark.parametrize("hurst, tripp", EDGES + [(0.8, 1.0)])
def test_numerical_factors_from_one_contact_cell_to_ninety_percent_contact(hurst, tripp):
    # a warm-started load path on 128^2 from A/A0 = 2e-4 (a few cells) to ~0.9 (fluid in isolated pockets),
    # then complete contact (a clear error: no fluid), and the rigid surface at 20 h_rms (the asymptotes)
    from homog.contact import ContactSolver
    from homog.reference import flow_factor_asymptotes

    psd = SelfAffinePSD(q0=2 * math.pi * 2, qr=2 * math.pi * 4, q1=2 * math.pi * 32, hurst=hurst, hrms=1e-2,
                        tripp=tripp)
    s = generate_surface(psd, (128, 128), (1.0, 1.0), seed=2)
    solver = ContactSolver(s.heights, s.size, E_r=1.0)
    prev, area, gap = None, [], []
    for p in np.geomspace(3e-5, 0.71, 8) * psd.rms_slope:
        r = solver.solve(pressure=p, initial=None if prev is None else prev.pressure)
        prev = r
        f = cell_factors(r, hrms=s.hrms())
        P = np.asarray(f.phi_p)
        assert np.all(np.isfinite(P)) and all(np.isfinite(v) for v in (f.phi_s, f.phi_f, f.phi_fs, f.phi_fp))
        assert abs(P[0, 1] - P[1, 0]) <= 1e-9 * max(abs(P).max(), 1e-300)
        assert np.all(np.linalg.eigvalsh(0.5 * (P + P.T)) >= -1e-12)
        for k in range(2):  # no fluid path around the cell in a direction: exactly no pressure flow there
            assert f.percolates[k] or P[k, k] == 0.0
        assert f.phi_s <= 0 and f.phi_f >= 0 and f.mass_residual < 1e-8  # case A signs; conservation
        area.append(r.area_fraction)
        gap.append(r.mean_gap)
    assert min(area) < 3e-4 and max(area) > 0.85  # the path really spans the edges
    assert np.all(np.diff(gap) < 0)
    full = solver.solve(pressure=3.0 * psd.rms_slope)
    assert full.area_fraction == 1.0
    with pytest.raises(ValueError, match="complete contact"):
        cell_factors(full, hrms=s.hrms())
    # rigid, 20 h_rms: O(s^2) asymptotes up to the s^4 term (~30 s^4 = 2e-4) and one realization's scatter
    # (measured deviations <= 2.2e-4 for these three spectra)
    g = np.maximum(20 * s.hrms() - (s.heights - s.heights.mean()), 0.0)
    f = cell_factors(g, s.size, hrms=s.hrms())
    a = flow_factor_asymptotes(np.array([f.mean_gap / s.hrms()]), D=s.D())
    assert np.asarray(f.phi_p)[0, 0] == pytest.approx(a["phi_p"][0], abs=1e-3)
    assert f.phi_f == pytest.approx(a["phi_f"][0], abs=1e-3) and f.phi_fp == pytest.approx(a["phi_fp"][0], abs=1e-3)


@FAST
@given(seed=st.integers(0, 2 ** 31), nx=st.integers(5, 48), ny=st.integers(5, 48), level=st.floats(-0.5, 2.5),
       shift=st.tuples(st.integers(0, 47), st.integers(0, 47)))
def test_cell_factors_are_invariant_under_the_symmetries_of_the_lattice(seed, nx, ny, level, shift):
    # a roll, a transposition (x <-> y) and a mirror (x -> -x) of the gap map the discrete problem onto itself, so
    # the factors must map exactly (up to round-off).  The roll pins other cells of each component; before the
    # refinement's residual took the operator in face form, phi_fs moved by up to 2.6e-7 under it on such gaps
    # (reynolds._residual).  Bounds: 1e-11 relative for the Couette factors (refined to working precision,
    # measured <= 1e-14 on 120 such gaps), 1e-8 of the largest entry for phi_p and 1e-9 for phi_fp (their solves
    # stop at the tolerance 1e-10); case B flips phi_s exactly; reciprocity to solver tolerance
    rng = np.random.default_rng(seed)
    k2 = np.add.outer(np.fft.fftfreq(nx) ** 2 * nx ** 2, np.fft.fftfreq(ny) ** 2 * ny ** 2)
    z = np.fft.ifft2(np.fft.fft2(rng.standard_normal((nx, ny))) * np.exp(-0.02 * k2)).real
    g = np.maximum(level - z / z.std(), 0.0)
    if (g >= 1e-3).sum() < 2:  # (nearly) complete contact: no fluid to solve for
        return
    size = (1.0 + 0.1 * nx / ny, 1.0)
    f = cell_factors(g, size, hrms=1.0)
    images = {"roll": (cell_factors(np.roll(g, shift, (0, 1)), size, hrms=1.0), np.ones((2, 2)), False),
              "mirror": (cell_factors(g[::-1].copy(), size, hrms=1.0), np.array([[1, -1], [-1, 1]]), False),
              "transpose": (cell_factors(g.T.copy(), size[::-1], hrms=1.0), np.ones((2, 2)), True)}
    scale = max(np.abs(f.phi_p).max(), 1e-300)
    for name, (h, sign, swap) in images.items():
        P = h.phi_p[::-1, ::-1] if swap else h.phi_p
        assert np.abs(sign * f.phi_p - P).max() <= 1e-8 * scale, name
        if swap:
            continue  # the Couette factors are along x only; transposed they belong to y
        assert h.phi_fs == pytest.approx(f.phi_fs, rel=1e-11, abs=1e-14), name
        assert h.phi_s == pytest.approx(f.phi_s, rel=1e-11, abs=1e-14), name
        assert abs(h.phi_fp - f.phi_fp) <= 1e-9 * max(1.0, abs(f.phi_fp)), name
    t = images["transpose"][0]
    assert t.phi_fs_tensor[1, 1] == pytest.approx(f.phi_fs_tensor[0, 0], rel=1e-11, abs=1e-14)
    fb = cell_factors(g, size, hrms=1.0, case="B")
    assert fb.phi_s == pytest.approx(-f.phi_s, rel=1e-11, abs=1e-14)
    assert f.phi_s == pytest.approx(f.mean_gap * (f.phi_fp - 1), rel=1e-8, abs=1e-9)


# ---------------------------------------------------------------------- line contact, random valid / invalid input
_PERSSON = {}


def _persson(E_r):
    from meanfield import persson_table

    if E_r not in _PERSSON:
        psd = SelfAffinePSD(q0=2e3, qr=2e4, hurst=0.8, hrms=1e-6, rms_slope=0.5)
        _PERSSON[E_r] = persson_table(psd, E_r=E_r, separations=np.geomspace(0.02, 8.0, 40) * 1e-6)
    return _PERSSON[E_r]


@settings(max_examples=10, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(log_R=st.floats(-3.5, -1.5), log_w=st.floats(1.0, 3.5), log_E=st.sampled_from([6.0, 7.0, 8.0]),
       log_eta=st.floats(-3.0, 1.0), log_v=st.floats(-6.0, 1.0), tau1=st.floats(0.0, 2e7), rough=st.booleans())
def test_line_contact_invariants(log_R, log_w, log_E, log_eta, log_v, tau1, rough):
    # any valid cylinder, load, modulus, viscosity, speed, smooth or on Persson factors: a converged solution
    # keeps mu >= 0 (every part of the upper body's friction is dissipative here), p_fluid >= 0, u > 0, the
    # tangential balance (eq 31) and a fluid load share in [0, 1] -- or the typed NoConvergence, never NaN
    from homog.errors import NoConvergence
    from meanfield import LineContact

    lc = LineContact(radius=10 ** log_R, load=10 ** log_w, E_r=10 ** log_E, eta=10 ** log_eta, tau1=tau1,
                     factors=_persson(10 ** log_E) if rough else None, nodes=101)
    try:
        r = lc.solve(10 ** log_v)
    except NoConvergence as e:
        assert np.isfinite(e.residual) and e.iterations > 0
        return
    assert np.isfinite(r.mu) and r.mu >= 0 and r.balance < 1e-8
    assert np.all(r.p_fluid >= 0) and np.all(r.gap > 0) and np.all(np.isfinite(r.p_cont))
    assert -1e-9 <= r.fluid_load_fraction <= 1 + 1e-9


@FAST
@given(name=st.sampled_from(["radius", "load", "E_r", "eta", "tau1", "nodes"]),
       bad=st.sampled_from([0.0, -1.0, float("nan"), float("inf")]))
def test_invalid_line_contact_input_names_the_parameter(name, bad):
    from meanfield import LineContact

    kw = dict(radius=2.5e-3, load=100.0, E_r=6.67e6, eta=0.1, tau1=1e6, nodes=101)
    if name == "tau1" and bad == 0.0:
        bad = -1.0  # tau1 = 0 is valid (no adhesive friction)
    kw[name] = bad
    with pytest.raises(ValueError, match=name):
        LineContact(**kw)
