"""Rigid-mode flow factors against Patir & Cheng's fits, on their own surface class, over the sampling.

Patir & Cheng (1978, 1979) fitted their pressure and shear flow factors on rigid Gaussian surfaces with an
isotropic exponential autocorrelation exp(-r/xi) (``homog.reference.exponential_acf_heights``).  That spectrum
has no smallest scale, so a sampled surface, and its factors, depend on the points per correlation length.
This study keeps 64 correlation lengths per side and samples them with 4, 8 and 16 points (256^2, 512^2,
1024^2), and at each nominal separation h/sigma = 1.5 .. 16 (gap u = max(h - z, 0), rigid) it computes

* the pressure flow factor in PC's convention, phi_x = phi_p (u_mean / h)^3 (flux = -phi_x h^3/12 eta dp/dx),
  against 1 - 0.9 exp(-0.56 h/sigma);
* the shear flow factor Phi_s (rough surface moving: case B, normalised by sigma) against PC's fit, and against
  the exact large-separation asymptote 3 D sigma / u_mean (D = <qx^2/q^2> of each sample).

Writes ``patir_cheng.h5`` (every seed's factors, with provenance), ``patir_cheng.md`` (the table of seed means
and standard errors) and ``patir_cheng.png``.  About a minute on one core:
``python -m studies.patir_cheng --out DIR``.

``--discretisation lattice`` puts the class on the grid as Patir's (1978) generator does, with the ACF exact at
the grid lags and the power beyond Nyquist aliased, instead of the continuum spectrum truncated at Nyquist
(``exponential_acf_heights``); its files are ``patir_cheng_lattice.*``.
"""
from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from homog import cell_factors
from homog.io import atomic_h5, provenance
from homog.reference import exponential_acf_heights, patir_cheng_pressure, patir_cheng_shear

from .plots import save_figure

SEPARATIONS = (1.5, 2.0, 3.0, 4.0, 5.0, 6.0, 8.0, 12.0, 16.0)  # nominal h / sigma
SAMPLINGS = ((4, 256, 3), (8, 512, 3), (16, 1024, 2))  # (points per correlation length, grid, seeds)


def samplings_of(points) -> tuple:
    """(points, grid, seeds) for a comma-separated list of points per correlation length (64 per side)."""
    try:
        pts = [int(v) for v in str(points).split(",")]
    except ValueError:
        raise ValueError(f"points={points!r}: must be comma-separated integers >= 2") from None
    for v in pts:
        if not 2 <= v <= 32:
            raise ValueError(f"points={v}: must be between 2 and 32 points per correlation length")
    return tuple((v, 64 * v, 3 if v < 16 else 2) for v in pts)


def anisotropy_D(z) -> float:
    """<qx^2/q^2> over the sample's own power spectrum (1/2 for an isotropic class, up to sampling)."""
    n0, n1 = z.shape
    power = np.abs(np.fft.fft2(z)) ** 2
    qx = np.fft.fftfreq(n0)[:, None] * n0
    q2 = qx ** 2 + (np.fft.fftfreq(n1)[None, :] * n1) ** 2
    q2[0, 0] = 1.0
    return float((power * qx ** 2 / q2).sum() / power.sum())


def sample(points, n, seeds, separations=SEPARATIONS, log=print, discretisation="truncated") -> dict:
    """Factors of every seed at every separation (arrays of shape (seeds, separations))."""
    out = {k: np.empty((seeds, len(separations))) for k in ("phi_x", "Phi_s", "mean_gap")}
    D = np.empty(seeds)
    t0 = time.perf_counter()
    for seed in range(seeds):
        z = exponential_acf_heights((n, n), (1.0, 1.0), correlation_length=points / n, seed=seed,
                                    discretisation=discretisation)
        D[seed] = anisotropy_D(z)
        for j, H in enumerate(separations):
            g = np.maximum(H - z, 0.0)
            f = cell_factors(g, (1.0, 1.0), hrms=1.0, case="B", directions=("x",))
            out["phi_x"][seed, j] = f.phi_p[0, 0] * (g.mean() / H) ** 3
            out["Phi_s"][seed, j] = f.phi_s
            out["mean_gap"][seed, j] = g.mean()
        log(f"  {points} points per correlation length ({n}^2): seed {seed} done "
            f"({time.perf_counter() - t0:.1f} s)")
    out["D"] = D
    out["seconds"] = time.perf_counter() - t0
    return out


def _mean_se(a):
    m = a.mean(axis=0)
    se = a.std(axis=0, ddof=1) / np.sqrt(a.shape[0]) if a.shape[0] > 1 else np.zeros_like(m)
    return m, se


def summary(r, separations=SEPARATIONS) -> dict:
    """Seed means, standard errors and the ratios to the fits and the asymptote."""
    H = np.asarray(separations)
    px, px_se = _mean_se(r["phi_x"])
    ps, ps_se = _mean_se(r["Phi_s"])
    asym = 3 * r["D"].mean() / r["mean_gap"].mean(axis=0)
    return dict(H=H, phi_x=px, phi_x_se=px_se, Phi_s=ps, Phi_s_se=ps_se, asymptote=asym,
                phi_x_vs_fit=px / patir_cheng_pressure(H) - 1, Phi_s_vs_fit=ps / patir_cheng_shear(H) - 1,
                Phi_s_vs_asymptote=ps / asym - 1)


def run(out_dir, *, samplings=SAMPLINGS, separations=SEPARATIONS, log=print, discretisation="truncated") -> dict:
    out_dir = Path(out_dir)
    stem = file_stem(discretisation)
    res = {}
    for points, n, seeds in samplings:
        res[points] = dict(n=n, seeds=seeds, raw=sample(points, n, seeds, separations, log=log,
                                                        discretisation=discretisation))
        res[points]["sum"] = summary(res[points]["raw"], separations)
    with atomic_h5(out_dir / f"{stem}.h5") as f:
        f.attrs["study"] = "patir_cheng"
        f.attrs["discretisation"] = discretisation
        f.attrs["provenance"] = json.dumps(provenance())
        f["separations"] = np.asarray(separations)
        for points, r in res.items():
            g = f.create_group(f"points_{points}")
            g.attrs["grid"] = r["n"]
            g.attrs["correlation_lengths_per_side"] = r["n"] // points
            for k, v in r["raw"].items():
                g[k] = v
    (out_dir / f"{stem}.md").write_text(table_markdown(res, discretisation))
    plot(res, out_dir / f"{stem}.png", discretisation)
    return res


_HOW = {"truncated": "continuum spectrum truncated at Nyquist", "lattice": "ACF exact at the grid lags (aliased)"}


def file_stem(discretisation) -> str:
    """``patir_cheng`` for the default surfaces, ``patir_cheng_<discretisation>`` otherwise."""
    if discretisation not in _HOW:
        raise ValueError(f"discretisation={discretisation!r}: must be one of {tuple(_HOW)}")
    return "patir_cheng" if discretisation == "truncated" else f"patir_cheng_{discretisation}"


def table_markdown(res, discretisation="truncated") -> str:
    lines = ["# Rigid-mode flow factors against Patir & Cheng's fits (Gaussian heights, exponential ACF)", "",
             f"Surfaces: {_HOW[discretisation]}.", "",
             "ours/PC − 1 (seed mean ± standard error); the last rows: Φs against the exact asymptote 3D σ/ū.", ""]
    for name, key in (("pressure flow factor φx", "phi_x"), ("shear flow factor Φs (case B)", "Phi_s")):
        any_sum = next(iter(res.values()))["sum"]
        lines += [f"## {name}", "", "| points per ξ (grid, seeds) | " +
                  " | ".join(f"h/σ = {h:g}" for h in any_sum["H"]) + " |", "|---" * (len(any_sum["H"]) + 1) + "|"]
        for points, r in res.items():
            s = r["sum"]
            cells = [f"{100 * d:+.1f} ± {100 * e / v:.1f} %" for d, e, v in
                     zip(s[f"{key}_vs_fit"], s[f"{key}_se"], s[key])]
            lines.append(f"| {points} ({r['n']}², {r['seeds']}) | " + " | ".join(cells) + " |")
        lines.append("")
    lines += ["## Φs against the asymptote 3D σ/ū", "", "| points per ξ | " +
              " | ".join(f"h/σ = {h:g}" for h in any_sum["H"]) + " |", "|---" * (len(any_sum["H"]) + 1) + "|"]
    for points, r in res.items():
        lines.append(f"| {points} | " + " | ".join(f"{100 * d:+.1f} %" for d in r["sum"]["Phi_s_vs_asymptote"])
                     + " |")
    return "\n".join(lines) + "\n"


def plot(res, path, discretisation="truncated"):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(1, 3, figsize=(15, 4.5))
    Hf = np.linspace(1.2, 6, 200)  # the fits' range; beyond it dashed
    He = np.linspace(6, 16, 100)
    for a, fit in ((ax[0], patir_cheng_pressure), (ax[1], patir_cheng_shear)):
        a.plot(Hf, fit(Hf), "k-", label="Patir & Cheng fit")
        a.plot(He, fit(He), "k--", lw=0.8, label="the fit beyond h/σ = 6")
    for (points, r), c in zip(res.items(), ("C3", "C1", "C0")):
        s = r["sum"]
        lab = f"{points} points per ξ ({r['n']}²)"
        ax[0].errorbar(s["H"], s["phi_x"], yerr=s["phi_x_se"], fmt="o", color=c, ms=4, label=lab)
        ax[1].errorbar(s["H"], s["Phi_s"], yerr=s["Phi_s_se"], fmt="o", color=c, ms=4, label=lab)
        ax[1].plot(s["H"], s["asymptote"], ":", color=c)
        fit_range = s["H"] <= 6
        ax[2].plot(s["H"][fit_range], 100 * s["Phi_s_vs_fit"][fit_range], "o-", color=c,
                   label=f"vs fit, {points} points per ξ")
        ax[2].plot(s["H"], 100 * s["Phi_s_vs_asymptote"], "s:", color=c, ms=3,
                   label=f"vs 3D σ/ū, {points} points per ξ")
    ax[0].set_title("pressure flow factor φx (nominal h)")
    ax[1].set_title("shear flow factor Φs (dotted: 3D σ/ū)")
    ax[1].set_yscale("log")
    ax[2].set_title("Φs: ours / reference − 1 (the fit up to h/σ = 6)")
    ax[2].set_ylabel("%")
    ax[2].set_ylim(-15, 25)
    ax[2].axhline(0, color="k", lw=0.5)
    for a in ax:
        a.set_xlabel("h / σ")
        a.grid(alpha=0.3)
        a.legend(fontsize=7)
    fig.suptitle("Rigid Gaussian surfaces with exponential autocorrelation, 64 correlation lengths per side "
                 f"({_HOW[discretisation]})")
    save_figure(fig, path)


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m studies.patir_cheng", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default="results")
    ap.add_argument("--discretisation", choices=tuple(_HOW), default="truncated",
                    help="how the class is put on the grid (default: %(default)s)")
    ap.add_argument("--points", default="4,8,16",
                    help="points per correlation length, comma-separated; 64 correlation lengths per side, "
                         "3 seeds (2 from 16 points on) (default: %(default)s)")
    a = ap.parse_args(argv)
    run(a.out, discretisation=a.discretisation, samplings=samplings_of(a.points))
    print(Path(a.out, f"{file_stem(a.discretisation)}.md").read_text())


if __name__ == "__main__":
    main()
