"""Power spectral densities of self-affine rough surfaces, with analytic statistics.

Conventions (docs/theory.md, §Conventions, §Anisotropy): the 2-D PSD is
``C(q) = (2 pi)^-2 \\int d^2x <h(0) h(x)> exp(-i q.x)`` so that
``h_rms^2 = \\int d^2q C(q)``; wavenumbers are angular (1/m), heights in m,
``C`` in m^4.  x (axis 0) is the sliding direction.

The radial ("isotropic") spectrum of the paper (Sec. 2.4, Fig. 4) is flat on the
roll-off ``[q0, qr]``, the power law ``C0 (q/qr)^(-2(1+H))`` on ``[qr, q1]`` and
zero outside.  Anisotropy is set by the Tripp number ``gamma = xi_x / xi_y``
(``gamma > 1``: ridges along x, easy flow along x), by one of two constructions:

``"angular"`` (default)
    ``C(q, phi) = C_iso(q) * gamma / (gamma^2 cos^2 phi + sin^2 phi)``.  The
    angular weight averages to one, so the angular-averaged PSD, h_rms, m2, m4
    and every prediction of Persson's contact theory are those of ``C_iso``
    whatever gamma, and ``D = <qx^2/q^2>_C = 1/(1+gamma)`` exactly.
``"elliptic"``
    area-preserving scaling ``C(qx, qy) = C_iso(sqrt(gamma qx^2 + qy^2/gamma))``;
    also ``D = 1/(1+gamma)`` and the same h_rms, but m2 grows by
    ``(gamma + 1/gamma)/2`` and the angular average changes.
"""
from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np
from scipy import integrate, interpolate, optimize

from . import validate as V
from .errors import UnresolvedSpectrum
from .fft import hermitian_weights, wavevectors

__all__ = ["SelfAffinePSD", "TabulatedPSD", "psd_1d_from_2d", "psd_2d_from_1d", "GridSpectrum"]

_EDGE = 1e-12  # relative slack on band edges: q = 2 pi k / L must hit q0 = 2 pi / L exactly


def _power_integral(k: float, a: float, b: float) -> float:
    """Exact ``int_a^b q^k dq`` (log for k = -1)."""
    if b <= a:
        return 0.0
    if abs(k + 1.0) < 1e-14:
        return math.log(b / a)
    return (b ** (k + 1.0) - a ** (k + 1.0)) / (k + 1.0)


@dataclass(frozen=True)
class GridSpectrum:
    """A PSD sampled on an FFT grid (rfft layout, shape ``(nx, ny//2+1)``).

    ``C`` in m^4; ``weights`` counts each column's multiplicity in the full
    spectrum, ``dq2 = (2 pi)^2 / (Lx Ly)`` is the area of one wavevector cell,
    so ``sum(weights * C) * dq2`` is the discrete h_rms^2.
    """

    C: np.ndarray
    qx: np.ndarray
    qy: np.ndarray
    weights: np.ndarray
    dq2: float

    def moment(self, n: int) -> float:
        q2 = self.qx ** 2 + self.qy ** 2
        return float(np.sum(self.weights * self.C * q2 ** (n / 2)) * self.dq2)

    def directional(self) -> tuple:
        """``(m2x, m2y)`` = discrete ``sum qx^2 C`` and ``sum qy^2 C`` (1/m^0 units: slope^2)."""
        m2x = float(np.sum(self.weights * self.C * self.qx ** 2) * self.dq2)
        m2y = float(np.sum(self.weights * self.C * self.qy ** 2) * self.dq2)
        return m2x, m2y

    @property
    def hrms(self) -> float:
        return math.sqrt(self.moment(0))

    @property
    def rms_slope(self) -> float:
        return math.sqrt(self.moment(2))

    @property
    def D(self) -> float:
        m2x, m2y = self.directional()
        q2 = self.qx ** 2 + self.qy ** 2
        with np.errstate(invalid="ignore", divide="ignore"):
            cos2 = np.where(q2 > 0, self.qx ** 2 / q2, 0.0)
        return float(np.sum(self.weights * self.C * cos2) / np.sum(self.weights * self.C))


class _MomentStatistics:
    """h_rms, slope and curvature statistics from the spectral moments ``moment(n)`` of a spectrum."""

    @property
    def h2(self) -> float:
        """Mean-square roughness <h^2> = m0 (m^2)."""
        return self.moment(0)

    @property
    def hrms(self) -> float:
        """rms roughness (m)."""
        return math.sqrt(self.moment(0))

    @property
    def m2(self) -> float:
        """Mean-square slope <|grad h|^2> = int q^2 C d^2q."""
        return self.moment(2)

    @property
    def m4(self) -> float:
        """Fourth moment int q^4 C d^2q (1/m^2): mean-square curvature-like quantity."""
        return self.moment(4)

    @property
    def rms_slope(self) -> float:
        """rms slope sqrt(<|grad h|^2>)."""
        return math.sqrt(self.m2)


class SelfAffinePSD(_MomentStatistics):
    """Self-affine PSD with a flat roll-off, optionally anisotropic.

    Parameters (keyword-only, SI units)
    ----------
    q0, qr, q1 : float
        Small-wavenumber cut-off, roll-off and large-wavenumber cut-off (1/m),
        ``0 < q0 < qr <= q1``.  ``q1`` may be ``None`` when ``hrms`` (or ``C0``)
        and ``rms_slope`` are given: it is then solved for (paper Sec. 6).
    hurst : float
        Hurst exponent H in (0, 1] (fractal dimension 3 - H).
    hrms : float, optional
        rms roughness (m).  Give exactly one of ``hrms``, ``C0`` -- or neither,
        together with ``rms_slope`` and ``q1``, to solve for the amplitude.
    C0 : float, optional
        Roll-off plateau of the radial PSD (m^4).
    rms_slope : float, optional
        Target rms slope sqrt(m2) (dimensionless), used to solve for q1 or the amplitude.
    tripp : float
        Tripp number gamma = xi_x / xi_y > 0 (1: isotropic).
    anisotropy : {"angular", "elliptic"}
        Construction of the anisotropic 2-D PSD (see module docstring).
    """

    def __init__(self, *, q0, qr, q1=None, hurst, hrms=None, C0=None, rms_slope=None, tripp=1.0,
                 anisotropy="angular"):
        self.q0 = V.positive("q0", q0)
        self.qr = V.positive("qr", qr)
        self.hurst = V.real("hurst", hurst, lo=0.0, hi=1.0, lo_open=True)
        self.tripp = V.positive("tripp", tripp)
        self.anisotropy = V.choice("anisotropy", anisotropy, ("angular", "elliptic"))
        if self.q0 >= self.qr:
            raise ValueError(f"q0 = {self.q0!r} must be smaller than qr = {self.qr!r} (allowed: 0 < q0 < qr)")
        given = [n for n, v in (("hrms", hrms), ("C0", C0)) if v is not None]
        if len(given) > 1:
            raise ValueError("give at most one of hrms and C0 (the amplitude)")
        if q1 is None:
            if rms_slope is None or not given:
                raise ValueError("q1 = None needs both an amplitude (hrms or C0) and rms_slope to solve for q1")
            self.q1 = self._solve_q1(V.positive("rms_slope", rms_slope), hrms, C0)
        else:
            self.q1 = V.positive("q1", q1)
            if self.qr > self.q1:
                raise ValueError(f"qr = {self.qr!r} must not exceed q1 = {self.q1!r} (allowed: qr <= q1)")
            if given and rms_slope is not None:
                raise ValueError("with q1 given, rms_slope and an amplitude (hrms/C0) over-determine the PSD")
            if not given and rms_slope is None:
                raise ValueError("give an amplitude: hrms, C0, or rms_slope (with q1)")
        if C0 is not None:
            self.C0 = V.positive("C0", C0)
        elif hrms is not None:
            a = V.positive("hrms", hrms)
            self.C0 = a * a / self._unit_moment(0)  # x * x overflows to inf (checked below); x ** 2 raises
        else:
            a = V.positive("rms_slope", rms_slope)
            self.C0 = a * a / self._unit_moment(2)
        if not (math.isfinite(self.C0) and self.C0 > 0):
            name, value = next((n, v) for n, v in (("C0", C0), ("hrms", hrms), ("rms_slope", rms_slope))
                               if v is not None)
            raise ValueError(f"{name} = {value!r} gives the spectrum amplitude C0 = {self.C0!r}, outside float64's "
                             "range; allowed: an amplitude whose C0 is finite and > 0 (hrms or rms_slope between "
                             "about 1e-150 and 1e150)")

    # ------------------------------------------------------------------ helpers
    def _radial_unit_moment(self, n: int, q1=None) -> float:
        """``2 pi int q^(n+1) C_iso dq`` for C0 = 1 (exact)."""
        q1 = self.q1 if q1 is None else q1
        H = self.hurst
        roll = _power_integral(n + 1.0, self.q0, self.qr)
        tail = self.qr ** (2 + 2 * H) * _power_integral(n - 1.0 - 2 * H, self.qr, q1)
        return 2 * math.pi * (roll + tail)

    def _aniso_factor(self, n: int) -> float:
        """Ratio of the 2-D moment ``int q^n C d^2q`` to the radial one (exact)."""
        g = self.tripp
        if self.anisotropy == "angular" or n == 0:
            return 1.0
        if n == 2:
            return 0.5 * (g + 1.0 / g)
        if n == 4:
            return 3.0 * (g * g + 1.0 / (g * g)) / 8.0 + 0.25
        raise ValueError(f"n = {n} not available analytically for the elliptic construction (allowed: 0, 2, 4)")

    def _unit_moment(self, n: int, q1=None) -> float:
        return self._radial_unit_moment(n, q1) * self._aniso_factor(n)

    def _solve_q1(self, slope, hrms, C0) -> float:
        def excess(logq1):
            q1 = math.exp(logq1)
            if hrms is not None:
                return math.log(self._unit_moment(2, q1) / self._unit_moment(0, q1) * hrms ** 2) - 2 * math.log(slope)
            return math.log(self._unit_moment(2, q1) * C0) - 2 * math.log(slope)

        lo = math.log(self.qr)
        if excess(lo) > 0:
            raise ValueError(f"rms_slope = {slope!r} is below the slope of the roll-off alone "
                             f"(q1 = qr gives {math.exp(0.5 * excess(lo)) * slope:.4g}); no q1 >= qr reaches it")
        hi = lo + 1.0
        while excess(hi) < 0:
            hi += 2.0
            if hi - lo > 200:
                raise ValueError(f"rms_slope = {slope!r} cannot be reached by any finite q1 (hurst = {self.hurst})")
        return math.exp(optimize.brentq(excess, lo, hi, xtol=1e-15, rtol=1e-15))

    # ------------------------------------------------------------------ spectrum
    def C_iso(self, q) -> np.ndarray:
        """Radial PSD C_iso(|q|) in m^4 (the angular average for the default construction)."""
        q = np.asarray(q, dtype=float)
        H = self.hurst
        with np.errstate(divide="ignore", invalid="ignore"):
            tail = self.C0 * (np.maximum(q, self.qr) / self.qr) ** (-2 * (1 + H))
        out = np.where(q <= self.qr, self.C0, tail)
        inside = (q >= self.q0 * (1 - _EDGE)) & (q <= self.q1 * (1 + _EDGE))
        return np.where(inside, out, 0.0)

    def __call__(self, qx, qy) -> np.ndarray:
        """2-D PSD C(qx, qy) in m^4."""
        qx = np.asarray(qx, dtype=float)
        qy = np.asarray(qy, dtype=float)
        g = self.tripp
        if self.anisotropy == "elliptic":
            return self.C_iso(np.sqrt(g * qx * qx + qy * qy / g))
        q2 = qx * qx + qy * qy
        if g == 1.0:
            return self.C_iso(np.sqrt(q2))
        with np.errstate(divide="ignore", invalid="ignore"):
            w = np.where(q2 > 0, g * q2 / (g * g * qx * qx + qy * qy), 0.0)
        return self.C_iso(np.sqrt(q2)) * w

    def angular_average(self, q) -> np.ndarray:
        """Angular-averaged PSD (1/2pi) int dphi C(q, phi), in m^4."""
        q = np.asarray(q, dtype=float)
        if self.anisotropy == "angular" or self.tripp == 1.0:
            return self.C_iso(q)
        # elliptic: C_iso on the ellipse radius; midpoint rule in phi (the integrand has
        # jumps where the ellipse crosses q0 / q1, so a dense rule beats Gauss here).
        phi = (np.arange(4096) + 0.5) * (np.pi / 2 / 4096)
        s = np.sqrt(self.tripp * np.cos(phi) ** 2 + np.sin(phi) ** 2 / self.tripp)
        return self.C_iso(q[..., None] * s).mean(axis=-1)

    # ------------------------------------------------------------------ statistics
    def moment(self, n: int) -> float:
        """Exact 2-D spectral moment ``m_n = int d^2q |q|^n C(q)`` (n = 0, 2, 4 for 'elliptic')."""
        return self.C0 * self._unit_moment(n)

    @property
    def m2_directional(self) -> tuple:
        """``(<(dh/dx)^2>, <(dh/dy)^2>)``, exact."""
        g = self.tripp
        m2iso = self.C0 * self._radial_unit_moment(2)
        if self.anisotropy == "angular":
            D = 1.0 / (1.0 + g)
            return D * m2iso, (1 - D) * m2iso
        return m2iso / (2 * g), g * m2iso / 2

    @property
    def D(self) -> float:
        """Anisotropy parameter D = <qx^2/q^2>_C = 1/(1+gamma), exact for both constructions."""
        return 1.0 / (1.0 + self.tripp)

    @property
    def nayak_alpha(self) -> float:
        """Nayak bandwidth parameter m0 m4' / m2'^2 with profile moments m2' = m2/2, m4' = 3 m4/8
        (isotropic-equivalent, from the angular-averaged spectrum)."""
        return 1.5 * self.moment(0) * self.m4 / self.m2 ** 2

    @property
    def asperity_radius(self) -> float:
        """Nayak mean asperity radius beta (m) from the paper's 1/beta^2 = 8 m4 / (3 pi)."""
        return 1.0 / math.sqrt(8.0 * self.m4 / (3.0 * math.pi))

    @property
    def asperity_density(self) -> float:
        """Asperity density n (1/m^2) from the paper's n = m4 / (6 pi sqrt(3) m2)."""
        return self.m4 / (6.0 * math.pi * math.sqrt(3.0) * self.m2)

    def statistics(self) -> dict:
        """All analytic statistics as a plain dict (SI units)."""
        m2x, m2y = self.m2_directional
        return dict(hrms=self.hrms, h2=self.h2, m2=self.m2, m4=self.m4, rms_slope=self.rms_slope,
                    m2x=m2x, m2y=m2y, D=self.D, tripp=self.tripp, nayak_alpha=self.nayak_alpha,
                    asperity_radius=self.asperity_radius, asperity_density=self.asperity_density,
                    C0=self.C0)

    def parameters(self) -> dict:
        """Constructor arguments that rebuild this PSD exactly."""
        return dict(q0=self.q0, qr=self.qr, q1=self.q1, hurst=self.hurst, C0=self.C0, tripp=self.tripp,
                    anisotropy=self.anisotropy)

    def __repr__(self) -> str:
        return (f"SelfAffinePSD(q0={self.q0:.4g}, qr={self.qr:.4g}, q1={self.q1:.4g}, hurst={self.hurst:g}, "
                f"hrms={self.hrms:.4g}, tripp={self.tripp:g}, anisotropy={self.anisotropy!r})")

    def __eq__(self, other) -> bool:
        return isinstance(other, SelfAffinePSD) and self.parameters() == other.parameters()

    def __hash__(self):
        return hash(tuple(sorted(self.parameters().items())))

    def with_(self, **changes) -> "SelfAffinePSD":
        """A copy with some parameters changed (amplitude kept as C0 unless hrms is given)."""
        p = self.parameters()
        if "hrms" in changes:
            p.pop("C0")
        p.update(changes)
        return SelfAffinePSD(**p)

    def truncated(self, *, q0=None, q1=None) -> "SelfAffinePSD":
        """The same spectrum with its band narrowed to [q0, q1] (same C0, so smaller h_rms)."""
        p = self.parameters()
        if q0 is not None:
            p["q0"] = max(self.q0, float(q0))
        if q1 is not None:
            p["q1"] = min(self.q1, float(q1))
            # cut inside the roll-off: what is left is the flat plateau alone (qr = q1)
            p["qr"] = min(self.qr, p["q1"])
        return SelfAffinePSD(**p)

    # ------------------------------------------------------------------ grids
    def _extent(self):
        """Largest |qx|, |qy| and smallest positive qx, qy that carry power."""
        g = self.tripp
        if self.anisotropy == "elliptic":
            return (self.q1 / math.sqrt(g), self.q1 * math.sqrt(g), self.q0 / math.sqrt(g), self.q0 * math.sqrt(g))
        return self.q1, self.q1, self.q0, self.q0

    def resolution(self, shape, size) -> dict:
        """How well an ``shape`` grid of physical ``size`` represents this PSD.

        Returns a dict with ``resolved`` (bool), the grid's largest wavenumbers,
        ``q0_eff``/``q1_eff`` (band after truncation to the grid), and
        ``required_shape``/``required_size`` that would resolve the full band.
        """
        nx, ny = V.pair("shape", shape, kind=V.integer, lo=2)
        Lx, Ly = V.pair("size", size)
        qmax_x = 2 * math.pi * (nx // 2) / Lx
        qmax_y = 2 * math.pi * (ny // 2) / Ly
        ex, ey, lx, ly = self._extent()
        g = self.tripp
        sx = sy = 1.0
        if self.anisotropy == "elliptic":
            sx, sy = math.sqrt(g), 1 / math.sqrt(g)
        q1_eff = min(self.q1, qmax_x * sx, qmax_y * sy)
        q0_eff = max(self.q0, 2 * math.pi / Lx * sx, 2 * math.pi / Ly * sy)
        ok_hi = q1_eff >= self.q1 * (1 - _EDGE)
        ok_lo = q0_eff <= self.q0 * (1 + _EDGE)
        req_nx = max(nx, 2 * math.ceil(ex * Lx / (2 * math.pi) * (1 - _EDGE)))
        req_ny = max(ny, 2 * math.ceil(ey * Ly / (2 * math.pi) * (1 - _EDGE)))
        req_Lx = max(Lx, 2 * math.pi / lx)
        req_Ly = max(Ly, 2 * math.pi / ly)
        return dict(resolved=ok_hi and ok_lo, high_resolved=ok_hi, low_resolved=ok_lo, qmax=(qmax_x, qmax_y),
                    q0_eff=q0_eff if not ok_lo else self.q0, q1_eff=q1_eff if not ok_hi else self.q1,
                    required_shape=(req_nx, req_ny), required_size=(req_Lx, req_Ly))

    def on_grid(self, shape, size, *, truncate=False) -> GridSpectrum:
        """Sample C on the rfft grid of ``shape``/``size``.

        Raises :class:`~homog.errors.UnresolvedSpectrum` (a ValueError) when the
        grid cannot hold the band [q0, q1] unless ``truncate=True``, in which
        case power outside the grid's largest inscribed band is dropped (see
        :meth:`resolution` for the effective cut-offs).
        """
        res = self.resolution(shape, size)
        if not res["resolved"] and not truncate:
            msg = []
            if not res["high_resolved"]:
                msg.append(f"q1 = {self.q1:.4g} 1/m exceeds the grid's largest wavenumbers "
                           f"(qx, qy) = ({res['qmax'][0]:.4g}, {res['qmax'][1]:.4g}) 1/m; "
                           f"shape {res['required_shape']} would resolve it at this size")
            if not res["low_resolved"]:
                msg.append(f"the cell {tuple(size)} m is too small for q0 = {self.q0:.4g} 1/m; "
                           f"size {tuple(round(s, 12) for s in res['required_size'])} m would hold it")
            raise UnresolvedSpectrum("; ".join(msg) + " (or pass truncate=True to cut the spectrum at the grid)",
                                     required_shape=res["required_shape"], required_size=res["required_size"])
        if not res["resolved"]:
            # the band truncate() would leave, checked before it builds the PSD (whose own q0 < qr check would
            # report numbers the caller never gave: measured with elliptic anisotropy, where the grid's lowest
            # wavenumber along the stretched axis exceeds qr)
            q0n, q1n = max(self.q0, res["q0_eff"]), min(self.q1, res["q1_eff"])
            if q0n >= min(self.qr, q1n):
                raise ValueError(f"size = {tuple(size)} is too small even for the roll-off: truncation to the "
                                 f"grid would move q0 to {q0n:.4g} >= qr = {min(self.qr, q1n):.4g} 1/m (the PSD "
                                 f"has q0 = {self.q0:.4g}, qr = {self.qr:.4g}); use a larger cell")
        psd = self if res["resolved"] else self.truncated(q0=res["q0_eff"], q1=res["q1_eff"])
        qx, qy = wavevectors(shape, size)
        C = psd(qx, qy)
        Lx, Ly = size
        return GridSpectrum(C=C, qx=np.broadcast_to(qx, C.shape), qy=np.broadcast_to(qy, C.shape),
                            weights=hermitian_weights(shape), dq2=(2 * math.pi) ** 2 / (Lx * Ly))

    # ------------------------------------------------------------------ 1-D spectra
    def psd_1d(self, q, axis: int = 0) -> np.ndarray:
        """1-D (line-scan) PSD along x (axis 0) or y (axis 1): ``C1D(qx) = int dqy C(qx, qy)`` (m^3).

        Computed by adaptive quadrature with the band edges as break points.
        """
        V.choice("axis", axis, (0, 1))
        q = np.atleast_1d(np.abs(np.asarray(q, dtype=float)))
        out = np.empty_like(q)
        for i, k in enumerate(q):
            if axis == 0:
                f = lambda s, k=k: self(k, s)  # noqa: E731
            else:
                f = lambda s, k=k: self(s, k)  # noqa: E731
            out[i] = 2.0 * _integrate_band(f, k, self)
        return out


def _integrate_band(f, k, psd) -> float:
    """``int_0^inf f(s) ds`` for a 2-D PSD cut along a line at distance k from the origin."""
    g = psd.tripp
    if psd.anisotropy == "elliptic":
        # C_iso(sqrt(g k^2 + s^2/g)) (axis 0) or C_iso(sqrt(g s^2 + k^2/g)) (axis 1): radii are ellipses;
        # find the break points numerically from the radial break points.
        pts = []
        for Q in (psd.q0, psd.qr, psd.q1):
            for a, b in ((g, 1 / g), (1 / g, g)):
                r = (Q * Q - a * k * k) / b
                if r > 0:
                    pts.append(math.sqrt(r))
    else:
        pts = [math.sqrt(Q * Q - k * k) for Q in (psd.q0, psd.qr, psd.q1) if Q > k]
    if pts and pts[-1] > 10 * max(k, 1e-300):
        pts += list(np.geomspace(max(k, pts[-1] * 1e-8), pts[-1], 12)[1:-1])
    pts = sorted(set([0.0] + pts))
    total = 0.0
    for a, b in zip(pts[:-1], pts[1:]):
        val, _ = integrate.quad(lambda s: float(f(s)), a, b, epsabs=0.0, epsrel=1e-12, limit=200)
        total += val
    return total


class TabulatedPSD(_MomentStatistics):
    """A measured angular-averaged PSD, tabulated: C(q) log-log interpolated (a power law between samples),
    zero outside [q[0], q[-1]].  For Persson's theory of a measured topography.

    Parameters
    ----------
    q : 1/m, ascending, > 0 (at least 2 points);  C : m^4, > 0, same length (angular average, the convention
    of this module: h_rms^2 = 2 pi int q C dq);  D : anisotropy <qx^2/q^2>_C in (0, 1) (1/2 isotropic; a map's
    own estimate is :meth:`homog.Surface.D`).

    Moments are exact for the interpolant.  ``qr`` is only the end of the first 1/6 decade (the
    magnification strip Persson's separation integrals treat as one): there is no roll-off kink.
    """

    anisotropy = "angular"
    hurst = float("nan")

    def __init__(self, q, C, *, D=0.5):
        q = np.asarray(q, dtype=float)
        C = np.asarray(C, dtype=float)
        if q.ndim != 1 or q.size < 2 or C.shape != q.shape:
            raise ValueError(f"q and C must be 1-D of the same length >= 2, got shapes {q.shape} and {C.shape}")
        if np.any(~np.isfinite(q)) or np.any(q <= 0) or np.any(np.diff(q) <= 0):
            raise ValueError("q must be finite, > 0 and strictly ascending (1/m)")
        if np.any(~np.isfinite(C)) or np.any(C <= 0):
            raise ValueError("C must be finite and > 0 (m^4); drop empty bins")
        self.q, self.C = q, C
        self._D = V.real("D", D, lo=0.0, hi=1.0, lo_open=True, hi_open=True)
        self.q0, self.q1 = float(q[0]), float(q[-1])
        self.qr = min(self.q0 * 10 ** (1 / 6), self.q1)
        self._lq, self._lC = np.log(q), np.log(C)
        self._s = np.diff(self._lC) / np.diff(self._lq)  # power-law exponent of each segment

    @classmethod
    def from_surface(cls, surface, *, bins=40, match_hrms=True) -> "TabulatedPSD":
        """The angular-averaged periodogram of a height map (:meth:`homog.Surface.psd_angular`) and its D.

        The few wavevectors of the longest-wavelength rings are poorly represented by log-bin means (measured
        on a 256^2 map: h_rms of the tabulated spectrum 7 % low); with ``match_hrms`` (default) C is rescaled
        so that h_rms is the map's own (the rms slope then +5 % at 256^2, +3 % at 512^2, measured)."""
        q, C = surface.psd_angular(bins)
        # bins at the FFT's round-off floor (14 decades below the peak) carry no roughness, only noise
        keep = C > 1e-14 * C.max()
        q, C = q[keep], C[keep]
        # the first bin's centre lies above the map's smallest wavenumber 2 pi / L: continue it flat down to
        # there (a roll-off plateau), or the longest wavelengths -- most of h_rms -- would be lost
        q_min = 2 * math.pi / max(surface.size)
        if q_min < q[0]:
            q, C = np.concatenate([[q_min], q]), np.concatenate([[C[0]], C])
        t = cls(q, C, D=surface.D())
        return cls(q, C * (surface.hrms() / t.hrms) ** 2, D=t.D) if match_hrms else t

    def C_iso(self, q) -> np.ndarray:
        q = np.asarray(q, dtype=float)
        with np.errstate(divide="ignore"):
            lq = np.log(np.where(q > 0, q, 1.0))
        val = np.exp(np.interp(lq, self._lq, self._lC))
        return np.where((q >= self.q0) & (q <= self.q1), val, 0.0)

    angular_average = C_iso

    def radial_integral(self, q, power) -> np.ndarray:
        """``int_{q0}^{q} q'^power C(q') dq'`` (exact for the interpolant); q clipped to [q0, q1]."""
        q = np.clip(np.asarray(q, dtype=float), self.q0, self.q1)
        a, b, s = self.q[:-1], self.q[1:], self._s
        k = power + s  # integrand C_i (q/q_i)^s q^power = C_i q_i^power t^(s + power), t = q / q_i
        pref = self.C[:-1] * a ** (power + 1)
        seg = pref * np.array([_power_integral(ki, 1.0, bi / ai) for ki, ai, bi in zip(k, a, b)])
        cum = np.concatenate([[0.0], np.cumsum(seg)])
        i = np.clip(np.searchsorted(self.q, q, side="right") - 1, 0, len(a) - 1)
        part = np.array([_power_integral(k[j], 1.0, x / a[j]) for j, x in zip(i.ravel(), q.ravel())]).reshape(q.shape)
        return cum[i] + part * pref[i]

    def moment(self, n: int) -> float:
        """2-D spectral moment m_n = 2 pi int q^(n+1) C dq."""
        return float(2 * math.pi * self.radial_integral(self.q1, n + 1))

    @property
    def D(self) -> float:
        return self._D

    @property
    def tripp(self) -> float:
        return 1.0 / self._D - 1.0

    @property
    def m2_directional(self) -> tuple:
        return self._D * self.m2, (1 - self._D) * self.m2

    def statistics(self) -> dict:
        m2x, m2y = self.m2_directional
        return dict(hrms=self.hrms, m2=self.m2, m4=self.m4, rms_slope=self.rms_slope, m2x=m2x, m2y=m2y, D=self.D,
                    tripp=self.tripp)

    def parameters(self) -> dict:
        return dict(kind="tabulated", q=self.q.tolist(), C=self.C.tolist(), D=self._D)

    def __repr__(self) -> str:
        return (f"TabulatedPSD({self.q.size} points, q = {self.q0:.4g} .. {self.q1:.4g} 1/m, hrms={self.hrms:.4g}, "
                f"D={self._D:.4g})")


def psd_1d_from_2d(q, c2d, *, q_max: float, breakpoints=()) -> np.ndarray:
    """Forward transform of an isotropic 2-D PSD to the 1-D PSD, ``C1D(q) = 2 int_0^inf C2D(sqrt(q^2+s^2)) ds``.

    ``c2d`` is a callable of |q| (m^4); power is assumed zero above ``q_max``;
    ``breakpoints`` are |q| where C2D jumps or has kinks (e.g. q0, qr).
    """
    q = np.atleast_1d(np.asarray(q, dtype=float))
    out = np.zeros_like(q)
    for i, k in enumerate(q):
        if k >= q_max:
            continue
        smax = math.sqrt(q_max * q_max - k * k)
        # decade sub-intervals keep the adaptive rule accurate over long power-law tails
        decades = set(np.geomspace(max(k, smax * 1e-8), smax, 12)[:-1]) if smax > 10 * k else set()
        edges = sorted({0.0, smax} | decades | {math.sqrt(b * b - k * k) for b in breakpoints if k < b < q_max})
        val = 0.0
        for a, b in zip(edges[:-1], edges[1:]):
            v, _ = integrate.quad(lambda s: float(c2d(math.hypot(k, s))), a, b, epsabs=0.0, epsrel=1e-12, limit=400)
            val += v
        out[i] = 2 * val
    return out


def psd_2d_from_1d(q, c1d, *, q_max: float | None = None, breakpoints=()) -> np.ndarray:
    """Isotropic 2-D PSD from a 1-D (line-scan) PSD, paper Sec. 4:
    ``C2D(q) = -(1/pi) int_q^inf dk C1D'(k) / sqrt(k^2 - q^2)``.

    Parameters
    ----------
    q : array
        Wavenumbers (1/m) at which to evaluate C2D.
    c1d : callable or (k, C1D) pair
        The 1-D PSD (m^3); samples are interpolated log-log with a monotone cubic,
        and taken as zero above their last wavenumber.
    q_max : float
        Wavenumber above which C1D vanishes (default: last sample / required for callables).
    breakpoints : sequence
        Wavenumbers where C1D has kinks (helps the quadrature).

    The substitution ``k = q cosh t`` removes the inverse-square-root singularity;
    the derivative of a callable is taken by central differences (relative step 1e-6).
    """
    q = np.atleast_1d(np.asarray(q, dtype=float))
    if callable(c1d):
        if q_max is None:
            raise ValueError("q_max is required when c1d is a callable")
        f = c1d

        def dfdk(k):
            h = 1e-6 * k
            return (float(f(k + h)) - float(f(k - h))) / (2 * h)
    else:
        k_s, c_s = (np.asarray(a, dtype=float) for a in c1d)
        if k_s.ndim != 1 or k_s.shape != c_s.shape or k_s.size < 4:
            raise ValueError("c1d samples must be two 1-D arrays (k, C1D) of equal length >= 4")
        if np.any(np.diff(k_s) <= 0) or k_s[0] <= 0:
            raise ValueError("c1d sample wavenumbers must be positive and strictly increasing")
        if np.any(c_s <= 0):
            raise ValueError("c1d sample values must be positive (log-log interpolation)")
        spl = interpolate.PchipInterpolator(np.log(k_s), np.log(c_s), extrapolate=True)
        dspl = spl.derivative()
        q_max = k_s[-1] if q_max is None else q_max

        def dfdk(k):
            lk = math.log(k)
            return math.exp(float(spl(lk))) * float(dspl(lk)) / k
    out = np.zeros_like(q)
    for i, qq in enumerate(q):
        if qq >= q_max:
            continue
        tmax = math.acosh(q_max / qq)
        pts = sorted(math.acosh(b / qq) for b in breakpoints if qq < b < q_max)
        edges = [0.0] + pts + [tmax]
        val = 0.0
        with warnings.catch_warnings():
            # near q_max the integrand has an integrable 1/sqrt singularity; QUADPACK reports round-off
            # there while still returning an accurate value (round trip tested to 1e-7)
            warnings.simplefilter("ignore", integrate.IntegrationWarning)
            for a, b in zip(edges[:-1], edges[1:]):
                v, _ = integrate.quad(lambda t: dfdk(qq * math.cosh(t)), a, b, epsabs=0.0, epsrel=1e-10,
                                      limit=400)
                val += v
        out[i] = -val / math.pi
    return out
