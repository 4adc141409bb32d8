# Fixtures of the Python module's tests (run by ctest as python.pytest, tests/CMakeLists.txt):
# PYTHONPATH holds the built module, ENVMAP_CLI names the built `envmap` tool and
# ENVMAP_SOURCE_DIR the source tree (for data/).
import os
import pathlib
import subprocess

import pytest

SOURCE_DIR = pathlib.Path(os.environ.get("ENVMAP_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))


@pytest.fixture(scope="session")
def data():
    return SOURCE_DIR / "data"


@pytest.fixture(scope="session")
def forest(data):
    return str(data / "forest.exr")


@pytest.fixture(scope="session")
def cli():
    """Runs the built `envmap` with the given arguments; returns the completed process."""
    tool = os.environ.get("ENVMAP_CLI")
    if not tool or not os.path.exists(tool):
        pytest.skip("ENVMAP_CLI does not name the built envmap tool")

    def run(*args, check=True):
        return subprocess.run([tool, *map(str, args)], check=check, capture_output=True, text=True)

    return run
