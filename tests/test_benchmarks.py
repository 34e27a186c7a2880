"""The benchmark modules run end to end on tiny grids (their timings are not asserted: speed lives in the
benchmarks themselves), and what they report that is exact by construction holds."""
import json


def test_reynolds_benchmark_runs_and_its_exact_identities_hold(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)  # results go to ./benchmarks/results
    monkeypatch.setenv("BENCH_REYNOLDS_PEERS", "0")
    from benchmarks import reynolds

    rows = reynolds.run(sizes=[64, 128])
    assert [r["n"] for r in rows] == [64, 128]
    # the reciprocity theorem phi_s = (u/h)(phi_fp - 1) is exact for the discretisation (docs/theory.md §Reciprocity): round-off
    # only (measured <= 8e-11 up to 2048^2 in the full benchmark)
    assert all(r["reciprocity_err"] < 1e-9 for r in rows)
    out = json.loads((tmp_path / "benchmarks" / "results" / "reynolds.json").read_text())["results"]
    near = out["near_percolation"]
    assert [r["load"] for r in near] == [0.15, 0.2, 0.25, 0.3]
    areas = [r["area"] for r in near]
    assert areas == sorted(areas)  # a load path: the contact area grows with the load
    for r in near:
        if not r["percolates"][0]:
            assert r["phi_p"] == 0.0  # no through path along x: exactly zero, not a small number
        else:
            assert r["phi_p"] > 0.0
        # mass balance at round-off amplified by the u^3 contrast (measured <= 1.6e-8 up to 1024^2)
        assert r["mass"] < 1e-6
    assert "towards percolation" in capsys.readouterr().out


def test_contact_benchmark_runs_and_agrees_with_the_peers_it_finds(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    from benchmarks import contact

    rows = contact.run(sizes=[64])
    (row,) = rows
    assert row["n"] == 64 and row["iterations"] > 0
    # where Tamaas is installed the same surface at the same tolerance has the same contact area and mean gap
    # (the criterion, 1e-6; measured 0 and 2.5e-12 at 1024^2)
    if "dA" in row:
        assert row["dA"] <= 1e-6 and row["du"] <= 1e-6
    out = json.loads((tmp_path / "benchmarks" / "results" / "contact.json").read_text())["results"]
    # the tolerance sweep's error against the 1e-13 reference falls with the tolerance (the solver's own
    # convergence; no speed asserted; at 1e-10 it was 6.6e-13 here and 3.2e-12 at 512^2, so 1e-9 is ten times the
    # tolerance); the 20-step path is recorded but not compared (at 64^2 the warm path took
    # more iterations than the cold solves, 1383 against 1299: the 1.3x gain is a property of larger grids)
    errs = [r["ours_err"] for r in out["tolerance"]]
    assert errs == sorted(errs, reverse=True) and errs[-1] < 1e-9
    assert out["load_path"]["iterations_warm"] > 0


def test_symmetry_benchmark_counts_no_failure_on_a_few_random_inputs(tmp_path, monkeypatch):
    # benchmarks/symmetry.py counts, it does not assert; on a few inputs its counts must be zero: the roll,
    # transposition and solver bounds (1e-11 for the sliding factors, refined to working precision; 1e-8 for
    # phi_p, whose solves stop at tol = 1e-10) held on all 120 gaps of the full run (worst 1.6e-13 / 4.0e-10), and
    # the contact's pressure against the enumerated exact solution (1e-8; worst 3.1e-10 over 30 grids)
    monkeypatch.chdir(tmp_path)
    from benchmarks import symmetry

    out = symmetry.run(n=12)
    assert out["cells"]["gaps"] > 0 and out["cells"]["fails"] == 0
    assert out["contact"]["grids"] == 3 and out["contact"]["fails"] == 0
    assert sum(sum(t.values()) for t in out["contrast"].values()) > 0
    assert (tmp_path / "benchmarks" / "results" / "symmetry.json").exists()


def test_help_lists_every_benchmark_and_the_environment_variables_each_reads(capsys):
    import re
    from pathlib import Path

    import pytest

    from benchmarks.__main__ import ALL, main

    with pytest.raises(SystemExit) as e:
        main(["--help"])
    assert e.value.code == 0
    out = capsys.readouterr().out
    src = Path(__file__).resolve().parents[1] / "benchmarks"
    names = sorted(p.stem for p in src.glob("*.py") if not p.stem.startswith("_") and p.stem != "plots")
    assert sorted(ALL) == names  # every benchmark module is listed, and nothing else
    read = {v for p in src.glob("*.py") for v in re.findall(r"\b(BENCH_[A-Z_]+)\b", p.read_text(encoding="utf-8"))}
    assert read and all(v in out for v in read), sorted(read - {v for v in read if v in out})
    assert all(f"  {n} " in out for n in ALL)
    with pytest.raises(SystemExit) as e:
        main(["nope"])
    assert e.value.code == 2 and "unknown benchmark" in capsys.readouterr().err


def test_every_code_gets_one_warm_up_and_the_same_repetitions():
    from benchmarks._record import warm_best

    calls = []

    def fn():
        calls.append(len(calls))
        return [5.0, 3.0, 4.0][len(calls) - 1], len(calls)
    t, last = warm_best(fn, 2)
    # the first call (5 s) is the untimed warm-up: the best of the two timed ones is 3 s
    assert len(calls) == 3 and t == 3.0 and last == 3
