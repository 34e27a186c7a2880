import h5py
import numpy as np
import pytest

from studies import anisotropy_factors, reference_surfaces


def test_reference_surfaces_job(tmp_path):
    summary = reference_surfaces.run(tmp_path, n=128)
    assert (tmp_path / "reference_surfaces.png").stat().st_size > 10_000
    with h5py.File(tmp_path / "reference_surfaces.h5") as f:
        assert set(f) == {"tripp_0.1", "tripp_1", "tripp_10"}
        assert f["tripp_10/heights"].attrs["units"] == "m"
    for g, s in summary.items():
        # random-phase surfaces on a truncated spectrum: D of the sample is the lattice value of 1/(1+g)
        assert abs(s["measured"]["D"] - 1 / (1 + g)) < 0.02


def test_factor_study_resumes_without_recomputing(tmp_path):
    logs = []
    store = anisotropy_factors.run(tmp_path, n=48, log=logs.append)
    assert (tmp_path / "factors.png").exists()
    tables = anisotropy_factors.load(store)
    assert sorted(tables) == [0.1, 1.0, 10.0]
    mtimes = {p: p.stat().st_mtime_ns for p in (tmp_path / "tasks").iterdir()}
    logs.clear()
    anisotropy_factors.run(tmp_path, n=48, log=logs.append, plot=False)
    assert all("reusing" in m for m in logs) and len(logs) == 3
    assert mtimes == {p: p.stat().st_mtime_ns for p in (tmp_path / "tasks").iterdir()}  # nothing rewritten
    # the paper's trend at the same separation: phi_p grows with the Tripp number
    i = 2
    assert tables[0.1].phi_p_xx[i] <= tables[1.0].phi_p_xx[i] <= tables[10.0].phi_p_xx[i]


def test_cli_show_and_help(tmp_path, capsys):
    import pytest

    from studies import cli

    store = anisotropy_factors.run(tmp_path, n=32, log=lambda m: None, plot=False)
    assert cli.main(["show", str(store)]) == 0
    out = capsys.readouterr().out
    assert "gamma_10" in out and "phi_p_xx" in out and "[Pa]" in out
    with pytest.raises(SystemExit) as e:
        cli.main(["--help"])
    assert e.value.code == 0


def test_stribeck_stage_reuses_its_tasks(tmp_path):
    store = anisotropy_factors.run(tmp_path, n=48, log=lambda m: None, plot=False)
    logs = []
    curves = anisotropy_factors.run_stribeck(tmp_path, store, speeds=(0.3, 1.0, 2), nodes=101, log=logs.append)
    assert sorted(curves) == [0.1, 1.0, 10.0]
    for c in curves.values():
        assert np.all(c["mu"] > 0) and np.all(c["balance"] < 1e-8) and np.all(np.diff(c["h_min"]) > 0)
    logs.clear()
    anisotropy_factors.run_stribeck(tmp_path, store, speeds=(0.3, 1.0, 2), nodes=101, log=logs.append)
    assert len(logs) == 3 and all("reusing" in m for m in logs)
    anisotropy_factors.plot_stribeck(curves, tmp_path / "s.png")
    assert (tmp_path / "s.png").stat().st_size > 10_000


def test_experiment_figures_18_to_23(tmp_path):
    from studies import experiment_figs

    store = experiment_figs.run(tmp_path, speeds=(2.5e-3, 25e-3, 3), nodes=121, log=lambda m: None)
    tables, curves = experiment_figs.load(store)
    assert len(tables) == 7 and len(curves) == 7
    for c in curves.values():
        assert np.all(c["balance"] < 1e-8) and np.all(np.diff(c["mu"]) < 0)  # falling branch at these speeds
    # the paper's conclusion of Fig. 23: in the measured range cylinder 3 (rougher, isotropic) has more
    # friction than cylinder 2 (ground across the sliding); measured 2-5x
    assert np.all(curves["fig19_cyl3_31.1N"]["mu"] > 1.5 * curves["fig23_cyl2"]["mu"])
    # Fig. 20: tau1 rescaled by A/A0 at the mean Hertz pressure -> the slowest point nearly coincides (the
    # pressure is not uniform over the contact: measured spread 2 % at 2.5 mm/s)
    mu0 = [curves[f"fig20_q1_{q:.1e}"]["mu"][0] for q in experiment_figs.Q1_FIG18]
    assert max(mu0) / min(mu0) < 1.1
    assert len(list(tmp_path.glob("fig*.png"))) == 6


def test_patir_cheng_study_writes_its_table(tmp_path):
    from studies import patir_cheng

    res = patir_cheng.run(tmp_path, samplings=((4, 64, 2),), separations=(3.0, 16.0), log=lambda m: None)
    assert (tmp_path / "patir_cheng.png").stat().st_size > 10_000
    assert "h/σ = 16" in (tmp_path / "patir_cheng.md").read_text()
    with h5py.File(tmp_path / "patir_cheng.h5") as f:
        assert f["points_4/Phi_s"].shape == (2, 2) and f["points_4"].attrs["correlation_lengths_per_side"] == 16
    # at h/sigma = 16 the shear factor lies above the exact asymptote 3 D sigma/u by the grid-scale bias of 4
    # points per correlation length: measured +4.3 % here (64^2) and +5.1 % on 256^2; the bound is twice that
    assert 0.0 < res[4]["sum"]["Phi_s_vs_asymptote"][1] < 0.10


def test_patir_cheng_study_lattice_surfaces_go_to_their_own_files(tmp_path):
    from studies import patir_cheng

    patir_cheng.run(tmp_path, samplings=((4, 64, 2),), separations=(3.0,), log=lambda m: None,
                    discretisation="lattice")
    assert not (tmp_path / "patir_cheng.h5").exists()
    with h5py.File(tmp_path / "patir_cheng_lattice.h5") as f:
        assert f.attrs["discretisation"] == "lattice" and f["points_4/Phi_s"].shape == (2, 1)
    assert "ACF exact at the grid lags" in (tmp_path / "patir_cheng_lattice.md").read_text()
    with pytest.raises(ValueError, match="discretisation"):
        patir_cheng.file_stem("spectral")


def test_patir_cheng_points_option_keeps_64_correlation_lengths_per_side():
    from studies import patir_cheng

    assert patir_cheng.samplings_of("4,8,16") == patir_cheng.SAMPLINGS
    assert patir_cheng.samplings_of("2") == ((2, 128, 3),)
    for bad in ("1", "4,x", "64"):
        with pytest.raises(ValueError, match="points"):
            patir_cheng.samplings_of(bad)
