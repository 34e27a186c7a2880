"""The averaged Reynolds equation of a line contact on a 1-D mesh, with its cavitation (paper eq 7).

    d/dx [ u^3 phi_p/(12 eta) dp/dx - u v/2 - s h_rms phi_s v/2 ] = 0,   s = +1 case A, -1 case B

in scaled units (x = ell X, u = delta U, p = ps P; flux in units of v delta / 2):

    J = -(U^3 phi_p / lam) dP/dX + C,   C = U + S phi_s,   lam = 6 eta v ell / (delta^2 ps),  S = h_rms / delta.

Finite volumes on the nodes: arithmetic-mean face gap in the conductance, second-order upwind Couette flux
(stable where the Poiseuille flow vanishes; film thickness order 1.97 against Martin's solution, measured).
The cavitation complementarity itself is imposed by the line contact's Fischer-Burmeister rows; this module
gives the fluxes, their Jacobian bands, the fully flooded inlet's far-field moments, and the fluid fraction of
a cavitated zone (:func:`cavity_fraction`).

:class:`LocalFactors` is what the Reynolds equation and the friction read from a factor source
(:class:`homog.sources.FactorSource`): the factors at the local mean separation, scaled, with the smooth-surface
limit when there is no source, and the record of where the film left the source's range.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Scales", "LocalFactors", "Flux", "film_flux", "reynolds_bands", "elrod_adams_bands", "inlet_moments",
           "cavity_fraction", "film_front_fractions", "split_elrod_adams"]

# the floor of the local gap handed to a factor source (m): an iterate may touch zero gap, a source needs u > 0
GAP_FLOOR = 1e-12


@dataclass(frozen=True)
class Scales:
    """The scales of one solve (SI): length ell (m), gap delta = ell^2/R (m), pressure ps = w/ell (Pa), the
    elastic coupling kel, the Reynolds number-like lam, and S = h_rms / delta."""

    ell: float
    delta: float
    ps: float
    kel: float
    lam: float
    S: float


class LocalFactors:
    """A factor source read at local separations, in the line contact's scaled units.

    source : a :class:`homog.sources.FactorSource`, or None for smooth surfaces (no asperity contact, all phi = 1,
    phi_s = 0).  phi_p_min : conductance floor added to phi_p (where the contact percolates, phi_p = 0)."""

    def __init__(self, source, *, phi_p_min):
        self.source = source
        self.phi_p_min = phi_p_min
        self.hrms = float(getattr(source, "hrms", 0.0)) if source is not None else 0.0

    def flow(self, U, sc: Scales, *, faces=False, deriv=True):
        """Factors and (with ``deriv``) their U-derivatives at scaled separations U (the table's own piecewise
        derivatives); on ``faces`` only the pressure flow factor, all the Reynolds conductance needs."""
        n = U.size
        if self.source is None:
            one, zero = np.ones(n), np.zeros(n)
            return dict(pc=zero, dpc=zero, phip=one, dphip=zero, phis=zero, dphis=zero, A=zero,
                        phif=one, phifs=zero, phifp=one)
        u = np.maximum(U, GAP_FLOOR) * sc.delta
        names = ("phi_p_xx",) if faces else ("p_cont", "phi_p_xx", "phi_s")
        f = self.source.interpolate(u, names=names, derivative=deriv)
        # where the contact percolates phi_p = 0 and the fluid pressure would be undetermined: a floor
        # of phi_p_min keeps the Reynolds operator regular (flow there is ~1e-6 of the smooth value).  Added,
        # not max(phi_p, floor): the table's spline reaches 0 with zero slope, so the sum stays C1 and the
        # Jacobian has no kink where the percolation threshold crosses the contact
        phip = f["phi_p_xx"] + self.phi_p_min
        out = dict(phip=phip)
        if deriv:
            out["dphip"] = f["d_phi_p_xx"] * sc.delta
        if not faces:
            out.update(pc=f["p_cont"] / sc.ps, phis=f["phi_s"])
            if deriv:
                out.update(dpc=f["d_p_cont"] * sc.delta / sc.ps, dphis=f["d_phi_s"] * sc.delta)
        return out

    def flow_nodes_faces(self, U, Uf, sc: Scales, *, deriv=True):
        """``flow(U)`` and ``flow(Uf, faces=True)`` from one table lookup: the same values (each point is
        interpolated on its own), one call's overhead instead of two -- the lookups were ~40 % of a rough line
        contact's Newton iteration, most of it per call, not per point (profiled on Fig. 1's cylinder)."""
        if self.source is None:
            return self.flow(U, sc, deriv=deriv), self.flow(Uf, sc, faces=True, deriv=deriv)
        n = U.size
        both = self.flow(np.concatenate([U, Uf]), sc, deriv=deriv)
        nodes = {k: v[:n] for k, v in both.items()}
        faces = {k: both[k][n:] for k in (("phip", "dphip") if deriv else ("phip",))}
        return nodes, faces

    def friction(self, U, sc: Scales, *, gap_cutoff=None):
        """The shear-stress factors and the contact area fraction (for the friction split of a solution);
        ``gap_cutoff`` (m): where the rim of the real contact ends (phi_f, phi_fs and the area that carries tau1
        at that cutoff, interpolated on the source's cutoff grid); None: the source's own cutoff."""
        if self.source is None:
            one, zero = np.ones(U.size), np.zeros(U.size)
            return dict(A=zero, phif=one, phifs=zero, phifp=one)
        kw = {} if gap_cutoff is None else dict(gap_cutoff=gap_cutoff)
        f = self.source.interpolate(np.maximum(U, GAP_FLOOR) * sc.delta,
                                    names=("area_fraction", "phi_f", "phi_fs", "phi_fp"), **kw)
        return dict(A=f["area_fraction"], phif=f["phi_f"], phifs=f["phi_fs"], phifp=f["phi_fp"])

    def range_report(self, u, *, gap_cutoff=None):
        """Where the local separations ``u`` (m) lie against the source's rows: a dict with ``below`` / ``above``
        (fraction of the values below the smallest / above the largest tabulated separation), ``u_min_ratio`` =
        min(u) / (smallest tabulated separation) (< 1: the film went below the table, where the source holds or
        extrapolates its last row) and ``u_max_ratio`` = max(u) / (largest tabulated separation) (> 1: the source's
        large-separation asymptotes are used), and with ``gap_cutoff`` (m) ``rim_cutoff_ratio`` = gap_cutoff over
        the smallest cutoff of the source's grid (< 1: extrapolated below the grid).  Empty for smooth surfaces."""
        if self.source is None:
            return {}
        g = np.asarray(getattr(self.source, "mean_gap", ()), dtype=float)
        g = g[np.isfinite(g)]
        if g.size == 0:
            return {}
        u = np.asarray(u, dtype=float)
        lo, hi = float(g.min()), float(g.max())
        out = dict(below=float(np.mean(u < lo)), above=float(np.mean(u > hi)),
                   u_min_ratio=float(u.min() / lo), u_max_ratio=float(u.max() / hi),
                   table_min=lo, table_max=hi)
        grid = (getattr(self.source, "cutoffs", None) or {}).get("gap_cutoff")
        if gap_cutoff is not None and grid is not None and len(grid):
            out["rim_cutoff_ratio"] = float(gap_cutoff / np.min(grid))
        return out


@dataclass(frozen=True, eq=False)
class Flux:
    """Face fluxes of one state and the pieces their Jacobian needs (scaled units)."""

    f: dict  # node factors (LocalFactors.flow)
    dX: np.ndarray
    dP: np.ndarray
    kf: np.ndarray  # face conductances U_f^3 phi_p / lam
    dkf: np.ndarray | None
    C: np.ndarray  # Couette flux of a full film at the nodes
    dC: np.ndarray | None
    Cf: np.ndarray  # full-film Couette flux at the faces (second-order upwind)
    J: np.ndarray  # face fluxes


def film_flux(P, U, X, beta, factors: LocalFactors, sc: Scales, *, deriv=True, theta=None) -> Flux:
    """Face fluxes J (units of v delta / 2) of the finite-volume Reynolds equation and their parts.  ``beta`` is
    the upwind extrapolation weight of each face (0.5 dX_i / dX_{i-1}; 0 at the first face).  ``theta``: the fluid
    fraction of the nodes (Elrod-Adams), which carries the Couette flux first-order upwind (a partial film's
    fraction is discontinuous at a reformation front, where a second-order extrapolation would overshoot);
    None for a full film."""
    dX = np.diff(X)
    Uf = 0.5 * (U[:-1] + U[1:])
    f, ff = factors.flow_nodes_faces(U, Uf, sc, deriv=deriv)
    kf = Uf ** 3 * ff["phip"] / sc.lam
    # Couette flux (eq 5) with the table's own phi_s: the case B sign flip (eq 8) is already in the table
    C = U + sc.S * f["phis"]
    dkf = dC = None
    if deriv:
        dkf = (3 * Uf ** 2 * ff["phip"] + Uf ** 3 * ff["dphip"]) / sc.lam
        dC = 1 + sc.S * f["dphis"]
    dP = np.diff(P)
    # second-order upwind Couette flux (v > 0): C linearly extrapolated from the two upstream nodes to the
    # face (first order at the inlet face); stable where Poiseuille flow vanishes, unlike central fluxes
    Cf = C[:-1] + beta * (C[:-1] - np.concatenate([C[:1], C[:-2]]))
    J = -kf * dP / dX + (Cf if theta is None else theta[:-1] * Cf)
    return Flux(f, dX, dP, kf, dkf, C, dC, Cf, J)


def reynolds_bands(fl: Flux, beta, n):
    """dR/dP (tridiagonal) and dR/dU (bands -2 .. +1, second-order upwind) of the control-volume residuals
    R_i = J_{i+1/2} - J_{i-1/2} of the interior nodes, stored by offset d as arrays over the column j:
    band[d][j] = dR_{j+d} / d(.)_j.  Also the face derivatives dJ/dU at each face's upstream (``dJa``) and
    downstream (``dJb``) node and the face conductances ``g``."""
    i = np.arange(1, n - 1)
    g = fl.kf / fl.dX  # face conductances
    dJa = -0.5 * fl.dkf * fl.dP / fl.dX + fl.dC[:-1] * (1 + beta)  # dJ_face / dU at its upstream node
    dJb = -0.5 * fl.dkf * fl.dP / fl.dX  # ... at its downstream node
    Pb = {d: np.zeros(n) for d in (-1, 0, 1)}
    Ub = {d: np.zeros(n) for d in (-1, 0, 1, 2)}
    Pb[0][i] = g[i] + g[i - 1]
    Pb[-1][i + 1] = -g[i]  # R_i / P_{i+1}
    Pb[1][i - 1] = -g[i - 1]  # R_i / P_{i-1}
    Ub[-1][i + 1] = dJb[i]  # R_i / U_{i+1}
    Ub[0][i] = dJa[i] - dJb[i - 1]
    Ub[1][i - 1] = -beta[i] * fl.dC[i - 1] - dJa[i - 1]  # R_i / U_{i-1}
    Ub[2][i[1:] - 2] = beta[i[1:] - 1] * fl.dC[i[1:] - 2]  # R_i / U_{i-2}
    return Pb, Ub, g, dJa, dJb


def split_elrod_adams(Z, eps):
    """Pressure and fluid fraction of the Elrod-Adams unknown Z: P = (Z + r)/2 and theta = exp(-(r - Z)/2) with
    r = sqrt(Z^2 + eps^2): a full film (Z > 0: P = Z, theta = 1) or a partial one (Z < 0: P = 0, ln theta = Z), the
    complementarity P >= 0, theta <= 1, P ln(theta) = -eps^2/4 smoothed by eps.  The fluid fraction is carried by
    its logarithm because in a cavity or a starved inlet it follows q / u over decades (theta = 1e-2 at the inlet
    end of a starved cylinder), where a linear unknown crowds its bound theta > 0 and stalls Newton (measured).
    Returns P, theta and their derivatives in Z."""
    r = np.sqrt(Z * Z + eps * eps)
    P = 0.5 * (Z + r)
    theta = np.exp(-0.5 * (r - Z))
    return P, theta, 0.5 * (1 + Z / r), theta * 0.5 * (1 - Z / r)


def elrod_adams_bands(fl: Flux, beta, theta, Pz, Tz, n):
    """Jacobian bands of the Elrod-Adams mass balance R_i = J_{i+1/2} - J_{i-1/2}, i = 1 .. n-1, where the last
    node's outer face is the outflow J_{n-1/2} = theta_{n-1} C_{n-1} (Couette only, p' = 0 beyond: the cavitated
    outlet).  Unknowns Z (pressure and fluid fraction, :func:`split_elrod_adams`, derivatives Pz, Tz) and U;
    bands stored as in :func:`reynolds_bands`.  Also the first face's derivatives (dJ_0/dZ_0, dJ_0/dZ_1, dJ_0/dU_0,
    dJ_0/dU_1), which the inlet row needs."""
    # faces 0 .. n-1, the last the virtual outflow face: no conductance, first-order Couette (beta = 0)
    g = np.concatenate([fl.kf / fl.dX, [0.0]])
    Cf = np.concatenate([fl.Cf, [fl.C[-1]]])
    b_ext = np.concatenate([beta, [0.0]])
    grad = np.concatenate([-0.5 * fl.dkf * fl.dP / fl.dX, [0.0]])  # d(-kf dP/dX)/dU at either node of a face
    a = g * Pz + Cf * Tz  # dJ_f / dZ_f (f's upstream node)
    b = -g[:-1] * Pz[1:]  # dJ_f / dZ_{f+1}
    dJa = grad + theta * fl.dC * (1 + b_ext)  # dJ_f / dU_f
    dJb = grad[:-1]  # dJ_f / dU_{f+1}
    i = np.arange(1, n)
    Zb = {d: np.zeros(n) for d in (-1, 0, 1)}
    Ub = {d: np.zeros(n) for d in (-1, 0, 1, 2)}
    Zb[0][i] = a[i] - b[i - 1]
    Zb[-1][i[:-1] + 1] = b[i[:-1]]
    Zb[1][i - 1] = -a[i - 1]
    Ub[0][i] = dJa[i] - dJb[i - 1]
    Ub[-1][i[:-1] + 1] = dJb[i[:-1]]
    Ub[1][i - 1] = -theta[i] * b_ext[i] * fl.dC[i - 1] - dJa[i - 1]
    Ub[2][i[1:] - 2] = theta[i[1:] - 1] * b_ext[i[1:] - 1] * fl.dC[i[1:] - 2]
    return Zb, Ub, (a[0], b[0], dJa[0], dJb[0])


def inlet_moments(U_L, Uq, wq, X0, Xq):
    """(A, B, C) = int dX / U^k and (a, b, c) = int (X_0 - X) dX / U^k (k = 2, 3, 4) over the far inlet X < X_0,
    by the quadrature (Xq, wq) on the gap's extension Uq (scaled units; U_L = Uq at X_0).

    The fully flooded pressure at the inlet end is p(-L) = int_-inf^-L 6 eta v (u - h*)/u^3 dx, in scaled units
    P_0 = lam (A - J_0 B) with J_0 = h*/delta the throughput (smooth factors: at the inlet end u >> h_rms).
    It is O(L^-3) of the peak pressure (8 eta v R^2/L^3 on the bare parabola); imposing it instead of p = 0
    leaves the error of the gap's extension, whose curvature differs from 1/R by the elastic deflection's
    far field -(2 w/(pi E_r)) ln|x| + O(1/x): relative O(ln L / L^2), so O(L^-5 ln L) in the pressure.
    The far inlet also carries load, int_-inf^-L p dx = X_0 P_0 - int X P' dX = lam (a - J_0 b), O(L^-2) of w
    (4 eta v R^2 / L^2 on the parabola), which the load balance must include; its elastic deflection near the
    contact is, up to a uniform shift taken up by the approach u0, O(L^-3) and is left out."""
    inv = 1.0 / Uq
    lever = wq * (X0 - Xq)
    return (tuple(float(wq @ inv ** k) for k in (2, 3, 4)), tuple(float(lever @ inv ** k) for k in (2, 3, 4)))


def cavity_fraction(P, U, f, J, wet, *, S, cavitation):
    """The fluid fraction theta of the nodes (1 where the film is full), the throughput that leaves through the
    outlet end, and the number of reformations inside the domain.

    The cavitated nodes are those where the complementarity's Reynolds side is active (P ~ 0, flux created:
    ``wet`` false).  With cavitation = "jfo" a cavity is filled by streamers that carry the flux q entering it
    (mass conservation, p = 0 so no Poiseuille flow): theta = q / C with C = u + h_rms phi_s the Couette flux
    of a full film (scaled), clipped to [0, 1].  The pressure field is the Reynolds one; it is the JFO field as
    long as no full film re-forms downstream of a cavity inside the domain (``reformations`` counts such
    re-formations: there the Reynolds pressure assumes a full film where JFO would carry the streamers'
    deficit; 0 on every smooth and rough contact measured, README).  "swift-stieber": theta = 1."""
    n = P.size
    cav = np.zeros(n, bool)
    # a cavity creates flux (the Reynolds residual's active side): beyond 1e-6 of the throughput, 100x the
    # Newton tolerance on flux defects, so that round-off at the fully flooded inlet of a slow contact (P and
    # its residual both ~0 there) is not taken for a cavity (measured: E_r = 1 MPa, 1 mPa s, 1e-7 m/s).  The
    # throughput is the inlet face's flux, not the largest one: a cavity's flux grows with its gap, so the largest
    # is at a long outlet's end, and against it the slow cavities of a fine mesh (1e-2 of the throughput per cell
    # at 1e-5 m/s on the paper's smooth cylinder, 801 nodes) were taken for full film, theta = 1, on the 4x
    # domain of meanfield.adaptive, where mu moved by +1.2e-3: the detection's error, not the domain's (measured).
    # The floor, 1e-12 of the largest flux (10^4 x its round-off), keeps a vanishing throughput (a sealed inlet)
    # from making round-off a cavity
    created = np.diff(J) > max(1e-6 * abs(J[0]), 1e-12 * np.abs(J).max())
    cav[1:-1] = ~wet & created
    cav[-1] = cav[-2]
    starts = np.nonzero(cav[1:] & ~cav[:-1])[0] + 1
    ends = np.nonzero(~cav[1:] & cav[:-1])[0] + 1  # first full node after a cavity
    theta = np.ones(n)
    if cavitation == "swift-stieber":
        return theta, None, int(ends.size)
    C = U + S * f["phis"]
    flux_out = float(J[-1])
    for i0 in starts:
        i1 = ends[ends > i0][0] if np.any(ends > i0) else n
        q = float(J[i0 - 1])  # the face flux entering the cavity: the throughput of the full film upstream
        with np.errstate(divide="ignore", invalid="ignore"):
            theta[i0:i1] = np.where(C[i0:i1] > q, np.clip(q / C[i0:i1], 0.0, 1.0), 1.0)
        if i1 == n:
            flux_out = q
    return theta, flux_out, int(ends.size)


def film_front_fractions(theta, P, U, C, J, phip, dX, *, lam):
    """The fluid fraction of each cell (node pair), for the Couette stress of a film with moving fronts.

    Inside a cell the fraction is the mean of its nodes' fractions, except where a partial film (node k) meets
    a full film downstream (node k + 1): the meniscus of a starved inlet, or a full film re-forming.  There the
    fraction jumps from theta_k to 1 at the front, and the nodes' mean would place the jump at the cell's middle
    whatever the solution says, an O(dX) error in the Couette friction that does not converge smoothly with the
    mesh (measured on the starved rigid cylinder, 0.08 of the flooded layer: +1.6e-3 / +1.25e-3 / +8.5e-4 in mu
    on 201 / 401 / 801 nodes).  The front is where the full film's pressure reaches zero: upstream of node k + 1
    the full film carries the flux J_k, so dP/dX = lam (C - J_k) / (U^3 phi_p) (the flux of
    :func:`film_flux` solved for the gradient), and the full part of the cell is P_{k+1} / (dP/dX) long, to
    O(dX^2).  All quantities scaled as in :func:`film_flux`; returns n - 1 cell fractions."""
    cells = 0.5 * (theta[1:] + theta[:-1])
    front = np.nonzero((theta[:-1] < 1.0) & (theta[1:] >= 1.0))[0]
    if front.size:
        k1 = front + 1
        slope = lam * (C[k1] - J[front]) / (U[k1] ** 3 * phip[k1])
        with np.errstate(divide="ignore", invalid="ignore"):
            full = np.where(slope > 0, np.clip(P[k1] / (slope * dX[front]), 0.0, 1.0), 0.5)
        cells[front] = theta[front] * (1.0 - full) + full
    return cells
