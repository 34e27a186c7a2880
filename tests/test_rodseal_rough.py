"""The rough rod seal (case B: the rough rod slides under the smooth lip) on a Persson table of the rod finish of
studies/scenes/rod_seal_rough.toml: its smooth limit as h_rms -> 0, the energy balance of each stroke (friction
power = the film's dissipation, meanfield.linefriction.film_dissipation) and the mass balance read from the
fields (docs/rodseal.md, "Rough rod")."""
import warnings

import numpy as np
import pytest

from homog import SelfAffinePSD
from meanfield.flowfactors import persson_table
from meanfield.linefriction import film_dissipation
from meanfield.rodseal import LipProfile, RodSeal

W, E_R, ETA = 50.0, 15e6, 0.05  # N/m, Pa, Pa s: the study's lip load, modulus and oil
SPEC = dict(q0=2e3, qr=2e5, hurst=0.8)  # the scene's rod finish: h_rms = 0.1 um, rms slope 0.3 fix q1
BASE = SelfAffinePSD(**SPEC, hrms=1e-7, rms_slope=0.3)
SEAL = dict(lip=LipProfile(r_oil=2e-4, r_air=1e-3), load=W, E_r=E_R, eta=ETA, stroke_length=0.1)
ROUGH = dict(case="B", tau1=1e6)


def table(scale=1.0):
    """The rod's Persson table (case B) with h_rms scaled by ``scale`` at the same wavenumbers (the rms slope scales
    with it); 20 rows over 0.02 - 8 h_rms (beyond them the table's asymptotes), 0.5 s each."""
    psd = SelfAffinePSD(**SPEC, q1=BASE.q1, hrms=scale * BASE.hrms)
    return persson_table(psd, E_r=E_R, separations=np.geomspace(0.02, 8.0, 20) * psd.hrms, case="B")


def test_rough_seal_approaches_the_smooth_seal_as_hrms_vanishes():
    # at 1e-2 m/s (smooth films 41 / 94 nm, both strokes flooded, 151 nodes) the rough seal with h_rms scaled by s
    # against the smooth seal on the same mesh: the flow and shear factors depart from 1 as (h_rms / u)^2, so the
    # differences fall as s^2.  Measured at s = 0.1 / 0.05 (h_min / h_rms = 7.5 / 15): F_out +3.77e-2 / +9.20e-3,
    # F_in +4.20e-3 / +1.07e-3, h_out +1.93e-2 / +4.78e-3, h_in +3.67e-3 / +9.13e-4 (ratios 4.10, 3.94, 4.05, 4.02:
    # order 2.0); at s = 1e-3 the films agree to 1.3e-6, the friction to 3e-5.  Tolerance: ratio 3.2 - 5 (order
    # 1.7 - 2.3), and the s = 0.05 differences within 1.5x the measured.  The rim at the table's own cutoff
    # (1e-3 h_rms, scaling with h_rms): under the default, shear continuity's 1 nm boundary film is a fixed length
    # against h_rms = 10 / 5 nm, so the rough seal is not the same surface scaled, and the limit is not s^2
    # (measured F_in ratio 2.41 there)
    v = 1e-2
    smooth = RodSeal(**SEAL, nodes=151).solve(v_out=v, v_in=v)
    diffs = {}
    for s in (0.1, 0.05):
        r = RodSeal(**SEAL, nodes=151, factors=table(s), **ROUGH, regularisation="table").solve(v_out=v, v_in=v)
        assert np.array_equal(r.out.x, smooth.out.x) and np.array_equal(r.in_.x, smooth.in_.x)  # the same mesh
        diffs[s] = np.array([r.friction_out / smooth.friction_out - 1, r.friction_in / smooth.friction_in - 1,
                             r.h_out / smooth.h_out - 1, r.h_in / smooth.h_in - 1])
    assert np.all(diffs[0.05] > 0), diffs  # the rough rod's valleys carry oil and the rougher film shears more
    ratio = diffs[0.1] / diffs[0.05]
    assert np.all((ratio > 3.2) & (ratio < 5.0)), ratio
    assert np.all(diffs[0.05] < 1.5 * np.array([9.20e-3, 1.07e-3, 4.78e-3, 9.13e-4])), diffs[0.05]


def _power_defect(contact, r):
    """(dissipation - friction power) / friction power of one stroke; the dissipation with the factors'
    reciprocity defect (the paper's shear factors are not reciprocal: ``cross``, tests/test_energy_balance.py)."""
    d = film_dissipation(contact, r)
    return (d["total"] + d["cross"]) / (r.mu * W * r.speed) - 1


def test_each_strokes_friction_is_the_energy_it_dissipates():
    # the rough rod at 0.1 m/s, both strokes flooded, in mixed lubrication (0.07 % of the load on asperities, the
    # adhesive part 0.4 % of the dissipation): mu w v = int D dx to the truncation error of two quadratures (the
    # friction split's and film_dissipation's own), which fall with the mesh.  Measured defect -4.61e-4 / -1.16e-4
    # (out, order 1.99), -2.91e-4 / -1.02e-4 (in, order 1.51) on 151 / 301 nodes.  Tolerance: 2x the 301-node
    # defects, and order > 1.26 (ratio > 2.4)
    tab = table()
    defects = []
    for n in (151, 301):
        seal = RodSeal(**SEAL, nodes=n, factors=tab, **ROUGH)
        c = seal.solve(v_out=0.1, v_in=0.1)
        defects.append([_power_defect(seal.contacts["out"], c.out), _power_defect(seal.contacts["in"], c.in_)])
    d151, d301 = np.array(defects)
    assert np.all(np.abs(d301) < 2 * np.array([1.16e-4, 1.02e-4])), d301
    assert np.all(np.abs(d151 / d301) > 2.4), (d151, d301)
    # not an identity: the out-stroke's pressure scaled by 1.1 is no solution and breaks the balance by far more
    lc = seal.contacts["out"]
    pb = lc.problem(0.1)
    z = pb.state_of(c.out)
    z[:pb.n] *= 1.1
    with warnings.catch_warnings():  # the scaled pressure is no Reynolds field (a re-formation warning)
        warnings.simplefilter("ignore", RuntimeWarning)
        bad = pb.result(z, 0, 0.0)
    assert abs(_power_defect(lc, bad)) > 10 * abs(d301[0])


def _flux_at_the_peak(r, tab):
    """The film's flux at the fluid pressure's maximum, from the fields alone: there dp/dx = 0 and only the Couette
    flux (v/2)(u + h_rms phi_s(u)) is left (case B's sign is in the table's phi_s); the maximum and its gap by a
    parabola through the three nodes about the largest nodal pressure."""
    k = int(np.argmax(r.p_fluid))
    x, p, u = r.x[k - 1:k + 2], r.p_fluid[k - 1:k + 2], r.gap[k - 1:k + 2]
    c = np.polyfit(x - x[1], p, 2)
    xm = x[1] - c[1] / (2 * c[0])
    um = float(np.interp(xm, x, u))
    return 0.5 * r.speed * (um + tab.hrms * tab.interpolate(np.array([um]))["phi_s"][0])


def test_rough_starved_in_stroke_conserves_mass_and_energy():
    # supply "carried" at 1 m/s (151 nodes): the rough in-stroke is starved by the rough out-stroke's film (h_out
    # 839 nm, 0.46 of the flooded layer) and converges from its flooded film.  Mass: its throughput is the supply,
    # q_in = v_in h_out (a row Newton solves to 1e-8: measured 1e-16), and the flux read from the fields at the
    # pressure peak (independent of the solver's flux rows) equals v_in h_out to the mesh's error: measured
    # -1.83e-3 / -1.84e-4 on 151 / 301 nodes (the out-stroke's: +8.9e-4 / +2.8e-4 of its throughput).  Energy:
    # the starved stroke's defect is -3.2e-5 / -8.6e-5 on 151 / 301 nodes (not falling: the film front's cell,
    # smaller than the flooded strokes' 1e-4 - 1e-3).  Tolerances: 1e-8 on the row, 2x the measured 151-node flux
    # errors, 3e-4 on the energy (3.5x the largest measured)
    tab = table()
    seal = RodSeal(**SEAL, nodes=151, factors=tab, supply="carried", **ROUGH)
    c = seal.solve(v_out=1.0, v_in=1.0)
    assert c.starved and c.h_back == c.h_in
    assert c.q_in == pytest.approx(c.v_in * c.h_out, rel=1e-8)
    assert _flux_at_the_peak(c.in_, tab) == pytest.approx(c.v_in * c.h_out, rel=3.7e-3)
    assert _flux_at_the_peak(c.out, tab) == pytest.approx(c.q_out, rel=1.8e-3)
    # the starved in-stroke's friction is the energy it dissipates (its partial film shearing in proportion to its
    # fluid fraction, as the friction counts it)
    assert abs(_power_defect(seal.contacts["in"], c.in_)) < 3e-4
    assert c.friction_in < c.friction_in_flooded  # at M ~ 1.75 starvation removes the inlet's shear (smooth: 0.83)
