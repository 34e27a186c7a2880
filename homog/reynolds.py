"""Microscale Reynolds cell problems on a periodic gap: flow and shear-stress factors.

The gap ``u(x, y)`` (m, cell-centred, periodic, 0 = contact) is typically the
deformed gap of :func:`homog.solve_contact`.  Incompressible Newtonian fluid of
viscosity eta; the local flux per unit width between a stationary rough wall and
a smooth wall sliding at ``v`` is ``J = -u^3/(12 eta) grad p + u v / 2``, and the
pressure is ``p = G.x + periodic fluctuation``.  Steady conservation, ``div J = 0``.

Discretisation: conservative finite volumes; the face between cells a, b treats
the two half cells in series, which is exact for stripes:

* conductance  ``k_f = 2 / (u_a^-3 + u_b^-3)``,
* Couette gap  ``c_f = (u_a^-2 + u_b^-2) / (u_a^-3 + u_b^-3)``,

and ``<u dp/dx>`` is averaged over the x faces as ``c_f * (total face pressure
gradient)``.  With these face quantities the reciprocity theorem of THEORY.md,
``phi_s = (u_mean / h_rms)(phi_fp - 1)`` (case A), holds to solver tolerance.

Cells with ``u < gap_cutoff`` are impermeable (contact).  Each connected fluid
component (periodic labelling) gets one pinned cell, which removes the constant
null mode of the periodic operator; isolated islands are solved with the rest
(their pressure matters for <u grad p>) and carry no mean flux.  A direction in
which no fluid component percolates has ``phi_p = 0`` exactly.

Factors (x = sliding direction; definitions of the paper, eqs 5, 15, 18):

* ``J_mean = -(u_mean^3 phi_p / 12 eta) grad p_mean``            (2x2 tensor)
* case A: ``J_mean = u_mean v / 2 + h_rms phi_s v / 2``;  case B: ``phi_s -> -phi_s`` (eq 8),
  obtained here by solving in the frame of the rough body and transforming back
* ``<u grad p> = phi_fp u_mean grad p_mean + phi_fs 2 eta v / u_mean``
* ``phi_f = u_mean <1/u>`` over the fluid cells
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from threadpoolctl import threadpool_limits

from . import _validate as V
from .errors import NoConvergence
from .topology import percolation

__all__ = ["CellFactors", "cell_factors", "ReynoldsCell", "SOLVERS"]

SOLVERS = ("auto", "cholesky", "amg", "direct")


@dataclass(frozen=True, eq=False)
class CellFactors:
    """Flow and shear-stress factors of one gap field (dimensionless; x = sliding direction).

    Attributes
    ----------
    phi_p : (2, 2) ndarray    pressure flow factor tensor (symmetric)
    phi_s : float             shear flow factor (sliding along x), for the requested case
    phi_f, phi_fs, phi_fp : float
    phi_s_tensor : (2, 2)     shear flow factor for sliding along x (column 0) and y (column 1)
    phi_fp_tensor, phi_fs_tensor : (2, 2)
    mean_gap : float (m);  hrms : float (m);  area_fraction : contact fraction (u < gap_cutoff)
    percolates : (bool, bool) some fluid component winds around the cell along x / y
    n_components : fluid components;  p_grad_u : <p du/dx> of the sliding problem (micro-rolling)
    mass_residual : max relative mass imbalance of any fluid cell over all problems
    residual : max relative linear-solver residual;  iterations : per right-hand side (CG iterations,
    refinement steps for "cholesky", 0 for SuperLU)
    """

    phi_p: np.ndarray
    phi_s: float
    phi_f: float
    phi_fs: float
    phi_fp: float
    phi_s_tensor: np.ndarray
    phi_fp_tensor: np.ndarray
    phi_fs_tensor: np.ndarray
    mean_gap: float
    hrms: float
    area_fraction: float
    percolates: tuple
    n_components: int
    p_grad_u: float
    mass_residual: float
    residual: float
    iterations: tuple
    case: str
    solver: str
    timings: dict = field(default_factory=dict)


def _harm(a, b):
    """Face quantities of two half cells in series; 0 when either side is contact (gap 0)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        ia3 = np.where(a > 0, a ** -3.0, np.inf)
        ib3 = np.where(b > 0, b ** -3.0, np.inf)
        k = np.where(np.isfinite(ia3) & np.isfinite(ib3), 2.0 / (ia3 + ib3), 0.0)
        c = np.where(k > 0, (np.where(a > 0, a ** -2.0, 0) + np.where(b > 0, b ** -2.0, 0)) / (ia3 + ib3), 0.0)
    return k, c


class ReynoldsCell:
    """The discretised cell problem of one gap field: the matrix is built and factorised once and
    every right-hand side (gradients along x, y; sliding along x, y) reuses it.

    Parameters
    ----------
    gap : (nx, ny) array, m          interfacial separation, >= 0
    size : (Lx, Ly), m
    gap_cutoff : float, m            cells with u below it are impermeable (default 1e-3 * mean gap);
                                     the continuum Reynolds equation fails below a few molecular
                                     diameters and the conductance contrast u^3 would span > 1e9
    solver : {"auto", "cholesky", "amg", "direct"}
        "cholesky": sparse Cholesky (cholespy/CHOLMOD) with iterative refinement -- measured on a
        1024^2 contact gap: 10 s for all four problems vs 180 s for pyamg smoothed-aggregation CG
        (230 iterations per right-hand side), and SuperLU needed 92 s to factorise at 512^2;
        "amg": pyamg SA-CG; "direct": SuperLU.  "auto" = "cholesky" when cholespy is importable,
        else SuperLU up to 128^2 unknowns and AMG above.
    tol : float                      relative residual of the iterative solver (default 1e-10)
    """

    def __init__(self, gap, size, *, gap_cutoff=None, solver="auto", tol=1e-10, max_iter=2000):
        u = V.finite_array("gap", gap, ndim=2)
        if u.min() < 0:
            raise ValueError(f"gap has negative entries (min {u.min():.3g} m); the gap must be >= 0")
        self.size = V.pair("size", size)
        self.shape = u.shape
        nx, ny = u.shape
        self.dx, self.dy = self.size[0] / nx, self.size[1] / ny
        self.mean_gap = float(u.mean())
        if self.mean_gap <= 0:
            raise ValueError("gap is zero everywhere (complete contact): no fluid to solve for")
        self.gap_cutoff = 1e-3 * self.mean_gap if gap_cutoff is None else V.real("gap_cutoff", gap_cutoff, lo=0.0)
        self.solver = V.choice("solver", solver, SOLVERS)
        self.tol = V.real("tol", tol, lo=0.0, hi=1.0, lo_open=True)
        self.max_iter = V.integer("max_iter", max_iter, lo=1)
        self.u = u
        self.fluid = u >= self.gap_cutoff if self.gap_cutoff > 0 else u > 0
        ue = np.where(self.fluid, u, 0.0)
        self.kx, self.cx = _harm(ue, np.roll(ue, -1, axis=0))  # face between (ix, iy) and (ix+1, iy)
        self.ky, self.cy = _harm(ue, np.roll(ue, -1, axis=1))
        labels, self.n_components, px, py = percolation(self.fluid)
        self.labels = labels
        self.perc_x = bool(px.any())
        self.perc_y = bool(py.any())
        t0 = time.perf_counter()
        self._assemble()
        self.timings = dict(assemble=time.perf_counter() - t0)

    # ------------------------------------------------------------------ assembly
    def _assemble(self):
        nx, ny = self.shape
        n = nx * ny
        idx = np.arange(n).reshape(nx, ny)
        east = np.roll(idx, -1, axis=0)
        north = np.roll(idx, -1, axis=1)
        wx = (self.kx * self.dy / self.dx).ravel()  # transmissibility x 12 eta
        wy = (self.ky * self.dx / self.dy).ravel()
        a = np.concatenate([idx.ravel(), idx.ravel()])
        b = np.concatenate([east.ravel(), north.ravel()])
        w = np.concatenate([wx, wy])
        keep = w > 0
        a, b, w = a[keep], b[keep], w[keep]
        # pin the first cell of every fluid component (removes each component's constant mode)
        lab = self.labels.ravel()
        first = np.full(self.n_components + 1, -1)
        order = np.nonzero(lab)[0]
        rev = order[::-1]
        first[lab[rev]] = rev  # smallest index per label wins
        pinned = np.zeros(n, bool)
        pinned[first[1:]] = True
        active = self.fluid.ravel() & ~pinned
        self._unknown = np.full(n, -1)
        self._unknown[active] = np.arange(int(active.sum()))
        self._active = active
        m = int(active.sum())
        ia, ib = self._unknown[a], self._unknown[b]
        diag = np.bincount(a, weights=w, minlength=n) + np.bincount(b, weights=w, minlength=n)
        off = (ia >= 0) & (ib >= 0)
        rows = np.concatenate([ia[off], ib[off], np.arange(m)])
        cols = np.concatenate([ib[off], ia[off], np.arange(m)])
        vals = np.concatenate([-w[off], -w[off], diag[active]])
        self.A = sp.csr_matrix((vals, (rows, cols)), shape=(m, m))
        self._faces = (a, b, w)
        self._factor = None
        self._amg = None

    def _prepare(self):
        m = self.A.shape[0]
        method = self.solver
        if method == "auto":
            try:
                import cholespy  # noqa: F401

                method = "cholesky"
            except ImportError:
                method = "direct" if m <= 128 * 128 else "amg"
        self.method = method
        t0 = time.perf_counter()
        with threadpool_limits(1):
            if method == "cholesky":
                import cholespy

                A = self.A.tocoo()
                self._factor = cholespy.CholeskySolverD(m, A.row.astype(np.int32), A.col.astype(np.int32),
                                                        A.data.astype(np.float64), cholespy.MatrixType.COO)
            elif method == "direct":
                self._factor = spla.splu(self.A.tocsc(), permc_spec="MMD_AT_PLUS_A")
            else:
                import pyamg

                self._amg = pyamg.smoothed_aggregation_solver(self.A, symmetry="symmetric", max_coarse=500)
        self.timings["setup"] = time.perf_counter() - t0

    def _solve(self, rhs):
        """Solve A x = rhs; returns (x, relative residual, iterations)."""
        if self.A.shape[0] == 0:  # every fluid component is a single pinned cell: nothing to solve
            self.method = getattr(self, "method", "none")
            return np.zeros(0), 0.0, 0
        if self._factor is None and self._amg is None:
            self._prepare()
        nb = np.linalg.norm(rhs)
        if nb == 0:
            return np.zeros_like(rhs), 0.0, 0
        stalled = False
        with threadpool_limits(1):
            if self.method == "cholesky":
                # iterative refinement: the factor is exact up to round-off amplified by the u^3 contrast
                x = np.zeros_like(rhs)
                r = rhs.copy()
                its = 0
                stalled = False
                prev = np.inf
                for its in range(1, 9):
                    dx = np.zeros_like(rhs)
                    self._factor.solve(r, dx)
                    x += dx
                    r = rhs - self.A @ x
                    rn = np.linalg.norm(r)
                    if rn <= self.tol * nb:
                        break
                    if rn > 0.5 * prev:  # refinement has reached the round-off floor of this matrix
                        stalled = True
                        break
                    prev = rn
            elif self.method == "direct":
                x = self._factor.solve(rhs)
                its = 0
            else:
                res = []
                x = self._amg.solve(rhs, tol=self.tol, accel="cg", maxiter=self.max_iter, residuals=res)
                its = len(res) - 1
        rr = float(np.linalg.norm(rhs - self.A @ x) / nb)
        # a factorised solve stalls at eps x (conductance contrast): with gaps down to the cutoff
        # (1e-3 h_rms, u^3 contrast ~1e9) that floor is ~1e-9 relative; accept up to 1e-8 there
        floor = 1e-8 if (self.method == "cholesky" and stalled) else 1e-9
        if not rr <= max(10 * self.tol, floor):
            raise NoConvergence("Reynolds cell solve did not converge", residual=rr, iterations=its)
        return x, rr, its

    # ------------------------------------------------------------------ problems
    def solve_problem(self, *, G=(0.0, 0.0), v=(0.0, 0.0), eta=1.0):
        """Pressure field (Pa) and mean quantities for gradient ``G`` (Pa/m) and wall velocity ``v`` (m/s)
        of the smooth wall relative to the rough one.

        Returns a dict with ``p`` (fluctuation, periodic, nan on contact), ``J`` (mean flux, m^2/s),
        ``u_grad_p`` (<u dp/dx>, <u dp/dy>; Pa), ``p_grad_u`` (<p du/dx>, <p du/dy>; Pa),
        ``mass_residual``, ``residual``, ``iterations``.
        """
        nx, ny = self.shape
        n = nx * ny
        a, b, w = self._faces
        nxf = int(np.count_nonzero(self.kx))  # x faces come first in the face list
        Gf = np.concatenate([np.full(nxf, G[0] * self.dx), np.full(len(w) - nxf, G[1] * self.dy)])
        cf = np.concatenate([self.cx.ravel()[self.kx.ravel() > 0], self.cy.ravel()[self.ky.ravel() > 0]])
        Lf = np.concatenate([np.full(nxf, self.dy), np.full(len(w) - nxf, self.dx)])
        vf = np.concatenate([np.full(nxf, v[0]), np.full(len(w) - nxf, v[1])])
        # face flow rate (x 12 eta): -w (dp + G h) + 12 eta c v L / 2 ; A p = D^T s with s the source part
        s = -w * Gf + 6.0 * eta * cf * vf * Lf
        rhs_full = np.bincount(b, weights=s, minlength=n) - np.bincount(a, weights=s, minlength=n)
        x, rr, its = self._solve(rhs_full[self._active])
        p = np.zeros(n)
        p[self._active] = x
        dp = p[b] - p[a]
        q = -w * dp + s  # face flow rate x 12 eta
        # mass balance per fluid cell (relative to the largest face flow)
        bal = np.bincount(a, weights=q, minlength=n) - np.bincount(b, weights=q, minlength=n)
        # relative to the terms that cancel (pressure-driven and source parts of the face flows): with no
        # through-flow in a direction the net face flows are themselves round-off
        scale = max(float(np.abs(q).max()), float(np.abs(s).max()), float(np.abs(w * dp).max()), 1e-300) \
            if q.size else 1.0
        fl = self.fluid.ravel()
        mass = float(np.abs(bal[fl]).max() / scale) if fl.any() else 0.0
        A_cell = self.size[0] * self.size[1]
        qx, qy = q[:nxf], q[nxf:]
        # mean flux per unit width: sum of face flow rates x face spacing / cell area
        J = (float(qx.sum()) * self.dx / A_cell / (12 * eta), float(qy.sum()) * self.dy / A_cell / (12 * eta))
        h = (self.dx, self.dy)
        grad = np.concatenate([(dp[:nxf] + Gf[:nxf]) / self.dx, (dp[nxf:] + Gf[nxf:]) / self.dy])
        ugp = (float(np.sum(cf[:nxf] * grad[:nxf])) / n, float(np.sum(cf[nxf:] * grad[nxf:])) / n)
        ua, ub = self.u.ravel()[a], self.u.ravel()[b]
        pa = p[a] + 0.0
        pb = p[b] + Gf * 1.0  # pressure on the far side includes the macroscopic jump across the face
        pgu_f = 0.5 * (pa + pb) * (ub - ua) / np.concatenate([np.full(nxf, h[0]), np.full(len(w) - nxf, h[1])])
        pgu = (float(pgu_f[:nxf].sum()) / n, float(pgu_f[nxf:].sum()) / n)
        pfield = np.where(self.fluid.ravel(), p, np.nan).reshape(self.shape)
        return dict(p=pfield, J=J, u_grad_p=ugp, p_grad_u=pgu, mass_residual=mass, residual=rr, iterations=its)


def cell_factors(gap, size=None, *, hrms, case="A", gap_cutoff=None, solver="auto", tol=1e-10,
                 directions=("x", "y")) -> CellFactors:
    """Flow factors phi_p (tensor), phi_s and shear-stress factors phi_f, phi_fs, phi_fp of one gap.

    Parameters
    ----------
    gap : (nx, ny) array (m) or a :class:`~homog.contact.ContactResult` (its ``gap`` and ``size``)
    size : (Lx, Ly), m
    hrms : float, m          rms roughness used in phi_s (J = u v/2 + h_rms phi_s v/2)
    case : {"A", "B"}        A: roughness on the stationary body; B: roughness on the sliding body
    directions : which macroscopic directions to solve ("y" can be skipped for isotropic roughness
                 when only x factors are needed; then phi_p[1, 1] and the y columns are NaN)
    """
    if hasattr(gap, "gap") and hasattr(gap, "size"):
        size = gap.size if size is None else size
        gap = gap.gap
    if size is None:
        raise ValueError("size = None: a bare gap array needs its physical size (Lx, Ly) in m")
    V.choice("case", case, ("A", "B"))
    hrms = V.positive("hrms", hrms)
    for d in directions:
        V.choice("directions", d, ("x", "y"))
    if gap_cutoff is None:
        gap_cutoff = 1e-3 * hrms
    cell = ReynoldsCell(gap, size, gap_cutoff=gap_cutoff, solver=solver, tol=tol)
    ubar = cell.mean_gap
    eta = 1.0
    phi_p = np.full((2, 2), np.nan)
    phi_fp = np.full((2, 2), np.nan)
    phi_s = np.full((2, 2), np.nan)
    phi_fs = np.full((2, 2), np.nan)
    pgu = np.nan
    mass, res, its = 0.0, 0.0, []
    perc = (cell.perc_x, cell.perc_y)
    t0 = time.perf_counter()
    for j, d in enumerate(("x", "y")):
        if d not in directions:
            continue
        G = (1.0, 0.0) if j == 0 else (0.0, 1.0)
        r = cell.solve_problem(G=G, eta=eta)
        # J = -(u^3 phi_p / 12 eta) G: column j of the tensor; no percolating path -> exactly zero flux
        for i in range(2):
            phi_p[i, j] = 0.0 if not perc[i] else -12 * eta * r["J"][i] / ubar ** 3
            phi_fp[i, j] = r["u_grad_p"][i] / ubar
        mass, res = max(mass, r["mass_residual"]), max(res, r["residual"])
        its.append(r["iterations"])
        # sliding along direction j; case B is solved in the rough body's frame, where the smooth wall
        # moves at -v, and the mean flux is shifted back to the lab frame by + u_mean v (Galilean)
        v = np.array(G, dtype=float)
        if case == "A":
            rs = cell.solve_problem(v=tuple(v), eta=eta)
            Jlab = np.array(rs["J"])
            ugp = np.array(rs["u_grad_p"])
        else:
            rs = cell.solve_problem(v=tuple(-v), eta=eta)
            Jlab = np.array(rs["J"]) + ubar * v
            ugp = np.array(rs["u_grad_p"])
        for i in range(2):
            flux = Jlab[i] if perc[i] else 0.0 * Jlab[i] + (ubar * v[i] if case == "B" else 0.0)
            # J_i = u_mean v_i / 2 + h_rms phi_s v_i / 2  (for i = j; off-diagonal: h_rms phi_s,ij v_j / 2)
            phi_s[i, j] = (2 * flux - ubar * v[i]) / hrms
            phi_fs[i, j] = ugp[i] * ubar / (2 * eta)
        if j == 0:
            pgu = rs["p_grad_u"][0]
        mass, res = max(mass, rs["mass_residual"]), max(res, rs["residual"])
        its.append(rs["iterations"])
    cell.timings["solve"] = time.perf_counter() - t0
    fl = cell.fluid
    inv = float(np.sum(1.0 / cell.u[fl])) / cell.u.size if fl.any() else 0.0
    return CellFactors(phi_p=phi_p, phi_s=float(phi_s[0, 0]), phi_f=ubar * inv, phi_fs=float(phi_fs[0, 0]),
                       phi_fp=float(phi_fp[0, 0]), phi_s_tensor=phi_s, phi_fp_tensor=phi_fp, phi_fs_tensor=phi_fs,
                       mean_gap=ubar, hrms=hrms, area_fraction=float(1 - fl.mean()), percolates=perc,
                       n_components=cell.n_components, p_grad_u=float(pgu), mass_residual=mass, residual=res,
                       iterations=tuple(its), case=case, solver=getattr(cell, "method", "none"),
                       timings=dict(cell.timings))
