"""Reynolds cell problems: set-up and solve time per cell problem, residuals, vs ReynoldsFlow on the same
gap field, and time against error for phi_p vs grid size.

The gap is the elastic contact gap of one band-limited surface (q1 resolved on the coarsest grid), so the
sub-sampled grids represent the *same* continuous surface; the error reference is the finest grid.
Gaps below 1e-3 h_rms are set to contact in the field handed to both codes, so they solve one problem.

A second part takes the same surface towards percolation (A/A0 = 0.3 .. 0.55, u^3 spanning the most decades):
time at the 512^2 and 1024^2 sizes of the run, and phi_p against ReynoldsFlow at 512^2 (ReynoldsFlow needs about
a minute a gap there).  A third part times factor tables of 1 .. 16 realizations against their sampling error
(the statistical error bar against cost).

Run: ``python -m benchmarks reynolds`` (sizes via BENCH_REYNOLDS_SIZES=128,256,512,1024; the band limit is
resolved on the coarsest of them unless BENCH_REYNOLDS_BAND=N names another grid; BENCH_REYNOLDS_PEERS=0 skips
cholespy and ReynoldsFlow, e.g. ``BENCH_REYNOLDS_SIZES=2048,4096 BENCH_REYNOLDS_BAND=128
BENCH_REYNOLDS_PEERS=0`` for the 4096^2 point, which peaks at 15 GB).
"""
from __future__ import annotations

import logging
import math
import os
import time

import numpy as np

from homog import SelfAffinePSD, generate_surface, solve_contact
from homog.reynolds import cell_factors

from ._record import save

# below every nonzero gap of the benchmark's contact gaps, so the fluid set is u > 0 as in ReynoldsFlow; a
# positive cutoff keeps phi_f finite (it diverges at contact edges as the cutoff goes to zero, homog.rim)
_CUTOFF = 1e-12


def _cells_twice(gap, psd):
    """cell_factors of a gap and its time, then the same gap's time again in this process: a factor table's later
    loads, without the first touch of the factor's memory (slow on virtual machines: 1.5 GB took 2.5 s here).
    Also the minor page faults of the second call: near zero where freed memory is kept (homog.heap)."""
    t = time.perf_counter()
    f = cell_factors(gap, (1.0, 1.0), hrms=psd.hrms, gap_cutoff=_CUTOFF * psd.hrms)
    first = time.perf_counter() - t
    f0 = _minor_faults()
    t = time.perf_counter()
    cell_factors(gap, (1.0, 1.0), hrms=psd.hrms, gap_cutoff=_CUTOFF * psd.hrms)
    again = time.perf_counter() - t
    return f, first, again, _minor_faults() - f0


def _minor_faults():
    try:
        import resource
    except ImportError:  # not a POSIX system: no counts
        return 0
    return resource.getrusage(resource.RUSAGE_SELF).ru_minflt


def _reynoldsflow(rf, gap, f):
    """ReynoldsFlow's phi_p on the same gap (unit cell), its time and its difference from ours; {} when it
    returns no solution (no percolating path).  Timed as ours is (_cells_twice): the first call on this gap in
    the process (its JIT compiled beforehand, as ours is cached) and the same gap again."""
    t = time.perf_counter()
    sol = rf.solve_fluid_problem(gap, boundary_mode="periodic", rtol=1e-10)
    t_rf = time.perf_counter() - t
    if sol[0] is None:
        return {}
    Q, _ = rf.compute_total_flux(sol[0], sol[2], gap.shape[0], boundary_mode="periodic")
    t = time.perf_counter()
    rf.solve_fluid_problem(gap, boundary_mode="periodic", rtol=1e-10)
    t_again = time.perf_counter() - t
    phi = Q / f.mean_gap ** 3
    return dict(rf_s=t_rf, rf_again_s=t_again, rf_phi_p=phi, rf_rel_diff=abs(phi - f.phi_p[0, 0]) / f.phi_p[0, 0])


def run(sizes=None):
    sizes = sizes or [int(v) for v in os.environ.get("BENCH_REYNOLDS_SIZES", "128,256,512,1024").split(",")]
    nmax = max(sizes)
    band = int(os.environ.get("BENCH_REYNOLDS_BAND", min(sizes)))
    peers = os.environ.get("BENCH_REYNOLDS_PEERS", "1") != "0"
    psd = SelfAffinePSD(q0=2 * math.pi * 2, qr=2 * math.pi * 4, q1=2 * math.pi * band / 4, hurst=0.8,
                        hrms=1e-2)
    fine = generate_surface(psd, (nmax, nmax), (1.0, 1.0), seed=11)
    try:
        if not peers:
            raise ImportError("BENCH_REYNOLDS_PEERS=0")
        from reynoldsflow import transport as rf

        rf.set_verbosity("error") if hasattr(rf, "set_verbosity") else None
        logging.getLogger("reynoldsflow").setLevel(logging.ERROR)
        rf.warmup_numba_functions()
    except Exception:
        rf = None
    rows = []
    print(f"{'N':>5} {'contact A':>9} {'setup [s]':>9} {'4 solves [s]':>12} {'per problem':>11} {'residual':>9} "
          f"{'mass':>8} {'phi_p':>9} {'RF [s]':>7} {'|dphi_p|/phi_p':>14} {'recip err':>9}")
    for n in sizes:
        k = nmax // n
        h = fine.heights[::k, ::k]
        r = solve_contact(h, (1.0, 1.0), E_r=1.0, pressure=0.05 * psd.rms_slope)
        gap = np.where(r.gap < 1e-3 * psd.hrms, 0.0, r.gap)
        f, total, again, faults = _cells_twice(gap, psd)
        alt = None
        if f.solver == "cholmod" and peers:  # the same gap through cholespy's CHOLMOD (reference BLAS), same run
            t = time.perf_counter()
            g = cell_factors(gap, (1.0, 1.0), hrms=psd.hrms, gap_cutoff=_CUTOFF * psd.hrms, solver="cholesky")
            alt = dict(total_s=time.perf_counter() - t, setup_s=g.timings["setup"],
                       phi_p_rel_diff=abs(g.phi_p[0, 0] / f.phi_p[0, 0] - 1) if f.phi_p[0, 0] else 0.0)
        recip = abs(f.phi_s - f.mean_gap / f.hrms * (f.phi_fp - 1)) / abs(f.phi_s)
        row = dict(n=n, area=r.area_fraction, setup_s=f.timings["setup"], solve_s=total - f.timings["setup"],
                   per_problem_s=total / 4, residual=f.residual, mass=f.mass_residual, phi_p=f.phi_p[0, 0],
                   phi_s=f.phi_s, solver=f.solver, reciprocity_err=recip, total_s=total, again_s=again,
                   again_minor_faults=faults)
        if alt is not None:
            row["cholespy"] = alt
        if rf is not None:
            row.update(_reynoldsflow(rf, gap, f))
        rows.append(row)
        print(f"{n:5d} {r.area_fraction:9.4f} {row['setup_s']:9.3f} {row['solve_s']:12.3f} {row['per_problem_s']:11.3f} "
              f"{f.residual:9.1e} {f.mass_residual:8.1e} {f.phi_p[0, 0]:9.5f} {row.get('rf_s', float('nan')):7.2f} "
              f"{row.get('rf_rel_diff', float('nan')):14.2e} {recip:9.1e}", flush=True)
        line = f"      {f.solver}: {total:.3f} s for all problems ({again:.3f} s again, {faults} page faults)"
        if alt is not None:
            line += (f"; cholespy (reference BLAS): {alt['total_s']:.3f} s (setup {alt['setup_s']:.3f} s), "
                     f"cholespy/ours = {alt['total_s'] / total:.2f}, |dphi_p|/phi_p = {alt['phi_p_rel_diff']:.1e}")
        if "rf_again_s" in row:
            line += f"; ReynoldsFlow {row['rf_s']:.3f} s first, {row['rf_again_s']:.3f} s again"
        print(line, flush=True)
    ref = rows[-1]
    print("time against error (reference: the finest grid):")
    for row in rows[:-1]:
        e = abs(row["phi_p"] / ref["phi_p"] - 1)
        row["phi_p_err_vs_finest"] = e
        print(f"  N = {row['n']:5d}: {row['setup_s'] + row['solve_s']:7.3f} s, |phi_p/phi_p(N={ref['n']}) - 1| = {e:.2e}")
    if not peers:
        print("peers skipped (BENCH_REYNOLDS_PEERS=0)")
    elif rf is None:
        print("ReynoldsFlow not installed: pip install 'homog[peers]' for the peer comparison")
    near = near_percolation(fine, psd, sizes, rf if peers else None)
    real = realizations_sweep(psd)
    path = save("reynolds", dict(grids=rows, near_percolation=near, realizations=real))
    print(f"-> {path}")
    return rows


def near_percolation(fine, psd, sizes, rf, loads=(0.15, 0.2, 0.25, 0.3)):
    """The loads where the solvers are stressed most: the fluid clusters thin out and u^3 spans the most decades
    next to the patches.  Loads in units of the rms slope (E_r = 1); each gap timed twice in the process, and
    phi_p against ReynoldsFlow where the grid is at most 512^2.  Past percolation our phi_p is exactly 0 (no
    through path) and ReynoldsFlow returns no solution."""
    nmax = max(sizes)
    grids = sorted({n for n in sizes if n in (512, 1024)} or {min(nmax, 512)})
    out = []
    print("towards percolation (same surface; ours first / again; ReynoldsFlow at <= 512^2):")
    for n in grids:
        k = nmax // n
        h = fine.heights[::k, ::k]
        prev = None
        for c in loads:
            r = solve_contact(h, (1.0, 1.0), E_r=1.0, pressure=c * psd.rms_slope,
                              initial=None if prev is None else prev.pressure)
            prev = r
            gap = np.where(r.gap < 1e-3 * psd.hrms, 0.0, r.gap)
            f, first, again, _ = _cells_twice(gap, psd)
            row = dict(n=n, load=c, area=r.area_fraction, percolates=list(f.percolates), phi_p=f.phi_p[0, 0],
                       first_s=first, again_s=again, residual=f.residual, mass=f.mass_residual)
            line = (f"  {n:5d}^2  p = {c:.2f} rms slope: A/A0 = {r.area_fraction:.3f}, percolates x/y = "
                    f"{f.percolates[0]!s:5}/{f.percolates[1]!s:5}, phi_p = {f.phi_p[0, 0]:.4e}, "
                    f"{first:.2f} / {again:.2f} s, residual {f.residual:.1e}, mass {f.mass_residual:.1e}")
            if rf is not None and n <= 512 and f.percolates[0]:
                row.update(_reynoldsflow(rf, gap, f))
                if "rf_s" in row:
                    line += (f"; ReynoldsFlow {row['rf_s']:.1f} / {row['rf_again_s']:.1f} s, "
                             f"|dphi_p|/phi_p = {row['rf_rel_diff']:.1e}")
            out.append(row)
            print(line, flush=True)
    return out


def realizations_sweep(psd, n=128, counts=(1, 2, 4, 8, 16)):
    """The statistical error bar against cost: factor tables of 1 .. 16 realizations (128^2 cells, two loads).
    The error is the standard error of the mean across realizations (FactorTable.sampling_error: the largest
    over the columns, relative), which falls as R^-1/2 while the cost grows as R."""
    from homog import factor_table

    out = []
    print(f"realizations at {n}^2 (two loads; error = sampling error of the table, relative):")
    for R in counts:
        t = time.perf_counter()
        tab = factor_table(psd, E_r=1.0, pressures=np.array([0.02, 0.08]) * psd.rms_slope, shape=(n, n),
                           size=(1.0, 1.0), realizations=R, seed=0, directions=("x",))
        secs = time.perf_counter() - t
        se = tab.sampling_error(names=("phi_p_xx", "phi_s", "phi_f", "phi_fs", "phi_fp"))
        out.append(dict(n=n, realizations=R, seconds=secs, sampling_error=se,
                        phi_p=tab.phi_p_xx.tolist(), phi_p_err=tab.error("phi_p_xx").tolist()))
        print(f"  R = {R:3d}: {secs:6.2f} s, sampling error {se:8.2e}, phi_p = "
              + ", ".join(f"{v:.4f} +- {e:.4f}" for v, e in zip(tab.phi_p_xx, tab.error("phi_p_xx"))), flush=True)
    return out


if __name__ == "__main__":
    run()
