"""Whole spectra band by band, contact and flow (homog.multiscale_spectrum): two bands on their own cells against
the direct solve of a surface of the same spectrum (other realizations: tolerances from the measured seed scatter
and bias), the contact part against multiband_psd_contact, one band against band_table, the open-pocket column
against composite_cell_factors, the content key, the HDF5 round trip, realizations and bad input."""
import math

import numpy as np
import pytest

from homog import SelfAffinePSD, defaults, generate_surface
from homog.contact import ContactSolver
from homog.multiscale import InterfaceContactSolver, _warm_sweep, multiband_psd_contact, spectrum_bands
from homog.multiscale_flow import band_table, composite_cell_factors
from homog.multiscale_spectrum import (_phi_fs_open, band_key, band_step, band_surface, multiscale_table,
                                       read_band_table, write_band_table)
from homog.reynolds import cell_factors

L = 1e-3
K = 2 * math.pi / L
E_R = 1e7
# the configuration of docs/multiscale.md, "Bands on their own cells against direct solves": cell 128 gives the
# bands [8, 32) 2pi/L on L/2 and [2, 8) 2pi/L on 2L, both 128^2; the direct solve is one 256^2 surface on L
PSD = SelfAffinePSD(q0=2 * K, qr=4 * K, q1=32 * K, hurst=0.8, hrms=1e-6)
LOADS = (0.005, 0.01, 0.02)  # E_r rms_slope: A/A0 ~ 0.012 / 0.025 / 0.048 (direct phi_p ~ 0.73 / 0.66 / 0.57)
BAND_N = 10
GC = defaults.gap_cutoff(PSD.hrms)
SEEDS = (0, 1, 2, 3)
# measured on 12 seeds (0-11) of exactly this comparison (docs/multiscale.md, "Whole spectra: multiscale_table",
# validation table): per load, the mean of (multiscale / direct - 1) over the seeds -- the bias of two bands on
# their own cells, with the sampling of the direct 256^2 cell -- and the sd of that error between seeds.  phi_s as
# the difference multiscale - direct.  Different realizations on both sides, so a test can only ask for the mean
# of its seeds to lie within 3 standard errors (3 sd / sqrt(4)) of the measured bias.
BIAS = dict(u=(-0.002, -0.002, -0.006), area=(0.054, 0.030, 0.021), phi_p=(-0.047, -0.075, -0.123),
            phi_s=(-0.073, -0.090, -0.101))
SD = dict(u=(0.027, 0.027, 0.023), area=(0.124, 0.088, 0.049), phi_p=(0.067, 0.089, 0.119),
          phi_s=(0.049, 0.052, 0.053))


@pytest.fixture(scope="module")
def two_bands():
    P = [f * E_R * PSD.rms_slope for f in LOADS]
    seen = []
    tables = [multiscale_table(PSD, E_r=E_R, pressures=P, cell=128, band_n=BAND_N, seed=sd, gap_cutoff=GC,
                               progress=seen.append if sd == 0 else None) for sd in SEEDS]
    return P, tables, seen


def _direct(seed, P):
    s = generate_surface(PSD, (256, 256), (L, L), seed=seed)
    hw = ContactSolver(s.heights, s.size, E_r=E_R)
    prev, out = None, []
    for p in P:
        prev = hw.solve(pressure=p, initial=None if prev is None else prev.pressure)
        out.append(cell_factors(prev, hrms=s.hrms(), gap_cutoff=GC))
    return out


def test_two_bands_on_own_cells_agree_with_the_direct_solve(two_bands):
    P, tables, seen = two_bands
    T = tables[0]
    assert [(b["q_lo"] / K, b["q_hi"] / K) for b in T.params["bands"]] == [(8.0, 32.0), (2.0, 8.0)]
    assert [d["index"] for d in seen] == [0, 1] and T.params["realizations"] == 1
    assert np.all(T.errors["phi_s"] == 0) and "not an estimate" in T.params["errors"]
    assert list(T.p_cont) == sorted(P)
    err = {k: np.zeros((len(SEEDS), len(P))) for k in BIAS}
    for j, (sd, T) in enumerate(zip(SEEDS, tables)):
        for i, f in enumerate(_direct(sd, P)):
            c = T.columns
            err["u"][j, i] = T.mean_gap[i] / f.mean_gap - 1
            err["area"][j, i] = c["area_fraction"][i] / f.area_fraction - 1  # contact + rim on both sides
            err["phi_p"][j, i] = (c["phi_p_xx"][i] + c["phi_p_yy"][i]) / (f.phi_p[0, 0] + f.phi_p[1, 1]) - 1
            err["phi_s"][j, i] = c["phi_s"][i] - f.phi_s
    for k in BIAS:
        for i in range(len(P)):
            half = 3 * SD[k][i] / math.sqrt(len(SEEDS))
            assert abs(err[k][:, i].mean() - BIAS[k][i]) < half, (k, LOADS[i], err[k][:, i])
    # what the windows exclude: a coarse cell that ignores the finer band's flow lies 0.13-0.15 ABOVE the direct
    # phi_s (docs/multiscale.md, test configuration), outside every phi_s window here (upper ends <= +0.006)


def test_the_contact_part_is_multiband_psd_contact(two_bands):
    # the same bands, seeds, law rows and warm load paths: the recursion's contact is multiband_psd_contact's
    # (band_table's hard-wall path is interface_law's), so the mean local gaps agree to the Newton tolerance
    # (residual 1e-9 of the force balance; measured agreement to round-off)
    P, tables, _ = two_bands
    T = tables[0]
    r = multiband_psd_contact(PSD, E_r=E_R, pressures=sorted(P), cell=128, seed=0, band_n=BAND_N)
    ref = np.array([x.mean_gap for x in r.results])
    # the table's mean_gap is the composite's <max(g, 0)>: equal to the contact's <g> where no cell closes
    assert np.allclose(T.mean_gap, ref, rtol=1e-8, atol=0)
    assert np.allclose(T.columns["contact_area"], [x.area_fraction for x in r.results], rtol=1e-8)
    assert T.params["bands"][1]["hrms"] == pytest.approx(r.bands[1]["hrms"], rel=1e-12)


def test_one_band_is_band_table_exactly():
    # a spectrum that fits one band: the recursion is band_table of that band's surface at the user's pressures
    psd = SelfAffinePSD(q0=2 * K, qr=4 * K, q1=8 * K, hurst=0.8, hrms=1e-6)
    bands = spectrum_bands(psd, cell=64, points_per_wavelength=8, wavelengths=2)
    assert len(bands) == 1
    P = [f * E_R * psd.rms_slope for f in (0.01, 0.03)]
    T = multiscale_table(psd, E_r=E_R, pressures=P, cell=64, wavelengths=2, band_n=8, gap_cutoff=GC, seed=3)
    s = band_surface(psd, dict(bands[0], index=0), seed=3)
    ref = band_table(generate_surface(psd, bands[0]["shape"], bands[0]["size"], seed=3000), E_r=E_R,
                     pressures=P, gap_cutoff=GC).table
    assert np.array_equal(s.heights, generate_surface(psd, bands[0]["shape"], bands[0]["size"], seed=3000).heights)
    assert np.array_equal(T.mean_gap, ref.mean_gap)
    for k in ref.columns:
        assert np.array_equal(T.columns[k], ref.columns[k]), k


def _smooth_finer_band(q_lo, *, hf=1e-12, lam=1e-7):
    """A finer band without roughness (docs/theory.md, §Asymptotes: the limits of the factors far from contact):
    phi_p = phi_fp = phi_f = 1, phi_s = phi_fs = 0 on every row, and an exponential traction-separation law
    p = 0.1 E_r exp(-g / lam) (monotone, so the coarse contact is convex).  The table's rows span every coarse gap
    the loads below reach, so the factors are read inside it (constant columns: PCHIP is exact)."""
    from homog import FactorTable, InterfaceLaw
    from homog.multiscale_flow import BandTable

    gl = np.geomspace(1e-8, 2e-6, 40)
    law = InterfaceLaw(mean_gap=gl, pressure=0.1 * E_R * np.exp(-gl / lam), area_fraction=1e-3 * np.exp(-gl / lam),
                       hrms=hf)
    g = np.geomspace(1e-10, 1e-3, 60)
    one, zero = np.ones_like(g), np.zeros_like(g)
    cols = dict(p_cont=0.1 * E_R * np.exp(-np.minimum(g, 2e-6) / lam), area_fraction=1e-12 * one, phi_p_xx=one,
                phi_p_yy=one, phi_p_xy=zero, phi_s=zero, phi_f=one, phi_fs=zero, phi_fs_open=zero, phi_fp=one,
                perc_x=one, perc_y=one)
    t = FactorTable(mean_gap=g, hrms=hf, columns=cols, errors={k: zero for k in cols}, D=2.2, case="A",
                    params=dict(band=dict(q_lo=q_lo), key="smooth"))
    return BandTable(law=law, table=t, seconds={})


def test_a_smooth_finer_band_gives_the_coarse_cell_of_its_own_gap():
    # with a smooth finer band the band step's factors are cell_factors' of the coarse gap field the step's
    # contact produced (phi_f and phi_fs at their grid values: a local mean separation has no rim), with h_rms the
    # union's (the smooth band adds 1e-12 m in quadrature); round-off of the face formulas (the composite against
    # cell_factors measured <= 1e-11, tests/test_multiscale_flow.py).  Case B of the coarsest band too
    psd = SelfAffinePSD(q0=2 * K, qr=4 * K, q1=16 * K, hurst=0.8, hrms=1e-6)
    spec = dict(spectrum_bands(psd, cell=64, points_per_wavelength=8, wavelengths=2)[1], index=1)
    fine = _smooth_finer_band(spec["q_hi"])
    s = band_surface(psd, spec, seed=4)
    P = [f * E_R * psd.rms_slope for f in (0.02, 0.01)]
    res = _warm_sweep(InterfaceContactSolver(s.heights, s.size, E_r=E_R, law=fine.law), sorted(P))
    assert all(r.gap.min() > 0 for r in res)
    hrms = math.hypot(1e-12, s.hrms())
    for case in ("A", "B"):
        bt = band_step(spec, fine, psd=psd, E_r=E_R, seed=4, gap_cutoff=GC, pressures=P, case=case, pockets="open")
        t = bt.table
        assert t.hrms == hrms and t.case == case and list(t.p_cont) == sorted(P)
        for i, r in enumerate(res):
            f = cell_factors(r.gap, s.size, hrms=hrms, gap_cutoff=0.0, case=case)
            assert t.mean_gap[i] == pytest.approx(f.mean_gap, rel=1e-12)
            assert t.columns["contact_area"][i] == pytest.approx(r.area_fraction, rel=1e-12)
            for name, ref in (("phi_p_xx", f.phi_p[0, 0]), ("phi_p_yy", f.phi_p[1, 1]),
                              ("phi_p_xy", 0.5 * (f.phi_p[0, 1] + f.phi_p[1, 0])), ("phi_s", f.phi_s),
                              ("phi_fp", f.phi_fp), ("phi_fs", f.phi_fs_grid), ("phi_fs_open", f.phi_fs_grid),
                              ("phi_f", f.phi_f_grid)):
                assert t.columns[name][i] == pytest.approx(ref, rel=1e-10, abs=1e-12), (case, name)


def test_open_pocket_column_is_the_composite_with_pockets_open():
    # the composite's phi_fs_open (coarse face sum + the local term read from the finer open limit) against
    # composite_cell_factors(pockets="open") on the same coarse gap: the same formula computed twice, to round-off
    psd = SelfAffinePSD(q0=2 * K, qr=4 * K, q1=16 * K, hurst=0.8, hrms=1e-6)
    bands = spectrum_bands(psd, cell=64, points_per_wavelength=8, wavelengths=2)
    fine = band_step(dict(bands[0], index=0), None, psd=psd, E_r=E_R, seed=1, gap_cutoff=GC, band_n=8)
    s = band_surface(psd, dict(bands[1], index=1), seed=1)
    (r,) = _warm_sweep(InterfaceContactSolver(s.heights, s.size, E_r=E_R, law=fine.law),
                       [0.01 * E_R * psd.rms_slope])
    closed = composite_cell_factors(r.gap, s.size, fine=fine.table, hrms=psd.hrms, pockets="closed")
    opened = composite_cell_factors(r.gap, s.size, fine=fine.table, hrms=psd.hrms, pockets="open")
    from homog.multiscale_flow import _open_pocket_table

    got = _phi_fs_open(closed, r.gap, _open_pocket_table(fine.table, "open"), "A")
    assert got == pytest.approx(opened.phi_fs, rel=1e-12)
    assert closed.phi_fs_coarse == pytest.approx(opened.phi_fs_coarse, rel=1e-12)


def test_the_key_changes_with_every_input_and_only_with_them(two_bands):
    _, tables, _ = two_bands
    T = tables[0]
    spec = dict(spectrum_bands(PSD, cell=128)[1], index=1)
    base = dict(finer_key="abc", E_r=E_R, seed=0, pressures=None, band_n=10, gap_cutoff=GC, case="A",
                pockets="patch", tol=None)
    k0 = band_key(PSD, spec, **base)
    assert band_key(PSD, dict(spec), **dict(base)) == k0  # a pure function of its inputs
    changes = [("finer_key", "abd"), ("E_r", E_R * (1 + 1e-15)), ("seed", 1), ("pressures", [1.0, 2.0]),
               ("band_n", 11), ("gap_cutoff", GC * 2), ("case", "B"), ("pockets", "closed"), ("tol", 1e-8)]
    keys = {band_key(PSD, spec, **dict(base, **{k: v})) for k, v in changes}
    assert len(keys) == len(changes) and k0 not in keys
    assert band_key(PSD.with_(hurst=0.7), spec, **base) != k0
    assert band_key(PSD, dict(spec, size=[x * 2 for x in spec["size"]]), **base) != k0
    assert band_key(PSD, dict(spec, shape=[256, 256]), **base) != k0
    # the stored key is the one of the step's inputs, and chains the finer band's
    P = sorted(T.params["inputs"])
    bands = spectrum_bands(PSD, cell=128)
    kw = dict(E_r=E_R, seed=0, band_n=BAND_N, gap_cutoff=GC, pockets="patch", tol=None)
    k_fine = band_key(PSD, dict(bands[0], index=0), finer_key=None, pressures=None, case="A", **kw)
    assert T.params["keys"] == [band_key(PSD, dict(bands[1], index=1), finer_key=k_fine, pressures=P, case="A",
                                         **kw)]


def test_band_tables_round_trip_through_hdf5_bit_exactly(tmp_path):
    h5py = pytest.importorskip("h5py")
    psd = SelfAffinePSD(q0=2 * K, qr=4 * K, q1=16 * K, hurst=0.8, hrms=1e-6)
    bands = spectrum_bands(psd, cell=64, points_per_wavelength=8, wavelengths=2)
    fine = band_step(dict(bands[0], index=0), None, psd=psd, E_r=E_R, seed=2, gap_cutoff=GC, band_n=8)
    coarse = band_step(dict(bands[1], index=1), fine, psd=psd, E_r=E_R, seed=2, gap_cutoff=GC, band_n=8)
    assert coarse.table.params["finer_key"] == fine.table.params["key"]
    assert coarse.table.params["key"] == band_key(psd, dict(bands[1], index=1), finer_key=fine.table.params["key"],
                                                  E_r=E_R, seed=2, pressures=None, band_n=8, gap_cutoff=GC,
                                                  case="A", pockets="patch", tol=None)
    path = tmp_path / "bands.h5"
    with h5py.File(path, "w") as f:
        write_band_table(f.create_group("b0"), fine)
        write_band_table(f.create_group("b1"), coarse)
    with h5py.File(path, "r") as f:
        back = [read_band_table(f["b0"]), read_band_table(f["b1"])]
    for a, b in zip((fine, coarse), back):
        for k in ("mean_gap", "pressure", "area_fraction"):
            assert np.array_equal(getattr(a.law, k), getattr(b.law, k)) and getattr(b.law, k).dtype == np.float64
        assert a.law.hrms == b.law.hrms and a.law.info == b.law.info
        assert np.array_equal(a.table.mean_gap, b.table.mean_gap) and a.table.hrms == b.table.hrms
        assert set(a.table.columns) == set(b.table.columns)
        for k in a.table.columns:
            assert np.array_equal(a.table.columns[k], b.table.columns[k], equal_nan=True), k
            assert np.array_equal(a.table.errors[k], b.table.errors[k]), k
        assert a.table.params == b.table.params and a.table.D == b.table.D and a.table.case == b.table.case
        g = np.geomspace(a.table.mean_gap.min() * 0.5, a.table.mean_gap.max() * 2, 7)
        ia, ib = a.table.interpolate(g), b.table.interpolate(g)
        assert all(np.array_equal(ia[k], ib[k]) for k in ia)
        assert np.array_equal(a.law.pressure_at(g, derivative=False), b.law.pressure_at(g, derivative=False))
    # a second coarser step from the stored finer table is the same step (same key, same numbers)
    again = band_step(dict(bands[1], index=1), back[0], psd=psd, E_r=E_R, seed=2, gap_cutoff=GC, band_n=8)
    assert again.table.params["key"] == coarse.table.params["key"]
    assert np.array_equal(again.table.columns["phi_p_xx"], coarse.table.columns["phi_p_xx"])


def test_realizations_give_the_standard_error_of_the_seeds():
    psd = SelfAffinePSD(q0=2 * K, qr=4 * K, q1=8 * K, hurst=0.8, hrms=1e-6)
    P = [f * E_R * psd.rms_slope for f in (0.01, 0.03)]
    kw = dict(E_r=E_R, pressures=P, cell=64, wavelengths=2, band_n=8, gap_cutoff=GC)
    T = multiscale_table(psd, seed=5, realizations=2, **kw)
    a, b = (multiscale_table(psd, seed=s, **kw) for s in (5, 6))
    assert T.params["seeds"] == [5, 6] and "standard errors" in T.params["errors"]
    # mean and standard error of two values: (a + b) / 2 and |a - b| / 2 (to round-off)
    for k in ("phi_p_xx", "phi_s", "area_fraction"):
        assert np.allclose(T.columns[k], 0.5 * (a.columns[k] + b.columns[k]), rtol=1e-13)
        assert np.allclose(T.errors[k], 0.5 * np.abs(a.columns[k] - b.columns[k]), rtol=1e-10)
    assert np.all(T.errors["phi_p_xx"] > 0)


@pytest.mark.parametrize("kw, name", [
    (dict(E_r=-1.0), "E_r"), (dict(pressures=[1.0]), "pressures"), (dict(pressures=[1.0, -2.0]), "pressures"),
    (dict(realizations=0), "realizations"), (dict(case="C"), "case"), (dict(pockets="ajar"), "pockets"),
    (dict(band_n=2), "band_n"), (dict(progress=5), "progress"), (dict(seed=-1), "seed"),
    (dict(gap_cutoff=0.0), "gap_cutoff"), (dict(cell=8), "cell"),
])
def test_bad_input_raises_value_error_naming_the_parameter(kw, name):
    args = dict(E_r=E_R, pressures=[1e3, 2e3])
    args.update(kw)
    with pytest.raises(ValueError, match=name):
        multiscale_table(PSD, **args)
    with pytest.raises(ValueError, match="psd"):
        multiscale_table("not a psd", E_r=E_R, pressures=[1e3, 2e3])
    with pytest.raises(ValueError, match="finer"):
        band_step(dict(spectrum_bands(PSD, cell=128)[1], index=1), "table", psd=PSD, E_r=E_R, seed=0,
                  gap_cutoff=GC)
