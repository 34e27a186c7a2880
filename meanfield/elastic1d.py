"""The 1-D elastic operator of a line contact: surface deflection of an elastic half-space under a line load.

Plane strain, reduced modulus E_r (docs/theory.md, §Conventions): a pressure p(x) on the surface of the
half-space lowers it by

    w(x) = -(2 / (pi E_r)) int p(x') ln|x - x'| dx'     (up to a constant, taken up by the rigid approach u0)

(Johnson, *Contact Mechanics*, eq. 2.25b), the elastic term of the paper's eq 4.  On a mesh the pressure is
piecewise linear (hat functions on the nodes) and the kernel's integrals over each segment are exact
(:func:`log_kernel`), so the operator has no quadrature error of its own: the deflection of any
piecewise-linear pressure is exact to round-off (``tests/test_linecontact.py``).

``meanfield.ehl`` evaluates the derivative of the same integral (a Hilbert transform) on its own mesh, on
purpose: it is the independent reference the line contact is tested against, so it shares no code with it.
"""
from __future__ import annotations

import math

import numba
import numpy as np

__all__ = ["log_kernel", "ElasticLine"]


def log_kernel(X, at=None):
    """K[i, j] = int hat_j(t) ln|x_i - t| dt for the hat functions on the nodes X (exact), at the points
    x = ``at`` (default: the nodes themselves).  Any consistent length unit; K is in that unit.

    Each segment [a, b] (h = b - a) is integrated in its own coordinate s = (t - a) / h with d = a - x:
    h int_0^1 (1 - s, s) ln|d + h s| ds.  Near the segment (|h / d| >= NEAR) by the antiderivatives of ln|u| and
    u ln|u| in u = d + h s, whose cancellation is at most ~ (1 + 1 / NEAR)^2; far from it as ln|d| / 2 plus the
    power series of int (1 - s, s) ln(1 + r s) ds in r = h / d, without cancellation.  The global antiderivatives
    F(X_j - x) lost (|x| / h)^2 in round-off: 2e-6 relative at the far-field points of a random 801-node mesh
    against 40-digit quadrature (measured; tests/test_linecontact.py).  A numba loop: the line contact builds a mesh
    per speed and level, and the numpy loop over segments was 40 % of an adaptive Stribeck curve (measured)."""
    X = np.ascontiguousarray(X, dtype=float)
    at = X if at is None else np.ascontiguousarray(at, dtype=float)
    if X.ndim != 1 or X.size < 2 or at.ndim != 1:
        raise ValueError(f"X (shape {X.shape}) must be 1-D with at least 2 nodes, at (shape {at.shape}) 1-D")
    if not np.all(np.diff(X) > 0):
        raise ValueError(f"X must be strictly increasing: its smallest step is {np.diff(X).min()!r} (allowed > 0)")
    return _log_kernel(X, at)


NEAR = 0.125  # |h / d| from which a segment is integrated by antiderivatives (cancellation <= 81, i.e. ~1e-14)
# series terms: |r|^k / k^2 < 1e-17 for |r| < NEAR needs k <= 16
_SERIES = 17


@numba.njit(cache=True)
def _log_kernel(X, at):
    n, m = X.size, at.size
    K = np.zeros((m, n))
    for i in range(m):
        x = at[i]
        for seg in range(n - 1):
            a = X[seg]
            h = X[seg + 1] - a
            d = a - x
            if abs(d) * NEAR > h:  # far: ln|d| + ln(1 + r s), series of the weighted integrals of ln(1 + r s)
                r = h / d
                J0 = 0.0  # int_0^1 ln(1 + r s) ds = sum (-1)^(k+1) r^k / (k (k + 1))
                J1 = 0.0  # int_0^1 s ln(1 + r s) ds = sum (-1)^(k+1) r^k / (k (k + 2))
                for k in range(_SERIES, 0, -1):  # Horner, smallest terms first
                    sg = 1.0 if k % 2 == 1 else -1.0
                    J0 = J0 * r + sg / (k * (k + 1.0))
                    J1 = J1 * r + sg / (k * (k + 2.0))
                J0 *= r
                J1 *= r
                L = math.log(abs(d))
                fall = h * (0.5 * L + J0 - J1)
                rise = h * (0.5 * L + J1)
            else:  # near: G0 = int ln|d + h s| ds, G1 = int s ln|d + h s| ds from the antiderivatives in u
                ua, ub = d, d + h
                f0a = 0.0 if ua == 0.0 else ua * math.log(abs(ua)) - ua
                f0b = 0.0 if ub == 0.0 else ub * math.log(abs(ub)) - ub
                f1a = 0.0 if ua == 0.0 else 0.5 * ua * ua * math.log(abs(ua)) - 0.25 * ua * ua
                f1b = 0.0 if ub == 0.0 else 0.5 * ub * ub * math.log(abs(ub)) - 0.25 * ub * ub
                G0 = (f0b - f0a) / h
                G1 = ((f1b - f1a) - d * (f0b - f0a)) / (h * h)
                fall = h * (G0 - G1)
                rise = h * G1
            K[i, seg] += fall
            K[i, seg + 1] += rise
    return K


class ElasticLine:
    """The elastic operator on one mesh of scaled nodes X (x = ell X).

    ``K`` is the log kernel on the nodes, ``kernel_at(Xq)`` the kernel of the same hat functions at other points
    (the far fields' deflection).  ``coupling(ell, E_r, pressure_scale, gap_scale)`` is the dimensionless factor
    kel with which a scaled pressure P (p = pressure_scale P) deflects the scaled gap (u = gap_scale U):
    U_elastic = -kel K P.  Built once per mesh; immutable after construction."""

    def __init__(self, X):
        self.X = np.asarray(X, dtype=float)
        self.X.setflags(write=False)
        self.K = log_kernel(self.X)
        self.K.setflags(write=False)

    def kernel_at(self, Xq):
        return log_kernel(self.X, at=Xq)

    @staticmethod
    def coupling(*, ell, E_r, pressure_scale, gap_scale):
        """kel = 2 ps ell / (pi E_r delta): the scaled form of -(2/(pi E_r)) int p ln|x - x'| dx'."""
        return 2 * pressure_scale * ell / (math.pi * E_r * gap_scale)
