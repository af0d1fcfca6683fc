import pytest

import subsim_ctrl as sc
from controllers.for_scenario import design_for
from subsim_ctrl.simulation.scenario import load_scenario
from subsim_ctrl.simulation.simulator import simulate


@pytest.fixture(scope="session")
def pd_scenario():
    return load_scenario("periscope-depth")


@pytest.fixture(scope="session")
def pd_model(pd_scenario):
    return sc.build_model(sc.load_boat(pd_scenario.boat))


@pytest.fixture(scope="session")
def pd_run(pd_model, pd_scenario):
    return simulate(pd_model, pd_scenario, design_for(pd_model, pd_scenario))


@pytest.fixture(scope="session")
def pd_run_nofilter(pd_model, pd_scenario):
    s = pd_scenario.replace(estimator="none")
    return simulate(pd_model, s, design_for(pd_model, s))
