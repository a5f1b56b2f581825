"""Scenarios from a file, TOML text and Python data are the same scenarios."""

import tomllib

import numpy as np
import pytest

from conftest import SCENARIOS, smg


def same_scenario(a, b):
    assert (a.name, a.users, a.stages, a.levels) == (b.name, b.users, b.stages, b.levels)
    assert a.forecast == b.forecast and a.omega == b.omega and a.initial == b.initial
    np.testing.assert_array_equal(a.transition, b.transition)
    assert (a.pricing, a.leader, a.grid, a.solver) == (b.pricing, b.leader, b.grid, b.solver)
    for field in ("theta", "dmin", "dmax", "bmax", "cmax", "initial_storage"):
        np.testing.assert_array_equal(getattr(a, field), getattr(b, field), err_msg=field)


@pytest.mark.parametrize("path", SCENARIOS, ids=lambda p: p.stem)
def test_a_dict_of_the_file_is_the_files_scenario(path):
    from_file = smg.load_scenario(path)
    with open(path, "rb") as f:
        data = tomllib.load(f)
    same_scenario(smg.Scenario.from_dict(data), from_file)
    same_scenario(smg.Scenario.from_dict(**data), from_file)
    same_scenario(smg.parse_scenario(path.read_text(), str(path)), from_file)
    assert smg.parse_scenario(path.read_text(), "mine").source == "mine"


def test_numpy_and_pandas_values_are_welcome():
    import pandas as pd
    scenario = smg.Scenario.from_dict(
        name="numpy",
        renewables={"forecast": np.array([50, 110], dtype=np.int32), "levels": pd.Series([10.0, 0.0, -10.0]),
                    "transition": np.full((3, 3), 1 / 3)},
        pricing={"alpha": np.float32(19.5), "beta": np.int64(20), "gamma1": 1, "gamma2": 1.0,
                 "grid": {"alpha": np.linspace(19, 21, 3), "beta": [19, 20]}},
        leader={"unit_cost": 1, "penalty": 0.1, "target": 70},
        users=[{"theta": np.array([1.0, 1.25]), "dmax": np.int8(4)}, {"count": 3, "theta": 0.9, "dmax": 2, "dmin": 1}])
    assert scenario.users == 5 and scenario.forecast == [50, 110]
    np.testing.assert_array_equal(scenario.theta, [1.0, 1.25, 0.9, 0.9, 0.9])
    np.testing.assert_array_equal(scenario.dmin, [0, 0, 1, 1, 1])
    assert scenario.pricing == {"alpha": 19.5, "beta": 20, "gamma1": 1, "gamma2": 1}
    assert scenario.grid == {"alpha": [19, 20, 21], "beta": [19, 20]}
    assert smg.price(scenario).leader_payoff.shape == (3, 2)


def test_with_pricing_is_a_checked_copy(g2_scenario):
    cheaper = g2_scenario.with_pricing(alpha=10)
    assert cheaper.pricing["alpha"] == 10 and g2_scenario.pricing["alpha"] != 10
    assert smg.solve(cheaper).total_demand.sum() >= smg.solve(g2_scenario).total_demand.sum()
    with pytest.raises(smg.Error, match=r"pricing\.beta"):
        g2_scenario.with_pricing(beta=-1)
