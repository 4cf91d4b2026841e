"""The calibration example recovers the material it generated its data from."""
import importlib.util
import os
import pathlib

import pytest

EXAMPLE = pathlib.Path(os.environ["BREAKSIM_SOURCE_DIR"]) / "examples" / "calibrate.py"


def load():
    spec = importlib.util.spec_from_file_location("calibrate", EXAMPLE)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.mark.parametrize("material, seed", [("copper_ore", 1), ("limestone", 2)])
def test_fit_recovers_the_size_effect(material, seed, capsys):
    cal = load()
    # The documented tolerance: 15 % on each of E_inf, d0, phi with 2000 particles per test.
    assert cal.main(["--material", material, "--particles", "2000", "--seed", str(seed)]) == 0
    out = capsys.readouterr().out
    assert "converged" in out


def test_fit_is_checked_not_assumed():
    cal = load()
    import breaksim as bs
    true = bs.material("copper_ore")
    data = cal.measure(true, 2000, 1)
    # From a wrong start the fit moves to the truth: the guess is 100 %, 60 %, 40 % off.
    E_inf, d0, phi, r = cal.fit(true, data, (true.E_inf * 2.0, true.d0 * 0.4, true.phi * 0.6))
    assert r.success
    assert abs(E_inf / true.E_inf - 1) < 0.15 and abs(d0 / true.d0 - 1) < 0.15 and abs(phi / true.phi - 1) < 0.15
    # A tighter tolerance than the data support fails (exit 1): the check can fail.
    assert cal.main(["--particles", "2000", "--tolerance", "1e-4"]) == 1
