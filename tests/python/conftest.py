"""Shared fixtures of the Python binding's tests (run by ctest: tests/python/CMakeLists.txt sets
PYTHONPATH to the build tree's module and RNSIM_BINARY, RNSIM_SOURCE_DIR)."""
import json
import os
import subprocess

import pytest

SOURCE = os.environ.get("RNSIM_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
BINARY = os.environ.get("RNSIM_BINARY", os.path.join(SOURCE, "build", "rnsim"))
MODELS = os.path.join(SOURCE, "models")
PAPER = os.path.join(MODELS, "paper_dual6dof.urdf")


def cli(*args, check_status=(0, 3)):
    """Runs the rnsim binary; returns (status, stdout, stderr)."""
    r = subprocess.run([BINARY, *map(str, args)], capture_output=True, text=True)
    if check_status is not None and r.returncode not in check_status:
        raise AssertionError(f"rnsim {' '.join(map(str, args))}: exit {r.returncode}: {r.stderr}")
    return r.returncode, r.stdout, r.stderr


def cli_json(*args):
    return json.loads(cli(*args)[1])


def listing(values):
    """A joint list as the command line takes it, every double in its shortest round-trip text."""
    return ",".join(repr(float(v)) for v in values)


@pytest.fixture(scope="session")
def paper():
    import rnsim
    return rnsim.Model.from_urdf(PAPER)
