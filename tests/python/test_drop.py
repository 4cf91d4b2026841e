"""Drops from Python: the CLI's state hash for the same scene, tables, invariants, the GIL
released while C++ runs, Ctrl-C, bad input."""
import json
import os
import signal
import subprocess
import sys
import textwrap
import threading
import time

import numpy as np
import pytest

import breaksim as bs
from conftest import run_cli

SMALL = dict(count=2, after="0.02 ms", seed=5, energy="900 J/kg")  # both break


def test_state_hash_equals_the_clis(tmp_path):
    scene = tmp_path / "small.toml"
    scene.write_text('count = 2\nafter = "0.02 ms"\nseed = 5\nenergy = "900 J/kg"\n')
    c = run_cli("drop", "--scene", str(scene), "--threads", "2", "--out", str(tmp_path / "out"), "--quiet")
    assert c.returncode == 0, c.stderr
    summary = json.load(open(tmp_path / "out" / "summary.json"))
    from_file = bs.drop(str(scene), threads=2)
    from_dict = bs.drop(SMALL, threads=1)
    cli_hash = int(summary["totals"]["state_hash"], 16)
    assert summary["totals"]["broken"] == 2
    assert from_file["totals"]["state_hash"] == cli_hash
    assert from_dict["totals"]["state_hash"] == cli_hash
    # Keyword overrides on the default scene are scene keys too.
    assert bs.drop(None, threads=2, **SMALL)["totals"]["state_hash"] == cli_hash


def test_tables_and_invariants():
    r = bs.drop(SMALL, threads=2)
    p, t = r["particles"], r["totals"]
    assert list(p["lane"]) == [0, 1]
    assert all(len(v) == 2 for v in p.values())
    assert p["broken"].dtype == bool and p["state_hash"].dtype == np.uint64
    assert t["broken"] == int(p["broken"].sum())
    # Mass: bodies + fines = the particles' mass.
    total = r["progeny"]["mass"].sum() + r["fines"]["mass"].sum()
    assert total == pytest.approx(p["mass"].sum(), rel=1e-12)
    assert t["mass_error_relative"] < 1e-12
    assert len(r["events"]["lane"]) == p["events"].sum()
    assert r["scene"]["count"] == 2 and r["scene"]["energy"] == pytest.approx(900.0)
    try:
        import pandas
    except ImportError:
        return
    df = pandas.DataFrame(p)
    assert len(df) == 2 and df["broken"].sum() == t["broken"]


def test_the_gil_is_released_while_a_drop_runs():
    ticks = []
    stop = threading.Event()

    def count():
        while not stop.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.005)

    th = threading.Thread(target=count)
    th.start()
    t0 = time.perf_counter()
    bs.drop(SMALL, threads=1)
    t1 = time.perf_counter()
    stop.set()
    th.join()
    during = [x for x in ticks if t0 < x < t1]
    assert t1 - t0 > 0.2, "the drop was too short to tell"
    # The other thread kept ticking while C++ ran (with the GIL held for the call it could not
    # tick at all); at least one tick per 100 ms, however loaded the machine.
    assert len(during) >= max(3, (t1 - t0) / 0.1), (len(during), t1 - t0)


def test_ctrl_c_stops_a_run_cleanly():
    code = textwrap.dedent("""
        import sys, time, breaksim as bs
        print("start", flush=True)
        try:
            bs.drop(count=48, after="5 ms", threads=1)
            print("finished", flush=True)
        except KeyboardInterrupt:
            print("interrupted", flush=True)
        r = bs.drop(count=1, after="0.1 ms", threads=1)   # the next run is not stopped
        print("next", r["totals"]["particles"], flush=True)
    """)
    p = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         env=os.environ)
    assert p.stdout.readline().strip() == "start"
    time.sleep(1.5)
    t0 = time.perf_counter()
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=60)
    assert p.returncode == 0, err
    assert out.split() == ["interrupted", "next", "1"], (out, err)
    assert time.perf_counter() - t0 < 20


@pytest.mark.parametrize("scene, word", [
    (dict(count=0), "count"),
    (dict(colour="red"), "colour: unknown key"),
    (dict(energy="5 m"), "energy"),
    (dict(settings=dict(solver_iterations=-3)), "settings"),
    (dict(material="granite"), "granite"),
    (dict(after=[1, "a"]), "after"),
    (dict(fragmenter=dict(max_cells=1)), "fragmenter.max_cells"),
    (dict(fragmenter=dict(d_min="1 mm")), "fragmenter.d_min"),
    (dict(fragmenter=dict(wobble=1)), "fragmenter.wobble: unknown key"),
])
def test_bad_scenes_raise_value_errors(scene, word):
    with pytest.raises(ValueError, match=word):
        bs.drop(scene)


def test_a_fragmenter_table_reaches_the_fragmenter():
    # The lumped fines of each broken particle are recorded as fines_classes equal masses: 8 by
    # default, 3 here; the cells are the same, so the record has 5 entries fewer per breakage
    # with lumped fines: 10 for this scene's two broken particles.
    base = bs.drop(SMALL, threads=2)
    three = bs.drop(dict(SMALL, fragmenter=dict(fines_classes=3)), threads=2)
    assert base["totals"]["broken"] == three["totals"]["broken"] == 2
    assert len(base["fines"]["mass"]) - len(three["fines"]["mass"]) == 2 * 5
    assert three["fines"]["mass"].sum() == pytest.approx(base["fines"]["mass"].sum(), rel=1e-12)


def test_bad_scene_file_message_is_the_clis(tmp_path):
    scene = tmp_path / "bad.toml"
    scene.write_text('count = 2\ncolour = "red"\n')
    with pytest.raises(bs.InputError) as e:
        bs.drop(str(scene))
    c = run_cli("drop", "--scene", str(scene), "--out", str(tmp_path / "o"))
    assert c.returncode == 2 and str(e.value) in c.stderr
    with pytest.raises(ValueError, match="cannot read"):
        bs.drop(str(tmp_path / "missing.toml"))
