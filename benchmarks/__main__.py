"""``python -m benchmarks [NAME ...]``: run benchmarks (default: all), print ratios, write JSON and figures.

Each benchmark prints its table and writes ``benchmarks/results/NAME.json`` (machine, library versions and thread
settings recorded with the numbers) and an error-against-time PNG; ``plot`` redraws the PNGs from the JSON files.
Peers (tamaas, ContactMechanics, SurfaceTopography, ReynoldsFlow: ``pip install -e ".[peers]"``) are measured in
the same run where they are installed, with the same warm-up and repetitions as this project's solvers.
Run on one thread for numbers comparable with the README: ``OMP_NUM_THREADS=1 python -m benchmarks contact``.
"""
import argparse
import importlib
import sys

# name -> (what it measures, {environment variable: meaning and default}).  tests/test_benchmarks.py checks that
# every BENCH_* variable a benchmark reads is listed here.
BENCHMARKS = {
    "surfaces": ("surface generation 1024^2-4096^2, pyFFTW against numpy, error of h_rms and slope", {}),
    "contact": ("elastic contact 512^2-2048^2 against Tamaas and ContactMechanics; load paths; tolerance sweep", {
        "BENCH_CONTACT_SIZES": "grids, comma-separated (default 512,1024,2048)",
        "BENCH_CONTACT_REPEAT": "timed runs per code after one untimed warm-up, best kept "
                                "(default 2 up to 1024^2, 1 above)",
    }),
    "reynolds": ("Reynolds cell problems against ReynoldsFlow and cholespy; towards percolation; realizations", {
        "BENCH_REYNOLDS_SIZES": "grids, comma-separated (default 128,256,512,1024)",
        "BENCH_REYNOLDS_BAND": "grid on which the band limit q1 is resolved (default: the smallest size)",
        "BENCH_REYNOLDS_PEERS": "0 skips cholespy and ReynoldsFlow (default 1)",
    }),
    "rim": ("grid convergence of phi_f, phi_fs and the contact areas at fixed physics: the rim quadrature against "
            "cell-centred sums, one Fourier-resampled surface", {
        "BENCH_RIM_SIZES": "grids, comma-separated (default 128,256,512,1024)",
        "BENCH_RIM_CUTOFFS": "gap cutoffs as fractions of h_rms, comma-separated (default 1e-2,1e-3)",
    }),
    "cellsize": ("cell-size convergence of the factors for anisotropic roughness (gamma = 8, 1/8, 1)", {
        "BENCH_CELLSIZE_TRIPP": "Tripp numbers, comma-separated (default 8,0.125,1)",
        "BENCH_CELLSIZE_CELLS": "per Tripp number, ';'-separated lists of KXxKY roll-off wavelengths "
                                "(default 1..16 along the long direction and one wider cell)",
        "BENCH_CELLSIZE_SEEDS": "surfaces per cell (default 4)",
    }),
    "multiscale": ("two-band contact against the direct solve of the same surface: run time, error of u and A/A0", {
        "BENCH_MULTISCALE_SIZE": "grid of the surface (default 512; q1 = n/8 2pi/L, split at q1/4)",
        "BENCH_MULTISCALE_SEEDS": "surfaces, comma-separated seeds (default 0)",
        "BENCH_MULTISCALE_LAW_ROWS": "rows of the fine band's load path (default 40)",
        "BENCH_MULTISCALE_FINE_CELL": "m of the fine band's own cell L/m (default 4)",
        "BENCH_MULTISCALE_BIAS": "1 adds the area-bias study of docs/multiscale.md (512^2 only; default 0); flow "
                                 "the two-band flow factors against the direct solve; phifs where the phi_fs bias "
                                 "comes from (its terms and regions, the spectral-gap twin, coarse grids); spectrum "
                                 "only the full-spectrum multiscale_table of the reference PSD (20 loads, with "
                                 "Persson's factors on the same rows)",
    }),
    "meanfield": ("Persson u(p) and a 200-row analytic factor table over 6.6 decades, time against error", {}),
    "linecontact": ("a 100-speed Stribeck curve, smooth and on Persson factors, time against error in mu", {}),
    "adaptive": ("the paper's Fig. 1 study: adaptive meshes against the best uniform Richardson at equal total error",
                 {"BENCH_ADAPTIVE_REPEATS": "interleaved repetitions of every strategy, the fastest kept (default 2)",
                  "BENCH_ADAPTIVE_SCENE": "fig1 (default) or cord: the O-ring cord's cylinder 2 at 31.1 / 93.3 / 155.5 N "
                                          "against the references on today's meshes"}),
    "accuracy": ("adaptive Stribeck curves at tol 1e-3 on the paper's cylinders against a 4x domain, 4x mesh reference",
                 {"BENCH_ACCURACY_CYLINDERS": "cylinders, comma-separated (default all: fig1_gamma_*, fig9_case_*, "
                                              "cord_*N_cylinder_*)",
                  "BENCH_ACCURACY_REFERENCE": "0: the adaptive curves, their ladders and estimates only, no reference "
                                              "(default 1)",
                  "BENCH_ACCURACY_MAX_NODES": "the adaptive curve's max_nodes, a NODE_LADDER entry from 201 (default: "
                                              "adaptive_stribeck's)",
                  "BENCH_ACCURACY_EDGE_REFERENCES": "all, or cylinders comma-separated: compute the references on "
                                                    "today's meshes (EDGE_REF_LEVELS; used wherever cached)"}),
    "stress": ("every parameter set of the paper through the line contact, 1e-6-10 m/s, failures counted", {}),
    "symmetry": ("random cells and contacts against the discrete problems' symmetries and exact solutions", {
        "BENCH_SYMMETRY_GAPS": "random gaps in the cell part (default 120)",
    }),
}
ALL = tuple(BENCHMARKS)


def _epilog() -> str:
    lines = ["benchmarks:"]
    for name, (what, env) in BENCHMARKS.items():
        lines.append(f"  {name:12s} {what}")
        for var, meaning in env.items():
            lines.append(f"  {'':12s}   {var}: {meaning}")
    lines += ["  plot         redraw the PNGs from benchmarks/results/*.json", "",
              "environment (every benchmark): OMP_NUM_THREADS=1 for one-thread numbers; the machine's facts and the "
              "thread settings are recorded in each JSON file"]
    return "\n".join(lines)


def parser() -> argparse.ArgumentParser:
    return argparse.ArgumentParser(prog="python -m benchmarks", description=__doc__, epilog=_epilog(),
                                   formatter_class=argparse.RawDescriptionHelpFormatter)


def main(argv=None):
    ap = parser()
    ap.add_argument("names", nargs="*", metavar="NAME", help="benchmarks to run (default: all) or 'plot'")
    names = ap.parse_args(sys.argv[1:] if argv is None else argv).names or list(ALL)
    if names == ["plot"]:
        from .plots import plot

        for p in plot():
            print(p)
        return
    unknown = [n for n in names if n not in ALL]
    if unknown:
        ap.error(f"unknown benchmark(s) {', '.join(map(repr, unknown))}; choose from {', '.join(ALL)} or plot")
    # the program, not the solves, chooses the process-wide settings (homog.runtime): the README's Reynolds
    # numbers were measured with freed memory kept between cells and one BLAS thread
    from homog import runtime

    runtime.configure(retain_freed_memory=True, blas_threads=1)
    for name in names:
        try:
            mod = importlib.import_module(f"benchmarks.{name}")
        except ModuleNotFoundError as e:
            print(f"== {name}: not available ({e})")
            continue
        print(f"== {name}")
        mod.run()
        from .plots import plot

        for p in plot([name]):
            print(f"-> {p}")


if __name__ == "__main__":
    main()
