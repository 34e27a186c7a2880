import math

import numpy as np
import pytest

from homog import NoConvergence, SelfAffinePSD, generate_surface
from homog import reference as R
from homog.contact import ContactSolver, load_path, load_path_table, solve_contact
from homog.topology import periodic_label


def sinusoid(n, lam=1.0, delta=1e-2):
    x = (np.arange(n) + 0.5) / n * lam - lam / 2  # cell centres, symmetric about the peak at x = 0
    return x, delta * np.cos(2 * np.pi * x / lam)[:, None] * np.ones((1, 2)), (lam, 2 * lam / n)


def test_westergaard_pressure_converges_first_order():
    # measured rms pressure error / p_mean at p_mean = p*/2 (a = lam/4 on a cell face):
    #   n = 64: 5.66e-3, 128: 2.79e-3, 256: 1.39e-3, 512: 6.92e-4, 1024: 3.45e-4  -> order 1.0
    errs = []
    for n in (128, 256):
        x, h, size = sinusoid(n)
        ps = R.westergaard_pstar(E_r=1.0, delta=1e-2, wavelength=1.0)
        r = solve_contact(h, size, E_r=1.0, pressure=0.5 * ps)
        exact = R.westergaard_pressure(x, 0.5 * ps, E_r=1.0, delta=1e-2, wavelength=1.0)
        errs.append(np.sqrt(np.mean((r.pressure[:, 0] - exact) ** 2)) / (0.5 * ps))
        assert r.area_fraction == pytest.approx(0.5, abs=1e-12)  # contact edge on a cell face: exact count
    assert errs[0] < 3.2e-3 and errs[1] < 1.6e-3  # 15 % above the measured values
    assert math.log2(errs[0] / errs[1]) == pytest.approx(1.0, abs=0.1)


@pytest.mark.parametrize("frac", [0.05, 0.3, 0.8])
def test_westergaard_area_within_a_cell(frac):
    n = 256
    x, h, size = sinusoid(n)
    ps = R.westergaard_pstar(E_r=2.0, delta=1e-2, wavelength=1.0)
    r = solve_contact(h, size, E_r=2.0, pressure=frac * ps)
    exact = R.westergaard_area_fraction(frac * ps, E_r=2.0, delta=1e-2, wavelength=1.0)
    assert abs(r.area_fraction - exact) <= 2.0 / n + 1e-12  # each of the two contact edges within one cell
    assert r.clusters == 1  # one strip, periodic in y


def test_full_contact_is_exact():
    x, h, size = sinusoid(64)
    ps = R.westergaard_pstar(E_r=1.0, delta=1e-2, wavelength=1.0)
    r = solve_contact(h, size, E_r=1.0, pressure=1.2 * ps)
    assert r.area_fraction == 1.0 and r.mean_gap == 0.0 and r.iterations == 0
    np.testing.assert_allclose(r.pressure, R.full_contact_pressure(h, size, E_r=1.0, p_mean=1.2 * ps),
                               rtol=0, atol=1e-12 * ps)
    np.testing.assert_allclose(r.pressure[:, 0], 1.2 * ps + ps * np.cos(2 * np.pi * x), atol=1e-12 * ps)


def test_jgh_bisinusoid_small_load_is_hertz_and_full_contact_threshold():
    n, lam, D = 512, 1.0, 1e-2
    x = np.arange(n) / n * lam
    h = D * np.cos(2 * np.pi * x)[:, None] * np.cos(2 * np.pi * x)[None, :]
    pstar = R.jgh_pstar(E_r=1.0, delta=D, wavelength=lam)
    P = 1e-3 * pstar
    r = solve_contact(h, (lam, lam), E_r=1.0, pressure=P)
    hertz = R.jgh_hertz_area_fraction(P, E_r=1.0, delta=D, wavelength=lam)
    a_cells = math.sqrt(hertz / (2 * math.pi)) * n
    # lattice area error ~ perimeter x half a cell: 2 dx / a (here ~8 %; measured 1.1 %)
    assert r.area_fraction == pytest.approx(hertz, rel=2.0 / a_cells)
    assert r.clusters == 2
    full = R.full_contact_pressure(h, (lam, lam), E_r=1.0, p_mean=pstar)
    assert full.min() == pytest.approx(0.0, abs=1e-12 * pstar)  # p* is exactly the threshold

def test_jgh_bisinusoid_near_complete_contact_asymptote():
    # 1 - A/A0 -> (3 / 2 pi)(1 - p/p*) as p -> p* (reference.jgh_near_complete_area_fraction).  Measured at
    # 512^2, ratio of the free areas: 1.068 / 1.028 / 1.005 / 0.997 at p/p* = 0.8 / 0.9 / 0.95 / 0.98 -- the next
    # order ~0.3 (1 - p/p*); tolerance 0.4 (1 - p/p*) plus 1 % for the staircase of gaps >= 20 cells in radius
    n, lam, D = 512, 1.0, 1e-2
    x = np.arange(n) / n * lam
    h = D * np.cos(2 * np.pi * x)[:, None] * np.cos(2 * np.pi * x)[None, :]
    pstar = R.jgh_pstar(E_r=1.0, delta=D, wavelength=lam)
    dev = []
    for f in (0.8, 0.9, 0.95, 0.98):
        r = solve_contact(h, (lam, lam), E_r=1.0, pressure=f * pstar)
        exact = R.jgh_near_complete_area_fraction(f * pstar, E_r=1.0, delta=D, wavelength=lam)
        ratio = (1 - r.area_fraction) / (1 - exact)
        assert abs(ratio - 1) <= 0.4 * (1 - f) + 0.01, (f, ratio)
        assert r.clusters == 1  # one percolating contact with two gaps per cell
        dev.append(abs(ratio - 1))
    assert dev[0] > dev[1] > dev[2]  # approaches the asymptote as p -> p*



@pytest.fixture(scope="module")
def rough():
    psd = SelfAffinePSD(q0=2 * math.pi * 2, qr=2 * math.pi * 4, q1=2 * math.pi * 32, hurst=0.8, hrms=1e-2)
    return generate_surface(psd, (128, 128), (1.0, 1.0), seed=3)


def test_load_and_displacement_control_agree(rough):
    P = 0.05 * rough.psd.rms_slope
    a = solve_contact(rough, E_r=1.0, pressure=P)
    b = solve_contact(rough, E_r=1.0, separation=a.mean_gap)
    # both at tol 1e-10 h_rms: the same active set, fields equal to ~tol / (dp/du) relative
    assert np.array_equal(a.contact, b.contact)
    assert b.mean_pressure == pytest.approx(P, rel=1e-6)
    assert np.all(a.gap >= 0) and np.all(a.pressure >= 0) and np.all(a.gap[a.contact] == 0)


def test_energy_identity_dU_du_is_minus_p(rough):
    # envelope theorem for the discrete problem: U(u_mean) = <p w>/2 has dU/du_mean = -p_mean exactly;
    # central difference with step 1e-3 u: O(step^2) ~ 1e-6 relative, active-set jumps included
    u0 = solve_contact(rough, E_r=1.0, pressure=0.05 * rough.psd.rms_slope).mean_gap
    du = 1e-3 * u0
    U = []
    for u in (u0 - du, u0 + du):
        r = solve_contact(rough, E_r=1.0, separation=u)
        U.append(0.5 * np.mean(r.pressure * r.displacement))
    p0 = solve_contact(rough, E_r=1.0, separation=u0).mean_pressure
    assert -(U[1] - U[0]) / (2 * du) == pytest.approx(p0, rel=1e-3)


def test_load_path_warm_start_and_table(rough):
    ps = np.geomspace(1e-3, 0.3, 6) * rough.psd.rms_slope
    rs = list(load_path(rough, E_r=1.0, pressures=ps))
    cold = [solve_contact(rough, E_r=1.0, pressure=p) for p in ps]
    for w, c in zip(rs, cold):
        assert np.array_equal(w.contact, c.contact)
        assert w.mean_gap == pytest.approx(c.mean_gap, rel=1e-8)
    assert sum(r.iterations for r in rs[1:]) < sum(r.iterations for r in cold[1:])
    tab = load_path_table(rough, E_r=1.0, pressures=ps)
    assert np.all(np.diff(tab["mean_gap"]) < 0) and np.all(np.diff(tab["area_fraction"]) > 0)


def test_small_load_area_law():
    # kappa = A/A0 E_r sqrt(m2) / p.  Published BEM band 1.7 - 2.3 (docs/theory.md §Area law); the lattice over-counts
    # the area by ~perimeter x dx/2, measured here kappa = 2.43 / 2.33 at p/(E sqrt(m2)) = 0.01 / 0.03 with
    # 8 cells per shortest wavelength, falling on refinement -> accept [1.7, 2.5]
    psd = SelfAffinePSD(q0=2 * math.pi, qr=2 * math.pi * 8, q1=2 * math.pi * 64, hurst=0.8, hrms=1e-2)
    s = generate_surface(psd, (512, 512), (1.0, 1.0), seed=3)
    slope = s.rms_slope()
    r = solve_contact(s, E_r=1.0, pressure=0.03 * slope)
    kappa = r.area_fraction / 0.03
    assert 1.7 <= kappa <= 2.5
    assert r.clusters > 100  # the linear law is a many-contact law
    # mean gap falls monotonically with load and stays below the highest peak (finite cell: at the
    # lowest loads u_mean saturates near max(h), so the exponential tail needs a larger roll-off cell)
    u = [solve_contact(s, E_r=1.0, pressure=f * slope).mean_gap for f in (1e-4, 1e-3, 1e-2)]
    assert u[0] > u[1] > u[2] > 0 and u[0] < s.heights.max() - s.heights.mean()


@pytest.mark.parametrize("shape, size", [((65, 33), (1.0, 0.5)), ((48, 96), (0.5, 1.0)), ((63, 63), (1.0, 1.0))])
def test_odd_and_rectangular_grids(shape, size):
    psd = SelfAffinePSD(q0=2 * math.pi * 2, qr=2 * math.pi * 4, q1=2 * math.pi * 14, hurst=0.8, hrms=1e-2)
    s = generate_surface(psd, shape, size, seed=1)
    a = solve_contact(s, E_r=1.0, pressure=0.05 * psd.rms_slope)
    b = solve_contact(s, E_r=1.0, separation=a.mean_gap)
    assert a.residual <= 1e-10 and b.residual <= 1e-10  # the default tolerance
    assert np.array_equal(a.contact, b.contact)


def test_bad_input_and_no_convergence(rough):
    with pytest.raises(ValueError, match="E_r"):
        solve_contact(rough, E_r=-1.0, pressure=1.0)
    with pytest.raises(ValueError, match="pressure"):
        solve_contact(rough, E_r=1.0, pressure=0.0)
    with pytest.raises(ValueError, match="separation"):
        solve_contact(rough, E_r=1.0, separation=-1e-3)
    with pytest.raises(ValueError, match="exactly one"):
        solve_contact(rough, E_r=1.0)
    with pytest.raises(ValueError, match="heights"):
        solve_contact(np.full((8, 8), np.nan), (1.0, 1.0), E_r=1.0, pressure=1.0)
    with pytest.raises(ValueError, match="size"):
        solve_contact(np.zeros((8, 8)) + np.eye(8), None, E_r=1.0, pressure=1.0)
    with pytest.raises(ValueError, match="pressures = 0.01"):  # a scalar path: TypeError at the first step before
        load_path(rough, E_r=1.0, pressures=0.01)
    with pytest.raises(NoConvergence) as e:
        ContactSolver(rough.heights, rough.size, E_r=1.0, max_iter=3).solve(pressure=0.01)
    assert e.value.iterations == 3 and len(e.value.history) == 3 and e.value.residual > 0


def test_periodic_labelling_merges_across_edges():
    m = np.zeros((6, 6), bool)
    m[0, 2] = m[5, 2] = True      # touch across the x boundary
    m[3, 0] = m[3, 5] = True      # touch across the y boundary
    m[2, 2] = True                # isolated
    _, n = periodic_label(m)
    assert n == 3


def test_against_tamaas_same_surface(rough):
    tm = pytest.importorskip("tamaas")
    P = 0.05 * rough.psd.rms_slope
    ours = solve_contact(rough, E_r=1.0, pressure=P, tol=1e-12)
    model = tm.ModelFactory.createModel(tm.model_type.basic_2d, list(rough.size), list(rough.shape))
    model.E, model.nu = 1.0, 0.0
    tm.PolonskyKeerRey(model, np.ascontiguousarray(rough.heights), 1e-12).solve(P)
    p = np.array(model.traction).reshape(rough.shape)
    w = np.array(model.displacement).reshape(rough.shape)
    g = w - rough.heights
    g -= g[p > 0].mean()
    # both converged to 1e-12: same contact set, mean gap to the solvers' tolerance (issue: <= 1e-6)
    assert (p > 0).mean() == pytest.approx(ours.area_fraction, rel=1e-6)
    assert g.mean() == pytest.approx(ours.mean_gap, rel=1e-6)


@pytest.mark.slow
def test_exponential_pressure_separation_law_at_large_gap():
    # p ~ exp(-alpha u/h_rms) for u >~ 3 h_rms when the roll-off holds many asperities (qr L / 2 pi = 64).
    # measured local alpha = -dln p / d(u/h_rms) on this surface: 3.13, 3.37, 3.34 for u/h in [3.0, 4.0]
    # (it falls to 2.2 by u = 1.2 h_rms, the known departure at small separations); bound: spread < 10 %
    psd = SelfAffinePSD(q0=2 * math.pi, qr=2 * math.pi * 64, q1=2 * math.pi * 256, hurst=0.8, hrms=1e-2)
    s = generate_surface(psd, (1024, 1024), (1.0, 1.0), seed=3)
    ps = np.geomspace(1e-5, 3e-2, 8)[:4] * s.rms_slope()
    u = np.array([r.mean_gap for r in load_path(s, E_r=1.0, pressures=ps)]) / s.hrms()
    alpha = -np.diff(np.log(ps)) / np.diff(u)
    assert u[-1] > 2.9 and np.all(alpha > 0)
    assert alpha.max() / alpha.min() < 1.10


@pytest.mark.parametrize("seed", [393, 1, 8])
def test_one_or_few_contact_cells(seed):
    # found by hypothesis: with a single contact cell the shifted gap on the contact set is exactly zero and
    # the CG curvature vanishes; the solver must still converge (local-stiffness step, then CG)
    psd = SelfAffinePSD(q0=2 * math.pi * 2, qr=2 * math.pi * 4, q1=2 * math.pi * 12, hurst=0.7, hrms=1e-2)
    s = generate_surface(psd, (40, 40), (1.0, 1.0), seed=seed)
    for p in (1e-5, 1e-4):
        r = solve_contact(s, E_r=1.0, pressure=p)
        assert 1 <= r.area_fraction * 1600 <= 6 and r.residual <= 1e-10
        assert r.mean_pressure == pytest.approx(p, rel=1e-12)


@pytest.mark.parametrize("control", ["pressure", "separation"])
def test_preconditioned_cg_converges_to_the_same_contact(rough, control):
    # the preconditioner changes the path, not the fixed point: same active set, fields to ~tol / (dp/du)
    P = 0.15 * rough.psd.rms_slope  # heavy load (A/A0 ~ 0.4), where plain CG needs the most iterations
    plain = ContactSolver(rough.heights, rough.size, E_r=1.0, precondition=False)
    pre = ContactSolver(rough.heights, rough.size, E_r=1.0)
    assert pre.precondition  # the default
    ref = plain.solve(pressure=P)
    kw = dict(pressure=P) if control == "pressure" else dict(separation=ref.mean_gap)
    a, b = plain.solve(**kw), pre.solve(**kw)
    assert np.array_equal(a.contact, b.contact)
    assert b.mean_gap == pytest.approx(a.mean_gap, rel=1e-8) and b.mean_pressure == pytest.approx(a.mean_pressure,
                                                                                                 rel=1e-6)
    np.testing.assert_allclose(b.pressure, a.pressure, atol=1e-6 * a.pressure.max())
    with pytest.raises(ValueError, match="precondition"):
        ContactSolver(rough.heights, rough.size, E_r=1.0, precondition="yes")


def test_preconditioned_cg_near_complete_contact_falls_back_and_converges(rough):
    # at 0.95 of the complete-contact load one cell stays open; under the preconditioned step it toggled between
    # clipped and overlapping (residual stuck at 6e-4, measured); the solve then goes on without the
    # preconditioner and must reach the same contact as plain PK
    plain = ContactSolver(rough.heights, rough.size, E_r=1.0, precondition=False)
    pre = ContactSolver(rough.heights, rough.size, E_r=1.0)
    P = 0.95 * -plain.full_contact_pressure(0.0).min()
    a, b = plain.solve(pressure=P), pre.solve(pressure=P)
    assert 0 < (~a.contact).sum() < 10  # a few open cells: the corner in question
    assert np.array_equal(a.contact, b.contact) and b.residual <= pre.tol
    np.testing.assert_allclose(b.pressure, a.pressure, atol=1e-6 * a.pressure.max())


@pytest.mark.parametrize("seed, shape", [(3, (2, 4)), (6, (2, 4)), (3, (3, 4)), (5, (3, 4))])
def test_displacement_control_next_to_complete_contact_on_tiny_grids(seed, shape):
    # a mean gap of 1e-3 h_rms on grids of 8-12 cells: the iterate can cover the whole grid, where the gap is
    # the constant u_mean, which K (no q = 0 mode) and the preconditioner annihilate.  That raised NoConvergence
    # ("non-positive curvature") in 14 of 36 such cases (seeds 0-11 on 2x4, 3x5, 4x4); a ratio test now steps to
    # the first cell that leaves contact.  Checked against the exact discrete solution (every contact set
    # enumerated): the pressure agrees to 1e-8 of its max, the tolerance on the gap (1e-10 h_rms) amplified by the
    # stiffness of a nearly closed contact (measured: 1.2e-10 to 4.0e-10; three of the four failed before)
    rng = np.random.default_rng(seed)
    h = rng.standard_normal(shape)
    h *= 1e-6 / h.std()
    size, E_r, ubar = (1.9, 2.9), 1e7, 1e-9
    r = solve_contact(h, size, E_r=E_r, separation=ubar)
    assert r.residual <= 1e-10 and r.area_fraction < 1.0
    assert r.mean_gap == pytest.approx(ubar, abs=1e-10 * 1e-6)
    exact = R.enumerated_contact(h, size, E_r=E_r, separation=ubar)
    with pytest.raises(ValueError, match="at most 16"):  # 2^n contact sets: tiny grids only
        R.enumerated_contact(np.zeros((5, 4)) + np.eye(5, 4), size, E_r=E_r, separation=ubar)
    np.testing.assert_array_equal(r.pressure > 0, exact > 0)
    assert np.abs(r.pressure - exact).max() <= 1e-8 * exact.max()


def test_iteration_kernels_leave_the_solution_as_it_was():
    # the kernel-timing entry point the contact benchmark calls: it runs the solver's own passes on copies, so
    # timing them must not change the converged result nor the next solve of the same solver
    from homog.contact import ContactSolver, iteration_kernels

    psd = SelfAffinePSD(q0=2 * math.pi * 2, qr=2 * math.pi * 4, q1=2 * math.pi * 14, hurst=0.8, hrms=1e-2)
    s = generate_surface(psd, (64, 64), (1.0, 1.0), seed=1)
    solver = ContactSolver(s.heights, s.size, E_r=1.0)
    r = solver.solve(pressure=0.05 * psd.rms_slope)
    before = (r.pressure.copy(), r.displacement.copy())
    parts = iteration_kernels(solver, r)
    for _ in range(3):
        parts["elementwise"]()
        parts["transform"]()
    assert np.array_equal(r.pressure, before[0]) and np.array_equal(r.displacement, before[1])
    again = solver.solve(pressure=0.05 * psd.rms_slope)
    assert np.array_equal(again.contact, r.contact) and again.mean_gap == pytest.approx(r.mean_gap, rel=1e-12)
    with pytest.raises(ValueError, match="result must be a ContactResult"):
        iteration_kernels(ContactSolver(s.heights[:32], (0.5, 1.0), E_r=1.0), r)
