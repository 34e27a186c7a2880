"""Figures of a scene store (``homog plot STORE.h5``): what is drawn follows what the store holds.

* factor tables -> ``<name>_flow.png`` (phi_p, 1 + phi_s h_rms/u: paper Fig. 5), ``<name>_shear.png``
  (phi_f, phi_fs: Fig. 6), ``<name>_phi_fp.png`` (Fig. 8); numerical points with standard-error bars,
  analytic lines, one colour per variant;
* Stribeck curves -> ``<name>_stribeck.png``: friction coefficient and its parts, and the minimum film,
  against the sliding speed on log axes (Figs. 1, 9, 10, 18-23);
* profiles (``[stribeck] profiles = true``) -> ``<name>_profiles.png``: fluid and contact pressure and the
  mean separation across the contact at the slowest, a middle and the fastest speed, one row per variant.
"""
from __future__ import annotations

from pathlib import Path

import h5py
import numpy as np

from homog.factors import FactorTable


def _groups(store, names):
    """Panels as in the paper: amplitude and cut-offs | Hurst exponent | Tripp number; the unchanged base
    spectrum appears in each."""
    import json

    with h5py.File(store, "r") as f:
        scene = json.loads(f.attrs["scene"]) if "scene" in f.attrs else {}
    changes = scene.get("variants", {})
    label = dict(hrms="h_rms", C0="h_rms", q0="q0", q1="q1", qr="qr", hurst="Hurst exponent", rms_slope="rms slope",
                 tripp="Tripp number", anisotropy="anisotropy")
    panel = {}
    for v in names:
        ch = sorted(changes.get(v, {}), key=lambda k: list(label).index(k) if k in label else 99)
        panel[v] = label.get(ch[0], ch[0]) if ch else None
    order = [t for t in label.values() if t in panel.values()]
    titles = list(dict.fromkeys(order)) or ["all"]
    return {t: [v for v in names if panel[v] in (t, None) or t == "all"] for t in titles}


def _load(store):
    out = {}
    with h5py.File(store, "r") as f:
        name = str(f.attrs.get("study", Path(store).stem))
        for v in f:
            g = f[v]
            d = {}
            for k in ("numerical", "analytic"):
                if k in g:
                    d[k] = FactorTable.from_hdf5(g[k])
            if "stribeck" in g:
                gs = g["stribeck"]
                d["stribeck"] = {k: gs[k][()] for k in gs if isinstance(gs[k], h5py.Dataset)}
                if "profiles" in gs:
                    d["profiles"] = {k: gs["profiles"][k][()] for k in gs["profiles"]}
            out[v] = d
    return name, out


def save_figure(fig, path, *, dpi=110):
    """Lay out ``fig``, write it to ``path`` (format from the suffix) and close it; returns ``path``.

    The one way the studies write a figure: closing it at once keeps a long batch run from holding every
    figure's memory (matplotlib keeps open figures alive), and one dpi keeps the committed PNGs alike.
    """
    import matplotlib.pyplot as plt

    fig.tight_layout()
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return path


def plot(store, out_dir=None) -> list:
    """Draw every figure the store supports into ``out_dir`` (default: next to the store); returns paths."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    store = Path(store)
    out_dir = Path(out_dir) if out_dir is not None else store.parent
    out_dir.mkdir(parents=True, exist_ok=True)
    name, data = _load(store)
    colors = {v: f"C{i % 10}" for i, v in enumerate(data)}
    paths = []
    if any("numerical" in d or "analytic" in d for d in data.values()):
        panels = (("flow", [("phi_p_xx", "φp", "-"), ("phi_s", "1 + φs h_rms/ū", "--")], "linear", "Fig. 5"),
                  ("shear", [("phi_f", "φf", "-"), ("phi_fs", "φfs", "--")], "log", "Fig. 6"),
                  ("phi_fp", [("phi_fp", "φfp", "-")], "linear", "Fig. 8"))
        groups = _groups(store, list(data))
        for tag, cols, yscale, fig_name in panels:
            fig, axes = plt.subplots(1, len(groups), figsize=(5.2 * len(groups), 4.6), squeeze=False)
            for ax, (title, names) in zip(axes[0], groups.items()):
                for v in names:
                    d, c = data[v], colors[v]
                    for k, lab, ls in cols:
                        def y(t, k=k):
                            return 1 + t.phi_s / t.u_over_h if k == "phi_s" else t.columns[k]

                        if "analytic" in d:
                            t = d["analytic"]
                            ax.plot(t.u_over_h, y(t), ls=ls, color=c, label=f"{lab} {v}")
                        if "numerical" in d:
                            t = d["numerical"]
                            err = t.error(k) / (t.u_over_h if k == "phi_s" else 1.0)
                            ax.errorbar(t.u_over_h, y(t), yerr=err, fmt="o" if ls == "-" else "s", mfc="none",
                                        ms=5, color=c, capsize=2,
                                        label=None if "analytic" in d else f"{lab} {v} (cells)")
                ax.set_xscale("log")
                lo, hi = ax.get_ylim()
                # ridges along the flow make the cells' phi_p run to ~10: a linear axis would flatten the rest
                ax.set_yscale("symlog" if yscale == "linear" and hi > 4 else yscale,
                              **({"linthresh": 1.0} if yscale == "linear" and hi > 4 else {}))
                ax.set_xlabel("ū / h_rms")
                ax.set_title(title)
                ax.grid(alpha=0.3, which="both")
                ax.legend(fontsize=7)
            axes[0][0].set_ylabel(", ".join(lab for _, lab, _ in cols) + ("  (dashed / squares)" if len(cols) > 1
                                                                          else ""))
            fig.suptitle(f"{fig_name}-type, {name}: lines Persson theory, points cell problems (± s.e.)")
            paths.append(save_figure(fig, out_dir / f"{name}_{tag}.png"))
    if any("stribeck" in d for d in data.values()):
        groups = {t: [v for v in names if "stribeck" in data[v]] for t, names in _groups(store, list(data)).items()}
        groups = {t: v for t, v in groups.items() if v}
        fig, ax = plt.subplots(2, len(groups), figsize=(4.6 * len(groups) + 1, 7.5), squeeze=False, sharex=True)
        for j, (title, names) in enumerate(groups.items()):
            for v in names:
                s, c = data[v]["stribeck"], colors[v]
                ax[0][j].loglog(s["speed"], s["mu"], "-o", ms=3, color=c, label=f"μ {v}")
                for part, ls in (("adhesive", ":"), ("couette", "--")):
                    if part in s and np.any(s[part] > 0):
                        ax[0][j].loglog(s["speed"], s[part], ls=ls, color=c)
                ax[1][j].loglog(s["speed"], s["h_min"] * 1e6, "-o", ms=3, color=c, label=v)
            ax[0][j].set_title(title)
            # the parts fall by decades into the film regime; keep the total readable
            ax[0][j].set_ylim(bottom=0.05 * min(float(np.min(data[v]["stribeck"]["mu"])) for v in names))
            ax[1][j].set_xlabel("sliding speed v0 [m/s]")
            for a in ax[:, j]:
                a.grid(alpha=0.3, which="both")
                a.legend(fontsize=7)
        ax[0][0].set_ylabel("friction coefficient μ")
        ax[0][0].text(0.02, 0.02, "solid: μ   dotted: contact τ1 part   dashed: Couette part", fontsize=7,
                      transform=ax[0][0].transAxes)
        ax[1][0].set_ylabel("minimum mean separation ū_min [µm]")
        fig.suptitle(f"Stribeck curves: {name}")
        paths.append(save_figure(fig, out_dir / f"{name}_stribeck.png"))
    withp = [v for v in data if "profiles" in data[v]]
    if withp:
        fig, ax = plt.subplots(len(withp), 2, figsize=(10, 3.2 * len(withp) + 0.6), squeeze=False)
        for i, v in enumerate(withp):
            pr, sp = data[v]["profiles"], data[v]["stribeck"]["speed"]
            for k, ls in zip(sorted({0, len(sp) // 2, len(sp) - 1}), ("-", "--", ":")):
                x = pr["x"][k] * 1e3
                ax[i][0].plot(x, pr["p_fluid"][k] / 1e6, ls=ls, color="C0", label=f"fluid, v = {sp[k]:.2g} m/s")
                ax[i][0].plot(x, pr["p_cont"][k] / 1e6, ls=ls, color="C3", label=f"contact, v = {sp[k]:.2g} m/s")
                ax[i][1].semilogy(x, pr["gap"][k] * 1e6, ls=ls, color="k", label=f"v = {sp[k]:.2g} m/s")
            ax[i][0].set_ylabel(f"{v}\npressure [MPa]")
            ax[i][1].set_ylabel("mean separation ū [µm]")
            for a in ax[i]:
                a.grid(alpha=0.3)
                a.legend(fontsize=7)
        for a in ax[-1]:
            a.set_xlabel("x [mm] (sliding towards +x)")
        fig.suptitle(f"Line-contact profiles: {name}")
        paths.append(save_figure(fig, out_dir / f"{name}_profiles.png"))
    return paths
