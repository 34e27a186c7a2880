"""Cell-size convergence of the factors for anisotropic roughness: how many roll-off wavelengths a cell needs.

q0 = 2e3, qr = 4 q0, q1 = 16 q0 1/m, H = 0.8, h_rms = 1 um, E_r = 6.67 MPa, p = 0.08 E_r rms slope; 128 points
per roll-off wavelength (8 per shortest wavelength); cells of kx x ky roll-off wavelengths; the same seeds at
every cell.  Prints phi_p,xx, phi_p,yy, phi_s, u/h_rms and A/A0 with their standard errors across seeds, the
cost, and which cell ``homog.cell.choose_cell`` picks (its rule and the measurements behind it are in
homog/cell.py).

Run: ``python -m benchmarks cellsize``; ``BENCH_CELLSIZE_TRIPP`` (default 8,0.125,1), ``BENCH_CELLSIZE_CELLS``
(per Tripp number, ``;``-separated lists of kx x ky; default along the long direction 1, 2, 4, 8, 16 and a
wider cell), ``BENCH_CELLSIZE_SEEDS`` (default 4).
"""
from __future__ import annotations

import math
import os
import time

import numpy as np

from homog import SelfAffinePSD, cell_factors, generate_surface, solve_contact
from homog.cell import extent

from ._record import save

Q0, E_R, PPL = 2e3, 6.67e6, 128


def _default_cells(g):
    if g > 1:
        return [(k, 1) for k in (1, 2, 4, 8, 16)] + [(8, 2)]
    if g < 1:
        return [(1, k) for k in (1, 2, 4, 8, 16)] + [(2, 8)]
    return [(1, 1), (2, 2), (4, 4)]


def study(g, cells, seeds, log=print):
    psd = SelfAffinePSD(q0=Q0, qr=4 * Q0, q1=16 * Q0, hurst=0.8, hrms=1e-6, tripp=g)
    lam0 = 2 * math.pi / Q0
    rows = []
    for kx, ky in cells:
        t = time.perf_counter()
        v = []
        for sd in range(seeds):
            s = generate_surface(psd, shape=(PPL * kx, PPL * ky), size=(kx * lam0, ky * lam0), seed=sd)
            r = solve_contact(s, E_r=E_R, pressure=0.08 * E_R * psd.rms_slope)
            f = cell_factors(r, hrms=psd.hrms)
            v.append((f.phi_p[0, 0], f.phi_p[1, 1], f.phi_s, r.mean_gap / psd.hrms, f.area_fraction))
        v = np.array(v)
        m = v.mean(axis=0)
        e = v.std(axis=0, ddof=1) / math.sqrt(len(v)) if len(v) > 1 else np.full(5, np.inf)
        row = dict(tripp=g, cell=[kx, ky], seeds=seeds, seconds=time.perf_counter() - t,
                   **{k: float(a) for k, a in zip(("phi_p_xx", "phi_p_yy", "phi_s", "u_over_h", "area"), m)},
                   **{k + "_err": float(a) for k, a in zip(("phi_p_xx", "phi_p_yy", "phi_s", "u_over_h", "area"), e)})
        rows.append(row)
        log(f"gamma {g:g}  cell {kx} x {ky} ({PPL * kx} x {PPL * ky}): phi_p,xx {m[0]:.3f} +- {e[0]:.3f}  phi_p,yy "
            f"{m[1]:.3f} +- {e[1]:.3f}  phi_s {m[2]:.3f} +- {e[2]:.3f}  u/h {m[3]:.4f} +- {e[3]:.4f}  A {m[4]:.4f}  "
            f"({row['seconds']:.0f} s)" + ("   <- choose_cell" if (kx, ky) == extent(g) else ""))
    return rows


def run():
    tripps = [float(x) for x in os.environ.get("BENCH_CELLSIZE_TRIPP", "8,0.125,1").split(",")]
    seeds = int(os.environ.get("BENCH_CELLSIZE_SEEDS", 4))
    spec = os.environ.get("BENCH_CELLSIZE_CELLS")
    lists = spec.split(";") if spec else None
    out = []
    for i, g in enumerate(tripps):
        cells = ([tuple(int(a) for a in c.split("x")) for c in lists[i].split(",")] if lists else
                 _default_cells(g))
        out += study(g, cells, seeds)
    save("cellsize", dict(rows=out))
