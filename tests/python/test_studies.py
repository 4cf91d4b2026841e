"""validate() and study() from Python equal the CLI's outputs for the same reduced runs."""
import csv
import json

import numpy as np
import pytest

import breaksim as bs
from conftest import run_cli


def test_validate_equals_the_cli(tmp_path):
    out = tmp_path / "v"
    c = run_cli("validate", "--materials", "copper_ore", "--particles", "4", "--energy-count", "3", "--seed", "2",
                "--threads", "2", "--out", str(out))
    assert c.returncode == 0, c.stderr
    rows = list(csv.DictReader(open(out / "copper_ore.csv")))
    r = bs.validate(materials=["copper_ore"], particles=4, energy_count=3, seed=2, threads=1)
    assert len(r) == 1 and r[0]["material"] == "copper_ore"
    py = r[0]["rows"]
    assert len(py["broken"]) == 3 == len(rows)
    for k in ("nominal_energy_J_per_kg", "broken", "fraction_broken", "model_P0_nominal", "t10", "steps"):
        assert k in py, sorted(py)
        for i, row in enumerate(rows):
            assert float(py[k][i]) == pytest.approx(float(row[k]), rel=1e-6, abs=1e-9), (k, i)  # the CSV has 8 digits
    assert r[0]["passing"].shape == (3, len(r[0]["sieves"]))
    summary = json.load(open(out / "summary.json"))
    assert summary["materials"][0]["material"] == "copper_ore"


def test_validate_bad_input():
    with pytest.raises(ValueError, match="--energies"):
        bs.validate(materials=["copper_ore"], energies=[1e9], particles=2)
    with pytest.raises(ValueError, match="two materials named"):
        bs.validate(materials=["copper_ore", "copper_ore"], particles=2)
    with pytest.raises(ValueError, match="--particles"):
        bs.validate(particles=0)


def test_study_with_own_configs():
    r = bs.study(materials=["copper_ore"], particles=2, energy_count=2,
                 configs={"default": {}, "coarse": {"max_motion_fraction": 0.05}})
    t = r["configs"]
    assert t["config"] == ["default", "coarse"]
    assert np.all(t["normalised_error"] >= 0) and np.all(t["mass_error_relative"] < 1e-12)
    with pytest.raises(ValueError, match="max_motion_fraction"):
        bs.study(materials=["copper_ore"], particles=2, energy_count=2, configs={"bad": {"max_motion_fraction": -1}})


def test_followup_study_reports_errors_with_their_noise():
    # Two drops of limestone followed for 0.1 ms against the reference: every error comes with
    # its noise (the paired spread over the drops), both >= 0, and mass stays exact.
    r = bs.study(materials=["limestone"], particles=2, followup=True, after=1e-4,
                 configs={"default": {}, "cap 5 us": {"max_time_step": 5e-6}})
    t = r["configs"]
    assert t["config"] == ["default", "cap 5 us"]
    for k in ("secondary_events_error", "secondary_events_noise", "secondary_energy_error", "secondary_energy_noise"):
        assert np.all(t[k] >= 0), k
    assert np.all(t["mass_error_relative"] < 1e-12)
    # The closed-form face-on check of each setting: the patch centre is exact at both caps.
    assert np.all(t["face_on_error"] < 1e-6)


def test_followup_study_repeats_take_the_median_cpu():
    # As `study --followup --repeats 2`: every setting runs twice (the results must repeat
    # exactly) and its CPU time is the median of its runs.
    r = bs.study(materials=["limestone"], particles=2, followup=True, after=5e-5, configs={"default": {}}, repeats=2)
    assert r["repeats"] == 2
    runs = r["configs"]["cpu_seconds_runs"]
    assert len(runs) == 1 and len(runs[0]) == 2
    assert r["configs"]["cpu_seconds"][0] == pytest.approx(0.5 * (runs[0][0] + runs[0][1]), rel=1e-12)
    with pytest.raises(ValueError, match="repeats"):
        bs.study(materials=["limestone"], particles=2, followup=True, after=5e-5, configs={"default": {}}, repeats=0)
    with pytest.raises(ValueError, match="only with --followup"):
        bs.study(materials=["limestone"], particles=2, repeats=2)


def test_drop_psd_is_the_clis(tmp_path):
    r = bs.drop(dict(count=2, after="0.02 ms", seed=5, energy="900 J/kg"), threads=2)
    psd = r["psd"]
    assert psd["broken"] == 2 and len(psd["sieves"]) == len(psd["passing"])
    scene = tmp_path / "s.toml"
    scene.write_text('count = 2\nafter = "0.02 ms"\nseed = 5\nenergy = "900 J/kg"\n')
    c = run_cli("drop", "--scene", str(scene), "--out", str(tmp_path / "o"), "--quiet")
    assert c.returncode == 0, c.stderr
    rows = list(csv.DictReader(open(tmp_path / "o" / "psd.csv")))
    assert len(rows) == len(psd["sieves"])
    col = "passing_percent"
    for row, p in zip(rows, psd["passing"]):
        assert float(row[col]) == pytest.approx(p, rel=1e-6, abs=1e-6)
