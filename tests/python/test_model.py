"""The model from Python: the C++ library's values to the last bit, vectorised calls equal to
element-wise ones, the CLI's values, materials and their checks."""
import json
import os
import subprocess

import numpy as np
import pytest

import breaksim as bs
from conftest import run_cli


def cxx_values():
    out = subprocess.run([os.environ["BREAKSIM_MODEL_VALUES"]], capture_output=True, text=True, check=True).stdout
    rows = []
    for line in out.splitlines():
        what, name, L, x, v = line.split()
        rows.append((what, name, float.fromhex(L), float.fromhex(x), float.fromhex(v)))
    return rows


def python_value(what, m, L, x):
    if what == "e50":
        return bs.e50(m, L)
    if what == "emax":
        return bs.emax(m, L)
    if what == "p0":
        return bs.breakage_probability(m, L, x)
    if what == "inverse":
        return bs.energy_at_probability(m, L, x)
    if what.startswith("e50b_"):
        return bs.e50b(m, L, x, reading=what[5:])
    if what.startswith("t10_"):
        return bs.t10(m, L, x, reading=what[4:])
    if what.startswith("tn"):
        return bs.tn(m, x)[int(what[2:])]
    if what.startswith("progeny"):
        return bs.progeny_distribution(m, L, float(what[7:])).passing(x)
    if what == "damage":
        return bs.damage(L, x)
    raise AssertionError(what)


def test_values_equal_the_cpp_library_bit_for_bit():
    rows = cxx_values()
    assert len(rows) > 150
    mats = {n: bs.material(n) for n in ("copper_ore", "limestone")}
    for what, name, L, x, v in rows:
        got = float(python_value(what, mats[name], L, x))
        assert got == v or (np.isnan(got) and np.isnan(v)), (what, name, L, x, got.hex(), v.hex())


@pytest.mark.parametrize("name", ["copper_ore", "limestone"])
def test_vectorised_calls_equal_element_wise_ones(name):
    m = bs.material(name)
    L = np.array([[1e-3, 5.47e-3], [1e-2, 3e-2]])
    E = np.array([[10.0, 445.3], [700.0, 50.0]])
    for f in (bs.breakage_probability, bs.t10, bs.e50b):
        vec = f(m, L, E)
        assert vec.shape == (2, 2)
        for i in np.ndindex(L.shape):
            assert vec[i] == f(m, float(L[i]), float(E[i]))
    P = np.linspace(0.01, 0.99, 7)
    inv = bs.energy_at_probability(m, 5.47e-3, P)
    assert [float(e) for e in inv] == [float(bs.energy_at_probability(m, 5.47e-3, float(p))) for p in P]
    # The inverse is an inverse: P0(P0^-1(P)) = P.
    np.testing.assert_allclose(bs.breakage_probability(m, 5.47e-3, inv), P, rtol=1e-12)
    t = np.array([5.0, 20.0, 40.0])
    tn = bs.tn(m, t)
    assert tn.shape == (3, 7)
    for i, ti in enumerate(t):
        assert list(tn[i]) == list(bs.tn(m, ti))
    # t_n at n = 10 is t10 by construction: the t_n bracket it (t4 > t10 > t25).
    assert np.all(tn[:, 3] > t) and np.all(tn[:, 4] < t)


@pytest.mark.parametrize("name", ["copper_ore", "limestone"])
def test_values_equal_the_cli(name):
    r = run_cli("model", "--material", name, "--size", "5.47mm", "--energies", "50,150,300", "--format", "json")
    assert r.returncode == 0, r.stderr
    rows = json.loads(r.stdout)
    rows = rows["rows"] if isinstance(rows, dict) and "rows" in rows else rows
    m = bs.material(name)
    checked = 0
    for row in rows:
        E = row.get("energy_J_per_kg", row.get("energy"))
        for key, f in (("P0", bs.breakage_probability), ("t10", bs.t10), ("E50b_J_per_kg", bs.e50b)):
            if key in row:
                assert float(f(m, 5.47e-3, E)) == pytest.approx(row[key], rel=1e-9, abs=1e-12)
                checked += 1
    assert checked >= 6, rows


def test_damage_and_impacts_follow_eqs_4_and_5():
    gamma = bs.material("copper_ore").gamma
    d = bs.damage(gamma, np.array([0.0, 0.5, 1.0]))
    assert d[0] == 0.0 and d[2] == 1.0 and 0 < d[1] < 1
    broke, dmg, thr = bs.apply_impact(gamma, 100.0, 50.0)
    assert not broke and thr == pytest.approx(100.0 * (1 - dmg))
    broke, dmg, thr = bs.apply_impact(gamma, 100.0, 150.0)
    assert broke and dmg == 1.0


def test_materials_presets_paths_and_keywords(tmp_path):
    assert {"copper_ore", "limestone"} <= set(bs.material_presets())
    cu = bs.material("copper_ore")
    assert cu.name == "copper_ore" and cu.density == 2930.0 and cu.d0 == pytest.approx(8.073e-3)
    src = os.path.join(os.environ["BREAKSIM_SOURCE_DIR"], "assets", "materials", "copper_ore.toml")
    same = bs.material(src)
    assert same.E_inf == cu.E_inf and list(same.alpha) == list(cu.alpha)
    keys = dict(name="mine", gamma=cu.gamma, sigma2=cu.sigma2, A=cu.A, b_prime=cu.b_prime, E_inf=300.0, d0=cu.d0,
                phi=cu.phi, emax_ratio=cu.emax_ratio, alpha=list(cu.alpha), beta=list(cu.beta), density=cu.density,
                youngs_modulus=cu.youngs_modulus, poisson_ratio=cu.poisson_ratio)
    mine = bs.material(**keys)
    assert mine.E_inf == 300.0 and bs.e50(mine, 1.0) > 300.0
    assert bs.material("copper_ore", E_inf=250.0).E_inf == 250.0


def test_bad_materials_raise_value_errors_naming_the_key(tmp_path):
    with pytest.raises(ValueError, match="unknown material 'granite'"):
        bs.material("granite")
    with pytest.raises(bs.InputError, match="sigma2"):
        bs.material("copper_ore", sigma2=-1.0)
    with pytest.raises(bs.InputError, match="colour: unknown key"):
        bs.material("copper_ore", colour=1)
    with pytest.raises(bs.InputError, match="gamma: missing"):
        bs.material(name="x")
    bad = tmp_path / "bad.toml"
    bad.write_text(open(os.path.join(os.environ["BREAKSIM_SOURCE_DIR"], "assets", "materials", "copper_ore.toml"))
                   .read().replace('E_inf = "213.5 J/kg"', 'E_inf = "213.5 m"'))
    with pytest.raises(bs.InputError, match="E_inf") as e:
        bs.material(str(bad))
    # The same message as the CLI's for the same file.
    r = run_cli("model", "--material", str(bad))
    assert r.returncode == 2 and str(e.value) in r.stderr
    with pytest.raises(ValueError, match="reading"):
        bs.t10("copper_ore", 5.47e-3, 100.0, reading="printed")
