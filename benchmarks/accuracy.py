"""Total error of the adaptive Stribeck curves on the paper's cylinders, against a 4x domain and a 4x finer mesh.

Issue 22, item 3: ``accuracy = 1e-3`` must hold at every speed from 1e-6 to 10 m/s on the paper's cylinders.  One
cylinder per scene variant, Persson (analytic) factors as the scenes build them (80 separations over 0.02-8 h_rms):

* Fig. 1 (``studies/scenes/fig1.toml``): R = 2.5 mm, 200 N/m, E_r = 6.67 MPa, eta = 0.1 Pa s, h_rms = 10 um, rms
  slope 1.5, Tripp numbers 0.1 / 1 / 10 with tau1 = 10 / 5 / 2.5 MPa (case A);
* Fig. 9 (``studies/scenes/stribeck_analytic.toml``, the reference spectrum): 100 N/m, tau1 = 1 MPa, h_rms = 1 um,
  roughness on the cylinder (case A, Fig. 9a) and on the sliding flat (case B, Fig. 9b);
* the experiment (``studies/scenes/experiment.toml``): the O-ring cord (E_r = 12 MPa, eta = 0.12 Pa s, tau1 =
  13.5 MPa, case B) on cylinders 1 / 2 / 3 at 31.1 / 93.3 / 155.5 N over 40 mm.

Reference, per cylinder and speed: the Richardson extrapolate of two meshes on a domain 4x longer than the
default (inlet 16 l, outlet 6.4 l) whose spacing in the contact (|x| < l) is that of 401 and 801 nodes on the
default domain (``_nodes_like``; 598 and 1197 nodes) -- 4x finer than the 201 nodes on which most adaptive speeds
end (on Figs. 1 and 9 the finest reach 285; on the cord up to 1601).  Richardson: the mesh error decays as n^-2 at
every speed of Fig. 1 (meanfield.adaptive, measured ratios 4.2-4.5 per doubling), so the extrapolate of 401 / 801
is good to well below the raw 801-node error; the table reports that raw error (``ref mesh``, |mu_801 / R - 1|).
On the cord the local order fluctuates (1.1-2.1 in its mixed regime, measured) and that raw error reaches 1.1e-3
(at 3.2e-3 m/s), so there the reference verifies 1e-3 only to about its own 2 |mu_801 / R - 1|.  The reference
curves are cached per cylinder in ``benchmarks/results/cache/accuracy_reference.json`` (not tracked; written
atomically under a lock as each cylinder finishes, so a killed run keeps the finished ones; 11-28 min per cylinder
on the loaded shared machine: Fig. 9 B 687 s, Fig. 1 gamma = 1 917 s, the cord at 93.3 N 1665 s); delete it to
recompute.

Finer references (REF_LEVELS): the heavy cord cases' adaptive curves reach 801-1601 nodes (2265 with max_nodes =
2265), finer than the 801-like reference.  There the reference has three levels, e.g. 801 / 1133 / 1601-like (1197 /
1693 / 2394 nodes on the 4x domain): R is the order-2 extrapolate of the last two, and its change from the
extrapolate of the two below (``change``) measures its own error without assuming the order; the error allowed for
is the larger of that and 2 |mu_fine / R - 1| (``reference_error``).  They have their own cache key (the levels
appended), so the REF_NODES references stay valid, and take a level from the cached REF_NODES reference where it is
the same mesh (cord at 93.3 N, cylinder 2: its 801-like level).  Not 4x finer than the curves: a dense Newton step
costs ~n^3 (measured 1.4 s an iteration on 2394 nodes, 6.2 s on 4791), so 4x finer than 1601 (~9600 nodes) is ~50 s
an iteration, hours a cylinder; these are 1.41x finer than the curve's finest mesh where that is 801 or 1133 nodes (cord at 93.3
N, cylinders 3 and 1) and as fine (1601-like) where it is 1601, and 2-8x finer than the curve at most speeds.  Each
level starts from the adaptive curve's solution: from the 4x-domain solution of the level below the cord at 93.3 N,
cylinder 3, 1e-4 m/s took 102 Newton iterations on 1197 nodes (28.9 s), from the adaptive one 7 (3.4 s), the same mu
to 1e-8 (measured); the three levels took 99 / 241 / 286 s (cord at 93.3 N, cylinders 3 / 2 / 1).

Reported per cylinder: the largest achieved error |mu / mu_ref - 1| of the adaptive curve at tol = 1e-3, the
largest ratio achieved / estimate (``mu_error``; <= 1 where the estimate bounds the achieved error), the speeds
where it does not and the worst one, the same ratio with the reference's own error allowed for (2 |mu_801 / R -
1|: what an order-2 extrapolate misses where the mesh converges at order 1, as in the boundary regime; with a third
level the larger of that and ``change``), the seconds of the adaptive curve and of the reference, its levels and how
much finer its finest is than the curve's finest mesh, and per speed the curve's ladder (raw mu per level,
``meanfield.adaptive``'s ``history``) for replaying the estimate.  ``BENCH_ACCURACY_REFERENCE=0`` runs the curves
only (their nodes, estimates and ladders, ``benchmarks/results/accuracy_curves.json``); ``BENCH_ACCURACY_MAX_NODES``
sets their max_nodes.

Every cylinder pins ``regularisation="table"`` (the table's own gap cutoff, the convention the references were
computed with); ``fig1_gamma_1_shear`` is Fig. 1 gamma = 1 with ``regularisation="shear-continuity"``.  A curve
that raises ``AccuracyNotReached`` is reported (its speeds and estimates, ``unreached``) and verified as far as it
went.

References on today's meshes (``EDGE_REF_LEVELS``, asked for with ``BENCH_ACCURACY_EDGE_REFERENCES=all`` or a
list of names, cached under a key tagged with the mesh family, ``edge_family()``): used wherever cached, and the
old-mesh reference beside them is reported as ``ref_families`` (their largest disagreement).  Measured (session 19,
README "Adaptive accuracy", where the table is): every cylinder's curve within 7.35e-4 of them at every speed,
their own errors (the third level's change) <= 1.2e-4, the two families within 1.2e-5 (Figs. 1, 9) and 4.8e-4 (the
cord).  The measurements on the old meshes, with the old references: docs/adaptive.md.

Run: ``OMP_NUM_THREADS=1 python -m benchmarks accuracy`` (``BENCH_ACCURACY_CYLINDERS``: names, comma-separated).
"""
from __future__ import annotations

import json
import os
import time
import warnings
from pathlib import Path

import numpy as np

from ._record import save

SPEEDS = np.geomspace(1e-6, 10.0, 15)
TOL = 1e-3
WIDE = 4.0  # the reference domain over the default (inlet 4 l, outlet 1.6 l)
REF_NODES = (401, 801)  # default-domain node counts whose contact spacing the reference meshes have
# finer references where the adaptive curve itself goes finer than 801 nodes (the heavy cord cases): per cylinder,
# the default-domain node counts of its levels, coarsest first; the last two are extrapolated and the change of
# that extrapolate from the one of the two levels below is the reference's own error (a third level, independent of
# the order-2 assumption).  Chosen from the adaptive curve's finest mesh and the measured cost (module docstring)
REF_LEVELS = {
    "cord_93.3N_cylinder_3": (567, 801, 1133),    # the curve's finest: 801 nodes
    "cord_93.3N_cylinder_1": (801, 1133, 1601),   # 1133
    "cord_93.3N_cylinder_2": (801, 1133, 1601),   # 1601 (2265 with max_nodes = 2265); 801-like from the cache
    "cord_155.5N_cylinder_1": (801, 1133, 1601),  # 1601
    "cord_155.5N_cylinder_2": (801, 1133, 1601),  # 1601 (2265 with max_nodes = 2265)
    "cord_155.5N_cylinder_3": (801, 1133, 1601),  # 1601
}
# references on the meshes of today's edge layers (LineContact.problem, EDGE_FILM_RMS: the layers follow the larger
# of the soft-EHL film and h_rms), three levels everywhere so that each carries its own error without an assumed
# order.  The cached references above were computed on the soft-EHL layers alone (their key has no family); a
# converged answer does not depend on the mesh family, so where both exist they check each other (``ref_families``)
EDGE_REF_LEVELS = (567, 801, 1133)
CACHE = Path("benchmarks/results/cache/accuracy_reference.json")  # a cache, not a result: plots skip it
LENGTH = 0.040  # m, the O-ring cord of the experiment


def cylinders() -> dict:
    """name -> (LineContact keywords without factors, PSD keywords, case)."""
    # the rim regularisation pinned (the table's own gap cutoff, the paper's convention and the one the references
    # were computed with), so that a change of LineContact's default does not change what is verified
    fig1 = dict(radius=2.5e-3, load=200.0, E_r=6.67e6, eta=0.1, regularisation="table")
    fig1_psd = dict(q0=2e3, qr=2e4, hurst=0.8, hrms=10e-6, rms_slope=1.5)
    fig9 = dict(radius=2.5e-3, load=100.0, E_r=6.67e6, eta=0.1, tau1=1e6, regularisation="table")
    fig9_psd = dict(q0=2e3, qr=2e5, q1=7.8e9, hurst=0.8, hrms=1e-6)
    cord = dict(radius=2.5e-3, E_r=12e6, eta=0.120, tau1=13.5e6, regularisation="table")
    cord_psd = dict(q0=2e3, qr=2e5, hurst=0.8, hrms=0.6e-6, rms_slope=1.3)
    out = {}
    for g, tau in ((0.1, 10e6), (1.0, 5e6), (10.0, 2.5e6)):
        out[f"fig1_gamma_{g:g}"] = (dict(fig1, tau1=tau), dict(fig1_psd, tripp=g), "A")
    # the same cylinder with the rim where the Newtonian wall stress reaches tau1 (u_c = max(eta v / tau1, 1 nm),
    # docs/theory.md, §Regularisation of the rim): the cutoff, and so the factors, change with speed
    out["fig1_gamma_1_shear"] = (dict(out["fig1_gamma_1"][0], regularisation="shear-continuity"),
                                 out["fig1_gamma_1"][1], "A")
    out["fig9_case_A"] = (fig9, fig9_psd, "A")
    out["fig9_case_B"] = (fig9, fig9_psd, "B")
    for force in (31.1, 93.3, 155.5):
        for cyl, psd in (("1", dict(tripp=8.0)), ("2", dict(tripp=0.125)), ("3", dict(hrms=1.0e-6))):
            out[f"cord_{force:g}N_cylinder_{cyl}"] = (dict(cord, load=force / LENGTH), dict(cord_psd, **psd), "B")
    return out


def factors(psd_kw, E_r, case):
    from homog import SelfAffinePSD
    from meanfield import persson_table

    psd = SelfAffinePSD(**psd_kw)
    return persson_table(psd, E_r=E_r, separations=np.geomspace(0.02, 8.0, 80) * psd.hrms, case=case)


def _nodes_like(n, kw, refine=1.0, speed=1e-2):
    """Nodes of a WIDE-domain mesh whose spacing in the contact (|x| < l) is ``refine`` x finer than n nodes' on
    the default domain (the meshes equidistribute one density, so the count scales with the core's share)."""
    from meanfield.linecontact import LineContact

    def core(lc):
        return int(np.sum(np.abs(lc.problem(speed).mesh.X) < 1.0))

    base = core(LineContact(**kw, nodes=n))
    probe = 1001
    wide = core(LineContact(**kw, nodes=probe, inlet=4.0 * WIDE, outlet=1.6 * WIDE))
    return int(round(refine * base * probe / wide))


def ref_levels(name):
    """The default-domain node counts of ``name``'s reference levels (REF_LEVELS, else REF_NODES)."""
    return tuple(REF_LEVELS.get(name, REF_NODES))


def _key(name, speeds, levels, family=""):
    """The cache key: the original one for REF_NODES (so the cached references stay valid), the levels appended
    for a finer reference, and the mesh family (``edge_family()``) for one on today's edge layers."""
    key = f"{name}|{speeds.min():g}|{speeds.max():g}|{speeds.size}"
    return (key if tuple(levels) == REF_NODES else key + "|ref" + ",".join(str(n) for n in levels)) + family


def edge_family():
    """The cache-key tag of references on today's edge layers (meanfield.linecontact.EDGE_FILM_RMS)."""
    from meanfield.linecontact import EDGE_FILM_RMS

    return f"|edge{EDGE_FILM_RMS:g}"


def reference(name, kw, speeds=SPEEDS, start=None, levels=None, family=""):
    """The 4x-domain, 4x-mesh reference of one cylinder (cached): mu per speed, its raw fine-mesh value, seconds.

    levels : default-domain node counts whose contact spacing the reference meshes have (``ref_levels(name)``).
    Two: R = Richardson of both.  Three or more: R of the last two, and ``mu_prev`` the Richardson of the two below,
    whose change to R (``change``, relative) measures R's own error without assuming the order.  A level whose mu
    the default reference of the cache already holds (the same mesh: 801-like, its ``mu_fine``) is taken from it.
    family : "" (the soft-EHL edge layers' references, cached before) or ``edge_family()`` (today's meshes; then no
    level is taken from the other family).
    start : a solution per speed (e.g. the adaptive curve's, on the default domain) from which every level starts.
    Newton converges to its tolerance (1e-8) from any start, so this only saves iterations (the path dependence of
    a sweep's answer: 3e-8, ``benchmarks.linecontact``), but many: from the level below (a 4x-domain solution) the
    cord at 93.3 N, cylinder 3, 1e-4 m/s took 102 Newton iterations (28.9 s) on 1197 nodes, from the adaptive
    curve's 801-node solution 7 (3.4 s), mu the same to 1e-8 (measured).  Without it, a Stribeck sweep on the
    coarsest level and each finer one from the level below."""
    from meanfield.adaptive import _warm, richardson
    from meanfield.linecontact import LineContact

    levels = ref_levels(name) if levels is None else tuple(levels)
    if len(levels) < 2 or list(levels) != sorted(set(levels)):
        raise ValueError(f"levels = {levels!r}: need two or more ascending node counts")
    cache = json.loads(CACHE.read_text()) if CACHE.exists() else {}
    key = _key(name, speeds, levels, family)
    if key in cache:
        return cache[key]
    t = time.perf_counter()
    m = [_nodes_like(n, kw) for n in levels]
    known = {}  # level index -> mu, from the cached default reference
    base = None if family else cache.get(_key(name, speeds, REF_NODES))
    if base is not None:
        for i, k in enumerate(m):
            if k in base["nodes"]:
                known[i] = np.array(base["mu_fine" if k == base["nodes"][-1] else "mu_coarse"])
    mu, prev, per_level, below = [], start, [], None
    for i, k in enumerate(m):
        if i in known:
            mu.append(known[i])
            per_level.append(0.0)
            continue
        t_level = time.perf_counter()
        lc = LineContact(**kw, nodes=k, inlet=4.0 * WIDE, outlet=1.6 * WIDE)
        if prev is None:
            rs = lc.stribeck(speeds)["results"]
        else:
            # from the start; where Newton fails from it, from the level below on this domain, then cold.  The cord
            # at 155.5 N, cylinder 1, 1e-6 m/s: from the adaptive curve's 201-node solution the 1693-node level
            # stagnated (4.7e-5 after 138 iterations), and so did the cold solve (measured)
            starts = [(r,) for r in prev] if below is None else list(zip(prev, below))
            rs = [_warm(lc, v, *st) for v, st in zip(speeds, starts)]
        below = rs
        mu.append(np.array([r.mu for r in rs]))
        if start is None:
            prev = rs
        per_level.append(time.perf_counter() - t_level)
        print(f"    reference {name}: {k} nodes ({levels[i]}-like) {per_level[-1]:.0f} s", flush=True)
    R = richardson(mu[-2], mu[-1], m[-2], m[-1])
    out = dict(mu=R.tolist(), mu_fine=mu[-1].tolist(), mu_coarse=mu[-2].tolist(), nodes=m, levels=list(levels),
               mu_levels=[x.tolist() for x in mu], level_seconds=per_level, seconds=time.perf_counter() - t)
    if len(m) >= 3:
        R_prev = richardson(mu[-3], mu[-2], m[-3], m[-2])
        out.update(mu_prev=R_prev.tolist(), change=np.abs(R_prev / R - 1).tolist())
    _store(key, out)
    return out


def reference_error(ref):
    """The reference's own relative error per speed: 2 |mu_fine / R - 1| (what an order-2 extrapolate misses where
    the mesh converges at order 1, as in the boundary regime; less at higher orders), and where a third level was
    solved the larger of that and the change of the extrapolate from the levels below (``change``)."""
    mu_ref = np.array(ref["mu"])
    u = 2 * np.abs(np.array(ref["mu_fine"]) / mu_ref - 1)
    if "change" in ref:
        u = np.maximum(u, np.array(ref["change"]))
    return u


def _store(key, value):
    """Add one cylinder's reference to the cache: under a lock (two runs may finish cylinders at once; each re-reads
    the cache inside it, so neither drops the other's) and atomically (a temporary file renamed over the cache, so a
    run killed while writing leaves the previous cache whole, and every finished cylinder is kept)."""
    import fcntl
    import tempfile

    CACHE.parent.mkdir(parents=True, exist_ok=True)
    with open(CACHE.with_suffix(".lock"), "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        cache = json.loads(CACHE.read_text()) if CACHE.exists() else {}
        cache[key] = value
        fd, tmp = tempfile.mkstemp(dir=CACHE.parent, prefix=CACHE.name, suffix=".tmp")
        with os.fdopen(fd, "w") as f:
            json.dump(cache, f, indent=1)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, CACHE)


def selected():
    names = os.environ.get("BENCH_ACCURACY_CYLINDERS")
    cyl = cylinders()
    if not names:
        return cyl
    bad = [n for n in names.split(",") if n not in cyl]
    if bad:
        raise ValueError(f"BENCH_ACCURACY_CYLINDERS = {names!r}: unknown {bad}; choose from {sorted(cyl)}")
    return {n: cyl[n] for n in names.split(",")}


def _env_flag(name, default):
    value = os.environ.get(name, default)
    if value not in ("0", "1"):
        raise ValueError(f"{name} = {value!r}: must be 0 or 1")
    return value == "1"


def max_nodes():
    """BENCH_ACCURACY_MAX_NODES: the adaptive curve's finest mesh (default: adaptive_stribeck's)."""
    from meanfield.adaptive import NODE_LADDER

    value = os.environ.get("BENCH_ACCURACY_MAX_NODES")
    if value is None:
        return None
    if not value.isdigit() or int(value) not in NODE_LADDER[4:]:
        raise ValueError(f"BENCH_ACCURACY_MAX_NODES = {value!r}: must be one of {NODE_LADDER[4:]}")
    return int(value)


def speed_reference(name, k, levels=(801, 1133, 1601, 2265, 3203)):
    """A deeper reference at one speed, ``SPEEDS[k]``, of cylinder ``name``: the 4x-domain meshes as fine in the
    contact as ``levels`` default-domain nodes (3203-like: 4789 nodes, ~6 s a Newton iteration), each warm from the
    one below.  The start is the ladder itself: a 71-node Stribeck sweep up to that speed, then the default-domain
    ladder up to 801 nodes, each mesh from the previous one (a few seconds; a cold 801-node solve at that speed
    took 421 s on the cord at 155.5 N, cylinder 2, before LineContact's mesh-continuation fallback, 25 s since).  Returns the nodes, mu per level, the order-2
    extrapolate of the last two, its change from the one below and the local orders of the triples (measured use:
    README, "Adaptive accuracy")."""
    from meanfield import ReformationWarning
    from meanfield.adaptive import NODE_LADDER, _warm, richardson
    from meanfield.linecontact import LineContact

    kw, psd, case = cylinders()[name]
    kw = dict(kw, factors=factors(psd, kw["E_r"], case), case=case)
    v = SPEEDS[k]
    with warnings.catch_warnings():  # the 71-node sweep's one-node cavities (README, cavitation): not a result
        warnings.simplefilter("ignore", ReformationWarning)
        r = LineContact(**kw, nodes=71).stribeck(SPEEDS[:k + 1])["results"][-1]
    for n in NODE_LADDER[1:NODE_LADDER.index(801) + 1]:
        r = _warm(LineContact(**kw, nodes=n), v, r)
    nodes, mu = [], []
    for n in levels:
        m = _nodes_like(n, kw)
        r = _warm(LineContact(**kw, nodes=m, inlet=4.0 * WIDE, outlet=1.6 * WIDE), v, r)
        nodes.append(m)
        mu.append(r.mu)
        print(f"    {name} at {v:.3g} m/s: {m} nodes ({n}-like) mu = {r.mu:.10f} ({r.iterations} Newton iterations)",
              flush=True)
    R = [richardson(mu[i], mu[i + 1], nodes[i], nodes[i + 1]) for i in range(len(mu) - 1)]
    d = np.diff(mu)
    orders = [float(2 * np.log(abs(d[i] / d[i + 1])) / np.log(nodes[i + 2] / nodes[i])) for i in range(len(d) - 1)]
    return dict(speed=float(v), nodes=nodes, mu=mu, R=float(R[-1]), change=float(abs(R[-1] / R[-2] - 1)),
                local_orders=orders)


def run():
    from meanfield.adaptive import AccuracyNotReached, adaptive_stribeck

    warnings.simplefilter("ignore", RuntimeWarning)  # re-formation warnings of the boundary regime (JFO)
    with_reference = _env_flag("BENCH_ACCURACY_REFERENCE", "1")
    top = max_nodes()
    extra = {} if top is None else dict(max_nodes=top)
    rows = []
    print(f"adaptive at tol {TOL:g}{'' if top is None else f', max_nodes {top}'}, {SPEEDS.size} speeds "
          f"{SPEEDS[0]:g}..{SPEEDS[-1]:g} m/s, against R{REF_NODES} on the {WIDE:g}x domain (finer where REF_LEVELS "
          f"says)" if with_reference else " (no reference: the curves, their ladders and estimates)")
    print(f"{'cylinder':>24} {'max err':>9} {'max err/est':>11} {'misses':>6} {'at m/s':>7} {'err/(est+ref)':>13} "
          f"{'misses':>6} {'est max':>9} {'ref err':>9} {'nodes':>9} {'seconds':>8}")
    for name, (kw, psd_kw, case) in selected().items():
        kw = dict(kw, factors=factors(psd_kw, kw["E_r"], case), case=case)
        t = time.perf_counter()
        ladders = []  # per speed: the raw mu of every level (meanfield.adaptive history), for a replay
        try:
            c = adaptive_stribeck(SPEEDS, tol=TOL, history=ladders, **extra, **kw)
            unreached = []
        except AccuracyNotReached as e:  # reported, not hidden: the curve as far as max_nodes took it
            c = e.table
            unreached = [dict(speed=float(v), estimate=float(x)) for v, x in zip(e.speeds, e.estimates)]
            print(f"{name:>24} tol {TOL:g} not reached within max_nodes at "
                  + ", ".join(f"{u['speed']:.1e} m/s (estimate {u['estimate']:.2e})" for u in unreached), flush=True)
        secs = time.perf_counter() - t
        row = dict(cylinder=name, seconds=secs, estimate_max=float(c["mu_error"].max()),
                   estimate=c["mu_error"].tolist(), domain_error=c["domain_error"].tolist(),
                   nodes=c["nodes"].tolist(), solves=int(c["solves"]), mu=c["mu"].tolist(), unreached=unreached,
                   max_nodes=top, ladders=ladders)
        if not with_reference:
            rows.append(row)
            print(f"{name:>24} {'':>9} {'':>11} {'':>6} {'':>7} {'':>13} {'':>6} {row['estimate_max']:9.2e} "
                  f"{'':>9} {c['nodes'].min():4d}..{c['nodes'].max():<4d} {secs:8.2f}  nodes per speed "
                  f"{c['nodes'].tolist()}", flush=True)
            save("accuracy_curves", dict(speeds=SPEEDS.tolist(), tol=TOL, rows=rows))
            continue
        # today's meshes' reference where cached or asked for (BENCH_ACCURACY_EDGE_REFERENCES: names, or "all"),
        # else the soft-EHL layers' one; where both exist, their disagreement is reported (independent meshes)
        cache = json.loads(CACHE.read_text()) if CACHE.exists() else {}
        edge_key = _key(name, SPEEDS, EDGE_REF_LEVELS, edge_family())
        wanted = os.environ.get("BENCH_ACCURACY_EDGE_REFERENCES", "")
        old_ref = cache.get(_key(name, SPEEDS, ref_levels(name)))
        if edge_key in cache or wanted == "all" or name in wanted.split(","):
            ref = reference(name, kw, start=c["results"], levels=EDGE_REF_LEVELS, family=edge_family())
            family = edge_family().lstrip("|")
        else:
            ref, family, old_ref = reference(name, kw, start=c["results"]), "soft-EHL layers", None
        families = (None if old_ref is None else
                    float(np.max(np.abs(np.array(old_ref["mu"]) / np.array(ref["mu"]) - 1))))
        mu_ref = np.array(ref["mu"])
        err = np.abs(c["mu"] / mu_ref - 1)
        ratio = err / c["mu_error"]
        # the reference's own error (reference_error): 2 |mu_fine / R - 1|, and the change from a third level
        u_ref = reference_error(ref)
        ratio_u = err / (c["mu_error"] + u_ref)
        # with the third level's change alone as the reference's error (no order assumed; three-level references)
        ratio_c = err / (c["mu_error"] + np.array(ref["change"])) if "change" in ref else ratio_u
        ref_mesh = float(np.max(np.abs(np.array(ref["mu_fine"]) / mu_ref - 1)))
        miss = SPEEDS[ratio > 1]
        miss_u = SPEEDS[ratio_u > 1]
        row.update(max_error=float(err.max()), max_ratio=float(ratio.max()),
                   misses=miss.tolist(), max_ratio_with_ref_error=float(ratio_u.max()),
                   misses_with_ref_error=miss_u.tolist(), worst_speed=float(SPEEDS[np.argmax(ratio)]),
                   reference_error=u_ref.tolist(), reference_error_max=float(u_ref.max()), ref_mesh_error=ref_mesh,
                   reference_change=ref.get("change"), error=err.tolist(), ref_nodes=ref["nodes"],
                   ref_levels=ref.get("levels", list(REF_NODES)), ref_seconds=ref["seconds"], mu_ref=ref["mu"],
                   finer_than_curve=float(ref.get("levels", REF_NODES)[-1]) / float(c["nodes"].max()),
                   ref_family=family, ref_families=families, max_ratio_with_ref_change=float(ratio_c.max()),
                   misses_with_ref_change=SPEEDS[ratio_c > 1].tolist())
        rows.append(row)
        print(f"{name:>24} {row['max_error']:9.2e} {row['max_ratio']:11.2f} {miss.size:6d} {row['worst_speed']:7.0e} "
              f"{row['max_ratio_with_ref_error']:13.2f} {miss_u.size:6d} {row['estimate_max']:9.2e} "
              f"{u_ref.max():9.1e} {c['nodes'].min():4d}..{c['nodes'].max():<4d} {secs:8.2f}  (reference "
              f"{ref['nodes']} nodes, {row['ref_levels']}-like, {row['finer_than_curve']:.2f}x the curve's finest; "
              f"{ref['seconds']:.0f} s; {family}; err/(est+change) {ratio_c.max():.2f}"
              + ("" if families is None else f"; the soft-EHL layers' reference differs by {families:.1e} at most")
              + ")", flush=True)
        # after every cylinder, so a killed run keeps the finished ones
        path = save("accuracy", dict(speeds=SPEEDS.tolist(), tol=TOL, reference=f"Richardson{REF_NODES}-like "
                                     f"meshes on the {WIDE:g}x domain (REF_LEVELS where finer)", rows=rows))
        print(f"-> {path}", flush=True)
    return rows


if __name__ == "__main__":
    run()
