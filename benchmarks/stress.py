"""Stress test of the line contact: every parameter set of the paper, 1e-6 .. 10 m/s, on analytic factors.

The 28 sets: Figs. 9 / 10 (the reference spectrum and its h_rms, q0, q1, H and gamma families, cases A and B),
Fig. 1 (gamma = 0.1, 1, 10 with tau_f = 10, 5, 2.5 MPa) and the experiment of Secs. 3-6 (three loads, up to
155.5 N where the paper's solver stopped, on the three cylinders).  Each runs a 29-speed Stribeck sweep on
201 nodes; reported per set: run time, mu at both ends and its minimum, the largest eq-31 balance and flux
defect, and any failure (which the benchmark counts instead of stopping).

Run: ``python -m benchmarks stress`` (about 80 s on one core).
"""
from __future__ import annotations

import time

import numpy as np

from homog import SelfAffinePSD
from meanfield import LineContact, persson_table
from studies.experiment_figs import CORD, CYLINDER_2, CYLINDER_3, LENGTH, LOADS_N, SPECTRUM, TAU1

from ._record import save

SPEEDS = np.geomspace(1e-6, 10.0, 29)
U_OVER_H = np.geomspace(0.02, 8.0, 80)


def parameter_sets():
    """(name, PSD keywords, LineContact keywords, case) of every parameter set of the paper."""
    sets = []
    ref = dict(q0=2e3, qr=2e5, q1=7.8e9, hurst=0.8, hrms=1e-6)
    families = {"reference": {}, "hrms 0.5 um": dict(hrms=0.5e-6), "hrms 2 um": dict(hrms=2e-6),
                "q0 x10": dict(q0=2e4), "q1 / 10": dict(q1=7.8e8), "H 0.6": dict(hurst=0.6),
                "gamma 1/8": dict(tripp=0.125), "gamma 8": dict(tripp=8.0)}
    cyl = dict(radius=2.5e-3, load=100.0, E_r=6.67e6, eta=0.1, tau1=1e6)
    for name, kw in families.items():
        for case in ("A", "B"):
            sets.append((f"Figs. 9/10 {name}, case {case}", {**ref, **kw}, cyl, case))
    fig1 = dict(q0=2e3, qr=2e4, hurst=0.8, hrms=1e-5, rms_slope=1.5)
    for g, tau in ((0.1, 10e6), (1.0, 5e6), (10.0, 2.5e6)):
        sets.append((f"Fig. 1 gamma {g:g}", {**fig1, "tripp": g},
                     dict(radius=2.5e-3, load=200.0, E_r=6.67e6, eta=0.1, tau1=tau), "A"))
    cord = dict(CORD, tau1=TAU1)
    cylinders = {"cylinder 3 (isotropic)": CYLINDER_3, "cylinder 2 (gamma 1/8)": CYLINDER_2,
                 "cylinder 1 (gamma 8)": dict(CYLINDER_2, tripp=8.0)}
    for name, kw in cylinders.items():
        for F in LOADS_N:
            sets.append((f"experiment {name}, {F:g} N", dict(SPECTRUM, **kw), dict(cord, load=F / LENGTH), "B"))
    return sets


def run():
    rows = []
    failures = 0
    t_all = time.perf_counter()
    for name, pkw, lkw, case in parameter_sets():
        psd = SelfAffinePSD(**pkw)
        tab = persson_table(psd, E_r=lkw["E_r"], separations=U_OVER_H * psd.hrms, case=case)
        lc = LineContact(**lkw, factors=tab, case=case, nodes=201)
        t = time.perf_counter()
        try:
            c = lc.stribeck(SPEEDS)
        except Exception as e:  # counted, not fatal: the point is to see every set
            failures += 1
            rows.append(dict(name=name, failed=f"{type(e).__name__}: {e}"))
            print(f"{name:42s} FAILED {type(e).__name__}: {e}", flush=True)
            continue
        dt = time.perf_counter() - t
        row = dict(name=name, seconds=dt, mu_low=float(c["mu"][0]), mu_min=float(c["mu"].min()),
                   mu_high=float(c["mu"][-1]), balance=float(c["balance"].max()),
                   mass_balance=float(c["mass_balance"].max()),
                   fluid_low=float(c["fluid_load_fraction"][0]))
        rows.append(row)
        print(f"{name:42s} {dt:5.1f} s  mu {row['mu_low']:.3f} .. min {row['mu_min']:.4f} .. {row['mu_high']:.3f}"
              f"  eq 31 <= {row['balance']:.1e}  flux defect <= {row['mass_balance']:.1e}", flush=True)
    print(f"{len(rows) - failures} of {len(rows)} parameter sets converged at all {SPEEDS.size} speeds "
          f"(1e-6 .. 10 m/s) in {time.perf_counter() - t_all:.0f} s")
    path = save("stress", dict(speeds=SPEEDS.tolist(), sets=rows, failures=failures))
    print(f"-> {path}")
    return rows
