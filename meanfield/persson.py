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

import numpy as np
from scipy import integrate, special
from scipy.interpolate import PchipInterpolator

from homog import _validate as V
from homog.psd import SelfAffinePSD

__all__ = ["PerssonContact"]


class _Ftable:
    """F(x0) tabulated once on a log grid (for one gamma_P); exact log tail below, zero above."""

    def __init__(self, gamma_p: float, x_min=1e-12, x_max=7.0, n=40001):
        t = np.linspace(math.log(x_min), math.log(x_max), n)
        x = np.exp(t)
        g = (gamma_p + 3 * (1 - gamma_p) * special.erf(x) ** 2) * np.exp(-x * x)
        # F(t) = int_t^tmax g dt'; tail beyond x_max (exp(-49)) is below round-off
        cum = integrate.cumulative_simpson(g[::-1], dx=t[1] - t[0], initial=0.0)[::-1]
        self.t, self.F = t, cum
        self.gamma_p = gamma_p
        self._spl = PchipInterpolator(t, cum)

    def __call__(self, x0):
        x0 = np.asarray(x0, dtype=float)
        t = np.log(np.maximum(x0, 1e-300))
        out = np.where(t >= self.t[-1], 0.0, self._spl(np.clip(t, self.t[0], self.t[-1])))
        # below the table erf(x)^2 ~ 4x^2/pi is negligible: F = F(x_min) + gamma_P ln(x_min / x0)
        return np.where(t < self.t[0], self.F[0] + self.gamma_p * (self.t[0] - t), out)


class PerssonContact:
    """Persson contact mechanics of one spectrum and modulus.

    Parameters (keyword-only)
    ----------
    psd : SelfAffinePSD
    E_r : float, Pa            reduced modulus
    gamma_p : float            correction factor of the separation formula (Persson 2007: 0.4-0.45;
                               default 0.45, the value behind THEORY.md's alpha = 1.74, beta = 0.095)
    panels_per_decade : int    Gauss-Legendre panels per decade of wavenumber (8 nodes each)
    """

    def __init__(self, *, psd, E_r, gamma_p=0.45, panels_per_decade=6):
        if not isinstance(psd, SelfAffinePSD):
            raise ValueError(f"psd must be a SelfAffinePSD, got {type(psd).__name__}")
        self.psd = psd
        self.E_r = V.positive("E_r", E_r)
        self.gamma_p = V.real("gamma_p", gamma_p, lo=0.0, hi=1.0)
        ppd = V.integer("panels_per_decade", panels_per_decade, lo=1)
        self.panels_per_decade = ppd
        self._F = _Ftable(self.gamma_p)
        # quadrature in ln q, panels split at qr (kink of C); the first panel carries the integrable
        # 1/sqrt(q - q0) singularity of w(q) and is mapped by q = q0 + (b - q0) tau^2
        xg, wg = np.polynomial.legendre.leggauss(8)
        qs, ws = [], []
        for a, b in ((psd.q0, psd.qr), (psd.qr, psd.q1)):
            if b <= a:
                continue
            la, lb = math.log(a), math.log(b)
            npan = max(1, math.ceil((lb - la) / math.log(10) * ppd))
            edges = np.linspace(la, lb, npan + 1)
            for k, (e0, e1) in enumerate(zip(edges[:-1], edges[1:])):
                if a == psd.q0 and k == 0:
                    tau = 0.5 * (xg + 1)
                    span = math.exp(e1) - psd.q0
                    qs.append(psd.q0 + span * tau ** 2)
                    ws.append(0.5 * wg * 2 * span * tau)
                else:
                    lq = 0.5 * (e1 - e0) * xg + 0.5 * (e1 + e0)
                    qs.append(np.exp(lq))
                    ws.append(0.5 * (e1 - e0) * wg * np.exp(lq))
        self._q = np.concatenate(qs)
        self._wq = np.concatenate(ws)
        self._C = psd.angular_average(self._q)
        self._W = self.W(self._q)
        with np.errstate(divide="ignore"):
            self._w = np.where(self._W > 0, 1.0 / np.sqrt(math.pi * self._W), np.inf)

    # ------------------------------------------------------------------ spectra
    def W(self, q) -> np.ndarray:
        """``int_{q0}^{q} q'^3 C(q') dq'`` (1/m^0... m^4 x 1/m^4 = dimensionless slope^2 / (2 pi))."""
        q = np.asarray(q, dtype=float)
        p = self.psd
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
            raise ValueError("pressure must be finite and > 0 (Pa)")
        x0 = self._w[None, :] * p[:, None] / self.E_r
        integrand = self._q ** 2 * self._C * np.where(np.isfinite(self._w), self._w, 0.0) * self._F(x0)
        return math.sqrt(math.pi) * integrand @ self._wq

    def pressure(self, mean_gap, *, p_range=(1e-12, 1e3)) -> np.ndarray:
        """Inverse p_cont(u) (Pa) by monotone interpolation of log p on a fine log-pressure table;
        p -> infinity as u -> 0 is represented by extrapolation in log p (never NaN)."""
        u = np.atleast_1d(np.asarray(mean_gap, dtype=float))
        if np.any(~np.isfinite(u)) or np.any(u <= 0):
            raise ValueError("mean_gap must be finite and > 0 (m)")
        lp = np.linspace(math.log(p_range[0] * self.E_r), math.log(p_range[1] * self.E_r), 600)
        us = self.mean_separation(np.exp(lp))
        # keep the strictly decreasing part (u underflows to 0 at extreme pressures)
        keep = np.concatenate([[True], np.diff(us) < 0]) & (us > 0)
        keep &= np.minimum.accumulate(np.where(keep, us, np.inf)) == us
        f = PchipInterpolator(us[keep][::-1], lp[keep][::-1], extrapolate=True)
        return np.exp(f(u))
