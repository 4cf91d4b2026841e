"""`pip install .` into a virtual environment: the installed package works outside the build
tree, with its own copy of the assets, and gives the build tree's values."""
import os
import pathlib
import subprocess
import sys

import pytest

import breaksim as bs


def test_pip_install_into_a_venv(tmp_path):
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--system-site-packages", str(venv)], check=True)
    py = venv / "bin" / "python"
    build_dir = pathlib.Path(os.environ["BREAKSIM_CLI"]).parent  # reuse this build: only packing is timed
    r = subprocess.run([str(py), "-m", "pip", "install", "--no-index", "--no-deps", os.environ["BREAKSIM_SOURCE_DIR"],
                        "--config-settings", f"build-dir={build_dir}"], capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "BREAKSIM_ASSETS")}
    code = ("import breaksim as bs, sys; print(bs.__file__); print(repr(float(bs.t10('limestone', 0.01, 50.0)))); "
            "r = bs.fragment(t10=10.0, seed=2); print(len(r['masses']))")
    out = subprocess.run([str(py), "-c", code], capture_output=True, text=True, env=env, cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    where, t10, n = out.stdout.split()
    assert where.startswith(str(venv)), where
    assert (pathlib.Path(where).parent / "assets" / "materials" / "copper_ore.toml").is_file()
    assert float(t10) == float(bs.t10("limestone", 0.01, 50.0))
    assert int(n) == len(bs.fragment(t10=10.0, seed=2)["masses"])
