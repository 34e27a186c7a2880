"""Stress test of the discrete problems' symmetries and edge cases, on random small inputs.

Three parts, each a count of failures against bounds (the benchmark counts; it does not stop):

* **cells**: random gaps (5-69 cells a side, odd and rectangular, 0-90 % contact).  A roll pins other cells
  of every fluid component, a transposition swaps x and y, SuperLU is a different factorisation: the factors
  must not move.  Bounds: 1e-11 relative for the sliding factors phi_fs, phi_s (refined to working
  precision), 1e-8 of the largest entry for phi_p (its solves stop at the tolerance 1e-10).  Before the
  refinement's residual took the operator in face form (``homog.reynolds._residual``), phi_fs moved by up to
  2.6e-7 under a roll.
* **contrast**: the same kind of gaps raised to a power and with cutoffs down to 0, so that the u^3
  conductance contrast reaches 1e40.  Tally per contrast band: solved and invariant under a roll, solved but
  moved, or ``NoConvergence`` (a refinement that makes no progress raises).
* **contact**: displacement control at a mean gap of 1e-3 h_rms on grids of 8-12 cells, where an iterate can
  cover the grid (its gap the constant u_mean, which the operator annihilates); each solution is compared
  with the exact one, found by enumerating every contact set.

Run: ``python -m benchmarks symmetry`` (about a minute on one core; ``BENCH_SYMMETRY_GAPS`` sets the number
of random gaps per part, default 120).
"""
from __future__ import annotations

import os
import time

import numpy as np

from homog import NoConvergence, cell_factors, solve_contact
from homog.reference import enumerated_contact

from ._record import save


def _gap(rng, nx, ny, level, power=1.0):
    k2 = np.add.outer(np.fft.fftfreq(nx) ** 2 * nx ** 2, np.fft.fftfreq(ny) ** 2 * ny ** 2)
    z = np.fft.ifft2(np.fft.fft2(rng.standard_normal((nx, ny))) * np.exp(-0.02 * k2)).real
    z /= max(z.std(), 1e-300)
    return np.maximum(level - z, 0.0) ** power


def cells(n, seed=0) -> dict:
    rng = np.random.default_rng(seed)
    worst = dict(phi_fs=0.0, phi_s=0.0, phi_p=0.0)
    fails, solved = 0, 0
    for _ in range(n):
        nx, ny = (int(v) for v in rng.integers(5, 70, size=2))
        g = _gap(rng, nx, ny, rng.uniform(-0.5, 3.0))
        if (g >= 1e-3).sum() < 2:
            continue
        size = (float(rng.uniform(0.5, 2.0)), float(rng.uniform(0.5, 2.0)))
        shift = (int(rng.integers(nx)), int(rng.integers(ny)))
        f = cell_factors(g, size, hrms=1.0)
        images = [cell_factors(np.roll(g, shift, (0, 1)), size, hrms=1.0),
                  cell_factors(g, size, hrms=1.0, solver="direct")]
        t = cell_factors(g.T.copy(), size[::-1], hrms=1.0)
        solved += 1
        scale = max(np.abs(f.phi_p).max(), 1e-300)
        d = dict(phi_fs=0.0, phi_s=0.0, phi_p=np.abs(f.phi_p - t.phi_p[::-1, ::-1]).max() / scale)
        for h in images:
            d["phi_fs"] = max(d["phi_fs"], abs(h.phi_fs - f.phi_fs) / max(abs(f.phi_fs), 1e-300))
            d["phi_s"] = max(d["phi_s"], abs(h.phi_s - f.phi_s) / max(abs(f.phi_s), 1e-14))
            d["phi_p"] = max(d["phi_p"], np.abs(h.phi_p - f.phi_p).max() / scale)
        d["phi_fs"] = max(d["phi_fs"], abs(t.phi_fs_tensor[1, 1] - f.phi_fs) / max(abs(f.phi_fs), 1e-300))
        for k in worst:
            worst[k] = max(worst[k], d[k])
        fails += d["phi_fs"] > 1e-11 or d["phi_s"] > 1e-11 or d["phi_p"] > 1e-8
    return dict(gaps=solved, fails=fails, worst=worst)


def contrast(n, seed=1) -> dict:
    rng = np.random.default_rng(seed)
    bands = {(0.0, 1e12): {}, (1e12, 1e16): {}, (1e16, 1e20): {}, (1e20, np.inf): {}}
    for _ in range(n):
        nx, ny = (int(v) for v in rng.choice([2, 3, 4, 5, 8, 17, 32, 47], size=2))
        g = _gap(rng, nx, ny, rng.uniform(-1.0, 3.0), power=float(rng.choice([1.0, 3.0, 6.0])))
        cut = float(rng.choice([0.0, 1e-12, 1e-6, 1e-3, 0.1]))
        fluid = g[g >= cut] if cut > 0 else g[g > 0]
        if fluid.size < 2:
            continue
        c = float((fluid.max() / fluid.min()) ** 3)
        try:
            f = cell_factors(g, (1.0, 1.3), hrms=1.0, gap_cutoff=cut)
            fr = cell_factors(np.roll(g, (1, 1), (0, 1)), (1.0, 1.3), hrms=1.0, gap_cutoff=cut)
            still = (abs(fr.phi_fs - f.phi_fs) <= 1e-9 * max(1.0, abs(f.phi_fs))
                     and np.abs(fr.phi_p - f.phi_p).max() <= 1e-7 * max(np.abs(f.phi_p).max(), 1e-300))
            kind = "invariant" if still else "moved"
        except NoConvergence:
            kind = "NoConvergence"
        except ValueError:  # complete contact once the cutoff applies: no fluid
            continue
        band = next(b for b in bands if b[0] <= c < b[1])
        bands[band][kind] = bands[band].get(kind, 0) + 1
    return {f"{lo:.0e}..{hi:.0e}": v for (lo, hi), v in bands.items()}


def contact(n, seed=2) -> dict:
    rng = np.random.default_rng(seed)
    fails, worst, count = 0, 0.0, 0
    for _ in range(n):
        shape = [(2, 4), (3, 4), (4, 3), (2, 6)][int(rng.integers(4))]
        h = rng.standard_normal(shape)
        h *= 1e-6 / h.std()
        size, E_r, ubar = (float(rng.uniform(0.5, 3.0)), float(rng.uniform(0.5, 3.0))), 1e7, 1e-9
        count += 1
        try:
            r = solve_contact(h, size, E_r=E_r, separation=ubar)
        except NoConvergence:
            fails += 1
            continue
        exact = enumerated_contact(h, size, E_r=E_r, separation=ubar)
        err = np.abs(r.pressure - exact).max() / exact.max()
        worst = max(worst, err)
        fails += err > 1e-8 or not np.array_equal(r.pressure > 0, exact > 0)
    return dict(grids=count, fails=fails, worst_pressure=worst)


def run(n=None):
    n = int(os.environ.get("BENCH_SYMMETRY_GAPS", 120)) if n is None else n
    out = {}
    t = time.perf_counter()
    out["cells"] = cells(n)
    c = out["cells"]
    print(f"cells: {c['gaps']} random gaps rolled, transposed and through SuperLU: {c['fails']} outside the bounds; "
          f"worst phi_fs {c['worst']['phi_fs']:.1e}, phi_s {c['worst']['phi_s']:.1e}, phi_p "
          f"{c['worst']['phi_p']:.1e} ({time.perf_counter() - t:.1f} s)")
    t = time.perf_counter()
    out["contrast"] = contrast(n)
    print(f"contrast (u^3 bands, cutoffs down to 0; {time.perf_counter() - t:.1f} s):")
    for band, tally in out["contrast"].items():
        print(f"   {band}: {tally}")
    t = time.perf_counter()
    out["contact"] = contact(max(n // 4, 1))
    k = out["contact"]
    print(f"contact at u_mean = 1e-3 h_rms on {k['grids']} grids of 8-12 cells: {k['fails']} failures; worst "
          f"pressure against the enumerated exact solution {k['worst_pressure']:.1e} "
          f"({time.perf_counter() - t:.1f} s)")
    save("symmetry", out)
    return out


if __name__ == "__main__":
    run()
