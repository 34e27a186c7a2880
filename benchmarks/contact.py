"""Contact: this solver vs Tamaas (and ContactMechanics when installed), same surface, one thread.

Prints wall time, iterations, time per iteration, the ratio of our per-iteration
time to one zero-copy FFTW rfft2+irfft2 pair measured in the same run, the
agreement of contact area and mean gap with the peer, and a 20-step warm-started
load path against 20 cold solves.

Every code gets the same treatment (``_record.warm_best``): one untimed warm-up solve on the same surface, then
the best of BENCH_CONTACT_REPEAT timed solves (default 2 up to 1024^2 and 1 above, where a peer's solve takes
minutes); each code's set-up (our FFT plans, a peer's model) is outside the timing.  Before issue 24 our solver
had the warm-up and two runs and the peers one cold run, which favoured ours.

Run: ``OMP_NUM_THREADS=1 python -m benchmarks contact`` (sizes via BENCH_CONTACT_SIZES=512,1024,2048).
"""
from __future__ import annotations

import math
import os
import time

import numpy as np

from homog import SelfAffinePSD, fft, generate_surface
from homog.contact import ContactSolver, iteration_kernels

from ._record import best_of, save, warm_best

TOL = 1e-10


def fft_pair_floor(shape, repeat=10) -> float:
    a = fft.empty_real(shape)
    s = fft.empty_spec(shape)
    f, b = fft.r2c(a, s), fft.c2r(s, a)
    a[...] = np.random.default_rng(0).standard_normal(shape)

    def pair():
        f()
        b()
    pair()
    return best_of(lambda: [pair() for _ in range(repeat)], 3)[0] / repeat


def kernel_floor(solver, result, repeat=10) -> dict:
    """Time of the element-wise kernels of one plain Polonsky-Keer iteration, called alone on the converged
    state of ``result``, and of one streaming pass (read one array, write one) for scale: what an iteration
    costs outside its FFT pair when nothing else runs.  The kernels are the solver's own, through the documented
    kernel-timing entry point :func:`homog.contact.iteration_kernels`."""
    kernels = iteration_kernels(solver, result)["elementwise"]
    n = result.pressure.size
    a, b = np.random.default_rng(0).standard_normal(n), np.empty(n)

    def stream():
        np.copyto(b, a)
    kernels()
    c = best_of(lambda: [stream() for _ in range(repeat)], 3)[0] / repeat
    k = best_of(lambda: [kernels() for _ in range(repeat)], 3)[0] / repeat - c  # less the copy of p
    return dict(kernels_s=k, stream_pass_s=c)


def surface(n):
    psd = SelfAffinePSD(q0=2 * math.pi * 2, qr=2 * math.pi * 8, q1=2 * math.pi * n / 8, hurst=0.8, hrms=1e-2)
    return generate_surface(psd, (n, n), (1.0, 1.0), seed=7)


def tamaas_solve(s, P, tol):
    import tamaas as tm

    model = tm.ModelFactory.createModel(tm.model_type.basic_2d, list(s.size), list(s.shape))
    model.E, model.nu = 1.0, 0.0
    solver = tm.PolonskyKeerRey(model, np.ascontiguousarray(s.heights), tol)
    t = time.perf_counter()
    solver.solve(P)
    t = time.perf_counter() - t
    p = np.array(model.traction).reshape(s.shape)
    g = np.array(model.displacement).reshape(s.shape) - s.heights
    g -= g[p > 0].mean()
    return t, ((p > 0).mean(), float(np.maximum(g, 0).mean()))


def contactmechanics_solve(s, P, tol):
    from ContactMechanics import PeriodicFFTElasticHalfSpace, make_system
    from SurfaceTopography import Topography

    sub = PeriodicFFTElasticHalfSpace(s.shape, 1.0, physical_sizes=s.size)
    system = make_system(substrate=sub, surface=Topography(s.heights, physical_sizes=s.size, periodic=True))
    t = time.perf_counter()
    sol = system.minimize_proxy(external_force=P * s.area, pentol=tol * s.hrms(), maxiter=100000)
    t = time.perf_counter() - t
    f = sol.jac
    g = sol.x - s.heights
    g -= g[f > 0].mean()
    return t, ((f > 0).mean(), float(np.maximum(g, 0).mean()))


def _repeat(n):
    """Timed runs per code at grid n (the same for every code): BENCH_CONTACT_REPEAT, else 2 up to 1024^2."""
    v = os.environ.get("BENCH_CONTACT_REPEAT")
    return int(v) if v else (2 if n <= 1024 else 1)


def _ours(solver, P):
    t = time.perf_counter()
    r = solver.solve(pressure=P)
    return time.perf_counter() - t, r


def run(sizes=None):
    sizes = sizes or [int(v) for v in os.environ.get("BENCH_CONTACT_SIZES", "512,1024,2048").split(",")]
    rows = []
    try:
        import tamaas as tm  # noqa: F401

        tm.set_log_level(tm.LogLevel.error)
        have_tamaas = True
    except Exception:
        have_tamaas = False
    try:
        import ContactMechanics  # noqa: F401

        have_cm = True
    except Exception:
        have_cm = False
    print(f"{'N':>5} {'ours [s]':>9} {'it':>5} {'ms/it':>7} {'pair ms':>8} {'it/pair':>8} {'tamaas [s]':>10} "
          f"{'ours/tamaas':>11} {'dA/A':>8} {'du/u':>8}")
    for n in sizes:
        s = surface(n)
        P = 0.02 * s.psd.rms_slope
        rep = _repeat(n)
        solver = ContactSolver(s.heights, s.size, E_r=1.0, tol=TOL)
        t_ours, r = warm_best(lambda: _ours(solver, P), rep)
        floor = fft_pair_floor((n, n))
        kf = kernel_floor(solver, r)
        row = dict(n=n, repeat=rep, ours_s=t_ours, iterations=r.iterations, fft_pairs=r.fft_pairs,
                   ms_per_it=1e3 * t_ours / r.iterations, pair_ms=1e3 * floor,
                   it_over_pair=t_ours / r.iterations / floor, area=r.area_fraction, mean_gap=r.mean_gap,
                   kernels_ms=1e3 * kf["kernels_s"], stream_pass_ms=1e3 * kf["stream_pass_s"])
        # the same solver without its preconditioner (plain Polonsky-Keer), same run: what the preconditioner buys
        plain = ContactSolver(s.heights, s.size, E_r=1.0, tol=TOL, precondition=False)
        t_plain, rp = warm_best(lambda: _ours(plain, P), rep)
        row.update(plain_s=t_plain, plain_iterations=rp.iterations, plain_over_ours=t_plain / t_ours,
                   plain_it_over_pair=t_plain / rp.iterations / floor)
        extra = rp.fft_pairs / rp.iterations - 1.0  # exact displacement recomputes per iteration (plain PK)
        # the solver's own transform pair (t -> spectrum -> K t, out of place, with the kernel multiply) alone: the
        # floor above reuses one real buffer and has no multiply, so this is what an iteration's FFT work costs
        transform = iteration_kernels(plain, rp)["transform"]
        own = best_of(lambda: [transform() for _ in range(10)], 3)[0] / 10
        row.update(own_pair_ms=1e3 * own, own_pair_over_floor=own / floor)
        row.update(plain_recompute_pairs_per_it=extra,
                   plain_floor_pairs=1.0 + extra + kf["kernels_s"] / floor)
        print(f"      plain PK: {t_plain:.2f} s, {rp.iterations} it ({row['plain_it_over_pair']:.2f} pairs/it), "
              f"plain/ours = {t_plain / t_ours:.2f}", flush=True)
        # what one plain iteration costs when each part runs alone: the FFT pair, the recomputes (in pairs), and
        # the four element-wise kernels (timed alone, in streaming passes): the 1.5-pair target needs the kernels
        # and recomputes together under half a pair
        print(f"      floor of a plain iteration: 1 pair + {extra:.2f} pairs of recomputes + kernels "
              f"{row['kernels_ms']:.2f} ms ({row['kernels_ms'] / row['pair_ms']:.2f} pairs, "
              f"{row['kernels_ms'] / row['stream_pass_ms']:.1f} streaming passes of {row['stream_pass_ms']:.2f} ms) "
              f"= {row['plain_floor_pairs']:.2f} pairs", flush=True)
        print(f"      the solver's own pair t -> K t alone: {1e3 * own:.2f} ms = {own / floor:.2f} pairs of the floor",
              flush=True)
        if have_tamaas:
            t_tm, (a_tm, u_tm) = warm_best(lambda: tamaas_solve(s, P, TOL), rep)
            row.update(tamaas_s=t_tm, ratio=t_ours / t_tm, dA=abs(a_tm / r.area_fraction - 1),
                       du=abs(u_tm / r.mean_gap - 1))
        rows.append(row)
        tm_s = f"{row.get('tamaas_s', float('nan')):10.2f} {row.get('ratio', float('nan')):11.3f} " \
               f"{row.get('dA', float('nan')):8.1e} {row.get('du', float('nan')):8.1e}"
        print(f"{n:5d} {t_ours:9.2f} {r.iterations:5d} {row['ms_per_it']:7.1f} {row['pair_ms']:8.1f} "
              f"{row['it_over_pair']:8.2f} {tm_s}", flush=True)
        if have_cm:
            t_cm, (a_cm, u_cm) = warm_best(lambda: contactmechanics_solve(s, P, TOL), rep)
            row.update(cm_s=t_cm, ratio_cm=t_ours / t_cm, dA_cm=abs(a_cm / r.area_fraction - 1),
                       du_cm=abs(u_cm / r.mean_gap - 1))
            print(f"      ContactMechanics: {t_cm:.2f} s, ours/CM = {t_ours / t_cm:.3f}, dA/A = {row['dA_cm']:.1e}, "
                  f"du/u = {row['du_cm']:.1e}")
    if not have_tamaas:
        print("tamaas not installed: pip install 'homog[peers]' for the peer comparison")
    if not have_cm:
        print("ContactMechanics not installed: no ContactMechanics column")
    # warm-started load path vs cold solves
    n = min(sizes[0], 512)
    s = surface(n)
    ps = np.geomspace(1e-3, 0.2, 20) * s.psd.rms_slope
    solver = ContactSolver(s.heights, s.size, E_r=1.0, tol=TOL)
    solver.solve(pressure=ps[0])

    def warm():
        prev, out = None, []
        for p in ps:
            prev = solver.solve(pressure=p, initial=None if prev is None else prev.pressure)
            out.append(prev)
        return out

    def cold():
        return [solver.solve(pressure=p) for p in ps]
    t_warm, rw = best_of(warm, 1)
    t_cold, rc = best_of(cold, 1)
    print(f"load path, 20 steps at {n}^2: warm {t_warm:.2f} s, cold {t_cold:.2f} s, cold/warm = {t_cold / t_warm:.2f}")
    # A Krylov solve that contracts its residual at a fixed rate needs iterations ~ ln(r0 / tol): a warm start
    # only shortens that logarithm.  The initial residuals of this very run say how much there is to shorten
    e_cold = sum(math.log(r.history[0] / TOL) for r in rc)
    e_warm = sum(math.log(max(r.history[0], TOL) / TOL) for r in rw)
    it_c, it_w = sum(r.iterations for r in rc), sum(r.iterations for r in rw)
    r0_c, r0_w = (math.exp(e / len(ps)) * TOL for e in (e_cold, e_warm))
    print(f"    iterations cold {it_c}, warm {it_w} ({it_c / it_w:.2f}x); initial residual (geometric mean, / h_rms): "
          f"cold {r0_c:.2g}, warm {r0_w:.2g} (load steps of {ps[1] / ps[0] - 1:.0%}); at a fixed contraction rate "
          f"3x fewer iterations needs warm starts within ~tol^(2/3) r0_cold = {TOL ** (2 / 3) * r0_c:.1g}")
    solver = ContactSolver(s.heights, s.size, E_r=1.0, tol=TOL, precondition=False)
    t_warm_plain, _ = best_of(warm, 1)
    print(f"    the same warm path with plain PK: {t_warm_plain:.2f} s, plain/ours = {t_warm_plain / t_warm:.2f}")
    tol_rows = tolerance_sweep(n, have_tamaas=have_tamaas, have_cm=have_cm)
    path = save("contact", dict(sizes=rows, load_path=dict(n=n, warm_s=t_warm, cold_s=t_cold, warm_plain_s=t_warm_plain,
                                                           speedup=t_cold / t_warm, iterations_cold=it_c,
                                                           iterations_warm=it_w, efolds_cold=e_cold,
                                                           efolds_warm=e_warm, r0_cold=r0_c, r0_warm=r0_w),
                                tolerance=tol_rows))
    print(f"-> {path}")
    return rows


def tolerance_sweep(n, tols=(1e-4, 1e-6, 1e-8, 1e-10), *, have_tamaas=True, have_cm=True):
    """Grid x tolerance: time against the error of the mean gap and the contact area, for each code at each of
    its own tolerances (the codes define them differently; equal *error* is what compares).  Reference: this
    solver at tol 1e-13 on the same surface."""
    s = surface(n)
    P = 0.02 * s.psd.rms_slope
    ref = ContactSolver(s.heights, s.size, E_r=1.0, tol=1e-13).solve(pressure=P)

    def error(area, gap):
        return max(abs(area / ref.area_fraction - 1), abs(gap / ref.mean_gap - 1), 1e-16)

    out = []
    print(f"tolerance sweep at {n}^2 (error: max of |dA/A|, |du/u| against ours at 1e-13):")
    for tol in tols:
        solver = ContactSolver(s.heights, s.size, E_r=1.0, tol=tol)
        rep = _repeat(n)
        t, r = warm_best(lambda: _ours(solver, P), rep)
        row = dict(n=n, tol=tol, repeat=rep, ours_s=t, ours_err=error(r.area_fraction, r.mean_gap))
        if have_tamaas:
            t_tm, (a, u) = warm_best(lambda: tamaas_solve(s, P, tol), rep)
            row.update(tamaas_s=t_tm, tamaas_err=error(a, u))
        if have_cm:
            t_cm, (a, u) = warm_best(lambda: contactmechanics_solve(s, P, tol), rep)
            row.update(cm_s=t_cm, cm_err=error(a, u))
        out.append(row)
        print(f"  tol {tol:7.0e}: ours {row['ours_s']:6.2f} s err {row['ours_err']:8.1e}"
              + (f" | tamaas {row['tamaas_s']:6.2f} s err {row['tamaas_err']:8.1e}" if have_tamaas else "")
              + (f" | CM {row['cm_s']:6.2f} s err {row['cm_err']:8.1e}" if have_cm else ""), flush=True)
    return out


if __name__ == "__main__":
    run()
