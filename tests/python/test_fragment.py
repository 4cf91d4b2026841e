"""The fragmenter from Python: the CLI's fragments, exact mass, numpy arrays, bad input."""
import csv
import json

import numpy as np
import pytest

import breaksim as bs
from conftest import run_cli


def test_masses_plus_fines_equal_the_parent_and_match_the_cli(tmp_path):
    r = bs.fragment("copper_ore", size=5.47e-3, energy=445.3, seed=3)
    n = len(r["masses"])
    assert n > 20
    assert r["centroids"].shape == (n, 3) and r["inertias"].shape == (n, 3, 3)
    assert len(r["vertices"]) == n and len(r["faces"]) == n
    total = r["masses"].sum() + r["fines"]["mass"]
    assert total == pytest.approx(r["parent_mass"], rel=1e-12)
    np.testing.assert_allclose(r["masses"], 2930.0 * r["volumes"], rtol=1e-12)
    # Inertias are symmetric positive definite; every fragment is inside the parent's size.
    for J in r["inertias"]:
        assert np.allclose(J, J.T) and np.all(np.linalg.eigvalsh(J) > 0)
    assert np.all(r["sieve_sizes"] <= r["parent_size"] * (1 + 1e-12))
    out = tmp_path / "frag"
    c = run_cli("fragment", "--material", "copper_ore", "--energy", "445.3", "--seed", "3", "--out", str(out))
    assert c.returncode == 0, c.stderr
    rows = list(csv.DictReader(open(out / "fragments.csv")))
    assert len(rows) == n
    for row, m, s in zip(rows, r["masses"], r["sieve_sizes"]):
        assert float(row["mass_kg"]) == pytest.approx(m, rel=1e-11)
        assert float(row["sieve_size_m"]) == pytest.approx(s, rel=1e-11)
    summary = json.load(open(out / "summary.json"))
    assert summary["t10"] == pytest.approx(r["psd"]["t10"], rel=1e-12)
    assert summary["max_psd_error_points"] == pytest.approx(r["psd"]["max_error"], rel=1e-12)


def test_t10_target_and_impact_point():
    r = bs.fragment(t10=20.0, impact=(0.0, 0.0, -2e-3), seed=1)
    assert r["t10_target"] == 20.0 and r["psd"]["t10_target"] == pytest.approx(20.0)
    assert abs(r["psd"]["t10"] - 20.0) < 15


@pytest.mark.parametrize("kwargs, word", [
    (dict(energy=1e9), "--energy"),
    (dict(t10=0.0), "--t10"),
    (dict(), "exactly one"),
    (dict(t10=5.0, d_min=1.0), "--d-min"),
    (dict(t10=5.0, size=0.0), "--size"),
    (dict(t10=5.0, impact=(1, 2)), "--impact"),
    (dict(t10=5.0, mesh="/nonexistent.obj"), "nonexistent"),
    (dict(t10=5.0, seed=-1), "--seed"),
])
def test_bad_input_raises_value_error(kwargs, word):
    with pytest.raises(ValueError, match=word.replace("-", r"\-")):
        bs.fragment(**kwargs)


def test_bad_energy_message_is_the_clis(tmp_path):
    with pytest.raises(bs.InputError) as e:
        bs.fragment(energy=1e9)
    c = run_cli("fragment", "--energy", "1e9", "--out", str(tmp_path / "x"))
    assert c.returncode == 2
    assert str(e.value) in c.stderr


def test_settings_reach_the_fragmenter_as_the_clis_settings_file(tmp_path):
    # fines_classes sets how many equal-mass entries the lumped fines are recorded as: the dict
    # changes the fines record, and gives the CLI's fragments with the same [fragmenter] file.
    plain = bs.fragment(energy=445.3, seed=2)
    r = bs.fragment(energy=445.3, seed=2, settings={"fines_classes": 3})
    assert len(r["fines"]["masses"]) != len(plain["fines"]["masses"])
    assert r["masses"].sum() + r["fines"]["mass"] == pytest.approx(r["parent_mass"], rel=1e-12)
    f = tmp_path / "fs.toml"
    f.write_text("[fragmenter]\nfines_classes = 3\n")
    out = tmp_path / "frag"
    c = run_cli("fragment", "--energy", "445.3", "--seed", "2", "--settings", str(f), "--out", str(out))
    assert c.returncode == 0, c.stderr
    rows = list(csv.DictReader(open(out / "fragments.csv")))
    assert [float(x["mass_kg"]) for x in rows] == pytest.approx(list(r["masses"]), rel=1e-11)


@pytest.mark.parametrize("settings, word", [
    ({"no_such_key": 1}, "no_such_key"),
    ({"max_cells": 1}, "max_cells"),
    ({"d_min": 1e-3}, "d_min"),
])
def test_bad_settings_raise_value_error_naming_the_key(settings, word):
    with pytest.raises(ValueError, match=word):
        bs.fragment(energy=445.3, settings=settings)
