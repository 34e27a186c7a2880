"""Adaptive accuracy for Stribeck curves: a requested error in mu, met speed by speed, with its estimate.

The discretisation error of the line contact is smooth in the mesh and far from uniform along a Stribeck
curve.  Measured on the paper's Fig. 1 cylinder with Persson factors (``benchmarks/adaptive.py``): on 101
nodes 1e-5 relative in mu in the boundary regime, 1e-2 at 10 m/s, decaying as n^-2 at every speed
(ratios 4.2-4.5 per doubling of the nodes).  A fixed mesh fine enough for the worst speed wastes its cost at
the others, and still carries its full O(n^-2) error.

Error model: mu_n = mu + C(v) n^-p + o(n^-p) with p = MESH_ORDER = 2 (second-order Reynolds fluxes and
piecewise-linear pressures with exact log-kernel integrals; measured above).  Every speed is solved on a
ladder of meshes n_0 < n_1 < ... (steps of sqrt 2); from level 1 on, Richardson's extrapolation

    R_k = mu_k + (mu_k - mu_{k-1}) / ((n_k / n_{k-1})^p - 1)

removes the C(v) n^-p term.  Its error is estimated (``_extrapolate``) on level 1 by sqrt 2 x the change of the raw
value, and from level 2 on by the larger of the change of the extrapolate, ``|R_k - R_{k-1}|``, and its distance
from a three-level fit with a free order -- which catches meshes that are not yet in the asymptotic range
(measured: in the mixed regime the 101 -> 143 step converges at order ~1.3, and the two order-2 extrapolates
below 143 nodes agreed with each other to 4e-5 while both were 3e-4 off).  Three levels see one ratio of changes,
and where the local order still fluctuates that ratio can look order 2 by chance: on the O-ring cord at 93.3 N
(cylinder 3) at 3.2e-2 m/s the local orders of consecutive triples of the ladder 71 .. 801 are 1.12, 2.08, 1.29,
1.83, 1.48, 1.86 (measured), so 101 / 143 / 201 nodes looked order-2 consistent, the estimate was 3e-6 and the
error 1.65e-3.  So a speed is accepted only from its fourth level on (SETTLED_LEVELS), and from there the estimate
is also the previous change of the extrapolate scaled to the finest mesh at order 1: two changes of the
extrapolate do not both vanish by chance (on that speed, from 71 nodes: 2.6e-3 / 1.8e-3 / 5.5e-4 on 201 / 285 /
401 nodes against errors of 1.65e-3 / 5.6e-4 / 3.0e-4 from the reference of ``benchmarks/accuracy.py``).  From
the fifth level on it is also the change before that, scaled alike (EARLIER_CHANGES): on the cord at 31.1 N the
mesh changes alternate in size, and at 1e-4 m/s two small ones in a row let 285 nodes pass with an estimate of
4.0e-4 and an error of 7.3e-4.  And from the fourth level the change of the ratio-2 extrapolate (levels k-2, k
against k-3, k-1), which compares the ladder's two families of nearly nested meshes (cord at 93.3 N, 3.2e-5 m/s:
285 nodes accepted with 8.6e-4 for an error of 1.05e-3 without it).  Figs. 1 and 9 take the same solves with both
terms as without (benchmarks/accuracy.py).  The ladder starts at 71 nodes (four levels end at 201, where most
Fig. 1 speeds ended before).  These are estimates, not bounds;
``benchmarks/accuracy.py`` measures the achieved total error on the paper's cylinders against a reference on a
domain 4x as long with a mesh 4x finer (README, "Adaptive accuracy").
Cost: the coarsest mesh is a Stribeck sweep (continuation along the speeds); every finer level starts each speed
from its own solution on the previous mesh (3-5 Newton iterations instead of the sweep's 10-17 at steps of 3x in
speed; measured on Fig. 1, 15 speeds: 110 against 249 iterations from 101 to 143 nodes, the same mu to 5e-8).
Domain: the far fields beyond the mesh are added analytically (``meanfield.linefriction.far_field_tails``),
which leaves a domain error of higher order (measured on the smooth Fig. 1 cylinder, mesh-extrapolated: 4 -> 8 l
inlet changes mu by 6e-6 / 2.1e-4 at 1e-3 / 1 m/s, 8 -> 16 l by 1.3e-5 at 1 m/s, i.e. ~L^-4).  It is corrected and
estimated, not assumed: a speed whose mesh estimate meets ``tol`` is solved once more, from its solution, on the
same mesh continued to a domain DOMAIN_FACTOR = 4 x as long (:func:`extend_nodes`: the nodes inside the default
domain are kept, cells beyond grow so that h / |x| is DOMAIN_RESOLUTION = 2 x the end cell's, a refinement
consistent with the ladder), on its last two levels.  The value is the extrapolate of that longer-domain pair: the
default domain's extrapolate plus the shift of every column extrapolated alike (linear again: the parts still add
up to mu).  Adding the last level's shift raw, as before, left the continued cells' own mesh error in mu, and with
DOMAIN_RESOLUTION = 4 that was most of the curve's error (Fig. 1, 15 speeds x 3 Tripp numbers, against
``benchmarks.accuracy``'s references, measured: 3.7e-4 raw at resolution 4, 2.3e-4 raw at 2, 8.5e-5 extrapolated
at 2, 6.7e-5 at 1, 8.4e-5 at 0.5; resolution 1 costs 14 % more time than 2), and
``domain_error`` -- sqrt 2 x the shift's change between the two levels (its mesh error, as for the two-level mesh
estimate) plus the shift over FAR_REMAINDER = 4 - 1 (what lies beyond 4x the domain for an error ~ 1/L; ~L^-4 is
measured) -- is added to the estimate.  Keeping the contact's nodes matters: the same node count spread over a
longer domain (the scheme before) moved mu by its coarser contact mesh, by up to 2.4e-3 near 10 m/s where the
domain itself moves it by 1e-4 - 5e-4 (Fig. 1, gamma = 1, 143 nodes), so its difference was neither a bound nor
an estimate.  The continued mesh's own discretisation of the far inlet must refine with the ladder, which is
why its growth is tied to the end cell: with a fixed growth the shift at 10 m/s varied by 2.2e-4 between growths
1.04 and 1.15 on 143 nodes and by 3.5e-4 on 285 (measured), an error no change between levels would see.
A speed whose total estimate meets ``tol`` is done; the others go on to the next mesh, and only they.  The friction
parts are extrapolated alike (the extrapolation is linear, so they still add up to mu).  Quantities that are
not smooth in the mesh (h_min: a minimum over nodes) and the profiles come from the finest solution of each
speed.  A speed that would need more than ``max_nodes`` raises :class:`AccuracyNotReached`.
"""
from __future__ import annotations

import warnings

import numpy as np
from scipy.optimize import brentq

from homog import validate as V
from homog.errors import NoConvergence

from .linecontact import LineContact, ReformationWarning, stribeck_table
from .linefriction import PARTS as _PARTS
from .stribeck import StribeckCurve, check_speeds

__all__ = ["adaptive_stribeck", "AccuracyNotReached", "NODE_LADDER", "MESH_ORDER", "SCHEME_VERSION"]

# the scheme's version, part of a stored curve's identity (studies.runner): 2 since the value is the longer domain's
# extrapolate with the continued cells at DOMAIN_RESOLUTION = 2 (before: the default domain's plus the raw shift, at 4)
SCHEME_VERSION = 2
# node counts of the mesh ladder (steps of sqrt 2): a small fixed set, so that meshes and kernels repeat
NODE_LADDER = (51, 71, 101, 143, 201, 285, 401, 567, 801, 1133, 1601, 2265)
MESH_ORDER = 2.0  # measured convergence order of mu in the number of nodes (module docstring)
DOMAIN_FACTOR = 4.0  # the domain check's domain over the contact's (inlet and outlet both; module docstring)
DOMAIN_RESOLUTION = 2.0  # the continued mesh's cells over the end cell's, relative to |x| (extend_nodes; module docstring)
# the domain error beyond DOMAIN_FACTOR x the domain over the shift to it, as 1 / (FACTOR^k - 1) for an error ~ L^-k:
# k = 1 assumed (k ~ 4 measured on Fig. 1 up to 3.2 m/s; but on the smooth cylinder at 10 m/s, on independent meshes,
# the 4x -> 16x shift is 0.35 of the 1x -> 4x one, ~1e-5: docs/adaptive.md, "The remainder beyond the 4x domain")
FAR_REMAINDER = DOMAIN_FACTOR - 1.0
# two levels: the order-2 extrapolate's error over the raw change is 1/(r^2 - 1) ~ 1 at order 2 but 1.41 at order 1
# (r = sqrt 2; the boundary regime converges at order ~1.1, measured: mu changes 5.5e-6 then 2.5e-6 from 143 to 571
# nodes at 1e-6 m/s on Fig. 1, gamma = 0.1), so the raw change times sqrt 2 covers orders >= 1
TWO_LEVEL_FACTOR = 2.0 ** 0.5
# levels a speed needs before its estimate may be accepted: three extrapolates, i.e. two changes of the extrapolate
# (``_extrapolate``).  With three levels one ratio of changes is seen, and on the O-ring cord at 3.2e-2 m/s the local
# order of 101/143/201 nodes is 2.08 while the next triples give 1.29, 1.83, 1.48 (measured): accepted on three
# levels, its estimate was 3e-6 and its error 1.6e-3
SETTLED_LEVELS = 4
# earlier changes of the extrapolate the estimate also takes, each scaled to the finest mesh (EARLIER_ORDERS): the one
# before the last from the fourth level on, and the one before that from the fifth.  Two were not enough on the
# O-ring cord at 31.1 N (cylinder 3), where the mesh changes alternate in size (at 1e-4 m/s: 1.5e-3, 2.9e-3, 9.1e-4,
# 2.6e-4, 5.0e-4, 3.9e-4 relative from 71 to 567 nodes, measured): 285 nodes were accepted with an estimate of
# 4.0e-4 and an error of 7.3e-4 against benchmarks.accuracy's reference (3.2e-4 m/s: 5.9e-4 against 9.6e-4).
# With the third change 1e-4 m/s is bounded (estimate 8.4e-4, error / estimate 0.87) and 3.2e-4 m/s goes on to 567
# nodes (error 1.2e-5); the curve took 55.9 s against 39.0 s (same process, README "Adaptive accuracy")
EARLIER_CHANGES = 2
# the orders at which those changes are scaled to the finest mesh: the one before the last at order 1, the lowest at
# which the ladder's meshes converge (the boundary regime, ~1.1; TWO_LEVEL_FACTOR), because at MESH_ORDER the cord
# at 31.1 N, cylinder 1 (gamma = 8) was accepted on 285 nodes at 1e-4 m/s with 9.8e-4 for an error of 1.07e-3: its
# raw changes -2.4e-3, -8.9e-4, -8.7e-4, -6.2e-4 from 143 to 401 nodes stall after 285 (measured); the one before
# that at MESH_ORDER (two levels down, order 1 would double its share and is not needed on any measured cylinder)
EARLIER_ORDERS = (1.0, MESH_ORDER)
# Richardson is linear: extrapolating every part of both bodies keeps mu = sum(parts) and eq 31 exact
_EXTRAPOLATED = ("mu", *_PARTS, "mu_lower", *(f"{p}_lower" for p in _PARTS))


class AccuracyNotReached(NoConvergence):
    """The requested error in mu needs more nodes than ``max_nodes`` at some speeds.

    ``residual`` is the largest estimated relative error reached; ``speeds`` and ``estimates`` list the speeds
    that missed the tolerance and their estimates; ``table`` is the curve as far as it was refined."""

    def __init__(self, message, *, residual, iterations, speeds, estimates, table):
        self.speeds = np.asarray(speeds, dtype=float)
        self.estimates = np.asarray(estimates, dtype=float)
        self.table = table
        super().__init__(message, residual=residual, iterations=iterations)


def richardson(coarse, fine, n_coarse, n_fine, p=MESH_ORDER):
    """Richardson extrapolate of a quantity of order-p convergence from meshes of n_coarse < n_fine nodes."""
    return fine + (fine - coarse) / ((n_fine / n_coarse) ** p - 1.0)


def extend_nodes(X, *, inlet, outlet, resolution=None, centre=0.0):
    """The scaled nodes ``X`` continued beyond both ends to centre - inlet and centre + outlet (units of ell; centre:
    the dry contact's), the nodes of ``X`` kept.

    Beyond each end the cells grow geometrically from the end cell h_e at |X_e| by 1 + resolution h_e / |X_e| (|X|
    from the centre), so that h / |x| stays ~ resolution x the end cell's h_e / |X_e|: the gap grows as x^2 there, and a relative
    resolution that shrinks with the mesh makes the continued mesh a consistent (second-order) refinement along the
    ladder, whose error the change between levels estimates.  A fixed growth would not refine the far cells."""
    X = np.asarray(X, dtype=float)
    resolution = DOMAIN_RESOLUTION if resolution is None else resolution  # None: the module's, read at call time
    if not (0.0 < resolution <= 50.0):
        raise ValueError(f"resolution = {resolution!r}: must lie in (0, 50]")

    def side(end, step, target, sign):
        growth = 1.0 + resolution * step / abs(end - centre)
        pts, x, h = [], end, step
        while True:
            h *= growth
            if sign * (target - (x + sign * h)) < 0.5 * h:
                break
            x += sign * h
            pts.append(x)
        return np.array(pts + [target])

    lo, hi = centre - inlet, centre + outlet
    left = side(X[0], X[1] - X[0], lo, -1.0)[::-1] if lo < X[0] else np.empty(0)
    right = side(X[-1], X[-1] - X[-2], hi, 1.0) if hi > X[-1] else np.empty(0)
    return np.concatenate([left, X, right])


class _LongerDomain(LineContact):
    """The line contact on the default meshes continued by :func:`extend_nodes` to ``factor`` x the domain: the
    nodes inside the default domain are the same, so a change of mu is the domain's, not the contact mesh's."""

    def __init__(self, *, factor, **kw):
        super().__init__(**kw)
        self.factor = factor

    def mesh_nodes(self, *, a, layer, boundary, centre=0.0):
        X = super().mesh_nodes(a=a, layer=layer, boundary=boundary, centre=centre)
        return extend_nodes(X, inlet=self.factor * self.inlet, outlet=self.factor * self.outlet, centre=centre)


def _columns(r):
    """The extrapolated columns of one result (mu and the parts of both bodies)."""
    cols = {"mu": r.mu, **r.parts, "mu_lower": sum(r.parts_lower.values())}
    cols.update({f"{p}_lower": v for p, v in r.parts_lower.items()})
    return {c: float(cols[c]) for c in _EXTRAPOLATED}


def _warm(lc, v, *starts):
    """``lc`` solved at v from the first of ``starts`` (the same speed on other meshes or domains) Newton converges
    from; a cold solve where none does."""
    for prev in starts:
        try:
            return lc.solve(v, initial=prev)
        except NoConvergence:
            continue
    return lc.solve(v)


def adaptive_stribeck(speeds, *, tol, radius, load, E_r, eta, tau1=0.0, factors=None, case="A",
                      start_nodes=71, max_nodes=1601, progress=None, history=None, **options) -> StribeckCurve:
    """Stribeck curve with a requested relative error ``tol`` in mu at every speed (SI units).

    Parameters are those of :class:`LineContact` (keyword-only) plus
    tol : requested relative error of mu, 1e-5 .. 0.5 (the Newton tolerance limits mu to ~1e-7)
    start_nodes : the coarsest mesh, a :data:`NODE_LADDER` entry with SETTLED_LEVELS - 1 finer ones (51 ..
                  801; default 71: with acceptance from the fourth level the ladder ends at 201 nodes at the
                  earliest.  51 is cheaper on Fig. 1 (42 s against 54 s, 36 s for the three-level scheme from
                  101, one loaded run) but its boundary-regime solutions on the cord are too coarse to start 71
                  nodes from: 6 of 15 warm starts fail there, 25-48 s each (measured), 420 s against 331 s)
    max_nodes : the finest mesh the ladder may reach
    history : a list, or None; given, it receives one dict per speed, ``speed``, ``nodes`` and ``mu`` (the raw,
              unextrapolated mu of every level solved, default domain) and ``mu_longer`` (level index -> mu on the
              longer domain, where solved) -- the recorded ladder, for replaying the estimate against a reference
              (benchmarks.accuracy); filled also when :class:`AccuracyNotReached` is raised

    Returns a :class:`meanfield.StribeckCurve` with the columns of :meth:`LineContact.stribeck`, with ``mu``
    and its parts extrapolated in the mesh and shifted to the longer domain (module docstring), plus
    ``nodes`` (finest mesh of each speed), ``mu_error`` (estimated total relative error of ``mu``, <= tol: the
    mesh's plus ``domain_error``, the error estimate of the domain shift: its change between the last two meshes
    plus the remainder beyond DOMAIN_FACTOR x the domain), ``domain_shift`` (the relative shift of mu to the longer
    domain that was applied), ``reformations`` (full films re-forming inside the domain in the solutions the
    value is made of, the last two meshes and their longer domains; a :class:`ReformationWarning` says where,
    and those of coarser levels are not reported), ``levels`` (meshes used per speed) and ``solves``
    (line-contact solves, all meshes and the longer domains; ``domain_solves`` of them on the longer domains;
    ``newton_iterations`` those solves' Newton iterations).  ``results`` holds each speed's finest
    :class:`LineContactResult` on the default domain (its own ``mu`` is the unextrapolated one).
    """
    tol = V.real("tol", tol, lo=1e-5, hi=0.5)
    start = V.integer("start_nodes", start_nodes, lo=51)
    if start not in NODE_LADDER[:len(NODE_LADDER) - SETTLED_LEVELS + 1]:
        raise ValueError(f"start_nodes = {start} must be on the node ladder {NODE_LADDER} with {SETTLED_LEVELS - 1} "
                         f"finer meshes above it (at most {NODE_LADDER[-SETTLED_LEVELS]})")
    max_nodes = V.integer("max_nodes", max_nodes, lo=NODE_LADDER[NODE_LADDER.index(start) + SETTLED_LEVELS - 1])
    if history is not None and not isinstance(history, list):
        raise ValueError(f"history = {history!r}: must be a list (filled per speed) or None")
    sp = check_speeds(speeds)
    kw = dict(radius=radius, load=load, E_r=E_r, eta=eta, tau1=tau1, factors=factors, case=case, **options)
    ladder = [n for n in NODE_LADDER if start <= n <= max_nodes]
    m = sp.size
    hist = [[] for _ in range(m)]  # per speed: (nodes, columns, result) of every level solved
    final = [None] * m             # per speed: (extrapolated columns, estimate, nodes, levels, result, domain)
    est_last = np.full(m, np.inf)
    dom_last = np.full(m, np.inf)
    shift = np.full(m, np.nan)  # the relative shift of mu to the longer domain, as applied
    solves = domain_solves = 0
    open_ = np.ones(m, bool)
    newton = [0]  # Newton iterations of all solves
    longer = {}  # node count -> the contact on the longer domain with that mesh
    far = [{} for _ in range(m)]  # per speed: level -> the longer domain's columns at that level
    far_reform = [{} for _ in range(m)]  # per speed: level -> the longer domain's reformations at that level

    def domain_shift(k, level):
        """The columns' change from the default to the longer domain at ``level`` (same contact nodes)."""
        nonlocal solves, domain_solves
        if level not in far[k]:
            n, cols, r = hist[k][level]
            if n not in longer:
                longer[n] = _LongerDomain(nodes=n, factor=DOMAIN_FACTOR, **kw)
            r_far = _warm(longer[n], sp[k], r)
            far[k][level] = _columns(r_far)
            far_reform[k][level] = int(r_far.info["reformations"])
            newton[0] += r_far.iterations
            solves += 1
            domain_solves += 1
        return {c: far[k][level][c] - hist[k][level][1][c] for c in _EXTRAPOLATED}

    # the coarse levels are discarded once finer ones exist, so a re-formation on them (a one-node cavity at the
    # mesh grading's jump, measured on 51 and 71 nodes of Fig. 1, gamma = 0.1, at 1e-5 - 1.8e-3 m/s, where the
    # fluid pressure is ~1e-4 of the contact's and 101 nodes and finer have none) says nothing of the curve: it is
    # reported below only for the solutions the accepted value is made of
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ReformationWarning)
        for level, n in enumerate(ladder):
            if not open_.any():
                break
            idx = np.nonzero(open_)[0]
            lc = LineContact(nodes=n, **kw)
            if level == 0:  # the coarsest mesh: continuation along the speeds
                results = lc.stribeck(sp[idx], progress=progress)["results"]
            else:  # each speed from its own solution on the previous mesh (3-5 Newton iterations, measured)
                results = [_warm(lc, sp[k], hist[k][-1][2]) for k in idx]
            solves += idx.size
            newton[0] += sum(r.iterations for r in results)
            for k, r in zip(idx, results):
                hist[k].append((n, _columns(r), r))
                if len(hist[k]) < 2:
                    continue
                R, est = _extrapolate(hist[k])
                est_last[k] = est
                if est > tol or len(hist[k]) < SETTLED_LEVELS:
                    continue
                # the domain: the same contact meshes continued to DOMAIN_FACTOR x the domain, on this level and the
                # one before; the shift corrects mu, its change between the levels and the far remainder estimate it
                d_now, d_before = domain_shift(k, level), domain_shift(k, level - 1)
                # the value: the extrapolate of the longer domain's pair, i.e. the default domain's plus the shift
                # extrapolated alike -- the shift's own mesh error (the continued far cells) is then removed too
                # (Fig. 1, 15 speeds x 3 Tripp numbers, against benchmarks.accuracy's references, measured: 2.3e-4
                # with the last level's shift added raw, 8.5e-5 with it extrapolated; DOMAIN_RESOLUTION = 2)
                d_ext = {c: richardson(d_before[c], d_now[c], hist[k][level - 1][0], n) for c in _EXTRAPOLATED}
                R = {c: R[c] + d_ext[c] for c in _EXTRAPOLATED}
                scale = max(abs(R["mu"]), 1e-300)
                # the shift's own mesh error as a two-level change (order >= 1 covered), and what lies beyond
                dom_last[k] = (TWO_LEVEL_FACTOR * abs(d_now["mu"] - d_before["mu"])
                               + abs(d_now["mu"]) / FAR_REMAINDER) / scale
                est_last[k] = est + dom_last[k]
                shift[k] = d_ext["mu"] / scale
                if est_last[k] <= tol:
                    final[k] = (R, est_last[k], n, len(hist[k]), r, dom_last[k])
                    open_[k] = False
    if history is not None:  # the ladder as solved, for a replay of the estimate (benchmarks.accuracy)
        history.extend(dict(speed=float(sp[k]), nodes=[h[0] for h in hist[k]], mu=[h[1]["mu"] for h in hist[k]],
                            mu_longer={lv: c["mu"] for lv, c in sorted(far[k].items())}) for k in range(m))
    missed = np.nonzero(open_)[0]
    for k in missed:  # as far as it went: the latest extrapolate and its estimate
        R = _extrapolate(hist[k])[0] if len(hist[k]) > 1 else hist[k][-1][1]
        final[k] = (R, est_last[k], hist[k][-1][0], None, hist[k][-1][2], dom_last[k])
    # re-formations in the solutions the value is made of: the last two meshes (the extrapolate) and their longer
    # domains (the shift)
    reform = np.array([max([int(h[2].info["reformations"]) for h in hist[k][-2:]]
                           + [far_reform[k][lv] for lv in (len(hist[k]) - 2, len(hist[k]) - 1) if lv in far_reform[k]])
                       for k in range(m)])
    for k in np.nonzero(reform)[0]:
        warnings.warn(f"at {sp[k]:.4g} m/s a full film re-forms downstream of a cavity inside the domain on the "
                      f"meshes of the accepted value ({hist[k][-1][0]} nodes): the pressure there is the Reynolds "
                      "(Swift-Stieber) one, which JFO's streamer deficit would change (column 'reformations')",
                      ReformationWarning, stacklevel=2)
    table = stribeck_table([f[4] for f in final], sp)
    table = table.with_columns(
        **{c: np.array([f[0][c] for f in final]) for c in _EXTRAPOLATED},
        nodes=np.array([f[2] for f in final]),
        levels=np.array([-1 if f[3] is None else f[3] for f in final]),
        mu_error=np.array([f[1] for f in final], dtype=float),
        domain_error=np.array([f[5] for f in final], dtype=float), domain_shift=shift, reformations=reform,
        solves=solves, domain_solves=domain_solves, newton_iterations=newton[0])
    if missed.size:
        raise AccuracyNotReached(f"tol = {tol:g} in mu needs more than max_nodes = {max_nodes} nodes at "
                                 f"{missed.size} speed(s)", residual=float(est_last[missed].max()),
                                 iterations=solves, speeds=sp[missed], estimates=est_last[missed], table=table)
    return table


def _extrapolate(levels):
    """Order-2 Richardson extrapolate of the last two levels and its estimated relative error in mu.

    Two levels: the change times TWO_LEVEL_FACTOR, ``sqrt 2 |mu_1 - mu_0|`` (the order-2 estimate would divide it
    by ~1, and the first levels may not yet converge at order 2: sqrt 2 covers order 1).  Three or more: the larger
    of the change of the extrapolate,
    ``|R_k - R_{k-1}|``, and its distance from the extrapolate of a three-level fit of the order,
    mu_n = mu + C n^-p (p free); where that fit fails -- the changes do not decay, or decay at an order below
    1/2, i.e. the meshes are not yet in the asymptotic range -- the sum of the last two changes.  Four or more
    (SETTLED_LEVELS): also the change of the extrapolate one level before, ``|R_{k-1} - R_{k-2}|``, scaled to this
    mesh at order 1 (EARLIER_ORDERS) -- the three-level fit sees one ratio of changes, which can look order 2 by
    chance where the order still fluctuates (module docstring: the O-ring cord at 3.2e-2 m/s); two changes of the
    extrapolate cannot both vanish by chance there.  Five or more: also the one before that, ``|R_{k-2} - R_{k-3}|`` scaled
    at MESH_ORDER from its mesh to this one (EARLIER_CHANGES: where the changes alternate in size, as on the cord
    at 31.1 N, two consecutive ones can both be small).  Four or more: also the change of the ratio-2
    extrapolate, ``|R(n_{k-2}, n_k) - R(n_{k-3}, n_{k-1})|``, which compares the ladder's two families of nested
    meshes."""
    (n1, r1, _), (n2, r2, _) = levels[-2], levels[-1]
    R = {c: richardson(r1[c], r2[c], n1, n2) for c in _EXTRAPOLATED}
    scale = max(abs(R["mu"]), 1e-300)
    if len(levels) == 2:
        return R, TWO_LEVEL_FACTOR * abs(r2["mu"] - r1["mu"]) / scale
    n0, r0 = levels[-3][0], levels[-3][1]
    R_prev = richardson(r0["mu"], r1["mu"], n0, n1)
    d1, d2 = r1["mu"] - r0["mu"], r2["mu"] - r1["mu"]
    p = _free_order(n0, n1, n2, d1, d2)
    if p is None:
        dev = abs(d1) + abs(d2)
    else:
        C = d2 / (n2 ** -p - n1 ** -p)
        dev = abs(r2["mu"] - C * n2 ** -p - R["mu"])
    est = max(abs(R["mu"] - R_prev), dev)
    if len(levels) >= SETTLED_LEVELS:
        # the EARLIER_CHANGES changes of the extrapolate before the last, each scaled to this mesh (EARLIER_ORDERS)
        ns = [lv[0] for lv in levels]
        mus = [lv[1]["mu"] for lv in levels]
        K = len(levels) - 1
        for j in range(1, EARLIER_CHANGES + 1):
            i = K - j  # the change R_i - R_{i-1}, on the mesh of ns[i]
            if i < 2:
                break
            change = (richardson(mus[i - 1], mus[i], ns[i - 1], ns[i])
                      - richardson(mus[i - 2], mus[i - 1], ns[i - 2], ns[i - 1]))
            est = max(est, abs(change) * (ns[i] / ns[K]) ** EARLIER_ORDERS[j - 1])
        # and the change of the extrapolate over twice the spacing (levels k-2, k against k-3, k-1): the ladder
        # is two families of nearly nested meshes (101, 201, 401, 801 and 143, 285, 567, 1133), and where their
        # errors differ the sqrt-2 changes alternate in size; each ratio-2 extrapolate stays in one family, so its
        # change sees the families' disagreement (cord at 93.3 N, cylinder 3, 3.2e-5 m/s: accepted on 285 nodes
        # with 8.6e-4 against an error of 1.05e-3 without it, measured on the ladder to 1133 nodes)
        wide = (richardson(mus[K - 2], mus[K], ns[K - 2], ns[K])
                - richardson(mus[K - 3], mus[K - 1], ns[K - 3], ns[K - 1]))
        est = max(est, abs(wide))
    return R, est / scale


def _free_order(n0, n1, n2, d1, d2):
    """The order p of mu_n = mu + C n^-p through three levels (changes d1, d2), if it lies in [0.5, 8]."""
    if d1 == 0.0 or d2 == 0.0 or (d1 > 0) != (d2 > 0):
        return None
    target = d2 / d1

    def ratio(p):
        return (n2 ** -p - n1 ** -p) / (n1 ** -p - n0 ** -p)

    lo, hi = 0.5, 8.0  # ratio(p) decreases with p
    if not ratio(hi) <= target <= ratio(lo):
        return None
    return brentq(lambda p: ratio(p) - target, lo, hi, xtol=1e-10)
