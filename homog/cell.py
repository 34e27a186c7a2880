"""The computational cell: a periodic grid that represents a spectrum to a requested accuracy.

Two lengths decide a cell (docs/rim.md, "The cell of an anisotropic surface"):

* **resolution** -- grid points per shortest wavelength 2 pi / q1.  The cell problems are second order in the
  cell size, so the points per wavelength go as accuracy^(-1/2): 8 at accuracy 0.05 (the planner's rule since
  the first scenes);
* **extent** -- the cell must hold the surface's longest correlation length several times.  With the
  Tripp-number construction of homog.psd (angular weight gamma / (gamma^2 cos^2 + sin^2)) the power at a
  wavenumber q lies within an angle ~1/gamma of the y axis for gamma > 1, so the structures are ~gamma times
  longer along x than along y, up to gamma times the roll-off wavelength 2 pi / q0.  A square cell of one
  roll-off wavelength then holds one correlation length along x, and channels run straight through the
  periodic cell: measured for gamma = 8 (q0 = 2e3, qr = 4 q0, q1 = 16 q0, H = 0.8, p = 0.08 E_r rms slope,
  cells of Lx x Ly roll-off wavelengths, 4 seeds, 128 points per roll-off wavelength), phi_p,xx =
  2.03 +- 0.22 (1 x 1), 1.00 +- 0.20 (2 x 1), 0.69 +- 0.10 (4 x 1), 0.74 +- 0.05 (8 x 1), 0.74 +- 0.04 (16 x 1),
  0.64 +- 0.05 (32 x 1), 0.72 +- 0.03 (8 x 2); phi_s -0.35 / -0.47 / -0.51 / -0.50 / -0.51 / -0.52 / -0.51.
  gamma = 1/8 mirrors it (phi_p,yy 1.95 +- 0.47 / 1.23 +- 0.09 / 0.78 +- 0.20 / 0.66 +- 0.04 / 0.64 +- 0.05 in
  1 x 1 ... 1 x 16); at gamma = 1, 1 x 1 / 2 x 2 / 4 x 4 give phi_p,xx 0.214 +- 0.030 / 0.232 +- 0.025 /
  0.216 +- 0.013 (within the sampling error; u/h_rms 0.743 / 0.728 / 0.732, the one-wavelength cell 1.5 % high).
  The cell is therefore ceil(max(1, gamma / 2)) roll-off wavelengths along x and ceil(max(1, 1 / (2 gamma)))
  along y (the mirror rule for gamma < 1): 4 x 1 at gamma = 8, which lies within its sampling error of the
  4x longer cell (tests/test_rim.py).  ``python -m benchmarks cellsize`` repeats the study.

A spectrum that would need more than ``max_points`` points along the cell's shorter side is truncated at the
grid (q1 lowered to what the grid resolves), and the cell says so.  The cap is on the shorter side so that
every Tripp number of a family resolves the same q1: an elongated cell has proportionally more points along
its long side (and costs that much more).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from . import validate as V
from .psd import SelfAffinePSD

__all__ = ["Cell", "choose_cell", "extent"]


@dataclass(frozen=True)
class Cell:
    """A periodic computational cell: ``shape`` (nx, ny) points, ``size`` (Lx, Ly) in m, ``q1`` (1/m) the
    largest wavenumber it resolves at ``points_per_wavelength``, ``truncated`` whether that is below the
    spectrum's own q1, and ``wavelengths`` (Lx, Ly) in roll-off wavelengths 2 pi / q0."""

    shape: tuple
    size: tuple
    q1: float
    truncated: bool
    points_per_wavelength: int
    wavelengths: tuple

    def as_params(self) -> dict:
        return dict(shape=list(self.shape), size=list(self.size), q1_used=self.q1, truncated=self.truncated,
                    points_per_wavelength=self.points_per_wavelength, wavelengths=list(self.wavelengths))


def points_per_wavelength(accuracy: float) -> int:
    """Grid points per shortest wavelength for a requested relative accuracy (8 at 0.05, as accuracy^-1/2)."""
    accuracy = V.real("accuracy", accuracy, lo=0.0, hi=1.0, lo_open=True)
    return math.ceil(8 * math.sqrt(0.05 / accuracy))


def extent(tripp: float) -> tuple:
    """Roll-off wavelengths (kx, ky) per side of the cell for Tripp number ``tripp`` (module docstring)."""
    g = V.positive("tripp", tripp)
    return math.ceil(max(1.0, g / 2) - 1e-12), math.ceil(max(1.0, 1 / (2 * g)) - 1e-12)


def choose_cell(psd: SelfAffinePSD, *, accuracy=0.05, max_points=2048, wavelengths=None) -> Cell:
    """The cell for ``psd`` at ``accuracy`` (see the module docstring for the rules and their measurements).

    wavelengths : (kx, ky) roll-off wavelengths per side, to override the extent rule (e.g. for a cell-size
                  convergence study); default from the Tripp number
    max_points : the most grid points along the shorter side; beyond it the spectrum is truncated at the grid
    """
    if not isinstance(psd, SelfAffinePSD):
        raise ValueError(f"psd must be a SelfAffinePSD, got {type(psd).__name__}")
    ppw = points_per_wavelength(accuracy)
    max_points = V.integer("max_points", max_points, lo=16)
    if wavelengths is None:
        kx, ky = extent(psd.tripp)
    else:
        kx, ky = V.pair("wavelengths", wavelengths, kind=V.integer, lo=1)
    lam0 = 2 * math.pi / psd.q0
    size = (kx * lam0, ky * lam0)
    # points per side to resolve q1 at ppw points per wavelength (even sizes: the FFT plans like them)
    want = [ppw * L * psd.q1 / (2 * math.pi) for L in size]
    q1 = psd.q1
    if min(want) > max_points:
        q1 = 2 * math.pi * max_points / (ppw * min(size))
    # (the 1e-9 keeps a product that is an integer up to round-off from rounding up to the next even size)
    shape = tuple(max(16, 2 * math.ceil(ppw * L * q1 / (4 * math.pi) - 1e-9)) for L in size)
    return Cell(shape=shape, size=size, q1=q1, truncated=q1 < psd.q1, points_per_wavelength=ppw,
                wavelengths=(kx, ky))
