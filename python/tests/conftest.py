"""Fixtures of the Python module's tests. CTest (cmake/ArsPackageTests.cmake) runs them against
the installed, moved prefix: PYTHONPATH points into it, ARS_TEST_PREFIX names it,
ARS_SOURCE_DIR is the checkout and ARS_KERNEL_RESULTS the C++ program kernel_results.cpp."""

import json
import os
import pathlib
import subprocess

import pytest


def _env_path(name):
    value = os.environ.get(name)
    if not value:
        pytest.skip(f"{name} is not set (run through ctest)")
    return pathlib.Path(value)


@pytest.fixture(scope="session")
def prefix():
    return _env_path("ARS_TEST_PREFIX")


@pytest.fixture(scope="session")
def source_dir():
    return _env_path("ARS_SOURCE_DIR")


@pytest.fixture(scope="session")
def kernel_results():
    exe = _env_path("ARS_KERNEL_RESULTS")
    return json.loads(subprocess.run([exe], check=True, capture_output=True, text=True).stdout)


@pytest.fixture(scope="session")
def ars_module(prefix):
    import ars
    # The module under test is the installed one.
    assert pathlib.Path(ars.__file__).resolve().is_relative_to(prefix.resolve())
    return ars


@pytest.fixture(scope="session")
def reference(ars_module):
    return ars_module.reference()


def steps_while(work):
    """How many times the calling thread ran while `work()` ran in another thread, with the
    interpreter's switch interval so long that threads change only where the GIL is given up
    (so: 0 unless `work` releases the GIL)."""
    import sys
    import threading
    import time

    state = {"started": False, "done": False}

    def run():
        state["started"] = True
        work()
        state["done"] = True

    interval = sys.getswitchinterval()
    sys.setswitchinterval(1000.0)
    try:
        t = threading.Thread(target=run)
        t.start()
        while not state["started"]:
            time.sleep(0)
        count = 0
        while not state["done"]:
            count += 1
            time.sleep(0)  # gives the GIL back
        t.join()
    finally:
        sys.setswitchinterval(interval)
    return count
