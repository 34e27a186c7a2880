"""Persson mean-field factors: gap distribution, effective medium, analytic factor tables."""
import math

import h5py
import numpy as np
import pytest

from homog import SelfAffinePSD
from homog.factors import FactorTable
from homog.reference import flow_factor_asymptotes
from meanfield import LineContact, PerssonFactors, effective_medium, persson_table
from meanfield.gaps import GapModel
from meanfield.persson import PerssonContact

E_R = 6.67e6  # Pa, the paper's reduced modulus


def ref_psd(**kw):
    """The paper's reference spectrum (Sec. 2.4): 6.6 decades, rms slope 2.45."""
    return SelfAffinePSD(**{**dict(q0=2e3, qr=2e5, q1=7.8e9, hurst=0.8, hrms=1e-6), **kw})


def gentle_psd(tripp=1.0):
    """Small rms slope (0.018): far from contact P(u) is the Gaussian of the heights."""
    return SelfAffinePSD(q0=2e3, qr=8e3, q1=1.28e5, hurst=0.8, hrms=1e-6, tripp=tripp)


# ---------------------------------------------------------------------- effective medium: exact limits
def _sample(seed=1, n=7):
    rng = np.random.default_rng(seed)
    u = rng.uniform(0.2, 2.0, n)
    m = rng.uniform(0.0, 1.0, n)
    return u, m / m.sum()


def test_effective_medium_is_exact_for_ridges():
    # gamma -> 0: transverse ridges (n_x = 1) -> harmonic mean and the exact Couette and <u dp/dx> of
    # u = u(x); gamma -> infinity: longitudinal (arithmetic mean).  docs/theory.md §Stripes closed forms; the finite
    # gamma = 1e12 leaves O(1/gamma) = 1e-12
    u, m = _sample()
    ub = m @ u
    harm, arith = 1 / (ub ** 3 * (m @ u ** -3)), (m @ u ** 3) / ub ** 3
    t = effective_medium(u, m, contact=0.0, tripp=1e-12)
    assert t["phi_p_xx"] == pytest.approx(harm, rel=1e-10)
    assert t["phi_p_yy"] == pytest.approx(arith, rel=1e-10)
    ue = (m @ u ** -2) / (m @ u ** -3)
    assert t["couette"] * ub == pytest.approx(ue, rel=1e-10)
    # <u dp/dx> = 6 eta v <(u - u_e)/u^2>  ->  phi_fs = 3 u_mean <1/u - u_e/u^2>
    # (the two terms cancel to ~1/10 of each: the 1e-10 of u_e shows as ~3e-9 here)
    assert t["phi_fs"] == pytest.approx(3 * ub * (m @ (1 / u - ue / u ** 2)), rel=1e-8)
    lg = effective_medium(u, m, contact=0.0, tripp=1e12)
    assert lg["phi_p_xx"] == pytest.approx(arith, rel=1e-10)
    assert lg["couette"] == pytest.approx(1.0, abs=1e-10)  # u_e = u_mean: no shear-flow correction


def test_effective_medium_two_phase_closed_form_and_reciprocity():
    # isotropic 2-D Bruggeman for two phases solves a quadratic exactly
    f, s1, s2 = 0.3, 1.0, 8.0
    u = np.array([s1, s2]) ** (1 / 3)
    m = np.array([f, 1 - f])
    r = effective_medium(u, m, contact=0.0, tripp=1.0)
    a = (2 * f - 1) * (s1 - s2)
    assert r["phi_p_xx"] * r["mean_gap"] ** 3 == pytest.approx((a + math.sqrt(a * a + 4 * s1 * s2)) / 2, rel=1e-12)
    # reciprocity u_e = u_mean phi_fp holds identically in the effective medium (the shear and pressure
    # problems share the inclusion field), for any anisotropy and contact fraction
    u, m = _sample(3)
    for g in (0.2, 1.0, 5.0):
        for c in (0.0, 0.3, 0.49):
            r = effective_medium(u, m * (1 - c), contact=c, tripp=g)
            assert r["couette"] == pytest.approx(r["phi_fp"], abs=1e-12)


@pytest.mark.parametrize("gamma", [1 / 8, 1.0, 8.0])
def test_effective_medium_percolates_at_one_half_in_both_directions(gamma):
    u, m = _sample(5)
    below = effective_medium(u, m * 0.5001, contact=0.4999, tripp=gamma)
    at = effective_medium(u, m * 0.5, contact=0.5, tripp=gamma)
    assert below["phi_p_xx"] > 0 and below["phi_p_yy"] > 0
    assert at["phi_p_xx"] == 0.0 and at["phi_p_yy"] == 0.0
    # at the threshold the inclusions turn round in the host's frame: n_x -> 1/2 for every gamma
    assert below["n_x"] == pytest.approx(0.5, abs=0.02)
    # percolated: no Couette flux through the contact, phi_fs -> 3 u_mean <1/u> (the paper's eq 16)
    assert at["couette"] == 0.0
    assert at["phi_fs"] == pytest.approx(3 * at["mean_gap"] * (m * 0.5) @ (1 / u), rel=1e-12)
    # symmetry: gamma <-> 1/gamma swaps the axes exactly
    sw = effective_medium(u, m * 0.7, contact=0.3, tripp=1 / gamma)
    ok = effective_medium(u, m * 0.7, contact=0.3, tripp=gamma)
    assert sw["phi_p_xx"] == pytest.approx(ok["phi_p_yy"], rel=1e-11)


def test_effective_medium_bad_input():
    with pytest.raises(ValueError, match="sum to"):
        effective_medium([1.0, 2.0], [0.5, 0.4], contact=0.0)
    with pytest.raises(ValueError, match="contact"):
        effective_medium([1.0], [1.0], contact=1.5)
    with pytest.raises(ValueError, match="tripp"):
        effective_medium([1.0], [1.0], contact=0.0, tripp=-1.0)


# ---------------------------------------------------------------------- gap distribution
@pytest.fixture(scope="module")
def ref_gaps():
    pc = PerssonContact(psd=ref_psd(), E_r=E_R, panels_per_decade=12)
    return pc, GapModel(contact=pc)


def test_gap_distribution_normalised_and_consistent_with_contact_mechanics(ref_gaps):
    pc, gm = ref_gaps
    p = np.geomspace(1e1, 1e6, 6)
    ubar, c, below, edges, mass, over = gm.moments(p)
    # probabilities: each strip's mirrored Gaussian is integrated exactly over the bins
    np.testing.assert_allclose(mass.sum(1) + c + below + over, 1.0, atol=1e-13)
    assert np.all(mass >= -1e-17)
    # the delta at u = 0 is Persson's A1/A0, and u(p) is the same integral as PerssonContact's
    np.testing.assert_allclose(c, pc.area_fraction(p), rtol=1e-12)
    # different sub-interval quadrature of W(q) (numerical vs closed form): ~1e-7 at the highest p
    np.testing.assert_allclose(ubar, pc.mean_separation(p), rtol=1e-6)
    d = gm.distribution(1e2)
    # strips carry exact area and volume: <u> = u(p) up to the mirror term, negligible at u > 4 h_rms
    # (measured 2e-5), and to the bin rule O(width^2) = 2e-4 (30 bins per decade)
    assert d.mean() == pytest.approx(d.mean_gap, rel=3e-4)
    u, P = d.density()
    assert np.all(P >= 0) and u[np.argmax(P)] == pytest.approx(d.mean_gap, rel=0.25)


def test_gap_distribution_far_from_contact_is_the_height_gaussian():
    # at tiny load the undeformed surface decides: <1/u> u_mean -> 1 + s^2 + 3 s^4 (Gaussian heights)
    pc = PerssonContact(psd=gentle_psd(), E_r=E_R)
    gm = GapModel(contact=pc)
    u = np.array([8.0, 12.0]) * 1e-6
    p = gm.pressure(u)
    np.testing.assert_allclose(gm.mean_separation(p), u, rtol=1e-7)  # inverse to the 2000-point table
    s = 1e-6 / u
    phi_f = gm.mean_inverse(p) * u
    # next order 15 s^6 (Gaussian moments) = 4e-4 at s = 1/8, plus the bins' O(width^2) ~ 1e-4
    np.testing.assert_allclose(phi_f, 1 + s ** 2 + 3 * s ** 4, atol=6e-4)


def test_gap_cutoff_enters_phi_f_logarithmically(ref_gaps):
    # P(0) > 0 makes <1/u> diverge as ln(1/cutoff): a smaller cutoff raises phi_f, never lowers it
    pc, gm = ref_gaps
    p = [1e5]
    f = [GapModel(contact=pc, gap_cutoff=c).mean_inverse(p)[0] for c in (1e-8, 1e-9, 1e-10, 1e-13, 1e-14, 1e-15)]
    assert np.all(np.diff(f) > 0)
    # below the narrowest strip (h_rms(zeta1-) = 1e-10 m here) P(u) is flat, so equal steps in ln(cutoff)
    # give equal increments, to the bins' O(width^2) ~ 1e-3 relative
    assert gm._sig.min() > 1e-11
    assert (f[5] - f[4]) / (f[4] - f[3]) == pytest.approx(1.0, abs=0.01)


# ---------------------------------------------------------------------- analytic factor tables
@pytest.mark.parametrize("gamma", [1 / 8, 1.0, 8.0])
def test_persson_table_large_separation_asymptotes(gamma):
    # docs/theory.md §Asymptotes (exact to O(s^2)); the next order is O(s^4) with coefficients up to 27
    # (transverse ridges: phi_fs = 3 (s^2 + 9 s^4)); bound 30 s^4 at u/h = 8 and 12
    psd = gentle_psd(gamma)
    t = persson_table(psd, E_r=E_R, separations=np.array([8.0, 12.0]) * 1e-6, shear="emt")
    assert t.D == pytest.approx(1 / (1 + gamma), rel=1e-9)
    a = flow_factor_asymptotes(t.u_over_h, D=t.D)
    s = 1 / t.u_over_h
    for col, key in (("phi_p_xx", "phi_p"), ("phi_p_yy", "phi_p_yy"), ("phi_fp", "phi_fp"), ("phi_fs", "phi_fs"),
                     ("phi_f", "phi_f")):
        assert np.all(np.abs(t.columns[col] - a[key]) <= 30 * s ** 4), col
    # phi_s = (u/h)(phi_fp - 1): its O(s^3) remainder, same bound
    assert np.all(np.abs(t.phi_s - a["phi_s"]) <= 30 * s ** 3)
    # the paper's eq 20 carries an O(u_c/u) offset: |phi_fp - asymptote| <= u_c/u + 30 s^4
    tp = persson_table(psd, E_r=E_R, separations=np.array([8.0, 12.0]) * 1e-6)
    uc = tp.params["percolation_gap"]
    assert np.all(np.abs(tp.phi_fp - a["phi_fp"]) <= uc / tp.mean_gap + 30 * s ** 4)


def test_persson_table_interface_and_storage(tmp_path):
    psd = ref_psd(tripp=8.0)
    u = np.geomspace(0.05, 8, 40) * 1e-6
    t = persson_table(psd, E_r=E_R, separations=u)
    assert isinstance(t, FactorTable)
    for k in ("p_cont", "area_fraction", "phi_p_xx", "phi_s", "phi_f", "phi_fs", "phi_fp"):
        col = getattr(t, k)
        assert col.shape == u.shape and np.all(np.isfinite(col)), k
    np.testing.assert_allclose(t.mean_gap, u, rtol=1e-6)  # p(u) then u(p): the inverse's accuracy
    assert np.all(np.diff(t.p_cont) < 0)  # monotone: more separation, less pressure
    with h5py.File(tmp_path / "t.h5", "w") as f:
        t.to_hdf5(f.create_group("persson"))
    with h5py.File(tmp_path / "t.h5", "r") as f:
        back = FactorTable.from_hdf5(f["persson"])
    np.testing.assert_array_equal(back.phi_fs, t.phi_fs)
    assert back.params["kind"] == "persson"
    # the macroscale solver takes it like a numerical table: never NaN outside the table
    out = t.interpolate(np.array([1e-9, 3e-7, 5e-5]))
    assert all(np.all(np.isfinite(v)) for k, v in out.items() if k != "p_cont")


def test_case_b_flips_the_shear_terms_only():
    psd = ref_psd(tripp=1 / 8)
    u = np.array([0.5, 2.0]) * 1e-6
    a, b = (persson_table(psd, E_r=E_R, separations=u, case=c) for c in ("A", "B"))
    np.testing.assert_array_equal(b.phi_s, -a.phi_s)
    np.testing.assert_array_equal(b.phi_fs, -a.phi_fs)
    for k in ("phi_p_xx", "phi_f", "phi_fp", "p_cont"):
        np.testing.assert_array_equal(getattr(b, k), getattr(a, k))


def test_phi_f_is_independent_of_the_tripp_number_and_eq19_is_continuous():
    # Persson theory sees only the angular-averaged spectrum (the paper's Fig. 6d remark): phi_f, p_cont and
    # A/A0 are identical for every gamma of the angular construction
    u = np.geomspace(0.05, 6, 30) * 1e-6
    ts = {g: persson_table(ref_psd(tripp=g), E_r=E_R, separations=u) for g in (1 / 8, 1.0, 8.0)}
    for k in ("phi_f", "p_cont", "area_fraction"):
        np.testing.assert_allclose(getattr(ts[1 / 8], k), getattr(ts[8.0], k), rtol=1e-12)
    # phi_fp and phi_p rise with gamma, phi_fs falls (Sec. 2.4)
    assert np.all(ts[1 / 8].phi_p_xx <= ts[1.0].phi_p_xx) and np.all(ts[1.0].phi_p_xx <= ts[8.0].phi_p_xx)
    assert np.all(ts[1 / 8].phi_fp <= ts[1.0].phi_fp + 1e-15) and np.all(ts[1.0].phi_fp <= ts[8.0].phi_fp + 1e-15)
    assert np.all(ts[1 / 8].phi_fs >= ts[8.0].phi_fs)
    # eq 19 is continuous at u_c and equals 3 u <1/u> = 3 phi_f below it
    pf = PerssonFactors(psd=ref_psd(), E_r=E_R)
    uc = pf.percolation_gap
    t = pf.table(np.array([0.5, 0.999999, 1.000001]) * uc)
    assert t.phi_fs[0] == pytest.approx(3 * t.phi_f[0], rel=1e-12)
    assert t.phi_fs[2] == pytest.approx(t.phi_fs[1], rel=1e-4)
    assert t.phi_fp[0] == 0.0 and t.phi_p_xx[0] == 0.0


def test_persson_table_bad_input():
    with pytest.raises(ValueError, match="separations"):
        persson_table(ref_psd(), E_r=E_R, separations=[-1e-6])
    # found by fuzzing: numpy's conversion message, and a gap beyond the contact reported as a bad "pressure"
    with pytest.raises(ValueError, match="separations = 'x'"):
        persson_table(ref_psd(), E_r=E_R, separations="x")
    with pytest.raises(ValueError, match=r"separations\[1\] = 1.0 m is beyond the contact"):
        persson_table(ref_psd(), E_r=E_R, separations=[1e-6, 1.0])
    with pytest.raises(ValueError, match="shear"):
        persson_table(ref_psd(), E_r=E_R, separations=[1e-6], shear="magic")
    with pytest.raises(ValueError, match="E_r"):
        persson_table(ref_psd(), E_r=0.0, separations=[1e-6])
    with pytest.raises(ValueError, match="gap_cutoff"):
        persson_table(ref_psd(), E_r=E_R, separations=[1e-6], gap_cutoff=2e-6)
    with pytest.raises(ValueError, match="psd"):
        persson_table("not a psd", E_r=E_R, separations=[1e-6])


def test_line_contact_runs_on_the_analytic_table():
    # the same macroscale solver takes either table (paper Fig. 1 cylinder, one speed)
    psd = ref_psd(tripp=8.0)
    t = persson_table(psd, E_r=E_R, separations=np.geomspace(0.05, 8, 60) * 1e-6)
    lc = LineContact(radius=2.5e-3, load=100.0, E_r=E_R, eta=0.1, factors=t, tau1=1e6)
    r = lc.solve(0.1)
    assert r.mu > 0 and np.isfinite(r.mu)
    assert r.h_min > 0
    assert r.balance < 1e-8  # eq 31 holds with the analytic factors too


# ---------------------------------------------------------------------- the paper's Figs. 5-8, in trend
def test_paper_figs_5_to_8_trends():
    from studies import persson_factors as S

    uh = np.array([0.1, 0.3, 1.0, 2.0])
    T = {k: S.compute(k, u_over_h=uh) for k in S.FAMILIES}
    ref = T["reference"]
    # Fig. 5a: phi_p(u/h_rms) does not depend on h_rms, q0, q1 ("all curves superpose"); h_rms scaling is
    # exact in linear elasticity apart from the fixed 1 nm cutoff; q0, q1 move it by < 1 % (measured 0.6 %)
    for k in ("hrms_0.1um", "hrms_10um", "q0_x10", "q1_div10"):
        np.testing.assert_allclose(T[k].phi_p_xx, ref.phi_p_xx, rtol=0.02, atol=2e-3)
    # Fig. 5b: phi_p vanishes at smaller u/h_rms when H decreases -> at small u, phi_p(H) falls with H
    assert ref.phi_p_xx[0] < T["H_0.6"].phi_p_xx[0] < T["H_0.4"].phi_p_xx[0]
    # Fig. 5c / 8b: phi_p and phi_fp rise with gamma
    order = ("tripp_0.125", "tripp_0.333", "reference", "tripp_3", "tripp_8")
    for col in ("phi_p_xx", "phi_fp"):
        v = np.array([getattr(T[k], col) for k in order])
        assert np.all(np.diff(v, axis=0) >= -1e-15), col
    # Fig. 6a: phi_f grows with h_rms (heights scaled at a fixed physical cutoff); q0 does not matter
    assert np.all(T["hrms_0.1um"].phi_f < ref.phi_f) and np.all(ref.phi_f < T["hrms_10um"].phi_f)
    np.testing.assert_allclose(T["q0_x10"].phi_f, ref.phi_f, rtol=0.02)
    # Fig. 6b: phi_f grows with q1
    assert np.all(T["q1_div10"].phi_f < ref.phi_f)
    # Fig. 6c: phi_f and phi_fs fall as H decreases (rim area shrinks)
    for col in ("phi_f", "phi_fs"):
        assert np.all(getattr(T["H_0.4"], col) < getattr(T["H_0.6"], col)), col
        assert np.all(getattr(T["H_0.6"], col) < getattr(ref, col)), col
    # Fig. 6d: phi_f independent of gamma; phi_fs ~ D at large separation
    np.testing.assert_allclose(T["tripp_8"].phi_f, T["tripp_0.125"].phi_f, rtol=1e-12)
    assert T["tripp_0.125"].phi_fs[-1] / T["tripp_8"].phi_fs[-1] == pytest.approx(8.0, rel=0.1)  # D ratio


def test_tabulated_spectrum_reproduces_the_model_and_reads_a_map():
    import math

    from homog import TabulatedPSD, generate_surface

    psd = SelfAffinePSD(q0=2e3, qr=3.3e4, q1=2e6, hurst=0.8, hrms=1e-6)
    q = np.unique(np.concatenate([np.geomspace(psd.q0, psd.q1, 200), [psd.qr]]))
    t = TabulatedPSD(q, psd.angular_average(q), D=0.5)
    # a power law between samples that include the kink: the interpolant is the model, moments exact
    for n in (0, 2, 4):
        assert t.moment(n) == pytest.approx(psd.moment(n), rel=1e-12)
    u = np.geomspace(0.05, 6, 30) * psd.hrms
    a = persson_table(psd, E_r=6.67e6, separations=u)
    b = persson_table(t, E_r=6.67e6, separations=u)
    for k in ("p_cont", "area_fraction", "phi_p_xx", "phi_s", "phi_f", "phi_fs", "phi_fp"):
        # only the wavenumber panels differ (not split at qr): measured <= 5.8e-4 of each column's scale
        assert np.abs(b.columns[k] - a.columns[k]).max() <= 2e-3 * np.abs(a.columns[k]).max(), k
    # a height map's own periodogram and anisotropy
    small = SelfAffinePSD(q0=2e3, qr=6e3, q1=2e5, hurst=0.8, hrms=1e-6, tripp=3.0)
    L = 2 * math.pi / small.q0
    s = generate_surface(small, (256, 256), (L, L), seed=4)
    m = TabulatedPSD.from_surface(s, bins=40)
    assert m.D == s.D()
    assert m.hrms == pytest.approx(s.hrms(), rel=1e-12)  # rescaled to the map's own h_rms
    # the rms slope then follows from the shape of the binned periodogram: measured +5.1 % at 256^2, +3.2 % at
    # 512^2 (the binning error shrinks with the grid)
    assert m.rms_slope == pytest.approx(s.rms_slope(), rel=0.08)
    tab = persson_table(m, E_r=6.67e6, separations=np.geomspace(0.2, 4, 8) * s.hrms())
    assert np.all(np.isfinite(tab.phi_p_xx)) and np.all(np.diff(tab.p_cont) < 0)
    with pytest.raises(ValueError, match="ascending"):
        TabulatedPSD([2.0, 1.0], [1.0, 1.0])
    with pytest.raises(ValueError, match="C must be"):
        TabulatedPSD([1.0, 2.0], [1.0, 0.0])
    with pytest.raises(ValueError, match="D"):
        TabulatedPSD([1.0, 2.0], [1.0, 1.0], D=1.0)
