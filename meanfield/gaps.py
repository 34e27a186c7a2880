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
quadrature panels of :class:`meanfield.persson.PerssonContact` (its ``strips``), so ``u(zeta_k)`` is a sum
over the panels beyond zeta_k.  Strip k between two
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

from homog import validate as V
from homog import defaults

from .persson import PerssonContact

__all__ = ["GapModel", "GapDistribution"]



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
    gap_cutoff : float, m          separations below it count as contact: the regularisation of the rim,
                                   the same as in the numerical cell problems (default homog.defaults:
                                   1e-3 h_rms; docs/rim.md)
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
        self.gap_cutoff = defaults.gap_cutoff(self.hrms) if gap_cutoff is None else V.positive("gap_cutoff", gap_cutoff)
        if self.gap_cutoff >= self.hrms:
            raise ValueError(f"gap_cutoff = {self.gap_cutoff!r} must be below h_rms = {self.hrms:.4g} m")
        self.bins_per_decade = V.integer("bins_per_decade", bins_per_decade, lo=4)
        self.tail = V.real("tail", tail, lo=4.0)
        q = contact.quadrature
        self._sig, self.zeta, self.K = q.sig, q.zeta, q.K

    def _strips(self, pressure, kmax=None):
        return self.contact.strips(pressure, kmax)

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
        """u(p) (m): the contact's (the same quadrature)."""
        return self.contact.mean_separation(pressure)

    def pressure(self, mean_gap) -> np.ndarray:
        """p(u) (Pa): the contact's inverse."""
        return self.contact.pressure(mean_gap)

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
