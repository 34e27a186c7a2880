"""The Reynolds cell problems against ReynoldsFlow (an independent finite-volume code) on shared gaps.

ReynoldsFlow is a test oracle only (``pip install -e ".[peers]"``), never a runtime dependency; without it this
module is skipped.  Both codes get the same contact gap, with gaps below 1e-3 h_rms set to contact in the field
itself, so they solve one problem (our ``gap_cutoff`` is set below every nonzero gap of these contact gaps, so it
adds no cutoff of its own; it must be positive where there is contact, since phi_f diverges at the edges).
"""
import logging
import math

import numpy as np
import pytest

from homog import SelfAffinePSD, cell_factors, generate_surface, solve_contact

pytestmark = [pytest.mark.peers, pytest.mark.slow]

# below every nonzero gap of the shared contact gaps (the fluid set is u > 0, as in ReynoldsFlow)
_CUTOFF = 1e-12


@pytest.fixture(scope="module")
def rf():
    transport = pytest.importorskip("reynoldsflow.transport")
    logging.getLogger("reynoldsflow").setLevel(logging.ERROR)
    return transport


@pytest.fixture(scope="module")
def surface():
    psd = SelfAffinePSD(q0=2 * math.pi * 2, qr=2 * math.pi * 4, q1=2 * math.pi * 16, hurst=0.8, hrms=1e-2)
    return generate_surface(psd, (64, 64), (1.0, 1.0), seed=11)


def _shared_gap(s, load):
    r = solve_contact(s, E_r=1.0, pressure=load * s.psd.rms_slope)
    return r, np.where(r.gap < 1e-3 * s.psd.hrms, 0.0, r.gap)


def test_phi_p_agrees_with_reynoldsflow_on_a_shared_contact_gap(rf, surface):
    for load in (0.05, 0.15):  # A/A0 = 0.12 and 0.32: both percolate
        r, gap = _shared_gap(surface, load)
        ours = cell_factors(gap, surface.size, hrms=surface.psd.hrms, gap_cutoff=_CUTOFF * surface.psd.hrms)
        assert ours.percolates[0]
        sol = rf.solve_fluid_problem(gap, boundary_mode="periodic", rtol=1e-10)
        assert sol[0] is not None
        flux, _ = rf.compute_total_flux(sol[0], sol[2], gap.shape[0], boundary_mode="periodic")
        phi_rf = flux / ours.mean_gap ** 3  # its flux over u_mean^3 is phi_p (as in benchmarks/reynolds.py)
        # Both are cell-centred finite volumes with series (harmonic) face conductances, so they discretise the
        # same problem and differ only by where their solves stop: ReynoldsFlow's Krylov solve at a relative
        # residual of 1e-10, our refined Cholesky at 1e-10 (docs/reynolds.md).  Measured here 2.1e-11 and 2.2e-10
        # (and 1e-11 .. 2e-10 at 256^2 .. 2048^2 in the benchmark); the conditioning grows towards percolation
        # (2.4e-7 at A/A0 = 0.38 on 512^2), so these loads, below A/A0 = 0.33, get 1e-8: 45x the larger
        # measured difference, still a test of the discretisation to eight digits.
        assert phi_rf == pytest.approx(ours.phi_p[0, 0], rel=1e-8), (load, r.area_fraction)


def test_past_percolation_both_codes_find_no_flow(rf, surface):
    r, gap = _shared_gap(surface, 0.4)
    ours = cell_factors(gap, surface.size, hrms=surface.psd.hrms, gap_cutoff=_CUTOFF * surface.psd.hrms)
    assert not ours.percolates[0] and ours.phi_p[0, 0] == 0.0  # exactly zero: no through path along x
    sol = rf.solve_fluid_problem(gap, boundary_mode="periodic", rtol=1e-10)
    assert sol[0] is None  # ReynoldsFlow: no percolating cluster, no solution
