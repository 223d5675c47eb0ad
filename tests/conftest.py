import os

# numba imports scipy, so two OpenBLAS copies (numpy's and scipy's) run thread pools in one process.
# Here that corrupts the heap at interpreter exit in about 2 % of runs that load the FMU ("corrupted
# double-linked list", in scipy's libgfortran at exit; 0 of 320 runs with one BLAS thread). Set before
# numpy is imported; subprocesses and Dask workers inherit it. See the README, "What a host needs".
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import matplotlib

matplotlib.use("Agg")

import pytest

from model import ModelOptions, build_model, load_pair


@pytest.fixture(scope="session")
def model_b137():
    return build_model(load_pair("B-1.37"))


@pytest.fixture(scope="session")
def model_b137_no_etc():
    return build_model(load_pair("B-1.37"), ModelOptions(etc=False))


@pytest.fixture(scope="session")
def fmus(tmp_path_factory):
    """FMUs of B-1.37 and B-1.77, built once per test session."""
    from gear_fmu.build import build_fmu

    folder = tmp_path_factory.mktemp("fmus")
    return {name: build_fmu(load_pair(name), folder / f"{name}.fmu") for name in ("B-1.37", "B-1.77")}


def pytest_sessionfinish(session, exitstatus):
    session.config._gear_fmu_exitstatus = int(exitstatus)


def pytest_unconfigure(config):
    """End the test process without interpreter teardown, keeping pytest's exit status.

    The results are all reported by now. A process that loaded PythonFMU FMUs running numba code can
    still abort in its C-level teardown ("corrupted double-linked list" in scipy's libgfortran;
    README, "What a host needs"); that would turn a green run red for a reason outside the tests.
    """
    import sys

    status = getattr(config, "_gear_fmu_exitstatus", None)
    if status is not None:
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(status)
