"""Result arrays are numpy views of the result (no copy), read-only, and stay valid after the
result object is dropped: each array's base keeps the result alive."""

import gc
import tracemalloc

import numpy as np

from conftest import smg


def many_users(n):
    return smg.Scenario.from_dict(
        renewables={"forecast": [0.6 * n, 1.5 * n, 0.9 * n], "levels": [0.2 * n, 0, -0.2 * n],
                    "transition": [[0.6, 0.3, 0.1], [0.2, 0.6, 0.2], [0.1, 0.3, 0.6]]},
        pricing={"alpha": n, "beta": 0.3 * n, "gamma1": 1, "gamma2": 1},
        users=[{"count": n, "theta": {"distribution": "uniform", "low": 0.9, "high": 1.5, "seed": 7}, "dmax": 4}])


def test_demands_are_a_view_in_the_stored_type(g2_scenario):
    solution = smg.solve(g2_scenario)
    demands = solution.demands
    assert demands.shape == (solution.stages, solution.levels, solution.users)
    # the library's own integer type: uint8 when every dmax fits (DemandProfile), wider otherwise
    assert demands.dtype == np.uint8
    assert demands.base is solution
    assert not demands.flags.writeable and not demands.flags.owndata
    assert np.shares_memory(demands, solution.demands)  # every access is the same memory
    assert np.shares_memory(solution.values, solution.values)


def test_views_outlive_their_result(g2_scenario, storage_scenario):
    solution = smg.solve(g2_scenario)
    demands, values = solution.demands, solution.values
    expected = demands.copy(), values.copy()
    pricing = smg.price(g2_scenario)
    payoff, equilibrium_demands = pricing.leader_payoff, pricing.equilibrium.demands
    expected_pricing = payoff.copy(), equilibrium_demands.copy()
    learning = smg.learn(storage_scenario, iterations=20)
    probabilities, beliefs = learning.policy.probabilities, learning.beliefs
    expected_learning = probabilities.copy(), beliefs.copy()
    theta = smg.load_scenario(g2_scenario.source).theta
    expected_theta = theta.copy()
    del solution, pricing, learning
    gc.collect()
    # Reuse the freed memory, had it been freed.
    smg.solve(g2_scenario), smg.price(g2_scenario), smg.learn(storage_scenario, iterations=20, seed=9)
    np.testing.assert_array_equal(demands, expected[0])
    np.testing.assert_array_equal(values, expected[1])
    np.testing.assert_array_equal(payoff, expected_pricing[0])
    np.testing.assert_array_equal(equilibrium_demands, expected_pricing[1])
    np.testing.assert_array_equal(probabilities, expected_learning[0])
    np.testing.assert_array_equal(beliefs, expected_learning[1])
    np.testing.assert_array_equal(theta, expected_theta)


def test_the_leader_payoff_grid_is_a_strided_view(g2_scenario):
    pricing = smg.price(g2_scenario)
    grid = pricing.to_frame()
    assert pricing.leader_payoff.base is pricing
    np.testing.assert_array_equal(pricing.leader_payoff.reshape(-1), grid["leader_payoff"])


def test_reading_the_demands_allocates_nothing():
    solution = smg.solve(many_users(200_000))
    tracemalloc.start()  # numpy reports its data allocations to tracemalloc
    demands = solution.demands
    first, last = int(demands[0, 0, 0]), int(demands[-1, -1, -1])
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    assert demands.nbytes >= 200_000 * 9
    assert peak < 10_000, f"reading {demands.nbytes} bytes of demands allocated {peak} bytes"
    assert (first, last) == (solution.to_frame()["demand"].iloc[0], solution.to_frame()["demand"].iloc[-1])
    np.testing.assert_array_equal(demands.sum(axis=2, dtype=np.int64), solution.total_demand)
