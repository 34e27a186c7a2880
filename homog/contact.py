"""Deterministic periodic elastic contact by FFT boundary elements.

Frictionless, non-adhesive normal contact of a linear elastic half-space (reduced
modulus ``E_r = E/(1-nu^2)``) with a rigid periodic rough surface ``h(x, y)``;
only the composite gap matters, so "rough elastic on smooth rigid" and the
reverse share this solver.

Gap convention (what the Reynolds cell problems consume)::

    u(x, y) = u_mean + w(x, y) - h(x, y) >= 0,     p >= 0,     p u = 0,

with ``h`` and the elastic displacement ``w`` both zero-mean, so ``u_mean`` *is*
the mean separation of the paper.  The periodic half-space Green's function in
Fourier space is ``w_q = 2 p_q / (E_r |q|)`` (q != 0); the q = 0 mode of ``w`` is
the rigid-body approach, which never enters the gap, and the q = 0 mode of ``p``
is the nominal pressure.

Solver: Polonsky & Keer (1999) constrained conjugate gradients on the contact
set, either at prescribed mean pressure (load control) or prescribed mean gap
(displacement control).  The convergence measure is named after the physics::

    residual = max( rms(u on contact cells), max(-u off contact) ) / h_rms

(the complementarity violation as a fraction of the roughness).  Each
iteration costs one FFT pair for the search direction (and one for the
preconditioner, the inverse operator E_r |q| / 2 on the contact set, which
cuts the iterations 2-7x: ``ContactSolver`` documents it); the displacement is
updated linearly when the projection did not act and recomputed exactly
otherwise (and always before convergence is accepted), so no drift is possible.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numba
import numpy as np

from . import validate as V
from .errors import NoConvergence
from .reference import full_contact_pressure
from .fft import c2r, empty_real, empty_spec, r2c, wavevectors
from .surface import Surface
from .topology import periodic_label

__all__ = ["ContactResult", "ContactSolver", "solve_contact", "load_path", "load_path_table",
           "contact_clusters", "contact_perimeter", "iteration_kernels"]


@dataclass(frozen=True, eq=False)
class ContactResult:
    """Solution of one contact problem (all arrays are new, owned arrays).

    Attributes
    ----------
    pressure : ndarray (nx, ny)      contact pressure, Pa (>= 0)
    gap : ndarray (nx, ny)           interfacial separation u, m (>= 0; 0 on contact cells)
    displacement : ndarray (nx, ny)  zero-mean elastic surface displacement w, m
    mean_pressure : float            nominal contact pressure p_cont, Pa
    mean_gap : float                 mean separation u_mean, m
    area_fraction : float            A/A0
    perimeter : float                contact-line length in the cell, m (lattice edge count)
    clusters : int                   contact patches (periodic 4-connectivity)
    iterations, residual, history : solver record (see module docstring); residual <= the solver's tol
    fft_pairs : int                  FFT pairs the solve used (the benchmarks' cost measure)

    There is no success flag: a solve that does not reach its tolerance raises :class:`NoConvergence` (with
    its residual history) instead of returning, so every ``ContactResult`` is a converged solution.
    """

    pressure: np.ndarray
    gap: np.ndarray
    displacement: np.ndarray
    mean_pressure: float
    mean_gap: float
    area_fraction: float
    perimeter: float
    clusters: int
    iterations: int
    residual: float
    size: tuple
    E_r: float
    control: str
    history: np.ndarray = field(repr=False, default=None)
    fft_pairs: int = 0

    @property
    def contact(self) -> np.ndarray:
        return self.pressure > 0


_STALL = 50  # iterations without a halving of the residual after which a preconditioned solve goes on plain
# Conjugacy is kept through an iteration whose overlap rule adds at most this fraction of the smaller of the
# contact and free sets (Polonsky & Keer restart on any addition).  A few joining cells barely perturb the
# problem, and restarting on each turned the middle of a solve into steepest descent.  Measured (same results to
# 1e-11 in A/A0 and the mean gap):
#   - a cold 6-load 1024^2 table path: 423 -> 321 iterations, 13.9 -> 11.5 s;
#   - plain PK at 1024^2: 152 -> 90 iterations;
#   - the 20-step warm path at 512^2: 700 -> 640 iterations.
# The fraction is 1e-2 (3e-3 was as good, 3e-2 worse).  Measured against nc alone, near complete contact
# (A/A0 = 0.9996 at 256^2) one preconditioned solve went from 15 to 148 iterations; against the free set there,
# it stays at 15.
_JOIN_KEEP = 1e-2

# ----------------------------------------------------------------------------- fused kernels
# Every kernel is one pass over memory; the iteration is memory-bound outside the FFTs.
@numba.njit(cache=True)
def _gap_pass(u, h, p, g, sigma, offset):
    """g = sigma u - h + offset; sums over the contact set (p > 0) and the minimum off it.

    Returns (sum_Ic g, sum_Ic g^2, n_Ic, min_offcontact g)."""
    s1 = 0.0
    s2 = 0.0
    nc = 0
    mn = np.inf
    for i in range(u.size):
        gi = sigma * u[i] - h[i] + offset
        g[i] = gi
        if p[i] > 0.0:
            s1 += gi
            s2 += gi * gi
            nc += 1
        elif gi < mn:
            mn = gi
    return s1, s2, nc, mn


@numba.njit(cache=True)
def _sq_pass(g, p, ds):
    """sum_Ic (g - ds)^2, exactly (fallback when the one-pass formula would cancel)."""
    s = 0.0
    for i in range(g.size):
        if p[i] > 0.0:
            d = g[i] - ds
            s += d * d
    return s


@numba.njit(cache=True)
def _direction(g, p, t, ds, beta):
    """t = (g - ds) + beta t on the contact set, 0 elsewhere."""
    for i in range(g.size):
        if p[i] > 0.0:
            t[i] = g[i] - ds + beta * t[i]
        else:
            t[i] = 0.0


@numba.njit(cache=True)
def _masked_residual(g, p, z, ds):
    """z = g - ds on the contact set, 0 elsewhere (the input of the preconditioner)."""
    for i in range(g.size):
        z[i] = g[i] - ds if p[i] > 0.0 else 0.0


@numba.njit(cache=True)
def _project_sums(z, g, p, ds):
    """One read-only pass for the projection of the preconditioned residual z onto the contact set:
    returns (sum_Ic z, sum_Ic (g - ds) z, sum_Ic (g - ds), n_Ic).

    Load control centres z on Ic (z - m, m = its mean there, keeps the total load); the CG's inner product
    sum_Ic (g - ds)(z - m) is then sum_Ic (g - ds) z - m sum_Ic (g - ds), so neither needs z centred in memory:
    the centring is applied where z is next read (:func:`_direction_pre`).  One pass instead of two plus a
    write of z."""
    s = 0.0
    sgz = 0.0
    sg = 0.0
    nc = 0
    for i in range(z.size):
        if p[i] > 0.0:
            gi = g[i] - ds
            s += z[i]
            sgz += gi * z[i]
            sg += gi
            nc += 1
    return s, sgz, sg, nc


@numba.njit(cache=True)
def _direction_pre(z, p, t, beta, m):
    """t = (z - m) + beta t on the contact set, 0 elsewhere."""
    for i in range(z.size):
        if p[i] > 0.0:
            t[i] = z[i] - m + beta * t[i]
        else:
            t[i] = 0.0


@numba.njit(cache=True)
def _multiply(spec, kernel):
    """spec *= kernel (real, one value per complex mode), in place."""
    s = spec.ravel()
    k = kernel.ravel()
    for i in range(k.size):
        s[i] = s[i] * k[i]


@numba.njit(cache=True)
def _step_sums(r, g, t, p, ds):
    """One pass: sum_Ic r, r t, t, (g - ds) t."""
    sr = 0.0
    srt = 0.0
    st = 0.0
    sgt = 0.0
    nc = 0
    for i in range(r.size):
        if p[i] > 0.0:
            ti = t[i]
            sr += r[i]
            srt += r[i] * ti
            st += ti
            sgt += (g[i] - ds) * ti
            nc += 1
    return sr, srt, st, sgt, nc


@numba.njit(cache=True)
def _update(p, u, t, r, g, ds, sigma, tau):
    """p <- sigma p - tau t on Ic (clipped at 0), p <- -tau (g - ds) on the zero-pressure overlap set;
    u <- sigma u - tau r (the linear part of the displacement update).

    Returns (|c|_1, n_overlap, sum p) with c the projection's departure from the linear step."""
    corr = 0.0
    nol = 0
    total = 0.0
    for i in range(p.size):
        u[i] = sigma * u[i] - tau * r[i]
        pi = p[i]
        if pi > 0.0:
            pi = sigma * pi - tau * t[i]
            if pi < 0.0:
                corr -= pi
                pi = 0.0
            p[i] = pi
        else:
            gi = g[i] - ds
            if gi < 0.0:
                pi = -tau * gi
                p[i] = pi
                corr += pi
                nol += 1
        total += pi
    return corr, nol, total


@numba.njit(cache=True)
def _ratio_step(p, t, sigma):
    """The step tau at which sigma p - tau t first reaches zero on the contact set (p > 0, t > 0), nudged by
    1e-9 so that that cell is clipped to zero; inf when no cell limits it."""
    best = np.inf
    for i in range(p.size):
        if p[i] > 0.0 and t[i] > 0.0:
            r = sigma * p[i] / t[i]
            if r < best:
                best = r
    return best * (1.0 + 1e-9)


# ----------------------------------------------------------------------------- solver
class ContactSolver:
    """Reusable solver for one surface (plans, kernel and work buffers built once).

    Parameters
    ----------
    heights : (nx, ny) array, m   rigid-surface heights (mean removed internally)
    size : (Lx, Ly), m
    E_r : float, Pa               reduced modulus E/(1-nu^2) (composite for two elastic bodies)
    tol : float                   residual (fraction of h_rms, see module docstring); default 1e-10
    max_iter : int
    exact_every : int             recompute the displacement exactly at least this often
    lazy : float                  skip the exact recompute while the bound on the skipped correction is
                                  below ``lazy * residual * h_rms`` (0 = always recompute after a projection)
    precondition : bool           precondition the CG with the inverse half-space operator, E_r |q| / 2,
                                  restricted to the contact set (after Vollebregt 2014, J. Comput. Phys. 263: the
                                  operator is exact for complete contact).  One more FFT pair per iteration, far
                                  fewer iterations at large contact areas: a 10-step load path to A/A0 = 0.38 took
                                  60 instead of 172 iterations at its last step and 1.55x less time at 1024^2,
                                  1.36x at 512^2 (measured; with PK's restart on every joining cell, before
                                  _JOIN_KEEP, it had been 2.4x at 1024^2).  A single small load can be faster
                                  without it (512^2 at A/A0 = 0.05: 0.22 s against 0.26 s).  A solve whose
                                  residual stops halving for 50 iterations goes on without it (near complete
                                  contact a cell can toggle between clipped and overlapping under the
                                  preconditioned step).

    Memory: six (nx, ny) float64 arrays (heights, p, u, g, t, r; seven with the preconditioner), the real
    kernel(s) on the half spectrum and one spectrum.
    """

    def __init__(self, heights, size, *, E_r, tol=None, max_iter=20000, exact_every=50, lazy=10.0,
                 precondition=True):
        h = V.finite_array("heights", heights, ndim=2)
        self.shape = h.shape
        self.size = V.pair("size", size)
        self.E_r = V.positive("E_r", E_r)
        self.tol = 1e-10 if tol is None else V.real("tol", tol, lo=0.0, hi=1.0, lo_open=True)
        self.max_iter = V.integer("max_iter", max_iter, lo=1)
        self.exact_every = V.integer("exact_every", exact_every, lo=1)
        self.lazy = V.real("lazy", lazy, lo=0.0)
        h -= h.mean()
        self.h = h
        self.hrms = float(np.sqrt(np.mean(h ** 2)))
        if self.hrms == 0.0:
            raise ValueError("heights are flat (h_rms = 0): the contact is trivially complete")
        n = h.size
        qx, qy = wavevectors(self.shape, self.size)
        q = np.sqrt(qx ** 2 + qy ** 2)
        with np.errstate(divide="ignore"):
            # 1/N of the unnormalised backward transform folded in: one multiply per mode
            kernel = np.where(q > 0, 2.0 / (self.E_r * q), 0.0) / n
        self.kernel = np.ascontiguousarray(kernel)
        if not isinstance(precondition, (bool, np.bool_)):
            raise ValueError(f"precondition = {precondition!r}; allowed: True or False")
        self.precondition = bool(precondition)
        # work arrays (aligned for FFTW) and zero-copy plans: t -> spec -> r and p -> spec -> u
        self._p = empty_real(self.shape)
        self._u = empty_real(self.shape)
        self._t = empty_real(self.shape)
        self._r = empty_real(self.shape)
        self._g = np.empty(self.shape)
        self._spec = empty_spec(self.shape)
        self._fwd_t = r2c(self._t, self._spec)
        self._fwd_p = r2c(self._p, self._spec)
        self._bwd_r = c2r(self._spec, self._r)
        self._bwd_u = c2r(self._spec, self._u)
        if self.precondition:
            self._z = empty_real(self.shape)
            self._fwd_z = r2c(self._z, self._spec)
            self._bwd_z = c2r(self._spec, self._z)
            self.kernel_inv = np.ascontiguousarray(self.E_r * q / 2.0 / n)  # 1/N folded in, as above
        # sup norm of the displacement of a unit cell-pressure (bounds the error of lazy updates)
        self._p[...] = 0.0
        self._p[0, 0] = 1.0
        self._displacement_of_p()
        self._k_delta = float(np.abs(self._u).max())

    def _displacement_of_p(self):
        """u <- K p (one FFT pair, no copies)."""
        self._fwd_p()
        _multiply(self._spec, self.kernel)
        self._bwd_u()

    def _preconditioned(self, gf, pf, ds, load):
        """z <- (E_r |q| / 2) P_Ic (g - ds) (one FFT pair); returns (sum_Ic (g - ds)(z - m), m) with m the mean
        of z on Ic under load control (0 otherwise): the preconditioned residual is P_Ic (z - m)."""
        zf = self._z.ravel()
        _masked_residual(gf, pf, zf, ds)
        self._fwd_z()
        _multiply(self._spec, self.kernel_inv)
        self._bwd_z()
        s, sgz, sg, nc = _project_sums(zf, gf, pf, ds)
        m = s / nc if (load and nc > 0) else 0.0
        return sgz - m * sg, m

    def _displacement_of_t(self):
        """r <- K t."""
        self._fwd_t()
        _multiply(self._spec, self.kernel)
        self._bwd_r()

    def full_contact_pressure(self, mean_pressure) -> np.ndarray:
        """Pressure field of complete contact, p = p_mean + E_r |q| h_q / 2 (exact)."""
        return full_contact_pressure(self.h, self.size, E_r=self.E_r, p_mean=mean_pressure)

    def solve(self, *, pressure=None, separation=None, initial=None) -> ContactResult:
        """Solve at a prescribed nominal pressure (Pa) **or** mean separation (m).

        ``initial`` is a pressure field to warm-start from (e.g. a previous load step).
        Raises :class:`NoConvergence` (with the residual history) if ``max_iter`` is hit.
        """
        if (pressure is None) == (separation is None):
            raise ValueError("give exactly one of pressure (load control) or separation (displacement control)")
        load = pressure is not None
        n = self.h.size
        if load:
            P = V.positive("pressure", pressure)
            full = self.full_contact_pressure(P)
            if full.min() >= 0.0:  # complete contact: the exact solution, no iteration needed
                return self._result(full, np.zeros(self.shape), self.h.copy(), P, 0, 0.0, "pressure", [0.0], 0)
        else:
            ubar = V.positive("separation", separation)
        p, u, g, t, r = self._p, self._u, self._g, self._t, self._r
        pf, uf, gf, tf, rf, hf = (a.ravel() for a in (p, u, g, t, r, self.h))
        if initial is not None:
            init = V.finite_array("initial", initial)
            if init.shape != self.shape:
                raise ValueError(f"initial has shape {init.shape}, the grid is {self.shape}")
            p[...] = np.maximum(init, 0.0)
        elif load:
            p[...] = P
        else:  # pressure on the highest 1 % of the surface; the CG moves it onto the contact set
            p[...] = np.where(self.h > np.quantile(self.h, 0.99), self.E_r * self.hrms / max(self.size), 0.0)
        if load:
            s = p.sum()
            if s > 0:
                p *= P * n / s
            else:
                p[...] = P
        elif p.max() == 0.0:
            p[...] = np.where(self.h >= self.h.max(), self.E_r * self.hrms / max(self.size), 0.0)
        t[...] = 0.0
        self._displacement_of_p()
        pairs = 1
        exact, since_exact, pending = True, 0, 0.0
        sigma = 1.0  # true p, u = sigma * (stored p, u): the load rescaling is applied lazily
        shift = 0.0  # gap offset: -u_mean for load control (Lagrange multiplier of the load), else 0
        beta_on = False
        G_old = 1.0
        history = []
        offset0 = 0.0 if load else ubar
        pre = self.precondition  # switched off for the rest of a solve that stagnates with it (see below)
        for it in range(1, self.max_iter + 1):
            s1, s2, nc, mn = _gap_pass(uf, hf, pf, gf, sigma, offset0 - shift)
            ds = s1 / nc if (load and nc > 0) else 0.0
            G = s2 - nc * ds * ds
            if G < 1e-6 * s2:  # one-pass formula cancels: redo exactly
                G = _sq_pass(gf, pf, ds)
            G = max(G, 0.0)
            pen = max(0.0, -(mn - ds)) if math.isfinite(mn) else 0.0
            res = max(math.sqrt(G / max(nc, 1)), pen) / self.hrms
            history.append(res)
            if res <= self.tol or (nc == 0 and not load and pen == 0.0):
                if exact:
                    return self._finish(sigma, gf, ds, shift, P if load else None, it, res, history, pairs, load)
                self._displacement_of_p()  # verify with an exact displacement before accepting
                pairs += 1
                exact, since_exact, pending = True, 0, 0.0
                continue
            if pre and it > _STALL and res > 0.5 * history[-_STALL]:
                # measured: near complete contact a cell can toggle between clipped and overlapping under the
                # preconditioned step (128^2 at 0.95 of the complete-contact load: stuck at 6e-4); plain PK from
                # the current state converges there, so the solve continues without the preconditioner
                pre, beta_on = False, False
            if pre:
                Gp, zm = self._preconditioned(gf, pf, ds, load)
                pairs += 1
                _direction_pre(self._z.ravel(), pf, tf, Gp / G_old if (beta_on and G_old > 0.0) else 0.0, zm)
                G_old = Gp
            else:
                _direction(gf, pf, tf, ds, G / G_old if beta_on else 0.0)
                G_old = G
            self._displacement_of_t()
            pairs += 1
            sr, srt, st, sgt, nct = _step_sums(rf, gf, tf, pf, ds)
            den = srt - (sr / nct) * st if load else srt
            if not den > 0.0 and beta_on:  # lost conjugacy: restart from steepest descent
                if pre:
                    _direction_pre(self._z.ravel(), pf, tf, 0.0, zm)
                else:
                    _direction(gf, pf, tf, ds, 0.0)
                self._displacement_of_t()
                pairs += 1
                sr, srt, st, sgt, nct = _step_sums(rf, gf, tf, pf, ds)
                den = srt - (sr / nct) * st if load else srt
            if den > 0.0:
                tau = sgt / den
            elif pen > 0.0:
                # no curvature on the contact set (e.g. a single contact cell, whose shifted gap is exactly
                # zero): a local-stiffness step 1 / max|K delta| lets the overlap rule add the penetrating cells
                tau = 1.0 / self._k_delta
            elif pre:
                # no curvature and no overlap, preconditioned: measured under displacement control near
                # complete contact (a mean gap of 1e-3 h_rms on 2x4 to 4x4 grids), where an iterate covered the
                # grid, its gap was the constant u_mean, and E_r |q| / 2 annihilated it (t = 0).  Plain PK's
                # direction is that constant, which the ratio test below can follow
                pre, beta_on = False, False
                continue
            else:
                # no curvature along t, and no overlap to add: K annihilates constants, and under displacement
                # control an iterate whose contact set covers the grid has the constant direction g = u_mean.
                # The energy is then linear along -t, so step to the edge of the feasible set: the first cell
                # whose pressure reaches zero leaves the contact set (a ratio test).  No such cell: the energy
                # is unbounded along -t, a real breakdown
                tau = _ratio_step(pf, tf, sigma) if sgt > 0.0 else math.inf
                if not math.isfinite(tau):
                    raise NoConvergence("contact CG broke down (non-positive curvature)", residual=res,
                                        iterations=it, history=history)
                beta_on = False
            corr, nol, total = _update(pf, uf, tf, rf, gf, ds, sigma, tau)
            shift += ds
            # conjugacy restarts when many cells join the contact set (PK restarts on any), preconditioned or not:
            # restarting also when cells leave it (tried with a cell-stiffness overlap rule) made preconditioned load
            # paths slower than plain PK, 0.44-0.85x its speed on 128^2-1024^2 (measured).  See _JOIN_KEEP
            beta_on = nol <= _JOIN_KEEP * min(nc, n - nc)
            if load:
                if total <= 0.0:
                    p[...] = P
                    sigma, corr = 1.0, math.inf
                else:
                    sigma = P * n / total
            since_exact += 1
            # the linear update misses K c, whose sup norm is at most |c|_1 max|K delta| (times sigma);
            # skip the exact recompute while that accumulated bound is well below the current residual
            pending = sigma * (pending + corr * self._k_delta)
            if pending > self.lazy * res * self.hrms or since_exact >= self.exact_every:
                self._displacement_of_p()
                pairs += 1
                exact, since_exact, pending = True, 0, 0.0
            else:
                exact = pending == 0.0
        raise NoConvergence(f"contact solver did not reach tol = {self.tol:g} (relative to h_rms)",
                            residual=history[-1], iterations=self.max_iter, history=history)

    def _finish(self, sigma, gf, ds, shift, P, it, res, history, pairs, load):
        pressure = self._p * sigma
        gap = (gf - ds).reshape(self.shape)
        gap = np.where(pressure > 0, 0.0, np.maximum(gap, 0.0))
        Pm = float(pressure.mean()) if P is None else P
        return self._result(pressure, gap, self._u * sigma, Pm, it, res, "pressure" if load else "separation",
                            history, pairs)

    def _result(self, pressure, gap, displacement, P, it, res, control, history, pairs):
        contact = pressure > 0
        return ContactResult(pressure=pressure, gap=gap, displacement=displacement, mean_pressure=float(P),
                             mean_gap=float(gap.mean()), area_fraction=float(contact.mean()),
                             perimeter=contact_perimeter(contact, self.size), clusters=contact_clusters(contact),
                             iterations=int(it), residual=float(res), size=self.size,
                             E_r=self.E_r, control=control, history=np.asarray(history), fft_pairs=int(pairs))


def iteration_kernels(solver: ContactSolver, result: ContactResult, *, seed=0) -> dict:
    """The parts of one plain Polonsky-Keer iteration as callables, for timing them alone (kernel-timing API).

    An iteration outside its FFT pair is memory-bound element-wise work; to see what it costs, and how close it
    is to the floor of one streaming pass, each part is run alone on realistic data.  ``result`` is a converged
    solution of ``solver`` (its contact set gives the branches real clustered patches, not a random mask);
    ``seed`` fixes the random search direction and displacement increment.  Returns

    ``"elementwise"``  zero-argument callable: the four fused passes of a plain iteration (gap and residual
                       sums, search direction, step sums, update with a zero step), exactly the solver's own
                       kernels, plus one copy of the pressure (the update works on a copy, so nothing of
                       ``result`` or the solver's state changes; subtract one streaming pass to remove it);
    ``"transform"``    zero-argument callable: the solver's own transform t -> K t (forward FFT, kernel multiply,
                       backward FFT, out of place) on the solver's work buffers.

    Neither returns anything; both may be called any number of times.  Used by ``python -m benchmarks contact``.
    """
    if not isinstance(solver, ContactSolver):
        raise ValueError(f"solver = {solver!r} must be a ContactSolver")
    if not isinstance(result, ContactResult) or result.pressure.shape != solver.shape:
        raise ValueError(f"result must be a ContactResult of this solver's grid {solver.shape}")
    rng = np.random.default_rng(V.integer("seed", seed, lo=0))
    p = result.pressure.ravel().copy()
    u = result.displacement.ravel().copy()
    h = solver.h.ravel()
    n = p.size
    t = np.where(p > 0, rng.standard_normal(n), 0.0)  # a direction lives on the contact set
    r = rng.standard_normal(n)
    g = np.empty(n)
    pw = np.empty(n)

    def elementwise():
        _gap_pass(u, h, p, g, 1.0, 0.0)
        _direction(g, p, t, 0.0, 0.5)
        _step_sums(r, g, t, p, 0.0)
        np.copyto(pw, p)
        _update(pw, u, t, r, g, 0.0, 1.0, 0.0)  # tau = 0 on a copy: the state is left as it was

    return dict(elementwise=elementwise, transform=solver._displacement_of_t)


def _heights_and_size(surface_or_heights, size):
    if isinstance(surface_or_heights, Surface):
        if size is not None and tuple(size) != surface_or_heights.size:
            raise ValueError(f"size = {size} contradicts the surface's own size {surface_or_heights.size}")
        return surface_or_heights.heights, surface_or_heights.size
    if size is None:
        raise ValueError("size = None: a bare height array needs its physical size (Lx, Ly) in m")
    return surface_or_heights, size


def solve_contact(surface_or_heights, size=None, *, E_r, pressure=None, separation=None, tol=None,
                  max_iter=20000, initial=None) -> ContactResult:
    """Solve the periodic elastic contact of a rough surface.

    Parameters
    ----------
    surface_or_heights : Surface or (nx, ny) array of heights (m)
    size : (Lx, Ly) in m (taken from the Surface when omitted)
    E_r : reduced modulus, Pa
    pressure : nominal pressure p_cont, Pa (load control)   -- or --
    separation : mean gap u_mean, m (displacement control)
    tol : complementarity residual as a fraction of h_rms (default 1e-10)

    Returns a :class:`ContactResult`; raises :class:`~homog.errors.NoConvergence` on failure.
    A pressure at or above the complete-contact threshold returns the exact
    complete-contact solution (A/A0 = 1, zero gap).
    """
    h, size = _heights_and_size(surface_or_heights, size)
    solver = ContactSolver(h, size, E_r=E_r, tol=tol, max_iter=max_iter)
    return solver.solve(pressure=pressure, separation=separation, initial=initial)


def load_path(surface_or_heights, size=None, *, E_r, pressures=None, separations=None, tol=None,
              max_iter=20000):
    """Generator of :class:`ContactResult` along a list of pressures (or separations), warm-started.

    Each step starts from the previous pressure field (scaled to the new load),
    which is what makes a sweep much cheaper than independent solves.
    """
    if (pressures is None) == (separations is None):
        raise ValueError("give exactly one of pressures or separations")
    h, size = _heights_and_size(surface_or_heights, size)
    solver = ContactSolver(h, size, E_r=E_r, tol=tol, max_iter=max_iter)
    key = "pressure" if pressures is not None else "separation"
    values = V.sequence(key + "s", pressures if pressures is not None else separations)
    return _warm_path(solver, key, values)  # bad input raises here, at the call, not at the first step


def _warm_path(solver, key, values):
    prev = None
    for v in values:
        r = solver.solve(**{key: v}, initial=None if prev is None else prev.pressure)
        prev = r
        yield r


def load_path_table(surface_or_heights, size=None, **kw) -> dict:
    """:func:`load_path` collected into columns: mean_pressure, mean_gap, area_fraction, perimeter,
    clusters, iterations, residual (numpy arrays)."""
    cols = dict(mean_pressure=[], mean_gap=[], area_fraction=[], perimeter=[], clusters=[], iterations=[],
                residual=[])
    for r in load_path(surface_or_heights, size, **kw):
        for k in cols:
            cols[k].append(getattr(r, k))
    return {k: np.asarray(v) for k, v in cols.items()}


def contact_perimeter(contact: np.ndarray, size) -> float:
    """Length (m) of the lattice edges between contact and free cells (periodic).

    This is the staircase length; for isotropic random boundaries it exceeds the
    true contour length by 4/pi on average.
    """
    c = np.asarray(contact, dtype=bool)
    nx, ny = c.shape
    dx, dy = size[0] / nx, size[1] / ny
    ex = np.count_nonzero(c != np.roll(c, 1, axis=0))  # edges normal to x, length dy each
    ey = np.count_nonzero(c != np.roll(c, 1, axis=1))
    return float(ex * dy + ey * dx)


def contact_clusters(contact: np.ndarray) -> int:
    """Number of contact patches (periodic 4-connectivity)."""
    return periodic_label(np.asarray(contact, dtype=bool))[1]
