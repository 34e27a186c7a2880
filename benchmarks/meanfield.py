"""Mean field over the full paper PSD (6.6 decades of wavenumber): run time against error.

1. u(p): a 200-point table from PerssonContact (the contact mechanics alone).
2. ``persson_table``: a 200-point factor table (u(p) inversion, P(u), effective medium, eqs 15/19/20) for
   gamma = 8, after JIT warm-up.  Target: <= 0.2 s.

Error reference, computed in the same run: 10x the panels per decade (u(p): 120 against 12; the table: 120
against 12, and 10x the bins per decade).  Table errors are max |x - x_ref| / max |x_ref| over
the 200 rows (relative to the column's scale: phi_s passes through small values).
"""
from __future__ import annotations

import numpy as np

from homog import SelfAffinePSD
from meanfield.flowfactors import PerssonFactors
from meanfield.persson import PerssonContact

from ._record import best_of, save

COLS = ("p_cont", "area_fraction", "phi_p_xx", "phi_p_yy", "phi_s", "phi_f", "phi_fs", "phi_fp")


def _err(t, ref, k):
    a, b = t.columns[k], ref.columns[k]
    return float(np.max(np.abs(a - b)) / np.max(np.abs(b)))


def run():
    psd = SelfAffinePSD(q0=2e3, qr=2e5, q1=7.8e9, hurst=0.8, hrms=1e-6)
    p = np.geomspace(1e-3, 1e7, 200)
    ref = PerssonContact(psd=psd, E_r=6.67e6, panels_per_decade=120).mean_separation(p)
    rows = []
    print(f"{'u(p): panels/decade':>20} {'nodes':>6} {'200-pt u(p) [ms]':>17} {'max rel err':>12}")
    for ppd in (2, 4, 6, 12):
        pc = PerssonContact(psd=psd, E_r=6.67e6, panels_per_decade=ppd)
        t, u = best_of(lambda: pc.mean_separation(p), 5)
        err = float(np.max(np.abs(u / ref - 1)))
        rows.append(dict(quantity="u(p)", panels_per_decade=ppd, nodes=int(pc.quadrature.offs[1]), ms=1e3 * t,
                         max_rel_err=err))
        print(f"{ppd:20d} {int(pc.quadrature.offs[1]):6d} {1e3 * t:17.2f} {err:12.1e}")

    psd8 = psd.with_(tripp=8.0)
    u = np.geomspace(0.05, 8.0, 200) * psd.hrms
    t_ref = PerssonFactors(psd=psd8, E_r=6.67e6, panels_per_decade=120, bins_per_decade=300)
    tr, fine = best_of(lambda: t_ref.table(u, shear="emt"), 1)
    print(f"\npersson_table, 200 separations u/h = 0.05..8, gamma = 8 (reference: 120 panels/decade,"
          f" 300 bins/decade: {tr:.1f} s)")
    print(f"{'panels/dec':>10} {'bins/dec':>8} {'table [ms]':>10} {'vs 0.2 s':>8} " + " ".join(f"{k:>13}" for k in COLS))
    for ppd, bpd in ((6, 30), (12, 30), (24, 30), (24, 60)):
        pf = PerssonFactors(psd=psd8, E_r=6.67e6, panels_per_decade=ppd, bins_per_decade=bpd)
        pf.table(u[:3], shear="emt")  # JIT warm-up (cached on disk after the first run)
        t, tab = best_of(lambda: pf.table(u, shear="emt"), 5)
        errs = {k: _err(tab, fine, k) for k in COLS}
        rows.append(dict(quantity="persson_table", panels_per_decade=ppd, bins_per_decade=bpd, ms=1e3 * t,
                         ratio_to_target=t / 0.2, errors=errs, reference_seconds=tr))
        print(f"{ppd:10d} {bpd:8d} {1e3 * t:10.1f} {t / 0.2:8.2f} " + " ".join(f"{errs[k]:13.1e}" for k in COLS))
    print(f"-> {save('meanfield', rows)}")
    return rows


if __name__ == "__main__":
    run()
