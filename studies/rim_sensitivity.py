"""How much the rim's physics moves a Stribeck curve: the paper's Fig. 1 cylinder on Persson factors under the
default regularisation (shear-stress continuity: the rim ends where eta v / u reaches tau_L = tau1, never below a
boundary film u_b = 1 nm) with each of its two physical inputs at 0.1x and 10x, and under a boundary film of fixed
thickness (1 / 10 / 100 nm; 10 nm is the paper's convention, the table's own cutoff)
(docs/theory.md, §Regularisation of the rim).

Fig. 1's gamma = 1 surface (h_rms = 10 um, rms slope 1.5, H = 0.8, q0 = 2e3, qr = 2e4 1/m), R = 2.5 mm,
200 N/m, E_r = 6.67 MPa, eta = 0.1 Pa s, tau1 = 5 MPa, 25 speeds 1e-5-10 m/s on 301 nodes.  The default's wall
stress is tau(u) = min(eta v / max(u, u_b), tau_L), the real contact at tau1; a fixed boundary film instead lets
every gap below its thickness carry tau1.  Where the curves part, mu depends on these physical inputs, which the
user supplies -- not a numerical error.  ``python -m studies.rim_sensitivity --out results``
(about 2 min) writes ``rim_sensitivity.h5`` and ``rim_sensitivity.png``.
"""
from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from homog import SelfAffinePSD
from homog.io import atomic_h5, provenance
from meanfield import LineContact, persson_table

from .plots import save_figure

PSD = dict(q0=2e3, qr=2e4, hurst=0.8, hrms=1e-5, rms_slope=1.5)
CYLINDER = dict(radius=2.5e-3, load=200.0, E_r=6.67e6, eta=0.1, tau1=5e6)
U_OVER_H = np.concatenate([np.geomspace(0.02, 0.5, 30, endpoint=False), np.linspace(0.5, 6.0, 45)])
# the cutoff grid reaches 0.1 nm (1e-5 h_rms), the thinnest boundary film asked for, half a decade apart
CUTOFFS = PSD["hrms"] * 10.0 ** np.arange(-5.0, -0.9, 0.5)
NODES = 301
# name -> (LineContact keywords, legend); the first is the default
CASES = {
    "default": (dict(), r"shear continuity, $\tau_L = \tau_1$, $u_b$ = 1 nm (default)"),
    "rim_stress_x0.1": (dict(rim_stress=0.1 * CYLINDER["tau1"]), r"$\tau_L = 0.1\,\tau_1$"),
    "rim_stress_x10": (dict(rim_stress=10 * CYLINDER["tau1"]), r"$\tau_L = 10\,\tau_1$"),
    "boundary_film_x0.1": (dict(boundary_film=1e-10), r"$u_b$ = 0.1 nm"),
    "boundary_film_x10": (dict(boundary_film=1e-8), r"$u_b$ = 10 nm"),
    "film_1nm": (dict(regularisation=1e-9), "boundary film 1 nm"),
    "film_10nm": (dict(regularisation=1e-8), "boundary film 10 nm"),
    "film_100nm": (dict(regularisation=1e-7), "boundary film 100 nm"),
    "paper": (dict(regularisation="table"), "the paper's convention (table's 10 nm, area $A_1$ alone)"),
}


def curves(speeds, log=print):
    psd = SelfAffinePSD(**PSD)
    tab = persson_table(psd, E_r=CYLINDER["E_r"], separations=U_OVER_H * psd.hrms, gap_cutoffs=CUTOFFS)
    out = {}
    for name, (kw, _) in CASES.items():
        t = time.perf_counter()
        c = LineContact(**CYLINDER, factors=tab, nodes=NODES, **kw).stribeck(speeds)
        out[name] = dict(mu=c["mu"], couette=c["couette"], adhesive=c["adhesive"], h_min=c["h_min"],
                         gap_cutoff=np.array([np.nan if r.info["rim_cutoff"] is None else r.info["rim_cutoff"]
                                              for r in c["results"]]),
                         keywords=json.dumps(kw))
        log(f"{name:20s} mu = " + " ".join(f"{m:.3f}" for m in c["mu"][::4]) + f"  ({time.perf_counter() - t:.1f} s)")
    return out


def run(out_dir, *, speeds=None, log=print):
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    speeds = np.geomspace(1e-5, 10.0, 25) if speeds is None else np.asarray(speeds, float)
    res = curves(speeds, log=log)
    with atomic_h5(out_dir / "rim_sensitivity.h5") as f:
        f.attrs["provenance"] = json.dumps(provenance())
        f.attrs["psd"] = json.dumps(PSD)
        f.attrs["cylinder"] = json.dumps(CYLINDER)
        f.attrs["nodes"] = NODES
        f["speed"] = speeds
        f["speed"].attrs["unit"] = "m/s"
        for name, r in res.items():
            g = f.create_group(name)
            g.attrs["keywords"] = r["keywords"]
            g.attrs["legend"] = CASES[name][1]
            for k in ("mu", "couette", "adhesive", "h_min", "gap_cutoff"):
                g[k] = r[k]
            g["h_min"].attrs["unit"] = "m"
            g["gap_cutoff"].attrs["unit"] = "m (NaN: the table's own cutoff)"
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(1, 3, figsize=(15, 4.2))
    panels = ((ax[0], ("default", "rim_stress_x0.1", "rim_stress_x10", "boundary_film_x0.1", "boundary_film_x10"),
               "mu", "shear continuity: its inputs at 0.1x and 10x"),
              (ax[1], ("default", "film_1nm", "film_10nm", "film_100nm", "paper"), "mu",
               "against a boundary film of fixed thickness"),
              (ax[2], ("default", "rim_stress_x0.1", "rim_stress_x10", "film_10nm", "paper"), "couette",
               "the Couette (fluid-shear) part"))
    for a, names, key, title in panels:
        for name in names:
            a.semilogx(speeds, res[name][key], label=CASES[name][1], lw=2.2 if name == "default" else 1.2)
        a.set(xlabel="sliding speed (m/s)", ylabel=("friction coefficient $\\mu$" if key == "mu"
                                                    else "Couette part of $\\mu$"), title=title)
        a.legend(fontsize=7)
        a.grid(alpha=0.3)
    fig.suptitle("Fig. 1 cylinder, $\\gamma$ = 1, Persson factors: the rim's physics")
    path = save_figure(fig, out_dir / "rim_sensitivity.png")
    log(f"-> {path}")
    return res


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="results")
    run(ap.parse_args(argv).out)


if __name__ == "__main__":
    main()
