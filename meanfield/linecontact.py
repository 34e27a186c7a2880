"""Macroscale line contact: a long elastic cylinder sliding on a lubricated flat (paper eqs 1-7, 9-31).

Steady sliding at speed v of a cylinder (radius R, load per unit length w) on a flat; reduced modulus E_r.
Unknowns on a non-uniform node set: fluid pressure p(x), mean separation u(x) and the rigid approach u0.

* gap (eq 4):      u = u0 + x^2/(2R) - (2/(pi E_r)) int p0(x') ln|x - x'| dx',  p0 = p + p_cont(u)
* load (eq 2):     int p0 dx = w
* Reynolds (eq 7): d/dx [ u^3 phi_p/(12 eta) dp/dx - u v/2 - s h_rms phi_s v/2 ] = 0,  s = +1 case A, -1 case B
* cavitation:      p >= 0, Reynolds residual >= 0, complementary (Reynolds / Christopherson condition),
                   imposed by the Fischer-Burmeister function so that Newton sees one smooth system; in the
                   cavity only the streamers' fluid fraction shears (cavitation="jfo", default) or the full gap
                   ("swift-stieber")
* far fields:      fully flooded; beyond the mesh the gap is extended exactly (parabola + elastic deflection of
                   the solved pressure), the inlet end carries the far field's pressure and load, and the far
                   fields' friction is added by quadrature, so mu does not depend on the domain (issue 22)

Discretisation: pressure piecewise linear on the nodes (exact log-kernel integrals), finite-volume
Reynolds with arithmetic-mean face conductance and second-order upwind Couette flux (stable at every
speed; film thickness converges with order 1.97 against Martin's solution).  Newton with the analytic
Jacobian, step control that keeps u > 0, a merit that weighs the Reynolds rows as relative flux errors,
and continuation in speed.

Scalings: x = l X, u = (l^2/R) U, p = (w/l) P with l = max(Hertz half-width, Martin inlet length).
"""
from __future__ import annotations

import math
import reprlib
import warnings
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg as sla

from homog import runtime
from homog import validate as V
from homog.errors import NoConvergence

from .ehl import martin_film

__all__ = ["LineContact", "LineContactResult", "SealedTransition", "hertz_line", "stribeck_table"]


class SealedTransition(NoConvergence):
    """Newton failed where the film has reached the factor table's percolation threshold.

    There the fluid stops percolating along the sliding direction (phi_p = 0, zero Couette flux in case A), a
    lubricated contact holds its gap at the threshold, and below some speed the steady states are not unique
    (measured on the main job's gamma = 1 table at 3.3e-4 m/s: mu = 8.5 and 14.7 both converge; README).  A
    :class:`homog.NoConvergence` with ``speed`` (m/s), ``gap_min`` (m, of the last iterate) and ``threshold``
    (m, the smallest tabulated separation at which the fluid still percolates).
    """

    def __init__(self, message, *, residual, iterations, history=(), speed, gap_min, threshold):
        self.speed, self.gap_min, self.threshold = float(speed), float(gap_min), float(threshold)
        super().__init__(message, residual=residual, iterations=iterations, history=history)


def stribeck_table(results, speeds) -> dict:
    """Columns of a Stribeck curve from one :class:`LineContactResult` per speed (see ``LineContact.stribeck``)."""
    keys = ["mu", "h_min", "h_central", "fluid_load_fraction", "balance", "iterations"]
    out = {key: np.array([getattr(r, key) for r in results]) for key in keys}
    out["mass_balance"] = np.array([r.info["mass_balance"] for r in results])
    for part in results[0].parts:
        out[part] = np.array([r.parts[part] for r in results])
    for part in results[0].parts_lower:
        out[f"{part}_lower"] = np.array([r.parts_lower[part] for r in results])
    out["mu_lower"] = np.array([sum(r.parts_lower.values()) for r in results])
    out["speed"] = np.asarray(speeds, dtype=float)
    out["results"] = list(results)
    return out


def hertz_line(*, load, radius, E_r):
    """Hertz line contact on a rigid flat: half-width a = sqrt(4 w R/(pi E_r)) (m), p_max = 2 w/(pi a) (Pa)."""
    a = math.sqrt(4 * load * radius / (math.pi * E_r))
    return a, 2 * load / (math.pi * a)


def _log_kernel(X, at=None):
    """K[i, j] = int hat_j(t) ln|x_i - t| dt for hat functions on the nodes X (exact), at the points x = ``at``
    (default: the nodes themselves)."""
    X = np.asarray(X, dtype=float)
    n = X.size
    at = X if at is None else np.asarray(at, dtype=float)

    def F0(u):  # int ln|u| du
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(u == 0, 0.0, u * np.log(np.abs(u)) - u)

    def F1(u):  # int u ln|u| du
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(u == 0, 0.0, 0.5 * u * u * np.log(np.abs(u)) - 0.25 * u * u)

    K = np.zeros((at.size, n))
    xi = at[:, None]
    for seg in range(n - 1):
        a, b = X[seg], X[seg + 1]
        h = b - a
        ua, ub = a - xi, b - xi
        I0 = F0(ub) - F0(ua)                      # int_a^b ln|t - x| dt
        I1 = (F1(ub) - F1(ua)) + xi * I0          # int_a^b t ln|t - x| dt
        K[:, seg] += ((b * I0 - I1) / h)[:, 0]     # falling part of hat seg
        K[:, seg + 1] += ((I1 - a * I0) / h)[:, 0]  # rising part of hat seg+1
    return K


class _Jacobian:
    """The line-contact Jacobian by blocks: banded Reynolds rows (``P_bands``, ``U_bands``: offset d -> array over
    the column j of entries (j + d, j)), the gap rows [kel K, I + kel K diag(dpc), -1] and the load row
    [wq, wq dpc, 0]."""

    def __init__(self, P_bands, U_bands, kK, dpc, wq, load_P=None, load_U=None):
        self.P_bands, self.U_bands, self.kK, self.dpc, self.wq = P_bands, U_bands, kK, dpc, wq
        # the load row: d/dP and d/dU (the far inlet's load adds entries at the first two nodes)
        self.load_P = wq if load_P is None else load_P
        self.load_U = wq * dpc if load_U is None else load_U
        self.n = dpc.size

    @staticmethod
    def band_matvec(bands, x):
        n = x.size
        y = np.zeros(n)
        for d, col in bands.items():
            lo, hi = max(0, -d), min(n, n - d)
            y[lo + d:hi + d] += col[lo:hi] * x[lo:hi]
        return y

    def matvec(self, dz):
        n = self.n
        dP, dU, dU0 = dz[:n], dz[n:2 * n], dz[2 * n]
        dp0 = dP + self.dpc * dU
        return np.concatenate([self.band_matvec(self.P_bands, dP) + self.band_matvec(self.U_bands, dU),
                               dU + self.kK @ dp0 - dU0, [self.load_P @ dP + self.load_U @ dU]])

    def dense(self):
        n = self.n
        J = np.zeros((2 * n + 1, 2 * n + 1))
        for off, bands in ((0, self.P_bands), (n, self.U_bands)):
            for d, col in bands.items():
                j = np.arange(max(0, -d), min(n, n - d))
                J[j + d, off + j] = col[j]
        J[n:2 * n, :n] = self.kK
        J[n:2 * n, n:2 * n] = self.kK * self.dpc[None, :] + np.eye(n)
        J[n:2 * n, 2 * n] = -1.0
        J[2 * n, :n] = self.load_P
        J[2 * n, n:2 * n] = self.load_U
        return J


@dataclass(frozen=True, eq=False)
class LineContactResult:
    """One steady solution (SI units).  Friction parts are coefficients (force / normal force) on the
    cylinder (upper body, ``parts``, summing to ``mu``) and on the counter-surface (lower body, ``parts_lower``,
    in the same x direction: they oppose the upper body's, and eq 31 says the two sums cancel up to the fluid
    pressure's end terms); ``balance`` is the relative residual of the tangential balance (eq 31);
    ``info["mass_balance"]`` the largest Reynolds flux defect of a pressurized control volume relative to
    the throughput."""

    speed: float
    mu: float
    parts: dict
    h_min: float
    h_central: float
    u0: float
    fluid_load_fraction: float
    x: np.ndarray
    p_fluid: np.ndarray
    p_cont: np.ndarray
    gap: np.ndarray
    balance: float
    iterations: int
    residual: float
    info: dict = field(default_factory=dict)
    parts_lower: dict = field(default_factory=dict)


class LineContact:
    """Steady mixed-lubrication line contact.

    Parameters (keyword-only, SI)
    ----------
    radius : m;  load : N/m (per unit length);  E_r : Pa;  eta : Pa s;  tau1 : Pa (shear stress in the
    area of real contact);  factors : object with ``interpolate(u)`` -> dict(p_cont, area_fraction, phi_p_xx,
    phi_s, phi_f, phi_fs, phi_fp) and ``hrms`` (a :class:`homog.FactorTable`, or mean-field factors), or
    None for smooth surfaces (no asperity contact, all phi = 1, phi_s = 0);  case : "A" (roughness on the
    stationary cylinder) or "B" (roughness on the sliding flat);  nodes : mesh size.
    cavitation : "jfo" (default) or "swift-stieber", what shears in the cavitated zone (see ``_cavity_fraction``).
    Both use the Reynolds (Swift-Stieber) rupture condition p = p' = 0 for the pressure, which is also the
    Jakobsson-Floberg-Olsson rupture condition; with a fully flooded inlet and no reformation inside the domain
    the two pressure fields are the same.  "jfo": mass conservation, the film ruptures into streamers that carry
    the rupture flux, so only the fluid fraction theta = q / (Couette flux) shears (Jakobsson & Floberg 1957,
    Olsson 1965, Elrod 1981; Dowson & Taylor, Annu. Rev. Fluid Mech. 11, 35, 1979).  "swift-stieber": the full
    gap shears in the cavity (the solver's behaviour before issue 22), which does not conserve mass and
    overestimates the friction (+16 % on the rigid cylinder, ``meanfield.ehl.martin_friction``).
    inlet, outlet : domain ends in units of the length scale l (defaults 4 and 1.6).  The contact is fully
    flooded: beyond the ends the gap is extended by its exact elastic form (parabola + log-kernel deflection of
    the solved pressure), and the film friction of the far fields (x < -inlet l, x > outlet l) is added by
    quadrature (``_tails``), so that mu does not depend on where the mesh ends; the inlet pressure is the
    far-field Reynolds integral instead of 0 (``_inlet_pressure``).  Pass them to force a domain.  phi_p_min : conductance floor added to phi_p (where the contact percolates, phi_p = 0).
    fb_eps : final smoothing of the cavitation complementarity (> 0).  It leaves a flux defect that grows as
    fb_eps^2 / v^2 where asperities carry the load: with 1e-12 the O-ring cord at 155.5 N lost 4e-5 of its
    throughput at 1e-6 m/s, with 1e-14 4e-9, the same iterations and mu (measured over the paper's 28
    parameter sets, 1e-6-10 m/s).
    """

    # node density weights: background, Hertz core, edge layers (see _mesh); the core weight is raised where the
    # smooth film is below h_rms / 10 on rough surfaces (asperity contact and sealed fluid fill the Hertz zone)
    _MESH_WEIGHTS = (0.3, 0.3, 0.9)
    _MESH_CORE_BOUNDARY = 2.0

    def __init__(self, *, radius, load, E_r, eta, tau1=0.0, factors=None, case="A", nodes=301,
                 inlet=4.0, outlet=1.6, phi_p_min=1e-6, fb_eps=1e-14, cavitation="jfo"):
        self.R = V.positive("radius", radius)
        self.w = V.positive("load", load)
        self.E_r = V.positive("E_r", E_r)
        self.eta = V.positive("eta", eta)
        self.tau1 = V.real("tau1", tau1, lo=0.0)
        self.case = V.choice("case", case, ("A", "B"))
        self.n = V.integer("nodes", nodes, lo=21)
        self.inlet = V.positive("inlet", inlet)
        self.outlet = V.positive("outlet", outlet)
        self.cavitation = V.choice("cavitation", cavitation, ("jfo", "swift-stieber"))
        if factors is not None and not hasattr(factors, "interpolate"):
            raise ValueError("factors must provide interpolate(u) (e.g. a homog.FactorTable) or be None")
        # phi_s and phi_fs change sign between the cases (eq 8); a table made for the other case would
        # silently reverse the roughness-induced Couette flow
        if factors is not None and getattr(factors, "case", self.case) != self.case:
            raise ValueError(f"case = {self.case!r} but the factor table was made for case {factors.case!r}; "
                             "build the table with the same case")
        self.factors = factors
        self.phi_p_min = V.real("phi_p_min", phi_p_min, lo=0.0, hi=1.0, lo_open=True)
        self.fb_eps = V.real("fb_eps", fb_eps, lo=0.0, hi=1e-3, lo_open=True)
        self._eps = self.fb_eps
        self.hrms = float(getattr(factors, "hrms", 0.0)) if factors is not None else 0.0
        self.a_hertz, self.p_hertz = hertz_line(load=self.w, radius=self.R, E_r=self.E_r)
        self._far = 1.0  # weight of the far inlet's pressure and load (``_system``)

    # ------------------------------------------------------------------ mesh and scales
    def _setup(self, speed):
        h_martin = martin_film(load=self.w, radius=self.R, eta=self.eta, speed=speed)
        ell = max(self.a_hertz, math.sqrt(2 * self.R * h_martin) * 1.5)
        Ep = 2 * self.E_r
        Ud, Wd = self.eta * speed / 2 / (Ep * self.R), self.w / (Ep * self.R)
        h_ehl = 3.0 * self.R * (2 * Ud) ** 0.6 * Wd ** -0.2
        # soft-EHL inlet/outlet layers at x = -a, +a have width ~ a (h / (a^2/R))^(2/3)
        layer = min(0.3, max(2e-4, 2.0 * (h_ehl * self.R / self.a_hertz ** 2) ** (2 / 3)))
        # both quantized (ell up to 10 % steps above the Hertz half-width, the layer to e^(1/4) steps): a Stribeck
        # sweep keeps one mesh and its log kernel over many speeds, and continues on the same nodes
        k_ell = math.ceil(math.log(ell / self.a_hertz) / 0.1 - 1e-9)
        k_layer = round(math.log(layer) * 4)
        ell = self.a_hertz * math.exp(0.1 * k_ell)
        layer = math.exp(k_layer / 4)
        boundary = self.factors is not None and min(h_ehl, h_martin) < 0.1 * self.hrms
        key = (k_ell, k_layer, boundary)
        if getattr(self, "_key", None) != key:
            self._key = key
            self.ell = ell
            self.X = self._mesh(self.a_hertz / ell, layer * self.a_hertz / ell, boundary)
            X = self.X
            self.K = _log_kernel(X)
            dx = np.diff(X)
            wq = np.zeros_like(X)
            wq[:-1] += dx / 2
            wq[1:] += dx / 2
            self.wq = wq  # integral of each hat function
            # face i+1/2 sits dX_i / 2 downstream of node i: extrapolation weight from node i-1 to node i
            self._beta = np.concatenate([[0.0], 0.5 * dx[1:] / dx[:-1]])
            self._tail_nodes = {end: self._tail_quadrature(X[0 if end == "inlet" else -1]) for end in ("inlet", "outlet")}
        self.delta = self.ell ** 2 / self.R
        self.ps = self.w / self.ell
        self.kel = 2 * self.ps * self.ell / (math.pi * self.E_r * self.delta)
        self.lam = 6 * self.eta * speed * self.ell / (self.delta ** 2 * self.ps)
        self.S = self.hrms / self.delta
        if getattr(self, "_kK_key", None) != (key, self.kel):
            self._kK_key = (key, self.kel)
            self._kK = self.kel * self.K  # the elastic block of the Jacobian (constant on a mesh)
            self._kKT = np.asfortranarray(self._kK.T)

    # Gauss-Legendre points of the far-field quadratures in t = X_end / X in (0, 1]: a parabolic gap makes the
    # integrands ~ 1/X^2 dX = dt / X_end, smooth in t, and the log-kernel deflection adds t^2 ln t terms
    # (measured: 16 -> 32 points change mu by < 1e-12 on the Fig. 1 cylinder)
    _TAIL_POINTS = 32

    def _tail_quadrature(self, X_end):
        """Points X (scaled) beyond the domain end ``X_end`` (its sign gives the side), weights dX, and the log kernel
        of the mesh's hat functions there (the elastic deflection of the gap outside the domain)."""
        t, wt = np.polynomial.legendre.leggauss(self._TAIL_POINTS)
        t, wt = 0.5 * (t + 1), 0.5 * wt
        Xq = X_end / t
        return Xq, abs(X_end) * wt / t ** 2, _log_kernel(self.X, at=Xq)

    def _mesh(self, a, layer, boundary=False):
        """Nodes on [-inlet, outlet] (units of l) by equidistribution of a density that is uniform inside
        the Hertz zone |X| < a and peaks (Gaussian, width ``layer``) at the inlet and outlet edges X = -a, +a."""
        lo, hi = -self.inlet, self.outlet
        t = np.linspace(lo, hi, 20001)
        core = max(a, 0.7)  # Hertz zone, or the hydrodynamic pressure zone when that is wider
        # weights of background, core and edge layers chosen by the measured error of 10-speed Stribeck curves
        # against 801 nodes at 201 (smooth / rough paper cylinder): 0.3/1.0/0.6 gave 4.7e-3 / 2.1e-3 in mu,
        # 0.3/0.3/0.9 gives 1.1e-3 / 1.8e-3.  In the boundary regime of a heavy rough contact (O-ring cord,
        # 155.5 N, 1e-5 m/s: mu = 0.527 on 601 nodes) the core needs more: 201 nodes give 0.88 with core weight
        # 0.3, 0.68 with 1.0 and 0.58 with 2.0
        w_base, w_core, w_edge = self._MESH_WEIGHTS
        if boundary:
            w_core = self._MESH_CORE_BOUNDARY
        rho = w_base + (np.abs(t) < core) * w_core / core
        for c in (-a, a):
            rho = rho + w_edge / layer * np.exp(-0.5 * ((t - c) / layer) ** 2) * min(1.0, a / 0.3)
        cum = np.concatenate([[0.0], np.cumsum(0.5 * (rho[1:] + rho[:-1]) * np.diff(t))])
        return np.interp(np.linspace(0, cum[-1], self.n), cum, t)

    def _fac(self, U, faces=False, deriv=True):
        """Factors and (with ``deriv``) their U-derivatives at scaled separations U (the table's own
        piecewise derivatives); on ``faces`` only the pressure flow factor, all the Reynolds conductance needs."""
        n = U.size
        if self.factors is None:
            one, zero = np.ones(n), np.zeros(n)
            return dict(pc=zero, dpc=zero, phip=one, dphip=zero, phis=zero, dphis=zero, A=zero,
                        phif=one, phifs=zero, phifp=one)
        u = np.maximum(U, 1e-12) * self.delta
        names = ("phi_p_xx",) if faces else ("p_cont", "phi_p_xx", "phi_s")
        f = self.factors.interpolate(u, names=names, derivative=deriv)
        # where the contact percolates phi_p = 0 and the fluid pressure would be undetermined: a floor
        # of phi_p_min keeps the Reynolds operator regular (flow there is ~1e-6 of the smooth value).  Added,
        # not max(phi_p, floor): the table's spline reaches 0 with zero slope, so the sum stays C1 and the
        # Jacobian has no kink where the percolation threshold crosses the contact
        phip = f["phi_p_xx"] + self.phi_p_min
        out = dict(phip=phip)
        if deriv:
            out["dphip"] = f["d_phi_p_xx"] * self.delta
        if not faces:
            out.update(pc=f["p_cont"] / self.ps, phis=f["phi_s"])
            if deriv:
                out.update(dpc=f["d_p_cont"] * self.delta / self.ps, dphis=f["d_phi_s"] * self.delta)
        return out

    def _friction_factors(self, U):
        """The shear-stress factors and the contact area fraction (for the friction split of a solution)."""
        if self.factors is None:
            one, zero = np.ones(U.size), np.zeros(U.size)
            return dict(A=zero, phif=one, phifs=zero, phifp=one)
        f = self.factors.interpolate(np.maximum(U, 1e-12) * self.delta,
                                     names=("area_fraction", "phi_f", "phi_fs", "phi_fp"))
        return dict(A=f["area_fraction"], phif=f["phi_f"], phifs=f["phi_fs"], phifp=f["phi_fp"])

    # ------------------------------------------------------------------ residual and Jacobian
    def _flux(self, P, U, deriv=True):
        """Face fluxes J (units of v delta / 2) of the finite-volume Reynolds equation and their parts."""
        f = self._fac(U, deriv=deriv)
        dX = np.diff(self.X)
        Uf = 0.5 * (U[:-1] + U[1:])
        ff = self._fac(Uf, faces=True, deriv=deriv)
        kf = Uf ** 3 * ff["phip"] / self.lam
        # Couette flux (eq 5) with the table's own phi_s: the case B sign flip (eq 8) is already in the table
        C = U + self.S * f["phis"]
        dkf = dC = None
        if deriv:
            dkf = (3 * Uf ** 2 * ff["phip"] + Uf ** 3 * ff["dphip"]) / self.lam
            dC = 1 + self.S * f["dphis"]
        dP = np.diff(P)
        # second-order upwind Couette flux (v > 0): C linearly extrapolated from the two upstream nodes to the
        # face (first order at the inlet face); stable where Poiseuille flow vanishes, unlike central fluxes
        b = self._beta
        Cf = C[:-1] + b * (C[:-1] - np.concatenate([C[:1], C[:-2]]))
        J = -kf * dP / dX + Cf
        return f, dX, dP, kf, dkf, C, dC, J

    def _system(self, z, jac=True):
        n = self.n
        P, U, U0 = z[:n], z[n:2 * n], z[2 * n]
        X, K = self.X, self.K
        f, dX, dP, kf, dkf, C, dC, J = self._flux(P, U, deriv=jac)
        R = np.zeros(n)
        R[1:-1] = J[1:] - J[:-1]
        # Fischer-Burmeister on interior nodes; the Reynolds residual enters as a relative flux error
        cR = R * self._rw
        # smoothed Fischer-Burmeister: P cR = eps^2 / 2 at the solution instead of 0 (eps = fb_eps, scaled
        # pressure units; a larger value (1e-7) can help Newton where both
        # the fluid pressure and the Reynolds residual vanish, e.g. inside a dry contact)
        rho = np.sqrt(P ** 2 + cR ** 2 + self._eps ** 2)
        F = np.empty(2 * n + 1)
        F[:n] = P + cR - rho
        (A_in, B_in, C_in), (a_in, b_in, c_in) = self._inlet_moments(U[0])
        # fully flooded inlet: the pressure the far field x < -inlet l builds (``_inlet_moments``); cavitated outlet
        far = self._far * self.lam  # 0 on the first pass of a cold start (``_solve_once``)
        F[0], F[n - 1] = P[0] - far * (A_in - J[0] * B_in), P[n - 1]
        p0 = P + f["pc"]
        F[n:2 * n] = U - U0 - 0.5 * X ** 2 + self.kel * (K @ p0)
        # the load, with the far inlet's share lam (a - J_0 b) (O(L^-2) of w: 2 % at the default inlet, rigid)
        F[2 * n] = self.wq @ p0 + far * (a_in - J[0] * b_in) - 1.0
        if not jac:
            return F, None
        # Reynolds rows: dR/dP tridiagonal, dR/dU with bands -2 .. +1 (second-order upwind), stored by offset
        # d as arrays over the column j: band[d][j] = dR_{j+d} / d(.)_j
        i = np.arange(1, n - 1)
        g = kf / dX  # face conductances
        dJa = -0.5 * dkf * dP / dX + dC[:-1] * (1 + self._beta)  # dJ_face / dU at its upstream node
        dJb = -0.5 * dkf * dP / dX  # ... at its downstream node
        Pb = {d: np.zeros(n) for d in (-1, 0, 1)}
        Ub = {d: np.zeros(n) for d in (-1, 0, 1, 2)}
        Pb[0][i] = g[i] + g[i - 1]
        Pb[-1][i + 1] = -g[i]  # R_i / P_{i+1}
        Pb[1][i - 1] = -g[i - 1]  # R_i / P_{i-1}
        Ub[-1][i + 1] = dJb[i]  # R_i / U_{i+1}
        Ub[0][i] = dJa[i] - dJb[i - 1]
        Ub[1][i - 1] = -self._beta[i] * dC[i - 1] - dJa[i - 1]  # R_i / U_{i-1}
        Ub[2][i[1:] - 2] = self._beta[i[1:] - 1] * dC[i[1:] - 2]  # R_i / U_{i-2}
        w = (1 - cR / rho) * self._rw  # dFB/dcR times the row weight (0 on the Dirichlet rows)
        w[0] = w[-1] = 0.0
        for band in (Pb, Ub):
            for d, col in band.items():
                j = np.arange(n)
                rows = j + d
                ok = (rows >= 0) & (rows < n)
                col[ok] *= w[rows[ok]]
                col[~ok] = 0.0
        diag = 1 - P / rho
        diag[0] = diag[-1] = 1.0
        Pb[0] += diag
        # the inlet row: P_0 - lam (A(U_0) - J_0 B(U_0)), J_0 the first face's flux (a function of P_0, P_1, U_0, U_1)
        lam = far
        Pb[0][0] += lam * B_in * g[0]
        Pb[-1][1] = -lam * B_in * g[0]
        Ub[0][0] = -lam * (-2 * B_in - dJa[0] * B_in + 3 * J[0] * C_in)
        Ub[-1][1] = lam * B_in * dJb[0]
        load_P, load_U = self.wq.copy(), self.wq * f["dpc"]
        load_P[0] -= lam * b_in * g[0]
        load_P[1] += lam * b_in * g[0]
        load_U[0] += lam * (-2 * b_in - dJa[0] * b_in + 3 * J[0] * c_in)
        load_U[1] -= lam * b_in * dJb[0]
        return F, _Jacobian(Pb, Ub, self._kK, f["dpc"], self.wq, load_P, load_U)

    def _inlet_moments(self, U_L):
        """(A, B, C) = int dX / U^k and (a, b, c) = int (X_0 - X) dX / U^k (k = 2, 3, 4) over the far inlet X < X_0
        on the parabolic extension U = U_L + (X^2 - X_0^2)/2 of the gap (scaled units).

        The fully flooded pressure at the inlet end is p(-L) = int_-inf^-L 6 eta v (u - h*)/u^3 dx, in scaled units
        P_0 = lam (A - J_0 B) with J_0 = h*/delta the throughput (smooth factors: at the inlet end u >> h_rms).
        It is O(L^-3) of the peak pressure (8 eta v R^2/L^3 on the bare parabola); imposing it instead of p = 0
        leaves the error of the gap's extension, whose curvature differs from 1/R by the elastic deflection's
        far field -(2 w/(pi E_r)) ln|x| + O(1/x): relative O(ln L / L^2), so O(L^-5 ln L) in the pressure.
        The far inlet also carries load, int_-inf^-L p dx = X_0 P_0 - int X P' dX = lam (a - J_0 b), O(L^-2) of w
        (4 eta v R^2 / L^2 on the parabola), which the load balance must include; its elastic deflection near the
        contact is, up to a uniform shift taken up by the approach u0, O(L^-3) and is left out."""
        Xq, wq, _ = self._tail_nodes["inlet"]
        X0 = self.X[0]
        Uq = U_L + 0.5 * (Xq ** 2 - X0 ** 2)
        inv = 1.0 / Uq
        lever = wq * (X0 - Xq)
        return (tuple(float(wq @ inv ** k) for k in (2, 3, 4)), tuple(float(lever @ inv ** k) for k in (2, 3, 4)))

    def _film_estimate(self):
        """Film thickness estimate (m): the larger of the rigid (Martin) and soft-EHL (h_c ~ 3 R (2U)^0.6
        W^-0.2) smooth films, plus h_rms on rough surfaces."""
        Ep = 2 * self.E_r
        Ud, Wd = self.eta * self._speed / 2 / (Ep * self.R), self.w / (Ep * self.R)
        h = max(3.0 * self.R * (2 * Ud) ** 0.6 * Wd ** -0.2, martin_film(load=self.w, radius=self.R, eta=self.eta, speed=self._speed))
        return h + self.hrms

    def _initial(self):
        """Hertz pressure (scaled) and the gap it produces."""
        a = max(self.a_hertz / self.ell, 0.3)  # at high speed the pressure zone is wider than Hertz
        X = self.X
        P = np.where(np.abs(X) < a, np.sqrt(np.maximum(1 - (X / a) ** 2, 0)), 0.0)
        P /= self.wq @ P
        if self.factors is not None:
            P *= 0.5
        U_el = 0.5 * X ** 2 - self.kel * (self.K @ P)
        U0 = -U_el.min() + self._film_estimate() / self.delta
        U = U0 + U_el
        return np.concatenate([P, U, [U0]])

    @staticmethod
    def _dense_step(F, Jm):
        # equilibrate rows and columns: the blocks differ by many orders of magnitude at low speed
        dr = 1.0 / np.maximum(np.abs(Jm).max(axis=1), 1e-300)
        Js = Jm * dr[:, None]
        dc = 1.0 / np.maximum(np.abs(Js).max(axis=0), 1e-300)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", sla.LinAlgWarning)
            return sla.lu_solve(sla.lu_factor(Js * dc[None, :], check_finite=False), -F * dr,
                                check_finite=False) * dc

    def _step(self, F, jac):
        """Newton correction J dz = -F by eliminating the pressures through the banded Reynolds block.

        With A = dF_reyn/dP (tridiagonal), B = dF_reyn/dU (bands -2..+1) and W = (kel K) A^-1 (banded solves),
        the gap and load rows leave an (n+1)^2 dense system in (dU, dU0): 8x fewer flops than the full
        (2n+1)^2 LU.  Where A is near-singular (degenerate complementarity) the reduced step may be
        inaccurate: its linear residual is checked and the full equilibrated LU used instead."""
        n = self.n
        Pb, Ub = jac.P_bands, jac.U_bands
        # banded storage for solve_banded (upper, diagonal, lower): ab[1 + u - l, l] = A[u, l] -> offset d = u - l
        ab = np.zeros((3, n))
        ab[0, 1:] = Pb[-1][1:]  # A[j-1, j]: row j-1 = j + (-1)
        ab[1] = Pb[0]
        ab[2, :-1] = Pb[1][:-1]  # A[j+1, j]
        abT = np.zeros((3, n))  # A^T
        abT[0, 1:] = ab[2, :-1]
        abT[1] = ab[1]
        abT[2, :-1] = ab[0, 1:]
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", sla.LinAlgWarning)
                # W^T = A^-T (kel K)^T and v = A^-T wq from one banded solve with n + 1 right-hand sides
                rhs = np.empty((n, n + 1), order="F")
                rhs[:, :n] = self._kKT
                rhs[:, n] = jac.load_P
                X = sla.solve_banded((1, 1), abT, rhs, overwrite_b=True, check_finite=False)
        except (np.linalg.LinAlgError, ValueError):
            return self._dense_step(F, jac.dense())
        Wt, v = X[:, :n], X[:, n]
        # (W B)^T = B^T W^T and v B, B banded by offsets d (B[j + d, j] = Ub[d][j]): slices of rows of W^T
        WBt = np.zeros((n, n))
        vB = np.zeros(n)
        for d, col in Ub.items():
            lo, hi = max(0, -d), min(n, n - d)
            WBt[lo:hi] += col[lo:hi, None] * Wt[lo + d:hi + d]
            vB[lo:hi] += v[lo + d:hi + d] * col[lo:hi]
        S = np.empty((n + 1, n + 1))
        S[:n, :n] = self._kK * jac.dpc[None, :]
        S[:n, :n] -= WBt.T
        S[np.arange(n), np.arange(n)] += 1.0
        S[:n, n] = -1.0
        S[n, :n] = jac.load_U - vB
        S[n, n] = 0.0
        F1, F2, F3 = F[:n], F[n:2 * n], F[2 * n]
        rhs = np.concatenate([-F2 + F1 @ Wt, [-F3 + v @ F1]])
        y = self._dense_step(-rhs, S)  # solves S y = rhs, equilibrated
        dU, dU0 = y[:n], y[n]
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", sla.LinAlgWarning)
            dP = sla.solve_banded((1, 1), ab, -F1 - jac.band_matvec(Ub, dU), check_finite=False)
        dz = np.concatenate([dP, dU, [dU0]])
        lin = np.abs(jac.matvec(dz) + F).max()
        if not np.isfinite(lin) or lin > 1e-8 * max(np.abs(F).max(), 1e-300):
            return self._dense_step(F, jac.dense())
        return dz

    def _merit(self, F, D):
        return float(np.linalg.norm(D * F, np.inf))

    def _newton(self, z, tol=1e-8, max_iter=300, warm=False):
        """Smoothing Newton with backtracking, in phases that differ in the merit of the line search.

        * The Fischer-Burmeister smoothing eps follows the residual down to fb_eps, which restores a good
          Newton direction where strict complementarity fails (p = 0 and Reynolds residual = 0 at once, e.g.
          inside a dry asperity contact at low speed); convergence is judged at eps = fb_eps.
        * Phase 1 backtracks on the plain residual, whose Reynolds rows are weighted by lambda/dx (tiny at low
          speed): it settles the elastic, contact and load equations first, a robust homotopy in effect, but
          its "small residual" may leave the Reynolds flux far off (measured: 100 % flux spread at residual
          4e-5, O-ring cord at 93 N).  Phase 2 continues from there with the Reynolds rows weighted as relative
          flux errors (``_D``), the criterion of convergence, without smoothing (smoothing there stalled it:
          measured).  Phases 3 and 4 repeat 1 and 2 from the initial state without smoothing, which itself can
          stall Newton at ~1e-4 (measured: the same cord at 2.5-8 mm/s).
        * ``warm`` (a start from a neighbouring speed's solution): first up to 12 iterations in the final merit
          directly (5-6 per speed step in a Stribeck sweep, measured), then the phases above from the start.
        * A phase ends on stagnation: less than a halving over the last 20 of at least 40 iterations.  Slow
          linear stretches of ~0.5 %/iteration occur on the way in (steep p_cont(u), cavitation fronts moving
          node by node) and end in quadratic convergence; they are not failures."""
        n = self.n
        hist = []
        self._failed_state = None
        weak = np.ones_like(self._D)
        z_start = z.copy()
        it = 0
        # (merit, smoothing, restart from z_start, iteration cap of the phase)
        phases = ((weak, True, False, max_iter), (self._D, False, False, max_iter),  # settle, then polish
                  (weak, False, True, max_iter), (self._D, False, False, max_iter))  # again, unsmoothed
        if warm:
            # from a neighbouring speed's solution Newton usually converges in the final merit directly
            phases = ((self._D, False, False, 12),) + tuple((D, s, True, m) for D, s, _, m in phases[:1]) + phases[1:]
        for D, smooth, start, cap in phases:
            if start:
                z = z_start.copy()
            self._eps = self.fb_eps
            r_true = self._merit(self._system(z, jac=False)[0], D)
            since, phase_hist = it, []
            while it < max_iter and it - since < cap:
                it += 1
                self._eps = max(self.fb_eps, min(1e-2, 0.1 * r_true)) if smooth else self.fb_eps
                F, Jm = self._system(z)
                r = self._merit(F, D)
                if self._eps > self.fb_eps:
                    self._eps, eps_it = self.fb_eps, self._eps
                    F_true = self._system(z, jac=False)[0]
                    self._eps = eps_it
                else:
                    F_true = F
                r_true = self._merit(F_true, D)
                r_final = self._merit(F_true, self._D)
                hist.append(r_final)
                phase_hist.append(r_true)
                if not np.isfinite(r):
                    raise NoConvergence("line-contact Newton produced non-finite residuals", residual=r,
                                        iterations=it, history=hist)
                if r_final <= tol:
                    self._eps = self.fb_eps
                    self.last_criterion = "residual"
                    return z, it, r_final, hist
                if D is weak and r_true <= tol:
                    break  # settled in the weak merit: on to the flux-weighted phase
                if it - since > 40 and r_true > 0.5 * phase_hist[-21]:
                    break  # stagnated: next phase
                dz = self._step(F, Jm)
                # step criterion: near the round-off floor of the residual (it is amplified by the conditioning
                # at low speed and by the steep p_cont(u)), a full Newton correction below 1e-8 of the solution
                # means converged; the residual reached is reported with the result
                if (r_final <= 1e-6 and self._eps == self.fb_eps
                        and np.abs(dz).max() <= 1e-8 * (1 + np.abs(z).max())):
                    self.last_criterion = "step"
                    return z, it, r_final, hist
                # keep U > 0 (fraction to the boundary) and backtrack on the merit
                U, dU = z[n:2 * n], dz[n:2 * n]
                with np.errstate(divide="ignore", invalid="ignore"):
                    lim = np.where(dU < 0, -0.9 * U / dU, np.inf)
                t = min(1.0, float(lim.min()))
                for _ in range(30):
                    zt = z + t * dz
                    Ft, _ = self._system(zt, jac=False)
                    if self._merit(Ft, D) < (1 - 1e-4 * t) * r:
                        break
                    t *= 0.5
                z = zt
        self._failed_state = z.copy()  # for the diagnosis of the error (``_diagnose``)
        if it >= max_iter:
            raise NoConvergence("line-contact Newton did not converge", residual=hist[-1], iterations=it,
                                history=hist)
        raise NoConvergence("line-contact Newton stagnated", residual=hist[-1], iterations=it, history=hist)

    # ------------------------------------------------------------------ public API
    def solve(self, speed, *, initial=None, tol=1e-8) -> LineContactResult:
        """Steady solution at sliding speed ``speed`` (m/s).

        initial : a previous result to continue from, or a pair (latest, earlier) of results at two other
        speeds: then the secant in log speed through both predicts the start (kept only where it lowers the
        residual).  Without it, a failed start from the generic initial state falls back to continuation
        from a nearby speed (see ``_anchor``); NoConvergence is raised only when that fails too."""
        v = V.positive("speed", speed)
        try:
            if initial is None:
                return self._anchor(v, tol=tol)
            return self._solve_once(v, initial=initial, tol=tol)
        except NoConvergence as e:
            raise self._diagnose(e, v) from e

    def _solve_once(self, v, *, initial=None, tol=1e-8) -> LineContactResult:
        self._speed = v
        self._setup(v)
        # Fischer-Burmeister rows: the Reynolds residual times lambda / dx (its natural finite-difference
        # scale); the merit D then weighs them as relative flux errors (flux in units of v delta / 2), the same
        # mass error at every speed, so that tolerance and line search weigh Reynolds and elasticity alike
        dX = np.diff(self.X)
        self._rw = np.zeros(self.n)
        self._rw[1:-1] = self.lam / (0.5 * (dX[1:] + dX[:-1]))
        self._D = np.ones(2 * self.n + 1)
        self._D[1:self.n - 1] = self.delta / self._film_estimate() / self._rw[1:-1]
        pair = isinstance(initial, (tuple, list))
        latest = initial[0] if pair else initial
        if latest is not None:
            z = self._from_result(latest)
            if pair and len(initial) > 1 and initial[1] is not None and initial[1].speed != latest.speed:
                s = math.log(v / latest.speed) / math.log(latest.speed / initial[1].speed)
                zp = z + s * (z - self._from_result(initial[1]))
                n = self.n
                zp[n:2 * n] = np.maximum(zp[n:2 * n], 0.5 * z[n:2 * n])  # keep gaps positive
                self._eps = self.fb_eps
                if self._merit(self._system(zp, jac=False)[0], self._D) < self._merit(
                        self._system(z, jac=False)[0], self._D):
                    z = zp
        else:
            z = self._initial()
        # one BLAS thread: on shared 2-core machines two OpenBLAS threads made these 600^2 solves 3x slower
        with runtime.blas_limit():  # one thread inside the solve unless the program chose otherwise
            if latest is None and self._far > 0:
                # a cold start first converges with the far inlet's pressure and load switched off (p = 0 at the
                # inlet end), then continues with them: from the generic Hertz state the coupled inlet row stalled
                # Newton at 10 m/s on 801 nodes (Fig. 1 cylinder, measured), the two passes converge
                far, self._far = self._far, 0.0
                try:
                    z, it0, _, _ = self._newton(z, tol=tol)
                finally:
                    self._far = far
                z, it, res, hist = self._newton(z, tol=tol, warm=True)
                it += it0
            elif latest is None:
                z, it, res, hist = self._newton(z, tol=tol)
            else:
                z, it, res, hist = self._newton(z, tol=tol, warm=True)
        return self._result(v, z, it, res)

    def _from_result(self, r):
        """A result's state on this speed's mesh and scales (the mesh follows the film thickness)."""
        x = self.X * self.ell
        p = np.interp(x, r.x, r.p_fluid, left=0.0, right=0.0)
        u = np.interp(x, r.x, r.gap - 0.5 * r.x ** 2 / self.R) + 0.5 * x ** 2 / self.R
        return np.concatenate([p / self.ps, u / self.delta, [r.u0 / self.delta]])

    def stribeck(self, speeds, *, progress=None) -> dict:
        """Solve at every speed (ascending continuation, bisecting in log speed where Newton fails).

        progress : a tqdm bar over the speeds; None (default) shows it only on an interactive terminal.

        Returns a dict of arrays: speed, mu, each friction part, h_min, h_central, fluid_load_fraction,
        balance, mass_balance, iterations; and ``results`` (the list of :class:`LineContactResult`)."""
        try:
            sp = np.asarray(speeds, dtype=float)
        except (TypeError, ValueError):
            sp = np.empty((0,))
        if sp.ndim != 1 or sp.size == 0 or np.any(~np.isfinite(sp)) or np.any(sp <= 0):
            raise ValueError(f"speeds = {reprlib.repr(speeds)}: must be a non-empty 1-D array of positive finite values (m/s)")
        order = np.argsort(sp)
        results = [None] * sp.size
        # start where the problem is mildest (film comparable to the Hertz deformation, M ~ 10) and
        # continue outwards in both directions
        Ep = 2 * self.E_r
        M = self.w / (Ep * self.R) / np.sqrt(self.eta * sp / (Ep * self.R))
        start = int(np.argmin(np.abs(np.log(M[order] / 10.0))))
        import sys

        from tqdm import tqdm

        show = progress if progress is not None else sys.stderr.isatty()
        bar = tqdm(total=sp.size, unit="speed", disable=not show, file=sys.stderr, leave=False)
        try:
            results[order[start]] = self._anchor(sp[order[start]])
            bar.update()
            for seq in (order[start:], order[:start][::-1]):
                prev, prev2 = results[order[start]], None
                for k in seq:
                    if results[k] is not None:
                        prev = results[k]
                        continue
                    try:
                        r = self.solve(sp[k], initial=(prev, prev2))
                    except NoConvergence:
                        try:
                            r = self._continue(prev, sp[k])
                        except NoConvergence as e:
                            raise self._diagnose(e, sp[k]) from e
                    results[k], prev2, prev = r, prev, r
                    bar.update()
        finally:
            bar.close()
        return stribeck_table(results, sp)

    def _diagnose(self, err, v):
        """``err`` as a :class:`SealedTransition` when the last Newton iterate's film is at or below the factor
        table's percolation threshold (the smallest percolating row's separation); else ``err`` itself."""
        if isinstance(err, SealedTransition) or self.factors is None:
            return err
        try:
            perc = np.asarray(self.factors.columns["perc_x"], dtype=float)
            gaps = np.asarray(self.factors.mean_gap, dtype=float)
        except (AttributeError, KeyError, TypeError):
            return err
        z = getattr(self, "_failed_state", None)
        if z is None or not np.any(perc == 0) or not np.any(perc > 0):
            return err
        threshold = float(gaps[perc > 0].min())
        gap_min = float(z[self.n:2 * self.n].min() * self.delta)
        if gap_min > threshold:
            return err
        return SealedTransition(
            f"{err.message} at {v:.4g} m/s: the film ({gap_min:.3g} m) has reached the factor "
            f"table's percolation threshold ({threshold:.3g} m), where the fluid seals and steady states need not "
            f"be unique",
            residual=err.residual, iterations=err.iterations, history=err.history, speed=v, gap_min=gap_min,
            threshold=threshold)

    def _anchor(self, v, tol=1e-8):
        """A solution at speed v from the generic initial state; where that fails, from a cold solution at a
        nearby speed, continued.  Which side converges cold depends on the factors (measured: slower for
        h_rms-scale films on isotropic tables, 14x faster -- the hydrodynamic film -- for gamma = 0.1), so
        both sides are tried, nearest first."""
        try:
            return self._solve_once(v, tol=tol)
        except NoConvergence as first:
            for f in (1 / 3, 3.0, 1 / 10, 10.0, 30.0, 100.0):
                try:
                    near = self._solve_once(v * f, tol=tol)
                except NoConvergence:
                    continue
                try:
                    return self._continue(near, v, tol=tol)
                except NoConvergence:
                    continue
            raise first

    def _continue(self, prev, target, depth=0, tol=1e-8):
        """From the solution ``prev`` to speed ``target``, bisecting in log speed where a step fails."""
        if depth > 8:  # steps of 1/256 of the interval failing: give up with the residuals of a direct attempt
            return self._solve_once(target, initial=prev, tol=tol)
        mid = math.sqrt(prev.speed * target)
        try:
            r_mid = self._solve_once(mid, initial=prev, tol=tol)
        except NoConvergence:
            r_mid = self._continue(prev, mid, depth + 1, tol)
        try:
            return self._solve_once(target, initial=r_mid, tol=tol)
        except NoConvergence:
            return self._continue(r_mid, target, depth + 1, tol)

    def _cavity_fraction(self, P, U, f, J, wet):
        """The fluid fraction theta of the nodes (1 where the film is full), the throughput that leaves through the
        outlet end, and the number of reformations inside the domain.

        The cavitated nodes are those where the complementarity's Reynolds side is active (P ~ 0, flux created:
        ``wet`` false).  With cavitation = "jfo" a cavity is filled by streamers that carry the flux q entering it
        (mass conservation, p = 0 so no Poiseuille flow): theta = q / C with C = u + h_rms phi_s the Couette flux
        of a full film (scaled), clipped to [0, 1].  The pressure field is the Reynolds one; it is the JFO field as
        long as no full film re-forms downstream of a cavity inside the domain (``reformations`` counts such
        re-formations: there the Reynolds pressure assumes a full film where JFO would carry the streamers'
        deficit; 0 on every smooth and rough contact measured, README).  "swift-stieber": theta = 1."""
        n = self.n
        cav = np.zeros(n, bool)
        # a cavity creates flux (the Reynolds residual's active side): beyond 1e-6 of the throughput, 100x the
        # Newton tolerance on flux defects, so that round-off at the fully flooded inlet of a slow contact (P and
        # its residual both ~0 there) is not taken for a cavity (measured: E_r = 1 MPa, 1 mPa s, 1e-7 m/s)
        created = np.diff(J) > 1e-6 * np.abs(J).max()
        cav[1:-1] = ~wet & created
        cav[-1] = cav[-2]
        starts = np.nonzero(cav[1:] & ~cav[:-1])[0] + 1
        ends = np.nonzero(~cav[1:] & cav[:-1])[0] + 1  # first full node after a cavity
        theta = np.ones(n)
        if self.cavitation == "swift-stieber":
            return theta, None, int(ends.size)
        C = U + self.S * f["phis"]
        flux_out = float(J[-1])
        for i0 in starts:
            i1 = ends[ends > i0][0] if np.any(ends > i0) else n
            q = float(J[i0 - 1])  # the face flux entering the cavity: the throughput of the full film upstream
            with np.errstate(divide="ignore", invalid="ignore"):
                theta[i0:i1] = np.where(C[i0:i1] > q, np.clip(q / C[i0:i1], 0.0, 1.0), 1.0)
            if i1 == n:
                flux_out = q
        return theta, flux_out, int(ends.size)

    def _tails(self, P, U, U0, J0, flux_out, v):
        """The friction of the far fields beyond both domain ends (N/m per part), by quadrature on the gap's exact
        extension U = U0 + X^2/2 - kel int p0 ln|X - X'| (the solved pressure's elastic deflection, whose far field
        -(2 w/(pi E_r)) ln|x| changes the tails by O(ln L / L^3)).

        Inlet (x < -L, full film, flux J0): Couette eta v phi/u, the pressure gradient of the Reynolds flux
        dp/dx = 12 eta (C v/2 - q)/(u^3 phi_p); on the cylinder Poiseuille (phi_fp - 2) u p'/2 and macro-rolling
        -int p u' = -p(-L) u(-L) + int u p' (by parts, p u -> 0 at -inf); on the counter-surface -phi_fp u p'/2.
        On the parabola the three are 2, -6 and +12 eta v R / L: mu's 1/L convergence on a truncated domain.
        Asperity contact is not extended (its load would be missing from eq 2); the domain must hold it.
        Outlet (x > L, cavitated, p = 0): the Couette stress of the fluid fraction (theta = q / C for "jfo", whose
        tail is O(L^-3); theta = 1 for "swift-stieber", 2 eta v R / L).  Returns the parts and, for independent
        checks (the energy balance), the tail fields in SI units."""
        p0 = P + self._fac(U, deriv=False)["pc"]
        tails, fields = {}, {}
        for end in ("inlet", "outlet"):
            Xq, wq, Kq = self._tail_nodes[end]
            Uq = np.maximum(U0 + 0.5 * Xq ** 2 - self.kel * (Kq @ p0), 1e-12)
            fa = self._fac(Uq, deriv=False)
            ff = self._friction_factors(Uq)
            # far out (u > 100 h_rms) the smooth limits: the factors differ from them by O(h_rms/u) (phi_f - 1 =
            # 1e-4 at 100 h_rms on the Fig. 1 table), and a table's extrapolation to gaps of metres is not to be
            # trusted (measured: a Persson table's area fraction rose to 1e-3 at u = 2000 h_rms, which gave the
            # outlet tail a spurious 1e-3 of adhesive friction at 1e-3 m/s)
            smooth = Uq * self.delta > 100 * self.hrms
            if self.factors is not None and smooth.any():
                for k, val in (("phip", 1.0 + self.phi_p_min), ("phis", 0.0)):
                    fa[k] = np.where(smooth, val, fa[k])
                for k, val in (("phif", 1.0), ("phifs", 0.0), ("phifp", 1.0), ("A", 0.0)):
                    ff[k] = np.where(smooth, val, ff[k])
            C = Uq + self.S * fa["phis"]
            shear = ff["phif"] + ff["phifs"]
            if end == "inlet":
                theta = np.ones_like(Uq)
                dPdX = self.lam * (C - J0) / (Uq ** 3 * fa["phip"])
            else:
                theta = np.ones_like(Uq) if flux_out is None else np.where(
                    C > flux_out, np.clip(flux_out / np.maximum(C, 1e-300), 0.0, 1.0), 1.0)
                dPdX = np.zeros_like(Uq)
            pd = self.ps * self.delta  # u dp in N/m
            UdP = wq * Uq * dPdX
            tails[end] = dict(
                couette=self.eta * v * self.ell / self.delta * float(wq @ (theta * shear / Uq)),
                poiseuille=pd * float(UdP @ (0.5 * (ff["phifp"] - 2))),
                fluid_rolling=pd * ((-P[0] * U[0] if end == "inlet" else 0.0) + float(UdP.sum())),
                # no asperity contact beyond the ends: the load and elasticity of the far fields are the fluid's,
                # so contact area out there would come without its load (measured: a Persson table's contact
                # reaching past the outlet at 1e-3 m/s gave 1e-3 of spurious adhesive friction); the domain holds
                # the contact (doubling it changes mu by < 1e-5 in the boundary regime, README)
                adhesive=0.0,
                poiseuille_lower=-pd * float(UdP @ (0.5 * ff["phifp"])))
            fields[end] = dict(x=Xq * self.ell, weight=wq * self.ell, gap=Uq * self.delta, theta=theta,
                               dpdx=dPdX * self.ps / self.ell,
                               # the far field's load int p dx = int (X_0 - X) P' dX (by parts; 0 at the outlet)
                               load=self.ps * self.ell * float((wq * (self.X[0] - Xq)) @ dPdX))
        return tails, fields

    def _result(self, v, z, it, res):
        n = self.n
        P, U, U0 = z[:n], z[n:2 * n], z[2 * n]
        f = self._fac(U) | self._friction_factors(U)
        # mass conservation: where the film is pressurized, the Reynolds flux balance of each control
        # volume relative to the throughput (cavitated nodes carry a flux defect by design)
        J = self._flux(P, U, deriv=False)[-1]
        Rv = np.diff(J)  # flux defect of the control volumes of nodes 1 .. n-2
        # pressurized: the pressure side of the complementarity is the larger (the smoothed Fischer-Burmeister
        # leaves P cR = fb_eps^2 / 2, so P is tiny but positive where cavitated)
        wet = P[1:-1] > np.abs(Rv) * self._rw[1:-1]
        mass = float(np.abs(Rv[wet]).max() / np.abs(J).max()) if wet.any() else 0.0
        x = self.X * self.ell
        # p >= 0 exactly: the smoothed complementarity leaves cavitated nodes at +-1e-16 of the peak pressure
        # (found by the property test), and the Dirichlet ends carry round-off of 1e-19 from the Newton update
        p = np.maximum(P * self.ps, 0.0)
        p[-1] = 0.0  # p[0] is the far inlet's pressure (``_inlet_moments``), O(L^-3) of the peak
        pc = f["pc"] * self.ps
        u = U * self.delta
        eta = self.eta
        # friction on the cylinder (upper body), segment-wise with midpoint averages so that the
        # product rule (u p)' = u p' + p u' holds exactly and eq 31 closes to round-off
        dx = np.diff(x)
        um, pm = 0.5 * (u[1:] + u[:-1]), 0.5 * (p[1:] + p[:-1])
        du, dp = np.diff(u), np.diff(p)
        theta, flux_out, reform = self._cavity_fraction(P, U, f, J, wet)
        if reform and self.cavitation == "jfo":
            warnings.warn(f"at {v:.4g} m/s a full film re-forms downstream of a cavity inside the domain: the pressure "
                          "there is the Reynolds (Swift-Stieber) one, which JFO's streamer deficit would change "
                          "(result.info['reformations'])", RuntimeWarning, stacklevel=3)
        fm = {k: 0.5 * (f[k][1:] + f[k][:-1]) for k in ("phif", "phifs", "phifp", "A")}
        thm = 0.5 * (theta[1:] + theta[:-1])
        with np.errstate(divide="ignore"):
            couette = np.sum(thm * (fm["phif"] + fm["phifs"]) * eta * v / um * dx)
        poiseuille = np.sum(0.5 * (fm["phifp"] - 2) * um * dp)
        rolling = -np.sum(pm * du)
        adhesive = self.tau1 * np.sum(fm["A"] * dx)
        lower_poiseuille = -np.sum(0.5 * fm["phifp"] * um * dp)
        tails, fields = self._tails(P, U, z[2 * n], J[0], flux_out, v)
        for end in tails.values():  # the far fields, part by part (cylinder and counter-surface alike)
            couette += end["couette"]
            poiseuille += end["poiseuille"]
            rolling += end["fluid_rolling"]
            adhesive += end["adhesive"]
            lower_poiseuille += end["poiseuille_lower"]
        # eq 31 over the whole line: p u -> 0 at both infinities, and the inlet tail's rolling carries the
        # -p(-L) u(-L) of its integration by parts, so the two bodies' sums cancel identically.  ``balance`` is
        # therefore a consistency identity of the discrete products (3e-16 on any state), not a check of mu
        down = -couette + lower_poiseuille
        up_fluid = couette + poiseuille + rolling
        scale = max(abs(couette), abs(poiseuille), abs(rolling), 1e-300)
        balance = abs(down + up_fluid) / scale
        # solid macro-rolling (Appendix A): -p_cont [grad u_up - grad u E_down / (E_down + E_up)] vanishes
        # identically on the nominally flat, rigid counter-surface (E_down -> inf, u_down = 0; the paper's Sec. 2.5)
        parts = dict(adhesive=adhesive / self.w, couette=couette / self.w, poiseuille=poiseuille / self.w,
                     fluid_rolling=rolling / self.w, solid_rolling=0.0)
        # the counter-surface (eqs caseA.down, caseA.down1): the viscous stress with the opposite sign and half the
        # Poiseuille term; no macro-rolling (flat and rigid, grad u_down = 0); the asperity shear reversed
        lower = dict(adhesive=-adhesive / self.w, couette=-couette / self.w,
                     poiseuille=lower_poiseuille / self.w, fluid_rolling=0.0, solid_rolling=0.0)
        mu = sum(parts.values())
        # the far inlet's load exactly as the load row has it (scaled lam (a - J_0 b)), so that domain + far inlet = w
        (_, (a_in, b_in, _)) = self._inlet_moments(U[0])
        inlet_load = self._far * self.lam * (a_in - J[0] * b_in) * self.ps * self.ell
        fluid = float(self.wq @ P) + inlet_load / self.w
        return LineContactResult(speed=v, mu=mu, parts=parts, h_min=float(u.min()),
                                 h_central=float(np.interp(0.0, x, u)), u0=float(U0 * self.delta),
                                 fluid_load_fraction=fluid, x=x, p_fluid=p, p_cont=pc, gap=u, balance=balance,
                                 iterations=it, residual=res,
                                 info=dict(ell=self.ell, criterion=getattr(self, "last_criterion", "residual"),
                                           mass_balance=mass, cavitation=self.cavitation, theta=theta,
                                           inlet_load=float(inlet_load),
                                           reformations=reform, domain=(float(x[0]), float(x[-1])),
                                           tails={e: {k: t / self.w for k, t in d.items()} for e, d in tails.items()},
                                           tail_fields=fields),
                                 parts_lower=lower)
