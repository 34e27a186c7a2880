"""Periodic rough surfaces: the data object and its generation by FFT filtering.

A :class:`Surface` carries its heights (metres, indexed ``[ix, iy]``: axis 0 is
x, the sliding direction), its physical size, and its provenance (the PSD it
was drawn from, the seed, the amplitude model, the effective band after any
truncation).  Its *measured* statistics are methods; the analytic targets live
on the PSD object (``surface.psd_effective``).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from . import validate as V
from .fft import hermitian_weights, plan, wavevectors
from .psd import SelfAffinePSD

__all__ = ["Surface", "generate_surface"]

AMPLITUDES = ("random-phase", "gaussian")


@dataclass(frozen=True, eq=False)
class Surface:
    """A periodic height map.

    Attributes
    ----------
    heights : ndarray (nx, ny)
        Heights in m; its own array (never a view of a solver buffer).
    size : (Lx, Ly)
        Physical size of the periodic cell in m.
    psd : SelfAffinePSD or None
        Spectrum the surface was drawn from (None for measured maps).
    psd_effective : SelfAffinePSD or None
        The spectrum actually represented on the grid (== ``psd`` unless truncated).
    seed, amplitudes : provenance of the random draw.
    units : str
        Always ``"m"``.

    Statistics: a surface's are *measured* from its samples and are methods (``s.hrms()``, ``s.rms_slope()``,
    ``s.D()``, ``s.tripp()``): each call computes, and some take options (``rms_slope(method=...)``).  A spectrum's
    are *analytic* and are properties (``psd.hrms``, ``psd.rms_slope``, ``psd.D``).  So ``s.psd.hrms`` is the
    target and ``s.hrms()`` what the sample achieved.
    """

    heights: np.ndarray
    size: tuple
    psd: SelfAffinePSD | None = None
    psd_effective: SelfAffinePSD | None = None
    seed: int | None = None
    amplitudes: str | None = None
    truncated: bool = False
    units: str = "m"
    periodic: bool = True
    info: dict = field(default_factory=dict)

    def __post_init__(self):
        h = V.finite_array("heights", self.heights, ndim=2)
        object.__setattr__(self, "heights", h)
        object.__setattr__(self, "size", V.pair("size", self.size))

    # ------------------------------------------------------------------ geometry
    @property
    def shape(self) -> tuple:
        return self.heights.shape

    @property
    def spacing(self) -> tuple:
        """Grid spacing (dx, dy) in m."""
        return self.size[0] / self.shape[0], self.size[1] / self.shape[1]

    @property
    def area(self) -> float:
        return self.size[0] * self.size[1]

    @classmethod
    def from_array(cls, heights, size, **info) -> "Surface":
        """Wrap a measured (periodic) height map; ``size`` in m. Heights are copied."""
        return cls(heights=np.array(heights, dtype=float), size=size, info=dict(info, source="array"))

    @classmethod
    def from_file(cls, path, **kwargs) -> "Surface":
        """Read a measured topography with the optional SurfaceTopography package.

        Any format SurfaceTopography reads is accepted; heights and physical size
        are converted to metres.  Raises ImportError if SurfaceTopography is absent.
        """
        try:
            from SurfaceTopography import read_topography
        except ImportError as e:  # pragma: no cover - optional dependency
            raise ImportError("reading topography files needs the optional package SurfaceTopography "
                              "(pip install 'homog[peers]')") from e
        t = read_topography(str(path), **kwargs)
        factor = _unit_factor(t.unit)
        if t.dim != 2:
            raise ValueError(f"{path} holds a {t.dim}-D topography; a 2-D map is needed")
        heights = np.asarray(t.heights(), dtype=float) * factor
        size = tuple(float(s) * factor for s in t.physical_sizes)
        return cls(heights=heights, size=size, periodic=bool(t.is_periodic),
                   info=dict(source=str(path), periodic_in_file=bool(t.is_periodic)))

    # ------------------------------------------------------------------ statistics
    def _spectrum(self):
        """Discrete Fourier amplitudes |a_q|^2 (sum = mean square), rfft layout, with q and weights."""
        nx, ny = self.shape
        H = plan(self.shape).forward(self.heights)
        a2 = np.abs(H) ** 2 / (nx * ny) ** 2
        qx, qy = wavevectors(self.shape, self.size)
        return a2, qx, qy, hermitian_weights(self.shape)

    def hrms(self) -> float:
        """Measured rms roughness about the mean plane (m)."""
        return float(np.std(self.heights))

    def rms_slope(self, method: str = "spectral") -> float:
        """Measured rms slope: ``"spectral"`` (exact derivative of the trigonometric
        interpolant) or ``"fd"`` (second-order central differences, periodic)."""
        V.choice("method", method, ("spectral", "fd"))
        if method == "spectral":
            a2, qx, qy, w = self._spectrum()
            return math.sqrt(float(np.sum(w * a2 * (qx ** 2 + qy ** 2))))
        dx, dy = self.spacing
        h = self.heights
        gx = (np.roll(h, -1, 0) - np.roll(h, 1, 0)) / (2 * dx)
        gy = (np.roll(h, -1, 1) - np.roll(h, 1, 1)) / (2 * dy)
        return math.sqrt(float(np.mean(gx ** 2 + gy ** 2)))

    def slope_directional(self) -> tuple:
        """Spectral mean-square slopes (<(dh/dx)^2>, <(dh/dy)^2>)."""
        a2, qx, qy, w = self._spectrum()
        return float(np.sum(w * a2 * qx ** 2)), float(np.sum(w * a2 * qy ** 2))

    def D(self) -> float:
        """Anisotropy parameter D = <qx^2/q^2>_C estimated from the 2-D PSD of the map."""
        a2, qx, qy, w = self._spectrum()
        q2 = qx ** 2 + qy ** 2
        with np.errstate(invalid="ignore", divide="ignore"):
            c2 = np.where(q2 > 0, qx ** 2 / q2, 0.0)
        return float(np.sum(w * a2 * c2) / np.sum(w * a2 * (q2 > 0)))

    def tripp(self) -> float:
        """Tripp number estimated as 1/D - 1 (the inverse of D = 1/(1+gamma))."""
        return 1.0 / self.D() - 1.0

    def psd_2d(self) -> tuple:
        """Periodogram estimate of C(qx, qy) (m^4) in rfft layout: ``(qx, qy, C)``."""
        a2, qx, qy, _ = self._spectrum()
        return qx, qy, a2 * self.area / (2 * math.pi) ** 2

    def psd_angular(self, bins: int | np.ndarray = 40) -> tuple:
        """Angular-averaged PSD on log-spaced |q| bins: ``(q_centre, C)``, m^4.

        Each bin is the mean of the periodogram over the wavevectors whose |q| falls
        in it (empty bins are dropped).
        """
        qx, qy, C = self.psd_2d()
        w = hermitian_weights(self.shape)
        q = np.broadcast_to(np.sqrt(qx ** 2 + qy ** 2), C.shape)
        qmin = 2 * math.pi / max(self.size)
        # largest circle inscribed in the wavevector box: beyond it bins are only partly sampled
        qmax = min(2 * math.pi * (n // 2) / L for n, L in zip(self.shape, self.size))
        edges = np.geomspace(qmin * 0.999, qmax * 1.001, bins + 1) if np.isscalar(bins) else np.asarray(bins)
        idx = np.digitize(q.ravel(), edges) - 1
        ok = (idx >= 0) & (idx < len(edges) - 1) & (q.ravel() > 0)
        num = np.bincount(idx[ok], weights=(w * C).ravel()[ok], minlength=len(edges) - 1)
        den = np.bincount(idx[ok], weights=w.ravel()[ok], minlength=len(edges) - 1)
        keep = den > 0
        centre = np.sqrt(edges[:-1] * edges[1:])
        return centre[keep], num[keep] / den[keep]

    def psd_1d(self, axis: int = 0) -> tuple:
        """1-D PSD from line scans along x (axis 0) or y (axis 1): ``(q, C1D)`` for q > 0, m^3.

        Average of the line periodograms; matches ``SelfAffinePSD.psd_1d`` (C1D = int dq_perp C).
        """
        V.choice("axis", axis, (0, 1))
        h = self.heights.T if axis == 0 else self.heights  # rows of the array passed = line scans
        L = self.size[axis]
        return line_scan_psd(h, L)

    def statistics(self) -> dict:
        m2x, m2y = self.slope_directional()
        return dict(hrms=self.hrms(), rms_slope=self.rms_slope(), rms_slope_fd=self.rms_slope("fd"),
                    m2x=m2x, m2y=m2y, D=self.D(), tripp=self.tripp())

    def rotate90(self) -> "Surface":
        """The surface rotated by +90 degrees about z (x -> y): size swaps, the Tripp number inverts."""
        return Surface(heights=np.rot90(self.heights).copy(), size=(self.size[1], self.size[0]),
                       psd=None, psd_effective=None, seed=self.seed, amplitudes=self.amplitudes,
                       truncated=self.truncated, info=dict(self.info, rotated=90))

    def provenance(self) -> dict:
        d = dict(seed=self.seed, amplitudes=self.amplitudes, truncated=self.truncated,
                 shape=self.shape, size=self.size, units=self.units)
        if self.psd is not None:
            d["psd"] = self.psd.parameters()
        if self.psd_effective is not None:
            d["psd_effective"] = self.psd_effective.parameters()
        d.update({k: v for k, v in self.info.items() if isinstance(v, (str, int, float, bool))})
        return d


def line_scan_psd(profiles, length) -> tuple:
    """1-D PSD (m^3) of periodic line scans: rows of ``profiles`` (n_lines, n) of length ``length`` m.

    ``C1D(q) = (L / 2 pi) <|a_q|^2>`` with a_q the normalised DFT amplitudes, at q > 0: the values of the
    two-sided spectrum, so that ``sum C1D dq`` over q > 0 equals half the mean square (of zero-mean
    profiles), with the Nyquist bin of an even n weighted 1/2 (it is its own mirror image).
    """
    p = V.finite_array("profiles", profiles)
    if p.ndim == 1:
        p = p[None, :]
    L = V.positive("length", length)
    n = p.shape[1]
    a = np.fft.rfft(p, axis=1) / n
    a2 = np.mean(np.abs(a) ** 2, axis=0)
    q = 2 * math.pi * np.fft.rfftfreq(n, d=L / n)
    C = a2 * L / (2 * math.pi)
    return q[1:], C[1:]


def generate_surface(psd: SelfAffinePSD, shape, size, *, seed, truncate: bool = False,
                     amplitudes: str = "random-phase") -> Surface:
    """Draw a periodic surface from ``psd`` by FFT filtering.

    Parameters
    ----------
    psd : SelfAffinePSD
    shape : (nx, ny)
        Grid points along x and y (any sizes >= 2, odd included).
    size : (Lx, Ly)
        Cell size in m.
    seed : int
        Seed of ``numpy.random.default_rng``; the same seed gives the same
        surface bit for bit on one machine.
    truncate : bool
        Allow a grid that cannot resolve [q0, q1]; the spectrum is then cut at
        the grid and ``surface.psd_effective`` holds the cut spectrum.
    amplitudes : {"random-phase", "gaussian"}
        ``"random-phase"``: |a_q|^2 = C(q) dq^2 exactly, random phases (the sample
        h_rms equals the discrete PSD sum to round-off);  ``"gaussian"``:
        complex Gaussian amplitudes (the true Gaussian random process).

    The phases (and Gaussian amplitudes) come from the FFT of real white noise,
    which makes the spectrum Hermitian by construction, self-conjugate modes included.
    """
    if not isinstance(psd, SelfAffinePSD):
        raise ValueError(f"psd must be a SelfAffinePSD, got {type(psd).__name__}")
    nx, ny = V.pair("shape", shape, kind=V.integer, lo=2)
    size = V.pair("size", size)
    seed = V.integer("seed", seed, lo=0)
    V.choice("amplitudes", amplitudes, AMPLITUDES)
    spec = psd.on_grid((nx, ny), size, truncate=truncate)
    res = psd.resolution((nx, ny), size)
    rng = np.random.default_rng(seed)
    noise = rng.standard_normal((nx, ny))
    fft = plan((nx, ny))
    Z = fft.forward(noise)
    amp = np.sqrt(spec.C * spec.dq2) * (nx * ny)
    if amplitudes == "random-phase":
        mag = np.abs(Z)
        Z = np.divide(Z, mag, out=np.ones_like(Z), where=mag > 0)
    else:
        Z = Z / math.sqrt(nx * ny)
    heights = fft.backward(amp * Z)
    eff = psd if res["resolved"] else psd.truncated(q0=res["q0_eff"], q1=res["q1_eff"])
    return Surface(heights=heights, size=size, psd=psd, psd_effective=eff, seed=seed, amplitudes=amplitudes,
                   truncated=not res["resolved"],
                   info=dict(q0_eff=eff.q0, q1_eff=eff.q1, source="generate_surface"))


def _unit_factor(unit) -> float:
    table = {"m": 1.0, "mm": 1e-3, "um": 1e-6, "µm": 1e-6, "nm": 1e-9, "pm": 1e-12, "km": 1e3}
    if unit not in table:
        raise ValueError(f"unit = {unit!r} of the topography file is not one of {sorted(table)}")
    return table[unit]
