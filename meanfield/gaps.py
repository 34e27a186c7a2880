"""Distribution of interfacial separations P(u) in Persson's theory, and its moments.

The picture (Almqvist, Campana, Prodanov & Persson 2011, JMPS 59:2355; Persson 2010):
as the magnification zeta = q/q0 grows, area leaves contact.  The strip that leaves between
zeta and zeta + dzeta (area -A'(zeta) dzeta) has a mean separation

    u1(zeta) = d[A(zeta) u(zeta)] / dA = u(zeta) + u'(zeta) A(zeta) / A'(zeta)

(``u(zeta)`` = mean separation of the surface that still *appears* in contact at zeta, at the
local pressure p / P(zeta)), and a spread given by the roughness not yet resolved,
``h_rms(zeta)^2 = 2 pi int_{zeta q0}^{q1} q C(q) dq``.  Mirroring each Gaussian at u = 0 keeps
P(u) on u >= 0 and normalised:

    P(u) = int dzeta (-A'(zeta)) [N(u - u1, h_rms(zeta)) + N(u + u1, h_rms(zeta))] + (A1/A0) delta(u).

Discretisation (why it is built this way): the zeta grid is the edge set of the wavenumber
quadrature panels, so ``u(zeta_k)`` is a sum over the panels beyond zeta_k.  Strip k between two
edges carries the *exact* area ``A_k - A_{k+1}`` and the *exact* volume ``V_k - V_{k+1}``
(V = A u), so the mean of P(u) equals u(p) up to the mirror term -- no numerical differentiation.
Each strip's mirrored Gaussian is integrated exactly over u bins (differences of erf), so narrow
strips at high magnification never fall between grid points.  Bins are geometric from the gap
cutoff up to h_rms (where the rim of the contacts lives and 1/u matters) and linear beyond.

Separations below ``gap_cutoff`` count as contact (impermeable, excluded from <1/u>), exactly as
in the numerical cell problems (:func:`homog.reynolds.cell_factors`): <1/u> diverges
logarithmically at u -> 0 for any P(0) > 0, so the cutoff is part of the definition of phi_f.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numba as nb
import numpy as np
from scipy.interpolate import PchipInterpolator

from homog import _validate as V

from .persson import PerssonContact

__all__ = ["GapModel", "GapDistribution"]

_SQRT_PI = math.sqrt(math.pi)


@dataclass(frozen=True, eq=False)
class GapDistribution:
    """P(u) at one nominal pressure.

    Attributes
    ----------
    pressure : float, Pa            nominal contact pressure
    mean_gap : float, m             u(p) from Persson's separation formula
    contact_fraction : float        A1/A0, the weight of delta(u) (contact at the highest magnification)
    below_cutoff : float            probability of 0 < u < gap_cutoff (counted as contact by the factors)
    overflow : float                probability above the last edge (strips of vanishing area far out)
    edges : (n+1,) ndarray, m       bin edges, from gap_cutoff up
    mass : (n,) ndarray             probability in each bin (sums with the two above to 1 - tail < 1e-12)
    gap_cutoff : float, m
    """

    pressure: float
    mean_gap: float
    contact_fraction: float
    below_cutoff: float
    overflow: float
    edges: np.ndarray
    mass: np.ndarray
    gap_cutoff: float

    @property
    def centers(self) -> np.ndarray:
        """Bin centres (m): geometric in the geometric part, arithmetic beyond (error O(bin width^2))."""
        e = self.edges
        return np.sqrt(e[:-1] * e[1:])

    def density(self) -> tuple:
        """(u, P(u)) with P in 1/m, the continuous part only."""
        return self.centers, self.mass / np.diff(self.edges)

    def mean(self) -> float:
        """<u> over the continuous part (m); equals ``mean_gap`` up to the mirror term and the cutoff."""
        return float(self.mass @ self.centers)

    def mean_inverse(self) -> float:
        """<1/u> (1/m) over the fluid with u >= gap_cutoff (contact contributes nothing)."""
        return float(self.mass @ (1.0 / self.centers))


# ---------------------------------------------------------------------- numba kernels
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


@nb.njit(cache=True, inline="always")
def _ncdf(z):
    return 0.5 * math.erfc(-z / math.sqrt(2.0))


@nb.njit(cache=True)
def _bin_kernel(A, Vv, sig, edges):
    """Bin masses of the mirrored strip Gaussians; edges[r] are row r's bin edges (cutoff first).

    Returns mass (rows x bins), below (mass in 0 < u < cutoff) and overflow (mass above the last edge).
    """
    npr, K1 = A.shape
    K = K1 - 1
    nb_ = edges.shape[1] - 1
    mass = np.zeros((npr, nb_))
    below = np.zeros(npr)
    overflow = np.zeros(npr)
    u1s = np.zeros(K)
    for r in range(npr):
        for k in range(K):
            m = A[r, k] - A[r, k + 1]
            u1s[k] = (Vv[r, k] - Vv[r, k + 1]) / m if m > 0.0 else 0.0
        for k in range(K):
            m = A[r, k] - A[r, k + 1]
            if m <= 0.0:
                continue
            u1 = u1s[k]
            s = sig[k]
            if s <= 0.0:
                s = 1e-300
            # mirrored Gaussian: Prob(u < x) for x >= 0 is Phi((x-u1)/s) - Phi((-x-u1)/s); it is 0 below
            # u1 - 9 s and 1 above u1 + 9 s to 1e-19, so only the edges in between are evaluated
            e = edges[r]
            mirror = u1 < 9.0 * s  # else Phi((-x - u1)/s) < 1e-19 for every x >= 0
            prev = _ncdf((e[0] - u1) / s)
            if mirror:
                prev -= _ncdf((-e[0] - u1) / s)
            below[r] += m * prev
            start = max(np.searchsorted(e, u1 - 9.0 * s) - 1, 0)
            stop = min(np.searchsorted(e, u1 + 9.0 * s), nb_)
            for i in range(start, stop):
                nxt = _ncdf((e[i + 1] - u1) / s)
                if mirror:
                    nxt -= _ncdf((-e[i + 1] - u1) / s)
                mass[r, i] += m * (nxt - prev)
                prev = nxt
            if stop < nb_:
                mass[r, stop] += m * (1.0 - prev)
            else:
                overflow[r] += m * (1.0 - prev)
    return mass, below, overflow


class GapModel:
    """Gap distribution of Persson's theory for one spectrum and modulus, vectorised over pressure.

    Parameters (keyword-only)
    ----------
    contact : PerssonContact       spectrum, modulus, gamma_P and quadrature panels
    gap_cutoff : float, m          separations below it count as contact (default 1e-3 h_rms, as in the
                                   numerical cell problems)
    bins_per_decade : int          geometric bins per decade between gap_cutoff and h_rms; the linear bins
                                   beyond have the same width as the last geometric one
    tail : float                   bins reach u(p) + tail * h_rms (Gaussian mass beyond: < 1e-23 at 10)
    """

    def __init__(self, *, contact: PerssonContact, gap_cutoff=None, bins_per_decade=60, tail=10.0):
        if not isinstance(contact, PerssonContact):
            raise ValueError(f"contact must be a PerssonContact, got {type(contact).__name__}")
        self.contact = contact
        psd = contact.psd
        self.hrms = psd.hrms
        self.gap_cutoff = 1e-3 * self.hrms if gap_cutoff is None else V.positive("gap_cutoff", gap_cutoff)
        if self.gap_cutoff >= self.hrms:
            raise ValueError(f"gap_cutoff = {self.gap_cutoff!r} must be below h_rms = {self.hrms:.4g} m")
        self.bins_per_decade = V.integer("bins_per_decade", bins_per_decade, lo=4)
        self.tail = V.real("tail", tail, lo=4.0)
        self.nodes = 8  # Gauss-Legendre nodes per wavenumber panel (as PerssonContact)
        self._inverse = None
        self._build_panels(psd, contact.panels_per_decade)

    # ------------------------------------------------------------------ quadrature
    def _build_panels(self, psd, ppd):
        xg, wg = np.polynomial.legendre.leggauss(self.nodes)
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
        # standard nodes: Gauss in ln q on each panel
        lq = 0.5 * np.log(hi / lo)[:, None] * xg + 0.5 * np.log(hi * lo)[:, None]
        qs = np.exp(lq)
        ws = 0.5 * np.log(hi / lo)[:, None] * wg * qs
        panelW = sub_integral(lo, hi, 3)
        We = np.concatenate([[0.0], np.cumsum(panelW)])
        Wrs = sub_integral(np.repeat(lo[:, None], xg.size, 1), qs, 3)
        Cs = C(qs)
        panelQ = sub_integral(lo, hi, 1)
        Qe = np.concatenate([[0.0], np.cumsum(panelQ)])  # int_{q0}^{e_j} q C dq
        # magnification strips = wavenumber panels (uniform in ln zeta).  Not finer below the first panel: at
        # zeta - 1 << 1 no roughness is resolved yet, but P(zeta) = erf(p / (E_r sqrt(pi W))) still falls there
        # (W ~ zeta - 1); resolving that fall spreads the strip centres u1 = u(p/A) + h/alpha and broadens the
        # small-load P(u) to variance (1 + 1/alpha^2) h_rms^2 (measured 1.19 h_rms^2 with edges graded down to
        # zeta - 1 = 1e-9), which would break the exact Gaussian limit.  One strip for the first 1/6 decade
        # lumps it: the area that leaves contact there gets its exact mean separation and width h_rms.
        z = np.array(e, dtype=float)
        z[-1] = e[-1]
        Kz = z.size - 1
        pan = np.clip(np.searchsorted(e, z, side="right") - 1, 0, K - 1)  # panel holding each edge
        Wz = We[pan] + sub_integral(e[pan], z, 3)
        Wz[0] = 0.0
        Wz[-1] = We[-1]
        # unresolved roughness h_rms(zeta)^2 = 2 pi int_{zeta q0}^{q1} q C dq at strip midpoints (geometric)
        zl, zh = z[:-1], z[1:]
        zm = np.sqrt(zl * zh)
        pm = pan[:-1]
        Qm = Qe[pm] + sub_integral(e[pm], zm, 1)
        self._sig = np.sqrt(np.maximum(2 * math.pi * (Qe[-1] - Qm), 0.0))
        self.zeta = z / psd.q0
        # flat node lists of the separation integral from each edge z_k: sqrt-mapped nodes on [z_k, end of its
        # panel] (q = z + span tau^2 absorbs the 1/sqrt(q - z) of w(q, zeta_k)), then the standard nodes of the
        # later panels, with W measured from z_k
        lnw, pref, offs = [], [], [0]
        for k in range(Kz):
            j = pan[k]
            span = e[j + 1] - z[k]
            qm = z[k] + span * tau ** 2
            wm = 0.5 * wg * 2 * span * tau
            Wm = sub_integral(np.full(qm.size, z[k]), qm, 3)
            Wk = np.concatenate([Wm, (We[j + 1:K, None] + Wrs[j + 1:] - Wz[k]).ravel()])
            qk = np.concatenate([qm, qs[j + 1:].ravel()])
            wk = np.concatenate([wm, ws[j + 1:].ravel()])
            ck = np.concatenate([C(qm), Cs[j + 1:].ravel()])
            w = 1.0 / np.sqrt(math.pi * Wk)
            lnw.append(np.log(w))
            pref.append(_SQRT_PI * wk * qk ** 2 * ck * w)
            offs.append(offs[-1] + w.size)
        self._args = (Wz, np.array(offs, dtype=np.int64), np.concatenate(lnw), np.concatenate(pref))
        self.K = Kz

    def _strips(self, pressure, kmax=None):
        F = self.contact._F
        t0, dt = float(F.t[0]), float(F.t[1] - F.t[0])
        kmax = self.K + 1 if kmax is None else kmax
        return _strip_kernel(np.ascontiguousarray(pressure, dtype=float), self.contact.E_r, kmax, *self._args,
                             t0, dt, np.ascontiguousarray(F.F), F.gamma_p)

    def _edges(self, top_gap):
        """Bin edges: geometric gap_cutoff .. h_rms, then linear to max(top_gap) + tail h_rms (m), one row each."""
        uc, h = self.gap_cutoff, self.hrms
        ng = max(1, math.ceil(math.log10(h / uc) * self.bins_per_decade))
        geo = np.geomspace(uc, h, ng + 1)
        step = geo[-1] - geo[-2]
        top = float(np.max(top_gap)) + self.tail * h
        nl = max(1, math.ceil((top - h) / step))
        lin = h + step * np.arange(1, nl + 1)
        row = np.concatenate([geo, lin])
        return np.broadcast_to(row, (np.size(top_gap), row.size)).copy()

    def moments(self, pressure):
        """Vectorised core: (mean_gap, contact_fraction, below_cutoff, edges, mass, overflow) at pressures (Pa)."""
        p = np.atleast_1d(np.asarray(pressure, dtype=float))
        if np.any(~np.isfinite(p)) or np.any(p <= 0):
            raise ValueError(f"pressure must be finite and > 0 (Pa); got min {np.min(p)!r}")
        A, Vv = self._strips(p)
        ubar = Vv[:, 0]
        # Strips beyond u(p) + tail h_rms go to ``overflow`` (treated as u -> infinity: no 1/u, an open
        # channel for the flow).  They are the theory's "volume without area": where A(zeta) stays ~1
        # while u(zeta) still falls, u1 = dV/dA runs off to ~100 h_rms at weights of 1e-6 and below.
        top = ubar
        edges = self._edges(top)
        mass, below, overflow = _bin_kernel(A, Vv, self._sig, edges)
        return ubar, A[:, -1], below, edges, mass, overflow

    def mean_separation(self, pressure) -> np.ndarray:
        """u(p) (m) by the same quadrature (equal to PerssonContact.mean_separation to ~1e-10)."""
        p = np.atleast_1d(np.asarray(pressure, dtype=float))
        if np.any(~np.isfinite(p)) or np.any(p <= 0):
            raise ValueError(f"pressure must be finite and > 0 (Pa); got min {np.min(p)!r}")
        return self._strips(p, kmax=1)[1][:, 0]

    def pressure(self, mean_gap) -> np.ndarray:
        """Inverse p(u) (Pa): monotone cubic in log p through a 2000-point table of u(p), 1e-10..1e3 E_r."""
        u = np.atleast_1d(np.asarray(mean_gap, dtype=float))
        if np.any(~np.isfinite(u)) or np.any(u <= 0):
            raise ValueError(f"mean_gap must be finite and > 0 (m); got min {np.min(u)!r}")
        if self._inverse is None:
            lp = np.linspace(math.log(1e-10 * self.contact.E_r), math.log(1e3 * self.contact.E_r), 2000)
            us = self.mean_separation(np.exp(lp))
            keep = np.concatenate([[True], np.diff(us) < 0]) & (us > 0)
            self._inverse = PchipInterpolator(us[keep][::-1], lp[keep][::-1], extrapolate=True)
        return np.exp(self._inverse(u))

    def distribution(self, pressure) -> GapDistribution:
        """P(u) at one nominal pressure (Pa)."""
        p = V.positive("pressure", pressure)
        ubar, c, below, edges, mass, over = self.moments([p])
        return GapDistribution(pressure=p, mean_gap=float(ubar[0]), contact_fraction=float(c[0]),
                               below_cutoff=float(below[0]), overflow=float(over[0]), edges=edges[0], mass=mass[0],
                               gap_cutoff=self.gap_cutoff)

    def mean_inverse(self, pressure) -> np.ndarray:
        """<1/u> (1/m) over the fluid with u >= gap_cutoff, vectorised over pressure (Pa)."""
        _, _, _, edges, mass, _ = self.moments(pressure)
        return (mass / np.sqrt(edges[:, :-1] * edges[:, 1:])).sum(axis=1)
