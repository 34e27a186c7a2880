"""Persson's multiscale contact mechanics for any PSD object (Persson 2001, 2007).

All functions take the angular-averaged spectrum (``psd.angular_average``), so
anisotropic surfaces with the default construction give the same contact
predictions as their isotropic counterpart -- the property the paper's
comparisons rely on.  SI units; E_r is the reduced modulus E/(1 - nu^2).

* ``G(q) = (pi/4) (E_r/p)^2 W(q)``, ``W(q) = int_{q0}^{q} q'^3 C(q') dq'``
* relative contact area at magnification zeta = q/q0: ``P = erf(1 / (2 sqrt G)) = erf(w(q) p / E_r)``
  with ``w(q) = (pi W(q))^(-1/2)``
* mean separation (Persson 2007, with the correction factor gamma_P):
  ``u(p) = sqrt(pi) int_{q0}^{q1} dq q^2 C(q) w(q) F(w(q) p / E_r)``,
  ``F(x0) = int_{x0}^inf (dx/x) [gamma_P + 3 (1 - gamma_P) erf(x)^2] exp(-x^2)``
  (the inner p' integral after the substitution x = w p'/E_r).
"""
from __future__ import annotations

import math

import numba as nb
import numpy as np
from scipy import integrate, special
from scipy.interpolate import PchipInterpolator

from homog import validate as V
from homog.psd import SelfAffinePSD, TabulatedPSD

__all__ = ["PerssonContact"]

_SQRT_PI = math.sqrt(math.pi)


class _Ftable:
    """F(x0) tabulated once on a uniform grid in ln x (for one gamma_P); read by the strip kernel (linear in
    ln x, 40001 nodes: 1e-7 relative), with the exact log tail below and zero above."""

    def __init__(self, gamma_p: float, x_min=1e-12, x_max=7.0, n=40001):
        t = np.linspace(math.log(x_min), math.log(x_max), n)
        x = np.exp(t)
        g = (gamma_p + 3 * (1 - gamma_p) * special.erf(x) ** 2) * np.exp(-x * x)
        # F(t) = int_t^tmax g dt'; tail beyond x_max (exp(-49)) is below round-off
        cum = integrate.cumulative_simpson(g[::-1], dx=t[1] - t[0], initial=0.0)[::-1]
        self.t, self.F = t, cum
        self.gamma_p = gamma_p


@nb.njit(cache=True)
def _strip_kernel(p, E, kmax, We, offs, lnw, pref, t0, dt, Ftab, gp):
    """A_k = P(zeta_k) and V_k = A_k u(zeta_k) at the panel edges, for every pressure.

    We[k] = W(z_k) = int_{q0}^{z_k} q^3 C at the magnification edges z_k.  The separation integral from z_k
    runs over the nodes offs[k]:offs[k+1] of the flat arrays lnw = ln w(q, zeta_k), pref = sqrt(pi) dq q^2 C w (both
    pressure-independent, built once), so a node costs one table lookup: ln(w p_k/E) = lnw + ln(p_k/E).
    Edges k >= kmax are skipped (kmax = 1: u(p) alone, for the inversion p(u)).
    """
    npr = p.size
    K = We.size - 1
    A = np.zeros((npr, K + 1))
    Vv = np.zeros((npr, K + 1))
    nF = Ftab.size
    for r in range(npr):
        for k in range(K + 1):
            a = 1.0 if k == 0 else math.erf(p[r] / (E * math.sqrt(math.pi * We[k])))
            A[r, k] = a
            if k == K or k >= kmax or a <= 0.0:
                continue
            lp = math.log(p[r] / (a * E))
            s = 0.0
            for i in range(offs[k], offs[k + 1]):
                t = lnw[i] + lp
                if t <= t0:
                    f = Ftab[0] + gp * (t0 - t)
                else:
                    x = (t - t0) / dt
                    j = int(x)
                    if j >= nF - 1:
                        continue  # F = 0 beyond the table (x0 > 7)
                    x -= j
                    f = Ftab[j] * (1.0 - x) + Ftab[j + 1] * x
                s += pref[i] * f
            Vv[r, k] = a * s
    return A, Vv


class _Magnification:
    """The separation integral u(zeta) from every magnification edge zeta_k = z_k/q0, by one quadrature.

    Wavenumber panels uniform in ln q at ``ppd`` per decade, split at qr (the kink of C), 8 Gauss nodes each;
    the panel edges are the magnification edges.  From each edge z_k the integral runs over sqrt-mapped nodes
    on the rest of its panel (q = z + span tau^2 absorbs the 1/sqrt(q - z) of w(q, zeta_k)) and the standard
    nodes of the later panels, with W(q) - W(z_k) from per-panel sub-integrals (no cancellation near z_k).
    Also the unresolved roughness h_rms(zeta) at the strip midpoints (``sig``) for the gap distribution.
    """

    def __init__(self, psd, ppd):
        xg, wg = np.polynomial.legendre.leggauss(8)
        tau = 0.5 * (xg + 1)
        # the first panel (= the first magnification strip, see below) is fixed at 1/6 decade whatever ppd, so
        # that refining the quadrature converges to one definite P(u)
        first = min(psd.q0 * 10 ** (1 / 6), psd.qr)
        edges = [psd.q0]
        for a, b in ((first, psd.qr), (psd.qr, psd.q1)):
            if b <= a * (1 + 1e-12):
                continue
            n = max(1, math.ceil(math.log10(b / a) * ppd))
            e = np.exp(np.linspace(math.log(a), math.log(b), n + 1))
            edges.extend(e[:-1])
        edges.append(psd.q1)
        e = np.array(edges)
        K = e.size - 1
        C = psd.angular_average

        def sub_integral(a, b, power):
            """int_a^b q^power C dq by 8-point Gauss in ln q (C smooth inside one panel)."""
            la, lb = np.log(a), np.log(b)
            lq = 0.5 * (lb - la)[..., None] * xg + 0.5 * (lb + la)[..., None]
            q = np.exp(lq)
            return (0.5 * (lb - la)[..., None] * wg * q ** (power + 1) * C(q)).sum(-1)

        lo, hi = e[:-1], e[1:]
        # standard nodes: Gauss in ln q on each panel; W(q) - W(e_j) inside panel j by sub-integrals
        lq = 0.5 * np.log(hi / lo)[:, None] * xg + 0.5 * np.log(hi * lo)[:, None]
        qs = np.exp(lq)
        ws = 0.5 * np.log(hi / lo)[:, None] * wg * qs
        We = np.concatenate([[0.0], np.cumsum(sub_integral(lo, hi, 3))])
        Wrs = sub_integral(np.repeat(lo[:, None], 8, 1), qs, 3)
        Cs = C(qs)
        # unresolved roughness h_rms(zeta)^2 = 2 pi int_{zeta q0}^{q1} q C dq at the strip midpoints (geometric)
        Qe = np.concatenate([[0.0], np.cumsum(sub_integral(lo, hi, 1))])
        self.sig = np.sqrt(np.maximum(2 * math.pi * (Qe[-1] - Qe[:-1] - sub_integral(lo, np.sqrt(lo * hi), 1)), 0.0))
        # Magnification strips = wavenumber panels.  Not finer below the first panel: at zeta - 1 << 1 no
        # roughness is resolved yet, but P(zeta) = erf(p / (E_r sqrt(pi W))) still falls there (W ~ zeta - 1);
        # resolving that fall spreads the strip centres u1 = u(p/A) + h/alpha and broadens the small-load P(u)
        # to variance (1 + 1/alpha^2) h_rms^2 (measured 1.19 h_rms^2 with edges graded down to zeta - 1 = 1e-9),
        # which would break the exact Gaussian limit.  One strip for the first 1/6 decade lumps it: the area
        # that leaves contact there gets its exact mean separation and width h_rms.
        self.zeta = e / psd.q0
        lnw, pref, offs = [], [], [0]
        for k in range(K):
            span = hi[k] - lo[k]
            qm = lo[k] + span * tau ** 2
            wm = 0.5 * wg * 2 * span * tau
            Wk = np.concatenate([sub_integral(np.full(8, lo[k]), qm, 3), (We[k + 1:K, None] + Wrs[k + 1:] - We[k]).ravel()])
            qk = np.concatenate([qm, qs[k + 1:].ravel()])
            wk = np.concatenate([wm, ws[k + 1:].ravel()])
            ck = np.concatenate([C(qm), Cs[k + 1:].ravel()])
            w = 1.0 / np.sqrt(math.pi * Wk)
            lnw.append(np.log(w))
            pref.append(_SQRT_PI * wk * qk ** 2 * ck * w)
            offs.append(offs[-1] + w.size)
        self.W_edges = We
        self.offs = np.array(offs, dtype=np.int64)
        self.lnw = np.concatenate(lnw)
        self.pref = np.concatenate(pref)
        self.K = K



class PerssonContact:
    """Persson contact mechanics of one spectrum and modulus.

    Parameters (keyword-only)
    ----------
    psd : SelfAffinePSD or TabulatedPSD (a measured spectrum)
    E_r : float, Pa            reduced modulus
    gamma_p : float            correction factor of the separation formula (Persson 2007: 0.4-0.45;
                               default 0.45, the value behind docs/theory.md's alpha = 1.74, beta = 0.095)
    panels_per_decade : int    Gauss-Legendre panels per decade of wavenumber (8 nodes each)
    """

    def __init__(self, *, psd, E_r, gamma_p=0.45, panels_per_decade=6):
        if not isinstance(psd, (SelfAffinePSD, TabulatedPSD)):
            raise ValueError(f"psd must be a SelfAffinePSD or a TabulatedPSD, got {type(psd).__name__}")
        self.psd = psd
        self.E_r = V.positive("E_r", E_r)
        self.gamma_p = V.real("gamma_p", gamma_p, lo=0.0, hi=1.0)
        ppd = V.integer("panels_per_decade", panels_per_decade, lo=1)
        self.panels_per_decade = ppd
        self._F = _Ftable(self.gamma_p)
        self._quad = None
        self._inverse = None

    @property
    def quadrature(self) -> "_Magnification":
        """The separation integrals from every magnification edge (built on first use)."""
        if self._quad is None:
            self._quad = _Magnification(self.psd, self.panels_per_decade)
        return self._quad

    def strips(self, pressure, kmax=None):
        """A(zeta_k) = P(zeta_k) and V_k = A u(zeta_k) (m) at the magnification edges, rows = pressures (Pa)."""
        q, F = self.quadrature, self._F
        kmax = q.K + 1 if kmax is None else kmax
        return _strip_kernel(np.ascontiguousarray(pressure, dtype=float), self.E_r, kmax, q.W_edges, q.offs, q.lnw,
                             q.pref, float(F.t[0]), float(F.t[1] - F.t[0]), np.ascontiguousarray(F.F), F.gamma_p)

    # ------------------------------------------------------------------ spectra
    def W(self, q) -> np.ndarray:
        """``int_{q0}^{q} q'^3 C(q') dq'`` (1/m^0... m^4 x 1/m^4 = dimensionless slope^2 / (2 pi))."""
        q = np.asarray(q, dtype=float)
        p = self.psd
        if isinstance(p, TabulatedPSD):
            return p.radial_integral(q, 3)
        if p.anisotropy == "angular" or p.tripp == 1.0:
            H = p.hurst
            qq = np.clip(q, p.q0, p.q1)
            roll = p.C0 * (np.minimum(qq, p.qr) ** 4 - p.q0 ** 4) / 4
            e = 2 - 2 * H
            hi = np.maximum(qq, p.qr)
            if abs(e) < 1e-14:
                tail = p.C0 * p.qr ** 4 * np.log(hi / p.qr)
            else:
                tail = p.C0 * p.qr ** (2 + 2 * H) * (hi ** e - p.qr ** e) / e
            return roll + tail
        # elliptic construction: cumulative quadrature of the numerically angular-averaged spectrum
        lg = np.linspace(math.log(p.q0), math.log(p.q1), 4001)
        qg = np.exp(lg)
        cum = integrate.cumulative_trapezoid(qg ** 4 * p.angular_average(qg), lg, initial=0.0)
        return np.interp(np.log(np.clip(q, p.q0, p.q1)), lg, cum)

    def G(self, q, pressure) -> np.ndarray:
        """Persson's G(q) at nominal pressure ``pressure`` (Pa)."""
        return (math.pi / 4) * (self.E_r / np.asarray(pressure, dtype=float)) ** 2 * self.W(q)

    def area_fraction(self, pressure, q=None) -> np.ndarray:
        """Relative contact area P(q) = erf(w(q) p / E_r) at magnification q (default: q1)."""
        p = np.asarray(pressure, dtype=float)
        q = self.psd.q1 if q is None else q
        W = self.W(q)
        with np.errstate(divide="ignore"):
            w = np.where(W > 0, 1.0 / np.sqrt(math.pi * W), np.inf)
        return special.erf(w * p / self.E_r)

    # ------------------------------------------------------------------ separation
    def mean_separation(self, pressure) -> np.ndarray:
        """Mean interfacial separation u(p) (m) at nominal contact pressures ``pressure`` (Pa), vectorised."""
        p = np.atleast_1d(np.asarray(pressure, dtype=float))
        if np.any(~np.isfinite(p)) or np.any(p <= 0):
            raise ValueError(f"pressure must be finite and > 0 (Pa); got min {np.min(p)!r}")
        return self.strips(p, kmax=1)[1][:, 0]

    def pressure(self, mean_gap) -> np.ndarray:
        """Inverse p_cont(u) (Pa): monotone cubic in log p through a 2000-point table of u(p), 1e-10..1e3 E_r;
        p -> infinity as u -> 0 by extrapolation in log p (never NaN)."""
        u = np.atleast_1d(np.asarray(mean_gap, dtype=float))
        if np.any(~np.isfinite(u)) or np.any(u <= 0):
            raise ValueError(f"mean_gap must be finite and > 0 (m); got min {np.min(u)!r}")
        if self._inverse is None:
            lp = np.linspace(math.log(1e-10 * self.E_r), math.log(1e3 * self.E_r), 2000)
            us = self.mean_separation(np.exp(lp))
            # keep the strictly decreasing part (u underflows to 0 at extreme pressures)
            keep = np.concatenate([[True], np.diff(us) < 0]) & (us > 0)
            keep &= np.minimum.accumulate(np.where(keep, us, np.inf)) == us
            self._inverse = PchipInterpolator(us[keep][::-1], lp[keep][::-1], extrapolate=True)
        return np.exp(self._inverse(u))
