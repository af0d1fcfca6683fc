import pytest

import subsim_ctrl as sc


@pytest.fixture(scope="session")
def lin_pd(generic_model):
    """Linear model at periscope depth: 6 kn, 18 m."""
    return sc.linearize(generic_model, sc.trim(generic_model, 6, 18.0))


@pytest.fixture(scope="session")
def lin_deep(generic_model):
    return sc.linearize(generic_model, sc.trim(generic_model, 10, 150.0))
