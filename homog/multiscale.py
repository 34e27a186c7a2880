"""Band-by-band (multiscale) homogenisation of the elastic contact (issue 23, contact part).

A surface whose spectrum spans more decades than one grid resolves is split into bands of wavenumbers.  The
finest band is solved as today (:class:`homog.contact.ContactSolver`, hard wall, a load path); its load path is
a *traction-separation law* ``p_f(g)`` -- nominal contact pressure against mean separation -- together with its
area fraction ``A_f(g)``: an :class:`InterfaceLaw`.  In the next coarser band the elastic half-space meets the
coarse surface through that law instead of a hard wall: the local gap ``g(x)`` between the coarse surface and
the deformed half-space carries the local pressure ``p_f(g(x))``.

Gap convention (as in :mod:`homog.contact`)::

    g(x) = u_mean + w(x) - h(x),     w = K (p - P),     p(x) = p_f(g(x)),     <p> = P,

with ``h`` the zero-mean coarse heights, ``w`` the zero-mean elastic displacement and ``K`` the periodic
half-space compliance ``2 / (E_r |q|)`` (the same Fourier multiplier as the hard-wall solver; its inverse
``E_r |q| / 2`` is the hard-wall solver's preconditioner, taken from there).

Convex problem.  With the gap field itself as the unknown (``u_mean = <g>``, ``w = g - <g> + h``) the solution
minimises, without constraints,

    Pi(g) = 1/2 <g + h, K^-1 (g + h)> + sum_x Phi(g(x)) + P sum_x g(x),      Phi' = -p_f,

whose gradient is the force balance ``r = K^-1 (g + h) - p_f(g) + P`` (``<r> = 0`` is the load, the zero-mean
part is elasticity) and whose Hessian ``K^-1 + diag(-dp_f/dg)`` is positive definite when ``p_f`` decreases
monotonically (the fine band's load path does).  Solver: Newton; each step solves the Hessian system by
preconditioned conjugate gradients (Jacobi ``diag(K^-1) + diag(-dp_f/dg)`` by default, or the Fourier multiplier
``E_r |q| / 2 + <-dp_f/dg>``), to a forcing tolerance that tightens with the residual (inexact Newton), then a
line search on the convex energy along the step (a root of its directional derivative, which needs no
``Phi``: elementwise evaluations only).  Each CG iteration costs one FFT pair; the step's ``K^-1 delta`` is
accumulated from the CG iterates, so the line search costs none.

Residual (the convergence measure, named after the physics)::

    residual = rms( K^-1 (g + h) - p_f(g) + P ) / P

the force-balance violation as a fraction of the nominal pressure.  A solve that does not reach ``tol`` raises
:class:`~homog.errors.NoConvergence` with its residual history, like the hard-wall solver.

The law outside its table: above the largest tabulated gap (loads below the table) ``log p_f`` continues
linearly with its end slope (the exponential tail of a self-affine load path) and ``A_f`` stays proportional to
``p_f`` (the linear regime of small loads); below the smallest gap (loads above the table) ``p_f`` continues
linearly with its end derivative (a stiff spring: convex, C1, never overflows).  Every result reports how much
of the area and of the load lies outside the table (``beyond``).

Reported (as issue 23 asks): ``A/A0 = <A_f(g)>``, ``u_mean = <g>`` and the nominal pressure ``P``.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numba
import numpy as np
from scipy.interpolate import PchipInterpolator

from . import validate as V
from .contact import ContactSolver, _multiply
from .errors import NoConvergence
from .fft import c2r, empty_real, empty_spec, hermitian_weights, r2c, wavevectors
from .surface import Surface

__all__ = ["InterfaceLaw", "interface_law", "band_psd", "complete_contact_pressure", "load_path_pressures",
           "InterfaceContactSolver", "InterfaceContactResult", "split_surface", "two_band_contact", "TwoBandRow",
           "TwoBandResult", "multiband_contact", "MultibandResult", "spectrum_bands", "multiband_psd_contact",
           "SpectrumBandsResult"]


# ----------------------------------------------------------------------------- the fine band's law
@numba.njit(cache=True)
def _law_pass(g, x, c, lp_hi, s_hi, p_lo, dp_lo, p, dp, want_dp):
    """p = p_f(g) (and dp = dp_f/dg) elementwise: inside [x_0, x_m] exp of the PCHIP cubic of log p (local power
    basis: c[0] t^3 + c[1] t^2 + c[2] t + c[3], t = g - x_i), above it exp(lp_hi + s_hi (g - x_m)), below it
    the line p_lo + dp_lo (g - x_0).  One pass; scipy's evaluation plus the masks took 55 % of a solve."""
    m = x.size - 1
    x0 = x[0]
    x1 = x[m]
    for k in range(g.size):
        gk = g[k]
        if gk < x0:
            p[k] = p_lo + dp_lo * (gk - x0)
            if want_dp:
                dp[k] = dp_lo
        elif gk > x1:
            e = lp_hi + s_hi * (gk - x1)
            pk = math.exp(e) if e > -745.0 else 0.0
            p[k] = pk
            if want_dp:
                dp[k] = pk * s_hi
        else:
            lo = 0
            hi = m
            while hi - lo > 1:
                mid = (lo + hi) >> 1
                if x[mid] <= gk:
                    lo = mid
                else:
                    hi = mid
            t = gk - x[lo]
            y = ((c[0, lo] * t + c[1, lo]) * t + c[2, lo]) * t + c[3, lo]
            pk = math.exp(y)
            p[k] = pk
            if want_dp:
                dp[k] = pk * ((3.0 * c[0, lo] * t + 2.0 * c[1, lo]) * t + c[2, lo])


@dataclass(frozen=True, eq=False)
class InterfaceLaw:
    """Traction-separation law of a (finer) band: nominal pressure ``p_f`` (Pa) and area fraction ``A_f``
    against mean separation ``g`` (m), from a load path.

    Rows are sorted by ascending gap; ``p_f`` must fall strictly as the gap grows (else ValueError): that
    monotonicity is what makes the coarse problem convex.  Inside the table ``log p_f`` and ``log A_f`` are
    monotone cubic (PCHIP) in ``g``; outside it see the module docstring.  ``area_interp="linear"`` interpolates
    ``A_f`` linearly in ``g`` instead (kept to measure what the interpolation of A contributes).
    """

    mean_gap: np.ndarray
    pressure: np.ndarray
    area_fraction: np.ndarray
    hrms: float = float("nan")
    area_interp: str = "pchip"
    info: dict = field(default_factory=dict)

    def __post_init__(self):
        g = V.finite_array("mean_gap", self.mean_gap, ndim=1)
        p = V.finite_array("pressure", self.pressure, ndim=1)
        a = V.finite_array("area_fraction", self.area_fraction, ndim=1)
        if not (g.size == p.size == a.size) or g.size < 2:
            raise ValueError(f"mean_gap, pressure and area_fraction need one entry per row and >= 2 rows, got "
                             f"{g.size}, {p.size}, {a.size}")
        if np.any(p <= 0) or np.any(a <= 0) or np.any(a > 1) or np.any(g <= 0):
            raise ValueError("an interface law needs pressure > 0, mean_gap > 0 and area_fraction in (0, 1] on "
                             "every row (a row at complete contact or without contact cannot be tabulated)")
        V.choice("area_interp", self.area_interp, ("pchip", "linear"))
        o = np.argsort(g)
        g, p, a = g[o], p[o], a[o]
        if np.any(np.diff(g) <= 0) or np.any(np.diff(p) >= 0):
            raise ValueError("pressure must fall strictly as mean_gap grows (a monotone load path); got "
                             f"gaps {g!r} with pressures {p!r}")
        for k, v in (("mean_gap", g), ("pressure", p), ("area_fraction", a)):
            object.__setattr__(self, k, v)
        lp, la = np.log(p), np.log(a)
        fp = PchipInterpolator(g, lp, extrapolate=False)
        fa = PchipInterpolator(g, la, extrapolate=False)
        object.__setattr__(self, "_lp", fp)
        object.__setattr__(self, "_dlp", fp.derivative())
        object.__setattr__(self, "_la", fa)
        # end slopes: log p continues linearly above the table with the PCHIP end slope (never >= 0: the
        # secant of the last two rows if it were); below the table p continues linearly with its end derivative
        s_hi = float(fp.derivative()(g[-1]))
        if not s_hi < 0:
            s_hi = float((lp[-1] - lp[-2]) / (g[-1] - g[-2]))
        s_lo = float(fp.derivative()(g[0]))
        if not s_lo < 0:
            s_lo = float((lp[1] - lp[0]) / (g[1] - g[0]))
        object.__setattr__(self, "_s_hi", s_hi)
        object.__setattr__(self, "_dp_lo", s_lo * p[0])  # dp/dg at the smallest gap (< 0)
        sa = float(fa.derivative()(g[0]))
        object.__setattr__(self, "_sa_lo", sa if sa < 0 else float((la[1] - la[0]) / (g[1] - g[0])))

    @property
    def gap_range(self) -> tuple:
        return float(self.mean_gap[0]), float(self.mean_gap[-1])

    def pressure_at(self, g, *, derivative=True):
        """``p_f(g)`` (Pa) and, with ``derivative``, ``dp_f/dg`` (Pa/m, <= 0), at gaps ``g`` (m, any real)."""
        g = np.ascontiguousarray(g, dtype=float)
        p = np.empty_like(g)
        dp = np.empty_like(g) if derivative else p
        _law_pass(g.ravel(), self._lp.x, self._lp.c, float(np.log(self.pressure[-1])), self._s_hi,
                  float(self.pressure[0]), self._dp_lo, p.ravel(), dp.ravel(), bool(derivative))
        return (p, dp) if derivative else p

    def _pressure_at_reference(self, g, *, derivative=True):
        """:meth:`pressure_at` by scipy's PCHIP evaluation and numpy masks (the definition; tests compare)."""
        g = np.asarray(g, dtype=float)
        g0, g1 = self.gap_range
        inside = (g >= g0) & (g <= g1)
        gi = np.clip(g, g0, g1)
        lp = self._lp(gi)
        hi = g > g1
        lo = g < g0
        lp = np.where(hi, np.log(self.pressure[-1]) + self._s_hi * (g - g1), lp)
        with np.errstate(under="ignore"):
            p = np.exp(lp)
        p = np.where(lo, self.pressure[0] + self._dp_lo * (g - g0), p)
        if not derivative:
            return p
        dlp = np.where(inside, self._dlp(gi), self._s_hi)
        dp = np.where(lo, self._dp_lo, p * dlp)
        return p, dp

    def area_at(self, g) -> np.ndarray:
        """``A_f(g)`` in [0, 1] at gaps ``g`` (m)."""
        g = np.asarray(g, dtype=float)
        g0, g1 = self.gap_range
        gi = np.clip(g, g0, g1)
        if self.area_interp == "pchip":
            la = self._la(gi)
        else:
            la = np.log(np.interp(gi, self.mean_gap, self.area_fraction))
        la = np.where(g > g1, np.log(self.area_fraction[-1]) + self._s_hi * (g - g1), la)  # A proportional to p
        la = np.where(g < g0, np.log(self.area_fraction[0]) + self._sa_lo * (g - g0), la)
        with np.errstate(under="ignore"):
            return np.minimum(np.exp(la), 1.0)

    @classmethod
    def from_table(cls, table, **kw) -> "InterfaceLaw":
        """From the contact columns of a :class:`homog.FactorTable` (elastic mode): ``mean_gap``, ``p_cont``,
        ``area_fraction`` -- the same rows a band's flow factors are tabulated on, so a coarser band can read its
        local conductance from the table at the gaps this law solves for.  Rows at complete contact or without
        contact are dropped."""
        g = np.asarray(table.mean_gap, float)
        p = np.asarray(table.p_cont, float)
        a = np.asarray(table.area_fraction, float)
        if not np.all(np.isfinite(p)):
            raise ValueError("table has no contact pressures (p_cont is NaN: a rigid-mode table); an interface "
                             "law needs an elastic-mode table")
        keep = (a > 0) & (a < 1)
        return cls(mean_gap=g[keep], pressure=p[keep], area_fraction=a[keep], hrms=float(table.hrms), **kw)

    @classmethod
    def from_results(cls, results, **kw) -> "InterfaceLaw":
        """From solved load steps (anything with ``mean_pressure``, ``mean_gap``, ``area_fraction``): the rows in
        partial contact with a positive mean gap.  A coarser band's step against a finer law can reach a mean gap
        <= 0 at the top of its path, where the finer band is in complete contact over most of the cell and the law's
        stiff-spring continuation below its table carries the load (measured: the reference spectrum's band 3,
        seed 11, at the finer law's largest pressures); such a row cannot be tabulated, and the law ends below it."""
        rs = [r for r in results if 0.0 < r.area_fraction < 1.0 and r.mean_gap > 0.0]
        return cls(mean_gap=np.array([r.mean_gap for r in rs]), pressure=np.array([r.mean_pressure for r in rs]),
                   area_fraction=np.array([r.area_fraction for r in rs]), **kw)


def band_psd(psd, *, q_lo):
    """The part ``q >= q_lo`` (1/m) of a :class:`~homog.SelfAffinePSD`, as a SelfAffinePSD: the same C(q) on
    [max(q_lo, q0), q1] and zero below (``psd.truncated`` keeps the roll-off and so refuses a cut above qr; here a
    cut above qr leaves the pure power law, written with its roll-off moved to the cut and C0 rescaled).

    Anisotropic spectra (``tripp != 1``): the cut is on the spectrum's own radial variable, the argument of
    ``C_iso`` -- ``|q|`` for ``anisotropy="angular"`` (C = C_iso(|q|) times an angular weight: the paper's
    Tripp construction) and the ellipse radius ``sqrt(tripp qx^2 + qy^2 / tripp)`` for ``"elliptic"`` (C =
    C_iso of it).  Both constructions keep their form when the radial band is narrowed, so the band is the same
    construction with the same ``tripp`` on [q_lo, q1] and the rest is ``psd.truncated(q1=q_lo)``: band and rest
    partition the wavevector plane, and their moments (m0, m2x, m2y of homog.psd) add up to the whole
    spectrum's (tests/test_multiscale.py, to 1e-12)."""
    from .psd import SelfAffinePSD

    if not isinstance(psd, SelfAffinePSD):
        raise ValueError(f"psd must be a SelfAffinePSD, got {type(psd).__name__}")
    q = V.real("q_lo", q_lo, lo=0.0, hi=psd.q1, lo_open=True, hi_open=True)
    if q < psd.qr:
        return psd.truncated(q0=q)
    p = psd.parameters()  # tripp and anisotropy travel with the band
    qr = q * (1 + 1e-12)  # the plateau shrinks to nothing: q0 < qr is required
    p.update(q0=q, qr=qr, C0=psd.C0 * (qr / psd.qr) ** (-2 * (1 + psd.hurst)))
    p.pop("hrms", None)
    return SelfAffinePSD(**p)


def _band_spectrum(psd, q_lo, q_hi):
    """The radial band [q_lo, q_hi] of ``psd`` (:func:`band_psd` above q_lo, truncated at q_hi)."""
    top = psd.truncated(q1=q_hi) if q_hi < psd.q1 else psd
    return band_psd(top, q_lo=q_lo) if q_lo > psd.q0 else top


def complete_contact_pressure(surface) -> float:
    """The nominal pressure at which ``surface`` comes into complete contact, per unit reduced modulus
    (dimensionless; multiply by E_r for Pa): ``-min`` of the complete-contact pressure field ``E_r |q| h_q / 2``
    at ``E_r = 1`` (homog.reference.full_contact_pressure)."""
    s = surface
    qx, qy = wavevectors(s.shape, s.size)
    H = np.fft.rfft2(s.heights - s.heights.mean()) * (np.sqrt(qx ** 2 + qy ** 2) / 2)
    return float(-np.fft.irfft2(H, s=s.shape).min())


def load_path_pressures(pc, *, pressures=None, n=40, p_min=None, p_max=None) -> list:
    """The nominal pressures (Pa) of a band's hard-wall load path: ``pressures`` as given (positive, strictly
    increasing), or ``n`` geometrically spaced from ``p_min`` to ``p_max`` (defaults 1e-4 and 0.9 of the band's
    complete-contact pressure ``pc``, Pa).  One definition for :func:`interface_law` and
    :func:`homog.multiscale_flow.band_table`, which must walk the same path."""
    if pressures is None:
        n = V.integer("n", n, lo=2)
        hi = 0.9 * pc if p_max is None else V.positive("p_max", p_max)
        lo = 1e-4 * pc if p_min is None else V.positive("p_min", p_min)
        if not lo < hi:
            raise ValueError(f"p_min = {lo!r} must be below p_max = {hi!r} (Pa)")
        pressures = np.geomspace(lo, hi, n)
    xs = _pressures(pressures)
    if any(b <= a for a, b in zip(xs, xs[1:])):
        raise ValueError(f"pressures must increase strictly (a load path), got {xs!r}")
    return xs


def interface_law(surface, *, E_r, pressures=None, n=40, p_min=None, p_max=None, tol=None, area_interp="pchip",
                  max_iter=20000) -> InterfaceLaw:
    """The traction-separation law of ``surface`` (a :class:`~homog.Surface`, the finer band): a warm-started
    hard-wall load path over ``pressures`` (Pa, ascending), or by default ``n`` pressures geometrically spaced
    from ``p_min`` to ``p_max`` (defaults: 1e-4 and 0.9 of the complete-contact pressure of the band)."""
    if not isinstance(surface, Surface):
        raise ValueError(f"surface must be a homog.Surface, got {type(surface).__name__}")
    E_r = V.positive("E_r", E_r)
    pc = complete_contact_pressure(surface) * E_r
    xs = load_path_pressures(pc, pressures=pressures, n=n, p_min=p_min, p_max=p_max)
    t0 = time.perf_counter()
    solver = ContactSolver(surface.heights, surface.size, E_r=E_r, tol=tol, max_iter=max_iter)
    rows, prev, its = [], None, []
    for p in xs:
        r = solver.solve(pressure=p, initial=None if prev is None else prev.pressure)
        prev = r
        its.append(r.iterations)
        rows.append(r)
    return InterfaceLaw.from_results(rows, hrms=surface.hrms(), area_interp=area_interp,
                                     info=dict(shape=list(surface.shape), size=list(surface.size), E_r=E_r,
                                               complete_contact_pressure=pc, iterations=its, pressures=xs,
                                               seconds=time.perf_counter() - t0))


# ----------------------------------------------------------------------------- the coarse band's solver
@dataclass(frozen=True, eq=False)
class InterfaceContactResult:
    """One coarse-band solve against an :class:`InterfaceLaw`.

    mean_pressure : nominal pressure P, Pa (prescribed)
    mean_gap : <g>, m (the composite mean separation)
    area_fraction : <A_f(g)> (A/A0 of the union of the bands)
    gap, pressure, displacement : (nx, ny) fields: local gap g (m), local pressure p_f(g) (Pa), zero-mean w (m)
    iterations : Newton steps;  cg_iterations : CG iterations over all steps;  fft_pairs : the cost measure
    residual, history : rms force-balance violation / P (module docstring); residual <= the solver's tol
    beyond : fractions outside the law's table: ``area_below`` / ``load_below`` (cells with g below the
             smallest tabulated gap, i.e. local loads above the table, and the fraction of the load they carry),
             ``area_above`` / ``contact_above`` (cells with g above the largest gap, and the fraction of the
             contact area A they contribute)
    """

    mean_pressure: float
    mean_gap: float
    area_fraction: float
    gap: np.ndarray = field(repr=False)
    pressure: np.ndarray = field(repr=False)
    displacement: np.ndarray = field(repr=False)
    iterations: int
    cg_iterations: int
    residual: float
    fft_pairs: int
    beyond: dict
    history: np.ndarray = field(repr=False, default=None)
    size: tuple = None
    E_r: float = None


class InterfaceContactSolver:
    """Reusable solver of the periodic elastic contact of ``heights`` through an :class:`InterfaceLaw`.

    Parameters
    ----------
    heights : (nx, ny) array, m     coarse-band heights (mean removed)
    size : (Lx, Ly), m
    E_r : float, Pa                 reduced modulus
    law : InterfaceLaw              the finer bands' traction-separation law
    tol : float                     residual (rms force balance / P); default 1e-9
    max_iter : int                  Newton steps
    cg_max_iter : int               CG iterations per Newton step
    precondition : {"jacobi", "fourier", "none"}
    """

    PRECONDITIONERS = ("jacobi", "fourier", "none")

    def __init__(self, heights, size, *, E_r, law, tol=None, max_iter=100, cg_max_iter=2000,
                 precondition="jacobi"):
        if not isinstance(law, InterfaceLaw):
            raise ValueError(f"law must be an InterfaceLaw, got {type(law).__name__}")
        self.law = law
        # the hard-wall solver owns the half-space operator: its inverse E_r |q| / 2 (1/N folded in) is taken
        # from there, not rebuilt
        self._hw = ContactSolver(heights, size, E_r=E_r, precondition=True)
        self.shape, self.size, self.E_r = self._hw.shape, self._hw.size, self._hw.E_r
        self.h = self._hw.h
        self.hrms = self._hw.hrms
        self.tol = 1e-9 if tol is None else V.real("tol", tol, lo=0.0, hi=1.0, lo_open=True)
        self.max_iter = V.integer("max_iter", max_iter, lo=1)
        self.cg_max_iter = V.integer("cg_max_iter", cg_max_iter, lo=1)
        self.precondition = V.choice("precondition", precondition, self.PRECONDITIONERS)
        self.kernel_inv = self._hw.kernel_inv
        n = self.h.size
        # diagonal of K^-1 in real space: (1/N) sum over the full spectrum of E_r |q| / 2
        self.kinv_diag = float(np.sum(hermitian_weights(self.shape) * self.kernel_inv))
        qx, qy = wavevectors(self.shape, self.size)
        self._q_half = np.sqrt(qx ** 2 + qy ** 2) * (self.E_r / 2.0)  # E_r |q| / 2 (no 1/N)
        self._n = n
        self._x = empty_real(self.shape)
        self._y = empty_real(self.shape)
        self._spec = empty_spec(self.shape)
        self._fwd = r2c(self._x, self._spec)
        self._bwd = c2r(self._spec, self._y)

    # -- operators (one FFT pair each)
    def _kinv(self, x):
        """K^-1 x = E_r |q| x_q / 2 (a new array)."""
        self._x[...] = x
        self._fwd()
        _multiply(self._spec, self.kernel_inv)
        self._bwd()
        return self._y.copy()

    def _fourier_pre(self, x, dbar):
        """(E_r |q| / 2 + dbar)^-1 x in Fourier space (a new array)."""
        self._x[...] = x
        self._fwd()
        _multiply(self._spec, 1.0 / ((self._q_half + dbar) * self._n))
        self._bwd()
        return self._y.copy()

    def _rigid_start(self, P, h=None):
        """The gap c - h with the constant c such that <p_f(c - h)> = P (no elastic deformation); ``h`` (m): the
        profile to place instead of the surface's heights (:func:`_warm_sweep` gives the deformed one)."""
        h = self.h if h is None else h
        f = lambda c: float(np.mean(self.law.pressure_at(c - h, derivative=False))) - P  # noqa: E731
        g0, g1 = self.law.gap_range
        lo, hi = g0 + h.max() - 10 * (g1 - g0), g1 + h.max() + 10 * (g1 - g0)
        while f(lo) < 0:
            lo -= 10 * (g1 - g0 + self.hrms)
        while f(hi) > 0:
            hi += 10 * (g1 - g0 + self.hrms)
        for _ in range(200):
            mid = 0.5 * (lo + hi)
            if f(mid) > 0:
                lo = mid
            else:
                hi = mid
            if hi - lo <= 1e-12 * (abs(mid) + self.hrms):
                break
        return 0.5 * (lo + hi) - h

    def solve(self, *, pressure, initial=None) -> InterfaceContactResult:
        """Solve at nominal pressure ``pressure`` (Pa); ``initial`` is a gap field (m) to start from (a previous
        load step); default: the rigid start (no deformation, the law's pressure averaging to P)."""
        P = V.positive("pressure", pressure)
        law, h = self.law, self.h
        if initial is not None:
            g = V.finite_array("initial", initial)
            if g.shape != self.shape:
                raise ValueError(f"initial has shape {g.shape}, the grid is {self.shape}")
        else:
            g = self._rigid_start(P)
        history, cg_total, pairs = [], 0, 0
        for it in range(self.max_iter + 1):
            kg = self._kinv(g + h)
            pairs += 1
            p, dp = law.pressure_at(g)
            r = kg - p + P
            res = math.sqrt(float(np.mean(r * r))) / P
            history.append(res)
            if res <= self.tol:
                return self._result(g, p, P, it, cg_total, res, history, pairs)
            if it == self.max_iter:
                break
            d = np.maximum(-dp, 0.0)  # floor: round-off can not make the Hessian indefinite
            if not np.any(d > 0):
                raise NoConvergence("interface contact: the law has no stiffness anywhere on the cell (every "
                                    "local gap lies where p_f underflows); the Newton system is singular",
                                    residual=res, iterations=it, history=history)
            # inexact Newton: forcing term min(0.1, sqrt(res)) (Eisenstat-Walker's choice 2 shape)
            eta = min(0.1, math.sqrt(res))
            delta, kd, k, ok = self._pcg(d, -r, eta)
            cg_total += k
            pairs += k
            if not ok:
                raise NoConvergence("interface contact: CG lost positive curvature (the law is not monotone "
                                    "or round-off dominates)", residual=res, iterations=it, history=history)
            alpha = self._line_search(g, p, r, delta, kd)
            g = g + alpha * delta
        raise NoConvergence(f"interface contact did not reach tol = {self.tol:g} (rms force balance / P) in "
                            f"{self.max_iter} Newton steps", residual=history[-1], iterations=self.max_iter,
                            history=history)

    def _pcg(self, d, b, eta):
        """Solve (K^-1 + diag d) x = b to ||r|| <= eta ||b||.  Returns (x, K^-1 x, iterations, ok)."""
        x = np.zeros_like(b)
        ax = np.zeros_like(b)  # (K^-1 + D) x, accumulated
        r = b.copy()
        nb = math.sqrt(float(np.dot(b.ravel(), b.ravel())))
        if nb == 0.0:
            return x, ax, 0, True
        if self.precondition == "jacobi":
            minv = 1.0 / (self.kinv_diag + d)
            pre = lambda v: minv * v  # noqa: E731
        elif self.precondition == "fourier":
            dbar = float(np.mean(d))
            pre = lambda v: self._fourier_pre(v, dbar)  # noqa: E731
        else:
            pre = lambda v: v  # noqa: E731
        z = pre(r)
        s = z.copy()
        rz = float(np.dot(r.ravel(), z.ravel()))
        k = 0
        for k in range(1, self.cg_max_iter + 1):
            a_s = self._kinv(s) + d * s
            den = float(np.dot(s.ravel(), a_s.ravel()))
            if not den > 0.0:
                return x, ax - d * x, k, False
            a = rz / den
            x += a * s
            ax += a * a_s
            r -= a * a_s
            if math.sqrt(float(np.dot(r.ravel(), r.ravel()))) <= eta * nb:
                break
            z = pre(r)
            rz_new = float(np.dot(r.ravel(), z.ravel()))
            s = z + (rz_new / rz) * s
            rz = rz_new
        # an unfinished CG still gives a descent direction (every CG iterate decreases the quadratic model)
        return x, ax - d * x, k, True

    def _line_search(self, g, p, r, delta, kd):
        """Step length along delta: a root of the energy's directional derivative
        phi'(a) = <r, delta> + a <K^-1 delta, delta> - <p_f(g + a delta) - p_f(g), delta> (increasing in a: the
        energy is convex); a = 1 when the energy still falls there."""
        r0 = float(np.dot(r.ravel(), delta.ravel()))
        kdd = float(np.dot(kd.ravel(), delta.ravel()))

        def dphi(a):
            pa = self.law.pressure_at(g + a * delta, derivative=False)
            return r0 + a * kdd - float(np.dot((pa - p).ravel(), delta.ravel()))

        if not r0 < 0.0:  # not a descent direction (round-off at convergence): take the full step
            return 1.0
        f1 = dphi(1.0)
        if f1 <= 0.0:
            return 1.0
        lo, hi, flo, fhi = 0.0, 1.0, r0, f1
        a = 1.0
        for _ in range(60):  # Illinois (regula falsi with halving) on the monotone phi'
            a = lo - flo * (hi - lo) / (fhi - flo)
            fa = dphi(a)
            if abs(fa) <= 0.1 * abs(r0):
                break
            if fa < 0:
                lo, flo = a, fa
                fhi *= 0.5
            else:
                hi, fhi = a, fa
                flo *= 0.5
        return a

    def _result(self, g, p, P, it, cg, res, history, pairs):
        law = self.law
        A = law.area_at(g)
        g0, g1 = law.gap_range
        below, above = g < g0, g > g1
        Asum = float(A.sum())
        beyond = dict(area_below=float(below.mean()), load_below=float(p[below].sum() / p.sum()),
                      area_above=float(above.mean()), contact_above=float(A[above].sum() / Asum) if Asum else 0.0)
        ubar = float(g.mean())
        return InterfaceContactResult(mean_pressure=float(P), mean_gap=ubar, area_fraction=float(A.mean()),
                                      gap=g.copy(), pressure=p.copy(), displacement=g - ubar + self.h,
                                      iterations=int(it), cg_iterations=int(cg), residual=float(res),
                                      fft_pairs=int(pairs), beyond=beyond, history=np.asarray(history),
                                      size=self.size, E_r=self.E_r)


# ----------------------------------------------------------------------------- splitting one surface
def _band_heights(H, shape, size, lo, hi, out_shape, name="shape"):
    """Heights of the modes lo <= |q| < hi of the rfft spectrum H (of a ``shape`` grid) on an ``out_shape`` grid
    of the same cell (Fourier resampling; ValueError if a kept mode does not fit below its Nyquist)."""
    nx, ny = shape
    mx, my = out_shape
    qx, qy = wavevectors(shape, size)
    q = np.sqrt(qx ** 2 + qy ** 2)
    keep = (q >= lo) & (q < hi)
    kx = np.fft.fftfreq(nx, 1.0 / nx).astype(int)[:, None] * np.ones((1, ny // 2 + 1), int)
    ky = np.arange(ny // 2 + 1)[None, :] * np.ones((nx, 1), int)
    Hk = np.where(keep, H, 0.0)
    nz = np.abs(Hk) > 1e-12 * np.abs(H).max()  # modes at round-off level carry no band: dropped
    if np.any(nz & ((np.abs(kx) >= (mx + 1) // 2) | (ky >= (my + 1) // 2))):
        raise ValueError(f"{name} = {tuple(out_shape)!r}: the band [{lo:.4g}, {hi:.4g}) 1/m does not fit below the "
                         f"grid's Nyquist wavenumber (allowed: a grid with more points than twice the band's "
                         f"largest wavenumber index along each side)")
    Z = np.zeros((mx, my // 2 + 1), complex)
    sel = nz
    Z[kx[sel] % mx, ky[sel]] = Hk[sel]
    return np.fft.irfft2(Z * (mx * my) / (nx * ny), s=(mx, my))


def split_surface(surface, *, split_q, coarse_shape=None, fine_shape=None) -> tuple:
    """Exact Fourier split of ``surface`` at wavenumber ``split_q`` (1/m): ``(coarse, fine)`` surfaces of the
    same cell, ``coarse`` the modes with |q| < split_q (on ``coarse_shape``, default: the smallest power-of-two
    grid with 8 points per shortest coarse wavelength), ``fine`` the modes with |q| >= split_q (on
    ``fine_shape``, default the surface's grid).  ``coarse.heights + fine.heights`` resampled to one grid is the
    surface to round-off."""
    if not isinstance(surface, Surface):
        raise ValueError(f"surface must be a homog.Surface, got {type(surface).__name__}")
    qs = V.positive("split_q", split_q)
    shape, size = surface.shape, surface.size
    qmax = min(math.pi * n / L for n, L in zip(shape, size))
    if not 2 * math.pi / max(size) < qs < qmax:
        raise ValueError(f"split_q = {qs!r} is outside the allowed range ({2 * math.pi / max(size):.6g}, "
                         f"{qmax:.6g}) 1/m (between the cell's fundamental and the grid's Nyquist wavenumbers)")
    if coarse_shape is None:
        n = [max(8, 2 ** math.ceil(math.log2(8 * qs * L / (2 * math.pi)))) for L in size]
        coarse_shape = (min(n[0], shape[0]), min(n[1], shape[1]))
    coarse_shape = V.pair("coarse_shape", coarse_shape, kind=V.integer, lo=2)
    fine_shape = shape if fine_shape is None else V.pair("fine_shape", fine_shape, kind=V.integer, lo=2)
    H = np.fft.rfft2(surface.heights - surface.heights.mean())
    hc = _band_heights(H, shape, size, 0.0, qs, coarse_shape, "coarse_shape")
    hf = _band_heights(H, shape, size, qs, np.inf, fine_shape, "fine_shape")
    info = dict(surface.info, split_q=qs)
    coarse = Surface(heights=hc, size=size, seed=surface.seed, info=dict(info, band="coarse"))
    fine = Surface(heights=hf, size=size, seed=surface.seed, info=dict(info, band="fine"))
    return coarse, fine


# ----------------------------------------------------------------------------- two bands
@dataclass(frozen=True)
class TwoBandRow:
    """One pressure of :func:`two_band_contact`: the two-band result and (``compare=True``) the direct
    hard-wall solve of the whole surface.  ``gap_error`` / ``area_error`` are relative (two-band / direct - 1;
    NaN without the comparison)."""

    pressure: float
    mean_gap: float
    area_fraction: float
    iterations: int
    cg_iterations: int
    residual: float
    beyond: dict
    direct_mean_gap: float = float("nan")
    direct_area_fraction: float = float("nan")
    direct_iterations: int = 0

    @property
    def gap_error(self) -> float:
        return self.mean_gap / self.direct_mean_gap - 1.0

    @property
    def area_error(self) -> float:
        return self.area_fraction / self.direct_area_fraction - 1.0


@dataclass(frozen=True, eq=False)
class TwoBandResult:
    rows: tuple
    law: InterfaceLaw
    coarse: Surface
    fine: Surface
    seconds: dict
    results: tuple = field(repr=False, default=())  # the InterfaceContactResult of each row (fields included)


def _pressures(pressures):
    xs = [V.positive(f"pressures[{i}]", p) for i, p in enumerate(V.sequence("pressures", pressures))]
    return xs


def two_band_contact(surface, *, split_q, E_r, pressures, coarse_shape=None, fine_shape=None, fine_surface=None,
                     fine_pressures=None, fine_n=40, law=None, compare=True, tol=None, precondition="jacobi",
                     area_interp="pchip") -> TwoBandResult:
    """Two-band contact of ``surface`` at nominal ``pressures`` (Pa): the exact Fourier split at ``split_q``
    (:func:`split_surface`), the fine part's hard-wall load path as the law (:func:`interface_law`, over
    ``fine_pressures`` or ``fine_n`` default pressures), the coarse part solved against it.

    ``fine_surface`` replaces the fine part of the split by another surface of the fine band (its own periodic
    cell, e.g. a smaller one drawn from the truncated PSD); ``law`` replaces the whole fine step.  With
    ``compare`` the whole surface is also solved directly (hard wall, its own grid) at each pressure.
    Returns a :class:`TwoBandResult` (rows in the order of ``pressures``).
    """
    if not isinstance(surface, Surface):
        raise ValueError(f"surface must be a homog.Surface, got {type(surface).__name__}")
    E_r = V.positive("E_r", E_r)
    xs = _pressures(pressures)
    coarse, fine = split_surface(surface, split_q=split_q, coarse_shape=coarse_shape, fine_shape=fine_shape)
    if fine_surface is not None:
        if not isinstance(fine_surface, Surface):
            raise ValueError(f"fine_surface must be a homog.Surface, got {type(fine_surface).__name__}")
        fine = fine_surface
    seconds = {}
    t = time.perf_counter()
    if law is None:
        law = interface_law(fine, E_r=E_r, pressures=fine_pressures, n=fine_n, area_interp=area_interp)
    elif not isinstance(law, InterfaceLaw):
        raise ValueError(f"law must be an InterfaceLaw, got {type(law).__name__}")
    seconds["fine"] = time.perf_counter() - t
    t = time.perf_counter()
    solver = InterfaceContactSolver(coarse.heights, coarse.size, E_r=E_r, law=law, tol=tol,
                                    precondition=precondition)
    results = _warm_sweep(solver, xs)
    seconds["coarse"] = time.perf_counter() - t
    direct = [None] * len(xs)
    if compare:
        t = time.perf_counter()
        hw = ContactSolver(surface.heights, surface.size, E_r=E_r)
        prev = None
        for i in np.argsort(xs):
            prev = hw.solve(pressure=xs[i], initial=None if prev is None else prev.pressure)
            direct[i] = prev
        seconds["direct"] = time.perf_counter() - t
    rows = []
    for r, d in zip(results, direct):
        extra = {} if d is None else dict(direct_mean_gap=d.mean_gap, direct_area_fraction=d.area_fraction,
                                          direct_iterations=d.iterations)
        rows.append(TwoBandRow(pressure=r.mean_pressure, mean_gap=r.mean_gap, area_fraction=r.area_fraction,
                               iterations=r.iterations, cg_iterations=r.cg_iterations, residual=r.residual,
                               beyond=r.beyond, **extra))
    return TwoBandResult(rows=tuple(rows), law=law, coarse=coarse, fine=fine, seconds=seconds,
                         results=tuple(results))


def _warm_sweep(solver, xs):
    """Solve at each pressure, in ascending order, each step starting from the previous gap field (its
    deformation rescaled to the new load); results in the order of ``xs``."""
    out = [None] * len(xs)
    prev, prevP = None, None
    for i in np.argsort(xs):
        init = None
        if prev is not None:
            # the previous deformation scaled with the load, placed (its constant) so that the law's pressure
            # averages to the new load on the deformed profile.  Placing the undeformed profile's rigid start
            # instead and adding the deformation's variation lifted every gap out of the law's range at high load
            # (the reference spectrum's band 1, seed 12, at 1.2e6 Pa: gaps 1.2e-8 .. 3.1e-8 m against a law that
            # ends at 2.7e-9 m), where the law has no stiffness and the first CG lost positive curvature
            w = prev.displacement * (xs[i] / prevP)
            init = solver._rigid_start(xs[i], h=solver.h - w)
        prev = solver.solve(pressure=xs[i], initial=init)
        prevP = xs[i]
        out[i] = prev
    return out


# ----------------------------------------------------------------------------- more than two bands
@dataclass(frozen=True, eq=False)
class MultibandResult:
    """:func:`multiband_contact`: the coarsest band's results per pressure, the law of every band boundary
    (finest first) and the band surfaces (finest first)."""

    results: tuple
    laws: tuple
    bands: tuple
    seconds: dict


def multiband_contact(surface, *, splits, E_r, pressures, shapes=None, band_n=40, tol=None,
                      precondition="jacobi") -> MultibandResult:
    """Band-by-band contact of ``surface`` split at the wavenumbers ``splits`` (1/m, any order): the finest band
    by the hard wall gives the first law; each coarser band, solved against the law of the bands below it over
    ``band_n`` pressures, gives the next law (its nominal pressure, mean local gap and <A> against each other);
    the coarsest band is solved at ``pressures``.  ``shapes`` (finest first, one per band) default to the
    surface's grid for the finest band and 8 points per shortest wavelength for the others."""
    if not isinstance(surface, Surface):
        raise ValueError(f"surface must be a homog.Surface, got {type(surface).__name__}")
    E_r = V.positive("E_r", E_r)
    xs = _pressures(pressures)
    qs = sorted(V.positive(f"splits[{i}]", q) for i, q in enumerate(V.sequence("splits", splits)))
    if len(set(qs)) != len(qs):
        raise ValueError(f"splits = {qs!r} must be distinct wavenumbers")
    nb = len(qs) + 1
    edges = [0.0] + qs + [np.inf]  # band k (coarsest first) holds edges[k] <= |q| < edges[k+1]
    if shapes is None:
        shapes = [surface.shape]
        for k in range(nb - 2, -1, -1):
            n = [max(8, 2 ** math.ceil(math.log2(8 * edges[k + 1] * L / (2 * math.pi)))) for L in surface.size]
            shapes.append((min(n[0], surface.shape[0]), min(n[1], surface.shape[1])))
    shapes = list(shapes)
    if len(shapes) != nb:
        raise ValueError(f"shapes has {len(shapes)} entries; give one per band ({nb}, finest first)")
    shapes = [V.pair(f"shapes[{i}]", s, kind=V.integer, lo=2) for i, s in enumerate(shapes)]
    H = np.fft.rfft2(surface.heights - surface.heights.mean())
    bands = []
    for j, k in enumerate(range(nb - 1, -1, -1)):  # finest first
        h = _band_heights(H, surface.shape, surface.size, edges[k], edges[k + 1], shapes[j], f"shapes[{j}]")
        bands.append(Surface(heights=h, size=surface.size, seed=surface.seed,
                             info=dict(surface.info, band=f"[{edges[k]:.6g}, {edges[k + 1]:.6g})")))
    seconds = {}
    t = time.perf_counter()
    laws = [interface_law(bands[0], E_r=E_r, n=band_n)]
    seconds["band0"] = time.perf_counter() - t
    for j in range(1, nb):
        t = time.perf_counter()
        solver = InterfaceContactSolver(bands[j].heights, bands[j].size, E_r=E_r, law=laws[-1], tol=tol,
                                        precondition=precondition)
        if j < nb - 1:
            # the band's own load path over the pressure range of the law below it (law rows are sorted by
            # gap: pressure[-1] is its smallest load, pressure[0] its largest)
            lo, hi = laws[-1].pressure[-1], laws[-1].pressure[0]
            res = _warm_sweep(solver, list(np.geomspace(lo, hi, band_n)))
            laws.append(InterfaceLaw.from_results(res, hrms=float(np.hypot(laws[-1].hrms, bands[j].hrms()))))
        else:
            res = _warm_sweep(solver, xs)
        seconds[f"band{j}"] = time.perf_counter() - t
    return MultibandResult(results=tuple(res), laws=tuple(laws), bands=tuple(bands), seconds=seconds)


# ----------------------------------------------------------------------------- bands of a spectrum, own cells
@dataclass(frozen=True, eq=False)
class SpectrumBandsResult:
    """:func:`multiband_psd_contact`: the coarsest band's results per pressure (``mean_gap``, ``area_fraction``
    of the whole spectrum), the laws (finest first), and per band its q range (1/m), grid and cell (m)."""

    results: tuple
    laws: tuple
    bands: tuple  # dicts: q_lo, q_hi, shape, size, extent, hrms, seconds
    seconds: float


MAX_BAND_POINTS = 2 ** 22  # default cap on a band's grid points (2048^2; a 256-cell band at tripp 10 has 327680)


def spectrum_bands(psd, *, cell=256, points_per_wavelength=8, wavelengths=4, max_points=MAX_BAND_POINTS) -> list:
    """Band edges for :func:`multiband_psd_contact`, finest first: dicts with ``q_lo``, ``q_hi`` (1/m), ``shape``
    (nx, ny) and ``size`` (Lx, Ly) (m), and ``extent`` (kx, ky).  The bands cut the spectrum's radial variable
    (:func:`band_psd`); the coarsest ends at q0 and holds the roll-off.

    Isotropic spectra: each band on a ``cell``^2 grid with ``points_per_wavelength`` points per its shortest
    wavelength and its cell holding ``wavelengths`` of its longest, so q_hi / q_lo = cell /
    (points_per_wavelength * wavelengths) (8 by default).

    Anisotropic spectra (``tripp != 1``), per axis: the band's largest |qx|, |qy| and smallest qx, qy carrying
    power (``SelfAffinePSD._extent`` of the band: q_hi, q_hi, q_lo, q_lo for "angular"; q_hi / sqrt(tripp),
    q_hi sqrt(tripp), q_lo / sqrt(tripp), q_lo sqrt(tripp) for "elliptic") set, along each axis, a cell of
    ``wavelengths`` longest wavelengths times the single-cell route's extent rule (:func:`homog.cell.extent`:
    ceil(max(1, tripp / 2)) along x, ceil(max(1, 1 / (2 tripp))) along y, measured in homog/cell.py: the
    structures of the Tripp construction are ~tripp times longer along x), and ``points_per_wavelength`` points
    per shortest wavelength along that axis.  Along each axis largest / smallest = q_hi / q_lo, so the band
    ratio is the isotropic one and the grid is (kx cell, ky cell): a band costs kx * ky times the isotropic
    band's points (2x at tripp 3 or 1/3, 4x at 8 or 1/8, 5x at 10 or 1/10), the number of bands is unchanged.
    A band of more than ``max_points`` grid points raises ValueError with its numbers."""
    from .cell import extent
    from .psd import SelfAffinePSD

    if not isinstance(psd, SelfAffinePSD):
        raise ValueError(f"psd must be a SelfAffinePSD, got {type(psd).__name__}")
    n = V.integer("cell", cell, lo=16)
    ppw = V.real("points_per_wavelength", points_per_wavelength, lo=4.0)
    m = V.real("wavelengths", wavelengths, lo=1.0)
    cap = V.integer("max_points", max_points, lo=256)
    ratio = n / (ppw * m)
    if not ratio > 1.5:
        raise ValueError(f"cell = {n}, points_per_wavelength = {ppw:g}, wavelengths = {m:g} leave a band ratio "
                         f"q_hi / q_lo = {ratio:.3g}; allowed: > 1.5 (a larger cell or fewer points)")
    kx, ky = extent(psd.tripp)
    shape = (n * kx, n * ky)
    if shape[0] * shape[1] > cap:
        raise ValueError(f"tripp = {psd.tripp:g} needs cells of {kx} x {ky} times the isotropic band's, i.e. shape "
                         f"{shape} = {shape[0] * shape[1]} points per band at cell = {n}; max_points = {cap} "
                         f"(allowed: kx * ky * cell^2 <= max_points: a smaller cell, or a larger max_points)")
    out, q_hi = [], psd.q1
    while True:
        q_lo = q_hi / ratio
        if q_lo <= psd.q0 * (1 + 1e-9):
            q_lo = psd.q0
        _, _, lx, ly = _band_spectrum(psd, q_lo, q_hi)._extent()
        size = (m * kx * 2 * math.pi / lx, m * ky * 2 * math.pi / ly)
        # points per shortest wavelength along each axis: ppw * (largest |q_i|) L_i / 2 pi = ppw m k_i q_hi / q_lo
        # = k_i cell (largest / smallest = q_hi / q_lo along each axis for both constructions)
        out.append(dict(q_lo=q_lo, q_hi=q_hi, shape=shape, size=size, extent=(kx, ky)))
        if q_lo == psd.q0:
            return out
        q_hi = q_lo


def multiband_psd_contact(psd, *, E_r, pressures, cell=256, points_per_wavelength=8, wavelengths=4, seed=0,
                          band_n=30, tol=None, max_points=MAX_BAND_POINTS) -> SpectrumBandsResult:
    """Band-by-band contact of a whole spectrum, each band on its own periodic cell (:func:`spectrum_bands`): the
    finest band drawn from ``band_psd`` on its cell and solved on a hard wall (``band_n`` loads) gives the first
    law; each coarser band, drawn on its own larger cell, is solved against the law below it over ``band_n``
    loads spanning that law's pressures and gives the next; the coarsest band is solved at ``pressures`` (Pa).
    Band k is drawn with seed ``1000 seed + k``, so no two bands share random phases for seeds below 1000.  One
    realization per band: the result carries the sampling of every band (no error bars: run several seeds for
    them).  Anisotropic spectra (``tripp != 1``): the bands cut the radial variable of the construction and each
    band's cell is rectangular, ``extent`` times the isotropic one along each axis (:func:`spectrum_bands`;
    ``max_points`` caps a band's grid)."""
    from .surface import generate_surface

    E_r = V.positive("E_r", E_r)
    xs = _pressures(pressures)
    seed = V.integer("seed", seed, lo=0)
    bands = spectrum_bands(psd, cell=cell, points_per_wavelength=points_per_wavelength, wavelengths=wavelengths,
                           max_points=max_points)
    t0 = time.perf_counter()
    laws, info, res = [], [], None
    for k, b in enumerate(bands):
        t = time.perf_counter()
        bp = _band_spectrum(psd, b["q_lo"], b["q_hi"])
        s = generate_surface(bp, b["shape"], b["size"], seed=1000 * seed + k)  # distinct per band and per seed
        last = k == len(bands) - 1
        if k == 0:
            if last:
                raise ValueError("the spectrum fits one cell: solve it directly (homog.solve_contact)")
            laws.append(interface_law(s, E_r=E_r, n=band_n, tol=None))
        else:
            solver = InterfaceContactSolver(s.heights, s.size, E_r=E_r, law=laws[-1], tol=tol)
            if last:
                res = _warm_sweep(solver, xs)
            else:
                lo, hi = laws[-1].pressure[-1], laws[-1].pressure[0]
                path = _warm_sweep(solver, list(np.geomspace(lo, hi, band_n)))
                laws.append(InterfaceLaw.from_results(path, hrms=float(np.hypot(laws[-1].hrms, s.hrms()))))
        info.append(dict(b, hrms=s.hrms(), seconds=time.perf_counter() - t))
    return SpectrumBandsResult(results=tuple(res), laws=tuple(laws), bands=tuple(info),
                               seconds=time.perf_counter() - t0)
