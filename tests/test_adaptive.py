"""Adaptive accuracy of Stribeck curves (meanfield.adaptive): the requested error is met, and reported."""
import numpy as np
import pytest

from homog import SelfAffinePSD
from meanfield import persson_table
from meanfield.adaptive import AccuracyNotReached, adaptive_stribeck, richardson
from meanfield.linecontact import LineContact

# the paper's Fig. 1 cylinder on Persson factors, gamma = 1 (tau_f = 5 MPa); the rim regularisation pinned to the
# table's cutoff, on which the node counts quoted below were measured (independent of LineContact's default)
CASE = dict(radius=2.5e-3, load=200.0, E_r=5e6 / 0.75, eta=0.1, tau1=5e6, regularisation="table")
SPEEDS = np.array([1e-3, 0.1, 1.0, 10.0])


@pytest.fixture(scope="module")
def table():
    psd = SelfAffinePSD(q0=2e3, qr=2e4, hurst=0.8, hrms=10e-6, rms_slope=1.5)
    return persson_table(psd, E_r=CASE["E_r"], separations=np.geomspace(0.02, 8.0, 80) * psd.hrms)


@pytest.fixture(scope="module")
def reference(table):
    # Richardson extrapolate of 401 and 801 nodes: measured within 2e-5 of a 1201-node extrapolate on this
    # scene, far below the tolerances asked here
    mu = [LineContact(factors=table, nodes=n, **CASE).stribeck(SPEEDS)["mu"] for n in (401, 801)]
    return richardson(mu[0], mu[1], 401, 801)


def test_requested_error_is_met_and_reported(table, reference):
    for tol in (1e-2, 1e-3):
        c = adaptive_stribeck(SPEEDS, tol=tol, factors=table, **CASE)
        err = np.abs(c["mu"] / reference - 1)
        assert np.all(err <= tol), (tol, err)  # the contract: the achieved error meets the request
        assert np.all(c["mu_error"] <= tol) and np.all(np.isfinite(c["mu_error"]))
        parts = sum(c[k] for k in ("adhesive", "couette", "poiseuille", "fluid_rolling", "solid_rolling"))
        np.testing.assert_allclose(parts, c["mu"], rtol=1e-12)  # the extrapolation is linear
        assert np.all(c["balance"] < 1e-8)


def test_only_the_speeds_that_need_it_are_refined(table):
    # measured from 51 nodes: at 1e-3 the boundary regime is done on the fourth level (143 nodes; SETTLED_LEVELS),
    # 10 m/s needs 201 (error ~ 1e-2 x (101/n)^2).  From the default 71 all four speeds are done on their fourth
    # level (201), so the default start shows nothing here.  Not 1e-4: the domain's share of the estimate (the shift
    # to a 4x domain over 3, ~1e-4 at 1-10 m/s) does not fall with the mesh, so 1e-4 is out of reach on the default
    # domain (AccuracyNotReached, the next test's subject)
    c = adaptive_stribeck(SPEEDS, tol=1e-3, factors=table, start_nodes=51, **CASE)
    assert c["nodes"][0] < c["nodes"][-1], c["nodes"]
    # not every speed went up as far as the finest (mesh solves; the domain estimate adds one solve per speed and
    # level at which the mesh estimate had met tol)
    assert c["solves"] - c["domain_solves"] < SPEEDS.size * c["levels"].max(), (c["solves"], c["levels"])


def test_unreachable_accuracy_raises_with_the_estimates(table):
    with pytest.raises(AccuracyNotReached) as e:
        adaptive_stribeck(SPEEDS, tol=1e-5, factors=table, max_nodes=201, **CASE)
    err = e.value
    assert err.speeds.size >= 1 and np.all(err.estimates > 1e-5) and np.isfinite(err.residual)
    assert err.table["mu"].shape == SPEEDS.shape  # the curve as far as it was refined


def test_bad_input_names_the_parameter(table):
    with pytest.raises(ValueError, match="tol"):
        adaptive_stribeck(SPEEDS, tol=0.0, factors=table, **CASE)
    with pytest.raises(ValueError, match="start_nodes"):
        adaptive_stribeck(SPEEDS, tol=1e-3, factors=table, start_nodes=100, **CASE)
    with pytest.raises(ValueError, match="speeds"):
        adaptive_stribeck([-1.0], tol=1e-3, factors=table, **CASE)


def test_extrapolated_curve_keeps_both_bodies_balanced(table):
    # every part of both bodies is extrapolated with the same (linear) Richardson weights, so the extrapolated
    # curve keeps mu = sum of its parts and the two bodies' forces opposite (eq 31) to round-off
    from meanfield.adaptive import adaptive_stribeck

    c = adaptive_stribeck(np.geomspace(1e-3, 1.0, 4), tol=1e-3, radius=2.5e-3, load=200.0, E_r=6.67e6, eta=0.1,
                          tau1=5e6, factors=table, regularisation="table")
    parts = ("adhesive", "couette", "poiseuille", "fluid_rolling", "solid_rolling")
    np.testing.assert_allclose(sum(c[p] for p in parts), c["mu"], rtol=1e-12)
    np.testing.assert_allclose(sum(c[f"{p}_lower"] for p in parts), c["mu_lower"], rtol=1e-12)
    np.testing.assert_allclose(c["mu_lower"], -c["mu"], rtol=1e-8)


def test_total_estimate_bounds_the_error_against_a_longer_domain_and_a_finer_mesh(table):
    # issue 22, item 3: the estimate is a total one (mesh + domain).  Reference: a domain 4x as long (inlet 16 l,
    # outlet 6.4 l) with a contact mesh 4x finer than the adaptive curve's finest at each speed.  The reference
    # carries its own mesh error, e_4n ~ e_n / 16 at order 2 (meanfield.adaptive, MESH_ORDER): with e_n ~ (mu_n -
    # mu_4n) 16/15 that is |mu_n - mu_4n| / 15, added to the allowance, n the adaptive curve's finest raw solve.
    from benchmarks.accuracy import _nodes_like

    sp = np.array([1e-2, 1.0])
    c = adaptive_stribeck(sp, tol=1e-3, factors=table, **CASE)
    for k, v in enumerate(sp):
        kw = dict(factors=table, **CASE)
        n_ref = _nodes_like(int(4 * c["nodes"][k]), kw)
        ref = LineContact(nodes=n_ref, inlet=16.0, outlet=6.4, **kw).solve(v, initial=c["results"][k])
        raw = c["results"][k].mu
        allowance = c["mu_error"][k] + abs(raw - ref.mu) / 15 / abs(ref.mu)
        err = abs(c["mu"][k] / ref.mu - 1)
        assert err <= allowance, (v, err, c["mu_error"][k], allowance)


def test_the_longer_domain_check_sees_slow_cavities_as_cavities():
    # the smooth paper cylinder at 1e-5 m/s (soft EHL, M ~ 1e3): all its friction is the film's Couette stress, and
    # just past the outlet constriction each cell of an 801-node mesh creates ~1e-2 of the throughput.  On the 4x
    # domain of the adaptive check the cavity detection once measured that against the largest flux, at the far
    # outlet's end (gap ~1e3 x the contact's), took those cells for full film (theta = 1 at p = 0) and shifted mu by
    # +1.2e-3: a "domain error" that was the detection's.  The same nodes continued to the longer domain change mu by
    # -1.7e-6 / -5.5e-7 / -1.2e-7 on 201 / 401 / 801 nodes (measured, ~n^-2: the far inlet's discretisation), so
    # 1e-5 is 80x the measured shift and 100x below the error.  The fluid fractions on the common nodes differ by
    # 2.8e-6 (measured: theta = q / C inherits the gaps' 3e-6, the far fields' deflection), where the error put 1 in
    # place of 0.7-0.98: 1e-4
    from meanfield.adaptive import _LongerDomain, _warm

    kw = dict(radius=2.5e-3, load=100.0, E_r=6.67e6, eta=0.1)
    r = LineContact(nodes=801, **kw).solve(1e-5)
    rl = _warm(_LongerDomain(nodes=801, factor=4.0, **kw), 1e-5, r)
    assert abs(rl.mu / r.mu - 1) < 1e-5
    i0 = int(np.searchsorted(rl.x, r.x[0]))
    assert np.allclose(rl.x[i0:i0 + r.x.size], r.x, rtol=0, atol=1e-15)
    assert np.max(np.abs(rl.info["theta"][i0:i0 + r.x.size] - r.info["theta"])) < 1e-4
    assert np.min(r.info["theta"]) < 0.5  # the outlet does cavitate: the check is not vacuous


def test_history_records_the_ladder_as_solved(table):
    # the recorded ladder (benchmarks.accuracy replays the estimate on it against the references): the raw mu of
    # every level, the last one the finest result's own mu -- the same float, nothing recomputed, so exact equality
    sp = np.array([1e-3, 1.0])
    hist = []
    c = adaptive_stribeck(sp, tol=1e-2, factors=table, history=hist, **CASE)
    assert [h["speed"] for h in hist] == sp.tolist()
    for k, h in enumerate(hist):
        assert len(h["nodes"]) == len(h["mu"]) == c["levels"][k] and h["nodes"][-1] == c["nodes"][k]
        assert h["mu"][-1] == c["results"][k].mu
        assert h["mu_longer"]  # the accepted level's domain check was solved and recorded
    with pytest.raises(ValueError, match="history"):
        adaptive_stribeck(sp, tol=1e-2, factors=table, history={}, **CASE)


def test_only_the_meshes_of_the_accepted_value_report_reformations():
    # the smooth cylinder at 3.2e-6 m/s: on 51 / 71 / 101 nodes, the ladder's first levels, one node at the mesh
    # grading's jump cavitates between two pressurised neighbours and a full film "re-forms" after it; 143 and 201
    # nodes have no cavity there (measured over 1e-6 ... 10 m/s: 51 / 71 / 101 nodes re-form at 1e-6 ... 5.6e-6 /
    # 1e-5 / 3.2e-6 m/s, 143 and 201 nowhere).  The curve is made of the finer levels, so it must not warn, and its
    # column says 0; the coarse solve itself still warns (the fixed-mesh user is told).  (Fig. 1, gamma = 0.1, had
    # such a node on 71 nodes at 1e-4 m/s until the rough edge layers, LineContact.problem, took the jump away.)
    from meanfield import ReformationWarning
    with pytest.warns(ReformationWarning):
        coarse = LineContact(nodes=71, **CASE).solve(3.2e-6)
    assert coarse.info["reformations"] >= 1
    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("error", ReformationWarning)
        c = adaptive_stribeck(np.array([3.2e-6]), tol=1e-3, **CASE)
    assert c["reformations"][0] == 0 and c["nodes"][0] >= 143


def test_the_value_is_the_longer_domains_extrapolate_within_its_measured_error(table):
    # The value at a speed is the order-2 extrapolate of its last two meshes continued to the 4x domain (the
    # default domain's extrapolate plus the shift, extrapolated alike).  Against an independent reference -- a
    # domain 4x as long with its own mesh, Richardson of meshes as fine in the contact as 801 and 1133 nodes
    # (benchmarks.accuracy's levels; its own change from the 567 / 801 pair is <= 2.1e-6 on this cylinder) --
    # the achieved error at 0.32 and 3.2 m/s (where it is largest on this curve) was 1.21e-4 and 2.88e-4 with the
    # last level's shift added raw and the continued cells at DOMAIN_RESOLUTION = 4, and is 1.2e-5 and 5.1e-5 now
    # (measured with this test's own reference).  1e-4: 2x the larger now, below both errors of the old rule.
    from benchmarks.accuracy import WIDE, _nodes_like

    sp = np.array([0.32, 3.2])
    c = adaptive_stribeck(sp, tol=1e-3, factors=table, **CASE)
    kw = dict(factors=table, **CASE)
    m = [_nodes_like(n, kw) for n in (801, 1133)]
    ref = []
    for k, v in enumerate(sp):
        mus = [LineContact(nodes=n, inlet=4.0 * WIDE, outlet=1.6 * WIDE, **kw).solve(v, initial=c["results"][k]).mu
               for n in m]
        ref.append(richardson(mus[0], mus[1], m[0], m[1]))
    err = np.abs(c["mu"] / np.array(ref) - 1)
    assert np.all(err <= 1e-4), err
    assert np.all(err <= c["mu_error"]), (err, c["mu_error"])  # and the estimate still bounds it


def test_the_value_is_converged_in_the_continued_cells(table, monkeypatch):
    # DOMAIN_RESOLUTION (the continued cells' h/|x| over the end cell's) is a numerical parameter with a default: mu
    # must not depend on it beyond a small part of its own estimate.  Measured on this cylinder at 3.2 / 10 m/s,
    # against the default 2: resolution 1 moves mu by 5.8e-6 / 1.9e-5 (0.011 / 0.044 of mu_error), 0.5 by 2.9e-6 /
    # 2.7e-7; the old default 4 moved it by 6.6e-5 / 3.6e-4 (0.13 / 0.84 of mu_error).  0.1 of the estimate: 2.3x the
    # largest move now, and the old default fails it at 10 m/s
    import meanfield.adaptive as adaptive

    sp = np.array([3.2, 10.0])
    base = adaptive_stribeck(sp, tol=1e-3, factors=table, **CASE)
    for res in (1.0, 0.5):
        monkeypatch.setattr(adaptive, "DOMAIN_RESOLUTION", res)
        c = adaptive_stribeck(sp, tol=1e-3, factors=table, **CASE)
        move = np.abs(c["mu"] / base["mu"] - 1)
        assert np.all(move <= 0.1 * base["mu_error"]), (res, move, base["mu_error"])
