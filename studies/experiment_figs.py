"""The experiment of Secs. 3-6 on the theory side: the paper's Figs. 18-23 (Persson factors, case B).

O-ring cord r = 2.5 mm, 40 mm long (E = 9 MPa, nu = 0.5 -> E_r = 12 MPa) on ground / sandblasted steel,
HLP 46 oil (eta = 0.120 Pa s), tau1 = 13.5 MPa in the area of real contact; the roughness is on the sliding
steel (case B: phi_s > 0, the valleys carry fluid into the contact).  Spectra: q0 = 2e3, qr = 2e5 1/m,
D_f = 2.2 (H = 0.8), q1 set by an rms slope of 1.3; cylinder 3 isotropic with h_rms = 1.0 um, cylinder 2
ground across the sliding (gamma = 1/8) with h_rms = 0.6 um.

* Fig. 18: phi_p and phi_s of cylinder 3 for three cut-offs q1 = 5.9e6, 5.9e8, 5.9e10 1/m (the caption lists
  5.9e8 twice; the text says the three span "three decades in length scale").
* Fig. 19: mu(v) of cylinder 3 at the three loads 31.1, 93.3, 155.5 N (the paper's curve for 155.5 N stops
  short "due to a numerical instability"; ours runs over the whole range).
* Fig. 20: mu(v) at 31.1 N for the three cut-offs, tau1 scaled so that tau1 A/A0 at the mean Hertz pressure
  equals the rms-slope spectrum's (the paper adjusts it "so the friction force in the boundary lubrication
  region is (nearly) the same").
* Figs. 21, 22: phi_p and phi_s of cylinder 2's spectrum for gamma = 1, 8, 1/8.
* Fig. 23: mu(v) at 31.1 N for cylinder 2 (gamma = 1/8) and cylinder 3.

The measured speeds (2.5-25 mm/s) are shaded; the measured friction itself is not tabulated in the paper's
text, so it is not drawn.  ``python -m studies.experiment_figs --out results`` (about a minute on one core)
writes ``experiment_figs.h5`` (every table and curve, atomically) and ``fig18 ... fig23`` PNGs.
"""
from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import h5py
import numpy as np

from homog import SelfAffinePSD
from homog.factors import FactorTable
from homog.io import atomic_h5, provenance
from meanfield import LineContact, persson_table
from meanfield.linecontact import hertz_line
from meanfield.persson import PerssonContact

E_R = 12e6  # Pa: 9 MPa / (1 - 0.5^2)
CORD = dict(radius=2.5e-3, E_r=E_R, eta=0.120)
LENGTH = 0.040  # m, cord length: loads per unit length are F_N / LENGTH
TAU1 = 13.5e6  # Pa
LOADS_N = (31.1, 93.3, 155.5)
SPECTRUM = dict(q0=2e3, qr=2e5, hurst=0.8)
CYLINDER_3 = dict(hrms=1.0e-6, rms_slope=1.3)
CYLINDER_2 = dict(hrms=0.6e-6, rms_slope=1.3, tripp=0.125)
Q1_FIG18 = (5.9e6, 5.9e8, 5.9e10)
U_OVER_H = np.geomspace(0.02, 8.0, 80)
MEASURED = (2.5e-3, 25e-3)  # m/s


def _table(**psd) -> FactorTable:
    p = SelfAffinePSD(**SPECTRUM, **psd)
    return persson_table(p, E_r=E_R, separations=U_OVER_H * p.hrms, case="B")


def _tau_for_same_boundary_friction(psd_kw, ref_kw, load):
    """tau1 with tau1 A/A0 (at the mean Hertz pressure) equal to the reference spectrum's (Fig. 20)."""
    a, _ = hertz_line(load=load, radius=CORD["radius"], E_r=E_R)
    p_mean = load / (2 * a)
    area = [float(PerssonContact(psd=SelfAffinePSD(**SPECTRUM, **kw), E_r=E_R).area_fraction(p_mean))
            for kw in (psd_kw, ref_kw)]
    return TAU1 * area[1] / area[0]


def run(out_dir, *, speeds=(1e-4, 0.1, 16), nodes=201, log=print, plot=True):
    """Every table and Stribeck curve of Figs. 18-23 -> ``experiment_figs.h5`` (+ figures)."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    sp = np.geomspace(*speeds)
    t0 = time.perf_counter()
    tables = {"cyl3": _table(**CYLINDER_3)}
    for q1 in Q1_FIG18:
        tables[f"cyl3_q1_{q1:.1e}"] = _table(hrms=CYLINDER_3["hrms"], q1=q1)
    for g in (1.0, 8.0, 0.125):
        tables[f"cyl2_gamma_{g:g}"] = _table(**{**CYLINDER_2, "tripp": g})
    curves = {}

    def stribeck(name, table, load_n, tau1):
        lc = LineContact(**CORD, load=load_n / LENGTH, tau1=tau1, factors=table, case="B", nodes=nodes)
        t = time.perf_counter()
        c = lc.stribeck(sp)
        curves[name] = dict(c, load_N=load_n, tau1=tau1)
        log(f"  {name}: {len(sp)} speeds in {time.perf_counter() - t:.1f} s, mu {c['mu'][0]:.3f} .. "
            f"{c['mu'][-1]:.3f}, balance <= {c['balance'].max():.1e}")

    for F in LOADS_N:  # Fig. 19
        stribeck(f"fig19_cyl3_{F:g}N", tables["cyl3"], F, TAU1)
    for q1 in Q1_FIG18:  # Fig. 20
        tau = _tau_for_same_boundary_friction(dict(hrms=CYLINDER_3["hrms"], q1=q1), CYLINDER_3, LOADS_N[0] / LENGTH)
        stribeck(f"fig20_q1_{q1:.1e}", tables[f"cyl3_q1_{q1:.1e}"], LOADS_N[0], tau)
    stribeck("fig23_cyl2", tables["cyl2_gamma_0.125"], LOADS_N[0], TAU1)  # Fig. 23 (cylinder 3: fig19 at 31.1 N)

    store = out_dir / "experiment_figs.h5"
    with atomic_h5(store) as f:
        f.attrs["study"] = "experiment_figs"
        f.attrs["provenance"] = json.dumps(provenance())
        f.attrs["parameters"] = json.dumps(dict(CORD, length=LENGTH, tau1=TAU1, spectrum=SPECTRUM, nodes=nodes,
                                                speeds=list(speeds)))
        for name, t in tables.items():
            t.to_hdf5(f.create_group(f"tables/{name}"))
        for name, c in curves.items():
            g = f.create_group(f"curves/{name}")
            g.attrs["load_N"], g.attrs["tau1"] = c["load_N"], c["tau1"]
            for k, v in c.items():
                if k in ("results", "load_N", "tau1"):
                    continue
                d = g.create_dataset(k, data=np.asarray(v, dtype=float))
                d.attrs["units"] = dict(speed="m/s", h_min="m", h_central="m").get(k, "1")
    log(f"experiment, Figs. 18-23 -> {store} ({time.perf_counter() - t0:.1f} s)")
    if plot:
        plot_all(store, out_dir)
    return store


def load(store):
    with h5py.File(store) as f:
        tables = {k: FactorTable.from_hdf5(f["tables"][k]) for k in f["tables"]}
        curves = {k: {d: f["curves"][k][d][()] for d in f["curves"][k]} | dict(f["curves"][k].attrs)
                  for k in f["curves"]}
    return tables, curves


def plot_all(store, out_dir) -> list:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    tables, curves = load(store)
    out_dir = Path(out_dir)
    paths = []

    def finish(fig, ax, xlabel, ylabel, title, path):
        ax.set_xscale("log")
        ax.set_xlabel(xlabel)
        ax.set_ylabel(ylabel)
        ax.set_title(title)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(path, dpi=110)
        plt.close(fig)
        paths.append(path)

    def factors(names, labels, title, path, column, ylabel):
        fig, ax = plt.subplots(figsize=(5.5, 4.2))
        for n, lab in zip(names, labels):
            ax.plot(tables[n].mean_gap * 1e6, column(tables[n]), label=lab)
        finish(fig, ax, "mean separation ū [µm]", ylabel, title, path)

    def stribeck(names, labels, title, path):
        fig, ax = plt.subplots(figsize=(5.5, 4.2))
        ax.axvspan(*MEASURED, color="0.9", label="measured speeds")
        for n, lab in zip(names, labels):
            ax.plot(curves[n]["speed"], curves[n]["mu"], "-", label=lab)
        finish(fig, ax, "sliding speed v [m/s]", "friction coefficient μ", title, path)

    q1n = [f"cyl3_q1_{q:.1e}" for q in Q1_FIG18]
    q1l = [f"q1 = {q:.1e} 1/m" for q in Q1_FIG18]
    fig, ax = plt.subplots(1, 2, figsize=(10, 4.2))
    for n, lab in zip(q1n, q1l):
        t = tables[n]
        ax[0].plot(t.mean_gap * 1e6, t.phi_p_xx, label=lab)
        ax[1].plot(t.mean_gap * 1e6, t.phi_s, label=lab)
    for a, yl in zip(ax, ("φp", "φs (case B)")):
        a.set_xscale("log")
        a.set_xlabel("mean separation ū [µm]")
        a.set_ylabel(yl)
        a.grid(alpha=0.3)
        a.legend(fontsize=8)
    fig.suptitle("Fig. 18: flow factors of cylinder 3 (isotropic, h_rms = 1 µm) for three cut-offs q1")
    fig.tight_layout()
    fig.savefig(out_dir / "fig18_cylinder3_factors.png", dpi=110)
    plt.close(fig)
    paths.append(out_dir / "fig18_cylinder3_factors.png")
    stribeck([f"fig19_cyl3_{F:g}N" for F in LOADS_N], [f"F_N = {F:g} N" for F in LOADS_N],
             "Fig. 19: cylinder 3, three loads (τ1 = 13.5 MPa)", out_dir / "fig19_cylinder3_loads.png")
    stribeck([f"fig20_q1_{q:.1e}" for q in Q1_FIG18],
             [f"{lab}, τ1 = {curves[f'fig20_q1_{q:.1e}']['tau1'] / 1e6:.3g} MPa" for q, lab in zip(Q1_FIG18, q1l)],
             "Fig. 20: cylinder 3, 31.1 N, cut-off q1 (same boundary friction)", out_dir / "fig20_cutoff.png")
    g = ("cyl2_gamma_1", "cyl2_gamma_8", "cyl2_gamma_0.125")
    gl = ("γ = 1", "γ = 8", "γ = 1/8 (the cylinder)")
    factors(g, gl, "Fig. 21: φp, cylinder 2 (h_rms = 0.6 µm)", out_dir / "fig21_cylinder2_phi_p.png",
            lambda t: t.phi_p_xx, "φp")
    factors(g, gl, "Fig. 22: φs (case B), cylinder 2", out_dir / "fig22_cylinder2_phi_s.png",
            lambda t: t.phi_s, "φs")
    stribeck(("fig23_cyl2", "fig19_cyl3_31.1N"), ("cylinder 2 (γ = 1/8, 0.6 µm)", "cylinder 3 (isotropic, 1 µm)"),
             "Fig. 23: 31.1 N", out_dir / "fig23_cylinders.png")
    return paths


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m studies.experiment_figs", description=__doc__.split("\n")[0])
    ap.add_argument("--out", default="results", help="output folder (default: results)")
    ap.add_argument("--nodes", type=int, default=201, help="line-contact mesh nodes (default 201)")
    a = ap.parse_args(argv)
    run(a.out, nodes=a.nodes)


if __name__ == "__main__":
    main()
