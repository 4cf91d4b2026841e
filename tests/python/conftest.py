import os
import subprocess

import pytest


@pytest.fixture(scope="session")
def cli():
    """Path of the breaksim binary of this build."""
    return os.environ["BREAKSIM_CLI"]


def run_cli(*args, cwd=None):
    return subprocess.run([os.environ["BREAKSIM_CLI"], *args], capture_output=True, text=True, cwd=cwd)
