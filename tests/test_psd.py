import math

import numpy as np
import pytest
from scipy import integrate

from homog import SelfAffinePSD, psd_1d_from_2d, psd_2d_from_1d
from homog.errors import UnresolvedSpectrum

from .conftest import REFERENCE, grid_for, small_psd


def radial_quad(psd, n):
    """2 pi int q^(n+1) C_iso dq by adaptive quadrature in log q, split at the band edges."""
    f = lambda lq: math.exp((n + 2) * lq) * float(psd.C_iso(math.exp(lq)))  # noqa: E731
    edges = np.log([psd.q0, psd.qr, psd.q1])
    return 2 * math.pi * sum(integrate.quad(f, a, b, epsabs=0, epsrel=1e-13, limit=200)[0]
                             for a, b in zip(edges[:-1], edges[1:]))


@pytest.mark.parametrize("hurst", [0.3, 0.8, 1.0])
@pytest.mark.parametrize("n", [0, 2, 4])
def test_analytic_moments_match_quadrature(n, hurst):
    p = SelfAffinePSD(**dict(REFERENCE, hurst=hurst))
    # closed forms vs QUADPACK at epsrel 1e-13: agreement to 1e-10 leaves room for quad round-off only
    assert p.moment(n) == pytest.approx(radial_quad(p, n), rel=1e-10)


def test_reference_psd_matches_paper(reference_psd):
    # docs/theory.md §Spectrum [exact]: C0 = 3.537e-24 m^4 and rms slope 2.4535 (paper: "2.45")
    assert reference_psd.C0 == pytest.approx(3.537e-24, rel=1e-3)
    assert reference_psd.rms_slope == pytest.approx(2.4535, abs=5e-5)
    assert reference_psd.hrms == pytest.approx(1e-6, rel=1e-14)
    # H = 0.6 and 0.4 give slopes 13.3 and 78.5 (docs/theory.md §Spectrum, quoted to 3 digits)
    assert reference_psd.with_(hurst=0.6, hrms=1e-6).rms_slope == pytest.approx(13.3, abs=0.05)
    assert reference_psd.with_(hurst=0.4, hrms=1e-6).rms_slope == pytest.approx(78.5, abs=0.05)


def test_nayak_numbers_of_the_reference_psd(reference_psd):
    # docs/theory.md §Paper errata: the paper's formulas give beta = 0.14 nm and beta n h_rms = 43 (not the quoted 2 nm / 625)
    assert reference_psd.asperity_radius == pytest.approx(0.14e-9, rel=0.02)
    assert reference_psd.asperity_radius * reference_psd.asperity_density * reference_psd.hrms == \
        pytest.approx(43, rel=0.02)


def test_solve_q1_for_rms_slope():
    p = SelfAffinePSD(q0=2e3, qr=2e5, q1=None, hurst=0.8, hrms=0.6e-6, rms_slope=1.3)
    assert p.rms_slope == pytest.approx(1.3, rel=1e-12)
    assert p.hrms == pytest.approx(0.6e-6, rel=1e-14)
    amp = SelfAffinePSD(q0=2e3, qr=2e5, q1=1e8, hurst=0.8, rms_slope=1.3)
    assert amp.rms_slope == pytest.approx(1.3, rel=1e-14)
    with pytest.raises(ValueError, match="rms_slope"):
        SelfAffinePSD(q0=2e3, qr=2e5, q1=None, hurst=0.8, hrms=1e-6, rms_slope=1e-4)


@pytest.mark.parametrize("gamma", [0.1, 0.125, 1.0, 8.0, 10.0])
@pytest.mark.parametrize("anisotropy", ["angular", "elliptic"])
def test_D_and_moments_by_2d_quadrature(gamma, anisotropy):
    p = SelfAffinePSD(q0=1e3, qr=1e4, q1=1e5, hurst=0.7, hrms=1e-6, tripp=gamma, anisotropy=anisotropy)

    def polar(f):  # int d^2q f(q, phi) C(q, phi) over the quarter plane x 4 (C is even in qx and qy)
        def inner(phi):
            c, s = math.cos(phi), math.sin(phi)
            g = lambda lq: math.exp(2 * lq) * f(math.exp(lq), phi) * float(p(math.exp(lq) * c, math.exp(lq) * s))  # noqa
            # radial band edges along this direction (the elliptic construction stretches them)
            k = math.sqrt(gamma * c * c + s * s / gamma) if anisotropy == "elliptic" else 1.0
            edges = np.log([p.q0 / k, p.qr / k, p.q1 / k])
            return sum(integrate.quad(g, a, b, epsabs=0, epsrel=1e-11, limit=200)[0]
                       for a, b in zip(edges[:-1], edges[1:]))
        return 4 * integrate.quad(inner, 0, math.pi / 2, epsabs=0, epsrel=1e-9, limit=200)[0]

    m0 = polar(lambda q, phi: 1.0)
    # 2-D adaptive quadrature with epsrel 1e-9 (outer): 1e-7 covers its error, jumps at the band edges included
    assert m0 == pytest.approx(p.h2, rel=1e-7)
    assert polar(lambda q, phi: math.cos(phi) ** 2) / m0 == pytest.approx(1 / (1 + gamma), rel=1e-7)
    assert p.D == 1 / (1 + gamma)
    assert polar(lambda q, phi: q * q) == pytest.approx(p.m2, rel=1e-7)
    m2x, m2y = p.m2_directional
    assert polar(lambda q, phi: (q * math.cos(phi)) ** 2) == pytest.approx(m2x, rel=1e-7)
    assert polar(lambda q, phi: q ** 4) == pytest.approx(p.m4, rel=1e-7)


def test_angular_construction_keeps_angular_average():
    iso = SelfAffinePSD(q0=1e3, qr=1e4, q1=1e5, hurst=0.8, hrms=1e-6)
    for g in (0.1, 8.0):
        a = iso.with_(tripp=g)
        assert (a.hrms, a.rms_slope, a.m4) == (iso.hrms, iso.rms_slope, iso.m4)
        q = np.geomspace(1e3, 1e5, 7)
        phi = np.linspace(0, 2 * np.pi, 20001)[:-1]
        avg = a(q[:, None] * np.cos(phi), q[:, None] * np.sin(phi)).mean(axis=1)
        # periodic trapezoid rule on a smooth periodic weight converges exponentially
        np.testing.assert_allclose(avg, iso.C_iso(q), rtol=1e-12)


def test_elliptic_slope_growth():
    iso = SelfAffinePSD(q0=1e3, qr=1e4, q1=1e5, hurst=0.8, hrms=1e-6)
    e = iso.with_(tripp=4.0, anisotropy="elliptic")
    assert e.hrms == pytest.approx(iso.hrms, rel=1e-14)
    assert e.m2 == pytest.approx(iso.m2 * (4 + 0.25) / 2, rel=1e-14)


def test_1d_2d_round_trip():
    p = SelfAffinePSD(q0=1e4, qr=1e5, q1=1e7, hurst=0.8, hrms=1e-6)
    q = np.geomspace(1.2e4, 8e6, 5)
    c1 = p.psd_1d(q)
    # forward Abel transform = the 2-D PSD's own line integral (same integral, two codes): round-off level
    np.testing.assert_allclose(psd_1d_from_2d(q, p.C_iso, q_max=p.q1, breakpoints=(p.q0, p.qr)), c1, rtol=1e-10)
    back = psd_2d_from_1d(q, lambda k: p.psd_1d(k)[0], q_max=p.q1, breakpoints=(p.q0, p.qr))
    # measured: <= 5e-8 (central-difference derivative near the q1 square-root edge dominates)
    np.testing.assert_allclose(back, p.C_iso(q), rtol=2e-7)
    # integral of the two-sided 1-D PSD is the mean square
    lk = np.linspace(math.log(10.0), math.log(p.q1), 300)
    ks = np.exp(lk)
    # trapezoid in log k on 300 points over 6 decades: measured error 3e-4 (kinks at q0, qr, q1)
    assert 2 * np.trapezoid(p.psd_1d(ks) * ks, lk) == pytest.approx(p.h2, rel=1e-3)


def test_2d_from_sampled_line_scan_psd():
    p = SelfAffinePSD(q0=1e4, qr=1e5, q1=1e7, hurst=0.8, hrms=1e-6)
    ks = np.geomspace(1e5, p.q1 * (1 - 1e-9), 400)
    q = np.geomspace(2e5, 2e6, 5)
    back = psd_2d_from_1d(q, (ks, p.psd_1d(ks)))
    # monotone cubic in log-log on 400 points: measured error ~1e-5 in the power-law range
    np.testing.assert_allclose(back, p.C_iso(q), rtol=1e-4)


@pytest.mark.parametrize("kw, name", [
    (dict(hurst=0.0), "hurst"), (dict(hurst=1.2), "hurst"), (dict(hurst=float("nan")), "hurst"),
    (dict(q0=3e5), "q0"), (dict(qr=1e10), "qr"), (dict(tripp=0.0), "tripp"), (dict(tripp=-2.0), "tripp"),
    (dict(hrms=-1e-6), "hrms"), (dict(q0=-1.0), "q0"), (dict(anisotropy="separable"), "anisotropy"),
    # amplitudes whose C0 leaves float64 (hrms^2 overflowed with an OverflowError, or underflowed to C0 = 0)
    (dict(hrms=1e300), "hrms = 1e\\+300"), (dict(hrms=1e-300), "hrms = 1e-300"),
])
def test_bad_input_names_the_parameter(kw, name):
    with pytest.raises(ValueError, match=name):
        SelfAffinePSD(**dict(REFERENCE, **kw))


def test_unresolved_grid_raises_with_required_shape():
    p = small_psd()
    shape, size = grid_for(p)
    p.on_grid(shape, size)  # resolved
    small = (shape[0] // 2, shape[1] // 2)
    with pytest.raises(UnresolvedSpectrum, match="would resolve") as e:
        p.on_grid(small, size)
    assert e.value.required_shape[0] >= 2 * math.ceil(p.q1 * size[0] / (2 * math.pi))
    p.on_grid(e.value.required_shape, size)  # the suggested grid does resolve it
    with pytest.raises(UnresolvedSpectrum, match="too small for q0"):
        p.on_grid(shape, (size[0] / 20, size[1] / 20))
