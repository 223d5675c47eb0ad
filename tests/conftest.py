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
