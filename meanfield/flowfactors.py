"""Analytic flow and shear-stress factors of Persson's mean-field lubrication theory.

Input: the gap distribution P(u) of :mod:`meanfield.gaps` (contact delta + fluid bins).

Effective-medium theory (Bruggeman; Persson & Scaraggi 2011, Persson 2010, Persson 2020 for the
anisotropic form).  Each patch of gap u is an elliptical inclusion of conductance k = u^3 in a host
of conductances (K_x, K_y); the ellipse axes follow the correlation lengths (xi_x / xi_y = gamma),
so in the host's isotropic (stretched) frame its depolarisation factor along x is

    n_x = 1 / (1 + gamma sqrt(K_y / K_x)),   n_y = 1 - n_x,

and self-consistency <(k - K_i) / (K_i + n_i (k - K_i))> = 0 gives two coupled equations.  With
phi_p,ii = K_i / u^3 this
  * reproduces the exact O(s^2) asymptote phi_p = 1 + 3 (1 - 3D) s^2 with D = 1/(1+gamma),
  * is exact for transverse (n_x = 1: harmonic mean) and longitudinal (n_x = 0: arithmetic mean) ridges,
  * percolates at a contact fraction of exactly 1/2 in both directions (the one-equation form with a
    fixed n = D would percolate at gamma/(1+gamma) along x: docs/theory.md, §Effective medium).

The same inclusion picture gives the pressure gradient inside each patch, g = G K/(K + n (k - K)), and
for the shear-driven problem (a patch carries the Couette source u v/2) the host's Couette gap

    u_e = <u / (K + n (k - K))> / <1 / (K + n (k - K))>  = u phi_fp   (reciprocity, exact in the EMT),
    <u dp/dx>_shear = 6 eta v n <u (u - u_e) / (K + n (k - K))>.

Hence (case A, x = sliding direction; our derivation, checked against the stripe closed forms):
    phi_fp = <u K/(K + n (k - K))> / u_mean,        phi_s = (u_mean / h_rms) (phi_fp - 1),
    phi_fs = 3 n u_mean <u (u - u_e)/(K + n (k - K))> (u_mean-scaled),
and below percolation (K = 0) phi_fs = 3 u_mean <1/u>, the paper's eq 16 regime, and phi_s = -u_mean/h_rms.

The paper itself uses eq 15 for phi_f and the interpolations eqs 19, 20 for phi_fs and phi_fp
(``shear="paper"``, the default of :func:`persson_table`); ``shear="emt"`` takes the effective-medium
forms above, which satisfy the reciprocity phi_s = (u/h)(phi_fp - 1) that the numerical cell problems
obey to round-off.  Case B (roughness on the sliding body): phi_s -> -phi_s and phi_fs -> -phi_fs
(paper eq 8 and Appendix eqs A3, A4); phi_p, phi_f, phi_fp unchanged.
"""
from __future__ import annotations

import math
import reprlib
import time

import numba as nb
import numpy as np
from scipy import optimize

from homog import defaults
from homog import validate as V
from homog.errors import NoConvergence
from homog.factors import FactorTable
from homog.psd import SelfAffinePSD, TabulatedPSD

from .gaps import GapModel
from .persson import PerssonContact

__all__ = ["effective_medium", "persson_table", "PerssonFactors"]


# ---------------------------------------------------------------------- effective medium kernels
@nb.njit(cache=True)
def _solve_K(k, m, c, over, n, K0):
    """Root K > 0 of  sum m (k - K)/((1-n) K + n k) + over/n - c/(1-n) = 0  (decreasing in K).

    Safeguarded Newton in ln K.  Returns (K, iterations); K = 0 when c >= 1 - n (no root)."""
    if c >= 1.0 - n:
        return 0.0, 0
    lo, hi = -745.0, 745.0
    s = math.log(K0) if K0 > 0 else 0.0
    for it in range(300):
        K = math.exp(s)
        h = over / n - c / (1.0 - n)
        scale = over / n + c / (1.0 - n)
        dh = 0.0
        for i in range(k.size):
            d = (1.0 - n) * K + n * k[i]
            t = m[i] * (k[i] - K) / d
            h += t
            scale += abs(t)
            dh -= m[i] * k[i] * K / (d * d)
        # the residual is known to round-off only: stop there (Newton steps below it are noise)
        if abs(h) <= 1e-14 * scale:
            return K, it + 1
        if h > 0:
            lo = s
        else:
            hi = s
        step = -h / dh if dh < 0 else 0.0
        sn = s + step
        if not (lo < sn < hi) or step == 0.0:
            sn = 0.5 * (lo + hi)
        if abs(sn - s) < 1e-13 or hi - lo < 1e-13:
            return math.exp(sn), it + 1
        s = sn
    return -1.0, 300


@nb.njit(cache=True)
def _emt_row(k, m, c, over, gamma):
    """(K_x, K_y, n_x, iterations) of the two-equation anisotropic Bruggeman medium; K in units of u_mean^3."""
    if c >= 0.5:
        return 0.0, 0.0, 1.0 / (1.0 + gamma), 0
    if gamma == 1.0:
        K, it = _solve_K(k, m, c, over, 0.5, 1.0)
        return K, K, 0.5, it
    # outer root in n on (c, 1 - c): g(n) = n - 1/(1 + gamma sqrt(K_y/K_x)) rises from c - 1 to 1 - c.
    # Illinois steps, with a bisection whenever the bracket fails to halve in two steps; converged when g
    # vanishes to round-off or the bracket is small relative to the distance to the nearer end (n -> 0 or 1
    # for extreme gamma, where 1 - n ~ gamma carries the physics)
    a, b = c, 1.0 - c
    ga, gb = c - 1.0, 1.0 - c
    n = min(max(1.0 / (1.0 + gamma), a + 0.5 * (b - a) * 1e-6), b - 0.5 * (b - a) * 1e-6)
    Kx, Ky = 1.0, 1.0
    its = 0
    side = 0
    width = b - a
    for it in range(400):
        Kx, i1 = _solve_K(k, m, c, over, n, Kx if Kx > 0 else 1.0)
        Ky, i2 = _solve_K(k, m, c, over, 1.0 - n, Ky if Ky > 0 else 1.0)
        its += i1 + i2
        if Kx < 0 or Ky < 0:
            return -1.0, -1.0, n, its
        if Kx == 0.0:
            g = 1.0 - c
        elif Ky == 0.0:
            g = c - 1.0
        else:
            g = n - 1.0 / (1.0 + gamma * math.sqrt(Ky / Kx))
        if abs(g) < 1e-15 * max(n, 1e-300):
            return Kx, Ky, n, its
        if g > 0:
            b, gb = n, g
            if side == 1:
                ga *= 0.5
            side = 1
        else:
            a, ga = n, g
            if side == -1:
                gb *= 0.5
            side = -1
        if b - a <= 1e-14 * min(a + b, 2.0 - a - b):
            return Kx, Ky, n, its
        if it % 2 == 1:
            if b - a > 0.5 * width:
                n = 0.5 * (a + b)
                width = b - a
                continue
            width = b - a
        n = (a * gb - b * ga) / (gb - ga)  # Illinois (regula falsi with halving)
        if not (a < n < b):
            n = 0.5 * (a + b)
    return -1.0, -1.0, n, its


@nb.njit(cache=True)
def _emt_kernel(edges, mass, contact, over, ubar, gamma):
    """Per row: K_x, K_y, n_x, phi_fp, u_e/u, phi_fs (all EMT, x-direction), <1/u> (1/m), iterations."""
    npr = mass.shape[0]
    out = np.empty((npr, 8))
    for r in range(npr):
        e = edges[r]
        nbin = mass.shape[1]
        ut = np.empty(nbin)
        for i in range(nbin):
            ut[i] = math.sqrt(e[i] * e[i + 1]) / ubar[r]
        k = ut ** 3
        m = mass[r]
        Kx, Ky, n, its = _emt_row(k, m, contact[r], over[r], gamma)
        inv = 0.0
        for i in range(nbin):
            inv += m[i] / ut[i]
        if Kx < 0:
            out[r, :] = np.nan
            out[r, 7] = its
            continue
        if Kx > 0:
            fp = 0.0
            num = 0.0
            den = contact[r] / ((1.0 - n) * Kx)
            for i in range(nbin):
                d = (1.0 - n) * Kx + n * k[i]
                fp += m[i] * ut[i] * Kx / d
                num += m[i] * ut[i] / d
                den += m[i] / d
            ue = num / den
            fs = 0.0
            for i in range(nbin):
                fs += m[i] * ut[i] * (ut[i] - ue) / ((1.0 - n) * Kx + n * k[i])
            fs *= 3.0 * n
        else:
            fp, ue = 0.0, 0.0
            fs = 3.0 * inv
        out[r, 0] = Kx
        out[r, 1] = Ky
        out[r, 2] = n
        out[r, 3] = fp
        out[r, 4] = ue
        out[r, 5] = fs
        out[r, 6] = inv / ubar[r]
        out[r, 7] = its
    return out


def effective_medium(gaps, mass, *, contact, tripp=1.0, overflow=0.0):
    """Anisotropic Bruggeman medium of a discrete gap distribution (for tests and custom P(u)).

    Parameters
    ----------
    gaps : (n,) array, m > 0     fluid gap values;  mass : (n,) their probabilities
    contact : float              probability of zero gap (impermeable);  overflow : probability of u = infinity
    tripp : float                gamma = xi_x / xi_y of the inclusions

    Returns dict: phi_p_xx, phi_p_yy, n_x, phi_fp, couette (u_e / u_mean), phi_fs, mean_gap (m).
    The probabilities must sum to 1 (to 1e-12).
    """
    u = np.atleast_1d(np.asarray(gaps, dtype=float))
    m = np.atleast_1d(np.asarray(mass, dtype=float))
    if u.shape != m.shape or np.any(u <= 0) or np.any(m < 0):
        raise ValueError("gaps (> 0, m) and mass (>= 0) must be arrays of one shape")
    c = V.real("contact", contact, lo=0.0, hi=1.0)
    o = V.real("overflow", overflow, lo=0.0, hi=1.0)
    tot = m.sum() + c + o
    if abs(tot - 1) > 1e-12:
        raise ValueError(f"probabilities sum to {tot!r}; allowed: 1 (to 1e-12)")
    ubar = float(m @ u)
    # pseudo-edges whose geometric means are the gap values
    edges = np.empty((1, u.size + 1))
    edges[0, 0] = u[0]
    for i in range(u.size):
        edges[0, i + 1] = u[i] ** 2 / edges[0, i]
    o_ = _emt_kernel(edges, m[None, :], np.array([c]), np.array([o]), np.array([ubar]),
                     V.positive("tripp", tripp))[0]
    return dict(phi_p_xx=o_[0], phi_p_yy=o_[1], n_x=o_[2], phi_fp=o_[3], couette=o_[4], phi_fs=o_[5],
                mean_gap=ubar)


# ---------------------------------------------------------------------- the factor table
class PerssonFactors:
    """Persson mean-field factors of one spectrum and modulus, vectorised over separation.

    Parameters (keyword-only)
    ----------
    psd : SelfAffinePSD;  E_r : float, Pa
    gap_cutoff : float, m      the regularisation of the rim (docs/rim.md): gaps below it count as contact,
                               impermeable and left out of <1/u> -- the same parameter with the same meaning
                               as in :func:`homog.reynolds.cell_factors` (default homog.defaults: 1e-3 h_rms)
    gamma_p : float            correction factor of Persson's separation formula (default 0.45)
    panels_per_decade, bins_per_decade : quadrature of the wavenumber / magnification and separation
                               integrals (:class:`meanfield.gaps.GapModel`)
    """

    def __init__(self, *, psd, E_r, gap_cutoff=None, gamma_p=0.45, panels_per_decade=12, bins_per_decade=30):
        if not isinstance(psd, (SelfAffinePSD, TabulatedPSD)):
            raise ValueError(f"psd must be a SelfAffinePSD or a TabulatedPSD, got {type(psd).__name__}")
        self.psd = psd
        self.contact = PerssonContact(psd=psd, E_r=E_r, gamma_p=gamma_p, panels_per_decade=panels_per_decade)
        self.gaps = GapModel(contact=self.contact, gap_cutoff=gap_cutoff, bins_per_decade=bins_per_decade)
        self.D = psd.D
        # the Tripp number the inclusions carry: from D of the actual spectrum (docs/theory.md, §Anisotropy), not the nominal one
        self.tripp = 1.0 / self.D - 1.0
        self._uc = None

    @property
    def percolation_gap(self) -> float:
        """u_c (m): the mean separation at which the effective medium stops conducting (impermeable
        fraction A1/A0 + P(u < cutoff) = 1/2).  Used by eqs 19, 20."""
        if self._uc is None:
            def excess(lp):
                _, c, below, _, _, _ = self.gaps.moments([math.exp(lp)])
                return float(c[0] + below[0]) - 0.5
            E = self.contact.E_r
            lo, hi = math.log(1e-8 * E), math.log(1e3 * E)
            if excess(hi) < 0:
                raise ValueError(f"the contact never reaches half the area below p = 1e3 E_r for {self.psd!r}")
            lp = optimize.brentq(excess, lo, hi, xtol=1e-13, rtol=1e-13)
            self._uc = float(self.contact.mean_separation(math.exp(lp))[0])
        return self._uc

    def at_pressures(self, pressure) -> dict:
        """All factors at nominal contact pressures (Pa): a dict of arrays (see :func:`persson_table`)."""
        p = np.atleast_1d(np.asarray(pressure, dtype=float))
        ubar, c, below, edges, mass, over = self.gaps.moments(p)
        out = _emt_kernel(edges, mass, c + below, over, ubar, self.tripp)
        bad = ~np.isfinite(out[:, 0])
        if np.any(bad):
            i = int(np.argmax(bad))
            raise NoConvergence(f"effective-medium equations at p = {p[i]:.4g} Pa did not converge",
                                residual=float("nan"), iterations=int(out[i, 7]))
        h = self.psd.hrms
        return dict(p_cont=p, mean_gap=ubar, area_fraction=c, impermeable=c + below, overflow=over,
                    phi_p_xx=out[:, 0], phi_p_yy=out[:, 1], n_x=out[:, 2], phi_fp_emt=out[:, 3],
                    couette=out[:, 4], phi_fs_emt=out[:, 5], inv_gap=out[:, 6],
                    phi_f=out[:, 6] * ubar, phi_s_emt=(ubar / h) * (out[:, 3] - 1.0))

    def cutoff_factors(self, f, ucs, *, shear, percolation_gap):
        """phi_f, phi_fs (case A sign) and area_fraction at further cutoffs ``ucs`` (m), rows x cutoffs, for the
        rows of ``f = self.at_pressures(p)``: the flow (the effective medium K, n, u_e and the percolation gap of
        eqs 19, 20) stays the one at this model's own cutoff, as in the numerical cell problems
        (homog.reynolds.cell_factors, ``gap_cutoffs``); what changes with u_c is the average over u > u_c:
        phi_f = u_mean <1/u>_{u > u_c}, area_fraction = A1/A0 + P(0 < u < u_c) (the area carrying tau1, as on
        the numerical side), phi_fs by eq 19 with that phi_f (``shear="paper"``) or the effective-medium sum
        over the bins above u_c (``"emt"``; 3 phi_f below percolation)."""
        p, ubar = f["p_cont"], f["mean_gap"]
        h2, D = self.psd.hrms ** 2, self.D
        out = dict(phi_f=[], phi_fs=[], area_fraction=[])
        for uc in ucs:
            gm = GapModel(contact=self.contact, gap_cutoff=uc, bins_per_decade=self.gaps.bins_per_decade,
                          tail=self.gaps.tail)
            _, c, below, edges, mass, _ = gm.moments(p)
            ut = np.sqrt(edges[:, :-1] * edges[:, 1:]) / ubar[:, None]
            phi_f = (mass / ut).sum(axis=1)
            if shear == "paper":
                above = ubar > percolation_gap
                fs = 3 * ubar / (ubar / phi_f + np.where(above, (ubar - percolation_gap) * ubar ** 2 / (h2 * D), 0.0))
            else:
                K, n, ue = f["phi_p_xx"][:, None], f["n_x"][:, None], f["couette"][:, None]
                with np.errstate(divide="ignore", invalid="ignore"):
                    t = (mass * ut * (ut - ue) / ((1.0 - n) * K + n * ut ** 3)).sum(axis=1)
                fs = np.where(f["phi_p_xx"] > 0, 3.0 * f["n_x"] * t, 3.0 * phi_f)
            out["phi_f"].append(phi_f)
            out["phi_fs"].append(fs)
            out["area_fraction"].append(c + below)
        return {k: np.stack(v, axis=-1) for k, v in out.items()}

    def table(self, separations, *, case="A", shear="paper", gap_cutoffs=None) -> FactorTable:
        """:class:`homog.factors.FactorTable` at mean separations (m).

        gap_cutoffs : the cutoff grid (m) on which phi_f, phi_fs and area_fraction are also stored
        (``table.cutoffs``, :meth:`cutoff_factors`), for ``table.interpolate(u, gap_cutoff=u_c)``; the same
        argument as :func:`homog.factor_table`'s: None gives :func:`homog.defaults.cutoff_grid` (1e-4 ... 1e-1
        h_rms, half a decade apart, plus this model's own cutoff), ``()`` none."""
        V.choice("case", case, ("A", "B"))
        V.choice("shear", shear, ("paper", "emt"))
        try:
            u = np.atleast_1d(np.asarray(separations, dtype=float))
        except (TypeError, ValueError):
            u = np.empty((0,))
        if u.ndim != 1 or u.size == 0 or np.any(~np.isfinite(u)) or np.any(u <= 0):
            raise ValueError(f"separations = {reprlib.repr(separations)}: must be a non-empty 1-D array of finite gaps > 0 (m)")
        t0 = time.perf_counter()
        p = self.gaps.pressure(u)
        if not np.all(p > 0):  # exp of the inverse underflows: the separation is beyond any contact
            i = int(np.argmax(~(p > 0)))
            raise ValueError(f"separations[{i}] = {float(u[i])!r} m is beyond the contact: p_cont(u) underflows to "
                             f"0 there (h_rms = {self.psd.hrms!r} m; allowed: gaps where p_cont > 0)")
        f = self.at_pressures(p)
        ubar = f["mean_gap"]
        h2 = self.psd.hrms ** 2
        D = self.D
        if shear == "paper":
            uc = self.percolation_gap
            above = ubar > uc
            # eq 19 with <u^-1>^-1 = u_mean / phi_f; eq 20
            phi_fs = 3 * ubar / (ubar / f["phi_f"] + np.where(above, (ubar - uc) * ubar ** 2 / (h2 * D), 0.0))
            phi_fp = np.where(above, ubar * (ubar - uc) / (ubar ** 2 + 3 * h2 * D), 0.0)
        else:
            uc = float("nan")
            phi_fs, phi_fp = f["phi_fs_emt"], f["phi_fp_emt"]
        sign = 1.0 if case == "A" else -1.0
        cols = dict(p_cont=f["p_cont"], area_fraction=f["area_fraction"], phi_s=sign * f["phi_s_emt"],
                    phi_f=f["phi_f"], phi_fs=sign * phi_fs, phi_fp=phi_fp, phi_p_xx=f["phi_p_xx"],
                    phi_p_yy=f["phi_p_yy"], phi_p_xy=np.zeros_like(ubar),
                    perc_x=(f["phi_p_xx"] > 0).astype(float), perc_y=(f["phi_p_yy"] > 0).astype(float),
                    impermeable=f["impermeable"], n_x=f["n_x"])
        errs = {k: np.zeros_like(ubar) for k in cols}
        own = self.gaps.gap_cutoff
        if gap_cutoffs is None:
            grid = defaults.cutoff_grid(self.psd.hrms, own)
        elif np.ndim(gap_cutoffs) == 1 and len(gap_cutoffs) == 0:
            grid = None
        else:
            grid = np.unique([V.positive(f"gap_cutoffs[{i}]", c)
                              for i, c in enumerate(V.sequence("gap_cutoffs", gap_cutoffs))] + [own])
        cutoffs = {}
        if grid is not None:
            # the grid's cutoffs stay below h_rms, as GapModel's own must
            grid = grid[grid < self.psd.hrms]
            uperc = self.percolation_gap if shear == "paper" else float("nan")
            cutoffs = dict(gap_cutoff=grid, **self.cutoff_factors(f, grid, shear=shear, percolation_gap=uperc))
            cutoffs["phi_fs"] = sign * cutoffs["phi_fs"]
            cutoffs["contact_fraction"] = np.asarray(f["area_fraction"], float).copy()  # A1/A0: u = 0
            for k in ("phi_f", "phi_fs", "area_fraction"):
                cutoffs[k + "_err"] = np.zeros_like(cutoffs[k])
        params = dict(kind="persson", psd=self.psd.parameters(), E_r=self.contact.E_r,
                      gamma_p=self.contact.gamma_p, gap_cutoff=self.gaps.gap_cutoff, shear=shear, case=case,
                      percolation_gap=uc, panels_per_decade=self.contact.panels_per_decade,
                      bins_per_decade=self.gaps.bins_per_decade, seconds=time.perf_counter() - t0, inputs=u.tolist(),
                      gap_cutoffs=None if grid is None else [float(c) for c in grid])
        return FactorTable(mean_gap=ubar, hrms=self.psd.hrms, columns=cols, errors=errs, D=D, case=case,
                           params=params, cutoffs=cutoffs)


def persson_table(psd, *, E_r, separations, case="A", shear="paper", gap_cutoff=None, gamma_p=0.45,
                  panels_per_decade=12, bins_per_decade=30, gap_cutoffs=None) -> FactorTable:
    """Analytic (Persson) factor table of a PSD at mean separations (m), same type as
    :func:`homog.factor_table`.

    Columns: p_cont (Pa), area_fraction (A1/A0), phi_p_xx / phi_p_yy (Bruggeman effective medium with
    the Tripp number of the spectrum), phi_s (effective medium, case A sign convention of eq 5; case B
    flips it), phi_f (eq 15 with <1/u> from P(u)), phi_fs and phi_fp (eqs 19, 20 for ``shear="paper"``,
    the effective-medium forms for ``shear="emt"``), perc_x / perc_y, impermeable (contact + u < cutoff).
    ``gap_cutoffs``: the cutoff grid of ``table.cutoffs`` (:meth:`PerssonFactors.table`).
    """
    return PerssonFactors(psd=psd, E_r=E_r, gap_cutoff=gap_cutoff, gamma_p=gamma_p,
                          panels_per_decade=panels_per_decade,
                          bins_per_decade=bins_per_decade).table(separations, case=case, shear=shear,
                                                         gap_cutoffs=gap_cutoffs)
