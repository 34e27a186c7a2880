"""Analytic (Persson) flow and shear-stress factors for the PSD families of the paper's Fig. 4 (Figs. 5-8).

Reference spectrum (Sec. 2.4): q0 = 2e3, qr = 2e5, q1 = 7.8e9 1/m, H = 0.8, h_rms = 1 um, E_r = 6.67 MPa.
Families: h_rms x 0.1 / x 10 (Fig. 4b), q0 x 10 and q1 / 10 (Fig. 4c), H = 0.6 / 0.4 (Fig. 4d), and the
Tripp number at fixed angular-averaged spectrum.  Every table runs over u/h_rms = 0.02 .. 8 (60 rows).

Gap cutoff: a fixed 1 nm (molecular) length for every family.  <1/u> diverges logarithmically at u -> 0,
so a cutoff proportional to h_rms would make phi_f(u/h_rms) exactly invariant under height scaling; the
paper's Fig. 6a (phi_f grows with h_rms) needs the physical one.

Figures: ``fig5_flow_factors.png`` (phi_p, 1 + phi_s h_rms/u), ``fig6_shear_factors.png`` (phi_f, phi_fs),
``fig7_gap_distribution.png`` (P(u): the rim of the contacts dominates <1/u>), ``fig8_phi_fp.png``.
The store ``persson_factors.h5`` holds every table (written atomically; the whole study takes ~2 s).
"""
from __future__ import annotations

import json
from pathlib import Path

import h5py
import numpy as np

from homog import SelfAffinePSD
from homog.factors import FactorTable
from homog.io import atomic_h5, provenance
from meanfield.flowfactors import PerssonFactors

E_R = 6.67e6  # Pa
REFERENCE = dict(q0=2e3, qr=2e5, q1=7.8e9, hurst=0.8, hrms=1e-6)
GAP_CUTOFF = 1e-9  # m
U_OVER_H = np.geomspace(0.02, 8.0, 60)

# family name -> changes to the reference spectrum (paper Fig. 4 b-d, and the Tripp number of Fig. 5c/6d/8b)
FAMILIES = {
    "reference": {},
    "hrms_0.1um": dict(hrms=1e-7),
    "hrms_10um": dict(hrms=1e-5),
    "q0_x10": dict(q0=2e4),
    "q1_div10": dict(q1=7.8e8),
    "H_0.6": dict(hurst=0.6),
    "H_0.4": dict(hurst=0.4),
    "tripp_0.125": dict(tripp=0.125),
    "tripp_0.333": dict(tripp=1 / 3),
    "tripp_3": dict(tripp=3.0),
    "tripp_8": dict(tripp=8.0),
}


def psd_of(family) -> SelfAffinePSD:
    return SelfAffinePSD(**{**REFERENCE, **FAMILIES[family]})


def compute(family, *, u_over_h=U_OVER_H, gap_cutoff=GAP_CUTOFF, shear="paper") -> FactorTable:
    psd = psd_of(family)
    return PerssonFactors(psd=psd, E_r=E_R, gap_cutoff=gap_cutoff).table(u_over_h * psd.hrms, shear=shear)


def run(out_dir, *, families=tuple(FAMILIES), log=print, plot=True):
    """All families -> ``persson_factors.h5`` (+ figures).  Cheap enough to recompute every time."""
    out_dir = Path(out_dir)
    store = out_dir / "persson_factors.h5"
    with atomic_h5(store) as f:
        f.attrs["study"] = "persson_factors"
        f.attrs["provenance"] = json.dumps(provenance())
        f.attrs["E_r"] = E_R
        f.attrs["gap_cutoff"] = GAP_CUTOFF
        for name in families:
            for shear in ("paper", "emt"):
                compute(name, shear=shear).to_hdf5(f.create_group(f"{name}/{shear}"))
    log(f"Persson factor tables for {len(families)} spectra -> {store}")
    if plot:
        plot_all(store, out_dir)
    return store


def load(store, shear="paper") -> dict:
    with h5py.File(store) as f:
        return {k: FactorTable.from_hdf5(f[k][shear]) for k in f}


def _style(name):
    return dict(reference=("k", "-"), hrms_0_1um=("C0", "-"), hrms_10um=("C3", "-"), q0_x10=("C2", ":"),
                q1_div10=("C1", ":"), H_0_6=("C4", "-"), H_0_4=("C5", "-"), tripp_0_125=("C3", "-"),
                tripp_0_333=("C1", "-"), tripp_3=("C2", "-"), tripp_8=("C0", "-")).get(name.replace(".", "_"),
                                                                                       ("0.5", "-"))


def _panels(plt, T, groups, curves, *, ylabel, title, path, yscale="linear"):
    """One figure, one panel per (title, variants) group; ``curves``: (column function, line style, label)."""
    fig, ax = plt.subplots(1, len(groups), figsize=(4.3 * len(groups) + 1, 4.2), sharey=True, squeeze=False)
    for a, (sub, names) in zip(ax[0], groups):
        for n in names:
            t = T[n]
            c, ls = _style(n) if n != "reference" else ("k", "-")
            for fn, style, lab in curves:
                a.plot(t.u_over_h, fn(t), color=c, ls=ls if style == "-" else style,
                       label=f"{lab} {_label(n)}" if lab else (None if len(curves) > 1 else _label(n)))
        a.set_xscale("log")
        a.set_yscale(yscale)
        a.set_title(sub)
        a.set_xlabel("ū / h_rms")
        a.grid(alpha=0.3)
        a.legend(fontsize=7)
    ax[0][0].set_ylabel(ylabel)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _label(n):
    return "γ = 1, reference" if n == "reference" else n.replace("_", " ")


def plot_all(store, out_dir):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    T = load(store)
    out_dir = Path(out_dir)
    tripp = ("tripp_0.125", "tripp_0.333", "reference", "tripp_3", "tripp_8")
    _panels(plt, T, (("(a) h_rms, q0, q1", ("reference", "hrms_0.1um", "hrms_10um", "q0_x10", "q1_div10")),
                     ("(b) Hurst exponent", ("reference", "H_0.6", "H_0.4")), ("(c) Tripp number", tripp)),
            ((lambda t: t.phi_p_xx, "-", "φp"), (lambda t: 1 + t.phi_s / t.u_over_h, "--", None)),
            ylabel="φp (solid), 1 + φs h_rms/ū (dashed)",
            title="Fig. 5 (Persson theory, Bruggeman effective medium, case A)", path=out_dir / "fig5_flow_factors.png")
    _panels(plt, T, (("(a) h_rms, q0", ("reference", "hrms_0.1um", "hrms_10um", "q0_x10")),
                     ("(b) q1", ("reference", "q1_div10")), ("(c) Hurst exponent", ("reference", "H_0.6", "H_0.4")),
                     ("(d) Tripp number", ("tripp_0.125", "reference", "tripp_8"))),
            ((lambda t: t.phi_f, "-", "φf"), (lambda t: t.phi_fs, "--", None)),
            ylabel="φf (solid, eq 15), φfs (dashed, eq 19)", yscale="log",
            title=f"Fig. 6 (Persson theory; gap cutoff {GAP_CUTOFF * 1e9:g} nm)", path=out_dir / "fig6_shear_factors.png")
    _panels(plt, T, (("(a) h_rms, q0, q1, H", ("reference", "hrms_0.1um", "hrms_10um", "q0_x10", "q1_div10", "H_0.6",
                                               "H_0.4")), ("(b) Tripp number", tripp)),
            ((lambda t: t.phi_fp, "-", None),), ylabel="φfp (eq 20)", title="Fig. 8 (Persson theory)",
            path=out_dir / "fig8_phi_fp.png")
    _plot_fig7(plt, out_dir)


def _plot_fig7(plt, out_dir):
    # Fig. 7: where <1/u> comes from -- P(u) u on log axes at three separations of the reference surface
    pf = PerssonFactors(psd=psd_of("reference"), E_r=E_R, gap_cutoff=GAP_CUTOFF)
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
    for uh, c in ((0.3, "C3"), (1.0, "C0"), (3.0, "C2")):
        p = float(pf.gaps.pressure(uh * 1e-6)[0])
        d = pf.gaps.distribution(p)
        u, P = d.density()
        ax[0].loglog(u * 1e9, P * u, color=c, label=f"ū/h = {uh:g}, A/A0 = {d.contact_fraction:.2g}")
        contrib = np.cumsum((d.mass / u)[::-1])[::-1] / np.sum(d.mass / u)
        ax[1].semilogx(u * 1e9, contrib, color=c, label=f"ū/h = {uh:g}")
    ax[0].set_ylim(1e-5, 3)
    ax[0].set_xlabel("u [nm]")
    ax[0].set_ylabel("u P(u)")
    ax[0].set_title("gap distribution (contact delta not drawn)")
    ax[1].set_xlabel("u [nm]")
    ax[1].set_ylabel("share of <1/u> from gaps above u")
    ax[1].axvline(10, color="0.5", ls=":")
    ax[1].set_title("Fig. 7: the rim (u < 10 nm) carries <1/u>")
    for a in ax:
        a.grid(alpha=0.3)
        a.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(Path(out_dir) / "fig7_gap_distribution.png", dpi=110)
    plt.close(fig)

