"""Shared fixtures: the package under test (PYTHONPATH=<build>/python) and the command line
(OMMPC_CLI=<build>/ommpc; the tests that compare with it skip without it)."""

import os
import subprocess

import pytest

import ommpc  # noqa: F401  (fails early, with the import error, when the module is missing)


@pytest.fixture(scope="session")
def cli():
    path = os.environ.get("OMMPC_CLI")
    if not path:
        pytest.skip("OMMPC_CLI is not set (the path of the ommpc command line)")
    if not os.access(path, os.X_OK):
        pytest.skip(f"OMMPC_CLI={path} is not an executable")

    def run(*args, check=True):
        r = subprocess.run([path, *args], capture_output=True, text=True, timeout=300)
        if check and r.returncode not in (0,):
            raise AssertionError(f"ommpc {' '.join(args)} failed ({r.returncode}): {r.stderr}")
        return r

    return run
