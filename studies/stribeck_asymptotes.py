"""The numbers of docs/theory.md, §Mean-field Stribeck asymptotes: the minimal mean-field model's asymptotes against
LineContact, and what the minimal model leaves out of Persson's factors on the Fig. 1 cylinder.

``python -m studies.stribeck_asymptotes [hertz|dry|low|high|fig1 ...]`` (default: all) prints

* ``hertz``: the Hertz-limit v_t over the finite-roughness one at epsilon = 1.3e-2 / 1.3e-3 / 1.3e-4 (~1 min);
* ``dry``: the finite-roughness v_t on 401 / 801 / 1601 nodes (~30 s);
* ``low``: LineContact's fluid share over v / v_t at 1e-4 and 1e-3 v_t on 201 / 401 / 801 nodes (~2 min);
* ``high``: the high-speed split's relative errors at 0.2 / 0.3 / 0.5 m/s on 201 / 401 nodes (~10 s);
* ``transition``: the mixed-to-hydrodynamic crossing (contact part = viscous part) of the asymptote and of the
  rough solves at h_rms = 0.3 / 1 / 3 um, 201 nodes (~30 s);
* ``fig1``: mu with Persson's factors, with the contact law only, and with either kind of factor put back,
  gamma = 1 and 0.1, tau1 = 5 MPa, 301 nodes (~5 min).
"""
from __future__ import annotations

import argparse
import time

import numpy as np

from homog import SelfAffinePSD
from meanfield import LineContact, persson_table
from meanfield.asymptotes import (ContactOnly, ExponentialContact, boundary_transition_speed, dry_transition_speed,
                                  high_speed_split, hydrodynamic_transition_speed, rough_and_smooth_sweeps,
                                  solved_transition_speed)

FIG1 = dict(radius=2.5e-3, load=200.0, E_r=6.67e6, eta=0.1)
LAW = dict(beta=0.5, alpha=2.0, hrms=1e-6)
TAU1, AREA_P = 5e6, 1e7
PSD = dict(q0=2e3, qr=2e4, hurst=0.8, hrms=1e-5, rms_slope=1.5)  # studies/scenes/fig1.toml
U_OVER_H = np.concatenate([np.geomspace(0.02, 0.5, 30, endpoint=False), np.linspace(0.5, 6.0, 45)])


def _source(hrms=LAW["hrms"]):
    return ExponentialContact(**(LAW | dict(hrms=hrms)), E_r=FIG1["E_r"], area_pressure=AREA_P)


def hertz(log=print):
    for hrms in (1e-6, 1e-7, 1e-8):
        law = LAW | dict(hrms=hrms)
        hl = boundary_transition_speed(**FIG1, **law)
        d = dry_transition_speed(**FIG1, **law, nodes=401)
        log(f"h_rms = {hrms:.0e} m, epsilon = {hl.epsilon:.3e}: v_t Hertz = {hl.speed:.6g} m/s, finite roughness = "
            f"{d.speed:.6g} m/s, ratio {hl.speed / d.speed:.4f}")


def dry(log=print):
    for n in (401, 801, 1601):
        d = dry_transition_speed(**FIG1, **LAW, nodes=n)
        log(f"{n} nodes: v_t = {d.speed:.8g} m/s ({d.iterations} Newton iterations)")


def low(log=print):
    vt = dry_transition_speed(**FIG1, **LAW, nodes=801).speed
    for n in (201, 401, 801):
        lc = LineContact(**FIG1, tau1=TAU1, factors=_source(), nodes=n)
        prev = None
        for f in (1e-3, 1e-4):
            prev = lc.solve(f * vt, initial=prev)
            log(f"{n} nodes, v = {f:.0e} v_t: fluid share / (v / v_t) = {prev.fluid_load_fraction / f:.4f}")


def high(log=print):
    src = _source()
    for n in (201, 401):
        rough = LineContact(**FIG1, tau1=TAU1, factors=src, nodes=n)
        smooth = LineContact(**FIG1, tau1=TAU1, factors=None, nodes=n)
        pr = ps = None
        for v in (0.2, 0.3, 0.5):
            pr, ps = rough.solve(v, initial=pr), smooth.solve(v, initial=ps)
            h = high_speed_split(ps, source=src, load=FIG1["load"], tau1=TAU1)
            s = 1 - pr.fluid_load_fraction
            rc = pr.parts["adhesive"] / h["contact"] - 1
            rv = (pr.mu - pr.parts["adhesive"]) / h["viscous"] - 1
            k = rc / (s * ps.h_min / src.length)
            log(f"{n} nodes, {v} m/s: share s = {s:.3e}, contact part {rc:+.3e} (= {k:+.3f} s h_min/u_r), "
                f"viscous part {rv:+.3e} (= {rv / s:+.3f} s)")


def transition(log=print):
    for hrms in (3e-7, 1e-6, 3e-6):
        src = _source(hrms)
        # the crossing moves as u_r^(5/3) (h ~ v^0.6 at a crossing film of a few u_r): 0.137 m/s at 1 um
        guess = 0.137 * (hrms / 1e-6) ** 1.67
        speeds = np.geomspace(guess / 2.7, guess * 2.2, 9)
        R, S = rough_and_smooth_sweeps(speeds, source=src, **FIG1, tau1=TAU1, nodes=201)
        va = hydrodynamic_transition_speed(S, source=src, load=FIG1["load"], tau1=TAU1)
        vr, s = solved_transition_speed(R)
        log(f"h_rms = {hrms:.0e} m: crossing {va:.5g} m/s (asymptote), {vr:.5g} m/s (rough solves), "
            f"{va / vr - 1:+.4f} relative; contact share there {s:.3f}")


class _Keep(ContactOnly):
    """ContactOnly with some of the source's factors put back."""

    def __init__(self, source, keep):
        super().__init__(source)
        self.keep = tuple(keep)

    def interpolate(self, mean_gap, *, names=None, derivative=False, gap_cutoff=None):
        out = super().interpolate(mean_gap, names=names, derivative=derivative, gap_cutoff=gap_cutoff)
        back = [n for n in (names or self.keep) if n in self.keep]
        if back:
            out.update(self.source.interpolate(mean_gap, names=back, derivative=derivative))
        return out


def fig1(log=print):
    speeds = np.geomspace(1e-3, 10.0, 9)
    for tripp in (1.0, 0.1):
        tab = persson_table(SelfAffinePSD(**PSD, tripp=tripp), E_r=FIG1["E_r"], separations=U_OVER_H * PSD["hrms"])
        variants = dict(persson=tab, contact_only=ContactOnly(tab),
                        shear_factors_back=_Keep(tab, ("phi_f", "phi_fs", "phi_fp")),
                        flow_factors_back=_Keep(tab, ("phi_p_xx", "phi_s")))
        mu, share = {}, {}
        for k, src in variants.items():
            # the table's own cutoff on every variant (the convention these numbers were measured in, and one
            # that ContactOnly and _Keep apply alike; docs/theory.md, §Regularisation of the rim)
            c = LineContact(**FIG1, tau1=TAU1, factors=src, nodes=301, regularisation="table").stribeck(speeds)
            mu[k], share[k] = c["mu"], c["fluid_load_fraction"]
        log(f"gamma = {tripp}: v [m/s], mu of " + ", ".join(variants) + ", fluid share (persson, contact_only)")
        for i, v in enumerate(speeds):
            log(f"  {v:8.3g} " + " ".join(f"{mu[k][i]:.4f}" for k in variants)
                + f"   {share['persson'][i]:.3f} {share['contact_only'][i]:.3f}")


PARTS = dict(hertz=hertz, dry=dry, low=low, high=high, transition=transition, fig1=fig1)


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m studies.stribeck_asymptotes", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("parts", nargs="*", help="any of " + ", ".join(PARTS) + " (default: all)")
    args = ap.parse_args(argv)
    bad = [p for p in args.parts if p not in PARTS]
    if bad:
        ap.error(f"unknown part(s) {bad}: choose from {list(PARTS)}")
    for p in args.parts or list(PARTS):
        t = time.perf_counter()
        print(f"--- {p}")
        PARTS[p]()
        print(f"    ({time.perf_counter() - t:.1f} s)")


if __name__ == "__main__":
    main()
