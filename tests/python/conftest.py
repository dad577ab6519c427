# Shared by the Python tests: the module under test (built into <build>/python, put on PYTHONPATH
# by ctest) and the library of FHOCP files.
import glob
import os

import pytest

import etdmpc

SOURCE_DIR = os.environ.get("ETDMPC_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
LIBRARY = sorted(glob.glob(os.path.join(SOURCE_DIR, "data", "fhocp", "*.json")))


@pytest.fixture(scope="session")
def library():
    assert len(LIBRARY) == 36, "the FHOCP library holds 36 files"
    return [etdmpc.Fhocp.load(path) for path in LIBRARY]
