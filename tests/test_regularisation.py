"""The rim's regularisation as a physical input of the line contact (issue 21, items 1 and 3): the wall shear
stress bounded by a boundary film u_b or by shear-stress continuity u_tau = eta v / tau1, evaluated on the factor
table's cutoff grid at every node and speed."""
import numpy as np
import pytest

from homog import SelfAffinePSD
from meanfield import LineContact, persson_table

CYL = dict(radius=2.5e-3, load=200.0, E_r=6.67e6, eta=0.1, tau1=5e6)  # the paper's Fig. 1 cylinder


@pytest.fixture(scope="module")
def table():
    # Fig. 1's gamma = 1 surface on Persson factors, with the default cutoff grid 1e-4 .. 1e-1 h_rms (1 nm - 1 um)
    psd = SelfAffinePSD(q0=2e3, qr=2e4, hurst=0.8, hrms=1e-5, rms_slope=1.5)
    u = np.concatenate([np.geomspace(0.02, 0.5, 20, endpoint=False), np.linspace(0.5, 6.0, 25)])
    return persson_table(psd, E_r=CYL["E_r"], separations=u * psd.hrms)


def test_shear_continuity_ends_the_rim_where_the_newtonian_stress_reaches_tau1(table):
    sp = np.array([1e-3, 1.0])
    c = LineContact(**CYL, factors=table, nodes=101, regularisation="shear-continuity").stribeck(sp)
    cut = [r.info["rim_cutoff"] for r in c["results"]]
    # u_tau = eta v / tau1: 2e-11 m at 1e-3 m/s, below the 1 nm boundary-film floor; 2e-8 m at 1 m/s
    assert cut[0] == 1e-9 and cut[1] == pytest.approx(0.1 * 1.0 / 5e6, rel=1e-15)
    assert c["results"][1].info["table_range"]["rim_cutoff_ratio"] == pytest.approx(20.0, rel=1e-9)  # 20 nm / 1 nm


def test_the_boundary_film_moves_the_couette_friction_the_way_physics_says(table):
    # a thinner boundary film leaves more of the rim to the fluid, whose stress eta v / u grows as u -> 0: the
    # Couette part grows as u_b falls, and the area that carries tau1 shrinks.  Measured at 1 m/s on 101 nodes:
    # Couette 0.620 / 0.294 / 0.134 and adhesive 0.228 / 0.290 / 0.552 for u_b = 1 / 10 / 100 nm (mu 0.869 /
    # 0.605 / 0.707: mu is not monotone in u_b -- physics the user must supply, docs/theory.md)
    mu = {}
    for ub in (1e-9, 1e-8, 1e-7):
        r = LineContact(**CYL, factors=table, nodes=101, regularisation=ub).solve(1.0)
        assert r.info["rim_cutoff"] == ub
        mu[ub] = (r.parts["couette"], r.parts["adhesive"])
    (c1, a1), (c2, a2), (c3, a3) = mu[1e-9], mu[1e-8], mu[1e-7]
    assert c1 > 1.5 * c2 > 1.5 ** 2 * c3, mu  # measured factors 2.1 and 2.2 per decade
    assert a1 < a2 < a3, mu  # the rim below u_b carries tau1


def test_regularisation_input_is_checked(table):
    psd = SelfAffinePSD(q0=2e3, qr=2e4, hurst=0.8, hrms=1e-5, rms_slope=1.5)
    bare = persson_table(psd, E_r=CYL["E_r"], separations=np.linspace(0.5, 6.0, 12) * psd.hrms, gap_cutoffs=[])
    with pytest.raises(ValueError, match="cutoff grid"):
        LineContact(**CYL, factors=bare, regularisation="shear-continuity")
    with pytest.raises(ValueError, match="rim_stress"):
        LineContact(**CYL, factors=table, rim_stress=0.0)
    with pytest.raises(ValueError, match="regularisation"):
        LineContact(**CYL, factors=table, regularisation="eyring")
    with pytest.raises(ValueError, match="regularisation"):
        LineContact(**CYL, factors=table, regularisation=-1e-9)
    with pytest.raises(ValueError, match="boundary_film"):
        LineContact(**CYL, factors=table, regularisation="shear-continuity", boundary_film=0.0)


def test_the_default_is_shear_continuity_where_the_source_can_serve_it(table):
    # the physical default (docs/theory.md, §Regularisation of the rim): tau(u) = min(eta v / max(u, u_b), tau_L)
    # on a table with a cutoff grid, the cutoff u_c = max(eta v / tau_L, u_b); a source without a grid has only its
    # own cutoff ("table").  u_tau = eta v / tau_L is exact arithmetic: rel 1e-15 is round-off.
    r = LineContact(**CYL, factors=table, nodes=101).solve(1.0)
    assert r.info["regularisation"] == "shear-continuity"
    assert r.info["rim_cutoff"] == pytest.approx(0.1 * 1.0 / 5e6, rel=1e-15)
    lc10 = LineContact(**CYL, factors=table, nodes=101, rim_stress=50e6)  # tau_L = 10 tau1
    r10 = lc10.solve(1.0)
    assert r10.info["rim_cutoff"] == pytest.approx(0.1 * 1.0 / 50e6, rel=1e-15)
    # a stronger bound ends the rim at a thinner gap, where the film's stress eta v / u_c is higher: the Couette
    # part grows (measured 0.665 against 0.342 at 1 m/s, 101 nodes; 1.5 asks for the trend only), and only the
    # real contact carries tau1 under both: the friction does not feed back into the solve, so the adhesive
    # parts are the same numbers (round-off)
    assert r10.parts["couette"] > 1.5 * r.parts["couette"], (r10.parts, r.parts)
    assert r10.parts["adhesive"] == pytest.approx(r.parts["adhesive"], rel=1e-12)
    # the energy balance (power = dissipation from the fields, docs/theory.md, §Energy balance) holds with the
    # rim's stress law as without it (measured -1.2e-3 / -1.7e-3 on 101 nodes: the mesh's order-2 error, which
    # tests/test_energy_balance.py shows falling with the mesh; 5e-3 bounds it)
    from meanfield.linefriction import film_dissipation
    assert film_dissipation(lc10, r10)["total"] / (r10.mu * CYL["load"] * 1.0) == pytest.approx(1.0, abs=5e-3)
    # in the boundary regime the rim is thinner than u_b (u_tau = 2e-11 m at 1e-4 m/s), shears at eta v / u_b ->
    # 0, and only the real contact carries tau1: the paper's convention (A1/A0 alone) to the Couette part's
    # size (measured: adhesive 0.7976 in both, mu 0.7978 / 0.7977, Couette part 2e-4 / 1e-4)
    lo, lo_paper = (LineContact(**CYL, factors=table, nodes=101, regularisation=k).solve(1e-4) for k in (None, "table"))
    assert lo.parts["adhesive"] == pytest.approx(lo_paper.parts["adhesive"], rel=1e-3)
    # tau1 = 0: no bound, the floor alone (u_c = u_b, the film below it sheared at eta v / u_b)
    r0 = LineContact(**dict(CYL, tau1=0.0), factors=table, nodes=101).solve(1.0)
    assert r0.info["regularisation"] == "shear-continuity" and r0.info["rim_cutoff"] == 1e-9
    psd = SelfAffinePSD(q0=2e3, qr=2e4, hurst=0.8, hrms=1e-5, rms_slope=1.5)
    bare = persson_table(psd, E_r=CYL["E_r"], separations=np.linspace(0.5, 6.0, 12) * psd.hrms, gap_cutoffs=[])
    rb = LineContact(**CYL, factors=bare, nodes=101).solve(1.0)
    assert rb.info["regularisation"] == "table" and rb.info["rim_cutoff"] is None
