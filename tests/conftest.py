import os
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import pytest

from model import ModelOptions, build_model, load_pair


@pytest.fixture(scope="session", autouse=True)
def _own_fmu_cache(tmp_path_factory):
    """The tests build FMUs into a cache of their own, never into the user's (GEAR_FMU_CACHE or
    ~/.cache/gear-fmu). Only the compiled numba kernels, a pure compile cache, stay where the user
    keeps them, so a second run does not compile them again."""
    user = Path(os.environ.get("GEAR_FMU_CACHE") or Path.home() / ".cache" / "gear-fmu")
    mp = pytest.MonkeyPatch()
    mp.setenv("GEAR_FMU_KERNEL_CACHE", os.environ.get("GEAR_FMU_KERNEL_CACHE") or str(user / "kernels"))
    mp.setenv("GEAR_FMU_CACHE", str(tmp_path_factory.mktemp("fmu-cache")))
    yield user
    mp.undo()


@pytest.fixture(scope="session")
def model_b137():
    return build_model(load_pair("B-1.37"))


@pytest.fixture(scope="session")
def model_b137_no_etc():
    return build_model(load_pair("B-1.37"), ModelOptions(etc=False))


@pytest.fixture(scope="session")
def tables_b137():
    """The FMU tables of B-1.37 with a model name and GUID, for slaves run directly on them."""
    import uuid

    from gear_fmu.export.build import fmu_tables

    tables = fmu_tables(load_pair("B-1.37"))
    tables["model_name"] = "GearMeshSlave"
    tables["guid"] = str(uuid.uuid4())
    return tables


@pytest.fixture(scope="session")
def fmus(tmp_path_factory):
    """FMUs of B-1.37 and B-1.77, built once per test session."""
    from gear_fmu.export.build import build_fmu

    folder = tmp_path_factory.mktemp("fmus")
    return {name: build_fmu(load_pair(name), folder / f"{name}.fmu") for name in ("B-1.37", "B-1.77")}


@pytest.fixture(scope="module")
def module_cache(tmp_path_factory):
    """A fresh FMU cache (GEAR_FMU_CACHE) for the tests of one module."""
    mp = pytest.MonkeyPatch()
    mp.setenv("GEAR_FMU_CACHE", str(tmp_path_factory.mktemp("cache")))
    yield
    mp.undo()
